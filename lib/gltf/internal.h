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

// draco.cpp: replaces every KHR_draco_mesh_compression primitive by plain accessors.
void decode_draco(Document& document);

// base64.cpp
std::vector<uint8_t> base64_decode(const std::string& text, size_t begin, const std::string& what);
std::string base64_encode(const uint8_t* data, size_t size);

// Percent-decoding of a URI (glTF URIs are RFC 3986; file names with spaces arrive as %20).
std::string uri_decode(const std::string& uri);

// Reads a whole file; throws Error naming `what` when it cannot.
std::vector<uint8_t> read_file(const std::string& path, const std::string& what);

std::string join_path(const std::string& dir, const std::string& relative);

}  // namespace strata::gltf::detail
