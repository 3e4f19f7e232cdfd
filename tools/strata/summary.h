// Pieces of the one-line summaries encode and decode print.
#pragma once

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace strata::cli {

// "a.gltf + a.bin + texture.png": a file and the files beside it (first the file itself).
inline std::string file_list(const std::vector<std::string>& files) {
  std::string out = files[0];
  const size_t extra = files.size() - 1;
  if (extra > 3) return out + " + " + std::to_string(extra) + " files";
  for (size_t i = 1; i < files.size(); ++i) out += " + " + std::filesystem::path(files[i]).filename().string();
  return out;
}

inline std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace strata::cli
