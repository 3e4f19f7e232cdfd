// choose_retriangulation() against a brute force over all triangulations of the hole.
#include "layers/retriangulate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

namespace strata {
namespace {

using Tri = std::array<int, 3>;

// Every triangulation of the polygon 0..d-1 (by recursion on the triangle at edge 0-(d-1)), as
// sorted sets of triangles, so that equal triangulations compare equal.
void all_triangulations(std::vector<int> poly, std::vector<std::set<std::set<int>>>& out, std::set<std::set<int>> acc) {
  if (poly.size() < 3) {
    out.push_back(acc);
    return;
  }
  std::vector<std::set<std::set<int>>> left_parts;
  for (size_t k = 1; k + 1 < poly.size(); ++k) {
    std::vector<int> left(poly.begin(), poly.begin() + long(k) + 1), right(poly.begin() + long(k), poly.end());
    std::vector<std::set<std::set<int>>> ls, rs;
    all_triangulations(left, ls, {});
    all_triangulations(right, rs, {});
    for (auto& l : ls)
      for (auto& r : rs) {
        std::set<std::set<int>> t = acc;
        t.insert(l.begin(), l.end());
        t.insert(r.begin(), r.end());
        t.insert({poly.front(), poly[k], poly.back()});
        out.push_back(t);
      }
  }
}

std::set<std::set<int>> as_set(const Retriangulation& t) {
  std::set<std::set<int>> s;
  for (int k = 0; k < t.triangle_count; ++k) s.insert({t.triangles[k][0], t.triangles[k][1], t.triangles[k][2]});
  return s;
}

// The spec's candidates, in the spec's order: fans k = 0..d-1 (duplicates included), then for a
// closed hexagon r0 r2 r4 and r1 r3 r5.
std::vector<std::set<std::set<int>>> spec_candidates(int d, bool closed) {
  std::vector<std::set<std::set<int>>> out;
  for (int k = 0; k < d; ++k) {
    std::set<std::set<int>> t;
    for (int i = 1; i <= d - 2; ++i) t.insert({k, (k + i) % d, (k + i + 1) % d});
    out.push_back(t);
  }
  if (closed && d == 6) {
    out.push_back({{0, 1, 2}, {2, 3, 4}, {4, 5, 0}, {0, 2, 4}});
    out.push_back({{1, 2, 3}, {3, 4, 5}, {5, 0, 1}, {1, 3, 5}});
  }
  return out;
}

TEST(Retriangulate, CandidateCountsAndShapes) {
  const int expected[2][7] = {{0, 0, 0, 1, 2, 5, 6}, {0, 0, 0, 1, 2, 5, 8}};
  for (int closed = 0; closed < 2; ++closed)
    for (int d = 3; d <= 6; ++d) {
      ASSERT_EQ(retriangulation_count(d, closed), expected[closed][d]);
      std::vector<int> polygon;
      for (int i = 0; i < d; ++i) polygon.push_back(i);
      std::vector<std::set<std::set<int>>> all;
      all_triangulations(polygon, all, {});
      std::set<std::set<std::set<int>>> distinct;
      for (int c = 0; c < retriangulation_count(d, closed); ++c) {
        const Retriangulation& t = retriangulation(d, closed, c);
        EXPECT_EQ(t.triangle_count, d - 2);
        distinct.insert(as_set(t));
        EXPECT_NE(std::find(all.begin(), all.end(), as_set(t)), all.end()) << "not a triangulation of the hole";
        // Same orientation as the ring: each triangle's positions increase cyclically.
        for (int k = 0; k < t.triangle_count; ++k) {
          int a = t.triangles[k][0], b = t.triangles[k][1], c2 = t.triangles[k][2];
          EXPECT_EQ((b - a + d) % d + (c2 - b + d) % d + (a - c2 + d) % d, d);
        }
      }
      EXPECT_EQ(int(distinct.size()), retriangulation_count(d, closed)) << "candidates must be distinct";
    }
  EXPECT_EQ(retriangulation_count(2, true), 0);
  EXPECT_EQ(retriangulation_count(7, true), 0);
}

TEST(Retriangulate, ChoiceEqualsBruteForce) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 20000; ++trial) {
    PatchHole hole;
    hole.degree = 3 + int(rng() % 4);
    hole.closed = rng() % 3 != 0;
    const int d = hole.degree;
    for (int i = 0; i < d; ++i) hole.valence[i] = 2 + int(rng() % 9);
    // Extra edges between ring vertices, rarely.
    for (int i = 0; i < d; ++i)
      for (int j = i + 2; j < d; ++j)
        if (rng() % 8 == 0) hole.adjacent[i] |= uint8_t(1 << j), hole.adjacent[j] |= uint8_t(1 << i);
    hole.ring_triangle_exists = d == 3 && rng() % 4 == 0;

    // Brute force: each spec candidate's new valences counted from its edge set.
    int best = -1, best_cost = 0;
    auto cands = spec_candidates(d, hole.closed);
    std::set<std::set<int>> chosen_shape;
    for (auto& cand : cands) {
      std::set<std::pair<int, int>> edges;
      for (auto& t : cand) {
        std::vector<int> v(t.begin(), t.end());
        edges.insert({v[0], v[1]}), edges.insert({v[1], v[2]}), edges.insert({v[0], v[2]});
      }
      bool safe = !(hole.closed && d == 3 && hole.ring_triangle_exists);
      int cost = 0;
      for (int i = 0; i < d; ++i) {
        int valence = hole.valence[i] - 1;  // loses the centre
        for (auto& e : edges) {
          bool side = e.second - e.first == 1 || (hole.closed && e.first == 0 && e.second == d - 1);
          if (side || (e.first != i && e.second != i)) continue;
          valence++;
        }
        cost += std::abs(valence - 6);
      }
      for (auto& e : edges) {
        bool side = e.second - e.first == 1 || (hole.closed && e.first == 0 && e.second == d - 1);
        if (!side && (hole.adjacent[e.first] >> e.second & 1)) safe = false;
      }
      if (safe && (best < 0 || cost < best_cost)) best = 1, best_cost = cost, chosen_shape = cand;
    }
    int c = choose_retriangulation(hole);
    if (best < 0) {
      EXPECT_EQ(c, -1);
    } else {
      ASSERT_GE(c, 0);
      EXPECT_EQ(as_set(retriangulation(d, hole.closed, c)), chosen_shape) << "trial " << trial;
      EXPECT_EQ(retriangulation_cost(hole, c), best_cost);
    }
  }
}

}  // namespace
}  // namespace strata
