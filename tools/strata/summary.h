// Pieces of the one-line summaries encode and decode print.
#pragma once

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>

#include "gltf/stored.h"

namespace strata::cli {

// "a.gltf + a.bin + texture.png": the file and what it references (names as the URIs give them).
inline std::string file_list(const gltf::StoredFiles& stored) {
  std::string out = stored.files[0];
  const size_t extra = stored.files.size() - 1;
  if (extra > 3) return out + " + " + std::to_string(extra) + " files";
  for (size_t i = 1; i < stored.files.size(); ++i) out += " + " + std::filesystem::path(stored.files[i]).filename().string();
  return out;
}

inline std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace strata::cli
