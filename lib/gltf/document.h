// The glTF document model: the whole JSON kept verbatim plus the resolved bytes of every buffer.
//
// Nothing is converted into a typed model, so everything strata does not understand (materials,
// skins, extras, unknown extensions, empty objects, 64-bit integers) survives a read/write round
// trip exactly. Modules that need geometry read it through accessor.h and sequence.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/files.h"
#include "codec/codec.h"

namespace strata::gltf {

struct Document {
  nlohmann::json json;
  // buffers[i] holds the bytes of json["buffers"][i] (GLB BIN chunk, data: URI or external file).
  // A buffer without a source (e.g. a meshopt fallback) is zero-filled to its byteLength.
  std::vector<std::vector<uint8_t>> buffers;
  // Name of the input, used in every error message (usually the file path).
  std::string name;
  // Directory that relative URIs (external images) are resolved against; empty = current dir.
  std::string base_dir;
  // The files the document was read from: the input, then each external buffer (by identity, so
  // write_document can refuse an output that would replace one of them).
  std::vector<SourceFile> sources;
  // Compression extensions decoded (and removed) on read, e.g. "KHR_draco_mesh_compression".
  std::vector<std::string> decoded_extensions;
  // Every KHR_draco_mesh_compression primitive decoded on read: where it was and how many bytes
  // its Draco bufferView held (its indices and attributes now have plain bufferViews).
  struct DracoPrimitive {
    size_t mesh = 0, primitive = 0;
    uint64_t bytes = 0;
    bool vertex_map = false;  // points mapped to glTF vertices (STRATA_morph_compression edgebreaker)
  };
  std::vector<DracoPrimitive> draco_primitives;
  // The memory cap the document was read with. An accessor without a bufferView (zeros, perhaps
  // sparse) holds no bytes in the file, yet reading it allocates them: it may describe at most
  // this many bytes. (A one-hot weights animation is frames x targets zeros, quadratic in the
  // frame count, so no bound taken from the file's size would admit every legitimate file.)
  uint64_t max_memory = kDefaultMaxMemory;
};

// Reads a .glb or .gltf file (detected by the GLB magic, not by the file extension).
// Compressed geometry is decoded on read, so the returned document is plain glTF:
// KHR_draco_mesh_compression primitives get ordinary accessors (Draco point order kept) and
// EXT_meshopt_compression bufferViews are decompressed into their fallback buffers; both extensions
// are then removed from the document. Throws Error naming the file on any malformed input.
// max_memory caps the sum of what reading allocates beyond the file's own bytes: the parsed JSON
// (estimated while parsing; nesting deeper than detail::kMaxJsonDepth = 512 is refused), every
// buffer (GLB BIN copy, data: URIs, external files, meshopt fallbacks) and the Draco-decoded data.
Document read_document(const std::string& path, uint64_t max_memory = kDefaultMaxMemory);

// Same from memory. base_dir resolves external .bin and image URIs; name is used in messages.
// external_files = false: the file system is never touched, and a buffer whose URI is not a data:
// URI is an error (for bytes from an untrusted source, e.g. the loader API: a URI such as
// "/etc/passwd" must not pull a local file into the document).
Document parse_document(const uint8_t* data, size_t size, const std::string& base_dir, const std::string& name,
                        bool external_files = true, uint64_t max_memory = kDefaultMaxMemory);

struct WriteOptions {
  // .gltf output only: embed the buffer as a base64 data: URI instead of writing a .bin beside it.
  bool embed_buffers = false;
  // JSON paths (with "*" for any array index or object key) whose integer values are bufferView
  // indices, in addition to default_buffer_view_paths(). Extensions that reference bufferViews
  // register them here so the repack keeps and renumbers their bufferViews.
  std::vector<std::string> buffer_view_paths;
};

// The built-in bufferView reference paths: accessors (and their sparse parts), images, and
// KHR_draco_mesh_compression / STRATA_morph_compression on primitives.
const std::vector<std::string>& default_buffer_view_paths();

// A compression request: a bufferView whose extensions.EXT_meshopt_compression object has no
// "buffer" yet, only "byteStride" (a multiple of 4 that divides the view's byteLength) and
// optionally "filter" (QUATERNION, EXPONENTIAL). The document's bytes stay the decoded data; the
// writer codes the view with meshoptimizer (ATTRIBUTES mode) when that is smaller, using the filter
// only if it gives the bytes back exactly, and moves the view into a fallback buffer without data
// (the extension's rules); otherwise the request is dropped and the view written as it is.
inline constexpr const char* kMeshoptName = "EXT_meshopt_compression";

// Writes .glb or .gltf (by the extension of path; .gltf gets "<stem>.bin" beside it unless
// embedded). Before writing, the buffers are repacked: only referenced bufferViews are kept, their
// bytes copied into one buffer (4-byte aligned, or to byteStride's alignment), and renumbered;
// views with a compression request are coded, their bytes in the same buffer, the views
// themselves in a second buffer (the fallback, no data) declared as the extension requires.
// External images are embedded into the GLB, or copied beside a .gltf written elsewhere.
// Every file (.glb, or .gltf + .bin + copied images) is written to a temporary beside it and all
// are renamed only when all are complete (OutputFiles). A target that is one of document.sources
// or an image the document references (by identity: also through "./", symlinks or hard links)
// is refused before anything is written. Returns the files written and their sizes.
std::vector<WrittenFile> write_document(const Document& document, const std::string& path, const WriteOptions& options = {});

// The repack step of write_document on its own: returns the document with one buffer holding only
// the referenced bufferViews (also useful to measure sizes).
Document repack(const Document& document, const WriteOptions& options = {});

}  // namespace strata::gltf
