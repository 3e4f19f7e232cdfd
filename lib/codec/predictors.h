// Vertex predictors of the layered predictive coder (paper section 3.2; spec/bitstream.md 7).
//
// Positions live on the quantization grid as int32 (see quantizer.h); a predictor reads
// reconstructed grid positions of the vertex's prediction neighbourhood N (its ring) in the
// current frame and in the reference frame(s), and returns a grid position. Every predictor is a
// pure function of those integers: encoder and decoder call the same code on the same integers,
// and the arithmetic is fixed (+ - * / sqrt in double, in one order, no FMA), so predictions are
// bit-identical everywhere.
//
// A vertex of layer l > 1 is predicted from its ring only, and the ring lies in coarser layers:
// all predictions of such a layer are known before any of its vertices is coded. So they are
// computed for the whole layer at once (predict_layer), in flat loops over the layer's vertices.
// The base layer's neighbourhoods lie in the base layer itself, so it is predicted vertex by
// vertex (predict_base_vertex), interleaved with coding.
#pragma once

#include <cstddef>
#include <cstdint>

#include "codec/frame_memo.h"
#include "layers/layers.h"

namespace strata {

// Grid coordinates satisfy |g| <= kGridLimit, and so do predictions, so a residual always fits
// in an int32 with room to spare.
constexpr int32_t kGridLimit = 1 << 30;

// Predictor of a layer in a frame.
constexpr int kPredictIntra = 0;   // intra frames: the mean of N in the current frame
constexpr int kPredictLinear = 1;  // motion vector averaging
constexpr int kPredictPatch = 2;   // non-linear, rotation compensating

// One frame of grid positions (xyz interleaved, 3 per vertex) and its memo (ring sums of every
// vertex coded so far, local frames of some layers).
struct FrameData {
  const int32_t* grid = nullptr;
  FrameMemo* memo = nullptr;
};

// The frames a coded frame reads: cur is being coded; past/future are reconstructed references
// (null grids when absent).
struct FrameRefs {
  int32_t* cur;
  FrameMemo* cur_memo;
  FrameData past;
  FrameData future;
};

// The vertices of one layer in coding order, and the coding position (memo index) of the first.
struct LayerSpan {
  const uint32_t* vertices = nullptr;
  uint32_t count = 0;
  size_t first = 0;
};

struct Neighbourhood {
  const uint32_t* vertices = nullptr;
  uint32_t count = 0;
};

inline Neighbourhood neighbourhood(const Layers& layers, uint32_t v) {
  return {layers.neighbours_begin(v), layers.neighbour_count(v)};
}

// Layer > 1 (its rings in coarser layers, all coded): the ring sums of all its vertices in the
// current frame, into f.cur_memo. Must run before predict_layer.
void compute_ring_sums(const Layers& layers, LayerSpan span, const FrameRefs& f);

// Layer > 1: the predictions of all its vertices with predictor `mode`, 3 per vertex in span
// order. Patch needs the layer's local frames in the current and reference frames and computes
// the missing ones into the memos.
//   intra:  round(S_cur / n) (the origin when N is empty)
//   linear: p_ref(v) + (S_cur - S_ref) * (1 / n) (p_ref(v) when N is empty); B frames average the
//           predictions from past and future, rounded once
//   patch:  mean_cur(N) + R_cur R_ref^T (p_ref(v) - mean_ref(N)), where R_t is the local frame of
//           the ring in frame t: z the ring normal (Newell's method over the ring in its
//           counter-clockwise order), x the direction to the first ring vertex projected into the
//           ring's plane, y = z x x. Where |N| < 3 or a local frame is degenerate, that direction
//           uses the linear prediction instead.
void predict_layer(int mode, const Layers& layers, uint32_t layer, LayerSpan span, const FrameRefs& f, int32_t* out);

// Base layer, vertex v at coding position k (its neighbourhood n coded already): stores its ring
// sum in the current frame's memo and returns the prediction (mode intra or linear).
void predict_base_vertex(int mode, const FrameRefs& f, uint32_t v, size_t k, Neighbourhood n, int32_t out[3]);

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

// round_to_grid of in[0, count) into out[0, count): the same value for every input (the layer
// predictors round a block of predictions at a time with it).
void round_to_grid_n(const double* in, size_t count, int32_t* out);

}  // namespace strata
