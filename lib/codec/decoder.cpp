// The decoder: the shared traversal with an Io that reads residuals, emitting frames in display
// order while keeping only the frames that later frames still reference.
#include <algorithm>
#include <string>

#include "codec/codec.h"
#include "codec/quantizer.h"
#include "codec/traversal.h"
#include "common/error.h"
#include "entropy/static_rans.h"

namespace strata {

namespace {

// Vertex count of the stream's largest layer: the traversal's scratch holds one layer.
uint32_t largest_layer(const StreamHeader& h) {
  uint32_t largest = 0;
  for (uint32_t count : h.layer_vertex_counts) largest = std::max(largest, count);
  return largest;
}

struct LayerDecoder {
  StaticRansDecoder rc;
  const StaticTable* tables = nullptr;  // the layer's table set (kTablesPerSet tables)
};

struct DecoderIo {
  std::vector<LayerDecoder>& layers;
  int32_t step;  // residual step of the frame's temporal level, grid units

  // Reads the residuals of one layer with a local copy of its rANS decoder, so that the decoder
  // state stays in registers over the layer instead of going through memory at every decision.
  struct Coder {
    StaticRansDecoder rc;
    const StaticTable* tables;
    int32_t step;
    int32_t code(int ctx, size_t, int32_t prediction, int32_t& value) {
      const int32_t r = decode_residual(rc, tables[ctx], tables[kEscapeTable]);
      int64_t v = int64_t(prediction) + int64_t(step) * r;
      if (v > kGridLimit || v < -int64_t(kGridLimit)) {  // only a corrupt stream gets here
        rc.mark_corrupt();
        v = 0;
      }
      value = int32_t(v);
      return r;
    }
  };
  template <class Body>
  void code_layer(uint32_t layer, Body body) {
    LayerDecoder& d = layers[layer];
    Coder coder{d.rc, d.tables, step};
    body(coder);
    d.rc = coder.rc;
  }
  template <class Cost>
  int choose(uint32_t layer, Cost) {
    LayerDecoder& d = layers[layer];
    const int bit = d.rc.decode(d.tables[kChoiceTable]);
    if (bit > 1) d.rc.mark_corrupt();
    return bit == 1 ? kPredictPatch : kPredictLinear;
  }
};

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
  // A copy's source must be decoded whenever the copy is (layered decoding).
  for (const VertexCopy& c : h.copies)
    require(c.vertex < h.vertex_count && c.source < h.vertex_count &&
                layers.layer_of_vertex[c.source] <= layers.layer_of_vertex[c.vertex],
            "stream copy table: vertex " + std::to_string(c.vertex) + " copies a vertex of a finer layer");
}

struct SequenceDecoder::State {
  StreamHeader header;
  const Layers* layers = nullptr;
  uint32_t max_layer = 1;
  std::vector<std::vector<SegmentView>> segments;  // [layer][segment]
  std::vector<CodedFrame> order;
  std::vector<uint32_t> last_use;    // per frame: 1 + index in `order` of the last frame reading it
  std::vector<int32_t> slot_of;      // per frame: slot holding it, or -1
  std::vector<uint8_t> emitted;      // per frame
  std::vector<std::vector<int32_t>> slots;
  std::vector<FrameMemo> slot_memo;  // ring sums and local frames of each slot's frame
  std::vector<int32_t> free_slots;
  std::vector<uint32_t> live;        // frames held in slots
  std::vector<LayerDecoder> decoders;
  std::vector<std::vector<StaticTable>> table_sets;  // per layer that carries a set
  TraversalScratch scratch;
  size_t next_coded = 0;
  size_t peak_bytes = 0;
  uint64_t max_memory = kDefaultMaxMemory;
  uint32_t next_display = 0;
  int32_t open_segment = -1;

  // Checks the segment's checksums (every decoded layer's, before anything is decoded, so that
  // a corrupt byte is reported in its layer), reads its table sets and starts its rANS decoders.
  void open(uint32_t seg) {
    decoders.assign(max_layer, LayerDecoder());
    table_sets.resize(max_layer);
    for (uint32_t l = 0; l < max_layer; ++l) {
      const SegmentView v = segments[l][seg];
      const std::string where = "layer " + std::to_string(l + 1) + " chunk, segment " + std::to_string(seg);
      require(v.size >= 4, "stream corrupt: " + where + " is too short for its checksum");
      const uint32_t stored = uint32_t(v.data[0]) | (uint32_t(v.data[1]) << 8) | (uint32_t(v.data[2]) << 16) | (uint32_t(v.data[3]) << 24);
      require(crc32(v.data + 4, v.size - 4) == stored, "stream corrupt: " + where + " fails its checksum");
    }
    for (uint32_t l = 0; l < max_layer; ++l) {
      const SegmentView v = segments[l][seg];
      const uint8_t* data = v.data + 4;
      size_t size = v.size - 4;
      if (table_set_layer(l) == l) {
        BitReader r(data, size);
        std::vector<StaticTable>& set = table_sets[l];
        set.resize(kTablesPerSet);
        for (StaticTable& t : set) {
          uint32_t weight[kTableSymbols];
          read_table(r, weight);
          t = normalize_weights(weight);
        }
        require(!r.overrun(), "stream corrupt: layer " + std::to_string(l + 1) + " chunk, segment " + std::to_string(seg) +
                                  ": invalid table block");
        data += r.bytes_used();
        size -= r.bytes_used();
      }
      decoders[l].rc = StaticRansDecoder(data, size);
      decoders[l].tables = table_sets[table_set_layer(l)].data();
    }
    open_segment = int32_t(seg);
  }

  int32_t take_slot() {
    if (!free_slots.empty()) {
      int32_t s = free_slots.back();
      free_slots.pop_back();
      return s;
    }
    // A corrupt frame order cannot make the decoder hold more frames than the cap allows.
    const uint64_t need = uint64_t(working_bytes()) + decoder_slot_bytes(header);
    if (need > max_memory) refuse_memory(need, max_memory, "frames the stream references");
    slots.emplace_back(size_t(header.vertex_count) * 3, 0);
    slot_memo.emplace_back();
    return int32_t(slots.size() - 1);
  }

  void decode_one() {
    const CodedFrame& cf = order[next_coded];
    if (int32_t(cf.segment) != open_segment) open(cf.segment);
    const int32_t slot = take_slot();
    slot_of[cf.frame] = slot;
    live.push_back(cf.frame);
    slot_memo[size_t(slot)].reset(header.vertex_count, header.layer_count);
    auto data = [&](int32_t frame) {
      if (frame < 0) return FrameData{};
      const size_t s = size_t(slot_of[size_t(frame)]);
      return FrameData{slots[s].data(), &slot_memo[s]};
    };
    FrameRefs f{slots[size_t(slot)].data(), &slot_memo[size_t(slot)], data(cf.past), data(cf.future)};
    DecoderIo io{decoders, header.level_step(cf.level)};
    code_frame(*layers, header.predictor, cf, f, max_layer, scratch, io);
    for (uint32_t l = 0; l < max_layer; ++l)
      if (decoders[l].rc.overrun())
        throw Error("stream corrupt or truncated: layer " + std::to_string(l + 1) + " chunk ends early or holds invalid data (frame " +
                    std::to_string(cf.frame) + ")");
    // The last frame of a segment: each chunk must end exactly where a valid one ends.
    const bool segment_ends = next_coded + 1 == order.size() || order[next_coded + 1].segment != cf.segment;
    if (segment_ends)
      for (uint32_t l = 0; l < max_layer; ++l)
        if (!decoders[l].rc.finished())
          throw Error("stream corrupt: layer " + std::to_string(l + 1) + " chunk of segment " + std::to_string(cf.segment) +
                      " does not end where its last frame does (frame " + std::to_string(cf.frame) + ")");
    ++next_coded;
    peak_bytes = std::max(peak_bytes, working_bytes());
  }

  // The copy table: a seam copy shows its source's position (both decoded when the copy is).
  template <class T>
  void apply_copies(T* out) const {
    for (const VertexCopy& c : header.copies)
      if (layers->layer_of_vertex[c.vertex] <= max_layer)
        for (size_t a = 0; a < 3; ++a) out[size_t(c.vertex) * 3 + a] = out[size_t(c.source) * 3 + a];
  }

  size_t working_bytes() const {
    size_t b = order.capacity() * sizeof(CodedFrame) + last_use.capacity() * 4 + slot_of.capacity() * 4 +
               emitted.capacity() + decoders.capacity() * sizeof(LayerDecoder);
    for (const auto& t : table_sets) b += t.capacity() * sizeof(StaticTable);
    for (const auto& s : slots) b += s.capacity() * sizeof(int32_t);
    for (const auto& m : slot_memo) b += m.bytes();
    for (const auto& p : scratch.prediction) b += p.capacity() * sizeof(int32_t);
    b += scratch.context.capacity() * sizeof(uint16_t);
    return b;
  }

  // Forgets every decoded frame and restarts coding at the first frame of segment `seg`; the
  // display frames before `display` count as shown (decoded only as references, then released).
  void restart(uint32_t seg, uint32_t display) {
    free_slots.clear();
    for (size_t i = 0; i < slots.size(); ++i) free_slots.push_back(int32_t(slots.size() - 1 - i));
    std::fill(slot_of.begin(), slot_of.end(), -1);
    live.clear();
    for (uint32_t f = 0; f < header.frame_count; ++f) emitted[f] = f < display ? 1 : 0;
    next_coded = size_t(std::lower_bound(order.begin(), order.end(), seg,
                                         [](const CodedFrame& cf, uint32_t s) { return cf.segment < s; }) -
                        order.begin());
    open_segment = -1;  // open() gives every layer fresh models at the segment's start
    next_display = display;
  }

  void release() {
    for (size_t i = 0; i < live.size();) {
      const uint32_t fr = live[i];
      if (emitted[fr] && last_use[fr] <= next_coded) {
        free_slots.push_back(slot_of[fr]);
        slot_of[fr] = -1;
        live[i] = live.back();
        live.pop_back();
      } else {
        ++i;
      }
    }
  }
};

SequenceDecoder::SequenceDecoder(const StreamHeader& header, const std::vector<ChunkView>& chunks, const Layers& layers,
                                 uint32_t max_layer, uint64_t max_memory)
    : state_(new State) {
  State& s = *state_;
  check_header(header);
  check_layers_match(header, layers);
  require(max_layer >= 1 && max_layer <= header.layer_count,
          "max layer " + std::to_string(max_layer) + " is outside 1.." + std::to_string(header.layer_count));
  require(chunks.size() >= max_layer, "fewer layer chunks than layers to decode");
  s.header = header;
  s.layers = &layers;
  s.max_layer = max_layer;

  // Bound the work by the data: every coded vertex costs at least 3 symbols (its residuals),
  // each at least -log2(4095/4096) = 0.00035 bits, so a valid stream has
  // V_decoded * F <= 7570 * bytes. The spec allows 8192 * (bytes + 16); a header claiming more is
  // corrupt and is refused before anything is allocated or decoded.
  uint64_t bytes = 0, vertices = 0;
  for (uint32_t l = 0; l < max_layer; ++l) {
    bytes += chunks[l].size;
    vertices += header.layer_vertex_counts[l];
  }
  require(vertices * header.frame_count <= 8192 * (bytes + 16),
          "stream header claims " + std::to_string(header.frame_count) + " frames, more than its " + std::to_string(bytes) +
              " bytes can hold");

  // The per-frame tables and one frame slot must fit the memory cap before anything is allocated.
  s.max_memory = max_memory;
  const uint64_t tables = decoder_table_bytes(header);
  if (tables + decoder_slot_bytes(header) > max_memory)
    refuse_memory(tables + decoder_slot_bytes(header), max_memory, "the decoder's tables");

  const uint32_t segments = segment_count(header.frame_count, header.keyframe_interval);
  for (uint32_t l = 0; l < max_layer; ++l) s.segments.push_back(split_chunk(chunks[l].data, chunks[l].size, segments));
  s.order = coding_order(header.frame_count, header.group_size, header.keyframe_interval);
  s.order.shrink_to_fit();  // the memory accounting counts capacity
  s.last_use.assign(header.frame_count, 0);
  for (size_t i = 0; i < s.order.size(); ++i) {
    const CodedFrame& cf = s.order[i];
    s.last_use[cf.frame] = std::max<uint32_t>(s.last_use[cf.frame], uint32_t(i + 1));
    if (cf.past >= 0) s.last_use[size_t(cf.past)] = uint32_t(i + 1);
    if (cf.future >= 0) s.last_use[size_t(cf.future)] = uint32_t(i + 1);
  }
  s.slot_of.assign(header.frame_count, -1);
  s.emitted.assign(header.frame_count, 0);
  // The traversal's scratch at its final size (decoder_table_bytes counts it so), so that growing
  // layer by layer never over-allocates.
  const uint32_t largest = largest_layer(header);
  for (auto& p : s.scratch.prediction) p.reserve(size_t(largest) * 3);
  s.scratch.context.reserve(largest);
}

SequenceDecoder::~SequenceDecoder() = default;

size_t SequenceDecoder::peak_working_bytes() const { return state_->peak_bytes; }

// Decodes until the next display frame is available; returns its slot (still valid until the
// next decode: release() only marks slots free), or null after the last frame.
const std::vector<int32_t>* SequenceDecoder::advance(uint32_t* frame_index) {
  State& s = *state_;
  if (s.next_display >= s.header.frame_count) return nullptr;
  const uint32_t d = s.next_display;
  // Frames a seek skipped count as shown: release them as soon as their last reader is decoded.
  while (s.slot_of[d] < 0) {
    s.decode_one();
    s.release();
  }
  const std::vector<int32_t>* slot = &s.slots[size_t(s.slot_of[d])];
  if (frame_index) *frame_index = d;
  s.emitted[d] = 1;
  ++s.next_display;
  s.release();
  return slot;
}

void SequenceDecoder::seek(uint32_t frame) {
  State& s = *state_;
  require(frame < s.header.frame_count,
          "seek to frame " + std::to_string(frame) + " of " + std::to_string(s.header.frame_count) + " frames");
  const uint32_t seg = s.header.keyframe_interval == 0 ? 0 : frame / s.header.keyframe_interval;
  // Forward within the segment being decoded: the frames up to `frame` that are still needed are
  // held or not yet coded, so the sequential state serves (display order only moves on).
  const bool forward = int32_t(seg) == s.open_segment && frame >= s.next_display && s.next_coded < s.order.size() &&
                       s.order[s.next_coded].segment == seg;
  if (forward) {
    for (uint32_t f = s.next_display; f < frame; ++f) s.emitted[f] = 1;
    s.next_display = frame;
    s.release();
    return;
  }
  s.restart(seg, frame);
}

bool SequenceDecoder::next_grid(int32_t* grid, uint32_t* frame_index) {
  const std::vector<int32_t>* slot = advance(frame_index);
  if (!slot) return false;
  std::copy(slot->begin(), slot->end(), grid);
  state_->apply_copies(grid);
  return true;
}

bool SequenceDecoder::next(float* positions, uint32_t* frame_index) {
  const std::vector<int32_t>* slot = advance(frame_index);
  if (!slot) return false;
  dequantize_frame(slot->data(), state_->header.vertex_count, state_->header.step, positions);
  state_->apply_copies(positions);
  return true;
}

uint64_t decoder_table_bytes(const StreamHeader& h) {
  // order, last_use, slot_of, emitted per frame; the layer decoders and the two table sets; the
  // traversal's scratch (three predictions and a context per vertex of the largest layer).
  return uint64_t(h.frame_count) * (sizeof(CodedFrame) + 4 + 4 + 1) + uint64_t(h.layer_count) * sizeof(LayerDecoder) +
         2 * uint64_t(kTablesPerSet) * sizeof(StaticTable) + uint64_t(largest_layer(h)) * (3 * 3 * sizeof(int32_t) + 2);
}

uint64_t decoder_slot_bytes(const StreamHeader& h) {
  // Per vertex: the grid position, the memo's ring sum and residual magnitude, and (non-linear
  // predictors) its local frame.
  const uint64_t memo = h.predictor == PredictorMode::linear ? 0 : 1 + sizeof(LocalFrame);
  return uint64_t(h.vertex_count) * (3 * sizeof(int32_t) + 3 * sizeof(int64_t) + sizeof(uint32_t) + memo) + h.layer_count;
}

void refuse_memory(uint64_t needed, uint64_t cap, const char* what) {
  auto mib = [](uint64_t b) { return std::to_string((b + (uint64_t(1) << 20) - 1) >> 20); };
  throw Error(std::string("the file needs more than the memory cap (") + what + ": " + mib(needed) + " MiB, cap " + mib(cap) +
              " MiB; a larger cap: --max-memory / max_memory)",
              ErrorKind::memory_limit);
}

std::vector<float> decode_sequence(const Stream& stream, const Layers& layers, uint32_t max_layer, uint64_t max_memory) {
  std::vector<ChunkView> chunks;
  for (const auto& c : stream.layer_chunks) chunks.push_back({c.data(), c.size()});
  const size_t frame_size = size_t(stream.header.vertex_count) * 3;
  // The whole output is what the caller asked for: it must fit the cap beside the decoder.
  const uint64_t output = uint64_t(stream.header.frame_count) * frame_size * sizeof(float);
  if (output > max_memory) refuse_memory(output, max_memory, "all decoded frames");
  SequenceDecoder decoder(stream.header, chunks, layers, max_layer, max_memory - output);
  // The output grows with the frames actually decoded. The header's frame count is bounded only
  // by 8192 vertex-frames per stream byte, so sizing the output from it up front would let a
  // corrupt header ask for 98304 bytes per stream byte before the decoder finds the data short.
  std::vector<float> out;
  out.reserve(std::min(frame_size * stream.header.frame_count, size_t(1) << 24));
  std::vector<float> frame(frame_size);
  uint32_t index = 0;
  while (decoder.next(frame.data(), &index)) out.insert(out.end(), frame.begin(), frame.end());
  return out;
}

}  // namespace strata
