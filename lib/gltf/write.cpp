// Writing: repacking the buffers, embedding or copying external images, GLB/.gltf output via a
// temporary file that is renamed when complete.
#include <cctype>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/internal.h"
#include "gltf/json_util.h"

namespace strata::gltf {

using detail::array_size;
using detail::split_path;
using detail::walk;
using detail::member;
using nlohmann::json;
namespace fs = std::filesystem;

const std::vector<std::string>& default_buffer_view_paths() {
  static const std::vector<std::string> paths = {
      "/accessors/*/bufferView",
      "/accessors/*/sparse/indices/bufferView",
      "/accessors/*/sparse/values/bufferView",
      "/images/*/bufferView",
      "/meshes/*/primitives/*/extensions/KHR_draco_mesh_compression/bufferView",
      "/meshes/*/primitives/*/extensions/STRATA_morph_compression/bufferView",
      "/meshes/*/primitives/*/extensions/STRATA_morph_compression/bufferViews",
  };
  return paths;
}

namespace {

std::vector<std::vector<std::string>> all_paths(const WriteOptions& options) {
  std::vector<std::vector<std::string>> out;
  for (const std::string& p : default_buffer_view_paths()) out.push_back(split_path(p));
  for (const std::string& p : options.buffer_view_paths) out.push_back(split_path(p));
  return out;
}

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string mime_of(const std::string& uri) {
  std::string e = lower_extension(uri);
  if (e == ".png") return "image/png";
  if (e == ".jpg" || e == ".jpeg") return "image/jpeg";
  if (e == ".webp") return "image/webp";
  if (e == ".ktx2") return "image/ktx2";
  return "";
}

bool is_external_uri(const json& image) {
  const json* uri = member(image, "uri");
  return uri && uri->is_string() && uri->get<std::string>().compare(0, 5, "data:") != 0;
}

// The existing files the document's external images name: outputs must not replace them either.
// (Every URI is joined as it is, also those local_file refuses: protecting more is harmless.)
void add_image_sources(const Document& doc, std::vector<SourceFile>& sources) {
  size_t n = array_size(doc.json, "images", doc.name);
  for (size_t i = 0; i < n; ++i) {
    const json& image = doc.json["images"][i];
    if (!is_external_uri(image)) continue;
    const std::string file = detail::join_path(doc.base_dir, detail::uri_decode(image["uri"].get<std::string>()));
    if (const std::optional<FileId> id = file_id(file)) sources.push_back(SourceFile{file, *id, 0});
  }
}

// GLB output: external images go into the binary chunk, so the file stands alone.
void embed_images(Document& doc) {
  size_t n = array_size(doc.json, "images", doc.name);
  for (size_t i = 0; i < n; ++i) {
    json& image = doc.json["images"][i];
    if (!is_external_uri(image)) continue;
    std::string uri = image["uri"].get<std::string>();
    std::string mime = mime_of(uri);
    if (mime.empty()) continue;  // unknown type: copied beside the file instead (copy_images)
    const std::string where = doc.name + ": images[" + std::to_string(i) + "]";
    std::vector<uint8_t> bytes = detail::read_external(doc, uri, where);
    require(!bytes.empty(), where + ": empty image file");
    int view = add_buffer_view(doc, bytes.data(), bytes.size(), 0);
    image.erase("uri");
    image["bufferView"] = view;
    image["mimeType"] = mime;
  }
}

// .gltf output in another directory: copy the external images it still references.
void copy_images(Document& doc, const std::string& out_dir, OutputFiles& out) {
  size_t n = array_size(doc.json, "images", doc.name);
  fs::path from = doc.base_dir.empty() ? fs::path(".") : fs::path(doc.base_dir);
  fs::path to = out_dir.empty() ? fs::path(".") : fs::path(out_dir);
  std::error_code ec;
  if (fs::equivalent(from, to, ec)) return;
  for (size_t i = 0; i < n; ++i) {
    const json& image = doc.json["images"][i];
    if (!is_external_uri(image)) continue;
    const std::string uri = image["uri"].get<std::string>();
    // read_external refuses "..", absolute paths and links out of the folder, and reads only
    // regular files; the copy gets the name the URI gives, below the output's folder.
    const std::vector<uint8_t> bytes = detail::read_external(doc, uri, doc.name + ": images[" + std::to_string(i) + "]");
    const fs::path target = to / fs::path(detail::uri_decode(uri));
    fs::create_directories(target.parent_path(), ec);
    out.write(target.string(), {bytes});
  }
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

// A file name as a URI reference: RFC 3986 unreserved characters stay, the rest is %-escaped.
std::string uri_encode(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += char(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace

Document repack(const Document& document, const WriteOptions& options) {
  Document doc = document;
  json& root = doc.json;
  size_t views = array_size(root, "bufferViews", doc.name);
  auto paths = all_paths(options);
  std::vector<bool> used(views, false);
  for (const auto& parts : paths)
    walk(root, parts, 0, [&](json& value) {
      require(detail::is_index(value) && value.get<uint64_t>() < views,
              doc.name + ": reference to bufferView " + value.dump() + " out of range");
      used[value.get<size_t>()] = true;
    });
  detail::check_buffer_views(doc);

  std::vector<uint8_t> packed;
  uint64_t fallback_bytes = 0;  // buffer 1: the uncompressed layout of the meshopt-coded views
  std::vector<int64_t> renumber(views, -1);
  json new_views = json::array();
  for (size_t i = 0; i < views; ++i) {
    if (!used[i]) continue;
    json view = root["bufferViews"][i];
    size_t buffer = view["buffer"].get<size_t>();
    size_t offset = view.contains("byteOffset") ? view["byteOffset"].get<size_t>() : 0;
    size_t length = view["byteLength"].get<size_t>();
    // 4-byte alignment satisfies every component type and any byteStride (a multiple of 4).
    packed.resize((packed.size() + 3) / 4 * 4, 0);
    const uint8_t* src = doc.buffers[buffer].data() + offset;
    json* request = nullptr;
    if (auto e = view.find("extensions"); e != view.end() && e->is_object())
      if (auto r = e->find(kMeshoptName); r != e->end() && r->is_object()) request = &*r;
    std::optional<std::vector<uint8_t>> coded;
    if (request && !member(*request, "buffer")) {
      coded = detail::encode_meshopt(src, length, *request);
      if (!coded) detail::remove_extension_object(view, kMeshoptName);
    }
    if (coded) {
      (*request)["buffer"] = 0;
      (*request)["byteOffset"] = packed.size();
      (*request)["byteLength"] = coded->size();
      packed.insert(packed.end(), coded->begin(), coded->end());
      view["buffer"] = 1;
      view["byteOffset"] = fallback_bytes;
      fallback_bytes += (length + 3) / 4 * 4;
    } else {
      view["buffer"] = 0;
      view["byteOffset"] = packed.size();
      packed.insert(packed.end(), src, src + length);
    }
    renumber[i] = int64_t(new_views.size());
    new_views.push_back(view);
  }
  for (const auto& parts : paths) walk(root, parts, 0, [&](json& value) { value = renumber[value.get<size_t>()]; });

  doc.buffers.clear();
  if (new_views.empty()) {
    root.erase("bufferViews");
    root.erase("buffers");
  } else {
    root["bufferViews"] = new_views;
    json buffer = {{"byteLength", packed.size()}};
    root["buffers"] = json::array({buffer});
    doc.buffers.push_back(std::move(packed));
  }
  if (fallback_bytes > 0) {
    // The extension's fallback: a buffer without data, so the extension must be required.
    root["buffers"].push_back({{"byteLength", fallback_bytes}, {"extensions", {{kMeshoptName, {{"fallback", true}}}}}});
    doc.buffers.emplace_back(fallback_bytes, 0);
    for (const char* list : {"extensionsUsed", "extensionsRequired"})
      if (!detail::has_extension_declared(root, list, kMeshoptName)) root[list].push_back(kMeshoptName);
  }
  return doc;
}

std::vector<WrittenFile> write_document(const Document& document, const std::string& path, const WriteOptions& options) {
  std::string ext = lower_extension(path);
  require(ext == ".glb" || ext == ".gltf", path + ": output must end in .glb or .gltf");
  bool glb = ext == ".glb";
  Document doc = document;
  // Every file the document was read from or references, before anything is read or written.
  std::vector<SourceFile> sources = doc.sources;
  add_image_sources(doc, sources);
  OutputFiles out(std::move(sources));
  if (glb) embed_images(doc);
  doc = repack(doc, options);
  fs::path out_path(path);
  if (glb) {
    std::string text = doc.json.dump();
    std::vector<uint8_t> json_chunk(text.begin(), text.end());
    json_chunk.resize((json_chunk.size() + 3) / 4 * 4, ' ');
    std::vector<uint8_t> bin = doc.buffers.empty() ? std::vector<uint8_t>() : doc.buffers[0];
    bin.resize((bin.size() + 3) / 4 * 4, 0);
    uint64_t total = 12 + 8 + uint64_t(json_chunk.size()) + (bin.empty() ? 0 : 8 + uint64_t(bin.size()));
    require(total <= 0xffffffffu, path + ": " + std::to_string(total) +
                                      " bytes is over the 4 GiB GLB limit; write .gltf instead");
    std::vector<uint8_t> header;
    put_u32(header, 0x46546C67);
    put_u32(header, 2);
    put_u32(header, uint32_t(total));
    put_u32(header, uint32_t(json_chunk.size()));
    put_u32(header, 0x4E4F534A);
    std::vector<uint8_t> bin_header;
    if (!bin.empty()) {
      put_u32(bin_header, uint32_t(bin.size()));
      put_u32(bin_header, 0x004E4942);
    }
    out.write(path, {header, json_chunk, bin_header, bin});
  } else {
    copy_images(doc, out_path.parent_path().string(), out);
    if (!doc.buffers.empty()) {
      if (options.embed_buffers) {
        doc.json["buffers"][0]["uri"] = "data:application/octet-stream;base64," +
                                        detail::base64_encode(doc.buffers[0].data(), doc.buffers[0].size());
      } else {
        // The sidecar is named after the output; if that name is a file of the input, write()
        // refuses it (the user picks another output name) rather than silently renaming it.
        std::string bin_name = out_path.stem().string() + ".bin";
        doc.json["buffers"][0]["uri"] = uri_encode(bin_name);
        out.write((out_path.parent_path() / bin_name).string(), {doc.buffers[0]});
      }
    }
    std::string text = doc.json.dump(1);
    text += '\n';
    out.write(path, {text});
  }
  // The .gltf is written last, so it is renamed after the files it references.
  return out.commit();
}

}  // namespace strata::gltf
