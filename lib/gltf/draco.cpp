// KHR_draco_mesh_compression input: every compressed primitive is decoded with libdraco and its
// accessors are given ordinary bufferViews, so the rest of strata only sees plain glTF.
//
// Point order is Draco's decoded order, which for sequential encoding is the encoder's order; the
// morph targets of such a primitive (stored uncompressed) are indexed in that order too.
#include <draco/compression/decode.h>

#include <cstring>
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

}  // namespace strata::gltf

namespace strata::gltf::detail {

namespace {

const char* kName = "KHR_draco_mesh_compression";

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

void decode_primitive(Document& doc, json& primitive, const std::string& where) {
  const json& ext = primitive["extensions"][kName];
  size_t views = array_size(doc.json, "bufferViews", doc.name);
  size_t view_index = get_index(ext, "bufferView", views, where);
  const json& view = doc.json["bufferViews"][view_index];
  const std::vector<uint8_t>& buffer = doc.buffers[size_t(view["buffer"].get<uint64_t>())];
  size_t offset = size_t(get_uint(view, "byteOffset", 0, where));
  size_t length = size_t(view["byteLength"].get<uint64_t>());

  uint64_t index_count = 0;
  if (const json* ind = member(primitive, "indices")) {
    size_t accessor_count = array_size(doc.json, "accessors", doc.name);
    if (detail::is_index(*ind) && ind->get<uint64_t>() < accessor_count) {
      const json* count = member(doc.json["accessors"][ind->get<size_t>()], "count");
      if (count && detail::is_index(*count)) index_count = count->get<uint64_t>();
    }
  }
  std::unique_ptr<draco::Mesh> mesh =
      decode_draco_mesh(reinterpret_cast<const uint8_t*>(buffer.data()) + offset, length, index_count, where);
  uint32_t points = mesh->num_points();

  const json* attributes = member(ext, "attributes");
  require(attributes && attributes->is_object(), where + ".attributes: missing");
  json& prim_attributes = primitive["attributes"];
  size_t accessors = array_size(doc.json, "accessors", doc.name);
  for (auto it = attributes->begin(); it != attributes->end(); ++it) {
    std::string aw = where + ".attributes." + it.key();
    require(detail::is_index(*it), aw + ": must be a Draco attribute id");
    const draco::PointAttribute* att = mesh->GetAttributeByUniqueId(it->get<uint32_t>());
    require(att != nullptr, aw + ": no Draco attribute with id " + std::to_string(it->get<uint32_t>()));
    require(prim_attributes.contains(it.key()), aw + ": not among the primitive's attributes");
    size_t acc_index = get_index(prim_attributes, it.key().c_str(), accessors, where + ".attributes");
    json& accessor = doc.json["accessors"][acc_index];
    std::string acw = doc.name + ": " + at("accessors", acc_index);
    uint64_t count = get_uint(accessor, "count", -1, acw);
    require(count == points, acw + ": count " + std::to_string(count) + " but Draco decoded " + std::to_string(points) +
                                 " points");
    int component_type = int(get_uint(accessor, "componentType", -1, acw));
    const json* type = member(accessor, "type");
    require(type && type->is_string(), acw + ".type: missing");
    const std::string& t = type->get_ref<const std::string&>();
    int components = t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" ? 4 : 0;
    require(components != 0, acw + ": Draco attributes must be SCALAR or VEC2..4");
    require(att->num_components() == components, aw + ": Draco attribute has " + std::to_string(att->num_components()) +
                                                     " components, accessor " + std::to_string(components));
    std::vector<uint8_t> bytes;
    if (component_type == 5126) {
      bytes = convert_attribute<float>(*att, points, components, aw);
    } else {
      require(same_type(att->data_type(), component_type), aw + ": Draco data type does not match the accessor");
      switch (component_type) {
        case 5120: bytes = convert_attribute<int8_t>(*att, points, components, aw); break;
        case 5121: bytes = convert_attribute<uint8_t>(*att, points, components, aw); break;
        case 5122: bytes = convert_attribute<int16_t>(*att, points, components, aw); break;
        case 5123: bytes = convert_attribute<uint16_t>(*att, points, components, aw); break;
        default: bytes = convert_attribute<uint32_t>(*att, points, components, aw); break;
      }
    }
    int new_view = add_buffer_view(doc, bytes.data(), bytes.size(), 34962);
    accessor["bufferView"] = new_view;
    accessor.erase("byteOffset");
  }

  std::vector<uint32_t> indices(size_t(mesh->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
    for (int c = 0; c < 3; ++c) indices[size_t(f.value()) * 3 + size_t(c)] = mesh->face(f)[c].value();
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
}

}  // namespace

void decode_draco(Document& doc) {
  size_t meshes = array_size(doc.json, "meshes", doc.name);
  bool any = false;
  for (size_t m = 0; m < meshes; ++m) {
    json& mesh = doc.json["meshes"][m];
    if (!member(mesh, "primitives") || !mesh["primitives"].is_array()) continue;
    for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
      json& primitive = mesh["primitives"][p];
      const json* exts = member(primitive, "extensions");
      if (!exts || !member(*exts, kName)) continue;
      any = true;
      decode_primitive(doc, primitive, doc.name + ": meshes[" + std::to_string(m) + "].primitives[" +
                                           std::to_string(p) + "].extensions." + kName);
    }
  }
  if (any) doc.decoded_extensions.push_back(kName);
  if (any || has_extension_declared(doc.json, "extensionsUsed", kName)) remove_extension_declaration(doc.json, kName);
}

}  // namespace strata::gltf::detail
