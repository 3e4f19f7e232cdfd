// Draco decoding with the Draco 1.5.5 workaround, shared by the glTF reader and the container.
#pragma once

#include <draco/mesh/mesh.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace strata::gltf {

// Decodes a Draco mesh from [data, data + size). Draco 1.5.5 refuses sequential compressed
// connectivity unless 3 bytes per face follow it (draco #1013, fixed in 1.5.7); a valid stream
// never reads past its end, so a copy padded with index_count + 64 zero bytes is decoded.
// index_count is the primitive's index count (0 when unknown: no padding); it is capped at 64 per
// input byte, more than any Draco mesh codes. Throws Error naming `where` on failure.
std::unique_ptr<draco::Mesh> decode_draco_mesh(const uint8_t* data, size_t size, uint64_t index_count,
                                               const std::string& where);

}  // namespace strata::gltf
