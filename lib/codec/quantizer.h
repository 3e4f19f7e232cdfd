// The quantization grid and the residual steps.
//
// Positions live on an integer grid of unit g; predictions are computed from grid integers only
// and rounded to the grid, so encoder and decoder hold identical integers (the closed loop). The
// residual is quantized, not the position: a frame at temporal level k codes r and reconstructs
// prediction + m_k * r, where the residual step m_k (in grid units) is coarser than the grid.
// With the user's error unit d (bound d/2), the grid is d / (2 * kGridPerBound): predictions keep
// that precision instead of being rounded to the residual step, which is what made quantizing
// positions on a d/2 grid expensive (rounding both the position and the prediction adds the
// noise of two roundings to every small residual: 11% of the stream on Cow, 26% on Chicken at
// KG 0.15). The encoder picks r so that the reconstruction stays within kGridPerBound grid units
// (d/2) of the original.
#pragma once

#include <cstdint>
#include <vector>

#include "common/mesh_sequence.h"

namespace strata {

// Grid units per error bound: grid = d / (2 * kGridPerBound). 4 measured as good as 8 and 1.3%
// smaller than 2 on Cow.
constexpr int kGridPerBound = 4;

// Residual steps (grid units) per temporal level for a frame order with group size G.
// Without RDO every level rounds to the nearest point of a step-d lattice (2 * kGridPerBound
// grid units: error <= d/2). With RDO the step is d/2 and the encoder may take the lattice point
// one step nearer the prediction while it stays within d/2; the two deepest B levels (the frames
// no other frame, or only the deepest, predicts from) use 5/4 of that step (cascading, as video
// codecs do: their errors do not propagate; on Cow, Chicken at KG 0.15 and 0.02 this measured
// 0.2-0.5% smaller than 5/4 and 3/2, and 0.5-1% smaller than no cascading).
std::vector<uint8_t> level_steps_for(uint32_t group_size, bool rdo);

// Step for "bits" of precision: the frame-0 bounding-box diagonal / 2^bits (the authors'
// convention). Throws Error for bits outside 1..30 or an empty/degenerate frame 0.
double step_for_bits(const MeshSequence& sequence, int bits);

// floor(x) for |x| < 2^62 (the caller checks), without a libm call (std::floor is one on
// x86-64 without SSE4.1): truncate toward zero, then step down for negative non-integers. Exact,
// so it equals std::floor wherever both are defined.
inline int64_t floor_to_int(double x) {
  const int64_t t = int64_t(x);
  return double(t) > x ? t - 1 : t;
}

// Grid coordinates of one frame (V*3 int32). Throws Error when a coordinate / step does not fit
// in +-2^30 (step too small for the extent of the mesh).
void quantize_frame(const float* positions, uint32_t vertex_count, double step, int32_t* grid);

// Float positions of grid coordinates: float(grid * step), the one reconstruction rule.
void dequantize_frame(const int32_t* grid, uint32_t vertex_count, double step, float* positions);

}  // namespace strata
