#include "reference.h"

namespace strata::test {

std::vector<uint32_t> ring_of(const Layers& layers, uint32_t v) {
  return std::vector<uint32_t>(layers.neighbours_begin(v), layers.neighbours_begin(v) + layers.neighbour_count(v));
}

void check_decomposition(const std::vector<uint32_t>& input, uint32_t vertex_count, const Layers& layers,
                         bool with_reference, const std::string& what) {
  SCOPED_TRACE(what);
  const int L = layers.layer_count;
  ASSERT_GE(L, 1);
  ASSERT_EQ(layers.vertices.size(), size_t(L));
  ASSERT_EQ(layers.lod_indices.size(), size_t(L));
  ASSERT_EQ(layers.layer_of_vertex.size(), size_t(vertex_count));
  ASSERT_EQ(layers.neighbour_offsets.size(), size_t(vertex_count) + 1);
  ASSERT_EQ(layers.neighbour_offsets.back(), layers.neighbour_vertices.size());
  for (uint32_t v = 0; v < vertex_count; ++v) ASSERT_LE(layers.neighbour_offsets[v], layers.neighbour_offsets[v + 1]);

  // Disjoint and covering, consistent with layer_of_vertex.
  std::vector<int> seen(vertex_count, 0);
  for (int l = 1; l <= L; ++l)
    for (uint32_t v : layers.vertices[l - 1]) {
      ASSERT_LT(v, vertex_count);
      seen[v]++;
      EXPECT_EQ(layers.layer_of_vertex[v], l) << "vertex " << v;
    }
  for (uint32_t v = 0; v < vertex_count; ++v) ASSERT_EQ(seen[v], 1) << "vertex " << v << " is in " << seen[v] << " layers";

  // LOD L is the input without degenerate triangles; LOD l uses exactly the referenced part of V_1..V_l.
  std::vector<uint32_t> finest = without_degenerate(input);
  EXPECT_EQ(layers.lod_indices[L - 1], finest);
  std::vector<bool> referenced(vertex_count, false);
  for (uint32_t v : finest) referenced[v] = true;
  for (int l = 1; l <= L; ++l) {
    const std::vector<uint32_t>& lod = layers.lod_indices[l - 1];
    ASSERT_EQ(lod.size() % 3, 0u);
    std::vector<bool> used(vertex_count, false);
    for (size_t i = 0; i < lod.size(); i += 3) {
      ASSERT_TRUE(lod[i] != lod[i + 1] && lod[i + 1] != lod[i + 2] && lod[i] != lod[i + 2]) << "degenerate LOD triangle";
      for (int k = 0; k < 3; ++k) used[lod[i + k]] = true;
    }
    for (uint32_t v = 0; v < vertex_count; ++v)
      ASSERT_EQ(used[v], referenced[v] && layers.layer_of_vertex[v] <= l) << "LOD " << l << " vertex " << v;
  }

  // Interleaving, rings, and the triangle count identity per round.
  for (int l = L; l >= 2; --l) {
    RefMesh m(layers.lod_indices[l - 1], vertex_count);
    size_t expected = layers.lod_indices[l - 1].size() / 3;
    for (uint32_t v : layers.vertices[l - 1]) {
      for (uint32_t u : m.neighbours(v)) ASSERT_LT(layers.layer_of_vertex[u], l) << "neighbour " << u << " of " << v;
      RefFan fan = reference_fan(m, v);
      ASSERT_TRUE(fan.ok) << "removed vertex " << v << " was not one fan in LOD " << l;
      ASSERT_GE(fan.ring.size(), 3u);
      ASSERT_LE(fan.ring.size(), 6u);
      EXPECT_EQ(ring_of(layers, v), fan.ring) << "ring of " << v;
      expected -= fan.closed ? 2 : 1;  // d triangles -> d - 2, or d - 1 -> d - 2 at a boundary
    }
    EXPECT_EQ(layers.lod_indices[l - 2].size() / 3, expected) << "triangle count after removing layer " << l;
  }

  // Topology: manifold stays manifold (same Euler characteristic, closed stays closed); nothing
  // gets worse on other inputs.
  TopologyReport in = analyze_topology(finest.data(), finest.size(), vertex_count);
  for (int l = L - 1; l >= 1; --l) {
    const std::vector<uint32_t>& lod = layers.lod_indices[l - 1];
    TopologyReport r = analyze_topology(lod.data(), lod.size(), vertex_count);
    if (in.oriented_manifold()) {
      EXPECT_TRUE(r.oriented_manifold()) << "LOD " << l;
      EXPECT_EQ(r.euler_characteristic(lod.size() / 3), in.euler_characteristic(finest.size() / 3)) << "LOD " << l;
      if (in.boundary_edges == 0) {
        EXPECT_EQ(r.boundary_edges, 0u) << "LOD " << l;
      }
    } else {
      EXPECT_LE(r.nonmanifold_edges, in.nonmanifold_edges) << "LOD " << l;
      EXPECT_LE(r.inconsistent_edges, in.inconsistent_edges) << "LOD " << l;
      EXPECT_LE(r.duplicate_triangles, in.duplicate_triangles) << "LOD " << l;
    }
  }

  // Base layer: neighbourhood = earlier LOD-1 neighbours, in traversal order.
  {
    RefMesh base(layers.lod_indices[0], vertex_count);
    const std::vector<uint32_t>& order = layers.vertices[0];
    std::vector<size_t> position(vertex_count, SIZE_MAX);
    for (size_t i = 0; i < order.size(); ++i) position[order[i]] = i;
    for (size_t i = 0; i < order.size(); ++i) {
      std::vector<uint32_t> expected;
      for (uint32_t u : base.neighbours(order[i]))
        if (position[u] < i) expected.push_back(u);
      std::sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) { return position[a] < position[b]; });
      EXPECT_EQ(ring_of(layers, order[i]), expected) << "base vertex " << order[i];
    }
    // Unreferenced vertices come last, ascending.
    bool tail = false;
    for (uint32_t v : order) {
      if (!referenced[v]) {
        tail = true;
      } else {
        ASSERT_FALSE(tail) << "referenced base vertex after an unreferenced one";
      }
    }
    if (with_reference) {
      EXPECT_EQ(order, reference_base_order(layers.lod_indices[0], layers.layer_of_vertex));
    }
  }

  // Each round equals the reference: same centres in the same order, same rings, same triangles.
  if (with_reference)
    for (int l = L; l >= 2; --l) {
      RefRound round = reference_round(layers.lod_indices[l - 1], vertex_count);
      ASSERT_EQ(round.removed, layers.vertices[l - 1]) << "layer " << l;
      for (size_t i = 0; i < round.removed.size(); ++i) ASSERT_EQ(ring_of(layers, round.removed[i]), round.rings[i]);
      ASSERT_EQ(canonical(round.triangles), canonical(layers.lod_indices[l - 2])) << "LOD " << l - 1;
    }
}

}  // namespace strata::test
