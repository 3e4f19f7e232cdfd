// The entropy context of a vertex (lib/codec/traversal.h magnitude_class), held to the definition
// of spec/bitstream.md section 9 written out with a division.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "codec/traversal.h"

using namespace strata;

namespace {

// The spec's text: the number of binary digits of t = floor(2 * M / n), at most 7; 8 when n = 0.
int class_by_definition(const std::vector<uint32_t>& magnitudes) {
  if (magnitudes.empty()) return kMagnitudeClasses;
  uint64_t sum = 0;
  for (uint32_t m : magnitudes) sum += m;
  uint64_t t = (2 * sum) / magnitudes.size();
  int digits = 0;
  while (t != 0) {
    ++digits;
    t >>= 1;
  }
  return digits < kMagnitudeClasses - 1 ? digits : kMagnitudeClasses - 1;
}

int class_of(const std::vector<uint32_t>& magnitudes) {
  std::vector<uint32_t> ring(magnitudes.size());
  for (uint32_t i = 0; i < ring.size(); ++i) ring[i] = i;
  return magnitude_class(magnitudes.data(), Neighbourhood{ring.data(), uint32_t(ring.size())});
}

}  // namespace

TEST(Context, MagnitudeClassMatchesTheSpecDefinition) {
  EXPECT_EQ(class_of({}), kMagnitudeClasses);
  // Class boundaries: twice the mean at 2^j - 1 and 2^j, for every ring size of the codec.
  for (uint32_t n = 1; n <= 16; ++n) {
    for (uint64_t twice_sum_target = 0; twice_sum_target <= 2 * 300 * n; ++twice_sum_target) {
      std::vector<uint32_t> m(n, 0);
      uint64_t left = twice_sum_target / 2;
      for (uint32_t i = 0; i < n && left > 0; ++i) {
        const uint32_t take = uint32_t(left < 600 ? left : 600);
        m[i] = take;
        left -= take;
      }
      ASSERT_EQ(class_of(m), class_by_definition(m)) << "n " << n << " sum " << twice_sum_target / 2;
    }
  }
  // Random rings with magnitudes from small to saturated (2^32 - 1, corrupt input).
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200000; ++trial) {
    const uint32_t n = 1 + uint32_t(rng() % 40);
    const int bits = int(rng() % 33);
    std::vector<uint32_t> m(n);
    for (uint32_t& x : m) x = bits == 32 ? uint32_t(rng()) : uint32_t(rng() & ((uint64_t(1) << bits) - 1));
    ASSERT_EQ(class_of(m), class_by_definition(m)) << "trial " << trial;
  }
  EXPECT_EQ(class_of({0xFFFFFFFFu, 0xFFFFFFFFu}), kMagnitudeClasses - 1);
  EXPECT_EQ(class_of({0, 0, 1}), 0);  // 2/3 -> t = 0
  EXPECT_EQ(class_of({0, 1}), 1);     // t = 1
  EXPECT_EQ(class_of({1, 1, 1}), 2);  // t = 2
}

// The temporal class of spec/bitstream.md section 9: 3 without references, else from the vertex's
// magnitude in its reference (P) or the rounded mean of both (B): 0 for 0, 1 up to 2, 2 above.
TEST(Context, TemporalClassMatchesTheSpecDefinition) {
  auto by_definition = [](int refs, uint64_t p, uint64_t q) {
    if (refs == 0) return 3;
    const uint64_t t = refs == 1 ? p : (p + q + 1) / 2;
    return t == 0 ? 0 : t <= 2 ? 1 : 2;
  };
  FrameMemo past, future;
  past.reset(1, 1);
  future.reset(1, 1);
  int32_t grid[3] = {0, 0, 0};
  for (uint32_t p : {0u, 1u, 2u, 3u, 4u, 1000u, 0xFFFFFFFFu})
    for (uint32_t q : {0u, 1u, 2u, 3u, 0xFFFFFFFFu}) {
      past.magnitude()[0] = p;
      future.magnitude()[0] = q;
      const FrameRefs intra{grid, nullptr, FrameData{}, FrameData{}};
      const FrameRefs forward{grid, nullptr, FrameData{grid, &past}, FrameData{}};
      const FrameRefs both{grid, nullptr, FrameData{grid, &past}, FrameData{grid, &future}};
      EXPECT_EQ(temporal_class(intra, 0), by_definition(0, p, q));
      EXPECT_EQ(temporal_class(forward, 0), by_definition(1, p, q)) << p;
      EXPECT_EQ(temporal_class(both, 0), by_definition(2, p, q)) << p << " " << q;
    }
}
