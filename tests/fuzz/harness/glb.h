// A glTF input as its two parts, JSON text and (GLB only) the BIN chunk, and back: the framing the
// structure-aware mutator (gltf_mutator.cpp) keeps intact while it edits the JSON, and the
// in-memory GLB the cli entry point writes where `strata encode` / `decode` write a file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace strata_fuzz {

struct GltfParts {
  std::string json;          // the JSON chunk (GLB) or the whole input (.gltf)
  std::vector<uint8_t> bin;  // the BIN chunk; empty when there is none
  bool glb = false;
};

// False when the input starts with the GLB magic but its framing (header, chunk lengths) is
// broken; any input without the magic is taken as .gltf JSON text (not checked here).
bool split_gltf(const uint8_t* data, size_t size, GltfParts& parts);

// GLB 2.0 (JSON padded with spaces, BIN with zeros) when parts.glb, else the JSON text.
std::vector<uint8_t> join_gltf(const GltfParts& parts);

}  // namespace strata_fuzz
