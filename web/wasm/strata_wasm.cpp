// The C ABI of the WebAssembly decoder: the native strata decoder (lib/codec, lib/layers, ...)
// compiled by emscripten, behind a handful of extern "C" functions that web/strata-decoder.js wraps.
//
// No exception crosses this ABI: every function catches strata::Error (and anything else), keeps
// the message for strata_wasm_last_error() and returns 0 / a negative value. The decoder copies
// what it is given, so the caller may free its buffers right after create().
//
// Stream bytes: the stream header followed by its layer chunks in order (spec/bitstream.md 3).
// Only chunks 1..max_layer need to be present, so a client that fetched a prefix of the layers can
// decode it; trailing chunks, when present, are ignored.
#include "strata_wasm.h"

#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "codec/codec.h"
#include "codec/stream.h"
#include "common/error.h"
#include "layers/layers.h"

namespace {

// The message of the last failure (one decoder per module instance is used at a time from JS;
// the string stays valid until the next failing call).
std::string g_last_error;

// A frame of V*3 floats has to fit in wasm32 memory with room to spare.
constexpr uint32_t kMaxVertices = 1u << 26;

}  // namespace

namespace {

// A block from strata_wasm_alloc that strata_wasm_create_owning took over.
struct OwnedBlock {
  void* p = nullptr;
  OwnedBlock() = default;
  explicit OwnedBlock(void* block) : p(block) {}
  OwnedBlock(const OwnedBlock&) = delete;
  OwnedBlock& operator=(const OwnedBlock&) = delete;
  OwnedBlock& operator=(OwnedBlock&& o) noexcept {
    std::swap(p, o.p);
    return *this;
  }
  ~OwnedBlock() { ::operator delete(p); }
};

}  // namespace

struct strata_wasm_decoder {
  std::vector<uint8_t> bytes;  // header + the chunks kept (strata_wasm_create's copy)
  OwnedBlock owned;            // or the caller's block (strata_wasm_create_owning)
  strata::StreamHeader header;
  std::vector<uint64_t> chunk_sizes;  // as the header says, all layers
  strata::Layers layers;
  std::unique_ptr<strata::SequenceDecoder> decoder;
  std::vector<float> frame;  // the last frame written by next()
  uint32_t max_layer = 0;
  std::string failure;  // the error next() ran into, if any
};

namespace {

// Runs body(); on an exception keeps its message and returns on_error().
template <class F, class E>
auto guarded(F body, E on_error) -> decltype(body()) {
  try {
    return body();
  } catch (const std::exception& e) {
    g_last_error = e.what();
  } catch (...) {
    g_last_error = "unknown error";
  }
  return on_error();
}

}  // namespace


namespace {

// strata_wasm_create and _create_owning: `block` (empty, or the block holding `bytes`) becomes the
// decoder's, else the bytes it needs are copied.
strata_wasm_decoder* create(const uint32_t* indices, uint32_t index_count, uint32_t vertex_count, const uint8_t* bytes,
                            uint32_t size, uint32_t max_layer, OwnedBlock block) {
  return guarded(
      [&]() -> strata_wasm_decoder* {
        using strata::require;
        require(vertex_count > 0 && vertex_count <= kMaxVertices,
                "vertex count " + std::to_string(vertex_count) + " is outside 1.." + std::to_string(kMaxVertices));
        require(index_count % 3 == 0, "index count is not a multiple of 3");
        require(size == 0 || bytes != nullptr, "no stream bytes");
        std::unique_ptr<strata_wasm_decoder> d(new strata_wasm_decoder);
        size_t header_size = 0;
        d->header = strata::parse_header(bytes, size, &header_size, &d->chunk_sizes);
        require(d->header.vertex_count == vertex_count,
                "stream is for " + std::to_string(d->header.vertex_count) + " vertices, the mesh has " +
                    std::to_string(vertex_count));
        const uint32_t layer_count = d->header.layer_count;
        d->max_layer = max_layer == 0 ? layer_count : max_layer;
        require(d->max_layer <= layer_count,
                "max layer " + std::to_string(max_layer) + " is outside 1.." + std::to_string(layer_count));

        // Keep the header and chunks 1..max_layer; every one of those must be complete.
        uint64_t needed = header_size;
        for (uint32_t l = 0; l < d->max_layer; ++l) needed += d->chunk_sizes[l];
        require(needed <= size, "stream truncated: layers 1.." + std::to_string(d->max_layer) + " need " +
                                    std::to_string(needed) + " bytes, " + std::to_string(size) + " given");
        const uint8_t* kept = bytes;
        if (block.p) {
          d->owned = std::move(block);
        } else {
          d->bytes.assign(bytes, bytes + size_t(needed));
          kept = d->bytes.data();
        }

        strata::DecomposeOptions options;
        options.layer_count = int(layer_count);
        d->layers = strata::decompose(indices, index_count, vertex_count, options);

        std::vector<strata::ChunkView> chunks;
        size_t pos = header_size;
        for (uint32_t l = 0; l < d->max_layer; ++l) {
          chunks.push_back({kept + pos, size_t(d->chunk_sizes[l])});
          pos += size_t(d->chunk_sizes[l]);
        }
        d->decoder.reset(new strata::SequenceDecoder(d->header, chunks, d->layers, d->max_layer));
        d->frame.assign(size_t(vertex_count) * 3, 0.0f);
        return d.release();
      },
      [] { return static_cast<strata_wasm_decoder*>(nullptr); });
}

}  // namespace

// Creates a decoder for the stream `bytes` over the connectivity `indices` (index_count u32,
// a multiple of 3, each < vertex_count). max_layer 0 means all layers. Returns 0 on failure.
strata_wasm_decoder* strata_wasm_create(const uint32_t* indices, uint32_t index_count, uint32_t vertex_count, const uint8_t* bytes,
                                        uint32_t size, uint32_t max_layer) {
  return create(indices, index_count, vertex_count, bytes, size, max_layer, OwnedBlock());
}

// The same without a copy: `bytes` is a block from strata_wasm_alloc, which the decoder frees
// (with itself, or at once when creating fails).
strata_wasm_decoder* strata_wasm_create_owning(const uint32_t* indices, uint32_t index_count, uint32_t vertex_count, uint8_t* bytes,
                                               uint32_t size, uint32_t max_layer) {
  return create(indices, index_count, vertex_count, bytes, size, max_layer, OwnedBlock(bytes));
}

void strata_wasm_free(strata_wasm_decoder* d) { delete d; }

// Decodes the next frame (display order) into the decoder's frame buffer; returns its index,
// -1 when all frames are out, -2 on error (see strata_wasm_last_error).
int32_t strata_wasm_next(strata_wasm_decoder* d) {
  if (d && !d->failure.empty()) {  // a decoder that failed stays failed: its state is undefined
    g_last_error = d->failure;
    return -2;
  }
  return guarded(
      [&]() -> int32_t {
        strata::require(d != nullptr, "no decoder");
        uint32_t index = 0;
        if (!d->decoder->next(d->frame.data(), &index)) return -1;
        return int32_t(index);
      },
      [&] {
        if (d) d->failure = g_last_error;
        return -2;
      });
}

// Seeks to `frame`: SequenceDecoder::seek restarts from clean state, so a decoder that failed in
// next() may seek again (and fails again when it reaches the corrupt data).
int32_t strata_wasm_seek(strata_wasm_decoder* d, uint32_t frame) {
  return guarded(
      [&]() -> int32_t {
        strata::require(d != nullptr, "no decoder");
        d->decoder->seek(frame);
        d->failure.clear();
        return 0;
      },
      [] { return int32_t(-2); });
}

// The frame buffer (V*3 floats) that next() writes; stable for the decoder's lifetime.
float* strata_wasm_frame(strata_wasm_decoder* d) { return d ? d->frame.data() : nullptr; }

uint32_t strata_wasm_vertex_count(const strata_wasm_decoder* d) { return d ? d->header.vertex_count : 0; }
uint32_t strata_wasm_frame_count(const strata_wasm_decoder* d) { return d ? d->header.frame_count : 0; }
uint32_t strata_wasm_layer_count(const strata_wasm_decoder* d) { return d ? d->header.layer_count : 0; }
uint32_t strata_wasm_max_layer(const strata_wasm_decoder* d) { return d ? d->max_layer : 0; }
uint32_t strata_wasm_group_size(const strata_wasm_decoder* d) { return d ? d->header.group_size : 0; }
uint32_t strata_wasm_keyframe_interval(const strata_wasm_decoder* d) { return d ? d->header.keyframe_interval : 0; }
uint32_t strata_wasm_predictor(const strata_wasm_decoder* d) { return d ? uint32_t(d->header.predictor) : 0; }
// The quantization step d (twice the error bound), the "step" of the CLI and the extension JSON.
double strata_wasm_step(const strata_wasm_decoder* d) { return d ? strata::quantization_step(d->header) : 0; }

// Layer l (1-based): its vertex count and chunk bytes (0 for l out of range).
uint32_t strata_wasm_layer_vertex_count(const strata_wasm_decoder* d, uint32_t l) {
  return d && l >= 1 && l <= d->header.layer_count ? d->header.layer_vertex_counts[l - 1] : 0;
}
uint32_t strata_wasm_layer_bytes(const strata_wasm_decoder* d, uint32_t l) {
  return d && l >= 1 && l <= d->header.layer_count ? uint32_t(d->chunk_sizes[l - 1]) : 0;
}
// The layer (1-based) of vertex v in the decomposition, 0 for v out of range.
uint32_t strata_wasm_layer_of_vertex(const strata_wasm_decoder* d, uint32_t v) {
  return d && v < d->layers.layer_of_vertex.size() ? d->layers.layer_of_vertex[v] : 0;
}

// Triangles of the connectivity the decoded layers form (LOD max_layer): what to draw when
// decoding stops early, since finer vertices are left at 0. Index count, and the indices.
uint32_t strata_wasm_lod_index_count(const strata_wasm_decoder* d) {
  return d ? uint32_t(d->layers.lod_indices[d->max_layer - 1].size()) : 0;
}
const uint32_t* strata_wasm_lod_indices(const strata_wasm_decoder* d) {
  return d ? d->layers.lod_indices[d->max_layer - 1].data() : nullptr;
}

const char* strata_wasm_last_error() { return g_last_error.c_str(); }

// Heap helpers for JS (so the module needs no exported malloc wrappers of its own).
void* strata_wasm_alloc(uint32_t size) { return size ? ::operator new(size, std::nothrow) : nullptr; }
void strata_wasm_dealloc(void* p) { ::operator delete(p); }

