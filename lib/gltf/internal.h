// Functions shared between the gltf module's source files (not part of its interface).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gltf/document.h"

namespace strata::gltf::detail {

// parse.cpp: checks every bufferView against its buffer (offset, length, byteStride).
void check_buffer_views(const Document& document);

// meshopt.cpp: decodes EXT_meshopt_compression bufferViews into their fallback buffers and
// removes the extension from the document.
void decode_meshopt(Document& document);

// draco.cpp: replaces every KHR_draco_mesh_compression primitive by plain accessors, taking the
// decoded data's bytes from the budget before each primitive's data is made.
void decode_draco(Document& document, MemoryBudget& budget);

// base64.cpp
std::vector<uint8_t> base64_decode(const std::string& text, size_t begin, const std::string& what);
std::string base64_encode(const uint8_t* data, size_t size);

// Percent-decoding of a URI (glTF URIs are RFC 3986; file names with spaces arrive as %20).
std::string uri_decode(const std::string& uri);

// Reads a whole file; throws Error naming `what` when it cannot.
std::vector<uint8_t> read_file(const std::string& path, const std::string& what);

std::string join_path(const std::string& dir, const std::string& relative);

// The file an external URI (buffer or image) names, resolved against the document's folder.
// Only relative references that stay inside that folder are accepted: a URI with a scheme
// ("file:", "http:", ...), an absolute path, a ".." segment or a NUL byte is an Error naming
// `what`, thrown before the file system is touched, so a downloaded .gltf cannot make strata
// read (and embed into its output) a file elsewhere on the machine. Symbolic links inside the
// folder are followed as they are.
std::string local_file(const std::string& base_dir, const std::string& uri, const std::string& what);

}  // namespace strata::gltf::detail
