#include "layers/base_traversal.h"

#include <algorithm>

#include "common/error.h"
#include "mesh/topology.h"

namespace strata {

BaseTraversal traverse_base(const uint32_t* indices, size_t index_count, uint32_t vertex_count,
                            const uint8_t* in_base) {
  std::vector<uint32_t> tris(indices, indices + index_count);
  canonicalize_triangles(tris);
  size_t n = tris.size() / 3;
  VertexFaces vf;
  build_vertex_faces(tris.data(), n, vertex_count, vf);

  const uint32_t kNone = ~0u;
  std::vector<uint32_t> position(vertex_count, kNone);
  BaseTraversal out;
  out.order.reserve(vertex_count);

  std::vector<uint8_t> visited(n, 0);
  std::vector<uint32_t> queue(n);
  for (size_t seed = 0; seed < n; ++seed) {
    if (visited[seed]) continue;
    size_t head = 0, tail = 0;
    visited[seed] = 1;
    queue[tail++] = uint32_t(seed);
    while (head < tail) {
      uint32_t f = queue[head++];
      const uint32_t* t = &tris[3 * size_t(f)];
      for (int c = 0; c < 3; ++c)
        if (position[t[c]] == kNone) {
          require(in_base[t[c]] != 0, "base traversal: a base triangle uses a vertex outside the base layer");
          position[t[c]] = uint32_t(out.order.size());
          out.order.push_back(t[c]);
        }
      for (int e = 0; e < 3; ++e) {
        uint32_t a = t[e], b = t[(e + 1) % 3];
        // Scan the end with fewer triangles (the result is the same set, in ascending order), so
        // that a vertex of huge valence does not make the walk quadratic.
        if (vf.count(b) < vf.count(a)) std::swap(a, b);
        for (const uint32_t* g = vf.begin(a); g != vf.end(a); ++g) {
          if (visited[*g]) continue;
          const uint32_t* u = &tris[3 * size_t(*g)];
          if (u[0] == b || u[1] == b || u[2] == b) {
            visited[*g] = 1;
            queue[tail++] = *g;
          }
        }
      }
    }
  }
  for (uint32_t v = 0; v < vertex_count; ++v)
    if (in_base[v] && position[v] == kNone) {
      position[v] = uint32_t(out.order.size());
      out.order.push_back(v);
    }

  // Earlier 1-ring neighbours, by position. A neighbour shows up once per shared triangle, so
  // mark what this vertex already collected (seen[p] == i).
  out.offsets.assign(out.order.size() + 1, 0);
  std::vector<uint32_t> earlier, seen(out.order.size(), kNone);
  for (size_t i = 0; i < out.order.size(); ++i) {
    uint32_t v = out.order[i];
    earlier.clear();
    for (const uint32_t* f = vf.begin(v); f != vf.end(v); ++f) {
      const uint32_t* t = &tris[3 * size_t(*f)];
      for (int c = 0; c < 3; ++c) {
        uint32_t p = position[t[c]];
        if (p < i && seen[p] != i) {
          seen[p] = uint32_t(i);
          earlier.push_back(p);
        }
      }
    }
    std::sort(earlier.begin(), earlier.end());
    for (uint32_t p : earlier) out.vertices.push_back(out.order[p]);
    out.offsets[i + 1] = uint32_t(out.vertices.size());
  }
  return out;
}

}  // namespace strata
