// strata for engines that load glTF with tinygltf: decode_tinygltf() turns every
// STRATA_morph_compression primitive of a loaded tinygltf::Model into a standard morph-target
// primitive (plain accessors, buffer views and a buffer of its own), so the rest of the engine sees
// ordinary glTF.
//
// Header-only over the public API (strata.h): include the engine's own tiny_gltf.h first; nothing
// of tinygltf is compiled into strata, so there is no ABI coupling. Link strata::decoder (or
// pkg-config strata-decoder). Debian's libdraco exports a tinygltf of its own: put your tinygltf
// library before libdraco on the link line.
//
//   tinygltf::Model model;
//   loader.LoadBinaryFromMemory(&model, &err, &warn, bytes, size);
//   strata::Status s = strata::decode_tinygltf(&model);   // s.code, s.message on failure
#pragma once

#include <algorithm>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "strata/strata.h"

#ifndef TINY_GLTF_H_
#error "include tiny_gltf.h before strata/tinygltf.h"
#endif

namespace strata {

namespace tinygltf_detail {

constexpr const char* kStrata = "STRATA_morph_compression";
constexpr const char* kDraco = "KHR_draco_mesh_compression";

// Appends `bytes` to `buffer` (4-byte aligned) as a new buffer view and an accessor over it;
// returns the accessor's index.
inline int add_accessor(tinygltf::Model& model, int buffer, const void* bytes, size_t size, int target,
                        int component_type, int type, size_t count, bool normalized = false) {
  std::vector<unsigned char>& data = model.buffers[size_t(buffer)].data;
  data.resize((data.size() + 3) / 4 * 4);
  tinygltf::BufferView view;
  view.buffer = buffer;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const unsigned char* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + size);
  model.bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = int(model.bufferViews.size() - 1);
  accessor.byteOffset = 0;
  accessor.componentType = component_type;
  accessor.type = type;
  accessor.count = count;
  accessor.normalized = normalized;
  model.accessors.push_back(accessor);
  return int(model.accessors.size() - 1);
}

// A float VEC3 accessor with the min and max glTF requires of POSITION (base and targets).
inline int add_vec3(tinygltf::Model& model, int buffer, const std::vector<float>& values) {
  const size_t count = values.size() / 3;
  const int index = add_accessor(model, buffer, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER,
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count);
  tinygltf::Accessor& a = model.accessors[size_t(index)];
  a.minValues.assign(3, 0.0);
  a.maxValues.assign(3, 0.0);
  for (size_t i = 0; i < count; ++i)
    for (size_t k = 0; k < 3; ++k) {
      const double v = values[i * 3 + k];
      a.minValues[k] = i == 0 ? v : std::min(a.minValues[k], v);
      a.maxValues[k] = i == 0 ? v : std::max(a.maxValues[k], v);
    }
  return index;
}

inline void remove_name(std::vector<std::string>& names, const char* name) {
  names.erase(std::remove(names.begin(), names.end(), name), names.end());
}

// The model as GLB bytes for strata::File::open (tinygltf writes buffer 0 as the BIN chunk when it
// has no uri, every other buffer as a data: URI). Images, textures, samplers and materials are
// left out (strata does not read them, and serializing decoded images would re-encode them).
inline Status serialize(const tinygltf::Model& model, std::string* glb) {
  tinygltf::Model copy = model;
  copy.images.clear();
  copy.textures.clear();
  copy.samplers.clear();
  copy.materials.clear();
  for (tinygltf::Mesh& mesh : copy.meshes)
    for (tinygltf::Primitive& primitive : mesh.primitives) {
      primitive.material = -1;
      // tinygltf drops an empty JSON object when it parses an extension, and writes one as null:
      // KHR_draco_mesh_compression's required "attributes" is {} when Draco codes no attribute
      // (strata's POSITION is the stream). Put back here, and its null turned into {} below.
      auto draco = primitive.extensions.find(kDraco);
      if (draco != primitive.extensions.end() && draco->second.IsObject() && !draco->second.Has("attributes")) {
        tinygltf::Value::Object members = draco->second.Get<tinygltf::Value::Object>();
        members["attributes"] = tinygltf::Value(tinygltf::Value::Object());
        draco->second = tinygltf::Value(std::move(members));
      }
    }
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&copy, out, false, true))
    return Status::failure("tinygltf could not serialize the model", ErrorCode::invalid_argument);
  *glb = out.str();
  // The null "attributes" back to {}, padded to the same length so the GLB chunk sizes stay right
  // (no glTF "attributes" may be null).
  const std::string null_attributes = "\"attributes\":null";
  for (size_t at = glb->find(null_attributes); at != std::string::npos; at = glb->find(null_attributes, at))
    glb->replace(at, null_attributes.size(), "\"attributes\":{}  ");
  return Status();
}

}  // namespace tinygltf_detail

// Decodes every STRATA_morph_compression primitive of `model` (and the KHR_draco_mesh_compression
// connectivity it carries) into plain accessors: indices, the static attributes, POSITION (frame 0)
// and one POSITION morph target per later frame (frame - frame 0), for layers 1..max_layer (0 = all).
// Each primitive's data goes into a new buffer; the old accessors stay (unreferenced by it). Both
// extensions are removed from extensionsUsed / extensionsRequired, KHR_draco_mesh_compression only
// when no other primitive still uses it. On failure the model is unchanged.
inline Status decode_tinygltf(tinygltf::Model* model, uint32_t max_layer = 0, const OpenOptions& options = {}) {
  namespace d = tinygltf_detail;
  if (!model) return Status::failure("no model", ErrorCode::invalid_argument);
  if (std::find(model->extensionsUsed.begin(), model->extensionsUsed.end(), d::kStrata) == model->extensionsUsed.end())
    return Status();
  std::string glb;
  Status s = d::serialize(*model, &glb);
  if (!s) return s;
  File file;
  if (!(s = File::open(reinterpret_cast<const uint8_t*>(glb.data()), glb.size(), BufferLoader(), &file, options))) return s;

  tinygltf::Model out = *model;
  for (size_t i = 0; i < file.primitive_count(); ++i) {
    const PrimitiveInfo& info = file.primitive(i);
    StaticMesh mesh;
    if (!(s = file.decode_static(i, max_layer, &mesh))) return s;
    out.buffers.emplace_back();
    const int buffer = int(out.buffers.size() - 1);
    tinygltf::Primitive& primitive = out.meshes[size_t(info.mesh)].primitives[size_t(info.primitive)];
    primitive.indices = d::add_accessor(out, buffer, mesh.indices.data(), mesh.indices.size() * 4,
                                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                        TINYGLTF_TYPE_SCALAR, mesh.indices.size());
    for (const Attribute& a : mesh.attributes)
      primitive.attributes[a.name] =
          d::add_accessor(out, buffer, a.data.data(), a.data.size(), TINYGLTF_TARGET_ARRAY_BUFFER, a.component_type,
                          a.components == 1 ? TINYGLTF_TYPE_SCALAR : TINYGLTF_TYPE_VEC2 + (a.components - 2),
                          mesh.vertex_count, a.normalized);
    std::vector<float> frame(size_t(mesh.vertex_count) * 3);
    if (!(s = file.decode_frame(i, 0, max_layer, false, frame.data()))) return s;
    primitive.attributes["POSITION"] = d::add_vec3(out, buffer, frame);
    primitive.targets.clear();
    FrameDecoder decoder;
    if (!(s = decoder.open(file, i, max_layer, /*deltas=*/true, /*first=*/1))) return s;
    for (bool done = false;;) {
      uint32_t index = 0;
      if (!(s = decoder.next(frame.data(), &index, &done))) return s;
      if (done) break;
      primitive.targets.push_back({{"POSITION", d::add_vec3(out, buffer, frame)}});
    }
    primitive.extensions.erase(d::kStrata);
    primitive.extensions.erase(d::kDraco);
  }
  bool draco_left = false;
  for (const tinygltf::Mesh& mesh : out.meshes)
    for (const tinygltf::Primitive& primitive : mesh.primitives) draco_left |= primitive.extensions.count(d::kDraco) > 0;
  for (std::vector<std::string>* names : {&out.extensionsUsed, &out.extensionsRequired}) {
    d::remove_name(*names, d::kStrata);
    if (!draco_left) d::remove_name(*names, d::kDraco);
  }
  *model = std::move(out);
  return Status();
}

}  // namespace strata
