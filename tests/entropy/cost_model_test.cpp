// The encoder's cost model (entropy/cost_model.h): the adaptive models' rules and the cost
// estimate. Not part of the stream, but the encoder's decisions (and so its bytes) follow them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "common/error.h"
#include "entropy/cost_model.h"

namespace strata {
namespace {

TEST(BitModelTest, ProbabilityStaysInBounds) {
  BitModel m;
  for (int i = 0; i < 10000; ++i) m.update(1);
  EXPECT_EQ(m.p, 63);
  for (int i = 0; i < 10000; ++i) m.update(0);
  EXPECT_EQ(m.p, 32705);
  EXPECT_EQ(m.updates, kBitWarmUp);
}

TEST(BitModelTest, AdaptsFastWhileYoungThenSlowly) {
  BitModel m;
  m.update(1);  // shift 2: a quarter of the way
  EXPECT_EQ(m.p, 16384 - 4096);
  for (int i = 1; i < 8; ++i) m.update(0);
  const uint16_t after8 = m.p;
  m.update(1);  // 9th update: shift 3
  EXPECT_EQ(m.p, after8 - (after8 >> 3));
  BitModel old;
  for (int i = 0; i < 40; ++i) old.update(i % 2);
  const uint16_t before = old.p;
  old.update(1);  // saturated: shift 6
  EXPECT_EQ(old.p, before - (before >> 6));
}

// The spec's update rule, written out independently of symbol_model.h.
void reference_update(std::vector<int>& cdf, int& updates, int s) {
  const int shift = kSymbolFirstShift + updates / kSymbolUpdatesPerShift;
  if (updates < kSymbolWarmUp) ++updates;
  for (int i = 1; i < 16; ++i) {
    const int target = i <= s ? i : 32768 - (16 - i);
    const int d = target - cdf[size_t(i)];
    const int k = 1 << shift;
    const int q = d >= 0 ? (d + k - 1) / k : -((-d + k - 1) / k);  // away from zero
    cdf[size_t(i)] += q;
  }
}

TEST(SymbolModelTest, MatchesTheSpecAndKeepsEveryFrequency) {
  std::mt19937 g(3);
  for (int trial = 0; trial < 50; ++trial) {
    SymbolModel m;
    // The spec's initial table (spec/bitstream-entropy.md 3.2).
    std::vector<int> ref = {0,     10946, 16420, 21894, 24632, 27369, 28738, 30108, 30793,
                            31478, 31821, 32164, 32336, 32508, 32594, 32681, 32768};
    for (int i = 0; i <= 16; ++i) ASSERT_EQ(int(m.cdf[i]), ref[size_t(i)]);
    int updates = 0;
    // Long runs of one symbol push frequencies to their floor; then switch.
    for (int step = 0; step < 3000; ++step) {
      const int s = (trial % 2 == 0) ? int(g() % 16) : (step / 300) % 16;
      m.update(s);
      reference_update(ref, updates, s);
      for (int i = 0; i <= 16; ++i) ASSERT_EQ(int(m.cdf[i]), ref[size_t(i)]) << "trial " << trial << " step " << step;
      for (int i = 0; i < 16; ++i) ASSERT_GE(m.freq(i), 1u);
    }
  }
}

// The SSE2 path (where compiled) and the portable path give the same tables.
TEST(SymbolModelTest, PortablePathAgrees) {
  std::mt19937 g(17);
  SymbolModel fast, portable;
  for (int step = 0; step < 20000; ++step) {
    const int s = step % 1000 < 500 ? int(g() % 16) : int(g() % 3);
    const int shift = kSymbolFirstShift + portable.updates / kSymbolUpdatesPerShift;
    portable.updates = uint8_t(portable.updates + (portable.updates < kSymbolWarmUp));
    portable.update_portable(s, shift);
    fast.update(s);
    for (int i = 0; i <= 16; ++i) ASSERT_EQ(fast.cdf[i], portable.cdf[i]) << "step " << step;
  }
}

TEST(SymbolModelTest, FloorAfterALongRun) {
  SymbolModel m;
  for (int i = 0; i < 1000; ++i) m.update(7);
  EXPECT_EQ(m.freq(7), kProbOne - 15);
  for (int s = 0; s < 16; ++s) {
    if (s != 7) {
      EXPECT_EQ(m.freq(s), 1u) << "symbol " << s;
    }
  }
}

TEST(ResidualCostModel, CostOfKnownValues) {
  ResidualCostModel model(1);
  // Fresh models start at the initial table: symbol 0 has frequency 10946, +1 and -1 5474, +7
  // (symbol 13) 86, the escape 87; the escape model's symbol 0 (n = 0) 10946.
  EXPECT_EQ(model.cost_bits_q8(0, 0), freq_cost_q8(10946));
  EXPECT_EQ(model.cost_bits_q8(-1, 0), freq_cost_q8(5474));
  EXPECT_EQ(model.cost_bits_q8(7, 0), freq_cost_q8(86));
  EXPECT_NEAR(double(freq_cost_q8(10946)), 256.0 * (15 - std::log2(10946.0)), 1.0);
  EXPECT_NEAR(double(freq_cost_q8(86)), 256.0 * (15 - std::log2(86.0)), 1.0);
  // |r| = 8: escape + length symbol n = 0 + 0 raw bits + sign (1).
  EXPECT_EQ(model.cost_bits_q8(8, 0), freq_cost_q8(87) + freq_cost_q8(10946) + 256u);
  // |r| = 10: m + 1 = 3, n = 1 (frequency 5474): 1 raw bit + sign.
  EXPECT_EQ(model.cost_bits_q8(-10, 0), freq_cost_q8(87) + freq_cost_q8(5474) + 2 * 256u);
  // |r| = 2^31 - 1: m + 1 = 2^31 - 8, n = 30: symbol 15 (87), 4 raw bits for n - 15, 30 + 1 raw bits.
  EXPECT_EQ(model.cost_bits_q8(kMaxResidual, 0), freq_cost_q8(87) + freq_cost_q8(87) + 35u * 256u);
  // After a long run of zeros a zero is nearly free and a one is expensive.
  for (int i = 0; i < 1000; ++i) model.adapt(0, 0);
  EXPECT_LE(model.cost_bits_q8(0, 0), 1u);
  EXPECT_GE(model.cost_bits_q8(1, 0), 15u * 256u - 8);
  EXPECT_THROW(ResidualCostModel(0), Error);
}

}  // namespace
}  // namespace strata
