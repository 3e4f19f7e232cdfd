#include "mesh/topology.h"

#include <algorithm>
#include <array>
#include <string>

#include "common/error.h"

namespace strata {

void build_vertex_faces(const uint32_t* indices, size_t triangle_count, uint32_t vertex_count,
                        VertexFaces& out) {
  out.offsets.assign(size_t(vertex_count) + 1, 0);
  for (size_t i = 0; i < triangle_count * 3; ++i) out.offsets[indices[i] + 1]++;
  for (uint32_t v = 0; v < vertex_count; ++v) out.offsets[v + 1] += out.offsets[v];
  out.faces.resize(triangle_count * 3);
  // Fill in triangle order using the offsets as cursors, then shift them back.
  for (size_t f = 0; f < triangle_count; ++f)
    for (int c = 0; c < 3; ++c) out.faces[out.offsets[indices[3 * f + c]]++] = uint32_t(f);
  for (uint32_t v = vertex_count; v > 0; --v) out.offsets[v] = out.offsets[v - 1];
  out.offsets[0] = 0;
}

void check_indices(const uint32_t* indices, size_t index_count, uint32_t vertex_count) {
  require(index_count % 3 == 0, "triangle list length " + std::to_string(index_count) +
                                    " is not a multiple of 3");
  require(index_count / 3 < (size_t(1) << 31), "too many triangles");
  for (size_t i = 0; i < index_count; ++i)
    if (indices[i] >= vertex_count)
      throw Error("triangle index " + std::to_string(indices[i]) + " at position " + std::to_string(i) +
                  " is out of range (vertex count " + std::to_string(vertex_count) + ")");
}

std::vector<uint32_t> drop_degenerate_triangles(const uint32_t* indices, size_t index_count) {
  std::vector<uint32_t> out;
  out.reserve(index_count);
  for (size_t i = 0; i + 2 < index_count; i += 3) {
    uint32_t a = indices[i], b = indices[i + 1], c = indices[i + 2];
    if (a == b || b == c || c == a) continue;
    out.push_back(a);
    out.push_back(b);
    out.push_back(c);
  }
  return out;
}

void canonicalize_triangles(std::vector<uint32_t>& indices) {
  size_t n = indices.size() / 3;
  std::vector<std::array<uint32_t, 3>> t(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t a = indices[3 * i], b = indices[3 * i + 1], c = indices[3 * i + 2];
    if (b < a && b <= c) t[i] = {b, c, a};
    else if (c < a && c < b) t[i] = {c, a, b};
    else t[i] = {a, b, c};
  }
  // Equal keys are identical values, so the (unstable) sort result is unique.
  std::sort(t.begin(), t.end());
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = t[i][k];
}

TopologyReport analyze_topology(const uint32_t* indices, size_t index_count, uint32_t vertex_count) {
  check_indices(indices, index_count, vertex_count);
  TopologyReport r;
  std::vector<uint32_t> tris = drop_degenerate_triangles(indices, index_count);
  r.degenerate_triangles = index_count / 3 - tris.size() / 3;
  size_t n = tris.size() / 3;

  std::vector<uint8_t> referenced(vertex_count, 0);
  for (uint32_t v : tris) referenced[v] = 1;
  for (uint8_t x : referenced) r.referenced_vertices += x;

  // Duplicate triangles: same sorted vertex triple.
  std::vector<std::array<uint32_t, 3>> sorted(n);
  for (size_t i = 0; i < n; ++i) {
    sorted[i] = {tris[3 * i], tris[3 * i + 1], tris[3 * i + 2]};
    std::sort(sorted[i].begin(), sorted[i].end());
  }
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 1; i < n; ++i) r.duplicate_triangles += sorted[i] == sorted[i - 1];

  // Edges: (low, high, direction) with direction 0 when the triangle runs low -> high.
  std::vector<std::array<uint32_t, 3>> edges;
  edges.reserve(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = tris[3 * i + k], b = tris[3 * i + (k + 1) % 3];
      edges.push_back(a < b ? std::array<uint32_t, 3>{a, b, 0} : std::array<uint32_t, 3>{b, a, 1});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<uint8_t> bad_vertex(vertex_count, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i, forward = 0;
    while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) forward += edges[j++][2] == 0;
    size_t count = j - i;
    r.edges++;
    bool bad = false;
    if (count == 1) r.boundary_edges++;
    else if (count > 2) r.nonmanifold_edges++, bad = true;
    else if (forward != 1) r.inconsistent_edges++, bad = true;
    if (bad) bad_vertex[edges[i][0]] = bad_vertex[edges[i][1]] = 1;
    i = j;
  }

  // With all edges at v manifold and consistent, the link of v (a -> b for each triangle v a b) is
  // a set of disjoint paths and cycles; v is manifold when it is exactly one of them.
  VertexFaces vf;
  build_vertex_faces(tris.data(), n, vertex_count, vf);
  std::vector<std::array<uint32_t, 2>> link;
  std::vector<uint32_t> targets;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (!referenced[v] || bad_vertex[v]) continue;
    link.clear();
    for (const uint32_t* f = vf.begin(v); f != vf.end(v); ++f) {
      const uint32_t* t = &tris[3 * size_t(*f)];
      int c = t[0] == v ? 0 : t[1] == v ? 1 : 2;
      link.push_back({t[(c + 1) % 3], t[(c + 2) % 3]});
    }
    std::sort(link.begin(), link.end());
    targets.clear();
    for (auto& e : link) targets.push_back(e[1]);
    std::sort(targets.begin(), targets.end());
    // Start at a link vertex that no triangle points to (a path start), else anywhere (a cycle).
    uint32_t start = link[0][0];
    for (auto& e : link)
      if (!std::binary_search(targets.begin(), targets.end(), e[0])) {
        start = e[0];
        break;
      }
    size_t walked = 0;
    uint32_t at = start;
    for (;;) {
      auto it = std::lower_bound(link.begin(), link.end(), std::array<uint32_t, 2>{at, 0});
      if (it == link.end() || (*it)[0] != at) break;
      at = (*it)[1];
      if (++walked > link.size() || at == start) break;
    }
    if (walked != link.size()) r.nonmanifold_vertices++;
  }
  return r;
}

}  // namespace strata
