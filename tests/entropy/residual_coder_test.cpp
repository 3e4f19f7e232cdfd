// ResidualCoder: round trips over many distributions, compression against the empirical entropy,
// the cost estimator, malformed streams, and the frozen golden bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "entropy/residual_coder.h"

namespace strata {
namespace {

constexpr int32_t kMax = kMaxResidual;

std::vector<int32_t> laplacian(double scale, size_t n, uint32_t seed) {
  std::mt19937_64 g(seed);
  std::exponential_distribution<double> magnitude(1.0 / scale);
  std::bernoulli_distribution negative(0.5);
  std::vector<int32_t> v(n);
  for (int32_t& x : v) {
    x = int32_t(std::floor(magnitude(g) + 0.5));
    if (negative(g)) x = -x;
  }
  return v;
}

// Empirical order-0 entropy of the stream, in bits.
double entropy_bits(const std::vector<int32_t>& v) {
  std::map<int32_t, size_t> histogram;
  for (int32_t x : v) ++histogram[x];
  double bits = 0;
  for (const auto& kv : histogram) bits -= double(kv.second) * std::log2(double(kv.second) / double(v.size()));
  return bits;
}

std::vector<uint8_t> encode_all(const std::vector<int32_t>& values, const std::vector<int>& ctx, int contexts) {
  RansEncoder enc;
  ResidualCoder coder(contexts);
  for (size_t i = 0; i < values.size(); ++i) coder.encode(enc, values[i], ctx.empty() ? 0 : ctx[i]);
  return enc.finish();
}

// Decodes values.size() residuals and checks them; returns false on the first mismatch.
void expect_round_trip(const std::vector<int32_t>& values, const std::vector<int>& ctx, int contexts,
                       const std::string& what) {
  std::vector<uint8_t> bytes = encode_all(values, ctx, contexts);
  RansDecoder dec(bytes.data(), bytes.size());
  ResidualCoder coder(contexts);
  for (size_t i = 0; i < values.size(); ++i) {
    int32_t got = coder.decode(dec, ctx.empty() ? 0 : ctx[i]);
    ASSERT_EQ(got, values[i]) << what << ": value " << i;
  }
  EXPECT_FALSE(dec.overrun()) << what;
  EXPECT_TRUE(dec.finished()) << what;
}

TEST(ResidualCoder, RoundTripDistributions) {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    std::mt19937 g(seed);
    size_t n = 500 + seed * 300;
    for (double scale : {0.1, 0.5, 2.0, 20.0, 1000.0, 1e6})
      expect_round_trip(laplacian(scale, n, seed), {}, 1, "laplacian " + std::to_string(scale));

    std::vector<int32_t> full(n);  // uniform over the whole codable range
    std::uniform_int_distribution<int32_t> any(-kMax, kMax);
    for (int32_t& x : full) x = any(g);
    expect_round_trip(full, {}, 1, "uniform full range");

    std::vector<int32_t> extremes(n);  // alternating extremes and their neighbours
    const int32_t specials[] = {kMax, -kMax, 0, 1, -1, kMax - 1, -kMax + 1, 7, 8, 9, -7, -8, 14, 15, 16, -15, -16,
                                (1 << 30), -(1 << 30), (1 << 30) + 15, 65535 + 15};
    for (size_t i = 0; i < n; ++i) extremes[i] = specials[(i * 7 + seed) % (sizeof specials / sizeof *specials)];
    expect_round_trip(extremes, {}, 1, "extremes");

    std::vector<int32_t> runs;  // long runs of one value
    while (runs.size() < n) {
      int32_t value = any(g) >> (g() % 31);
      size_t length = 1 + g() % 200;
      runs.insert(runs.end(), length, value);
    }
    expect_round_trip(runs, {}, 1, "runs");
  }
  expect_round_trip(std::vector<int32_t>(5000, 0), {}, 1, "all zero");
  expect_round_trip(std::vector<int32_t>(5000, kMax), {}, 1, "all max");
  expect_round_trip(std::vector<int32_t>(5000, -kMax), {}, 1, "all min");
  std::vector<int32_t> alternating(5000);
  for (size_t i = 0; i < alternating.size(); ++i) alternating[i] = i % 2 ? kMax : -kMax;
  expect_round_trip(alternating, {}, 1, "alternating extremes");
  expect_round_trip({}, {}, 1, "empty");
}

TEST(ResidualCoder, EveryGolombLength) {
  // Every magnitude around each power of two (and each power of two past the escape), so every
  // Exp-Golomb length 0..30 and the escape boundary are crossed, in both signs.
  std::vector<int32_t> values;
  for (int b = 0; b <= 31; ++b)
    for (int64_t d = -2; d <= 2; ++d)
      for (int64_t base : {int64_t(1) << b, (int64_t(1) << b) + kEscapeMagnitude - 1}) {
        int64_t v = base + d;
        if (v < 0 || v > kMax) continue;
        values.push_back(int32_t(v));
        values.push_back(int32_t(-v));
      }
  expect_round_trip(values, {}, 1, "golomb lengths");
}

TEST(ResidualCoder, InterleavedContexts) {
  // Four sources with very different scales, interleaved at random over 12 contexts.
  std::mt19937 g(3);
  const double scales[] = {0.2, 1.5, 9.0, 300.0};
  std::vector<std::vector<int32_t>> sources;
  for (int s = 0; s < 4; ++s) sources.push_back(laplacian(scales[s], 20000, uint32_t(s + 10)));
  std::vector<int32_t> values;
  std::vector<int> ctx;
  std::vector<size_t> next(4, 0);
  for (size_t i = 0; i < 40000; ++i) {
    int c = int(g() % 12);
    size_t s = size_t(c % 4);
    values.push_back(sources[s][next[s]++ % sources[s].size()]);
    ctx.push_back(c);
  }
  expect_round_trip(values, ctx, 12, "interleaved");

  // Separate contexts must pay: coding the same stream in one context is bigger.
  std::vector<uint8_t> separate = encode_all(values, ctx, 12);
  std::vector<uint8_t> shared = encode_all(values, {}, 1);
  EXPECT_LT(double(separate.size()), 0.9 * double(shared.size()));
}

TEST(ResidualCoder, CloseToEmpiricalEntropy) {
  for (double scale : {0.5, 1.0, 3.0, 8.0, 20.0}) {
    std::vector<int32_t> v = laplacian(scale, 200000, 42);
    double bits = entropy_bits(v);
    double coded = 8.0 * double(encode_all(v, {}, 1).size());
    EXPECT_LT(coded, bits * 1.035) << "scale " << scale;
    EXPECT_GT(coded, bits * 0.99) << "scale " << scale;  // an adaptive order-0 coder cannot beat it
  }
}

TEST(ResidualCoder, CostEstimateMatchesSize) {
  for (double scale : {0.05, 0.5, 2.0, 10.0, 5000.0}) {
    std::vector<int32_t> v = laplacian(scale, 50000, 9);
    RansEncoder enc;
    ResidualCoder coder(2);
    uint64_t estimate_q8 = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      int ctx = int(i % 2);
      uint32_t before = coder.cost_bits_q8(v[i], ctx);
      estimate_q8 += before;
      EXPECT_EQ(coder.cost_bits_q8(v[i], ctx), before);  // does not adapt
      coder.encode(enc, v[i], ctx);
    }
    double actual_bits = 8.0 * double(enc.finish().size());
    double estimate_bits = double(estimate_q8) / 256.0;
    EXPECT_NEAR(estimate_bits, actual_bits, 0.05 * actual_bits + 64) << "scale " << scale;
  }
}

TEST(ResidualCoder, CostOfKnownValues) {
  ResidualCoder coder(1);
  // Fresh models start at the spec's initial table: symbol 0 has frequency 10946, +1 and -1 5474,
  // +7 (symbol 13) 86, the escape 87; the escape model's symbol 0 (n = 0) 10946.
  EXPECT_EQ(coder.cost_bits_q8(0, 0), freq_cost_q8(10946));
  EXPECT_EQ(coder.cost_bits_q8(-1, 0), freq_cost_q8(5474));
  EXPECT_EQ(coder.cost_bits_q8(7, 0), freq_cost_q8(86));
  EXPECT_NEAR(double(freq_cost_q8(10946)), 256.0 * (15 - std::log2(10946.0)), 1.0);
  EXPECT_NEAR(double(freq_cost_q8(86)), 256.0 * (15 - std::log2(86.0)), 1.0);
  // |r| = 8: escape + length symbol n = 0 + 0 raw bits + sign (1).
  EXPECT_EQ(coder.cost_bits_q8(8, 0), freq_cost_q8(87) + freq_cost_q8(10946) + 256u);
  // |r| = 10: m + 1 = 3, n = 1 (frequency 5474): 1 raw bit + sign.
  EXPECT_EQ(coder.cost_bits_q8(-10, 0), freq_cost_q8(87) + freq_cost_q8(5474) + 2 * 256u);
  // |r| = kMax: m + 1 = 2^31 - 8, n = 30: symbol 15 (87), 4 raw bits for n - 15, 30 + 1 raw bits.
  EXPECT_EQ(coder.cost_bits_q8(kMax, 0), freq_cost_q8(87) + freq_cost_q8(87) + 35u * 256u);
  // After a long run of zeros a zero is nearly free and a one is expensive.
  RansEncoder enc;
  for (int i = 0; i < 1000; ++i) coder.encode(enc, 0, 0);
  EXPECT_LE(coder.cost_bits_q8(0, 0), 1u);
  EXPECT_GE(coder.cost_bits_q8(1, 0), 15u * 256u - 8);
}

TEST(ResidualCoder, RejectsBadArguments) {
  // (encode and cost_bits_q8 check their preconditions in debug builds only: hot path.)
  EXPECT_THROW(ResidualCoder(0), Error);
  EXPECT_THROW(ResidualCoder(-1), Error);
}

TEST(ResidualCoder, ResetRestoresInitialState) {
  std::vector<int32_t> v = laplacian(3.0, 3000, 1);
  std::vector<uint8_t> fresh = encode_all(v, {}, 1);
  RansEncoder enc;
  ResidualCoder coder(1);
  for (int32_t x : laplacian(50.0, 3000, 2)) coder.encode(enc, x, 0);
  enc.finish();
  coder.reset();
  for (int32_t x : v) coder.encode(enc, x, 0);
  EXPECT_EQ(enc.finish(), fresh);
}

// Streams that a real encoder cannot produce, built symbol by symbol with models that mirror the
// coder's layout (main and escape model of context set 0). The Exp-Golomb length cannot exceed
// 30 (15 + a 4-bit field), so the one impossible value is a magnitude above 2^31 - 1.
TEST(ResidualCoder, MagnitudeOverflowIsCorrupt) {
  // n = 30 with all suffix bits set: |r| = 2^31 - 1 + 8 > 2^31 - 1.
  auto stream = [](uint32_t suffix) {
    RansEncoder enc;
    SymbolModel main, escape;
    encode_symbol(enc, main, kEscapeSymbol);
    encode_symbol(enc, escape, 15);
    enc.put_bits(15, 4);  // n = 30
    enc.put_bits(suffix, 30);
    enc.put_bits(1, 1);  // negative
    return enc.finish();
  };
  std::vector<uint8_t> bytes = stream((1u << 30) - 1);
  RansDecoder dec(bytes.data(), bytes.size());
  ResidualCoder coder(1);
  EXPECT_EQ(coder.decode(dec, 0), 0);
  EXPECT_TRUE(dec.overrun());

  // The largest legal suffix for n = 30 decodes to exactly -kMax.
  bytes = stream((1u << 30) - 1 - (kEscapeMagnitude - 1));
  RansDecoder dec2(bytes.data(), bytes.size());
  ResidualCoder coder2(1);
  EXPECT_EQ(coder2.decode(dec2, 0), -kMax);
  EXPECT_FALSE(dec2.overrun());
  EXPECT_TRUE(dec2.finished());
}

TEST(ResidualCoder, TruncatedStreamsNeverDecodeSilently) {
  std::vector<int32_t> v = laplacian(4.0, 3000, 5);
  std::vector<uint8_t> bytes = encode_all(v, {}, 1);
  ASSERT_GT(bytes.size(), 100u);
  for (size_t keep = 0; keep < bytes.size(); ++keep) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep));
    RansDecoder dec(cut.data(), cut.size());
    ResidualCoder coder(1);
    for (int32_t x : v) {
      (void)x;
      ASSERT_NE(coder.decode(dec, 0), INT32_MIN);
    }
    // rANS chunks have an exact length: any truncation is seen, at the latest at the end.
    EXPECT_FALSE(dec.finished()) << "kept " << keep;
    if (keep + 16 < bytes.size()) {
      EXPECT_TRUE(dec.overrun()) << "kept " << keep;
    }
  }
}

TEST(ResidualCoder, GarbageInputIsBounded) {
  std::mt19937 g(77);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> buf(g() % 300);
    int fill = trial % 3;
    for (uint8_t& b : buf) b = fill == 0 ? 0x00 : fill == 1 ? 0xFF : uint8_t(g());
    RansDecoder dec(buf.data(), buf.size());
    ResidualCoder coder(4);
    for (int i = 0; i < 20000; ++i) {
      int32_t got = coder.decode(dec, i % 4);
      ASSERT_GE(got, -kMax);
    }
    // 20000 residuals of a garbage stream: at the least, it cannot end like a valid chunk.
    EXPECT_FALSE(dec.finished()) << "trial " << trial;
  }
}

// Frozen format: these bytes may only change together with spec/bitstream-entropy.md.
TEST(ResidualCoder, GoldenBytes) {
  const int32_t values[] = {0, 1, -1, 2, -3, 0, 0, 5, 14, 15, -16, 100, -1000, 70000, kMax, -kMax, 0, 1, 1, 1};
  RansEncoder enc;
  ResidualCoder coder(2);
  BitModel flag;
  int i = 0;
  for (int32_t x : values) {
    coder.encode(enc, x, i % 2);
    if (i % 5 == 4) enc.put_bit(flag, i % 3 == 0);
    ++i;
  }
  enc.put_bits(0x2A5, 10);
  std::vector<uint8_t> bytes = enc.finish();
  std::string hex;
  for (uint8_t b : bytes) {
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02x", b);
    hex += buf;
  }
  EXPECT_EQ(hex, "00a80600a92f2000f275cc0121991c0e9ef5d53bc9e6dfff5af9ffffdca24fb4ff7fb4055f20");

  RansDecoder dec(bytes.data(), bytes.size());
  ResidualCoder dcoder(2);
  BitModel dflag;
  i = 0;
  for (int32_t x : values) {
    EXPECT_EQ(dcoder.decode(dec, i % 2), x);
    if (i % 5 == 4) {
      EXPECT_EQ(dec.decode_bit(dflag), i % 3 == 0);
    }
    ++i;
  }
  EXPECT_EQ(dec.decode_bits(10), 0x2A5u);
  EXPECT_TRUE(dec.finished());
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// The spec's independent Python decoder must agree with the golden stream above.
TEST(ResidualCoder, ReferenceDecoderAgrees) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 not available";
  std::string command = std::string("python3 ") + STRATA_SOURCE_DIR "/tests/entropy/reference_decoder.py";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

}  // namespace
}  // namespace strata
