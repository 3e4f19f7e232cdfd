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
  // Number of layers L, 1..255 (1 = everything is base layer), or 0 for automatic. An explicit L
  // always gives L layers; rounds that find nothing to remove give empty layers.
  // Automatic: peel rounds while there are fewer than 12 layers, the remaining connectivity has at
  // least 32 vertices, and the round removes at least 5% of them (a round removing fewer is
  // dropped and ends the decomposition).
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
  // Layer > 1: the 1-ring at removal time (in LOD l), counter-clockwise (triangle v r_i r_{i+1}),
  // 3..6 vertices. An interior ring starts at its lowest-index vertex; a boundary ring starts at
  // r_0 such that v -> r_0 is a boundary edge (the open fan runs r_0 .. r_{d-1}).
  // Base layer: its 1-ring neighbours (in LOD 1) that come earlier in the base traversal, in
  // traversal order (may be empty). The traversal: the LOD-1 triangles in canonical order (each
  // rotated to start at its smallest index, then sorted), breadth-first over edge-adjacent
  // triangles from the lowest unvisited one, vertices appended when their triangle is dequeued;
  // base vertices without triangles follow last, ascending. See layers/base_traversal.h.
  std::vector<uint32_t> neighbour_offsets;
  std::vector<uint32_t> neighbour_vertices;
  // lod_indices[l-1]: triangle list of the simplified connectivity made of V_1..V_l, in original
  // vertex numbering. lod_indices[L-1] is the input triangle list without the triangles that
  // repeat an index (duplicate and non-manifold triangles stay, in every LOD). The listing order
  // and corner rotation follow the input; spec/layers.md binds LODs only as sets of oriented
  // triangles.
  std::vector<std::vector<uint32_t>> lod_indices;

  const uint32_t* neighbours_begin(uint32_t v) const { return neighbour_vertices.data() + neighbour_offsets[v]; }
  uint32_t neighbour_count(uint32_t v) const { return neighbour_offsets[v + 1] - neighbour_offsets[v]; }
};

// Decomposes the connectivity (triangle list over vertex_count vertices) into layers.
// Triangles with a repeated index are dropped first. The result depends only on the multiset of
// oriented triangles (not on their order or starting corner; except lod_indices' listing order)
// and on the vertex numbering: seeds and
// ring starts use indices, so relabelling the vertices in an order-preserving way gives the same
// decomposition relabelled, while a general permutation gives another (equally valid) one.
// Linear time in the number of triangles. Algorithm: layers/decompose.cpp.
// Throws Error on an index out of range, an index count not a multiple of 3, a bad layer count,
// more than 2^28 triangles or a vertex count of 2^32 - 1 or more.
Layers decompose(const uint32_t* indices, size_t index_count, uint32_t vertex_count,
                 const DecomposeOptions& options);

}  // namespace strata
