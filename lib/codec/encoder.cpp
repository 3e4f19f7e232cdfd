// The encoder: quantizes all frames to the grid, then runs the shared traversal with an Io that
// writes residuals (after an optional rate-distortion decision), one rANS coder per
// (segment, layer).
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <thread>
#include <utility>

#include "codec/codec.h"
#include "codec/quantizer.h"
#include "codec/traversal.h"
#include "common/error.h"
#include "entropy/cost_model.h"
#include "entropy/static_rans.h"

namespace strata {

namespace {

// RDO: how much more a residual bit is worth in frames that no other frame references.
constexpr double kLeafLambdaFactor = 2.0;

// One layer's stream of a segment: the symbols logged for the static tables built at the end of
// the segment, and adaptive models that only estimate costs for RDO and the predictor choice
// while the segment is coded (the tables do not exist yet; the models are never in the stream).
struct LayerEncoder {
  SymbolLog log;
  ResidualCostModel cost_model{kContextsPerLayer};
  BitModel choice_model;
};

struct EncoderIo {
  std::vector<LayerEncoder>& layers;
  // The frame's original coordinates in grid units, the residual step of its temporal level (grid
  // units), the error bound (grid units) and the RDO Lagrange multiplier (squared grid units per
  // bit; 0: always the nearest lattice point).
  const double* target = nullptr;
  int32_t step = 1;
  double bound = 0.5;
  double lambda = 0;

  // Writes the residuals of one layer.
  struct Coder {
    LayerEncoder& e;
    const EncoderIo& io;
    int32_t code(int ctx, size_t index, int32_t prediction, int32_t& value) {
      // The reconstruction is prediction + step * r: r is the nearest lattice point to the
      // original (within step/2 <= bound). With RDO the point one step nearer the prediction may
      // be taken when it is still within the bound and the bits it saves are worth more than the
      // squared error it adds. The decoder never knows: it reads a residual.
      const int32_t residual_step = io.step;  // (not `step`: a field of the enclosing EncoderIo)
      const double offset = io.target[index] - double(prediction);
      // (|offset| < 2^31: target and prediction are within the grid limit.)
      int32_t r = int32_t(floor_to_int(offset / residual_step + 0.5));
      if (io.lambda > 0 && r != 0) {
        const int32_t nearer = r > 0 ? r - 1 : r + 1;
        const double e0 = offset - double(r) * residual_step, e1 = offset - double(nearer) * residual_step;
        const double r0 = e.cost_model.cost_bits_q8(r, ctx), r1 = e.cost_model.cost_bits_q8(nearer, ctx);
        if (std::fabs(e1) <= io.bound && e1 * e1 + io.lambda * r1 * (1.0 / 256) < e0 * e0 + io.lambda * r0 * (1.0 / 256)) r = nearer;
      }
      const int64_t v = int64_t(prediction) + int64_t(residual_step) * r;
      require(v >= -int64_t(kGridLimit) && v <= int64_t(kGridLimit), "quantization step too small for the extent of the mesh (grid limit 2^30)");
      value = int32_t(v);
      e.cost_model.adapt(r, ctx);
      e.log.residual(r, uint32_t(ctx), kEscapeTable);
      return r;
    }
  };
  template <class Body>
  void code_layer(uint32_t layer, Body body) {
    Coder coder{layers[layer], *this};
    body(coder);
  }
  // value - prediction in grid units; the predictor choice costs the residual it would code.
  uint32_t cost(uint32_t layer, int ctx, int32_t offset) {
    const int32_t r = offset >= 0 ? (offset + step / 2) / step : -((step / 2 - offset) / step);
    return layers[layer].cost_model.cost_bits_q8(r, ctx);
  }
  template <class Cost>
  int choose(uint32_t layer, Cost cost_of) {
    const uint64_t linear = cost_of(kPredictLinear);
    const uint64_t patch = cost_of(kPredictPatch);
    LayerEncoder& e = layers[layer];
    // Include the cost of signalling, so a tie goes to linear.
    const bool use_patch = patch + bit_cost_q8(e.choice_model, 1) < linear + bit_cost_q8(e.choice_model, 0);
    e.choice_model.update(use_patch ? 1 : 0);
    e.log.symbol(kChoiceTable, use_patch ? 1 : 0);
    return use_patch ? kPredictPatch : kPredictLinear;
  }
};

// The copy table: vertices whose position equals another vertex's in every frame (split copies of
// a seam), each pointing at the copy coded first (coarsest layer, then earliest in its layer).
std::vector<VertexCopy> coincident_vertices(const MeshSequence& s, const Layers& layers) {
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
  const size_t frames = s.frame_count();
  auto same_trajectory = [&](uint32_t a, uint32_t b) {
    for (size_t f = 0; f < frames; ++f) {
      const float* p = s.frame(f);
      for (int k = 0; k < 3; ++k)
        if (p[a * 3 + k] != p[b * 3 + k]) return false;
    }
    return true;
  };
  std::vector<uint32_t> rank(n, 0);  // coding position of every vertex within a frame
  uint32_t next = 0;
  for (const auto& layer : layers.vertices)
    for (uint32_t v : layer) rank[v] = next++;
  // Runs of neighbours in `order` with equal trajectories form a group; its source is the member
  // of lowest rank.
  std::vector<uint32_t> source(n);
  for (uint32_t v = 0; v < n; ++v) source[v] = v;
  for (uint32_t i = 0; i + 1 < n;) {
    uint32_t j = i;
    while (j + 1 < n && same_trajectory(order[j], order[j + 1])) ++j;
    uint32_t best = order[i];
    for (uint32_t k = i; k <= j; ++k)
      if (rank[order[k]] < rank[best]) best = order[k];
    for (uint32_t k = i; k <= j; ++k) source[order[k]] = best;
    i = j + 1;
  }
  std::vector<VertexCopy> copies;
  for (uint32_t v = 0; v < n; ++v)
    if (source[v] != v) copies.push_back({v, source[v]});
  return copies;
}

// The chunk segments of the layers from their logs: per table set, the symbol counts of its
// layers give the tables; the set's first layer carries them (the table block); each segment
// starts with the CRC-32 of the rest.
std::vector<std::vector<uint8_t>> finish_segment(std::vector<LayerEncoder>& enc) {
  const uint32_t layer_count = uint32_t(enc.size());
  std::vector<std::vector<uint8_t>> out(layer_count);
  for (uint32_t set = 0; set < layer_count; ++set) {
    if (table_set_layer(set) != set) continue;
    std::vector<uint32_t> counts(size_t(kTablesPerSet) * kTableSymbols, 0);
    for (uint32_t l = set; l < layer_count && table_set_layer(l) == set; ++l) enc[l].log.count(counts);
    BitWriter block;
    std::vector<StaticTable> tables(kTablesPerSet);
    for (int t = 0; t < kTablesPerSet; ++t) {
      uint32_t weight[kTableSymbols];
      choose_weights(&counts[size_t(t) * kTableSymbols], weight);
      write_table(block, weight);
      tables[size_t(t)] = normalize_weights(weight);
    }
    const std::vector<uint8_t> table_bytes = block.finish();
    for (uint32_t l = set; l < layer_count && table_set_layer(l) == set; ++l) {
      std::vector<uint8_t> body = l == set ? table_bytes : std::vector<uint8_t>();
      const std::vector<uint8_t> symbols = enc[l].log.code(tables);
      body.insert(body.end(), symbols.begin(), symbols.end());
      const uint32_t crc = crc32(body.data(), body.size());
      std::vector<uint8_t>& seg = out[l];
      for (int b = 0; b < 4; ++b) seg.push_back(uint8_t(crc >> (8 * b)));
      seg.insert(seg.end(), body.begin(), body.end());
    }
  }
  return out;
}

// Encodes one segment; returns its stream per layer. grid holds the rounded originals on entry
// and the reconstruction of the segment's frames on return (they differ only with RDO).
std::vector<std::vector<uint8_t>> encode_segment(const std::vector<CodedFrame>& order, size_t begin, size_t end,
                                                 std::vector<int32_t>& grid, const Layers& layers,
                                                 const StreamHeader& h, const MeshSequence& sequence, double lambda) {
  const size_t frame_size = size_t(h.vertex_count) * 3;
  std::vector<LayerEncoder> enc(h.layer_count);
  EncoderIo io{enc};
  // Memos (ring sums, local frames) of the frames still referenced, freed after their last use.
  std::map<uint32_t, FrameMemo> memo;
  std::vector<FrameMemo> spare;  // memos of released frames, reused (their buffers keep their size)
  TraversalScratch scratch;
  std::map<uint32_t, size_t> last_use;
  for (size_t i = begin; i < end; ++i) {
    last_use[order[i].frame] = i;
    if (order[i].past >= 0) last_use[uint32_t(order[i].past)] = i;
    if (order[i].future >= 0) last_use[uint32_t(order[i].future)] = i;
  }
  auto data = [&](int32_t frame) {
    if (frame < 0) return FrameData{};
    return FrameData{grid.data() + size_t(frame) * frame_size, &memo.at(uint32_t(frame))};
  };
  std::vector<double> target(frame_size);
  io.target = target.data();
  io.bound = double(kGridPerBound);
  for (size_t i = begin; i < end; ++i) {
    const CodedFrame& cf = order[i];
    FrameMemo& cur_memo = memo[cf.frame];
    if (!spare.empty()) {
      cur_memo = std::move(spare.back());
      spare.pop_back();
    }
    cur_memo.reset(h.vertex_count, h.layer_count);
    FrameRefs f{grid.data() + cf.frame * frame_size, &cur_memo, data(cf.past), data(cf.future)};
    const float* x = sequence.frame(cf.frame);
    for (size_t k = 0; k < frame_size; ++k) target[k] = double(x[k]) / h.step;
    io.step = h.level_step(cf.level);
    // Frames no other frame predicts from (the finest B level) can afford coarser
    // decisions: their errors do not propagate.
    io.lambda = (last_use[cf.frame] == i ? lambda * kLeafLambdaFactor : lambda) * (kGridPerBound * kGridPerBound);
    code_frame(layers, h.predictor, cf, f, h.layer_count, scratch, io);
    for (int32_t used : {int32_t(cf.frame), cf.past, cf.future})
      if (used >= 0 && last_use[uint32_t(used)] == i) {
        auto it = memo.find(uint32_t(used));
        if (it == memo.end()) continue;  // listed twice (past == future)
        spare.push_back(std::move(it->second));
        memo.erase(it);
      }
  }
  return finish_segment(enc);
}

}  // namespace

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
  // The caller's step d bounds the error by d/2 (quantizer.h: the grid and the residual steps).
  const double unit = o.step > 0 ? o.step : step_for_bits(sequence, o.bits);
  require(o.rdo_lambda >= 0 && o.rdo_lambda <= 100, "RDO lambda must be in 0..100");
  h.step = unit / (2 * kGridPerBound);
  h.level_steps = level_steps_for(h.group_size, o.rdo_lambda > 0);
  h.error_bound = h.step * kGridPerBound;
  h.predictor = o.predictor;
  for (const auto& l : layers.vertices) h.layer_vertex_counts.push_back(uint32_t(l.size()));
  h.copies = coincident_vertices(sequence, layers);
  check_header(h);
  check_layers_match(h, layers);

  const size_t frame_size = size_t(h.vertex_count) * 3;
  std::vector<int32_t> grid(frame_size * h.frame_count);
  for (uint32_t f = 0; f < h.frame_count; ++f)
    quantize_frame(sequence.frame(f), h.vertex_count, h.step, grid.data() + f * frame_size);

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
      per_segment[seg] = encode_segment(order, seg_begin[seg], seg_begin[seg + 1], grid, layers, h, sequence, o.rdo_lambda);
  } else {
    std::vector<std::thread> pool;
    std::vector<std::string> errors(threads);
    for (uint32_t t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        try {
          for (uint32_t seg = t; seg < segments; seg += threads)
            per_segment[seg] = encode_segment(order, seg_begin[seg], seg_begin[seg + 1], grid, layers, h, sequence, o.rdo_lambda);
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
