// Draco decoding shared by the glTF reader and the container: the Draco 1.5.5 workaround, and
// the point -> glTF vertex map that STRATA_morph_compression primitives coded with edgebreaker
// carry (spec/STRATA_morph_compression/README.md, "Vertex order").
#pragma once

#include <draco/mesh/mesh.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace strata::gltf {

// Decodes a Draco mesh from [data, data + size). Draco 1.5.5 refuses sequential compressed
// connectivity unless 3 bytes per face follow it (draco #1013, fixed in 1.5.7); a valid stream
// never reads past its end, so a copy padded with index_count + 64 zero bytes is decoded.
// index_count is the primitive's index count (0 when unknown: no padding); it is capped at 64 per
// input byte, more than any Draco mesh codes. Throws Error naming `where` on failure.
std::unique_ptr<draco::Mesh> decode_draco_mesh(const uint8_t* data, size_t size, uint64_t index_count,
                                               const std::string& where);

// The glTF vertex of every Draco point, read from the mesh's attribute with unique id
// `attribute_id` (one integer component per point). Checks that every value is below
// vertex_count and that every vertex has at least one point. Throws Error naming `where`.
std::vector<uint32_t> draco_point_vertices(const draco::Mesh& mesh, uint32_t attribute_id, uint32_t vertex_count,
                                           const std::string& where);

// The triangle list of a Draco mesh; with a point -> vertex map (not empty), in vertex numbering.
std::vector<uint32_t> draco_triangles(const draco::Mesh& mesh, const std::vector<uint32_t>& point_vertex);

// One attribute's values for every point, converted to glTF componentType `component_type`
// (5126 float, or the attribute's own integer type), tightly packed. Throws Error on a type
// mismatch or a value Draco cannot convert.
std::vector<uint8_t> draco_attribute_bytes(const draco::PointAttribute& attribute, uint32_t points,
                                           int component_type, int components, const std::string& where);

// Per-point values (element bytes each) to per-vertex values through a point -> vertex map:
// every point of one vertex must carry the same value (Draco splits non-manifold vertices into
// several points; they keep the vertex's value). Throws Error naming `where` when they differ.
std::vector<uint8_t> points_to_vertices(const std::vector<uint8_t>& point_bytes, size_t element,
                                        const std::vector<uint32_t>& point_vertex, uint32_t vertex_count,
                                        const std::string& where);

}  // namespace strata::gltf
