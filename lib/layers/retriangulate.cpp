#include "layers/retriangulate.h"


namespace strata {

namespace {

struct Table {
  Retriangulation candidates[kMaxPatchDegree + 1][2][kMaxRetriangulations];
  int count[kMaxPatchDegree + 1][2] = {};
};

void add_triangle(Retriangulation& t, int a, int b, int c) {
  t.triangles[t.triangle_count][0] = uint8_t(a);
  t.triangles[t.triangle_count][1] = uint8_t(b);
  t.triangles[t.triangle_count][2] = uint8_t(c);
  t.triangle_count++;
}

// Derives the new edges and valence changes from the triangles: every ring vertex loses the
// centre and gains one neighbour per new edge at it.
void finish(Retriangulation& t, int d, bool closed) {
  for (int i = 0; i < d; ++i) t.valence_change[i] = -1;
  for (int k = 0; k < t.triangle_count; ++k)
    for (int e = 0; e < 3; ++e) {
      int a = t.triangles[k][e], b = t.triangles[k][(e + 1) % 3];
      int lo = a < b ? a : b, hi = a < b ? b : a;
      bool side = hi - lo == 1 || (closed && lo == 0 && hi == d - 1);
      if (side) continue;
      bool seen = false;
      for (int j = 0; j < t.new_edge_count; ++j) seen |= t.new_edges[j][0] == lo && t.new_edges[j][1] == hi;
      if (seen) continue;
      t.new_edges[t.new_edge_count][0] = uint8_t(lo);
      t.new_edges[t.new_edge_count][1] = uint8_t(hi);
      t.new_edge_count++;
      t.valence_change[lo]++;
      t.valence_change[hi]++;
    }
}

Table build_table() {
  Table table;
  for (int d = kMinPatchDegree; d <= kMaxPatchDegree; ++d)
    for (int closed = 0; closed < 2; ++closed) {
      // Fans with apex k and k + d/2 coincide for d = 4 (and all three for d = 3): keep the first.
      int fans = d == 3 ? 1 : d == 4 ? 2 : d;
      int n = 0;
      for (int k = 0; k < fans; ++k) {
        Retriangulation& t = table.candidates[d][closed][n++];
        for (int i = 1; i <= d - 2; ++i) add_triangle(t, k, (k + i) % d, (k + i + 1) % d);
        finish(t, d, closed != 0);
      }
      if (closed && d == 6) {
        for (int s = 0; s < 2; ++s) {
          Retriangulation& t = table.candidates[d][closed][n++];
          add_triangle(t, s, s + 1, s + 2);
          add_triangle(t, s + 2, s + 3, s + 4);
          add_triangle(t, s + 4, (s + 5) % 6, s);
          add_triangle(t, s, s + 2, s + 4);
          finish(t, d, true);
        }
      }
      table.count[d][closed] = n;
    }
  return table;
}

const Table& table() {
  static const Table t = build_table();
  return t;
}

}  // namespace

int retriangulation_count(int degree, bool closed) {
  if (degree < kMinPatchDegree || degree > kMaxPatchDegree) return 0;
  return table().count[degree][closed ? 1 : 0];
}

const Retriangulation& retriangulation(int degree, bool closed, int candidate) {
  return table().candidates[degree][closed ? 1 : 0][candidate];
}

namespace {

// Cost of one candidate given the ring's valence offsets from 6, or -1 when unsafe.
inline int cost_of(const PatchHole& hole, const Retriangulation& t, const int* offset) {
  for (int j = 0; j < t.new_edge_count; ++j)
    if (hole.adjacent[t.new_edges[j][0]] >> t.new_edges[j][1] & 1) return -1;
  int cost = 0;
  for (int i = 0; i < hole.degree; ++i) {
    int x = offset[i] + t.valence_change[i];
    cost += x < 0 ? -x : x;
  }
  return cost;
}

}  // namespace

int retriangulation_cost(const PatchHole& hole, int candidate) {
  if (hole.closed && hole.degree == 3 && hole.ring_triangle_exists) return -1;
  int offset[kMaxPatchDegree];
  for (int i = 0; i < hole.degree; ++i) offset[i] = hole.valence[i] - 6;
  return cost_of(hole, retriangulation(hole.degree, hole.closed, candidate), offset);
}

int choose_retriangulation(const PatchHole& hole) {
  const int n = retriangulation_count(hole.degree, hole.closed);
  if (n == 0 || (hole.closed && hole.degree == 3 && hole.ring_triangle_exists)) return -1;
  const Retriangulation* candidates = table().candidates[hole.degree][hole.closed ? 1 : 0];
  int offset[kMaxPatchDegree];
  for (int i = 0; i < hole.degree; ++i) offset[i] = hole.valence[i] - 6;
  int best = -1, best_cost = 0;
  for (int c = 0; c < n; ++c) {
    int cost = cost_of(hole, candidates[c], offset);
    if (cost >= 0 && (best < 0 || cost < best_cost)) best = c, best_cost = cost;
  }
  return best;
}

}  // namespace strata
