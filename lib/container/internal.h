// Pieces shared between the container's source files (not part of its interface).
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/stream.h"
#include "common/mesh_sequence.h"
#include "container/container.h"
#include "gltf/document.h"

namespace strata::container::detail {

using nlohmann::json;

// One static attribute as Draco takes it: the accessor's values in its own component type.
struct DracoAttribute {
  std::string name;        // glTF semantic (NORMAL, TEXCOORD_0, ...)
  int component_type = 0;  // glTF componentType
  int components = 0;      // 1..4
  bool normalized = false;
  std::vector<uint8_t> bytes;  // count * components values of component_type, tightly packed
  int quantization_bits = 0;   // float attributes: Draco quantization (0 = stored unquantized)
};

struct DracoOptions {
  // Sequential (keeps point order and faces) unless set. Edgebreaker: the glTF vertex index of
  // every point is stored as Draco's POSITION attribute (one uint32), coded with this prediction
  // scheme (draco::PredictionSchemeMethod); see the spec's "Vertex order".
  bool edgebreaker = false;
  int vertex_map_prediction = -1;  // -1: Draco's default
};

struct DracoMesh {
  std::vector<uint8_t> bytes;
  std::vector<uint32_t> unique_ids;  // Draco unique id of each attribute, in input order
  int vertex_map_id = -1;            // edgebreaker: unique id of the vertex map attribute
};

// Builds a draco::Mesh directly (no vertex merging) and encodes it. Throws Error on failure.
DracoMesh draco_encode(uint32_t vertex_count, const std::vector<uint32_t>& indices,
                       const std::vector<DracoAttribute>& attributes, const DracoOptions& options);

// The Draco coding of an animated primitive's connectivity and static attributes: edgebreaker
// with a vertex map when it gives back the primitive exactly (every vertex, the same oriented
// triangles, one value per vertex for every attribute) and is smaller, else sequential.
struct DracoChoice {
  DracoMesh mesh;
  bool edgebreaker = false;
  // The triangle list as every decoder sees it (the glTF reader's decoding of mesh.bytes): in
  // glTF vertex numbering; with edgebreaker the triangles' order and first corners may differ.
  std::vector<uint32_t> indices;
  uint64_t sequential_bytes = 0;  // size of the sequential coding (measured either way)
};
DracoChoice draco_encode_animated(uint32_t vertex_count, const std::vector<uint32_t>& indices,
                                  const std::vector<DracoAttribute>& attributes, bool allow_edgebreaker,
                                  const std::string& where);

// One float attribute of a sequentially coded mesh (points in vertex order) as a glTF reader
// decodes it: vertex_count * components values. Throws Error naming `where`.
std::vector<float> draco_decoded_floats(const DracoMesh& coded, size_t attribute, int components, uint32_t vertex_count,
                                        size_t index_count, const std::string& where);

// The values of an accessor converted to its own component type (normalized integers re-encoded
// exactly), tightly packed: what Draco needs and what a subset copy needs.
std::vector<uint8_t> accessor_bytes(const gltf::Document& doc, int accessor);

// Bytes of one component of a glTF componentType.
size_t component_size(int component_type);

// Replaces accessor `index`'s data by new float data in a new bufferView (the accessor keeps its
// index, name and extras; sparse, byteOffset and normalized go). min/max: exact, when requested
// or when the accessor already had them.
void set_float_data(gltf::Document& doc, int index, const float* data, size_t count, int components,
                    bool min_max, int target);

// Same for data already in the accessor's component type (bytes from accessor_bytes layout).
void set_raw_data(gltf::Document& doc, int index, const std::vector<uint8_t>& bytes, size_t count, int target);

// Accessor ownership for editing a document in place. `refs` holds one reference count per
// accessor (gltf::accessor_reference_counts, kept up to date by these calls). own_accessor returns
// the accessor index in `slot` when nothing else references it, else a fresh copy of it (the
// caller stores the returned index in `slot`): a primitive's data can then be rewritten without
// changing what another primitive, target or sampler shows. Throws Error naming `where` for an
// index out of range.
int own_accessor(gltf::Document& doc, std::vector<size_t>& refs, const json& slot, const std::string& where);
// A new accessor without data, referenced once.
int new_accessor(gltf::Document& doc, std::vector<size_t>& refs, int component_type, size_t count, const char* type);

// Makes the accessor JSON carry no data (bufferView, byteOffset, sparse removed).
void strip_data(json& accessor);

// The morph-target delta of one coordinate: the binary32 d with base + d == frame when one
// exists (fk - f0, else its upper then lower neighbour), else fk - f0. So a viewer's base + delta
// gives back the decoded frame exactly almost everywhere. Encoder (min/max) and decoder share it.
float target_delta(float base, float frame);

// A binary32 as the shortest JSON number that reads back as exactly it.
json short_float(float f);

// Per-component min/max of float data as JSON arrays (shortest exact numbers).
void float_min_max(const float* data, size_t count, int components, json* min, json* max);

// The bytes of a bufferView of the document, checked against its buffer.
std::pair<const uint8_t*, size_t> view_bytes(const gltf::Document& doc, const json& index, const std::string& where);

// The points of a primitive (spec: "Welded vertices"): its glTF vertices whose positions are
// bit-equal in every frame are one point of the stream. Points are numbered in the order of
// their first (smallest) glTF vertex, so a primitive without such copies is its own weld.
struct Weld {
  uint32_t vertex_count = 0;              // glTF vertices V (the accessors' count)
  uint32_t point_count = 0;               // stream points (the stream header's vertex count)
  std::vector<uint32_t> point_of_vertex;  // V entries
  std::vector<uint32_t> vertex_of_point;  // point_count entries: each point's first glTF vertex
  bool identity() const { return point_count == vertex_count; }
};

// Building a weld (the encoder's, weld_build.cpp) and reading one (the decoder's, weld.cpp).

// Every vertex its own point.
Weld identity_weld(uint32_t vertex_count);

// The weld in which vertex v belongs to the point of vertex representative[v] (the smallest
// vertex of its point, so representative[v] <= v); points numbered in the order of their first vertex.
Weld weld_from_representatives(const std::vector<uint32_t>& representative);

// The weld map bufferView (spec: a bit per vertex marking copies, then for each copy how far back
// its point is, LEB128): the size of its bit mask, and its parsing, which checks every value (a
// decoder's input).
size_t weld_mask_bytes(uint32_t vertex_count);
Weld parse_weld_map(const uint8_t* data, size_t size, uint32_t vertex_count, uint32_t point_count,
                    const std::string& where);

// The encoder's weld: vertices with bit-equal positions in every frame of s merged.
Weld weld_trajectories(const MeshSequence& s);

// The weld map bufferView's bytes.
std::vector<uint8_t> weld_map_bytes(const Weld& w);

// The sequence of the points: their first vertex's positions, over the triangles
// `vertex_indices` (glTF numbering) renumbered to points.
MeshSequence weld_sequence(const MeshSequence& s, const Weld& w, const std::vector<uint32_t>& vertex_indices);

// A triangle list in glTF vertex numbering renumbered to points.
std::vector<uint32_t> point_indices(const Weld& w, std::vector<uint32_t> vertex_indices);

// frame_count frames of `count` positions (frame-major, 3 floats each) cut down to the positions
// `chosen` lists, in its order (chosen may repeat an index).
std::vector<float> gather_positions(const std::vector<float>& frames, uint32_t count, size_t frame_count,
                                    const std::vector<uint32_t>& chosen);

// The extension object of one primitive, checked against its bufferViews and the stream header.
struct ParsedExtension {
  StreamHeader header;
  size_t header_size = 0;
  ChunkView header_view;          // the header's bytes
  std::vector<ChunkView> chunks;  // layer_count chunks, coarse to fine
  std::vector<uint64_t> chunk_sizes;
  bool vertex_map = false;  // edgebreaker Draco with dracoVertexMap (else sequential)
  bool stored_normals = false;  // "normals": "stored" (else decoders regenerate NORMAL targets)
  std::optional<ChunkView> weld_map;  // the weldMap bufferView's bytes, when present
};
ParsedExtension parse_extension(const gltf::Document& doc, const json& extension, const std::string& where);

// The angle between two directions, in degrees (0..180).
double angle_degrees(const float* a, const float* b);

struct AngleStats {
  double p99 = 0, max = 0;  // degrees
};
// Angles between base + authored and base + shown, per vertex of every frame: `authored` and
// `shown` hold target deltas (frames * V * 3 floats), `base` the primitive's NORMAL (V * 3).
// Vertices whose authored normal is zero are left out.
AngleStats normal_angles(const std::vector<float>& base, const std::vector<float>& authored,
                         const std::vector<float>& shown);

// Gives a compressed primitive's output `targets` (POSITION set, NORMAL and TANGENT not) the
// NORMAL and TANGENT targets `mode` asks for (spec: "Normals and tangents"): TANGENT targets and
// kept NORMAL targets are written as int8 normalized deltas (KHR_mesh_quantization) where every
// value is within [-1, 1], else as float. `decoded`: the stream's frames, `indices` the triangles
// as decoders see them. `refs` gets one entry per accessor added. Sets *quantized when an int8
// accessor was written.
NormalsReport code_normal_targets(const gltf::Document& input, const json& in_prim, gltf::Document& doc,
                                  std::vector<size_t>& refs, json& targets, const std::vector<float>& decoded,
                                  const std::vector<uint32_t>& indices, uint32_t vertex_count, NormalsMode mode,
                                  bool* quantized, const std::string& where);

// True when the extension object says "normals": "stored" (not checked: parse_extension does).
bool stores_normals(const json& extension);

// The POSITION accessor of a primitive and its count (the glTF vertices).
std::pair<int, uint64_t> position_accessor(const gltf::Document& doc, const json& prim, const std::string& where);

// The weld of a parsed primitive whose accessors count `vertex_count` glTF vertices: its weldMap
// parsed and checked against the stream header, or (without one) every vertex its own point,
// which needs vertex_count to be the header's. Throws Error naming `where`.
Weld primitive_weld(const ParsedExtension& p, uint64_t vertex_count, const std::string& where);

// Adds name to extensionsUsed and extensionsRequired once.
void declare_required(json& root, const char* name);

}  // namespace strata::container::detail
