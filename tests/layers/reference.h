// Test-only reference implementation of the layer decomposition, written for clarity with
// std::set / std::map and none of the library's data structures, plus the property checks every
// decomposition must pass. Slow (n log n per step), meant for meshes of a few thousand triangles.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "layers/layers.h"
#include "mesh/topology.h"

namespace strata::test {

using Tri = std::array<uint32_t, 3>;

inline std::vector<uint32_t> canonical(std::vector<uint32_t> t) {
  canonicalize_triangles(t);
  return t;
}

inline std::vector<uint32_t> without_degenerate(const std::vector<uint32_t>& t) {
  return drop_degenerate_triangles(t.data(), t.size());
}

// A triangle multiset with undirected edge multiplicities and neighbour sets.
class RefMesh {
 public:
  RefMesh(const std::vector<uint32_t>& tris, uint32_t vertex_count) : faces_of_(vertex_count), nbrs_(vertex_count) {
    for (size_t i = 0; i + 2 < tris.size(); i += 3) add({tris[i], tris[i + 1], tris[i + 2]});
  }
  size_t add(const Tri& t) {
    tris_.push_back(t);
    alive_.push_back(true);
    for (int k = 0; k < 3; ++k) {
      faces_of_[t[k]].push_back(tris_.size() - 1);
      uint32_t a = t[k], b = t[(k + 1) % 3];
      if (edges_[key(a, b)]++ == 0) nbrs_[a].insert(b), nbrs_[b].insert(a);
    }
    return tris_.size() - 1;
  }
  void remove(size_t id) {
    alive_[id] = false;
    const Tri& t = tris_[id];
    for (int k = 0; k < 3; ++k) {
      uint32_t a = t[k], b = t[(k + 1) % 3];
      if (--edges_[key(a, b)] == 0) edges_.erase(key(a, b)), nbrs_[a].erase(b), nbrs_[b].erase(a);
    }
  }
  std::vector<size_t> star(uint32_t v) const {
    std::vector<size_t> s;
    for (size_t f : faces_of_[v])
      if (alive_[f]) s.push_back(f);
    return s;
  }
  const Tri& tri(size_t id) const { return tris_[id]; }
  const std::set<uint32_t>& neighbours(uint32_t v) const { return nbrs_[v]; }
  bool has_edge(uint32_t a, uint32_t b) const { return edges_.count(key(a, b)) != 0; }
  bool has_triangle_on(uint32_t a, uint32_t b, uint32_t c) const {
    for (size_t f : faces_of_[a]) {
      if (!alive_[f]) continue;
      std::set<uint32_t> s(tris_[f].begin(), tris_[f].end()), w{a, b, c};
      if (s == w) return true;
    }
    return false;
  }
  std::vector<uint32_t> triangles() const {
    std::vector<uint32_t> out;
    for (size_t i = 0; i < tris_.size(); ++i)
      if (alive_[i]) out.insert(out.end(), tris_[i].begin(), tris_[i].end());
    return out;
  }

 private:
  static std::pair<uint32_t, uint32_t> key(uint32_t a, uint32_t b) { return {std::min(a, b), std::max(a, b)}; }
  std::vector<Tri> tris_;
  std::vector<bool> alive_;
  std::vector<std::vector<size_t>> faces_of_;
  std::map<std::pair<uint32_t, uint32_t>, int> edges_;
  std::vector<std::set<uint32_t>> nbrs_;
};

struct RefFan {
  bool ok = false;
  bool closed = false;
  std::vector<uint32_t> ring;
};

// v's triangles as one consistently oriented fan (ring by the documented start rule), if they are.
inline RefFan reference_fan(const RefMesh& m, uint32_t v) {
  RefFan fan;
  std::map<uint32_t, uint32_t> next;
  std::set<uint32_t> targets;
  for (size_t f : m.star(v)) {
    const Tri& t = m.tri(f);
    int c = t[0] == v ? 0 : t[1] == v ? 1 : 2;
    uint32_t a = t[(c + 1) % 3], b = t[(c + 2) % 3];
    if (next.count(a) || targets.count(b)) return fan;
    next[a] = b;
    targets.insert(b);
  }
  if (next.empty()) return fan;
  std::vector<uint32_t> starts;
  for (auto& [a, b] : next)
    if (!targets.count(a)) starts.push_back(a);
  if (starts.size() > 1) return fan;
  fan.closed = starts.empty();
  uint32_t at = fan.closed ? next.begin()->first : starts[0];  // map order: lowest index first
  const uint32_t first = at;
  for (size_t n = 0; n < next.size(); ++n) {
    fan.ring.push_back(at);
    at = next.at(at);
    if (fan.closed && at == first) break;
    if (!fan.closed && !next.count(at)) break;
  }
  if (!fan.closed) fan.ring.push_back(at);
  size_t used = fan.closed ? fan.ring.size() : fan.ring.size() - 1;
  fan.ok = used == next.size();
  return fan;
}

// Candidate triangulations exactly as the spec lists them (all d fans, duplicates included, then
// the two hexagon patterns), as ring positions.
inline std::vector<std::vector<Tri>> reference_candidates(int d, bool closed) {
  std::vector<std::vector<Tri>> out;
  for (int k = 0; k < d; ++k) {
    std::vector<Tri> c;
    for (int i = 1; i <= d - 2; ++i) c.push_back({uint32_t(k), uint32_t((k + i) % d), uint32_t((k + i + 1) % d)});
    out.push_back(c);
  }
  if (closed && d == 6) {
    out.push_back({{0, 1, 2}, {2, 3, 4}, {4, 5, 0}, {0, 2, 4}});
    out.push_back({{1, 2, 3}, {3, 4, 5}, {5, 0, 1}, {1, 3, 5}});
  }
  return out;
}

struct RefRound {
  std::vector<uint32_t> removed;
  std::vector<std::vector<uint32_t>> rings;
  std::vector<uint32_t> triangles;
};

// One round of conquest + removal on `tris`, by the spec, with brute-force candidate evaluation:
// every candidate is applied to the mesh, the ring valences are counted, and it is undone.
inline RefRound reference_round(const std::vector<uint32_t>& tris, uint32_t vertex_count) {
  RefMesh m(tris, vertex_count);
  std::vector<bool> visited(vertex_count, false);
  std::set<size_t> tagged;
  std::vector<std::pair<uint32_t, RefFan>> patches;
  for (uint32_t seed = 0; seed < vertex_count; ++seed) {
    if (visited[seed]) continue;
    std::vector<uint32_t> queue{seed};
    visited[seed] = true;
    for (size_t head = 0; head < queue.size(); ++head) {
      uint32_t v = queue[head];
      size_t valence = m.neighbours(v).size();
      bool free = true;
      for (size_t f : m.star(v)) free &= !tagged.count(f);
      if (free && valence >= 3 && valence <= 6) {
        RefFan fan = reference_fan(m, v);
        if (fan.ok) {
          for (size_t f : m.star(v)) tagged.insert(f);
          patches.emplace_back(v, fan);
        }
      }
      for (uint32_t u : m.neighbours(v))  // std::set: ascending
        if (!visited[u]) visited[u] = true, queue.push_back(u);
    }
  }
  RefRound out;
  for (auto& [v, fan] : patches) {
    const std::vector<uint32_t>& r = fan.ring;
    const int d = int(r.size());
    auto is_side = [&](int i, int j) {
      int lo = std::min(i, j), hi = std::max(i, j);
      return hi - lo == 1 || (fan.closed && lo == 0 && hi == d - 1);
    };
    int best = -1, best_cost = 0;
    std::vector<std::vector<Tri>> candidates = reference_candidates(d, fan.closed);
    for (size_t c = 0; c < candidates.size(); ++c) {
      // Unsafe: a new edge that exists already, or a new triangle that exists already (the star's
      // triangles contain v, so they never match).
      bool safe = true;
      for (const Tri& t : candidates[c]) {
        for (int e = 0; e < 3; ++e)
          if (!is_side(int(t[e]), int(t[(e + 1) % 3])) && m.has_edge(r[t[e]], r[t[(e + 1) % 3]])) safe = false;
        if (m.has_triangle_on(r[t[0]], r[t[1]], r[t[2]])) safe = false;
      }
      if (!safe) continue;
      std::vector<Tri> star;
      for (size_t f : m.star(v)) star.push_back(m.tri(f)), m.remove(f);
      std::vector<size_t> added;
      for (const Tri& t : candidates[c]) added.push_back(m.add({r[t[0]], r[t[1]], r[t[2]]}));
      int cost = 0;
      for (uint32_t u : r) cost += std::abs(int(m.neighbours(u).size()) - 6);
      for (size_t f : added) m.remove(f);
      for (const Tri& t : star) m.add(t);
      if (best < 0 || cost < best_cost) best = int(c), best_cost = cost;
    }
    if (best < 0) continue;
    for (size_t f : m.star(v)) m.remove(f);
    for (const Tri& t : candidates[size_t(best)]) m.add({r[t[0]], r[t[1]], r[t[2]]});
    out.removed.push_back(v);
    out.rings.push_back(r);
  }
  out.triangles = m.triangles();
  return out;
}

// Base traversal by its definition, on small meshes.
inline std::vector<uint32_t> reference_base_order(const std::vector<uint32_t>& base_tris, const std::vector<uint8_t>& layer_of_vertex) {
  std::vector<uint32_t> t = canonical(base_tris);
  size_t n = t.size() / 3;
  std::vector<bool> visited(n, false), placed(layer_of_vertex.size(), false);
  std::vector<uint32_t> order;
  for (size_t seed = 0; seed < n; ++seed) {
    if (visited[seed]) continue;
    std::vector<size_t> queue{seed};
    visited[seed] = true;
    for (size_t head = 0; head < queue.size(); ++head) {
      size_t f = queue[head];
      for (int c = 0; c < 3; ++c)
        if (!placed[t[3 * f + c]]) placed[t[3 * f + c]] = true, order.push_back(t[3 * f + c]);
      for (int e = 0; e < 3; ++e) {
        uint32_t a = t[3 * f + e], b = t[3 * f + (e + 1) % 3];
        for (size_t g = 0; g < n; ++g) {
          if (visited[g]) continue;
          std::set<uint32_t> s{t[3 * g], t[3 * g + 1], t[3 * g + 2]};
          if (s.count(a) && s.count(b)) visited[g] = true, queue.push_back(g);
        }
      }
    }
  }
  for (uint32_t v = 0; v < layer_of_vertex.size(); ++v)
    if (layer_of_vertex[v] == 1 && !placed[v]) order.push_back(v);
  return order;
}

std::vector<uint32_t> ring_of(const Layers& layers, uint32_t v);

// Properties every decomposition satisfies (issue 3, "Tests"). `input` may hold degenerate
// triangles. Uses the reference implementation when `with_reference` (small meshes only).
void check_decomposition(const std::vector<uint32_t>& input, uint32_t vertex_count, const Layers& layers,
                         bool with_reference, const std::string& what);

}  // namespace strata::test
