// Vertex predictors of the layered predictive coder (paper section 3.2).
//
// Positions live on the quantization grid as int32 (see quantizer.h); a predictor reads
// reconstructed grid positions of the vertex's prediction neighbourhood N (its ring) in the
// current frame and in the reference frame(s), and returns a grid position. Every predictor is a
// pure function: encoder and decoder call the same code on the same integers, and the arithmetic
// is fixed (+ - * / sqrt in double, in one order, no FMA), so predictions are bit-identical
// everywhere.
#pragma once

#include <cstdint>

namespace strata {

// A frame of grid positions: xyz interleaved, 3 per vertex.
using GridFrame = const int32_t*;

struct Neighbourhood {
  const uint32_t* vertices = nullptr;
  uint32_t count = 0;
};

// Intra: the mean of N in the current frame (the origin when N is empty).
void predict_intra(GridFrame cur, Neighbourhood n, int32_t out[3]);

// Linear, "motion vector averaging": p_ref(v) + mean_cur(N) - mean_ref(N).
// With N empty: p_ref(v).
void predict_linear(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, int32_t out[3]);

// Non-linear, "patch": mean_cur(N) + R_cur R_ref^T (p_ref(v) - mean_ref(N)), where R_t is the
// local frame of the ring in frame t (z: ring normal, x: direction to the first ring vertex
// projected into the ring plane). Writes the unrounded prediction and returns true, or returns
// false when the ring has fewer than 3 vertices or a local frame is degenerate; the caller then
// uses the linear predictor (both sides take the same decision from the same integers).
bool predict_patch_unrounded(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, double out[3]);

// predict_patch_unrounded rounded to the grid, falling back to predict_linear.
void predict_patch(GridFrame cur, GridFrame ref, uint32_t v, Neighbourhood n, int32_t out[3]);

// Bi-directional versions: the average of the two one-directional predictions from `past`
// and `future`, rounded once.
void predict_linear_bi(GridFrame cur, GridFrame past, GridFrame future, uint32_t v, Neighbourhood n, int32_t out[3]);
void predict_patch_bi(GridFrame cur, GridFrame past, GridFrame future, uint32_t v, Neighbourhood n, int32_t out[3]);

// Grid coordinates satisfy |g| <= kGridLimit, and so do predictions, so a residual always fits
// in an int32 with room to spare.
constexpr int32_t kGridLimit = 1 << 30;

// Rounds to the nearest integer, halves up (floor(x + 0.5)), saturating to +-kGridLimit.
int32_t round_to_grid(double x);

}  // namespace strata
