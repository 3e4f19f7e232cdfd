// RangeEncoder / RangeDecoder: round trips of adaptive and direct bits, stream termination,
// bounds on the decoder with hostile input.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "common/error.h"
#include "entropy/range_coder.h"

namespace strata {
namespace {

TEST(RangeCoder, EmptyStreamIsZeroBytes) {
  RangeEncoder enc;
  EXPECT_EQ(enc.bytes_so_far(), 0u);
  std::vector<uint8_t> out = enc.finish();
  EXPECT_TRUE(out.empty());
  RangeDecoder dec(out.data(), out.size());
  EXPECT_FALSE(dec.overrun());
  // Even a null buffer of size 0 is fine.
  RangeDecoder dec2(nullptr, 0);
  EXPECT_FALSE(dec2.overrun());
}

// A mix of adaptive bits with skewed sources and direct bits of every width 0..32.
struct Op {
  int kind;  // 0 = adaptive bit, 1 = direct
  int model;
  uint32_t value;
  int count;
};

std::vector<Op> random_ops(uint32_t seed, size_t n) {
  std::mt19937 g(seed);
  std::vector<double> skew = {0.5, 0.9, 0.01, 0.999, 0.3, 0.0, 1.0, 0.7};
  std::vector<Op> ops(n);
  for (Op& op : ops) {
    op.kind = (g() % 10) == 0;
    op.model = int(g() % skew.size());
    if (op.kind == 0) {
      op.value = std::bernoulli_distribution(skew[size_t(op.model)])(g) ? 1u : 0u;
    } else {
      op.count = int(g() % 33);
      op.value = op.count == 32 ? uint32_t(g()) : uint32_t(g()) & ((1u << op.count) - 1u);
    }
  }
  return ops;
}

TEST(RangeCoder, RoundTripMixedBitsManySeeds) {
  for (uint32_t seed = 1; seed <= 60; ++seed) {
    std::vector<Op> ops = random_ops(seed, 1 + seed * 97);
    RangeEncoder enc;
    std::vector<BitModel> models(8);
    size_t last = 0;
    for (const Op& op : ops) {
      if (op.kind == 0)
        enc.encode_bit(models[size_t(op.model)], int(op.value));
      else
        enc.encode_direct(op.value, op.count);
      ASSERT_GE(enc.bytes_so_far(), last);
      last = enc.bytes_so_far();
    }
    size_t before = enc.bytes_so_far();
    std::vector<uint8_t> out = enc.finish();
    EXPECT_GE(out.size(), before);
    EXPECT_LE(out.size(), before + 4);

    RangeDecoder dec(out.data(), out.size());
    std::vector<BitModel> dmodels(8);
    for (size_t i = 0; i < ops.size(); ++i) {
      const Op& op = ops[i];
      uint32_t got = op.kind == 0 ? uint32_t(dec.decode_bit(dmodels[size_t(op.model)]))
                                  : dec.decode_direct(op.count);
      ASSERT_EQ(got, op.value) << "seed " << seed << " op " << i;
    }
    EXPECT_FALSE(dec.overrun()) << "seed " << seed;
    EXPECT_EQ(dec.bytes_consumed(), out.size()) << "seed " << seed;
    for (size_t m = 0; m < models.size(); ++m) EXPECT_EQ(models[m].p, dmodels[m].p);
  }
}

TEST(RangeCoder, DirectBitsEveryWidth) {
  const uint32_t patterns[] = {0u, 0xFFFFFFFFu, 0xAAAAAAAAu, 0x55555555u, 0x80000001u};
  RangeEncoder enc;
  for (uint32_t pattern : patterns)
    for (int count = 0; count <= kMaxDirectBits; ++count)
      enc.encode_direct(count == 32 ? pattern : pattern & ((1u << count) - 1u), count);
  std::vector<uint8_t> out = enc.finish();
  // 5 * (0 + 1 + ... + 32) = 2640 equiprobable bits = 330 bytes, plus termination.
  EXPECT_GE(out.size(), 330u);
  EXPECT_LE(out.size(), 335u);
  RangeDecoder dec(out.data(), out.size());
  for (uint32_t pattern : patterns)
    for (int count = 0; count <= kMaxDirectBits; ++count)
      ASSERT_EQ(dec.decode_direct(count), count == 32 ? pattern : pattern & ((1u << count) - 1u))
          << "count " << count;
  EXPECT_FALSE(dec.overrun());
}

TEST(RangeCoder, DirectBitsRejectBadArguments) {
  RangeEncoder enc;
  EXPECT_THROW(enc.encode_direct(0, -1), Error);
  EXPECT_THROW(enc.encode_direct(0, 33), Error);
  EXPECT_THROW(enc.encode_direct(4, 2), Error);  // bit above the count
  EXPECT_NO_THROW(enc.encode_direct(3, 2));

  std::vector<uint8_t> zeros(16, 0);
  RangeDecoder dec(zeros.data(), zeros.size());
  EXPECT_FALSE(dec.overrun());
  EXPECT_EQ(dec.decode_direct(33), 0u);
  EXPECT_TRUE(dec.overrun());
}

TEST(RangeCoder, SkewedModelsCompress) {
  // 100000 bits with P(1) = 0.001: entropy ~ 1141 bytes.
  std::mt19937 g(5);
  std::bernoulli_distribution src(0.001);
  std::vector<int> bits(100000);
  for (int& b : bits) b = src(g);
  RangeEncoder enc;
  BitModel m;
  for (int b : bits) enc.encode_bit(m, b);
  std::vector<uint8_t> out = enc.finish();
  EXPECT_LT(out.size(), 1400u);
  RangeDecoder dec(out.data(), out.size());
  BitModel dm;
  for (size_t i = 0; i < bits.size(); ++i) ASSERT_EQ(dec.decode_bit(dm), bits[i]);
  EXPECT_FALSE(dec.overrun());
}

TEST(RangeCoder, ModelProbabilityStaysInBounds) {
  BitModel m;
  for (int i = 0; i < 10000; ++i) m.update(1);
  EXPECT_EQ(m.p, 63);
  for (int i = 0; i < 10000; ++i) m.update(0);
  EXPECT_EQ(m.p, 32705);
  EXPECT_EQ(m.updates, kWarmUpUpdates);
}

TEST(RangeCoder, ModelAdaptsFastWhileYoungThenSlowly) {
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

TEST(RangeCoder, FinishResetsTheEncoder) {
  RangeEncoder enc;
  BitModel m1;
  for (int i = 0; i < 1000; ++i) enc.encode_bit(m1, i % 3 == 0);
  std::vector<uint8_t> a = enc.finish();
  BitModel m2;
  for (int i = 0; i < 1000; ++i) enc.encode_bit(m2, i % 3 == 0);
  std::vector<uint8_t> b = enc.finish();
  EXPECT_EQ(a, b);
  EXPECT_TRUE(enc.finish().empty());
}

// Hostile input: the decoder must stay inside its buffer and keep doing bounded work.
TEST(RangeCoder, HostileInputTerminatesAndFlags) {
  std::mt19937 g(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> buf(g() % 64);
    int fill = trial % 3;
    for (uint8_t& b : buf) b = fill == 0 ? 0x00 : fill == 1 ? 0xFF : uint8_t(g());
    // An exact-size heap copy so that AddressSanitizer catches any read past the end.
    std::vector<uint8_t> exact(buf.begin(), buf.end());
    RangeDecoder dec(exact.data(), exact.size());
    BitModel m[4];
    for (int i = 0; i < 5000; ++i) {
      if (i % 7 == 0)
        dec.decode_direct(i % 33);
      else
        dec.decode_bit(m[i % 4]);
    }
    EXPECT_LE(dec.bytes_consumed(), exact.size());
    // 5000 decisions including ~11000 direct bits need far more than 64 + 4 bytes.
    EXPECT_TRUE(dec.overrun()) << "trial " << trial;
  }
}

TEST(RangeCoder, AllOnesInputIsCorrupt) {
  // code = 0xFFFFFFFF >= range = 0xFFFFFFFF: no encoder produces this.
  std::vector<uint8_t> ff(8, 0xFF);
  RangeDecoder dec(ff.data(), ff.size());
  EXPECT_TRUE(dec.overrun());
}

}  // namespace
}  // namespace strata
