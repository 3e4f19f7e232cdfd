#include "codec/predictors.h"

#include <cmath>

namespace strata {

namespace {

// Sum of N's grid positions, exact in int64 (|coordinate| <= 2^30, count < 2^32).
inline void ring_sum(const int32_t* f, Neighbourhood n, int64_t s[3]) {
  int64_t x = 0, y = 0, z = 0;
  for (uint32_t i = 0; i < n.count; ++i) {
    const int32_t* p = f + size_t(n.vertices[i]) * 3;
    x += p[0];
    y += p[1];
    z += p[2];
  }
  s[0] = x;
  s[1] = y;
  s[2] = z;
}

// One direction of the linear predictor, unrounded: p_ref(v) + (S_cur - S_ref) / n.
inline void linear_unrounded(const int32_t* ref, uint32_t v, Neighbourhood n, const int64_t* sc, const int64_t* sr,
                             double out[3]) {
  const int32_t* p = ref + size_t(v) * 3;
  for (int a = 0; a < 3; ++a)
    out[a] = n.count == 0 ? double(p[a]) : double(p[a]) + double(sc[a] - sr[a]) / double(n.count);
}

inline const LocalFrame* local_frame_of(FrameData f, uint32_t v, Neighbourhood n, LocalFrame& scratch) {
  if (f.local) return f.local->get(v, [&](LocalFrame& out) { return compute_local_frame(f.grid, n, out); });
  return compute_local_frame(f.grid, n, scratch) ? &scratch : nullptr;
}

// One direction of the patch predictor, unrounded. False when it must fall back to linear.
// The local frames memoise the ring means, so no ring sum is needed here.
inline bool patch_unrounded(FrameData cur, FrameData ref, uint32_t v, Neighbourhood n, double out[3]) {
  if (n.count < 3) return false;
  LocalFrame scratch_c, scratch_r;
  const LocalFrame* c = local_frame_of(cur, v, n, scratch_c);
  if (!c) return false;
  const LocalFrame* r = local_frame_of(ref, v, n, scratch_r);
  if (!r) return false;
  const int32_t* p = ref.grid + size_t(v) * 3;
  const double o[3] = {double(p[0]) - r->m[0], double(p[1]) - r->m[1], double(p[2]) - r->m[2]};
  const double a = o[0] * r->x[0] + o[1] * r->x[1] + o[2] * r->x[2];
  const double b = o[0] * r->y[0] + o[1] * r->y[1] + o[2] * r->y[2];
  const double d = o[0] * r->z[0] + o[1] * r->z[1] + o[2] * r->z[2];
  for (int k = 0; k < 3; ++k) out[k] = c->m[k] + a * c->x[k] + b * c->y[k] + d * c->z[k];
  return true;
}

// The linear fallback of one direction, for when patch_unrounded fails.
inline void linear_direction(const int32_t* cur, const int32_t* ref, uint32_t v, Neighbourhood n, double out[3]) {
  int64_t sc[3], sr[3];
  ring_sum(cur, n, sc);
  ring_sum(ref, n, sr);
  linear_unrounded(ref, v, n, sc, sr, out);
}

}  // namespace

bool compute_local_frame(const int32_t* grid, Neighbourhood n, LocalFrame& out) {
  if (n.count < 3) return false;
  int64_t s[3];
  ring_sum(grid, n, s);
  const double inv = 1.0 / double(n.count);
  double* m = out.m;
  m[0] = double(s[0]) * inv;
  m[1] = double(s[1]) * inv;
  m[2] = double(s[2]) * inv;
  // Newell's method: the sum of cross products of consecutive ring offsets. For a ring close to a
  // plane this is the normal of its least-squares plane, and the counter-clockwise ring order
  // makes it point outwards.
  double nx = 0, ny = 0, nz = 0, spread = 0;
  const int32_t* last = grid + size_t(n.vertices[n.count - 1]) * 3;
  double px = double(last[0]) - m[0], py = double(last[1]) - m[1], pz = double(last[2]) - m[2];
  for (uint32_t i = 0; i < n.count; ++i) {
    const int32_t* q = grid + size_t(n.vertices[i]) * 3;
    const double qx = double(q[0]) - m[0], qy = double(q[1]) - m[1], qz = double(q[2]) - m[2];
    nx += py * qz - pz * qy;
    ny += pz * qx - px * qz;
    nz += px * qy - py * qx;
    spread += qx * qx + qy * qy + qz * qz;
    px = qx;
    py = qy;
    pz = qz;
  }
  const double nn = nx * nx + ny * ny + nz * nz;
  // Degenerate when the ring is (nearly) collinear or collapsed. Scale-free: nn is an area
  // squared, spread a length squared.
  if (!(nn > 1e-12 * spread * spread)) return false;
  const double inv_n = 1.0 / std::sqrt(nn);
  out.z[0] = nx * inv_n;
  out.z[1] = ny * inv_n;
  out.z[2] = nz * inv_n;
  const int32_t* f = grid + size_t(n.vertices[0]) * 3;
  const double fx = double(f[0]) - m[0], fy = double(f[1]) - m[1], fz = double(f[2]) - m[2];
  const double along = fx * out.z[0] + fy * out.z[1] + fz * out.z[2];
  const double tx = fx - along * out.z[0], ty = fy - along * out.z[1], tz = fz - along * out.z[2];
  const double tt = tx * tx + ty * ty + tz * tz;
  if (!(tt > 1e-12 * spread)) return false;
  const double inv_t = 1.0 / std::sqrt(tt);
  out.x[0] = tx * inv_t;
  out.x[1] = ty * inv_t;
  out.x[2] = tz * inv_t;
  out.y[0] = out.z[1] * out.x[2] - out.z[2] * out.x[1];
  out.y[1] = out.z[2] * out.x[0] - out.z[0] * out.x[2];
  out.y[2] = out.z[0] * out.x[1] - out.z[1] * out.x[0];
  return true;
}

void predict_intra(const int32_t* cur, Neighbourhood n, int32_t out[3]) {
  if (n.count == 0) {
    out[0] = out[1] = out[2] = 0;
    return;
  }
  int64_t s[3];
  ring_sum(cur, n, s);
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid(double(s[a]) / double(n.count));
}

void predict_linear(const int32_t* cur, const int32_t* ref, uint32_t v, Neighbourhood n, int32_t out[3]) {
  int64_t sc[3], sr[3];
  ring_sum(cur, n, sc);
  ring_sum(ref, n, sr);
  double p[3];
  linear_unrounded(ref, v, n, sc, sr, p);
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid(p[a]);
}

void predict_linear_bi(const int32_t* cur, const int32_t* past, const int32_t* future, uint32_t v, Neighbourhood n,
                       int32_t out[3]) {
  int64_t sc[3], s0[3], s1[3];
  ring_sum(cur, n, sc);
  ring_sum(past, n, s0);
  ring_sum(future, n, s1);
  double p0[3], p1[3];
  linear_unrounded(past, v, n, sc, s0, p0);
  linear_unrounded(future, v, n, sc, s1, p1);
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid((p0[a] + p1[a]) * 0.5);
}

void predict_patch(FrameData cur, FrameData ref, uint32_t v, Neighbourhood n, int32_t out[3]) {
  double p[3];
  if (!patch_unrounded(cur, ref, v, n, p)) linear_direction(cur.grid, ref.grid, v, n, p);
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid(p[a]);
}

void predict_patch_bi(FrameData cur, FrameData past, FrameData future, uint32_t v, Neighbourhood n, int32_t out[3]) {
  double p0[3], p1[3];
  // Per-direction fallback, so one degenerate reference does not spoil the other.
  if (!patch_unrounded(cur, past, v, n, p0)) linear_direction(cur.grid, past.grid, v, n, p0);
  if (!patch_unrounded(cur, future, v, n, p1)) linear_direction(cur.grid, future.grid, v, n, p1);
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid((p0[a] + p1[a]) * 0.5);
}

}  // namespace strata
