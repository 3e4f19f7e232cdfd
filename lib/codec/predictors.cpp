#include "codec/predictors.h"

#include <cmath>

#include "common/portable.h"
#if STRATA_HAVE_SSE2
#include <emmintrin.h>
#endif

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

// 1 / sqrt(v[i]) for i < count, each exactly as the scalar expression rounds it: SQRTPD and DIVPD
// round every lane correctly, like SQRTSD and DIVSD. Two vertices per instruction; but the point
// is less the lanes than the independence: in the one-vertex-at-a-time loop every normalization
// is a square root then a division on the critical path (about 30 cycles of latency, twice per
// local frame) that out-of-order execution cannot hide behind the next vertex's long ring loop.
void inverse_square_roots(const double* v, uint32_t count, double* out) {
  uint32_t i = 0;
#if STRATA_HAVE_SSE2
  const __m128d one = _mm_set1_pd(1.0);
  for (; i + 2 <= count; i += 2) _mm_storeu_pd(out + i, _mm_div_pd(one, _mm_sqrt_pd(_mm_loadu_pd(v + i))));
#endif
  for (; i < count; ++i) out[i] = 1.0 / std::sqrt(v[i]);
}

// Vertices per block of the layer loops that work in passes (local frames, predict_layer): a
// block's scratch stays in L1.
constexpr uint32_t kBlockVertices = 64;

// The number of vertices of the block of span starting at begin.
inline uint32_t block_count(LayerSpan span, uint32_t begin) {
  return span.count - begin < kBlockVertices ? span.count - begin : kBlockVertices;
}

// The local frames of the vertices span.vertices[begin, begin + count) (count <= kBlockVertices)
// in one frame, and whether each is valid: false where |N| < 3 or the ring is degenerate
// (spec/bitstream.md 7, "The local frame of N in frame t"). The arithmetic of each vertex is the
// spec's, in its order; it is only split into passes around the two normalizations.
void local_frames_block(const int32_t* grid, const Layers& layers, LayerSpan span, uint32_t begin, uint32_t count,
                        FrameMemo& memo) {
  LocalFrame* local = memo.local();
  uint8_t* valid = memo.valid();
  // Each pass writes entries 0..count-1 of nn and tt before the lanes read them; they start
  // zeroed because GCC's -Wmaybe-uninitialized cannot follow that across the passes (-Werror).
  double nn[kBlockVertices] = {}, tt[kBlockVertices] = {};
  double spread[kBlockVertices], inv[kBlockVertices];
  // Pass 1: the mean, Newell's normal (unnormalized, in z) and the spread.
  for (uint32_t j = 0; j < count; ++j) {
    const size_t k = span.first + begin + j;
    const Neighbourhood n = neighbourhood(layers, span.vertices[begin + j]);
    valid[k] = 0;
    nn[j] = 1.0;  // a harmless value for the lanes of rings without a frame
    if (n.count < 3) continue;
    const int64_t* s = memo.ring_sum(k);
    const double inv_count = 1.0 / double(n.count);
    LocalFrame& out = local[k];
    double* m = out.m;
    m[0] = double(s[0]) * inv_count;
    m[1] = double(s[1]) * inv_count;
    m[2] = double(s[2]) * inv_count;
    // Newell's method: the sum of cross products of consecutive ring offsets. For a ring close to
    // a plane this is the normal of its least-squares plane, and the counter-clockwise ring order
    // makes it point outwards.
    double nx = 0, ny = 0, nz = 0, sp = 0;
    const int32_t* last = grid + size_t(n.vertices[n.count - 1]) * 3;
    double px = double(last[0]) - m[0], py = double(last[1]) - m[1], pz = double(last[2]) - m[2];
    for (uint32_t i = 0; i < n.count; ++i) {
      const int32_t* q = grid + size_t(n.vertices[i]) * 3;
      const double qx = double(q[0]) - m[0], qy = double(q[1]) - m[1], qz = double(q[2]) - m[2];
      nx += py * qz - pz * qy;
      ny += pz * qx - px * qz;
      nz += px * qy - py * qx;
      sp += qx * qx + qy * qy + qz * qz;
      px = qx;
      py = qy;
      pz = qz;
    }
    const double norm2 = nx * nx + ny * ny + nz * nz;
    // Degenerate when the ring is (nearly) collinear or collapsed. Scale-free: norm2 is an area
    // squared, sp a length squared.
    if (!(norm2 > 1e-12 * sp * sp)) continue;
    out.z[0] = nx;
    out.z[1] = ny;
    out.z[2] = nz;
    nn[j] = norm2;
    spread[j] = sp;
    valid[k] = 1;
  }
  inverse_square_roots(nn, count, inv);
  // Pass 2: z normalized; x before normalization: the direction to the first ring vertex
  // projected into the ring's plane.
  for (uint32_t j = 0; j < count; ++j) {
    const size_t k = span.first + begin + j;
    tt[j] = 1.0;
    if (!valid[k]) continue;
    LocalFrame& out = local[k];
    double* z = out.z;
    z[0] = z[0] * inv[j];
    z[1] = z[1] * inv[j];
    z[2] = z[2] * inv[j];
    const double* m = out.m;
    const int32_t* f = grid + size_t(*layers.neighbours_begin(span.vertices[begin + j])) * 3;
    const double fx = double(f[0]) - m[0], fy = double(f[1]) - m[1], fz = double(f[2]) - m[2];
    const double along = fx * z[0] + fy * z[1] + fz * z[2];
    const double tx = fx - along * z[0], ty = fy - along * z[1], tz = fz - along * z[2];
    const double t2 = tx * tx + ty * ty + tz * tz;
    if (!(t2 > 1e-12 * spread[j])) {
      valid[k] = 0;
      continue;
    }
    out.x[0] = tx;
    out.x[1] = ty;
    out.x[2] = tz;
    tt[j] = t2;
  }
  inverse_square_roots(tt, count, inv);
  // Pass 3: x normalized, y = z x x.
  for (uint32_t j = 0; j < count; ++j) {
    const size_t k = span.first + begin + j;
    if (!valid[k]) continue;
    LocalFrame& out = local[k];
    double* x = out.x;
    const double* z = out.z;
    x[0] = x[0] * inv[j];
    x[1] = x[1] * inv[j];
    x[2] = x[2] * inv[j];
    out.y[0] = z[1] * x[2] - z[2] * x[1];
    out.y[1] = z[2] * x[0] - z[0] * x[2];
    out.y[2] = z[0] * x[1] - z[1] * x[0];
  }
}

// The local frames of a layer in frame f, unless its memo has them already.
void ensure_local_frames(const Layers& layers, uint32_t layer, LayerSpan span, FrameData f) {
  FrameMemo& memo = *f.memo;
  if (memo.has_local_frames(layer)) return;
  memo.set_has_local_frames(layer);
  for (uint32_t begin = 0; begin < span.count; begin += kBlockVertices)
    local_frames_block(f.grid, layers, span, begin, block_count(span, begin), memo);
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
STRATA_ALWAYS_INLINE void direction(int mode, const FrameRefs& f, FrameData ref, uint32_t v, size_t k, uint32_t n, double out[3]) {
  if (mode == kPredictPatch && n >= 3 && f.cur_memo->valid()[k] && ref.memo->valid()[k])
    return patch_unrounded(f.cur_memo->local()[k], ref.memo->local()[k], ref.grid + size_t(v) * 3, out);
  linear_unrounded(ref.grid, v, n, f.cur_memo->ring_sum(k), ref.memo->ring_sum(k), out);
}

}  // namespace

void round_to_grid_n(const double* in, size_t count, int32_t* out) {
  size_t i = 0;
#if STRATA_HAVE_SSE2
  // round_to_grid, two values per step, with the same result for every input: clamping y to
  // [-limit, limit] first gives the two saturated cases (MAXPD returns its second operand, -limit,
  // when y is NaN, as the scalar test does); inside that range truncation is exact and a
  // negative non-integer steps down by one.
  const __m128d half = _mm_set1_pd(0.5);
  const __m128d lo = _mm_set1_pd(-double(kGridLimit)), hi = _mm_set1_pd(double(kGridLimit));
  for (; i + 2 <= count; i += 2) {
    const __m128d y = _mm_min_pd(_mm_max_pd(_mm_add_pd(_mm_loadu_pd(in + i), half), lo), hi);
    const __m128i t = _mm_cvttpd_epi32(y);
    const __m128d above = _mm_cmpgt_pd(_mm_cvtepi32_pd(t), y);  // all ones in a 64-bit lane: t > y
    const __m128i step = _mm_shuffle_epi32(_mm_castpd_si128(above), _MM_SHUFFLE(3, 3, 2, 0));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_add_epi32(t, step));
  }
#endif
  for (; i < count; ++i) out[i] = round_to_grid(in[i]);
}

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
  // In blocks: the unrounded predictions of a block first, then their rounding in lanes.
  double unrounded[3 * kBlockVertices];
  for (uint32_t begin = 0; begin < span.count; begin += kBlockVertices) {
    const uint32_t count = block_count(span, begin);
    for (uint32_t j = 0; j < count; ++j) {
      const uint32_t i = begin + j;
      const uint32_t v = span.vertices[i];
      const size_t k = span.first + i;
      const uint32_t n = layers.neighbour_count(v);
      double* p0 = unrounded + 3 * j;
      direction(mode, f, f.past, v, k, n, p0);
      if (f.future.grid) {
        double p1[3];
        direction(mode, f, f.future, v, k, n, p1);
        for (int a = 0; a < 3; ++a) p0[a] = (p0[a] + p1[a]) * 0.5;
      }
    }
    round_to_grid_n(unrounded, size_t(count) * 3, out + size_t(begin) * 3);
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
