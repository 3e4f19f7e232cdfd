// Layer decomposition (paper section 3.1): the vertex set split into spatial layers V_1 (base) ..
// V_L by rounds of patch-based simplification, computed from connectivity alone.
//
// Encoder and decoder both call decompose() on the same connectivity and must get the same
// result on every platform, so nothing here may depend on hash order, pointers or sort stability.
#pragma once

#include <cstdint>
#include <vector>

namespace strata {

struct DecomposeOptions {
  // Number of layers L >= 1 (1 = everything is base layer), or 0 for automatic.
  int layer_count = 0;
};

struct Layers {
  int layer_count = 1;  // L
  // layer_of_vertex[v] in 1..L for every vertex (unreferenced vertices are in the base layer).
  std::vector<uint8_t> layer_of_vertex;
  // vertices[l-1]: the vertices of layer l in coding order. Layer 1 is the base traversal order;
  // layers > 1 are in the order their patches were conquered.
  std::vector<std::vector<uint32_t>> vertices;
  // Prediction neighbourhood of every vertex, as CSR: neighbours of v are
  // neighbour_vertices[neighbour_offsets[v] .. neighbour_offsets[v+1]).
  // Layer > 1: the 1-ring at removal time, counter-clockwise, from a fixed start vertex.
  // Base layer: its 1-ring neighbours that come earlier in the base traversal (may be empty).
  std::vector<uint32_t> neighbour_offsets;
  std::vector<uint32_t> neighbour_vertices;
  // lod_indices[l-1]: triangle list of the simplified connectivity made of V_1..V_l, in original
  // vertex numbering. lod_indices[L-1] is the input triangle list (after dropping what the
  // decomposition could not use, e.g. degenerate triangles).
  std::vector<std::vector<uint32_t>> lod_indices;

  const uint32_t* neighbours_begin(uint32_t v) const { return neighbour_vertices.data() + neighbour_offsets[v]; }
  uint32_t neighbour_count(uint32_t v) const { return neighbour_offsets[v + 1] - neighbour_offsets[v]; }
};

// Decomposes the connectivity (triangle list over vertex_count vertices) into layers.
// Throws Error on an index out of range.
Layers decompose(const uint32_t* indices, size_t index_count, uint32_t vertex_count,
                 const DecomposeOptions& options);

}  // namespace strata
