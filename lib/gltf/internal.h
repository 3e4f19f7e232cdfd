// Functions shared between the gltf module's source files (not part of its interface).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gltf/document.h"

namespace strata::gltf::detail {

// parse.cpp: checks every bufferView against its buffer (offset, length, byteStride).
void check_buffer_views(const Document& document);

// meshopt.cpp: decodes EXT_meshopt_compression bufferViews into their fallback buffers and
// removes the extension from the document.
void decode_meshopt(Document& document);

// meshopt.cpp: the EXT_meshopt_compression ATTRIBUTES coding of a bufferView's `size` bytes as
// `request` (a compression request, document.h) asks: its filter is used only when the filter
// gives the bytes back exactly (else it is erased from the request); mode and count are filled in.
// Nothing when the request cannot be met or the coding would not be smaller.
std::optional<std::vector<uint8_t>> encode_meshopt(const uint8_t* data, size_t size, nlohmann::json& request);

// draco.cpp: replaces every KHR_draco_mesh_compression primitive by plain accessors, taking the
// decoded data's bytes from the budget before each primitive's data is made.
void decode_draco(Document& document, MemoryBudget& budget);

// base64.cpp
std::vector<uint8_t> base64_decode(const std::string& text, size_t begin, const std::string& what);
std::string base64_encode(const uint8_t* data, size_t size);

// Percent-decoding of a URI (glTF URIs are RFC 3986; file names with spaces arrive as %20).
std::string uri_decode(const std::string& uri);

std::string join_path(const std::string& dir, const std::string& relative);

// The file name an external URI (buffer or image) gives, relative to the document's folder. Only
// relative references that stay inside that folder are accepted: a URI with a scheme ("file:",
// "http:", ...), an empty one, an absolute path, a ".." segment or a NUL byte (also when
// percent-encoded, as in "%2e%2e/") is an Error naming `what`. Pure: the file system is not
// touched, so the loader applies the same rule before it asks the application for a buffer.
std::string relative_uri_path(const std::string& uri, const std::string& what);

// The file an external URI names, resolved (symbolic links followed) against the document's
// folder: relative_uri_path's rule, and then the resolved file must still be inside the folder (a
// link in the folder to /etc/passwd is an Error; a link to another file in the folder is fine).
std::string local_file(const std::string& base_dir, const std::string& uri, const std::string& what);

// Reads the regular file an external URI names (local_file) and records it in doc.sources.
std::vector<uint8_t> read_external(Document& doc, const std::string& uri, const std::string& what,
                                   uint64_t max_bytes = UINT64_MAX);

}  // namespace strata::gltf::detail
