// The strata stream: a header and one chunk per spatial layer (spec/bitstream.md).
//
// Layer l's chunk holds, for every frame, the residuals of the vertices of layer l (and the
// predictor choice of that layer and frame), so a client that stops after layer l's chunk can
// still decode layers 1..l of every frame. Each chunk is split into segments (one per key-frame
// interval), each an independent rANS-coded chunk with fresh models.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

enum class PredictorMode : uint8_t {
  linear = 0,    // motion-vector averaging only
  patch = 1,     // non-linear rotation-compensating predictor (linear where degenerate)
  adaptive = 2,  // encoder chooses per layer and frame, one coded bit per (layer > 1, frame)
};

constexpr uint8_t kStreamVersion = 4;
constexpr int kMaxLayers = 32;
// Temporal levels with their own residual step (level 0: intra and P frames, level k: B frames
// at bisection depth k; frames deeper than the table use its last entry).
constexpr int kMaxLevelSteps = 16;

// A vertex whose decoded position is that of another vertex in every frame (the split copies of
// a UV or normal seam): the copy is still coded (its neighbours are predicted from it), but the
// decoder outputs the source's position for it, so a seam cannot open whatever the residual
// quantization did to either copy.
struct VertexCopy {
  uint32_t vertex = 0;
  uint32_t source = 0;  // in the same layer as `vertex` or a coarser one, and not a copy itself
};

struct StreamHeader {
  uint32_t vertex_count = 0;
  uint32_t frame_count = 0;
  uint32_t layer_count = 1;
  uint32_t group_size = 1;         // 1: LOPC; 2: LBPC; 2^k: hierarchical B
  uint32_t keyframe_interval = 0;  // 0: one segment
  double step = 0;                 // grid unit: positions are integers times step
  // Residual step, in grid units, per temporal level (a coded residual r moves the position by
  // level_steps[level] * r from its prediction). 1..kMaxLevelSteps entries, each 1..255.
  std::vector<uint8_t> level_steps{1};
  // The encoder's guarantee: every decoded coordinate is within error_bound of the original (plus
  // the float rounding of the output). At least max(level_steps) * step / 2.
  double error_bound = 0;
  PredictorMode predictor = PredictorMode::adaptive;
  std::vector<uint32_t> layer_vertex_counts;  // layer_count entries, must match the decomposition
  std::vector<VertexCopy> copies;             // ascending by vertex, each vertex at most once

  // Residual step (grid units) of a frame at temporal level `level`.
  int32_t level_step(uint32_t level) const {
    return level_steps[level < level_steps.size() ? level : level_steps.size() - 1];
  }
};

// The quantization step d, the one "step" that users set (--step) and see (summaries, info, bench,
// JSON): residuals move a coordinate by at most d per lattice step and every decoded coordinate is
// within d/2 (the header's error_bound) of the original. The header's `step` is the finer grid
// unit that predictions keep (d / 8 from strata's encoder).
inline double quantization_step(const StreamHeader& header) { return 2 * header.error_bound; }

// The layer whose chunk segments carry the static tables that layer `layer` codes with: the base
// layer has its own table set, the finer layers share the one in layer 2's chunk (their residual
// statistics are alike; one set halves what the tables cost).
constexpr uint32_t table_set_layer(uint32_t layer) { return layer == 0 ? 0 : 1; }

// A layer chunk split into its segments (views into the chunk bytes).
struct SegmentView {
  const uint8_t* data = nullptr;
  size_t size = 0;
};

struct Stream {
  StreamHeader header;
  std::vector<std::vector<uint8_t>> layer_chunks;  // layer_count chunks, coarse to fine
};

// Header bytes (without chunks) and the whole stream.
std::vector<uint8_t> serialize_header(const StreamHeader& header, const std::vector<uint64_t>& chunk_sizes);
std::vector<uint8_t> serialize(const Stream& stream);

// Parses a header; *header_size receives its byte length and chunk_sizes the chunk lengths.
// Throws Error on anything malformed or implausible.
StreamHeader parse_header(const uint8_t* data, size_t size, size_t* header_size, std::vector<uint64_t>* chunk_sizes);

// Parses a whole stream (header followed by exactly its chunks). Throws Error when malformed.
Stream parse_stream(const uint8_t* data, size_t size);

// Builds a layer chunk from its segment streams / splits one back. split_chunk throws Error when
// the segment table does not describe exactly the chunk.
std::vector<uint8_t> join_segments(const std::vector<std::vector<uint8_t>>& segments);
std::vector<SegmentView> split_chunk(const uint8_t* data, size_t size, uint32_t segment_count);

// Checks that a header is consistent on its own (counts, ranges, the copy table's vertex indices and
// order). Throws Error otherwise. That copies point into coarser-or-equal layers is checked
// against the decomposition (check_layers_match in codec.h).
void check_header(const StreamHeader& header);

}  // namespace strata
