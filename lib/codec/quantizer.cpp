#include "codec/quantizer.h"

#include <cmath>
#include <string>

#include "common/portable.h"
#if STRATA_HAVE_SSE2
#include <emmintrin.h>
#endif

#include "codec/predictors.h"
#include "common/error.h"

namespace strata {

double step_for_bits(const MeshSequence& s, int bits) {
  require(bits >= 1 && bits <= 30, "quantization bits must be in 1..30, got " + std::to_string(bits));
  require(s.vertex_count > 0 && s.frame_count() > 0, "cannot choose a step for an empty sequence");
  const float* p = s.frame(0);
  double lo[3] = {p[0], p[1], p[2]}, hi[3] = {p[0], p[1], p[2]};
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::fmin(lo[a], double(p[v * 3 + a]));
      hi[a] = std::fmax(hi[a], double(p[v * 3 + a]));
    }
  const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
  const double diagonal = std::sqrt(dx * dx + dy * dy + dz * dz);
  require(diagonal > 0, "frame 0 has a zero-size bounding box: give the step explicitly");
  return diagonal / double(uint64_t(1) << bits);
}

std::vector<uint8_t> level_steps_for(uint32_t group_size, bool rdo) {
  if (!rdo) return {uint8_t(2 * kGridPerBound)};
  // Deepest B level of a group of G frames: ceil(log2(G)) (0 when there are no B frames).
  uint32_t deepest = 0;
  while ((uint32_t(1) << deepest) < group_size) ++deepest;
  std::vector<uint8_t> steps(deepest + 1, uint8_t(kGridPerBound));
  if (deepest >= 1) steps[deepest] = uint8_t(kGridPerBound * 5 / 4);
  if (deepest >= 2) steps[deepest - 1] = uint8_t(kGridPerBound * 5 / 4);
  return steps;
}

void quantize_frame(const float* positions, uint32_t vertex_count, double step, int32_t* grid) {
  require(step > 0 && std::isfinite(step), "quantization step must be positive and finite");
  const int64_t limit = int64_t(1) << 30;
  for (size_t i = 0; i < size_t(vertex_count) * 3; ++i) {
    const double y = double(positions[i]) / step + 0.5;
    // |y| < 2^31 (NaN fails too) before the conversion; then |floor(y)| < 2^30 exactly.
    const int64_t g = std::fabs(y) < double(limit) * 2 ? floor_to_int(y) : limit;
    if (!(g < limit && g > -limit))
      throw Error("quantization step " + std::to_string(step) + " is too small for coordinate " +
                  std::to_string(positions[i]) + " (grid limit 2^30)");
    grid[i] = int32_t(g);
  }
}

void dequantize_frame(const int32_t* grid, uint32_t vertex_count, double step, float* positions) {
  const size_t count = size_t(vertex_count) * 3;
  size_t i = 0;
#if STRATA_HAVE_SSE2
  // Four coordinates per step. Each lane does what the scalar loop does (int32 to double is exact,
  // one correctly rounded product, one correctly rounded narrowing), so the bytes are the same;
  // GCC does not vectorize the mixed-width loop by itself at -O2, and this loop is the decoder's
  // output stage (about 2% of decoding).
  const __m128d s = _mm_set1_pd(step);
  for (; i + 4 <= count; i += 4) {
    const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(grid + i));
    const __m128 lo = _mm_cvtpd_ps(_mm_mul_pd(_mm_cvtepi32_pd(g), s));
    const __m128 hi = _mm_cvtpd_ps(_mm_mul_pd(_mm_cvtepi32_pd(_mm_srli_si128(g, 8)), s));
    _mm_storeu_ps(positions + i, _mm_movelh_ps(lo, hi));
  }
#endif
  for (; i < count; ++i) positions[i] = float(double(grid[i]) * step);
}

}  // namespace strata
