#include "mesh/topology.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace strata {
namespace {

const std::vector<uint32_t> kTetrahedron = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};

TEST(Topology, VertexFaces) {
  VertexFaces vf;
  build_vertex_faces(kTetrahedron.data(), 4, 5, vf);
  ASSERT_EQ(vf.offsets.size(), 6u);
  EXPECT_EQ(vf.count(0), 3u);
  EXPECT_EQ(vf.count(4), 0u);
  std::vector<uint32_t> f0(vf.begin(0), vf.end(0));
  EXPECT_EQ(f0, (std::vector<uint32_t>{0, 1, 3}));
}

TEST(Topology, Checks) {
  EXPECT_THROW(check_indices(kTetrahedron.data(), 11, 4), Error);
  EXPECT_THROW(check_indices(kTetrahedron.data(), 12, 3), Error);
  EXPECT_NO_THROW(check_indices(kTetrahedron.data(), 12, 4));
  std::vector<uint32_t> t = {0, 1, 1, 0, 1, 2, 2, 2, 2};
  EXPECT_EQ(drop_degenerate_triangles(t.data(), t.size()), (std::vector<uint32_t>{0, 1, 2}));
}

TEST(Topology, Canonical) {
  std::vector<uint32_t> a = {2, 0, 1, 3, 1, 0};
  canonicalize_triangles(a);
  EXPECT_EQ(a, (std::vector<uint32_t>{0, 1, 2, 0, 3, 1}));
}

TEST(Topology, Report) {
  TopologyReport r = analyze_topology(kTetrahedron.data(), kTetrahedron.size(), 4);
  EXPECT_TRUE(r.closed_oriented_manifold());
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.euler_characteristic(4), 2);

  std::vector<uint32_t> open = {0, 1, 2, 0, 2, 3};
  r = analyze_topology(open.data(), open.size(), 4);
  EXPECT_TRUE(r.oriented_manifold());
  EXPECT_EQ(r.boundary_edges, 4u);

  std::vector<uint32_t> flipped = {0, 1, 2, 0, 3, 2};
  r = analyze_topology(flipped.data(), flipped.size(), 4);
  EXPECT_EQ(r.inconsistent_edges, 1u);

  std::vector<uint32_t> fin = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  r = analyze_topology(fin.data(), fin.size(), 5);
  EXPECT_EQ(r.nonmanifold_edges, 1u);

  // Bow-tie: two triangles sharing only vertex 0.
  std::vector<uint32_t> bowtie = {0, 1, 2, 0, 3, 4};
  r = analyze_topology(bowtie.data(), bowtie.size(), 5);
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_FALSE(r.oriented_manifold());

  std::vector<uint32_t> dup = {0, 1, 2, 2, 1, 0};
  r = analyze_topology(dup.data(), dup.size(), 3);
  EXPECT_EQ(r.duplicate_triangles, 1u);
}

}  // namespace
}  // namespace strata
