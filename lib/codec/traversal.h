// The one traversal of the codec: which vertex is coded when, from what it is predicted, and
// which entropy context its residual uses. Encoder and decoder both run code_frame(); they differ
// only in the Io object: the encoder's writes the residual of a known position, the decoder's
// reads a residual and forms the position. So the two cannot drift apart.
//
// Io must provide:
//   template <class Body> void code_layer(uint32_t layer, Body body);
//       calls body(coder) once, with the coder of the layer's residuals, which provides
//         int32_t code(int ctx, size_t index, int32_t prediction, int32_t& value);
//             (index = 3 * vertex + axis within the frame)
//             encoder: residual = value - prediction (it may first move value, see encoder.cpp),
//                      write it, return it;
//             decoder: read residual, value = prediction + residual, return it.
//       (A coder lives for one layer of one frame, so the decoder keeps its rANS decoder in
//       registers over the whole layer.)
//   template <class Cost> int choose(uint32_t layer, Cost cost);
//       the predictor (kPredictLinear or kPredictPatch) of a layer > 1 in adaptive mode;
//       encoder: evaluate cost(mode) (bits in 1/256) for both, pick the smaller, write it;
//       decoder: read it.
//   uint32_t cost(uint32_t layer, int ctx, int32_t residual);   (encoders only)
//       the cost of a residual in 1/256 bits with the current models, without adapting them.
//
// Order of work in a frame: the base layer vertex by vertex (its neighbourhoods lie in the base
// layer itself); then each finer layer in two phases: first the predictions and contexts of all
// its vertices (they read coarser layers only, see predictors.h), then its residuals in one tight
// sequential loop. The coded bytes are those of the vertex-by-vertex order of spec/bitstream.md.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "codec/frame_order.h"
#include "codec/predictors.h"
#include "codec/stream.h"
#include "common/portable.h"
#include "layers/layers.h"

namespace strata {

// Entropy contexts of a layer: 3 axes x kMagnitudeClasses classes of the neighbourhood's
// residual magnitude (plus one class for an empty neighbourhood).
constexpr int kMagnitudeClasses = 8;
// The y and z residuals also see how large the vertex's earlier axes were (kAxisClasses classes).
constexpr int kAxisClasses = 4;
constexpr int kContextsPerAxisSet = 1 + 2 * kAxisClasses;
// And how large the vertex's own residuals were in its reference frame(s): 0, 1..2, more, or no
// reference (an intra frame).
constexpr int kTemporalClasses = 4;
constexpr int kContextsPerLayer = (kMagnitudeClasses + 1) * kTemporalClasses * kContextsPerAxisSet;

// The static tables of a table set (spec/bitstream-entropy.md): the main table of each context set,
// then one escape table and the predictor choice's table.
constexpr int kEscapeTable = kContextsPerLayer;
constexpr int kChoiceTable = kContextsPerLayer + 1;
constexpr int kTablesPerSet = kContextsPerLayer + 2;

// Temporal class of vertex v: t = its magnitude in the past reference (P frames) or the rounded
// mean of its magnitudes in both (B frames); 0 for t = 0, 1 for t <= 2, 2 above, 3 in an intra
// frame.
inline int temporal_class(const FrameRefs& f, uint32_t v) {
  if (!f.past.memo) return kTemporalClasses - 1;
  uint64_t t = f.past.memo->magnitude()[v];
  if (f.future.memo) t = (t + f.future.memo->magnitude()[v] + 1) / 2;
  return t == 0 ? 0 : t <= 2 ? 1 : 2;
}

// The base context set of vertex v: spatial class and temporal class.
inline int context_base(int spatial, const FrameRefs& f, uint32_t v) {
  return (spatial * kTemporalClasses + temporal_class(f, v)) * kContextsPerAxisSet;
}

// Activity class of a vertex: from the mean residual magnitude (|rx|+|ry|+|rz|) of its
// neighbourhood in this frame, all of which is already coded. Returns kMagnitudeClasses for an
// empty neighbourhood.
// The class is the number of binary digits of t = floor(2 * sum / n) (twice the mean, so that a
// mean of 0.5 is class 1), at most kMagnitudeClasses - 1 (spec/bitstream.md section 9). It is counted
// without a 64-bit division: t has j + 1 digits when 2^j <= 2 * sum / n < 2^(j+1), and j is the
// bit length of 2 * sum minus that of n, less one where n shifted to the same length exceeds
// 2 * sum.
inline int magnitude_class(const uint32_t* magnitude, Neighbourhood n) {
  if (n.count == 0) return kMagnitudeClasses;
  uint64_t sum = 0;
  for (uint32_t i = 0; i < n.count; ++i) sum += magnitude[n.vertices[i]];
  const uint64_t twice = 2 * sum;  // as the division did (wraps only for corrupt magnitudes)
  const uint64_t count = n.count;
  if (twice < count) return 0;  // t = 0: no digits
  const int shift = leading_zeros(count) - leading_zeros(twice);  // >= 0 since twice >= count
  const int j = shift - ((count << shift) > twice ? 1 : 0);
  return j + 1 < kMagnitudeClasses - 1 ? j + 1 : kMagnitudeClasses - 1;
}

// Codes the three residuals of vertex v (context set base ctx) and records its magnitude, the
// context of later vertices.
template <class Coder>
STRATA_ALWAYS_INLINE void code_vertex(Coder& coder, int ctx, uint32_t v, const int32_t prediction[3],
                                                       int32_t* cur, uint32_t* magnitude) {
  int32_t* p = cur + size_t(v) * 3;
  uint32_t m = 0;
  for (int a = 0; a < 3; ++a) {
    // x: context 0; y, z: 1 + 2 * class of (|residuals so far| ) + (a - 1)
    const int axis_ctx = a == 0 ? 0 : 1 + 2 * int(m < uint32_t(kAxisClasses) ? m : uint32_t(kAxisClasses - 1)) + (a - 1);
    const int32_t r = coder.code(ctx + axis_ctx, size_t(v) * 3 + size_t(a), prediction[a], p[a]);
    const uint32_t ar = r < 0 ? uint32_t(0) - uint32_t(r) : uint32_t(r);
    m = (m + ar < m) ? 0xFFFFFFFFu : m + ar;  // saturate: corrupt input must not wrap
  }
  magnitude[v] = m;
}

// The residual loop of a layer > 1: predictions (3 per vertex) and context sets known.
template <class Coder>
void code_residuals(LayerSpan span, const int32_t* prediction, const uint16_t* ctx, int32_t* cur, uint32_t* magnitude,
                    Coder& coder) {
  for (uint32_t i = 0; i < span.count; ++i) code_vertex(coder, ctx[i], span.vertices[i], prediction + 3 * i, cur, magnitude);
}

// A coder that only sums what the residuals would cost with io's current models (io.cost()).
template <class Io>
struct CostCoder {
  Io& io;
  uint32_t layer;
  uint64_t total = 0;
  int32_t code(int ctx, size_t, int32_t prediction, int32_t& value) {
    // Both are within +-2^30, so the difference can miss int32 by one: saturate (only the cost of
    // such an offset matters here, and it is the highest anyway).
    const int64_t d = int64_t(value) - int64_t(prediction);
    const int32_t r = int32_t(d > INT32_MAX ? INT32_MAX : d < -INT32_MAX ? -INT32_MAX : d);
    total += io.cost(layer, ctx, r);
    return r;
  }
};

// Buffers of the layer-at-once phase, reused across layers and frames.
struct TraversalScratch {
  std::vector<int32_t> prediction[3];  // per mode (kPredictIntra, kPredictLinear, kPredictPatch)
  std::vector<uint16_t> context;       // base context set of each vertex of the layer
};

// The base layer: vertex by vertex, mode intra or linear.
template <class Io>
void code_base_layer(const Layers& layers, int mode, const FrameRefs& f, uint32_t* magnitude, Io& io) {
  const std::vector<uint32_t>& vertices = layers.vertices[0];
  io.code_layer(0, [&](auto& coder) {
    for (size_t k = 0; k < vertices.size(); ++k) {
      const uint32_t v = vertices[k];
      const Neighbourhood n = neighbourhood(layers, v);
      int32_t prediction[3];
      predict_base_vertex(mode, f, v, k, n, prediction);
      code_vertex(coder, context_base(magnitude_class(magnitude, n), f, v), v, prediction, f.cur, magnitude);
    }
  });
}

// A layer > 1: predictions and contexts of all its vertices, then the residuals.
template <class Io>
void code_ring_layer(const Layers& layers, uint32_t l, PredictorMode predictor, bool intra, LayerSpan span,
                     const FrameRefs& f, uint32_t* magnitude, TraversalScratch& scratch, Io& io) {
  compute_ring_sums(layers, span, f);
  scratch.context.resize(span.count);
  for (uint32_t i = 0; i < span.count; ++i)
    scratch.context[i] =
        uint16_t(context_base(magnitude_class(magnitude, neighbourhood(layers, span.vertices[i])), f, span.vertices[i]));
  bool predicted[3] = {false, false, false};
  auto predictions = [&](int mode) -> const int32_t* {
    std::vector<int32_t>& p = scratch.prediction[mode];
    if (!predicted[mode]) {
      p.resize(size_t(span.count) * 3);
      predict_layer(mode, layers, l, span, f, p.data());
      predicted[mode] = true;
    }
    return p.data();
  };
  int mode = intra ? kPredictIntra : predictor == PredictorMode::patch ? kPredictPatch : kPredictLinear;
  if (!intra && predictor == PredictorMode::adaptive) {
    // Generic lambda: only an encoder's choose() calls it, so only encoders need cost().
    mode = io.choose(l, [&](auto candidate) {
      CostCoder<Io> cost{io, l};
      code_residuals(span, predictions(int(candidate)), scratch.context.data(), f.cur, magnitude, cost);
      return cost.total;
    });
  }
  const int32_t* prediction = predictions(mode);
  io.code_layer(l, [&](auto& coder) {
    code_residuals(span, prediction, scratch.context.data(), f.cur, magnitude, coder);
  });
}

// Codes layers 0..max_layer-1 of one frame.
template <class Io>
void code_frame(const Layers& layers, PredictorMode predictor, const CodedFrame& cf, const FrameRefs& f,
                uint32_t max_layer, TraversalScratch& scratch, Io& io) {
  uint32_t* magnitude = f.cur_memo->magnitude();
  const bool intra = cf.past < 0;
  // The base layer's neighbourhoods are not rings, so it is always linear (or intra).
  code_base_layer(layers, intra ? kPredictIntra : kPredictLinear, f, magnitude, io);
  size_t first = layers.vertices[0].size();
  for (uint32_t l = 1; l < max_layer; ++l) {
    const std::vector<uint32_t>& vertices = layers.vertices[l];
    const LayerSpan span{vertices.data(), uint32_t(vertices.size()), first};
    code_ring_layer(layers, l, predictor, intra, span, f, magnitude, scratch, io);
    first += vertices.size();
  }
}

}  // namespace strata
