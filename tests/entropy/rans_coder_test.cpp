// RansEncoder / RansDecoder, BitModel and SymbolModel: round trips of adaptive bits, symbols and
// raw bits, chunk termination, model invariants, and bounds on the decoder with hostile input.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "common/error.h"
#include "entropy/rans_coder.h"
#include "entropy/symbol_model.h"

namespace strata {
namespace {

TEST(RansCoder, EmptyChunkIsZeroBytes) {
  RansEncoder enc;
  std::vector<uint8_t> out = enc.finish();
  EXPECT_TRUE(out.empty());
  RansDecoder dec(out.data(), out.size());
  EXPECT_FALSE(dec.overrun());
  EXPECT_TRUE(dec.finished());
  RansDecoder dec2(nullptr, 0);
  EXPECT_TRUE(dec2.finished());
  // Decoding anything from an empty chunk is an error.
  BitModel m;
  dec2.decode_bit(m);
  EXPECT_TRUE(dec2.overrun());
  EXPECT_FALSE(dec2.finished());
}

TEST(RansCoder, ChunkLayout) {
  RansEncoder enc;
  BitModel m;
  enc.put_bit(m, 1);
  std::vector<uint8_t> out = enc.finish();
  ASSERT_GE(out.size(), 8u);
  EXPECT_EQ(out.size() % 2, 0u);
  // Symbol 0 used state 0; state 1 never moved from L = 2^16 (bytes 4..7 little-endian).
  EXPECT_EQ(out[4], 0x00);
  EXPECT_EQ(out[5], 0x00);
  EXPECT_EQ(out[6], 0x01);
  EXPECT_EQ(out[7], 0x00);
}

// A mix of adaptive bits, 16-symbol models with skewed sources and raw bits of every width.
struct Op {
  int kind;  // 0 = adaptive bit, 1 = raw bits, 2 = symbol
  int model;
  uint32_t value;
  int count;
};

std::vector<Op> random_ops(uint32_t seed, size_t n) {
  std::mt19937 g(seed);
  std::vector<double> skew = {0.5, 0.9, 0.01, 0.999, 0.3, 0.0, 1.0, 0.7};
  std::vector<Op> ops(n);
  for (Op& op : ops) {
    const uint32_t k = g() % 10;
    op.kind = k == 0 ? 1 : k < 5 ? 0 : 2;
    op.model = int(g() % skew.size());
    if (op.kind == 0) {
      op.value = std::bernoulli_distribution(skew[size_t(op.model)])(g) ? 1u : 0u;
    } else if (op.kind == 1) {
      op.count = int(g() % 33);
      op.value = op.count == 32 ? uint32_t(g()) : uint32_t(g()) & ((1u << op.count) - 1u);
    } else {
      // Geometric-ish over 16 symbols with a model-dependent spread.
      const double p = 0.1 + 0.1 * op.model;
      op.value = std::min<uint32_t>(15, uint32_t(std::geometric_distribution<int>(p)(g)));
    }
  }
  return ops;
}

TEST(RansCoder, RoundTripMixedSymbolsManySeeds) {
  for (uint32_t seed = 1; seed <= 60; ++seed) {
    std::vector<Op> ops = random_ops(seed, 1 + seed * 97);
    RansEncoder enc;
    std::vector<BitModel> bits(8);
    std::vector<SymbolModel> symbols(8);
    for (const Op& op : ops) {
      if (op.kind == 0)
        enc.put_bit(bits[size_t(op.model)], int(op.value));
      else if (op.kind == 1)
        enc.put_bits(op.value, op.count);
      else
        encode_symbol(enc, symbols[size_t(op.model)], int(op.value));
    }
    std::vector<uint8_t> out = enc.finish();
    std::vector<uint8_t> exact(out.begin(), out.end());
    RansDecoder dec(exact.data(), exact.size());
    std::vector<BitModel> dbits(8);
    std::vector<SymbolModel> dsymbols(8);
    for (size_t i = 0; i < ops.size(); ++i) {
      const Op& op = ops[i];
      uint32_t got = op.kind == 0   ? uint32_t(dec.decode_bit(dbits[size_t(op.model)]))
                     : op.kind == 1 ? dec.decode_bits(op.count)
                                    : uint32_t(decode_symbol(dec, dsymbols[size_t(op.model)]));
      ASSERT_EQ(got, op.value) << "seed " << seed << " op " << i;
    }
    EXPECT_FALSE(dec.overrun()) << "seed " << seed;
    EXPECT_TRUE(dec.finished()) << "seed " << seed;
    for (size_t m = 0; m < bits.size(); ++m) EXPECT_EQ(bits[m].p, dbits[m].p);
  }
}

TEST(RansCoder, RawBitsEveryWidth) {
  const uint32_t patterns[] = {0u, 0xFFFFFFFFu, 0xAAAAAAAAu, 0x55555555u, 0x80000001u};
  RansEncoder enc;
  for (uint32_t pattern : patterns)
    for (int count = 0; count <= kMaxDirectBits; ++count) enc.put_bits(count == 32 ? pattern : pattern & ((1u << count) - 1u), count);
  std::vector<uint8_t> out = enc.finish();
  // 5 * (0 + 1 + ... + 32) = 2640 equiprobable bits = 330 bytes, plus the two states.
  EXPECT_GE(out.size(), 330u);
  EXPECT_LE(out.size(), 340u);
  RansDecoder dec(out.data(), out.size());
  for (uint32_t pattern : patterns)
    for (int count = 0; count <= kMaxDirectBits; ++count)
      ASSERT_EQ(dec.decode_bits(count), count == 32 ? pattern : pattern & ((1u << count) - 1u)) << "count " << count;
  EXPECT_TRUE(dec.finished());
}

TEST(RansCoder, RawBitsRejectBadArguments) {
  RansEncoder enc;
  EXPECT_THROW(enc.put_bits(0, -1), Error);
  EXPECT_THROW(enc.put_bits(0, 33), Error);
  EXPECT_NO_THROW(enc.put_bits(3, 2));
  std::vector<uint8_t> bytes = enc.finish();
  RansDecoder dec(bytes.data(), bytes.size());
  EXPECT_EQ(dec.decode_bits(33), 0u);
  EXPECT_TRUE(dec.overrun());
}

TEST(RansCoder, SkewedModelsCompress) {
  // 100000 bits with P(1) = 0.001: entropy ~ 1141 bytes.
  std::mt19937 g(5);
  std::bernoulli_distribution src(0.001);
  std::vector<int> bits(100000);
  for (int& b : bits) b = src(g);
  RansEncoder enc;
  BitModel m;
  for (int b : bits) enc.put_bit(m, b);
  std::vector<uint8_t> out = enc.finish();
  EXPECT_LT(out.size(), 1400u);
  RansDecoder dec(out.data(), out.size());
  BitModel dm;
  for (size_t i = 0; i < bits.size(); ++i) ASSERT_EQ(dec.decode_bit(dm), bits[i]);
  EXPECT_TRUE(dec.finished());
}

TEST(RansCoder, AlmostAlwaysTheSameSymbolIsNearlyFree) {
  // 200000 zeros: the model's floor is 15/32768 for the rest, about 0.00066 bit per symbol.
  RansEncoder enc;
  SymbolModel m;
  for (int i = 0; i < 200000; ++i) encode_symbol(enc, m, 0);
  std::vector<uint8_t> out = enc.finish();
  EXPECT_LT(out.size(), 40u);
}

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
    // find(): the symbol whose interval holds the slot, for every slot.
    for (uint32_t slot = 0; slot < kProbOne; ++slot) {
      const int s = m.find(slot);
      ASSERT_LE(m.start(s), slot);
      ASSERT_LT(slot, m.start(s) + m.freq(s));
    }
  }
}

// The SSE2 path (where compiled) and the portable path give the same tables and symbols.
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
    const uint32_t slot = uint32_t(g()) & (kProbOne - 1);
    ASSERT_EQ(fast.find(slot), portable.find_portable(slot));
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

TEST(RansCoder, FinishResetsTheEncoder) {
  RansEncoder enc;
  BitModel m1;
  for (int i = 0; i < 1000; ++i) enc.put_bit(m1, i % 3 == 0);
  std::vector<uint8_t> a = enc.finish();
  BitModel m2;
  for (int i = 0; i < 1000; ++i) enc.put_bit(m2, i % 3 == 0);
  std::vector<uint8_t> b = enc.finish();
  EXPECT_EQ(a, b);
  EXPECT_TRUE(enc.finish().empty());
}

TEST(RansCoder, TruncatedOrExtendedChunkIsDetected) {
  RansEncoder enc;
  SymbolModel m;
  std::mt19937 g(9);
  std::vector<int> symbols(3000);
  for (int& s : symbols) s = int(g() % 16);
  for (int s : symbols) encode_symbol(enc, m, s);
  const std::vector<uint8_t> out = enc.finish();
  for (size_t cut : {out.size() - 2, out.size() - 1, out.size() / 2, size_t(8), size_t(7), size_t(0)}) {
    std::vector<uint8_t> part(out.begin(), out.begin() + long(cut));
    RansDecoder dec(part.data(), part.size());
    SymbolModel dm;
    for (size_t i = 0; i < symbols.size(); ++i) decode_symbol(dec, dm);
    EXPECT_FALSE(dec.finished()) << "cut " << cut;
  }
  std::vector<uint8_t> longer = out;
  longer.push_back(0);
  longer.push_back(0);
  RansDecoder dec(longer.data(), longer.size());
  SymbolModel dm;
  for (size_t i = 0; i < symbols.size(); ++i) decode_symbol(dec, dm);
  EXPECT_FALSE(dec.finished());
}

// Hostile input: the decoder must stay inside its buffer and keep doing bounded work.
TEST(RansCoder, HostileInputTerminatesAndFlags) {
  std::mt19937 g(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> buf(g() % 64);
    int fill = trial % 3;
    for (uint8_t& b : buf) b = fill == 0 ? 0x00 : fill == 1 ? 0xFF : uint8_t(g());
    // An exact-size heap copy so that AddressSanitizer catches any read past the end.
    std::vector<uint8_t> exact(buf.begin(), buf.end());
    RansDecoder dec(exact.data(), exact.size());
    BitModel b[4];
    SymbolModel s[4];
    for (int i = 0; i < 5000; ++i) {
      if (i % 7 == 0)
        dec.decode_bits(i % 33);
      else if (i % 2)
        dec.decode_bit(b[i % 4]);
      else
        decode_symbol(dec, s[i % 4]);
    }
    // ~11000 raw bits alone need far more than 64 bytes.
    EXPECT_TRUE(dec.overrun()) << "trial " << trial;
    EXPECT_FALSE(dec.finished()) << "trial " << trial;
  }
}

TEST(RansCoder, MalformedChunkHeadIsCorrupt) {
  std::vector<uint8_t> odd(9, 0x10);
  EXPECT_TRUE(RansDecoder(odd.data(), odd.size()).overrun());
  std::vector<uint8_t> short_chunk(6, 0x10);
  EXPECT_TRUE(RansDecoder(short_chunk.data(), short_chunk.size()).overrun());
  std::vector<uint8_t> low_state = {0xFF, 0xFF, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00};  // state 0 < L
  EXPECT_TRUE(RansDecoder(low_state.data(), low_state.size()).overrun());
}

}  // namespace
}  // namespace strata
