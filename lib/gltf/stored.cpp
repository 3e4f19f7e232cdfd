// stored_files: the JSON alone is read (from a GLB, its first chunk), then the sizes of the files
// it references.
#include "gltf/stored.h"

#include <filesystem>
#include <fstream>
#include <set>

#include "common/error.h"
#include "gltf/internal.h"
#include "gltf/json_util.h"

namespace strata::gltf {

namespace fs = std::filesystem;
using nlohmann::json;

json read_stored_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  require(bool(in), "cannot open " + path);
  unsigned char header[20] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const size_t got = size_t(in.gcount());
  std::string text;
  if (got == sizeof header && header[0] == 'g' && header[1] == 'l' && header[2] == 'T' && header[3] == 'F') {
    const uint64_t length = uint64_t(header[12]) | uint64_t(header[13]) << 8 | uint64_t(header[14]) << 16 |
                            uint64_t(header[15]) << 24;
    std::error_code ec;
    require(length <= fs::file_size(path, ec) && !ec, path + ": GLB JSON chunk runs past the end of the file");
    text.resize(size_t(length));
    in.read(text.data(), std::streamsize(length));
  } else {
    text.assign(reinterpret_cast<const char*>(header), got);
    text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  json j = json::parse(text, nullptr, false);
  require(!j.is_discarded(), path + ": the glTF JSON does not parse");
  return j;
}

StoredFiles stored_files(const std::string& path) {
  StoredFiles out;
  out.files.push_back(path);
  out.bytes = fs::file_size(path);
  const json root = read_stored_json(path);
  const std::string base_dir = fs::path(path).parent_path().string();
  std::set<fs::path> seen;
  for (const char* array : {"buffers", "images"}) {
    const json* list = detail::member(root, array);
    if (!list || !list->is_array()) continue;
    for (const json& item : *list) {
      const json* uri = detail::member(item, "uri");
      if (!uri || !uri->is_string() || uri->get<std::string>().compare(0, 5, "data:") == 0) continue;
      std::string file;
      try {
        file = detail::local_file(base_dir, uri->get<std::string>(), path);
      } catch (const Error&) {
        continue;  // not a local file: the reader never reads it either
      }
      std::error_code ec;
      if (!fs::is_regular_file(file, ec) || !seen.insert(fs::weakly_canonical(file, ec)).second) continue;
      out.files.push_back(file);
      out.bytes += fs::file_size(file);
    }
  }
  return out;
}

}  // namespace strata::gltf
