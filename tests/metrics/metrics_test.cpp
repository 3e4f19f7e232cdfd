#include "metrics/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "common/error.h"

namespace strata {
namespace {

MeshSequence sequence(uint32_t vertex_count, std::vector<float> positions) {
  MeshSequence s;
  s.vertex_count = vertex_count;
  s.positions = std::move(positions);
  s.times.assign(s.frame_count(), 0.0f);
  return s;
}

TEST(Metrics, KgOnOneFrameByHand) {
  // Original: v0 = (0,0,0), v1 = (2,0,0). Centroid (1,0,0).
  // ||A - E(A)||^2 = (0-1)^2 + (2-1)^2 = 2.
  // Decoded moves v1 to (2,0,0.5): ||A - A'||^2 = 0.5^2 = 0.25, ||A - A'|| = 0.5.
  // KG = 100 * 0.5 / sqrt(2) = 35.35533905932738.
  // max abs = 0.5; RMSE = sqrt(0.25 / (V*F = 2)) = sqrt(0.125) = 0.3535533905932738.
  const ErrorMetrics m = compare_positions(std::vector<float>{0, 0, 0, 2, 0, 0}.data(),
                                           std::vector<float>{0, 0, 0, 2, 0, 0.5f}.data(), 2, 1);
  EXPECT_NEAR(m.kg, 35.35533905932738, 1e-12);
  EXPECT_DOUBLE_EQ(m.max_abs, 0.5);
  EXPECT_NEAR(m.rmse, 0.3535533905932738, 1e-15);
}

TEST(Metrics, KgUsesPerFrameCentroid) {
  // Frame 0: (0,0,0), (2,0,0). Frame 1: the same moved by (10,10,10): (10,10,10), (12,10,10).
  // Per-frame centroids (1,0,0) and (11,10,10): spread^2 = 2 + 2 = 4, spread = 2.
  // Decoded: frame 1 vertex 0 off by 0.5 in y: error^2 = 0.25, error = 0.5.
  // KG = 100 * 0.5 / 2 = 25 exactly. (A single centroid over all frames, (6,5,5), would give
  // spread^2 = 104 + 100 + 100 = 304 and KG = 2.87: the test tells the two apart.)
  const std::vector<float> a = {0, 0, 0, 2, 0, 0, 10, 10, 10, 12, 10, 10};
  const std::vector<float> b = {0, 0, 0, 2, 0, 0, 10, 10.5f, 10, 12, 10, 10};
  const ErrorMetrics m = compare_positions(a.data(), b.data(), 2, 2);
  EXPECT_DOUBLE_EQ(m.kg, 25.0);
  EXPECT_DOUBLE_EQ(m.max_abs, 0.5);
  // RMSE = sqrt(0.25 / 4) = 0.25.
  EXPECT_DOUBLE_EQ(m.rmse, 0.25);
}

TEST(Metrics, KgUsesCentroidOfTheOriginal) {
  // Original (0,0,0), (2,0,0), spread^2 = 2. Decoded (0,0,0), (4,0,0), error^2 = 4.
  // KG = 100 * 2 / sqrt(2) = 141.4213562373095.
  // Swapped, the "original" (0,0,0), (4,0,0) has centroid (2,0,0), spread^2 = 8:
  // KG = 100 * 2 / sqrt(8) = 70.71067811865476. The metric is not symmetric.
  const std::vector<float> a = {0, 0, 0, 2, 0, 0}, b = {0, 0, 0, 4, 0, 0};
  EXPECT_NEAR(compare_positions(a.data(), b.data(), 2, 1).kg, 141.4213562373095, 1e-12);
  EXPECT_NEAR(compare_positions(b.data(), a.data(), 2, 1).kg, 70.71067811865476, 1e-12);
}

TEST(Metrics, KgPerAxisOverThreeVertices) {
  // Original: (0,0,0), (3,0,0), (0,3,6). Centroid (1,1,2).
  // spread^2: x (1+4+1) + y (1+1+4) + z (4+4+16) = 6 + 6 + 24 = 36, spread = 6.
  // Decoded: all 9 coordinates off by +1: error^2 = 9, error = 3.
  // KG = 100 * 3 / 6 = 50. max abs 1. RMSE = sqrt(9 / 3) = sqrt(3).
  const std::vector<float> a = {0, 0, 0, 3, 0, 0, 0, 3, 6};
  const std::vector<float> b = {1, 1, 1, 4, 1, 1, 1, 4, 7};
  const ErrorMetrics m = compare_positions(a.data(), b.data(), 3, 1);
  EXPECT_DOUBLE_EQ(m.kg, 50.0);
  EXPECT_DOUBLE_EQ(m.max_abs, 1.0);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt(3.0));
}

TEST(Metrics, IdenticalIsZeroAndNoSpreadIsDefined) {
  const MeshSequence a = sequence(2, {0, 1, 2, 3, 4, 5});
  const ErrorMetrics same = compare_sequences(a, a);
  EXPECT_EQ(same.kg, 0.0);
  EXPECT_EQ(same.max_abs, 0.0);
  EXPECT_EQ(same.rmse, 0.0);
  // One vertex per frame: it is its own centroid, the denominator is 0.
  const MeshSequence one = sequence(1, {1, 2, 3});
  EXPECT_EQ(compare_sequences(one, one).kg, 0.0);
  EXPECT_EQ(compare_sequences(one, sequence(1, {1, 2, 4})).kg, std::numeric_limits<double>::infinity());
}

TEST(Metrics, MismatchedSequencesThrow) {
  const MeshSequence a = sequence(2, {0, 1, 2, 3, 4, 5});
  EXPECT_THROW(compare_sequences(a, sequence(1, {0, 1, 2})), Error);
  EXPECT_THROW(compare_sequences(a, sequence(2, {0, 1, 2, 3, 4, 5, 0, 1, 2, 3, 4, 5})), Error);
}

TEST(Metrics, Bpvf) {
  // 3000 bits over 10 vertices and 30 frames: 3000 / 300 = 10.
  EXPECT_DOUBLE_EQ(bpvf(3000, 10, 30), 10.0);
  // Chicken at 1 KiB: 8192 bits / (3030 * 400).
  EXPECT_DOUBLE_EQ(bpvf(8192, 3030, 400), 8192.0 / 1212000.0);
  EXPECT_THROW(bpvf(1, 0, 5), Error);
  EXPECT_THROW(bpvf(1, 5, 0), Error);
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

TEST(Metrics, CombineAddsErrorsAndSpreads) {
  // Part 1 (from KgOnOneFrameByHand): error^2 0.25, spread^2 2, V*F 2, max 0.5.
  // Part 2 (from KgPerAxisOverThreeVertices): error^2 9, spread^2 36, V*F 3, max 1.
  // Together: KG = 100 * sqrt(9.25) / sqrt(38) = 49.33822...; RMSE = sqrt(9.25 / 5); max 1.
  const ErrorMetrics a = compare_positions(std::vector<float>{0, 0, 0, 2, 0, 0}.data(),
                                           std::vector<float>{0, 0, 0, 2, 0, 0.5f}.data(), 2, 1);
  const ErrorMetrics b = compare_positions(std::vector<float>{0, 0, 0, 3, 0, 0, 0, 3, 6}.data(),
                                           std::vector<float>{1, 1, 1, 4, 1, 1, 1, 4, 7}.data(), 3, 1);
  EXPECT_DOUBLE_EQ(a.error_sq, 0.25);
  EXPECT_DOUBLE_EQ(b.spread_sq, 36.0);
  const ErrorMetrics c = combine(a, b);
  EXPECT_NEAR(c.kg, 100.0 * std::sqrt(9.25 / 38.0), 1e-12);
  EXPECT_DOUBLE_EQ(c.rmse, std::sqrt(9.25 / 5.0));
  EXPECT_DOUBLE_EQ(c.max_abs, 1.0);
  EXPECT_DOUBLE_EQ(c.vertex_frames, 5.0);
  // Combining with an empty result changes nothing.
  EXPECT_DOUBLE_EQ(combine(ErrorMetrics{}, a).kg, a.kg);
}

}  // namespace
}  // namespace strata
