// strata loader: the public C++ API for engines that load STRATA_morph_compression glTF files.
//
// Open a .glb or .gltf from memory, list its compressed primitives, decode their connectivity and
// static attributes, and decode frames (positions, or deltas to the base) into caller buffers,
// sequentially with O(V) working memory or one frame at a time. Decoding may stop at layer l
// (a coarser mesh on its own connectivity).
//
// Errors are values (Status); no exception leaves this API, nothing is printed, there is no
// global state. A File is immutable once opened and may be shared by threads; each
// FrameDecoder belongs to one thread at a time. Implemented in lib/loader/ (only this header
// and strata_c.h are public).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "strata/version.h"

namespace strata {

// What kind of failure a Status is, for an application that acts on it (retry with a larger
// cap, report a bad file, ask for a newer decoder). The C API returns the same values negated
// (strata_c.h: STRATA_ERROR_*).
enum class ErrorCode : int {
  none = 0,              // success
  corrupt = 1,           // corrupt or truncated data (the file, its JSON, a buffer, the stream)
  unsupported = 2,       // a feature, extension or stream version this decoder does not implement
  memory_limit = 3,      // OpenOptions::max_memory would be exceeded, or an allocation failed
  invalid_argument = 4,  // a bad primitive index, frame, layer, range or null pointer
  io = 5,                // an external buffer could not be read (the BufferLoader failed)
};

// Success, or a code and a message naming what is wrong.
struct Status {
  bool ok = true;
  std::string message;
  ErrorCode code = ErrorCode::none;
  explicit operator bool() const { return ok; }
  static Status failure(std::string m, ErrorCode code) { return Status{false, std::move(m), code}; }
};

// Supplies an external buffer of a .gltf (its uri as written in the JSON, percent-decoded);
// returns false when it cannot. Not called for GLB or data: URIs. Only a relative name that stays
// beside the document reaches it: a URI with a scheme ("file:", "http:"), an empty one, an
// absolute path, a ".." segment or a NUL byte (also percent-encoded, as "%2e%2e/" or "%00") makes
// open fail before the loader is called, as strata's own reader refuses such files. A loader that
// maps names to files should still keep them inside the document's folder (symbolic links).
using BufferLoader = std::function<bool(const std::string& uri, std::vector<uint8_t>* bytes)>;

// One compressed primitive.
struct PrimitiveInfo {
  int mesh = -1;                 // glTF mesh index
  int primitive = -1;            // primitive index within the mesh
  std::string name;              // the mesh's name, if any
  uint32_t vertex_count = 0;     // V (all layers)
  uint32_t triangle_count = 0;   // of the full-resolution connectivity
  uint32_t frame_count = 0;      // F: frame 0 is the base, frame k is target k-1 at weight 1
  uint32_t layer_count = 0;      // L (the glTF vertices of each layer: File::layer_vertex_counts)
  std::vector<uint64_t> layer_bytes;          // bytes a client fetches per layer
  double step = 0;               // quantization step of the stream: position = float(grid * step)
  double error_bound = 0;        // max |decoded - original| per coordinate the encoder guaranteed
  std::vector<float> times;      // presentation time of each frame (seconds)
  // How the primitive's NORMAL morph targets come (spec: "Normals and tangents"): "stored" (the
  // file's own targets), "regenerated" (computed from the decoded positions) or "" (no NORMAL).
  std::string normals;
  bool tangent_targets = false;  // the file stores TANGENT targets
};

// A static per-vertex attribute as stored in glTF (component type and layout of the accessor).
struct Attribute {
  std::string name;          // POSITION is not here (it changes per frame); NORMAL, TEXCOORD_0, ...
  int component_type = 0;    // glTF componentType (5120..5126)
  int components = 0;        // 1..4
  bool normalized = false;
  std::vector<uint8_t> data; // vertex_count * components values, tightly packed, little-endian
};

// Connectivity and static attributes of a primitive, for layers 1..l.
struct StaticMesh {
  uint32_t vertex_count = 0;       // vertices of layers 1..l
  std::vector<uint32_t> indices;   // triangle list over them
  std::vector<Attribute> attributes;
  // For l < L: the original vertex index of each vertex (increasing); empty when l = L.
  std::vector<uint32_t> original_vertex;
};

class FrameDecoder;

// Limits for files from untrusted sources.
struct OpenOptions {
  // Cap (bytes) on the memory opening the file takes beyond its own bytes, and on each
  // FrameDecoder's working memory: a file whose declared counts need more is refused with a
  // message naming the need and the cap. The default (1 GiB) is far above real sequences
  // (a 3030-vertex, 400-frame sequence decodes in 2 MB).
  uint64_t max_memory = uint64_t(1) << 30;
};

class File {
 public:
  File();
  ~File();
  File(File&&) noexcept;
  File& operator=(File&&) noexcept;

  // Opens a .glb or .gltf held in memory (the bytes are copied; `data` is not used after open
  // returns). External buffers of a .gltf come from `loader` (may be empty for self-contained
  // files; a GLB's extra external buffers are not supported). Open reads the JSON, the buffers
  // and each stream header, and checks what they declare (the memory cap included); a primitive's
  // connectivity, layer decomposition and frame 0 are built on its first use (any call below that
  // takes its index, but primitive()), so an open costs little more than parsing, and a
  // primitive whose connectivity or stream turns out inconsistent fails that use, with its code.
  static Status open(const uint8_t* data, size_t size, const BufferLoader& loader, File* out,
                     const OpenOptions& options = {});
  // Same, external buffers from a map uri -> bytes.
  static Status open(const uint8_t* data, size_t size, const std::map<std::string, std::vector<uint8_t>>& buffers,
                     File* out, const OpenOptions& options = {});

  size_t primitive_count() const;
  const PrimitiveInfo& primitive(size_t index) const;

  // Connectivity and static attributes of layers 1..max_layer (0 = all layers).
  Status decode_static(size_t index, uint32_t max_layer, StaticMesh* out) const;

  // The same parts one at a time, into the caller's memory (no StaticMesh made): the triangle
  // list (up to `capacity` indices into `out`, *count = the number there are; out may be null to
  // ask), and the static attribute `name` (up to `capacity` bytes, *bytes = its size, its layout
  // in *layout when not null, layout->data left empty). An unknown name is an invalid_argument.
  Status decode_indices(size_t index, uint32_t max_layer, uint32_t* out, size_t capacity, size_t* count) const;
  Status decode_attribute(size_t index, uint32_t max_layer, const std::string& name, void* out, size_t capacity,
                          size_t* bytes, Attribute* layout = nullptr) const;

  // The glTF vertices of each layer 1..L (a welded point's copies count in its layer; layers 1..l
  // have their sum).
  Status layer_vertex_counts(size_t index, std::vector<uint32_t>* out) const;

  // Frame `frame` of layers 1..max_layer into `out` (3 floats per vertex of those layers), as
  // positions or as deltas to frame 0. The File keeps one streamed decoder per primitive between
  // calls (O(V) memory, times the group size): a call for the frame after the previous one, with
  // the same max_layer, continues from there, so playing k, k+1, ... costs one frame each; any
  // other frame is a FrameDecoder::seek of the kept decoder (at most one key-frame segment;
  // another max_layer starts a new decoder). Threads may call this on one File at once: while one
  // of them uses a primitive's kept decoder the others decode with their own (opened at the frame),
  // so results never depend on timing.
  Status decode_frame(size_t index, uint32_t frame, uint32_t max_layer, bool deltas, float* out) const;

  // Area-weighted vertex normals of one frame's positions (layers 1..max_layer), seams summed
  // over vertices at the same frame-0 position. `positions` and `normals` hold 3 floats per vertex.
  Status compute_normals(size_t index, uint32_t max_layer, const float* positions, float* normals) const;

  // The morph target `name` ("NORMAL" or "TANGENT") of frame `frame` (its target frame - 1; frame
  // 0 gives zeros) for layers 1..max_layer, 3 floats per vertex: the values `strata decode` writes
  // into that target. Stored targets are read from the file (int8 dequantized as glTF defines);
  // regenerated NORMAL targets are n_frame - n_0 of the area-weighted normals of the decoded
  // positions (the normal shown is the static NORMAL plus this delta). Fails when the primitive
  // has no such targets.
  Status decode_target(size_t index, uint32_t frame, uint32_t max_layer, const std::string& name, float* out) const;

  struct Impl;  // opaque (lib/loader)

 private:
  friend class FrameDecoder;
  std::shared_ptr<const Impl> impl_;
};

// Decodes the frames of one primitive in display order with O(V) working memory (times the
// group size of the frame order). The File must outlive the decoder.
class FrameDecoder {
 public:
  FrameDecoder();
  ~FrameDecoder();
  FrameDecoder(FrameDecoder&&) noexcept;
  FrameDecoder& operator=(FrameDecoder&&) noexcept;

  // Frames [first, last) of primitive `index` (last = 0: to the end), layers 1..max_layer
  // (0 = all). deltas: write frame - frame 0 instead of positions.
  Status open(const File& file, size_t index, uint32_t max_layer = 0, bool deltas = false, uint32_t first = 0,
              uint32_t last = 0);

  // Vertices per frame written by next(): those of layers 1..max_layer.
  uint32_t vertex_count() const;

  // Writes the next frame (vertex_count() * 3 floats) and its index; *done = true (and nothing
  // written) after the last frame. stride: bytes from one vertex to the next in `out` (0: 12, tightly
  // packed; at least 12 otherwise), so frames can go straight into an interleaved vertex buffer.
  // After an error the decoder stays failed: every later call returns the same Status.
  Status next(float* out, uint32_t* frame, bool* done, size_t stride = 0);

  // Same, as the stream's integer grid coordinates (position = float(grid * PrimitiveInfo::step));
  // not for a decoder opened with deltas.
  Status next_grid(int32_t* out, uint32_t* frame, bool* done, size_t stride = 0);

  // Makes the next call of next() / next_grid() give frame `frame` (in [first, last) of open),
  // byte-identical to a sequential decode; the frames after it follow. Forward within the
  // key-frame segment being decoded continues from where the decoder is; any other seek restarts
  // at the segment holding `frame` (`strata encode --keyframe N`: at most N frames decoded; a
  // stream without key frames is one segment, so a backward seek there decodes from its start).
  // A frame out of range is an invalid_argument error that leaves the decoder as it was; a
  // decoder that failed stays failed (returns its Status).
  Status seek(uint32_t frame);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace strata
