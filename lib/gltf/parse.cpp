// Reading a glTF 2.0 document: GLB container or JSON, buffers resolved, everything checked.
#include <cctype>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/internal.h"
#include "gltf/json_util.h"

namespace strata::gltf {

using detail::array_size;
using detail::at;
using detail::get_index;
using detail::get_uint;
using detail::member;
using nlohmann::json;

namespace detail {

std::string uri_decode(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    auto hex = [](char c) {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
      out += char(hex(uri[i + 1]) * 16 + hex(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

std::string join_path(const std::string& dir, const std::string& relative) {
  if (dir.empty()) return relative;
  return (std::filesystem::path(dir) / relative).string();
}

std::string relative_uri_path(const std::string& uri, const std::string& what) {
  // RFC 3986 scheme: a letter, then letters, digits, "+", "-", "." up to the first ":".
  size_t colon = uri.find(':');
  if (colon != std::string::npos && colon > 0 && std::isalpha(static_cast<unsigned char>(uri[0]))) {
    bool scheme = true;
    for (size_t i = 1; i < colon; ++i) {
      const unsigned char c = static_cast<unsigned char>(uri[i]);
      scheme = scheme && (std::isalnum(c) || c == '+' || c == '-' || c == '.');
    }
    require(!scheme, what + ": URI '" + uri + "' has a scheme (only data: URIs and relative file names are read)");
  }
  const std::string decoded = uri_decode(uri);
  require(!decoded.empty(), what + ": empty URI");
  require(decoded.find('\0') == std::string::npos, what + ": URI '" + uri + "' contains a NUL byte");
  const std::filesystem::path relative(decoded);
  require(!relative.has_root_name() && !relative.has_root_directory(),
          what + ": URI '" + uri + "' is an absolute path (only files in the document's folder are read)");
  for (const auto& part : relative)
    require(part != "..", what + ": URI '" + uri + "' leaves the document's folder (\"..\")");
  return decoded;
}

std::string local_file(const std::string& base_dir, const std::string& uri, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string named = join_path(base_dir, relative_uri_path(uri, what));
  std::error_code ec;
  const fs::path folder = fs::canonical(base_dir.empty() ? "." : base_dir, ec);
  require(!ec, what + ": cannot resolve the document's folder '" + base_dir + "': " + ec.message());
  const fs::path file = fs::canonical(named, ec);
  require(!ec, what + ": cannot open " + named + ": " + ec.message());
  const fs::path inside = file.lexically_relative(folder);
  require(!inside.empty() && *inside.begin() != "..",
          what + ": URI '" + uri + "' resolves to " + file.string() +
              ", outside the document's folder (a symbolic link?); only files in that folder are read");
  return file.string();
}

std::vector<uint8_t> read_external(Document& doc, const std::string& uri, const std::string& what, uint64_t max_bytes) {
  SourceFile source;
  // The path is resolved: opening it without following a link closes the gap to a swapped one.
  std::vector<uint8_t> bytes =
      read_regular_file(local_file(doc.base_dir, uri, what), what, &source, /*no_follow=*/true, max_bytes);
  doc.sources.push_back(source);
  return bytes;
}

void check_buffer_views(const Document& doc) {
  const json& root = doc.json;
  size_t n = array_size(root, "bufferViews", doc.name);
  for (size_t i = 0; i < n; ++i) {
    const json& view = root["bufferViews"][i];
    std::string where = doc.name + ": " + at("bufferViews", i);
    require(view.is_object(), where + ": must be an object");
    size_t buffer = get_index(view, "buffer", doc.buffers.size(), where);
    uint64_t offset = get_uint(view, "byteOffset", 0, where);
    uint64_t length = get_uint(view, "byteLength", -1, where);
    require(length >= 1, where + ".byteLength: must be >= 1");
    uint64_t size = doc.buffers[buffer].size();
    require(offset <= size && length <= size - offset,
            where + ": bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) +
                " are outside buffer " + std::to_string(buffer) + " (" + std::to_string(size) + " bytes)");
    if (member(view, "byteStride")) {
      uint64_t stride = get_uint(view, "byteStride", -1, where);
      require(stride >= 4 && stride <= 252 && stride % 4 == 0,
              where + ".byteStride: " + std::to_string(stride) + " is not a multiple of 4 in 4..252");
    }
  }
}

}  // namespace detail

namespace {

const uint32_t kGlbMagic = 0x46546C67;  // "glTF"
const uint32_t kChunkJson = 0x4E4F534A;
const uint32_t kChunkBin = 0x004E4942;

uint32_t read_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

struct Container {
  const uint8_t* json = nullptr;
  size_t json_size = 0;
  const uint8_t* bin = nullptr;  // nullptr: no BIN chunk
  size_t bin_size = 0;
};

Container split_glb(const uint8_t* data, size_t size, const std::string& name) {
  require(size >= 12, name + ": truncated GLB header (" + std::to_string(size) + " bytes)");
  uint32_t version = read_u32(data + 4);
  uint32_t length = read_u32(data + 8);
  require(version == 2, name + ": unsupported GLB version " + std::to_string(version));
  require(length == size, name + ": GLB header says " + std::to_string(length) + " bytes, file has " +
                              std::to_string(size) + (length > size ? " (truncated)" : ""));
  Container c;
  size_t pos = 12;
  int chunk = 0;
  while (pos < size) {
    require(size - pos >= 8, name + ": truncated GLB chunk header at offset " + std::to_string(pos));
    uint32_t chunk_length = read_u32(data + pos);
    uint32_t type = read_u32(data + pos + 4);
    pos += 8;
    require(chunk_length <= size - pos, name + ": GLB chunk " + std::to_string(chunk) + " length " +
                                            std::to_string(chunk_length) + " runs past the end of the file");
    require(chunk_length % 4 == 0, name + ": GLB chunk " + std::to_string(chunk) + " length " +
                                       std::to_string(chunk_length) + " is not a multiple of 4");
    if (chunk == 0) {
      require(type == kChunkJson, name + ": first GLB chunk is not JSON");
      c.json = data + pos;
      c.json_size = chunk_length;
    } else if (chunk == 1 && type == kChunkBin) {
      c.bin = data + pos;
      c.bin_size = chunk_length;
    } else {
      require(type != kChunkJson, name + ": second JSON chunk in GLB");
      require(type != kChunkBin, name + ": BIN chunk in GLB is not the second chunk");
      // Unknown chunk types must be ignored (glTF 2.0, GLB chunks).
    }
    pos += chunk_length;
    ++chunk;
  }
  require(c.json != nullptr, name + ": GLB has no JSON chunk");
  return c;
}

// Resolves every buffer, counting the bytes against the document's memory budget before each
// allocation: a file's buffers may claim far more than the file holds (fallback buffers, external
// files), and the cap covers their sum, not only each one.
void load_buffers(Document& doc, const Container& container, uint64_t input_bytes, bool external_files,
                  MemoryBudget& budget) {
  const json& root = doc.json;
  size_t n = array_size(root, "buffers", doc.name);
  doc.buffers.resize(n);
  uint64_t total = input_bytes;
  std::vector<size_t> fallbacks;
  for (size_t i = 0; i < n; ++i) {
    const json& buffer = root["buffers"][i];
    std::string where = doc.name + ": " + at("buffers", i);
    require(buffer.is_object(), where + ": must be an object");
    uint64_t length = get_uint(buffer, "byteLength", -1, where);
    require(length >= 1, where + ".byteLength: must be >= 1");
    const json* uri = member(buffer, "uri");
    std::vector<uint8_t> bytes;
    if (uri) {
      require(uri->is_string(), where + ".uri: must be a string");
      const std::string& u = uri->get_ref<const std::string&>();
      if (u.compare(0, 5, "data:") == 0) {
        size_t comma = u.find(',');
        require(comma != std::string::npos && u.rfind(";base64", comma) != std::string::npos,
                where + ": data: URI is not base64");
        budget.take((u.size() - comma) / 4 * 3, "buffers");
        bytes = detail::base64_decode(u, comma + 1, where);
      } else {
        require(external_files, where + ": external buffer '" + u + "' (only data: URIs and the GLB BIN chunk are read here)");
        bytes = detail::read_external(doc, u, where, budget.left());
        budget.take(bytes.size(), "buffers");
      }
      total += bytes.size();
    } else if (i == 0 && container.bin) {
      budget.take(container.bin_size, "buffers");
      bytes.assign(container.bin, container.bin + container.bin_size);
      require(bytes.size() >= length && bytes.size() - length < 4,
              where + ": byteLength " + std::to_string(length) + " does not match the GLB BIN chunk (" +
                  std::to_string(bytes.size()) + " bytes)");
    } else {
      const json* ext = member(buffer, "extensions");
      const json* meshopt = ext ? member(*ext, "EXT_meshopt_compression") : nullptr;
      require(meshopt != nullptr, where + ": has no uri and no data (missing buffer)");
      fallbacks.push_back(i);  // filled by the meshopt decoder; allocated below, once bounded
      continue;
    }
    require(bytes.size() >= length, where + ": has " + std::to_string(bytes.size()) + " bytes, byteLength says " +
                                        std::to_string(length) + " (missing data)");
    bytes.resize(size_t(length));
    doc.buffers[i] = std::move(bytes);
  }
  // A fallback buffer is only a placeholder for decompressed data; meshopt expands at most ~64:1,
  // so a claimed length far beyond that is a corrupt file, not a reason to allocate.
  for (size_t i : fallbacks) {
    uint64_t length = root["buffers"][i]["byteLength"].get<uint64_t>();
    require(length <= 64 * total + 65536, doc.name + ": " + at("buffers", i) + ".byteLength " +
                                              std::to_string(length) + " is implausibly large for its compressed data");
    budget.take(length, "buffers (EXT_meshopt_compression fallbacks)");
    doc.buffers[i].assign(size_t(length), 0);
  }
}

void check_accessors(const Document& doc) {
  size_t n = array_size(doc.json, "accessors", doc.name);
  for (size_t i = 0; i < n; ++i) accessor_info(doc, int(i));
}

}  // namespace

Document parse_document(const uint8_t* data, size_t size, const std::string& base_dir, const std::string& name,
                        bool external_files, uint64_t max_memory) {
  Document doc;
  doc.name = name;
  doc.base_dir = base_dir;
  doc.max_memory = max_memory;
  Container container;
  if (size >= 4 && read_u32(data) == kGlbMagic) {
    container = split_glb(data, size, name);
  } else {
    container.json = data;
    container.json_size = size;
  }
  MemoryBudget budget(max_memory);
  doc.json = detail::parse_json(container.json, container.json_size, name, budget);
  require(doc.json.is_object(), name + ": the glTF JSON is not an object");
  const json* asset = member(doc.json, "asset");
  require(asset && asset->is_object(), name + ": missing asset object (not a glTF file?)");
  const json* version = member(*asset, "version");
  require(version && version->is_string() && version->get<std::string>().compare(0, 2, "2.") == 0,
          name + ": asset.version is not 2.x");
  load_buffers(doc, container, size, external_files, budget);
  detail::check_buffer_views(doc);
  detail::decode_meshopt(doc);
  detail::decode_draco(doc, budget);
  check_accessors(doc);
  return doc;
}

namespace {

// A file named .glb that does not start with the GLB magic (and is not JSON either, which glTF
// readers detect by content): say so, rather than report the JSON parse error of binary or text.
void check_glb_magic(const std::string& path, const std::vector<uint8_t>& data) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (extension != ".glb" || (data.size() >= 4 && read_u32(data.data()) == kGlbMagic)) return;
  size_t first = 0;
  while (first < data.size() && std::isspace(data[first])) ++first;
  require(first < data.size() && data[first] == '{', path + ": not a GLB file (no glTF magic)");
}

}  // namespace

Document read_document(const std::string& path, uint64_t max_memory) {
  SourceFile input;
  std::vector<uint8_t> data = read_regular_file(path, path, &input, /*no_follow=*/false, max_memory);
  check_glb_magic(path, data);
  std::string dir = std::filesystem::path(path).parent_path().string();
  Document doc = parse_document(data.data(), data.size(), dir, path, true, max_memory);
  doc.sources.insert(doc.sources.begin(), input);
  return doc;
}

}  // namespace strata::gltf
