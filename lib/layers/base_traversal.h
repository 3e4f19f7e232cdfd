// Coding order and prediction neighbourhoods of the base layer (paper 3.2, authors' code).
//
// The base triangles are put in canonical order (mesh/topology.h: each triangle rotated to start at
// its smallest index, then sorted), so the result depends only on the connectivity, not on the
// order of the triangle list. Then breadth-first over edge-adjacent triangles: the seed is the
// lowest unvisited triangle in that order; a dequeued triangle appends its vertices that are not in
// the order yet (in its corner order) and enqueues the unvisited triangles across its edges
// 0-1, 1-2, 2-0, each in ascending order. Base vertices no triangle uses follow last, ascending.
// The neighbourhood of a base vertex is its 1-ring neighbours (in the base triangles) that come
// earlier in the order, sorted by their position in the order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

struct BaseTraversal {
  std::vector<uint32_t> order;
  // Neighbourhood of order[i]: vertices[offsets[i] .. offsets[i+1]).
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> vertices;
};

// in_base[v] != 0 marks the base vertices (those without triangles are appended at the end).
// Every vertex used by a triangle must be marked. Indices must be < vertex_count.
BaseTraversal traverse_base(const uint32_t* indices, size_t index_count, uint32_t vertex_count,
                            const uint8_t* in_base);

}  // namespace strata
