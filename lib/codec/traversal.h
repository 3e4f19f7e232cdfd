// The one traversal of the codec: which vertex is coded when, from what it is predicted, and
// which entropy context its residual uses. Encoder and decoder both run code_frame(); they differ
// only in the Io object: the encoder's writes the residual of a known position, the decoder's
// reads a residual and forms the position. So the two cannot drift apart.
//
// Io must provide:
//   int32_t code(uint32_t layer, int ctx, size_t index, int32_t prediction, int32_t& value);
//       (index = 3 * vertex + axis within the frame)
//       encoder: residual = value - prediction (it may first move value, see encoder.cpp),
//                write it, return it;
//       decoder: read residual, value = prediction + residual, return it.
//   template <class Cost> int choose(uint32_t layer, Cost cost);
//       the predictor (kPredictLinear or kPredictPatch) of a layer > 1 in adaptive mode;
//       encoder: evaluate cost(mode) (bits in 1/256) for both, pick the smaller, write it;
//       decoder: read it.
//   uint32_t cost(uint32_t layer, int ctx, int32_t residual);   (encoders only)
//       the cost of a residual in 1/256 bits with the current models, without adapting them.
#pragma once

#include <cstdint>
#include <cstdlib>

#include "codec/frame_order.h"
#include "codec/predictors.h"
#include "codec/stream.h"
#include "layers/layers.h"

namespace strata {

constexpr int kPredictIntra = 0;
constexpr int kPredictLinear = 1;
constexpr int kPredictPatch = 2;

// Entropy contexts of a layer: 3 axes x kMagnitudeClasses classes of the neighbourhood's
// residual magnitude (plus one class for an empty neighbourhood).
constexpr int kMagnitudeClasses = 8;
// The y and z residuals also see how large the vertex's earlier axes were (kAxisClasses classes).
constexpr int kAxisClasses = 3;
constexpr int kContextsPerLayer = (kMagnitudeClasses + 1) * (1 + 2 * kAxisClasses);

// The frames a coded frame reads: cur is being coded (written by the decoder); past/future are
// reconstructed references (null grids when absent), each with the memo of its local frames.
struct FrameRefs {
  int32_t* cur;
  LocalFrameCache* cur_local;
  FrameData past;
  FrameData future;
};

// Activity class of a vertex: from the mean residual magnitude (|rx|+|ry|+|rz|) of its
// neighbourhood in this frame, all of which is already coded. Returns kMagnitudeClasses for an
// empty neighbourhood.
inline int magnitude_class(const uint32_t* magnitude, Neighbourhood n) {
  if (n.count == 0) return kMagnitudeClasses;
  uint64_t sum = 0;
  for (uint32_t i = 0; i < n.count; ++i) sum += magnitude[n.vertices[i]];
  uint64_t mean2 = (2 * sum) / n.count;  // twice the mean, so that a mean of 0.5 is class 1
  int c = 0;
  while (mean2 && c < kMagnitudeClasses - 1) {
    mean2 >>= 1;
    ++c;
  }
  return c;
}

inline void predict(int mode, const FrameRefs& f, uint32_t v, Neighbourhood n, int32_t out[3]) {
  if (mode == kPredictIntra) return predict_intra(f.cur, n, out);
  const FrameData cur{f.cur, f.cur_local};
  if (f.future.grid) {
    if (mode == kPredictPatch) return predict_patch_bi(cur, f.past, f.future, v, n, out);
    return predict_linear_bi(f.cur, f.past.grid, f.future.grid, v, n, out);
  }
  if (mode == kPredictPatch) return predict_patch(cur, f.past, v, n, out);
  return predict_linear(f.cur, f.past.grid, v, n, out);
}

// Codes the vertices of one layer of one frame with predictor `mode`. magnitude[v] receives the
// residual magnitude of every coded vertex (the context of later vertices).
template <class Io>
void code_layer(const Layers& layers, uint32_t layer, int mode, const FrameRefs& f, uint32_t* magnitude, Io& io) {
  for (uint32_t v : layers.vertices[layer]) {
    const Neighbourhood n{layers.neighbours_begin(v), layers.neighbour_count(v)};
    int32_t prediction[3];
    predict(mode, f, v, n, prediction);
    const int ctx = magnitude_class(magnitude, n) * (1 + 2 * kAxisClasses);
    int32_t* p = f.cur + size_t(v) * 3;
    uint32_t m = 0;
    for (int a = 0; a < 3; ++a) {
      // x: context 0; y, z: 1 + 2 * class of (|residuals so far| ) + (a - 1)
      const int axis_ctx = a == 0 ? 0 : 1 + 2 * int(m < uint32_t(kAxisClasses) ? m : uint32_t(kAxisClasses - 1)) + (a - 1);
      const int32_t r = io.code(layer, ctx + axis_ctx, size_t(v) * 3 + size_t(a), prediction[a], p[a]);
      const uint32_t ar = r < 0 ? uint32_t(0) - uint32_t(r) : uint32_t(r);
      m = (m + ar < m) ? 0xFFFFFFFFu : m + ar;  // saturate: corrupt input must not wrap
    }
    magnitude[v] = m;
  }
}

// An Io that only sums what the residuals would cost with io's current models (io.cost()).
template <class Io>
struct CostIo {
  Io& io;
  uint64_t total = 0;
  int32_t code(uint32_t layer, int ctx, size_t, int32_t prediction, int32_t& value) {
    const int32_t r = value - prediction;
    total += io.cost(layer, ctx, r);
    return r;
  }
};

// Codes layers 0..max_layer-1 of one frame.
template <class Io>
void code_frame(const Layers& layers, PredictorMode predictor, const CodedFrame& cf, const FrameRefs& f,
                uint32_t max_layer, uint32_t* magnitude, Io& io) {
  for (uint32_t l = 0; l < max_layer; ++l) {
    int mode = kPredictLinear;
    if (cf.past < 0) {
      mode = kPredictIntra;
    } else if (l > 0) {
      // The base layer's neighbourhoods are not rings, so it is always linear.
      if (predictor == PredictorMode::patch) {
        mode = kPredictPatch;
      } else if (predictor == PredictorMode::adaptive) {
        // Generic lambda: only an encoder's choose() calls it, so only encoders need cost().
        mode = io.choose(l, [&](auto candidate) {
          CostIo<Io> cost{io};
          code_layer(layers, l, int(candidate), f, magnitude, cost);
          return cost.total;
        });
      }
    }
    code_layer(layers, l, mode, f, magnitude, io);
  }
}

}  // namespace strata
