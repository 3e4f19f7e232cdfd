// The Draco half of the container: connectivity and static attributes of a primitive as one
// draco::Mesh, built point by point (Draco's mesh builders merge coincident vertices, which would
// renumber vertices that touch in one frame and separate in another).
//
// Sequential encoding with compressed connectivity keeps the point order and the faces, so the
// stream's vertex numbering is the glTF vertex numbering. Edgebreaker reorders points and faces
// and splits non-manifold vertices, so it carries the glTF vertex index of every point (the
// vertex map) as its POSITION attribute: edgebreaker builds its connectivity from the POSITION
// values, which makes it the glTF vertex connectivity exactly. The decoder (the glTF reader)
// maps points back to vertices; the encoder decodes its own bytes the same way and keeps
// edgebreaker only when that gives the primitive back exactly (spec: "Vertex order").
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cstring>
#include <memory>

#include "common/error.h"
#include "mesh/topology.h"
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
    std::vector<uint32_t> identity(vertex_count);
    for (uint32_t v = 0; v < vertex_count; ++v) identity[v] = v;
    int id = add_attribute(mesh, draco::GeometryAttribute::POSITION, 1, draco::DT_UINT32, false,
                           reinterpret_cast<const uint8_t*>(identity.data()), vertex_count);
    out.vertex_map_id = int(mesh.attribute(id)->unique_id());
    encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    // Draco's default predictions of normals (geometric normal) and texture coordinates (portable
    // tex coords) use POSITION as geometry, which here is the map: they fail. Use schemes that do
    // not need positions.
    encoder.SetAttributePredictionScheme(draco::GeometryAttribute::NORMAL, draco::PREDICTION_DIFFERENCE);
    encoder.SetAttributePredictionScheme(draco::GeometryAttribute::TEX_COORD, draco::MESH_PREDICTION_PARALLELOGRAM);
    if (options.vertex_map_prediction != draco::PREDICTION_UNDEFINED)
      encoder.SetAttributePredictionScheme(draco::GeometryAttribute::POSITION, options.vertex_map_prediction);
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

namespace {

// The triangles in mesh/topology's canonical form: equal exactly when the oriented triangle
// multisets are.
std::vector<uint32_t> canonical_triangles(std::vector<uint32_t> indices) {
  canonicalize_triangles(indices);
  return indices;
}

// The glTF reader's view of Draco bytes coded with a vertex map, or an Error when it does not give
// back the primitive exactly: every vertex, the same oriented triangles, every attribute's value.
std::vector<uint32_t> check_edgebreaker(const DracoMesh& coded, uint32_t vertex_count, const std::vector<uint32_t>& indices,
                                        const std::vector<DracoAttribute>& attributes, const std::string& where) {
  std::unique_ptr<draco::Mesh> mesh = gltf::decode_draco_mesh(coded.bytes.data(), coded.bytes.size(), indices.size(), where);
  std::vector<uint32_t> point_vertex = gltf::draco_point_vertices(*mesh, uint32_t(coded.vertex_map_id), vertex_count, where);
  std::vector<uint32_t> decoded = gltf::draco_triangles(*mesh, point_vertex);
  require(decoded.size() == indices.size() && canonical_triangles(decoded) == canonical_triangles(indices),
          where + ": edgebreaker changed the triangles (degenerate or duplicate faces?)");
  for (size_t i = 0; i < attributes.size(); ++i) {
    const draco::PointAttribute* att = mesh->GetAttributeByUniqueId(coded.unique_ids[i]);
    require(att != nullptr, where + ": attribute missing after Draco decoding");
    std::vector<uint8_t> bytes = gltf::draco_attribute_bytes(*att, mesh->num_points(), attributes[i].component_type,
                                                             attributes[i].components, where);
    gltf::points_to_vertices(bytes, bytes.size() / mesh->num_points(), point_vertex, vertex_count, where);
  }
  return decoded;
}

}  // namespace

DracoChoice draco_encode_animated(uint32_t vertex_count, const std::vector<uint32_t>& indices,
                                  const std::vector<DracoAttribute>& attributes, bool allow_edgebreaker,
                                  const std::string& where) {
  DracoChoice best;
  // Sequential: the reference and the fallback. Its decoding keeps points and faces.
  std::string sequential_error;
  try {
    best.mesh = draco_encode(vertex_count, indices, attributes, {});
    std::unique_ptr<draco::Mesh> mesh =
        gltf::decode_draco_mesh(best.mesh.bytes.data(), best.mesh.bytes.size(), indices.size(), "Draco");
    require(mesh->num_points() == vertex_count, "Draco decoded " + std::to_string(mesh->num_points()) +
                                                    " points, expected " + std::to_string(vertex_count));
    best.indices = gltf::draco_triangles(*mesh, {});
    require(best.indices.size() == indices.size(), "Draco changed the number of indices");
    best.sequential_bytes = best.mesh.bytes.size();
  } catch (const Error& e) {
    sequential_error = e.what();
  }
  // Edgebreaker with the vertex map, with the map's two best prediction schemes (measured: on cow
  // constrained multi-parallelogram is smaller, on chicken parallelogram); the smallest exact
  // coding wins.
  if (allow_edgebreaker)
    for (int prediction : {int(draco::MESH_PREDICTION_CONSTRAINED_MULTI_PARALLELOGRAM), int(draco::MESH_PREDICTION_PARALLELOGRAM)}) {
      DracoOptions o;
      o.edgebreaker = true;
      o.vertex_map_prediction = prediction;
      try {
        DracoMesh coded = draco_encode(vertex_count, indices, attributes, o);
        if (sequential_error.empty() && coded.bytes.size() >= best.mesh.bytes.size()) continue;
        std::vector<uint32_t> decoded = check_edgebreaker(coded, vertex_count, indices, attributes, where);
        best.mesh = std::move(coded);
        best.indices = std::move(decoded);
        best.edgebreaker = true;
        sequential_error.clear();
      } catch (const Error&) {
        // Not exact (or Draco refused): sequential stays.
      }
    }
  if (!sequential_error.empty()) throw Error(sequential_error);
  return best;
}

std::vector<float> draco_decoded_floats(const DracoMesh& coded, size_t attribute, int components, uint32_t vertex_count,
                                        size_t index_count, const std::string& where) {
  std::unique_ptr<draco::Mesh> mesh = gltf::decode_draco_mesh(coded.bytes.data(), coded.bytes.size(), index_count, where);
  require(mesh->num_points() == vertex_count && attribute < coded.unique_ids.size(),
          where + ": Draco's decoding does not have the primitive's vertices");
  const draco::PointAttribute* att = mesh->GetAttributeByUniqueId(coded.unique_ids[attribute]);
  require(att != nullptr, where + ": attribute missing after Draco decoding");
  std::vector<uint8_t> bytes = gltf::draco_attribute_bytes(*att, vertex_count, 5126, components, where);
  std::vector<float> values(bytes.size() / sizeof(float));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(float));
  return values;
}

}  // namespace strata::container::detail
