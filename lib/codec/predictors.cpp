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

// One direction of the linear predictor, unrounded: p_ref(v) + (S_cur - S_ref) * (1 / n).
// (One division per vertex, not one per axis and direction: a division costs as much as a
// dozen multiplications.)
inline void linear_unrounded(const int32_t* ref, uint32_t v, uint32_t n, const int64_t* sc, const int64_t* sr, double out[3]) {
  const int32_t* p = ref + size_t(v) * 3;
  if (n == 0) {
    for (int a = 0; a < 3; ++a) out[a] = double(p[a]);
    return;
  }
  const double inv = 1.0 / double(n);
  for (int a = 0; a < 3; ++a) out[a] = double(p[a]) + double(sc[a] - sr[a]) * inv;
}

// The local frame of N (ring sum s) in one frame. False when |N| < 3 or degenerate
// (spec/bitstream.md 7, "The local frame of N in frame t").
bool local_frame(const int32_t* grid, Neighbourhood n, const int64_t* s, LocalFrame& out) {
  if (n.count < 3) return false;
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
  double* z = out.z;
  z[0] = nx * inv_n;
  z[1] = ny * inv_n;
  z[2] = nz * inv_n;
  const int32_t* f = grid + size_t(n.vertices[0]) * 3;
  const double fx = double(f[0]) - m[0], fy = double(f[1]) - m[1], fz = double(f[2]) - m[2];
  const double along = fx * z[0] + fy * z[1] + fz * z[2];
  const double tx = fx - along * z[0], ty = fy - along * z[1], tz = fz - along * z[2];
  const double tt = tx * tx + ty * ty + tz * tz;
  if (!(tt > 1e-12 * spread)) return false;
  const double inv_t = 1.0 / std::sqrt(tt);
  double* x = out.x;
  x[0] = tx * inv_t;
  x[1] = ty * inv_t;
  x[2] = tz * inv_t;
  out.y[0] = z[1] * x[2] - z[2] * x[1];
  out.y[1] = z[2] * x[0] - z[0] * x[2];
  out.y[2] = z[0] * x[1] - z[1] * x[0];
  return true;
}

// The local frames of a layer in frame f, unless its memo has them already.
void ensure_local_frames(const Layers& layers, uint32_t layer, LayerSpan span, FrameData f) {
  FrameMemo& memo = *f.memo;
  if (memo.has_local_frames(layer)) return;
  memo.set_has_local_frames(layer);
  LocalFrame* local = memo.local();
  uint8_t* valid = memo.valid();
  for (uint32_t i = 0; i < span.count; ++i) {
    const size_t k = span.first + i;
    valid[k] = local_frame(f.grid, neighbourhood(layers, span.vertices[i]), memo.ring_sum(k), local[k]) ? 1 : 0;
  }
}

// One direction of the patch predictor, unrounded, from the local frames c (current frame) and
// r (reference frame, where v is at p).
inline void patch_unrounded(const LocalFrame& c, const LocalFrame& r, const int32_t* p, double out[3]) {
  const double o[3] = {double(p[0]) - r.m[0], double(p[1]) - r.m[1], double(p[2]) - r.m[2]};
  const double a = o[0] * r.x[0] + o[1] * r.x[1] + o[2] * r.x[2];
  const double b = o[0] * r.y[0] + o[1] * r.y[1] + o[2] * r.y[2];
  const double d = o[0] * r.z[0] + o[1] * r.z[1] + o[2] * r.z[2];
  for (int k = 0; k < 3; ++k) out[k] = c.m[k] + a * c.x[k] + b * c.y[k] + d * c.z[k];
}

// One direction (from ref) of the linear or patch predictor at coding position k, unrounded.
__attribute__((always_inline)) inline void direction(int mode, const FrameRefs& f, FrameData ref, uint32_t v, size_t k, uint32_t n, double out[3]) {
  if (mode == kPredictPatch && n >= 3 && f.cur_memo->valid()[k] && ref.memo->valid()[k])
    return patch_unrounded(f.cur_memo->local()[k], ref.memo->local()[k], ref.grid + size_t(v) * 3, out);
  linear_unrounded(ref.grid, v, n, f.cur_memo->ring_sum(k), ref.memo->ring_sum(k), out);
}

}  // namespace

void compute_ring_sums(const Layers& layers, LayerSpan span, const FrameRefs& f) {
  for (uint32_t i = 0; i < span.count; ++i) ring_sum(f.cur, neighbourhood(layers, span.vertices[i]), f.cur_memo->ring_sum(span.first + i));
}

void predict_layer(int mode, const Layers& layers, uint32_t layer, LayerSpan span, const FrameRefs& f, int32_t* out) {
  if (mode == kPredictIntra) {
    for (uint32_t i = 0; i < span.count; ++i) {
      const uint32_t n = layers.neighbour_count(span.vertices[i]);
      const int64_t* s = f.cur_memo->ring_sum(span.first + i);
      for (int a = 0; a < 3; ++a) out[3 * i + a] = n == 0 ? 0 : round_to_grid(double(s[a]) / double(n));
    }
    return;
  }
  if (mode == kPredictPatch) {
    ensure_local_frames(layers, layer, span, FrameData{f.cur, f.cur_memo});
    ensure_local_frames(layers, layer, span, f.past);
    if (f.future.grid) ensure_local_frames(layers, layer, span, f.future);
  }
  for (uint32_t i = 0; i < span.count; ++i) {
    const uint32_t v = span.vertices[i];
    const size_t k = span.first + i;
    const uint32_t n = layers.neighbour_count(v);
    double p0[3];
    direction(mode, f, f.past, v, k, n, p0);
    if (f.future.grid) {
      double p1[3];
      direction(mode, f, f.future, v, k, n, p1);
      for (int a = 0; a < 3; ++a) out[3 * i + a] = round_to_grid((p0[a] + p1[a]) * 0.5);
    } else {
      for (int a = 0; a < 3; ++a) out[3 * i + a] = round_to_grid(p0[a]);
    }
  }
}

void predict_base_vertex(int mode, const FrameRefs& f, uint32_t v, size_t k, Neighbourhood n, int32_t out[3]) {
  int64_t* sc = f.cur_memo->ring_sum(k);
  ring_sum(f.cur, n, sc);
  if (mode == kPredictIntra) {
    for (int a = 0; a < 3; ++a) out[a] = n.count == 0 ? 0 : round_to_grid(double(sc[a]) / double(n.count));
    return;
  }
  double p0[3];
  linear_unrounded(f.past.grid, v, n.count, sc, f.past.memo->ring_sum(k), p0);
  if (f.future.grid) {
    double p1[3];
    linear_unrounded(f.future.grid, v, n.count, sc, f.future.memo->ring_sum(k), p1);
    for (int a = 0; a < 3; ++a) out[a] = round_to_grid((p0[a] + p1[a]) * 0.5);
  } else {
    for (int a = 0; a < 3; ++a) out[a] = round_to_grid(p0[a]);
  }
}

}  // namespace strata
