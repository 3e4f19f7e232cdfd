#include "codec/predictors.h"

#include <cmath>

namespace strata {

namespace {

struct Vec3 {
  double x, y, z;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

inline Vec3 at(GridFrame f, uint32_t v) {
  const int32_t* p = f + size_t(v) * 3;
  return {double(p[0]), double(p[1]), double(p[2])};
}

// Sum of N's grid positions, exact in int64 (|coordinate| < 2^31, count < 2^32).
inline void ring_sum(GridFrame f, Neighbourhood n, int64_t s[3]) {
  s[0] = s[1] = s[2] = 0;
  for (uint32_t i = 0; i < n.count; ++i) {
    const int32_t* p = f + size_t(n.vertices[i]) * 3;
    s[0] += p[0];
    s[1] += p[1];
    s[2] += p[2];
  }
}

// Orthonormal local frame of the ring around its mean m. Returns false when degenerate.
bool local_frame(GridFrame f, Neighbourhood n, Vec3 m, Vec3& x, Vec3& y, Vec3& z) {
  // Ring normal by Newell's method: the sum of the cross products of consecutive ring offsets.
  // For a ring that is close to planar this is the normal of its least-squares plane, and it
  // uses the ring order (counter-clockwise) so the normal points to the outside.
  Vec3 normal{0, 0, 0};
  double spread = 0;
  Vec3 prev = at(f, n.vertices[n.count - 1]) - m;
  for (uint32_t i = 0; i < n.count; ++i) {
    Vec3 q = at(f, n.vertices[i]) - m;
    normal = normal + cross(prev, q);
    spread = spread + dot(q, q);
    prev = q;
  }
  const double nn = dot(normal, normal);
  // Degenerate: ring (nearly) collinear or collapsed. Scale-free test: |normal| is an area,
  // spread a squared length.
  if (!(nn > 1e-12 * spread * spread) || spread == 0) return false;
  z = normal * (1.0 / std::sqrt(nn));
  Vec3 q0 = at(f, n.vertices[0]) - m;
  Vec3 t = q0 - z * dot(q0, z);
  const double tt = dot(t, t);
  if (!(tt > 1e-12 * spread)) return false;
  x = t * (1.0 / std::sqrt(tt));
  y = cross(z, x);
  return true;
}

bool patch_unrounded(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, Vec3& out) {
  if (n.count < 3) return false;
  int64_t sc[3], sr[3];
  ring_sum(cur, n, sc);
  ring_sum(ref, n, sr);
  const double inv = 1.0 / double(n.count);
  const Vec3 mc{double(sc[0]) * inv, double(sc[1]) * inv, double(sc[2]) * inv};
  const Vec3 mr{double(sr[0]) * inv, double(sr[1]) * inv, double(sr[2]) * inv};
  Vec3 xc, yc, zc, xr, yr, zr;
  if (!local_frame(cur, n, mc, xc, yc, zc) || !local_frame(ref, n, mr, xr, yr, zr)) return false;
  const Vec3 o = at(ref, v) - mr;
  const double a = dot(o, xr), b = dot(o, yr), c = dot(o, zr);
  out = mc + xc * a + yc * b + zc * c;
  return true;
}

// Linear prediction as an exact rational: p_ref(v) + (S_cur - S_ref) / n.
inline double linear_unrounded(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, int axis,
                               const int64_t* sc, const int64_t* sr) {
  const double base = double(ref[size_t(v) * 3 + axis]);
  if (n.count == 0) return base;
  return base + double(sc[axis] - sr[axis]) / double(n.count);
}

}  // namespace

int32_t round_to_grid(double x) {
  double r = std::floor(x + 0.5);
  if (!(r > -kGridLimit)) return -kGridLimit;  // also NaN (cannot happen from finite grid input)
  if (r > kGridLimit) return kGridLimit;
  return int32_t(r);
}

void predict_intra(GridFrame cur, Neighbourhood n, int32_t out[3]) {
  if (n.count == 0) {
    out[0] = out[1] = out[2] = 0;
    return;
  }
  int64_t s[3];
  ring_sum(cur, n, s);
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid(double(s[a]) / double(n.count));
}

void predict_linear(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, int32_t out[3]) {
  int64_t sc[3] = {0, 0, 0}, sr[3] = {0, 0, 0};
  if (n.count) {
    ring_sum(cur, n, sc);
    ring_sum(ref, n, sr);
  }
  for (int a = 0; a < 3; ++a) out[a] = round_to_grid(linear_unrounded(cur, ref, v, n, a, sc, sr));
}

bool predict_patch_unrounded(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, double out[3]) {
  Vec3 p;
  if (!patch_unrounded(cur, ref, v, n, p)) return false;
  out[0] = p.x;
  out[1] = p.y;
  out[2] = p.z;
  return true;
}

void predict_patch(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, int32_t out[3]) {
  Vec3 p;
  if (!patch_unrounded(cur, ref, v, n, p)) return predict_linear(cur, ref, v, n, out);
  out[0] = round_to_grid(p.x);
  out[1] = round_to_grid(p.y);
  out[2] = round_to_grid(p.z);
}

void predict_linear_bi(GridFrame cur, GridFrame past, GridFrame future, uint32_t v, Neighbourhood n, int32_t out[3]) {
  int64_t sc[3] = {0, 0, 0}, s0[3] = {0, 0, 0}, s1[3] = {0, 0, 0};
  if (n.count) {
    ring_sum(cur, n, sc);
    ring_sum(past, n, s0);
    ring_sum(future, n, s1);
  }
  for (int a = 0; a < 3; ++a) {
    const double p0 = linear_unrounded(cur, past, v, n, a, sc, s0);
    const double p1 = linear_unrounded(cur, future, v, n, a, sc, s1);
    out[a] = round_to_grid((p0 + p1) * 0.5);
  }
}

void predict_patch_bi(GridFrame cur, GridFrame past, GridFrame future, uint32_t v, Neighbourhood n, int32_t out[3]) {
  Vec3 p0, p1;
  const bool ok0 = patch_unrounded(cur, past, v, n, p0);
  const bool ok1 = patch_unrounded(cur, future, v, n, p1);
  if (!ok0 || !ok1) {
    // Per direction fallback to linear, so one degenerate frame does not spoil the other.
    int64_t sc[3] = {0, 0, 0}, s[3] = {0, 0, 0};
    if (n.count) ring_sum(cur, n, sc);
    if (!ok0) {
      if (n.count) ring_sum(past, n, s);
      p0 = {linear_unrounded(cur, past, v, n, 0, sc, s), linear_unrounded(cur, past, v, n, 1, sc, s),
            linear_unrounded(cur, past, v, n, 2, sc, s)};
    }
    if (!ok1) {
      if (n.count) ring_sum(future, n, s);
      p1 = {linear_unrounded(cur, future, v, n, 0, sc, s), linear_unrounded(cur, future, v, n, 1, sc, s),
            linear_unrounded(cur, future, v, n, 2, sc, s)};
    }
  }
  out[0] = round_to_grid((p0.x + p1.x) * 0.5);
  out[1] = round_to_grid((p0.y + p1.y) * 0.5);
  out[2] = round_to_grid((p0.z + p1.z) * 0.5);
}

}  // namespace strata
