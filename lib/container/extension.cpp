// The extension object on a primitive: reading and checking it (every index, length and count
// against the document and the stream header before anything is decoded).
#include <algorithm>
#include <cstdint>

#include "common/error.h"
#include "container/container.h"
#include "container/internal.h"
#include "gltf/accessor.h"
#include "gltf/json_util.h"

namespace strata::container {

using detail::json;

namespace detail {

namespace {

void check_informative(const json& ext, const char* key, uint64_t expected, const std::string& where) {
  if (!ext.contains(key)) return;
  const json& v = ext[key];
  require(v.is_number_integer() && v.get<int64_t>() >= 0 && v.get<uint64_t>() == expected,
          where + "." + key + ": " + v.dump() + " does not match the stream header (" + std::to_string(expected) + ")");
}

}  // namespace

bool stores_normals(const json& ext) {
  const json* n = gltf::detail::member(ext, "normals");
  return n && *n == "stored";
}

ParsedExtension parse_extension(const gltf::Document& doc, const json& ext, const std::string& where) {
  require(ext.is_object(), where + ": must be an object");
  require(ext.contains("header"), where + ".header: missing");
  require(ext.contains("layers") && ext["layers"].is_array(), where + ".layers: missing or not an array");
  ParsedExtension p;
  auto [data, size] = view_bytes(doc, ext["header"], where + ".header");
  p.header_view = {data, size};
  std::vector<uint64_t> sizes;
  try {
    p.header = parse_header(data, size, &p.header_size, &sizes);
  } catch (const Error& e) {
    throw e.prefixed(where + ".header: ");
  }
  require(p.header_size == size, where + ".header: bufferView holds " + std::to_string(size) +
                                     " bytes, the stream header " + std::to_string(p.header_size));
  const json& layers = ext["layers"];
  require(layers.size() == p.header.layer_count,
          where + ".layers: " + std::to_string(layers.size()) + " bufferViews, the stream header says " +
              std::to_string(p.header.layer_count) + " layers");
  for (size_t l = 0; l < layers.size(); ++l) {
    std::string lw = where + ".layers[" + std::to_string(l) + "]";
    auto [chunk, length] = view_bytes(doc, layers[l], lw);
    require(length == sizes[l], lw + ": bufferView holds " + std::to_string(length) + " bytes, the stream header says " +
                                    std::to_string(sizes[l]));
    p.chunks.push_back({chunk, length});
  }
  p.chunk_sizes = sizes;
  check_informative(ext, "frameCount", p.header.frame_count, where);
  check_informative(ext, "vertexCount", p.header.vertex_count, where);
  check_informative(ext, "layerCount", p.header.layer_count, where);
  if (ext.contains("normals")) {
    const json& n = ext["normals"];
    require(n == "stored" || n == "regenerated", where + ".normals: must be \"stored\" or \"regenerated\"");
    p.stored_normals = stores_normals(ext);
  }
  if (ext.contains("dracoVertexMap")) {
    // The glTF reader has already applied the map (gltf/draco.cpp); here it is only checked.
    const json& m = ext["dracoVertexMap"];
    require(m.is_number_integer() && m.get<int64_t>() >= 0, where + ".dracoVertexMap: must be a Draco attribute id");
    p.vertex_map = true;
  }
  if (ext.contains("weldMap")) {
    auto [map, length] = view_bytes(doc, ext["weldMap"], where + ".weldMap");
    p.weld_map = ChunkView{map, length};
  }
  return p;
}

// The POSITION accessor of a primitive and its glTF vertex count.
std::pair<int, uint64_t> position_accessor(const gltf::Document& doc, const json& prim, const std::string& where) {
  const json* attributes = gltf::detail::member(prim, "attributes");
  require(attributes && attributes->is_object(), where + ": has no attributes");
  const size_t accessors = gltf::detail::array_size(doc.json, "accessors", doc.name);
  const int position = int(gltf::detail::get_index(*attributes, "POSITION", accessors, where + ".attributes"));
  const gltf::AccessorInfo info = gltf::accessor_info(doc, position);
  require(info.components == 3, where + ": POSITION is not VEC3");
  return {position, info.count};
}

Weld primitive_weld(const ParsedExtension& p, uint64_t vertex_count, const std::string& where) {
  if (!p.weld_map) {
    require(vertex_count == p.header.vertex_count, where + ": POSITION has " + std::to_string(vertex_count) +
                                                       " elements, the stream " + std::to_string(p.header.vertex_count) +
                                                       " vertices (and there is no weldMap)");
    return identity_weld(p.header.vertex_count);
  }
  require(vertex_count < 0xffffffffu, where + ": too many vertices");
  return parse_weld_map(p.weld_map->data, p.weld_map->size, uint32_t(vertex_count), p.header.vertex_count,
                        where + ".weldMap");
}

}  // namespace detail

bool is_compressed(const gltf::Document& document) {
  const json& root = document.json;
  for (const char* key : {"extensionsUsed", "extensionsRequired"})
    if (root.contains(key) && root[key].is_array())
      for (const json& e : root[key])
        if (e.is_string() && e.get<std::string>() == kExtensionName) return true;
  return false;
}

gltf::WriteOptions write_options() {
  gltf::WriteOptions o;
  o.buffer_view_paths = {"/meshes/*/primitives/*/extensions/STRATA_morph_compression/header",
                         "/meshes/*/primitives/*/extensions/STRATA_morph_compression/layers",
                         "/meshes/*/primitives/*/extensions/STRATA_morph_compression/weldMap"};
  return o;
}

namespace {

// Where some of a stream's bytes are in memory (the document's buffers), and whose they are.
struct StreamBytes {
  uintptr_t begin = 0, end = 0;
  size_t primitive = 0;  // index into list_compressed's result
};

// Refuses stream bufferViews (of one primitive or of two) that share bytes.
void check_streams_disjoint(std::vector<StreamBytes> ranges, const std::vector<CompressedInfo>& primitives,
                            const std::string& name) {
  std::sort(ranges.begin(), ranges.end(), [](const StreamBytes& a, const StreamBytes& b) { return a.begin < b.begin; });
  auto label = [&](size_t k) {
    return "meshes[" + std::to_string(primitives[k].mesh) + "].primitives[" + std::to_string(primitives[k].primitive) + "]";
  };
  for (size_t i = 1, furthest = 0; i < ranges.size(); ++i) {
    const StreamBytes &a = ranges[furthest], &b = ranges[i];  // a: the earlier range that ends last
    if (b.begin < a.end)
      throw Error(name + ": the streams of " + label(a.primitive) + " and " + label(b.primitive) +
                  " share bytes (each " + kExtensionName + " bufferView has bytes of its own)");
    if (b.end > a.end) furthest = i;
  }
}

}  // namespace

std::vector<CompressedInfo> list_compressed(const gltf::Document& doc) {
  std::vector<CompressedInfo> out;
  std::vector<StreamBytes> ranges;
  if (!doc.json.contains("meshes") || !doc.json["meshes"].is_array()) return out;
  for (size_t m = 0; m < doc.json["meshes"].size(); ++m) {
    const json& mesh = doc.json["meshes"][m];
    if (!mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
      const json& prim = mesh["primitives"][p];
      const json* extensions = gltf::detail::member(prim, "extensions");
      const json* extension = extensions ? gltf::detail::member(*extensions, kExtensionName) : nullptr;
      if (!extension) continue;
      std::string where = doc.name + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) +
                          "].extensions." + kExtensionName;
      detail::ParsedExtension e = detail::parse_extension(doc, *extension, where);
      for (const ChunkView& v : e.chunks) ranges.push_back({uintptr_t(v.data), uintptr_t(v.data) + v.size, out.size()});
      ranges.push_back({uintptr_t(e.header_view.data), uintptr_t(e.header_view.data) + e.header_view.size, out.size()});
      if (e.weld_map) ranges.push_back({uintptr_t(e.weld_map->data), uintptr_t(e.weld_map->data) + e.weld_map->size, out.size()});
      CompressedInfo info;
      info.mesh = int(m);
      info.primitive = int(p);
      info.header = e.header;
      info.header_bytes = e.header_size;
      info.layer_bytes = e.chunk_sizes;
      info.weld_map_bytes = e.weld_map ? e.weld_map->size : 0;
      info.vertex_count = e.weld_map ? detail::position_accessor(doc, prim, where).second : e.header.vertex_count;
      out.push_back(std::move(info));
    }
  }
  check_streams_disjoint(std::move(ranges), out, doc.name);
  return out;
}

}  // namespace strata::container
