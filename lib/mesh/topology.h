// Triangle-list connectivity helpers: vertex -> face adjacency, degenerate-triangle removal,
// a canonical triangle order, and a manifold / orientation report.
//
// Everything works on flat index arrays (3 indices per triangle) and is deterministic: no hash
// containers, only total orders.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

// Vertex -> incident triangles, as CSR: the triangles of v are faces[offsets[v] .. offsets[v+1]),
// in ascending triangle order. A triangle that uses v twice is listed twice.
struct VertexFaces {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> faces;

  const uint32_t* begin(uint32_t v) const { return faces.data() + offsets[v]; }
  const uint32_t* end(uint32_t v) const { return faces.data() + offsets[v + 1]; }
  uint32_t count(uint32_t v) const { return offsets[v + 1] - offsets[v]; }
};

// Builds the adjacency of triangle_count triangles (indices must be < vertex_count; unchecked).
// Reuses out's storage, so calling it every round of an algorithm allocates once.
void build_vertex_faces(const uint32_t* indices, size_t triangle_count, uint32_t vertex_count,
                        VertexFaces& out);

// Throws Error unless index_count is a multiple of 3 and every index is < vertex_count.
void check_indices(const uint32_t* indices, size_t index_count, uint32_t vertex_count);

// The triangles without a repeated index, in input order. Indices must have been checked.
std::vector<uint32_t> drop_degenerate_triangles(const uint32_t* indices, size_t index_count);

// Rotates every triangle so its smallest index comes first (orientation kept), then sorts the
// triangles lexicographically. Two triangle lists describe the same oriented connectivity (as a
// multiset of triangles) exactly when their canonical forms are equal.
void canonicalize_triangles(std::vector<uint32_t>& indices);

struct TopologyReport {
  size_t referenced_vertices = 0;
  size_t edges = 0;               // undirected edges
  size_t boundary_edges = 0;      // used by one triangle
  size_t nonmanifold_edges = 0;   // used by more than two triangles
  size_t inconsistent_edges = 0;  // used by two triangles in the same direction
  size_t duplicate_triangles = 0; // same vertex set as an earlier triangle (either orientation)
  size_t degenerate_triangles = 0;
  // Vertices whose triangles do not form one fan (among vertices whose edges are all manifold and
  // consistently oriented; others are counted by the edge counters already).
  size_t nonmanifold_vertices = 0;

  bool oriented_manifold() const {
    return nonmanifold_edges == 0 && inconsistent_edges == 0 && duplicate_triangles == 0 &&
           degenerate_triangles == 0 && nonmanifold_vertices == 0;
  }
  bool closed_oriented_manifold() const { return oriented_manifold() && boundary_edges == 0; }
  // V - E + F over the referenced vertices.
  long long euler_characteristic(size_t triangle_count) const {
    return (long long)referenced_vertices - (long long)edges + (long long)triangle_count;
  }
};

// O(n log n) analysis, meant for tests and reports rather than inner loops.
TopologyReport analyze_topology(const uint32_t* indices, size_t index_count, uint32_t vertex_count);

}  // namespace strata
