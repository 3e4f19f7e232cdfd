// The Draco half of the container: connectivity and static attributes of a primitive as one
// draco::Mesh, built point by point (Draco's mesh builders merge coincident vertices, which would
// renumber vertices that touch in one frame and separate in another).
//
// Sequential encoding with compressed connectivity keeps the point order and the faces, so the
// stream's vertex numbering is the glTF vertex numbering; the spec explains the measurement
// behind that choice over edgebreaker.
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <cstring>
#include <memory>

#include "common/error.h"
#include "container/internal.h"
#include "gltf/draco_decode.h"

namespace strata::container::detail {

namespace {

draco::DataType draco_type(int component_type) {
  switch (component_type) {
    case 5120: return draco::DT_INT8;
    case 5121: return draco::DT_UINT8;
    case 5122: return draco::DT_INT16;
    case 5123: return draco::DT_UINT16;
    case 5125: return draco::DT_UINT32;
    case 5126: return draco::DT_FLOAT32;
    default: throw Error("component type " + std::to_string(component_type) + " cannot be coded with Draco");
  }
}

draco::GeometryAttribute::Type draco_semantic(const std::string& name) {
  if (name == "POSITION") return draco::GeometryAttribute::POSITION;
  if (name == "NORMAL") return draco::GeometryAttribute::NORMAL;
  if (name.compare(0, 9, "TEXCOORD_") == 0) return draco::GeometryAttribute::TEX_COORD;
  if (name.compare(0, 6, "COLOR_") == 0) return draco::GeometryAttribute::COLOR;
  return draco::GeometryAttribute::GENERIC;
}

int add_attribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components, draco::DataType dt,
                  bool normalized, const uint8_t* bytes, uint32_t count) {
  size_t element = size_t(components) * draco::DataTypeLength(dt);
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, uint8_t(components), dt, normalized, int64_t(element), 0);
  int id = mesh.AddAttribute(ga, true, count);
  draco::PointAttribute* att = mesh.attribute(id);
  for (uint32_t i = 0; i < count; ++i) att->SetAttributeValue(draco::AttributeValueIndex(i), bytes + size_t(i) * element);
  return id;
}

}  // namespace

DracoMesh draco_encode(uint32_t vertex_count, const std::vector<uint32_t>& indices,
                       const std::vector<DracoAttribute>& attributes, const DracoOptions& options) {
  require(indices.size() % 3 == 0 && !indices.empty(), "Draco needs at least one triangle");
  size_t faces = indices.size() / 3;
  // Draco 1.5.5's sequential decoder refuses more than 3 points per face (draco #1013).
  require(uint64_t(vertex_count) <= 3 * uint64_t(faces),
          std::to_string(vertex_count) + " vertices but only " + std::to_string(faces) +
              " triangles (unreferenced vertices?): Draco 1.5.5 cannot decode a mesh with more than 3 vertices per triangle");
  draco::Mesh mesh;
  mesh.set_num_points(vertex_count);
  mesh.SetNumFaces(faces);
  for (size_t f = 0; f < faces; ++f) {
    draco::Mesh::Face face;
    for (int c = 0; c < 3; ++c) face[c] = draco::PointIndex(indices[f * 3 + size_t(c)]);
    mesh.SetFace(draco::FaceIndex(uint32_t(f)), face);
  }
  DracoMesh out;
  draco::Encoder encoder;
  for (const DracoAttribute& a : attributes) {
    draco::DataType dt = draco_type(a.component_type);
    require(a.components >= 1 && a.components <= 4, a.name + ": Draco attributes have 1..4 components");
    require(a.bytes.size() == size_t(vertex_count) * size_t(a.components) * draco::DataTypeLength(dt),
            a.name + ": attribute size does not match the vertex count");
    draco::GeometryAttribute::Type type = draco_semantic(a.name);
    int id = add_attribute(mesh, type, a.components, dt, a.normalized, a.bytes.data(), vertex_count);
    out.unique_ids.push_back(mesh.attribute(id)->unique_id());
    // Quantization is set per semantic; attributes of one semantic share the first one's bits.
    if (dt == draco::DT_FLOAT32 && a.quantization_bits > 0 && type != draco::GeometryAttribute::GENERIC)
      encoder.SetAttributeQuantization(type, a.quantization_bits);
  }
  if (options.edgebreaker) {
    encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  } else {
    encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
    encoder.options().SetGlobalBool("compress_connectivity", true);
  }
  encoder.SetSpeedOptions(0, 0);
  draco::EncoderBuffer buffer;
  draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  require(status.ok(), std::string("Draco encoding failed: ") + status.error_msg());
  out.bytes.assign(reinterpret_cast<const uint8_t*>(buffer.data()),
                   reinterpret_cast<const uint8_t*>(buffer.data()) + buffer.size());
  return out;
}

std::vector<uint32_t> draco_decode_indices(const uint8_t* data, size_t size, uint32_t expected_points,
                                           size_t expected_faces, const std::string& where) {
  std::unique_ptr<draco::Mesh> mesh = gltf::decode_draco_mesh(data, size, 3 * uint64_t(expected_faces), where);
  require(mesh->num_points() == expected_points, where + ": Draco decoded " + std::to_string(mesh->num_points()) +
                                                     " points, expected " + std::to_string(expected_points));
  std::vector<uint32_t> indices(size_t(mesh->num_faces()) * 3);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
    for (int c = 0; c < 3; ++c) indices[size_t(f.value()) * 3 + size_t(c)] = mesh->face(f)[c].value();
  return indices;
}

}  // namespace strata::container::detail
