// Vertex predictors of the layered predictive coder (paper section 3.2).
//
// Positions live on the quantization grid as int32 (see quantizer.h); a predictor reads
// reconstructed grid positions of the vertex's prediction neighbourhood N (its ring) in the
// current frame and in the reference frame(s), and returns a grid position. Every predictor is a
// pure function of those integers: encoder and decoder call the same code on the same integers,
// and the arithmetic is fixed (+ - * / sqrt in double, in one order, no FMA), so predictions are
// bit-identical everywhere.
#pragma once

#include <cstdint>

#include "codec/local_frames.h"

namespace strata {

// Grid coordinates satisfy |g| <= kGridLimit, and so do predictions, so a residual always fits
// in an int32 with room to spare.
constexpr int32_t kGridLimit = 1 << 30;

// One frame of grid positions (xyz interleaved, 3 per vertex) and, optionally, the memo of its
// local frames (null: compute every time).
struct FrameData {
  const int32_t* grid = nullptr;
  LocalFrameCache* local = nullptr;
};

struct Neighbourhood {
  const uint32_t* vertices = nullptr;
  uint32_t count = 0;
};

// Intra: the mean of N in the current frame (the origin when N is empty).
void predict_intra(const int32_t* cur, Neighbourhood n, int32_t out[3]);

// Linear, "motion vector averaging": p_ref(v) + mean_cur(N) - mean_ref(N). With N empty: p_ref(v).
void predict_linear(const int32_t* cur, const int32_t* ref, uint32_t v, Neighbourhood n, int32_t out[3]);

// Bi-directional linear: the average of the predictions from past and future, rounded once.
void predict_linear_bi(const int32_t* cur, const int32_t* past, const int32_t* future, uint32_t v, Neighbourhood n,
                       int32_t out[3]);

// Non-linear, "patch": mean_cur(N) + R_cur R_ref^T (p_ref(v) - mean_ref(N)), where R_t is the
// local frame of the ring in frame t: z the ring normal (Newell's method over the ring in its
// counter-clockwise order), x the direction to the first ring vertex projected into the ring's
// plane, y = z x x. Where |N| < 3 or a local frame is degenerate, that direction uses the linear
// prediction instead (both sides decide this from the same integers).
void predict_patch(FrameData cur, FrameData ref, uint32_t v, Neighbourhood n, int32_t out[3]);
void predict_patch_bi(FrameData cur, FrameData past, FrameData future, uint32_t v, Neighbourhood n, int32_t out[3]);

// The local frame of N in one frame; false when |N| < 3 or degenerate. Exposed for tests.
bool compute_local_frame(const int32_t* grid, Neighbourhood n, LocalFrame& out);

// Rounds to the nearest integer, halves up (floor(x + 0.5)), saturating to +-kGridLimit.
// No libm call: truncate toward zero, then step down for negative non-integers; exact.
inline int32_t round_to_grid(double x) {
  const double y = x + 0.5;
  if (!(y > -double(kGridLimit))) return -kGridLimit;  // also NaN (cannot happen from grid input)
  if (y >= double(kGridLimit)) return kGridLimit;
  int32_t t = int32_t(y);
  if (double(t) > y) --t;
  return t;
}

}  // namespace strata
