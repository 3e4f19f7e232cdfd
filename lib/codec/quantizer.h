// The quantization grid: every position is coded as the integer nearest to x / step.
//
// Quantizing positions once, before prediction, makes the closed loop exact: the encoder's
// reconstruction of a vertex is its grid position whatever the prediction was, so encoder and
// decoder hold identical integers, predictions are computed from those integers only, and every
// decoded coordinate is within step/2 of the original (plus float rounding of the output). It is
// equivalent to quantizing each prediction residual with a uniform quantizer of the same step.
#pragma once

#include <cstdint>
#include <vector>

#include "common/mesh_sequence.h"

namespace strata {

// Step for "bits" of precision: the frame-0 bounding-box diagonal / 2^bits (the authors'
// convention). Throws Error for bits outside 1..30 or an empty/degenerate frame 0.
double step_for_bits(const MeshSequence& sequence, int bits);

// Grid coordinates of one frame (V*3 int32). Throws Error when a coordinate / step does not fit
// in +-2^30 (step too small for the extent of the mesh).
void quantize_frame(const float* positions, uint32_t vertex_count, double step, int32_t* grid);

// Float positions of grid coordinates: float(grid * step), the one reconstruction rule.
void dequantize_frame(const int32_t* grid, uint32_t vertex_count, double step, float* positions);

}  // namespace strata
