// Property tests of strata::decompose() on generated and hand-made meshes (issue 3).
#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "common/error.h"
#include "layers/layers.h"
#include "reference.h"
#include "synth/synth.h"

namespace strata::test {
namespace {

Layers run(const std::vector<uint32_t>& tris, uint32_t vertex_count, int layer_count) {
  DecomposeOptions options;
  options.layer_count = layer_count;
  return decompose(tris.data(), tris.size(), vertex_count, options);
}

void check(const std::vector<uint32_t>& tris, uint32_t vertex_count, int layer_count, const std::string& what) {
  Layers layers = run(tris, vertex_count, layer_count);
  if (layer_count > 0) {
    EXPECT_EQ(layers.layer_count, layer_count) << what;
  }
  check_decomposition(tris, vertex_count, layers, true, what);
}

size_t removed(const Layers& layers) {
  size_t n = 0;
  for (int l = 2; l <= layers.layer_count; ++l) n += layers.vertices[l - 1].size();
  return n;
}

TEST(Decompose, ClosedSphere) {
  for (int s = 1; s <= 3; ++s) {
    MeshSequence m = synth::closed_surface(s, 1);
    check(m.indices, m.vertex_count, 0, "icosphere " + std::to_string(s));
    check(m.indices, m.vertex_count, 4, "icosphere 4 layers " + std::to_string(s));
  }
}

TEST(Decompose, Torus) {
  MeshSequence m = synth::torus(32, 16, 1);
  Layers layers = run(m.indices, m.vertex_count, 6);
  check_decomposition(m.indices, m.vertex_count, layers, true, "torus");
  // A regular valence-6 grid: every round removes a good share (growth well above 1.2).
  size_t below = m.vertex_count;
  for (int l = 6; l >= 2; --l) {
    size_t coarse = below - layers.vertices[l - 1].size();
    EXPECT_GT(double(below) / double(coarse), 1.2) << "layer " << l;
    below = coarse;
  }
}

TEST(Decompose, OpenSheetBoundaries) {
  MeshSequence m = synth::cloth_sheet(16, 1);
  Layers layers = run(m.indices, m.vertex_count, 6);
  check_decomposition(m.indices, m.vertex_count, layers, true, "sheet");
  // Boundary vertices are removed too (open fans).
  TopologyReport r = analyze_topology(m.indices.data(), m.indices.size(), m.vertex_count);
  ASSERT_GT(r.boundary_edges, 0u);
  bool boundary_removed = false;
  for (int l = 2; l <= layers.layer_count; ++l) {
    RefMesh lod(layers.lod_indices[l - 1], m.vertex_count);
    for (uint32_t v : layers.vertices[l - 1]) boundary_removed |= !reference_fan(lod, v).closed;
  }
  EXPECT_TRUE(boundary_removed);
}

TEST(Decompose, ComponentsAndIsolatedVertex) {
  MeshSequence m = synth::components(1, 1, true);
  Layers layers = run(m.indices, m.vertex_count, 0);
  check_decomposition(m.indices, m.vertex_count, layers, true, "components");
  uint32_t isolated = m.vertex_count - 1;
  EXPECT_EQ(layers.layer_of_vertex[isolated], 1);
  EXPECT_EQ(layers.vertices[0].back(), isolated);
  EXPECT_EQ(layers.neighbour_count(isolated), 0u);
}

TEST(Decompose, UvSeamCylinder) {
  MeshSequence m = synth::uv_seam_cylinder(16, 10, 1);
  check(m.indices, m.vertex_count, 5, "seam cylinder");
}

TEST(Decompose, SmallSolids) {
  // Tetrahedron: removing any vertex would duplicate the opposite face, so nothing is removed.
  std::vector<uint32_t> tet = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
  Layers t = run(tet, 4, 3);
  check_decomposition(tet, 4, t, true, "tetrahedron");
  EXPECT_EQ(removed(t), 0u);
  // Octahedron: valence 4 everywhere; one removal leaves a square pyramid-like closed mesh.
  std::vector<uint32_t> oct = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  Layers o = run(oct, 6, 3);
  check_decomposition(oct, 6, o, true, "octahedron");
  EXPECT_GE(removed(o), 1u);
  // Single triangle, empty mesh, no vertices.
  check({0, 1, 2}, 3, 0, "one triangle");
  check({}, 5, 0, "no triangles");
  check({}, 0, 0, "nothing");
  check({}, 0, 3, "nothing, 3 layers");
}

TEST(Decompose, NonManifoldAndDegenerateInput) {
  MeshSequence m = synth::closed_surface(2, 1);
  std::vector<uint32_t> t = m.indices;
  const uint32_t V = m.vertex_count;
  // A duplicate triangle, a flipped duplicate, a fin (third triangle on an edge), degenerate
  // triangles, and a bow-tie (two fans meeting at vertex 0 via a far-away extra fan).
  t.insert(t.end(), {m.indices[0], m.indices[1], m.indices[2]});
  t.insert(t.end(), {m.indices[5], m.indices[4], m.indices[3]});
  t.insert(t.end(), {m.indices[6], m.indices[7], V});
  t.insert(t.end(), {m.indices[9], m.indices[9], m.indices[10]});
  t.insert(t.end(), {V + 1, V + 1, V + 1});
  t.insert(t.end(), {100, V + 2, V + 3});
  const uint32_t vc = V + 4;
  Layers layers = run(t, vc, 0);
  check_decomposition(t, vc, layers, true, "non-manifold sphere");
  TopologyReport in = analyze_topology(t.data(), t.size(), vc);
  EXPECT_GT(in.nonmanifold_edges + in.duplicate_triangles, 0u);
  // Vertices on a non-manifold edge or at a non-manifold vertex are never centres.
  for (uint32_t v : {m.indices[0], m.indices[1], m.indices[2], m.indices[3], m.indices[4], m.indices[5],
                     m.indices[6], m.indices[7], uint32_t(100)})
    EXPECT_EQ(layers.layer_of_vertex[v], 1) << v;
  // Vertex V + 1 is referenced only by a degenerate triangle: unreferenced, base, empty neighbourhood.
  EXPECT_EQ(layers.layer_of_vertex[V + 1], 1);
  EXPECT_EQ(layers.neighbour_count(V + 1), 0u);
}

TEST(Decompose, InconsistentOrientation) {
  MeshSequence m = synth::closed_surface(2, 1);
  std::vector<uint32_t> t = m.indices;
  std::swap(t[31], t[32]);  // flip triangle 10
  Layers layers = run(t, m.vertex_count, 0);
  check_decomposition(t, m.vertex_count, layers, true, "flipped triangle");
  for (int k = 30; k < 33; ++k) EXPECT_EQ(layers.layer_of_vertex[t[k]], 1);
}

TEST(Decompose, RandomSoupsNeverBreak) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 150; ++trial) {
    uint32_t V = 4 + rng() % 40;
    size_t n = 1 + rng() % 80;
    std::vector<uint32_t> t;
    for (size_t i = 0; i < 3 * n; ++i) t.push_back(rng() % V);
    Layers layers = run(t, V, trial % 4 == 0 ? 0 : int(1 + trial % 7));
    check_decomposition(t, V, layers, true, "soup " + std::to_string(trial));
    if (HasFatalFailure()) return;
  }
}

TEST(Decompose, RandomDisksWithHoles) {
  // A sheet with random triangles removed: holes, pinched vertices, dangling triangles.
  std::mt19937 rng(7);
  MeshSequence m = synth::cloth_sheet(12, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<uint32_t> t;
    for (size_t i = 0; i < m.indices.size(); i += 3)
      if (rng() % 5 != 0) t.insert(t.end(), m.indices.begin() + i, m.indices.begin() + i + 3);
    check(t, m.vertex_count, int(2 + trial % 6), "holey sheet " + std::to_string(trial));
    if (HasFatalFailure()) return;
  }
}

TEST(Decompose, LayerCounts) {
  MeshSequence m = synth::closed_surface(3, 1);
  Layers one = run(m.indices, m.vertex_count, 1);
  EXPECT_EQ(one.layer_count, 1);
  EXPECT_EQ(one.vertices[0].size(), m.vertex_count);
  EXPECT_EQ(one.lod_indices[0], m.indices);
  check_decomposition(m.indices, m.vertex_count, one, true, "one layer");
  // More layers than the mesh supports: the extra rounds are empty or tiny, and still valid.
  Layers many = run(m.indices, m.vertex_count, 20);
  EXPECT_EQ(many.layer_count, 20);
  check_decomposition(m.indices, m.vertex_count, many, false, "20 layers");
  // Automatic: at most 12 layers, and each kept round removed >= 5% of what it started from.
  Layers autol = run(m.indices, m.vertex_count, 0);
  EXPECT_LE(autol.layer_count, 12);
  EXPECT_GE(autol.layer_count, 4);
  size_t below = m.vertex_count;
  for (int l = autol.layer_count; l >= 2; --l) {
    EXPECT_GE(autol.vertices[l - 1].size() * 20, below) << "layer " << l;
    below -= autol.vertices[l - 1].size();
  }
}

TEST(Decompose, RejectsBadInput) {
  std::vector<uint32_t> t = {0, 1, 2, 0, 2, 3};
  EXPECT_THROW(run({0, 1, 5}, 3, 0), Error);
  EXPECT_THROW(decompose(t.data(), 5, 4, {}), Error);
  EXPECT_THROW(run(t, 4, -1), Error);
  EXPECT_THROW(run(t, 4, 256), Error);
  EXPECT_NO_THROW(run(t, 4, 255));
}

bool same(const Layers& a, const Layers& b) {
  return a.layer_count == b.layer_count && a.layer_of_vertex == b.layer_of_vertex && a.vertices == b.vertices &&
         a.neighbour_offsets == b.neighbour_offsets && a.neighbour_vertices == b.neighbour_vertices &&
         a.lod_indices == b.lod_indices;
}

TEST(Decompose, Deterministic) {
  MeshSequence m = synth::components(2, 1, true);
  EXPECT_TRUE(same(run(m.indices, m.vertex_count, 0), run(m.indices, m.vertex_count, 0)));
}

// The result depends on the oriented triangles as a set, not on their order in the list or on
// which corner a triangle starts at.
TEST(Decompose, IndependentOfTriangleOrderAndRotation) {
  MeshSequence m = synth::uv_seam_cylinder(20, 12, 1);
  std::vector<uint32_t> t = m.indices;
  size_t n = t.size() / 3;
  std::vector<size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(99));
  std::vector<uint32_t> shuffled;
  for (size_t i = 0; i < n; ++i) {
    int r = int(i % 3);
    for (int k = 0; k < 3; ++k) shuffled.push_back(t[3 * perm[i] + (k + r) % 3]);
  }
  Layers a = run(t, m.vertex_count, 6), b = run(shuffled, m.vertex_count, 6);
  EXPECT_EQ(a.layer_of_vertex, b.layer_of_vertex);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.neighbour_offsets, b.neighbour_offsets);
  EXPECT_EQ(a.neighbour_vertices, b.neighbour_vertices);
  for (int l = 1; l <= 6; ++l) EXPECT_EQ(canonical(a.lod_indices[l - 1]), canonical(b.lod_indices[l - 1]));
}

// Seeds and ring starts use vertex indices, so a relabelling gives the same decomposition exactly
// when it preserves the order of the indices. Here: spread the ids out with unused ids between.
TEST(Decompose, OrderPreservingRelabellingGivesTheSameLayers) {
  MeshSequence m = synth::closed_surface(3, 1);
  auto map = [](uint32_t v) { return 3 * v + 1; };
  std::vector<uint32_t> t;
  for (uint32_t v : m.indices) t.push_back(map(v));
  const uint32_t vc = 3 * m.vertex_count + 2;
  Layers a = run(m.indices, m.vertex_count, 5), b = run(t, vc, 5);
  check_decomposition(t, vc, b, false, "spread ids");
  for (int l = 1; l <= 5; ++l) {
    std::vector<uint32_t> mapped;
    for (uint32_t v : a.vertices[l - 1]) mapped.push_back(map(v));
    std::vector<uint32_t> bl = b.vertices[l - 1];
    if (l == 1) bl.resize(mapped.size());  // the unused ids follow at the end of the base order
    EXPECT_EQ(bl, mapped) << "layer " << l;
    std::vector<uint32_t> lod;
    for (uint32_t v : a.lod_indices[l - 1]) lod.push_back(map(v));
    EXPECT_EQ(b.lod_indices[l - 1], lod);
  }
  for (uint32_t v = 0; v < m.vertex_count; ++v) {
    std::vector<uint32_t> ring;
    for (uint32_t u : ring_of(a, v)) ring.push_back(map(u));
    EXPECT_EQ(ring_of(b, map(v)), ring);
  }
}

// A general permutation changes the result, but not its validity or (much) its shape.
TEST(Decompose, PermutedVerticesStillValid) {
  MeshSequence m = synth::closed_surface(3, 1);
  std::vector<uint32_t> perm(m.vertex_count);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  std::vector<uint32_t> t;
  for (uint32_t v : m.indices) t.push_back(perm[v]);
  Layers a = run(m.indices, m.vertex_count, 5), b = run(t, m.vertex_count, 5);
  check_decomposition(t, m.vertex_count, b, true, "permuted");
  double ra = double(a.vertices[0].size()), rb = double(b.vertices[0].size());
  EXPECT_LT(std::abs(ra - rb) / ra, 0.25);
}

}  // namespace
}  // namespace strata::test

namespace strata::test {
namespace {

// A vertex of huge valence (a fan of 200000 triangles, every rim vertex next to the hub): the
// decomposition stays linear (a quadratic scan of the hub's neighbours would take minutes).
TEST(Decompose, HugeValenceHubStaysLinear) {
  const uint32_t rim = 200000;
  std::vector<uint32_t> t;
  for (uint32_t i = 0; i < rim; ++i) t.insert(t.end(), {0, 1 + i, 1 + (i + 1) % rim});
  Layers layers = run(t, rim + 1, 4);
  EXPECT_EQ(layers.layer_of_vertex[0], 1);
  EXPECT_GT(removed(layers), rim / 4);
  // The checks without the (slow, set-based) reference implementation.
  check_decomposition(t, rim + 1, layers, false, "hub");
}

}  // namespace
}  // namespace strata::test
