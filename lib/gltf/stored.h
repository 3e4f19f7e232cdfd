// What a glTF file occupies on disk: the .glb/.gltf and the external files it references. For
// byte accounting that counts an input and an output the same way (strata encode's summary).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace strata::gltf {

// The JSON as stored: the GLB JSON chunk or the .gltf text (only those bytes are read). Throws
// Error naming the file when it cannot be read or the JSON does not parse.
nlohmann::json read_stored_json(const std::string& path);

struct StoredFiles {
  std::vector<std::string> files;  // the file itself first, then each external buffer and image once
  uint64_t bytes = 0;              // their total size
};

// The file plus every external buffer and image its URIs name, resolved as the reader resolves
// them (relative, inside the file's folder). data: URIs are inside the file already; URIs the
// reader refuses (schemes, "..", absolute paths) or that name no file count nothing.
StoredFiles stored_files(const std::string& path);

}  // namespace strata::gltf
