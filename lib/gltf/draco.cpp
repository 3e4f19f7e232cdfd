// KHR_draco_mesh_compression input: every compressed primitive is decoded with libdraco and its
// accessors are given ordinary bufferViews, so the rest of strata only sees plain glTF.
//
// Point order is Draco's decoded order, which for sequential encoding is the encoder's order; the
// morph targets of such a primitive (stored uncompressed) are indexed in that order too. A
// STRATA_morph_compression primitive coded with edgebreaker names a Draco attribute holding the
// glTF vertex of every point (`dracoVertexMap`): its accessors keep the glTF vertex count, and
// the points are mapped back here, so every reader of the document sees glTF's numbering.
#include <draco/compression/decode.h>

#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/draco_decode.h"
#include "gltf/internal.h"
#include "gltf/json_util.h"

namespace strata::gltf {

std::unique_ptr<draco::Mesh> decode_draco_mesh(const uint8_t* data, size_t size, uint64_t index_count,
                                               const std::string& where) {
  std::vector<char> padded(reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size);
  if (index_count <= 64 * uint64_t(size)) padded.resize(size + size_t(index_count) + 64, 0);
  draco::DecoderBuffer input;
  input.Init(padded.data(), padded.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&input);
  require(decoded.ok(), where + ": Draco decoding failed: " + decoded.status().error_msg_string());
  std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  require(mesh != nullptr, where + ": Draco decoding returned no mesh");
  return mesh;
}

namespace {

template <class T>
std::vector<uint8_t> convert_attribute(const draco::PointAttribute& att, uint32_t points, int components,
                                       const std::string& where) {
  std::vector<uint8_t> bytes(size_t(points) * size_t(components) * sizeof(T));
  std::vector<T> value(static_cast<size_t>(components));
  for (uint32_t p = 0; p < points; ++p) {
    bool ok = att.ConvertValue<T>(att.mapped_index(draco::PointIndex(p)), int8_t(components), value.data());
    require(ok, where + ": cannot convert Draco attribute value of point " + std::to_string(p));
    std::memcpy(bytes.data() + size_t(p) * size_t(components) * sizeof(T), value.data(), size_t(components) * sizeof(T));
  }
  return bytes;
}

bool same_type(draco::DataType d, int component_type) {
  switch (component_type) {
    case 5120: return d == draco::DT_INT8;
    case 5121: return d == draco::DT_UINT8;
    case 5122: return d == draco::DT_INT16;
    case 5123: return d == draco::DT_UINT16;
    case 5125: return d == draco::DT_UINT32;
    default: return false;
  }
}

}  // namespace

std::vector<uint8_t> draco_attribute_bytes(const draco::PointAttribute& att, uint32_t points, int component_type,
                                           int components, const std::string& where) {
  require(att.num_components() == components, where + ": Draco attribute has " + std::to_string(att.num_components()) +
                                                  " components, accessor " + std::to_string(components));
  if (component_type == 5126) return convert_attribute<float>(att, points, components, where);
  require(same_type(att.data_type(), component_type), where + ": Draco data type does not match the accessor");
  switch (component_type) {
    case 5120: return convert_attribute<int8_t>(att, points, components, where);
    case 5121: return convert_attribute<uint8_t>(att, points, components, where);
    case 5122: return convert_attribute<int16_t>(att, points, components, where);
    case 5123: return convert_attribute<uint16_t>(att, points, components, where);
    default: return convert_attribute<uint32_t>(att, points, components, where);
  }
}

std::vector<uint32_t> draco_point_vertices(const draco::Mesh& mesh, uint32_t attribute_id, uint32_t vertex_count,
                                           const std::string& where) {
  const draco::PointAttribute* att = mesh.GetAttributeByUniqueId(attribute_id);
  require(att != nullptr, where + ": no Draco attribute with id " + std::to_string(attribute_id));
  draco::DataType t = att->data_type();
  require(att->num_components() == 1 && (t == draco::DT_UINT8 || t == draco::DT_UINT16 || t == draco::DT_UINT32),
          where + ": the vertex map must be one unsigned integer per point");
  // Every vertex needs a point: this also bounds the allocations below by the decoded data.
  require(vertex_count <= mesh.num_points(), where + ": " + std::to_string(vertex_count) + " vertices but only " +
                                                 std::to_string(mesh.num_points()) + " Draco points: some vertex has no point");
  std::vector<uint32_t> point_vertex(mesh.num_points());
  std::vector<bool> covered(vertex_count, false);
  for (uint32_t p = 0; p < mesh.num_points(); ++p) {
    uint32_t v = 0;
    require(att->ConvertValue<uint32_t>(att->mapped_index(draco::PointIndex(p)), 1, &v),
            where + ": cannot read the vertex of Draco point " + std::to_string(p));
    require(v < vertex_count, where + ": Draco point " + std::to_string(p) + " maps to vertex " + std::to_string(v) +
                                  ", but the primitive has " + std::to_string(vertex_count) + " vertices");
    point_vertex[p] = v;
    covered[v] = true;
  }
  for (uint32_t v = 0; v < vertex_count; ++v)
    require(covered[v], where + ": no Draco point maps to vertex " + std::to_string(v));
  return point_vertex;
}

std::vector<uint32_t> draco_triangles(const draco::Mesh& mesh, const std::vector<uint32_t>& point_vertex) {
  std::vector<uint32_t> indices(size_t(mesh.num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      uint32_t p = mesh.face(f)[c].value();
      indices[size_t(f.value()) * 3 + size_t(c)] = point_vertex.empty() ? p : point_vertex[p];
    }
  return indices;
}

std::vector<uint8_t> points_to_vertices(const std::vector<uint8_t>& point_bytes, size_t element,
                                        const std::vector<uint32_t>& point_vertex, uint32_t vertex_count,
                                        const std::string& where) {
  require(point_bytes.size() == point_vertex.size() * element, where + ": attribute size does not match the points");
  std::vector<uint8_t> out(size_t(vertex_count) * element);
  std::vector<bool> set(vertex_count, false);
  for (size_t p = 0; p < point_vertex.size(); ++p) {
    uint32_t v = point_vertex[p];
    const uint8_t* value = point_bytes.data() + p * element;
    uint8_t* slot = out.data() + size_t(v) * element;
    if (!set[v]) {
      std::memcpy(slot, value, element);
      set[v] = true;
    } else {
      require(std::memcmp(slot, value, element) == 0,
              where + ": Draco points of vertex " + std::to_string(v) + " carry different values");
    }
  }
  return out;
}

}  // namespace strata::gltf

namespace strata::gltf::detail {

namespace {

const char* kName = "KHR_draco_mesh_compression";
const char* kStrataName = "STRATA_morph_compression";

// Bytes of a decoded Draco mesh's values and faces (what it holds, and about what the glTF
// accessors made from it take).
uint64_t mesh_bytes(const draco::Mesh& mesh) {
  uint64_t components = 0;
  for (int32_t i = 0; i < mesh.num_attributes(); ++i) components += uint64_t(mesh.attribute(i)->num_components());
  return uint64_t(mesh.num_points()) * components * 4 + uint64_t(mesh.num_faces()) * 12;
}

// Draco meshes decoded so far, by bufferView: primitives that share one are decoded once (so the
// work is bounded by the file's Draco bytes); each mesh's bytes are taken from the budget once,
// and those of the accessors made from it once per primitive.
struct DecodedMeshes {
  MemoryBudget& budget;
  std::map<size_t, std::unique_ptr<draco::Mesh>> by_view;
};

void decode_primitive(Document& doc, json& primitive, size_t mesh_index, size_t primitive_index, const std::string& where,
                      DecodedMeshes& decoded) {
  const json& ext = primitive["extensions"][kName];
  size_t views = array_size(doc.json, "bufferViews", doc.name);
  size_t view_index = get_index(ext, "bufferView", views, where);
  std::unique_ptr<draco::Mesh>& cached = decoded.by_view[view_index];
  if (!cached) {
    // check_buffer_views has placed every bufferView inside its buffer.
    const json& view = doc.json["bufferViews"][view_index];
    const std::vector<uint8_t>& buffer = doc.buffers[size_t(view["buffer"].get<uint64_t>())];
    size_t offset = size_t(get_uint(view, "byteOffset", 0, where));
    size_t length = size_t(view["byteLength"].get<uint64_t>());
    uint64_t index_count = 0;
    size_t accessor_count = array_size(doc.json, "accessors", doc.name);
    if (auto ind = find_index(member(primitive, "indices"), accessor_count)) {
      const json* count = member(doc.json["accessors"][*ind], "count");
      if (count && detail::is_index(*count)) index_count = count->get<uint64_t>();
    }
    cached = decode_draco_mesh(buffer.data() + offset, length, index_count, where);
    decoded.budget.take(mesh_bytes(*cached), "Draco-decoded meshes");
  }
  const draco::Mesh* mesh = cached.get();
  // The accessors this primitive gets: one value per point (or vertex) per component, and the
  // triangles; counted twice for the growth of buffer 0 they are appended to.
  decoded.budget.take(2 * mesh_bytes(*mesh), "Draco-decoded accessors");
  const uint64_t length = doc.json["bufferViews"][view_index]["byteLength"].get<uint64_t>();
  uint32_t points = mesh->num_points();
  json& prim_attributes = primitive["attributes"];
  size_t accessors = array_size(doc.json, "accessors", doc.name);

  // STRATA_morph_compression's vertex map: point p is glTF vertex point_vertex[p].
  std::vector<uint32_t> point_vertex;
  uint32_t vertices = points;  // what the accessors count
  const json* strata = member(primitive["extensions"], kStrataName);
  if (const json* map = strata && strata->is_object() ? member(*strata, "dracoVertexMap") : nullptr) {
    std::string mw = doc.name + ": meshes[" + std::to_string(mesh_index) + "].primitives[" +
                     std::to_string(primitive_index) + "].extensions." + kStrataName + ".dracoVertexMap";
    require(detail::is_index(*map) && map->get<uint64_t>() <= 0xffffffffu, mw + ": must be a Draco attribute id");
    size_t position = get_index(prim_attributes, "POSITION", accessors, where + ".attributes");
    uint64_t count = get_uint(doc.json["accessors"][position], "count", -1, doc.name + ": " + at("accessors", position));
    require(count <= 0xffffffffu, mw + ": too many vertices");
    vertices = uint32_t(count);
    point_vertex = draco_point_vertices(*mesh, map->get<uint32_t>(), vertices, mw);
  }

  const json* attributes = member(ext, "attributes");
  require(attributes && attributes->is_object(), where + ".attributes: missing");
  for (auto it = attributes->begin(); it != attributes->end(); ++it) {
    std::string aw = where + ".attributes." + it.key();
    require(detail::is_index(*it) && it->get<uint64_t>() <= 0xffffffffu, aw + ": must be a Draco attribute id");
    const draco::PointAttribute* att = mesh->GetAttributeByUniqueId(it->get<uint32_t>());
    require(att != nullptr, aw + ": no Draco attribute with id " + std::to_string(it->get<uint32_t>()));
    require(prim_attributes.contains(it.key()), aw + ": not among the primitive's attributes");
    size_t acc_index = get_index(prim_attributes, it.key().c_str(), accessors, where + ".attributes");
    json& accessor = doc.json["accessors"][acc_index];
    std::string acw = doc.name + ": " + at("accessors", acc_index);
    uint64_t count = get_uint(accessor, "count", -1, acw);
    require(count == vertices, acw + ": count " + std::to_string(count) + " but Draco decoded " +
                                   std::to_string(vertices) + (point_vertex.empty() ? " points" : " vertices"));
    int component_type = int(get_uint(accessor, "componentType", -1, acw));
    const json* type = member(accessor, "type");
    require(type && type->is_string(), acw + ".type: missing");
    const std::string& t = type->get_ref<const std::string&>();
    int components = t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" ? 4 : 0;
    require(components != 0, acw + ": Draco attributes must be SCALAR or VEC2..4");
    std::vector<uint8_t> bytes = draco_attribute_bytes(*att, points, component_type, components, aw);
    if (!point_vertex.empty()) {
      size_t element = bytes.size() / (points ? points : 1);
      bytes = points_to_vertices(bytes, element, point_vertex, vertices, aw);
    }
    int new_view = add_buffer_view(doc, bytes.data(), bytes.size(), 34962);
    accessor["bufferView"] = new_view;
    accessor.erase("byteOffset");
  }

  std::vector<uint32_t> indices = draco_triangles(*mesh, point_vertex);
  if (member(primitive, "indices")) {
    size_t acc_index = get_index(primitive, "indices", accessors, where);
    json& accessor = doc.json["accessors"][acc_index];
    std::string acw = doc.name + ": " + at("accessors", acc_index);
    require(get_uint(accessor, "count", -1, acw) == indices.size(),
            acw + ": count does not match the " + std::to_string(indices.size()) + " Draco-decoded indices");
    int component_type = int(get_uint(accessor, "componentType", -1, acw));
    std::vector<uint8_t> bytes;
    if (component_type == 5121 || component_type == 5123) {
      uint32_t limit = component_type == 5121 ? 255 : 65535;
      size_t size = component_type == 5121 ? 1 : 2;
      bytes.resize(indices.size() * size);
      for (size_t i = 0; i < indices.size(); ++i) {
        require(indices[i] < limit, acw + ": Draco index does not fit the accessor's component type");
        if (size == 1) {
          bytes[i] = uint8_t(indices[i]);
        } else {
          uint16_t v = uint16_t(indices[i]);
          std::memcpy(bytes.data() + i * 2, &v, 2);
        }
      }
    } else {
      require(component_type == 5125, acw + ": index accessor must be unsigned");
      bytes.resize(indices.size() * 4);
      if (!indices.empty()) std::memcpy(bytes.data(), indices.data(), bytes.size());
    }
    require(!bytes.empty(), acw + ": Draco mesh has no faces");
    accessor["bufferView"] = add_buffer_view(doc, bytes.data(), bytes.size(), 34963);
    accessor.erase("byteOffset");
  } else {
    require(!indices.empty(), where + ": Draco mesh has no faces");
    primitive["indices"] = add_index_accessor(doc, indices.data(), indices.size());
  }
  remove_extension_object(primitive, kName);
  doc.draco_primitives.push_back({mesh_index, primitive_index, length, !point_vertex.empty()});
}

}  // namespace

void decode_draco(Document& doc, MemoryBudget& budget) {
  size_t meshes = array_size(doc.json, "meshes", doc.name);
  bool any = false;
  DecodedMeshes decoded{budget, {}};
  for (size_t m = 0; m < meshes; ++m) {
    json& mesh = doc.json["meshes"][m];
    if (!member(mesh, "primitives") || !mesh["primitives"].is_array()) continue;
    for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
      json& primitive = mesh["primitives"][p];
      const json* exts = member(primitive, "extensions");
      if (!exts || !member(*exts, kName)) continue;
      any = true;
      decode_primitive(doc, primitive, m, p, doc.name + ": meshes[" + std::to_string(m) + "].primitives[" +
                                           std::to_string(p) + "].extensions." + kName,
                       decoded);
    }
  }
  if (any) doc.decoded_extensions.push_back(kName);
  if (any || has_extension_declared(doc.json, "extensionsUsed", kName)) remove_extension_declaration(doc.json, kName);
}

}  // namespace strata::gltf::detail
