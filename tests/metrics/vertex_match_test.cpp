// Matching vertices by trajectory: permutations, dropped, welded and noisy vertices.
#include "metrics/vertex_match.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "common/error.h"
#include "synth/synth.h"

namespace strata {
namespace {

// `s` keeping only the vertices in `keep`, in that order (connectivity not needed for matching).
MeshSequence pick(const MeshSequence& s, const std::vector<uint32_t>& keep) {
  MeshSequence out;
  out.vertex_count = uint32_t(keep.size());
  for (size_t f = 0; f < s.frame_count(); ++f)
    for (uint32_t v : keep) out.positions.insert(out.positions.end(), s.frame(f) + v * 3, s.frame(f) + v * 3 + 3);
  out.times = s.times;
  return out;
}

TEST(VertexMatch, FindsEveryVertexOfAPermutation) {
  const MeshSequence s = synth::closed_surface(2, 5);
  std::vector<uint32_t> order(s.vertex_count);
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937(3));
  const VertexMatch m = match_vertices_by_trajectory(s, pick(s, order));
  EXPECT_EQ(m.matched, s.vertex_count);
  for (uint32_t n = 0; n < order.size(); ++n) EXPECT_EQ(m.test_of_reference[order[n]], int64_t(n));
}

TEST(VertexMatch, DroppedVerticesAreAbsentAndNoiseDoesNotConfuseIt) {
  const MeshSequence s = synth::closed_surface(2, 5);
  std::vector<uint32_t> keep;
  for (uint32_t v = 0; v < s.vertex_count; v += 1 + (v % 3 == 0)) keep.push_back(v);
  MeshSequence test = pick(s, keep);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> noise(-1e-4f, 1e-4f);  // far below the vertex spacing
  for (float& x : test.positions) x += noise(rng);
  const VertexMatch m = match_vertices_by_trajectory(s, test);
  EXPECT_EQ(m.matched, keep.size());
  for (uint32_t n = 0; n < keep.size(); ++n) EXPECT_EQ(m.test_of_reference[keep[n]], int64_t(n));
}

TEST(VertexMatch, WeldedDuplicatesAreBothPresent) {
  // Reference vertex 1 is a copy of vertex 0 (a UV seam); the test has it once.
  MeshSequence ref;
  ref.vertex_count = 3;
  ref.positions = {0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 2, 0, 0};
  ref.times = {0, 1};
  const MeshSequence test = pick(ref, {2, 0});
  const VertexMatch m = match_vertices_by_trajectory(ref, test);
  EXPECT_EQ(m.matched, 3u);
  EXPECT_EQ(m.test_of_reference, (std::vector<int64_t>{1, 1, 0}));
}

TEST(VertexMatch, FrameCountsMustAgree) {
  const MeshSequence a = synth::closed_surface(1, 3), b = synth::closed_surface(1, 4);
  EXPECT_THROW(match_vertices_by_trajectory(a, b), Error);
}

}  // namespace
}  // namespace strata
