#include "synth/synth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <utility>
#include <vector>

#include "common/error.h"

namespace strata {
namespace {

using Edge = std::pair<uint32_t, uint32_t>;

// Directed edges of the triangle list, sorted; fails the test if one occurs twice (which would
// mean inconsistent orientation or a non-manifold edge).
std::vector<Edge> directed_edges(const MeshSequence& s) {
  std::vector<Edge> edges;
  for (size_t i = 0; i < s.indices.size(); i += 3)
    for (int k = 0; k < 3; ++k) edges.emplace_back(s.indices[i + k], s.indices[i + (k + 1) % 3]);
  std::sort(edges.begin(), edges.end());
  EXPECT_TRUE(std::adjacent_find(edges.begin(), edges.end()) == edges.end()) << "a directed edge repeats";
  return edges;
}

// Number of directed edges whose reverse is missing: 0 for a closed, consistently oriented manifold.
size_t boundary_edge_count(const MeshSequence& s) {
  const std::vector<Edge> edges = directed_edges(s);
  size_t boundary = 0;
  for (const Edge& e : edges)
    if (!std::binary_search(edges.begin(), edges.end(), Edge{e.second, e.first})) ++boundary;
  return boundary;
}

std::vector<uint32_t> valences(const MeshSequence& s) {
  std::set<Edge> undirected;
  for (size_t i = 0; i < s.indices.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = s.indices[i + k], b = s.indices[i + (k + 1) % 3];
      undirected.emplace(std::min(a, b), std::max(a, b));
    }
  std::vector<uint32_t> valence(s.vertex_count, 0);
  for (const Edge& e : undirected) ++valence[e.first], ++valence[e.second];
  return valence;
}

// Six times the signed volume enclosed by the triangles in frame f.
double signed_volume6(const MeshSequence& s, size_t f) {
  const float* p = s.frame(f);
  double volume = 0;
  for (size_t i = 0; i < s.indices.size(); i += 3) {
    const float* a = p + s.indices[i] * 3;
    const float* b = p + s.indices[i + 1] * 3;
    const float* c = p + s.indices[i + 2] * 3;
    volume += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
              double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
              double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
  }
  return volume;
}

double distance(const MeshSequence& s, size_t f, uint32_t a, uint32_t b) {
  const float* p = s.frame(f);
  double d = 0;
  for (int k = 0; k < 3; ++k) d += (double(p[a * 3 + k]) - p[b * 3 + k]) * (double(p[a * 3 + k]) - p[b * 3 + k]);
  return std::sqrt(d);
}

uint64_t fnv1a(const std::vector<float>& values) {
  uint64_t h = 1469598103934665603ull;
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(values.data());
  for (size_t i = 0; i < values.size() * sizeof(float); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  return h;
}

TEST(Synth, SineMatchesLibraryAcrossRange) {
  for (double x = -1000.0; x <= 1000.0; x += 0.0137) {
    ASSERT_NEAR(synth::sine(x), std::sin(x), 1e-9) << x;
    ASSERT_NEAR(synth::cosine(x), std::cos(x), 1e-9) << x;
  }
  EXPECT_EQ(synth::sine(0.0), 0.0);
}

TEST(Synth, ClosedSurfaceIsClosedOrientedIcosphere) {
  const MeshSequence s = synth::closed_surface(3, 40);
  validate(s, "closed_surface");
  EXPECT_EQ(s.vertex_count, 10u * 64 + 2);
  EXPECT_EQ(s.triangle_count(), 20u * 64);
  EXPECT_EQ(s.frame_count(), 40u);
  EXPECT_FLOAT_EQ(s.times[30], 1.0f);
  EXPECT_EQ(boundary_edge_count(s), 0u);
  const std::vector<uint32_t> valence = valences(s);
  EXPECT_EQ(std::count(valence.begin(), valence.end(), 5u), 12);
  EXPECT_EQ(std::count(valence.begin(), valence.end(), 6u), long(s.vertex_count) - 12);
  // Outward orientation in every frame (signed volume of a roughly unit sphere, 6V ~ 8 pi).
  for (size_t f = 0; f < s.frame_count(); ++f) EXPECT_GT(signed_volume6(s, f), 15.0) << f;
}

TEST(Synth, ClosedSurfaceMovesRigidlyFarAndDeforms) {
  const MeshSequence s = synth::closed_surface(2, 61);
  const size_t last = s.frame_count() - 1;
  // Rigid part: the centroid travels several radii.
  double c0[3] = {0, 0, 0}, c1[3] = {0, 0, 0};
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    for (int k = 0; k < 3; ++k) c0[k] += s.frame(0)[v * 3 + k], c1[k] += s.frame(last)[v * 3 + k];
  double travel = 0;
  for (int k = 0; k < 3; ++k) travel += (c1[k] - c0[k]) * (c1[k] - c0[k]) / (double(s.vertex_count) * s.vertex_count);
  EXPECT_GT(std::sqrt(travel), 2.0);
  // Non-rigid part: some distance between two vertices changes.
  EXPECT_GT(std::fabs(distance(s, 0, 0, 1) - distance(s, 10, 0, 1)), 1e-3);
}

TEST(Synth, TorusIsClosedAndRegular) {
  const MeshSequence s = synth::torus(24, 12, 5);
  validate(s, "torus");
  EXPECT_EQ(s.vertex_count, 24u * 12);
  EXPECT_EQ(s.triangle_count(), 2u * 24 * 12);
  EXPECT_EQ(boundary_edge_count(s), 0u);
  for (uint32_t v : valences(s)) EXPECT_EQ(v, 6u);
  for (size_t f = 0; f < s.frame_count(); ++f) EXPECT_GT(signed_volume6(s, f), 0.0);
}

TEST(Synth, ClothSheetHasOneBoundaryLoop) {
  const int n = 16;
  const MeshSequence s = synth::cloth_sheet(n, 10);
  validate(s, "cloth_sheet");
  EXPECT_EQ(s.vertex_count, uint32_t((n + 1) * (n + 1)));
  EXPECT_EQ(s.triangle_count(), size_t(2 * n * n));
  EXPECT_EQ(boundary_edge_count(s), size_t(4 * n));
  // Interior vertices are regular.
  const std::vector<uint32_t> valence = valences(s);
  for (int j = 1; j < n; ++j)
    for (int i = 1; i < n; ++i) EXPECT_EQ(valence[size_t(j * (n + 1) + i)], 6u);
  // It waves: the free corner moves out of the plane.
  EXPECT_GT(std::fabs(s.frame(5)[size_t(n) * 3 + 2] - s.frame(0)[size_t(n) * 3 + 2]), 1e-3f);
}

TEST(Synth, ComponentsAreSeparateClosedPartsPlusIsolatedVertex) {
  const MeshSequence s = synth::components(1, 12, true);
  validate(s, "components");
  const uint32_t sphere = 42;
  EXPECT_EQ(s.vertex_count, 3 * sphere + 8 + 1);
  EXPECT_EQ(s.triangle_count(), 3u * 80 + 12);
  EXPECT_EQ(boundary_edge_count(s), 0u);
  // The last vertex is referenced by no triangle.
  EXPECT_EQ(std::count(s.indices.begin(), s.indices.end(), s.vertex_count - 1), 0);
  // No triangle mixes vertices of two parts.
  auto part = [&](uint32_t v) { return v < 3 * sphere ? v / sphere : 3; };
  for (size_t i = 0; i < s.indices.size(); i += 3) {
    EXPECT_EQ(part(s.indices[i]), part(s.indices[i + 1]));
    EXPECT_EQ(part(s.indices[i]), part(s.indices[i + 2]));
  }
  for (size_t f = 0; f < s.frame_count(); ++f) EXPECT_GT(signed_volume6(s, f), 0.0);
  // Parts move independently: the distance between two parts' vertices changes.
  EXPECT_GT(std::fabs(distance(s, 0, 0, 3 * sphere) - distance(s, 11, 0, 3 * sphere)), 1e-2);

  const MeshSequence without = synth::components(1, 12, false);
  EXPECT_EQ(without.vertex_count, s.vertex_count - 1);
}

TEST(Synth, UvSeamVerticesCoincideEveryFrame) {
  const int segments = 16, rings = 9;
  const MeshSequence s = synth::uv_seam_cylinder(segments, rings, 30);
  validate(s, "uv_seam_cylinder");
  EXPECT_EQ(s.vertex_count, uint32_t((segments + 1) * rings));
  EXPECT_EQ(s.triangle_count(), size_t(2 * segments * (rings - 1)));
  for (size_t f = 0; f < s.frame_count(); ++f)
    for (int row = 0; row < rings; ++row) {
      const float* a = s.frame(f) + size_t(row * (segments + 1)) * 3;
      const float* b = s.frame(f) + size_t(row * (segments + 1) + segments) * 3;
      EXPECT_EQ(std::memcmp(a, b, 3 * sizeof(float)), 0) << "frame " << f << " row " << row;
    }
  // Both copies are used by triangles: the seam is a real split, not an unused duplicate.
  EXPECT_GT(std::count(s.indices.begin(), s.indices.end(), uint32_t(0)), 0);
  EXPECT_GT(std::count(s.indices.begin(), s.indices.end(), uint32_t(segments)), 0);
  // Split seam: the open tube has boundary along top, bottom and both sides of the seam.
  EXPECT_EQ(boundary_edge_count(s), size_t(2 * segments + 2 * (rings - 1)));
}

TEST(Synth, LargeHasAMillionTriangles) {
  const MeshSequence s = synth::large(2);
  EXPECT_GE(s.triangle_count(), 1000000u);
  EXPECT_EQ(s.frame_count(), 2u);
  validate(s, "large");
}

TEST(Synth, DeterministicAndPrefixStable) {
  const MeshSequence a = synth::closed_surface(2, 20);
  const MeshSequence b = synth::closed_surface(2, 10);
  ASSERT_EQ(std::memcmp(a.positions.data(), b.positions.data(), b.positions.size() * sizeof(float)), 0);
  // Golden hash: computed once; it must not change with platform, compiler or C library, since
  // the generators use no libm transcendental function. If you change a generator on purpose,
  // update the value (and regenerate samples/).
  EXPECT_EQ(fnv1a(b.positions), 0xa836bce2bbb5507bull) << std::hex << fnv1a(b.positions);
}

TEST(Synth, RejectsBadParameters) {
  EXPECT_THROW(synth::closed_surface(-1, 10), Error);
  EXPECT_THROW(synth::closed_surface(2, 0), Error);
  EXPECT_THROW(synth::cloth_sheet(0, 10), Error);
  EXPECT_THROW(synth::uv_seam_cylinder(2, 4, 10), Error);
  EXPECT_THROW(synth::torus(100000, 100000, 1), Error);
}

}  // namespace
}  // namespace strata
