// The layered predictive codec: a mesh sequence and its layer decomposition in, a Stream out,
// and back. Both directions run the one traversal in traversal.h.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "codec/stream.h"
#include "common/mesh_sequence.h"
#include "layers/layers.h"

namespace strata {

struct EncodeOptions {
  // Error unit d: every decoded coordinate is within d/2 of the original.
  double step = 0;   // d as an absolute length; 0: use `bits`
  int bits = 12;     // d = frame-0 bounding-box diagonal / 2^bits
  // Rate-distortion optimised quantization: 0 rounds every coordinate to the nearest point of a
  // step-d lattice around its prediction; > 0 uses a step of d/2 (coarser in the deepest B levels)
  // and takes the lattice point one step nearer the prediction when that saves enough bits while
  // staying within d/2 (lambda: squared error, in units of (d/2)^2, per bit). Same bound, smaller
  // stream at the same KG error. The decoder does not know or care.
  double rdo_lambda = 0.075;
  uint32_t group_size = 1;         // 1: LOPC, 2: LBPC, 2^k: hierarchical B-frames
  uint32_t keyframe_interval = 0;  // 0: none; else an intra frame and fresh models every N frames
  PredictorMode predictor = PredictorMode::adaptive;
  int threads = 1;                 // segments are encoded in parallel (same bytes for any count)
};

// Encodes all frames of `sequence` with decomposition `layers` (made from its connectivity).
// Throws Error on inconsistent input.
Stream encode_sequence(const MeshSequence& sequence, const Layers& layers, const EncodeOptions& options);

// Default cap on the memory a decode may use (bytes): the decoders refuse, with an Error naming
// the need and the cap, any stream whose decoding would take more (spec/bitstream.md, "Resource
// limits"). Far above what real sequences need (chicken, 3030 vertices: 2 MB streamed).
constexpr uint64_t kDefaultMaxMemory = uint64_t(1) << 30;

// One layer chunk as bytes the caller keeps alive.
struct ChunkView {
  const uint8_t* data = nullptr;
  size_t size = 0;
};

// Decodes frames one at a time in display order with O(V * group_size) working memory.
// Only layers 1..max_layer are decoded (their chunks are the only ones read); the positions of
// finer vertices are left 0. Throws Error on a corrupt, truncated or inconsistent stream.
class SequenceDecoder {
 public:
  // `layers` must be the decomposition of the connectivity with header.layer_count layers; the
  // chunks (at least max_layer of them) and layers must outlive the decoder. The decoder's own
  // buffers never exceed max_memory bytes: the per-frame tables are checked here, each frame slot
  // before it is allocated (Error "... memory cap ...").
  SequenceDecoder(const StreamHeader& header, const std::vector<ChunkView>& chunks, const Layers& layers,
                  uint32_t max_layer, uint64_t max_memory = kDefaultMaxMemory);
  ~SequenceDecoder();
  SequenceDecoder(const SequenceDecoder&) = delete;
  SequenceDecoder& operator=(const SequenceDecoder&) = delete;

  // Writes the next frame (V*3 floats) and its index; returns false when all frames are out.
  bool next(float* positions, uint32_t* frame_index);

  // Same, as grid integers (V*3).
  bool next_grid(int32_t* grid, uint32_t* frame_index);

  // Makes the next call of next() / next_grid() return frame `frame` (< frame_count), exactly the
  // bytes a sequential decode gives it. Segments share nothing (frame_order.h), so the decoder
  // restarts at the first coded frame of the segment holding `frame` and decodes, in coding order,
  // the frames coded before it there: a cold seek costs at most one segment (the whole sequence
  // when the stream has a single segment, keyframe_interval 0). Seeking within the segment being
  // decoded, forward, continues without restarting. Throws Error for a frame out of range; a
  // decoder that threw while decoding may be seeked again (it restarts from clean state).
  void seek(uint32_t frame);

  // Largest number of bytes the decoder's own buffers (frame slots, local-frame memos, models,
  // frame order) have held so far: its working memory for a streamed decode.
  size_t peak_working_bytes() const;

 private:
  const std::vector<int32_t>* advance(uint32_t* frame_index);
  struct State;
  std::unique_ptr<State> state_;
};

// Convenience: all frames (F*V*3 floats, frame-major) of layers 1..max_layer. max_memory caps the
// output and the decoder's working memory together.
std::vector<float> decode_sequence(const Stream& stream, const Layers& layers, uint32_t max_layer,
                                   uint64_t max_memory = kDefaultMaxMemory);

// Bytes a SequenceDecoder allocates before decoding (per-frame tables and per-vertex state) and
// per frame slot (positions and local-frame memo): what the memory cap is checked against.
uint64_t decoder_table_bytes(const StreamHeader& header);
uint64_t decoder_slot_bytes(const StreamHeader& header);

// The Error for a read, decode or encode that would exceed its memory cap.
[[noreturn]] void refuse_memory(uint64_t needed, uint64_t cap, const char* what);

// A memory cap being spent across everything one file makes strata allocate: take() the bytes of
// each allocation before making it; the first that does not fit is refused (refuse_memory, with
// the total it would have reached), so the cap holds for the sum, not only for each part.
class MemoryBudget {
 public:
  explicit MemoryBudget(uint64_t cap) : cap_(cap) {}
  void take(uint64_t bytes, const char* what) {
    if (bytes > cap_ - taken_) refuse_memory(bytes > UINT64_MAX - taken_ ? UINT64_MAX : taken_ + bytes, cap_, what);
    taken_ += bytes;
  }
  uint64_t cap() const { return cap_; }
  uint64_t left() const { return cap_ - taken_; }

 private:
  uint64_t cap_ = 0;
  uint64_t taken_ = 0;
};

// Checks that a decomposition matches what a stream header says. Throws Error otherwise.
void check_layers_match(const StreamHeader& header, const Layers& layers);

}  // namespace strata
