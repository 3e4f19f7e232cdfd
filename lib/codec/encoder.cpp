// The encoder: quantizes all frames to the grid, then runs the shared traversal with an Io that
// writes residuals (after an optional rate-distortion decision), one range coder per
// (segment, layer).
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <thread>

#include "codec/codec.h"
#include "codec/quantizer.h"
#include "codec/traversal.h"
#include "common/error.h"
#include "entropy/range_coder.h"
#include "entropy/residual_coder.h"

namespace strata {

namespace {

// RDO: how much more a residual bit is worth in frames that no other frame references.
constexpr double kLeafLambdaFactor = 2.0;

struct LayerEncoder {
  RangeEncoder rc;
  ResidualCoder residuals{kContextsPerLayer};
  BitModel choice;
};

struct EncoderIo {
  std::vector<LayerEncoder>& layers;
  // Rate-distortion optimised quantization (lambda > 0): the frame's original coordinates in
  // grid units, and the Lagrange multiplier in squared grid steps per bit.
  const double* target = nullptr;
  // Vertices that share their whole trajectory with another vertex (split vertices of a UV or
  // normal seam): RDO could move the two copies differently and open a crack, so they are always
  // rounded to the nearest grid point, which keeps them identical.
  const uint8_t* exact = nullptr;
  double lambda = 0;

  int32_t code(uint32_t layer, int ctx, size_t index, int32_t prediction, int32_t& value) {
    LayerEncoder& e = layers[layer];
    if (lambda > 0 && value != prediction && !exact[index / 3]) {
      // value is the nearest grid point. The next one toward the prediction may be taken when it
      // is still within one grid step (d/2) of the original and the bits it saves are worth more
      // than the squared error it adds. The decoder never knows: it reads a residual.
      const double t = target[index];
      const int32_t nearer = value > prediction ? value - 1 : value + 1;
      const double d0 = (t - value) * (t - value), d1 = (t - nearer) * (t - nearer);
      const double r0 = e.residuals.cost_bits_q8(value - prediction, ctx), r1 = e.residuals.cost_bits_q8(nearer - prediction, ctx);
      if (std::fabs(t - nearer) <= 1.0 && d1 + lambda * r1 * (1.0 / 256) < d0 + lambda * r0 * (1.0 / 256)) value = nearer;
    }
    const int32_t r = value - prediction;  // |value|, |prediction| <= 2^30: no overflow
    e.residuals.encode(e.rc, r, ctx);
    return r;
  }
  uint32_t cost(uint32_t layer, int ctx, int32_t residual) { return layers[layer].residuals.cost_bits_q8(residual, ctx); }
  template <class Cost>
  int choose(uint32_t layer, Cost cost_of) {
    const uint64_t linear = cost_of(kPredictLinear);
    const uint64_t patch = cost_of(kPredictPatch);
    LayerEncoder& e = layers[layer];
    // Include the cost of signalling, so a tie goes to linear.
    const bool use_patch = patch + bit_cost_q8(e.choice, 1) < linear + bit_cost_q8(e.choice, 0);
    e.rc.encode_bit(e.choice, use_patch ? 1 : 0);
    return use_patch ? kPredictPatch : kPredictLinear;
  }
};

// Marks every vertex whose position equals another vertex's in every frame.
std::vector<uint8_t> coincident_vertices(const MeshSequence& s) {
  const uint32_t n = s.vertex_count;
  std::vector<uint32_t> order(n);
  for (uint32_t v = 0; v < n; ++v) order[v] = v;
  const float* p0 = s.frame(0);
  auto key_less = [&](uint32_t a, uint32_t b) {
    for (int k = 0; k < 3; ++k)
      if (p0[a * 3 + k] != p0[b * 3 + k]) return p0[a * 3 + k] < p0[b * 3 + k];
    return a < b;  // a total order: the result does not depend on the sort algorithm
  };
  std::sort(order.begin(), order.end(), key_less);
  std::vector<uint8_t> exact(n, 0);
  const size_t frames = s.frame_count();
  auto same_trajectory = [&](uint32_t a, uint32_t b) {
    for (size_t f = 0; f < frames; ++f) {
      const float* p = s.frame(f);
      for (int k = 0; k < 3; ++k)
        if (p[a * 3 + k] != p[b * 3 + k]) return false;
    }
    return true;
  };
  for (uint32_t i = 0; i + 1 < n; ++i) {
    const uint32_t a = order[i], b = order[i + 1];
    if (p0[a * 3] == p0[b * 3] && p0[a * 3 + 1] == p0[b * 3 + 1] && p0[a * 3 + 2] == p0[b * 3 + 2] && same_trajectory(a, b))
      exact[a] = exact[b] = 1;
  }
  return exact;
}

// Encodes one segment; returns its stream per layer. grid holds the rounded originals on entry
// and the reconstruction of the segment's frames on return (they differ only with RDO).
std::vector<std::vector<uint8_t>> encode_segment(const std::vector<CodedFrame>& order, size_t begin, size_t end,
                                                 std::vector<int32_t>& grid, const Layers& layers,
                                                 const StreamHeader& h, const MeshSequence& sequence, double lambda,
                                                 const std::vector<uint8_t>& exact) {
  const size_t frame_size = size_t(h.vertex_count) * 3;
  std::vector<LayerEncoder> enc(h.layer_count);
  EncoderIo io{enc};
  std::vector<uint32_t> magnitude(h.vertex_count, 0);
  // Local-frame memos of the frames still referenced, freed after their last use.
  std::map<uint32_t, LocalFrameCache> local;
  std::map<uint32_t, size_t> last_use;
  for (size_t i = begin; i < end; ++i) {
    last_use[order[i].frame] = i;
    if (order[i].past >= 0) last_use[uint32_t(order[i].past)] = i;
    if (order[i].future >= 0) last_use[uint32_t(order[i].future)] = i;
  }
  const bool memo = h.predictor != PredictorMode::linear;
  auto data = [&](int32_t frame) {
    if (frame < 0) return FrameData{};
    return FrameData{grid.data() + size_t(frame) * frame_size, memo ? &local[uint32_t(frame)] : nullptr};
  };
  std::vector<double> target(lambda > 0 ? frame_size : 0);
  for (size_t i = begin; i < end; ++i) {
    const CodedFrame& cf = order[i];
    if (memo) local[cf.frame].reset(h.vertex_count);
    FrameRefs f{grid.data() + cf.frame * frame_size, memo ? &local[cf.frame] : nullptr, data(cf.past), data(cf.future)};
    if (lambda > 0) {
      const float* x = sequence.frame(cf.frame);
      for (size_t k = 0; k < frame_size; ++k) target[k] = double(x[k]) / h.step;
      io.target = target.data();
      io.exact = exact.data();
      // Frames no other frame predicts from (the finest B level) can afford coarser
      // decisions: their errors do not propagate.
      io.lambda = last_use[cf.frame] == i ? lambda * kLeafLambdaFactor : lambda;
    }
    code_frame(layers, h.predictor, cf, f, h.layer_count, magnitude.data(), io);
    for (int32_t used : {int32_t(cf.frame), cf.past, cf.future})
      if (used >= 0 && last_use[uint32_t(used)] == i) local.erase(uint32_t(used));
  }
  std::vector<std::vector<uint8_t>> out;
  for (auto& e : enc) out.push_back(e.rc.finish());
  return out;
}

}  // namespace

void check_layers_match(const StreamHeader& h, const Layers& layers) {
  require(layers.layer_count == int(h.layer_count),
          "the decomposition has " + std::to_string(layers.layer_count) + " layers, the stream " +
              std::to_string(h.layer_count));
  require(layers.layer_of_vertex.size() == h.vertex_count && layers.neighbour_offsets.size() == h.vertex_count + size_t(1),
          "the connectivity has " + std::to_string(layers.layer_of_vertex.size()) + " vertices, the stream " +
              std::to_string(h.vertex_count));
  require(layers.vertices.size() == h.layer_count, "decomposition without per-layer vertex lists");
  for (uint32_t l = 0; l < h.layer_count; ++l)
    require(layers.vertices[l].size() == h.layer_vertex_counts[l],
            "layer " + std::to_string(l + 1) + " has " + std::to_string(layers.vertices[l].size()) +
                " vertices in the decomposition but " + std::to_string(h.layer_vertex_counts[l]) + " in the stream");
}

Stream encode_sequence(const MeshSequence& sequence, const Layers& layers, const EncodeOptions& o) {
  validate(sequence, sequence.name);
  require(sequence.frame_count() <= 0xFFFFFFFFu, "too many frames");
  require(o.group_size >= 1 && o.group_size <= 1024, "group size must be in 1..1024");
  Stream s;
  StreamHeader& h = s.header;
  h.vertex_count = sequence.vertex_count;
  h.frame_count = uint32_t(sequence.frame_count());
  h.layer_count = uint32_t(layers.layer_count);
  h.group_size = o.group_size;
  h.keyframe_interval = o.keyframe_interval;
  // The caller's step d bounds the error by d/2. With RDO the grid is d/2 and a coordinate may
  // move one grid step toward its prediction: still within d/2 of the original.
  const double unit = o.step > 0 ? o.step : step_for_bits(sequence, o.bits);
  require(o.rdo_lambda >= 0 && o.rdo_lambda <= 100, "RDO lambda must be in 0..100");
  h.step = o.rdo_lambda > 0 ? unit * 0.5 : unit;
  h.predictor = o.predictor;
  for (const auto& l : layers.vertices) h.layer_vertex_counts.push_back(uint32_t(l.size()));
  check_header(h);
  check_layers_match(h, layers);

  const size_t frame_size = size_t(h.vertex_count) * 3;
  std::vector<int32_t> grid(frame_size * h.frame_count);
  for (uint32_t f = 0; f < h.frame_count; ++f)
    quantize_frame(sequence.frame(f), h.vertex_count, h.step, grid.data() + f * frame_size);

  // Computed once for all segments: which vertices RDO must leave alone (seam copies).
  const std::vector<uint8_t> exact = o.rdo_lambda > 0 ? coincident_vertices(sequence) : std::vector<uint8_t>();
  const std::vector<CodedFrame> order = coding_order(h.frame_count, h.group_size, h.keyframe_interval);
  const uint32_t segments = segment_count(h.frame_count, h.keyframe_interval);
  std::vector<size_t> seg_begin(segments + 1, order.size());
  for (size_t i = order.size(); i-- > 0;) seg_begin[order[i].segment] = i;

  // Segments are independent: encode them on up to `threads` threads; the result does not
  // depend on the thread count.
  std::vector<std::vector<std::vector<uint8_t>>> per_segment(segments);
  const uint32_t threads = uint32_t(o.threads < 1 ? 1 : o.threads);
  if (threads == 1 || segments == 1) {
    for (uint32_t seg = 0; seg < segments; ++seg)
      per_segment[seg] = encode_segment(order, seg_begin[seg], seg_begin[seg + 1], grid, layers, h, sequence, o.rdo_lambda, exact);
  } else {
    std::vector<std::thread> pool;
    std::vector<std::string> errors(threads);
    for (uint32_t t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        try {
          for (uint32_t seg = t; seg < segments; seg += threads)
            per_segment[seg] = encode_segment(order, seg_begin[seg], seg_begin[seg + 1], grid, layers, h, sequence, o.rdo_lambda, exact);
        } catch (const std::exception& e) {
          errors[t] = e.what();
        }
      });
    for (auto& th : pool) th.join();
    for (const auto& e : errors)
      if (!e.empty()) throw Error(e);
  }
  for (uint32_t l = 0; l < h.layer_count; ++l) {
    std::vector<std::vector<uint8_t>> segs;
    for (uint32_t seg = 0; seg < segments; ++seg) segs.push_back(std::move(per_segment[seg][l]));
    s.layer_chunks.push_back(join_segments(segs));
  }
  return s;
}

}  // namespace strata
