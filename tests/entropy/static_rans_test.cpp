// Static-table rANS (entropy/static_rans.h): weights to frequencies as the spec computes them, the
// table block, residual round trips, compression, malformed chunks, CRC-32 and the frozen golden
// bytes that the independent Python decoder also reads.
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
#include "entropy/static_rans.h"

namespace strata {
namespace {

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

double entropy_bits(const std::vector<int32_t>& v) {
  std::map<int32_t, size_t> histogram;
  for (int32_t x : v) ++histogram[x];
  double bits = 0;
  for (const auto& kv : histogram) bits -= double(kv.second) * std::log2(double(kv.second) / double(v.size()));
  return bits;
}

// Codes values with main table ctx[i] (contexts tables) and one shared escape table (index
// `contexts`) as the codec does: tables from the counts, then the symbols. Returns the table block
// followed by the rANS chunk; *tables_out receives the tables.
std::vector<uint8_t> code_all(const std::vector<int32_t>& values, const std::vector<int>& ctx, int contexts,
                              std::vector<StaticTable>* tables_out, size_t* block_size = nullptr) {
  SymbolLog log;
  for (size_t i = 0; i < values.size(); ++i) log.residual(values[i], uint32_t(ctx.empty() ? 0 : ctx[i]), uint32_t(contexts));
  std::vector<uint32_t> counts(size_t(contexts + 1) * kTableSymbols, 0);
  log.count(counts);
  BitWriter w;
  std::vector<StaticTable> tables(size_t(contexts + 1));
  for (int t = 0; t <= contexts; ++t) {
    uint32_t weight[kTableSymbols];
    choose_weights(&counts[size_t(t) * kTableSymbols], weight);
    write_table(w, weight);
    tables[size_t(t)] = normalize_weights(weight);
  }
  std::vector<uint8_t> out = w.finish();
  if (block_size) *block_size = out.size();
  const std::vector<uint8_t> chunk = log.code(tables);
  out.insert(out.end(), chunk.begin(), chunk.end());
  if (tables_out) *tables_out = tables;
  return out;
}

void expect_round_trip(const std::vector<int32_t>& values, const std::vector<int>& ctx, int contexts, const std::string& what) {
  size_t block = 0;
  std::vector<StaticTable> tables;
  const std::vector<uint8_t> bytes = code_all(values, ctx, contexts, &tables, &block);
  // The decoder reads the tables back from the block.
  BitReader r(bytes.data(), bytes.size());
  std::vector<StaticTable> read(size_t(contexts + 1));
  for (StaticTable& t : read) {
    uint32_t weight[kTableSymbols];
    read_table(r, weight);
    t = normalize_weights(weight);
  }
  ASSERT_FALSE(r.overrun()) << what;
  ASSERT_EQ(r.bytes_used(), block) << what;
  for (size_t t = 0; t < tables.size(); ++t)
    for (int i = 0; i <= kTableSymbols; ++i) ASSERT_EQ(read[t].cdf[i], tables[t].cdf[i]) << what;
  StaticRansDecoder d(bytes.data() + block, bytes.size() - block);
  for (size_t i = 0; i < values.size(); ++i)
    ASSERT_EQ(decode_residual(d, read[size_t(ctx.empty() ? 0 : ctx[i])], read[size_t(contexts)]), values[i]) << what << " value " << i;
  EXPECT_TRUE(d.finished()) << what;
}

// The spec's normalization (spec/bitstream-entropy.md 3), written out independently.
std::vector<uint32_t> reference_frequencies(const std::vector<uint32_t>& w) {
  uint64_t total = 0;
  for (uint32_t x : w) total += x;
  std::vector<uint32_t> f(16, 0);
  uint32_t sum = 0;
  for (size_t s = 0; s < 16; ++s) {
    if (w[s]) f[s] = std::max<uint32_t>(1, uint32_t(uint64_t(w[s]) * 4096 / total));
    sum += f[s];
  }
  size_t largest = 0;
  for (size_t s = 1; s < 16; ++s)
    if (f[s] > f[largest]) largest = s;
  f[largest] = f[largest] + 4096 - sum;
  return f;
}

TEST(StaticTables, NormalizationMatchesTheSpecAndKeepsEveryUsedSymbol) {
  std::mt19937 g(5);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint32_t> w(16, 0);
    const int used = 1 + int(g() % 16);
    for (int k = 0; k < used; ++k) w[g() % 16] = 1 + uint32_t(g() % (trial % 2 ? 9000 : 5));
    w[g() % 16] |= 1;  // at least one
    for (uint32_t& x : w) x = std::min(x, kMaxTableWeight);
    const StaticTable t = normalize_weights(w.data());
    const std::vector<uint32_t> f = reference_frequencies(w);
    ASSERT_EQ(t.cdf[0], 0);
    ASSERT_EQ(t.cdf[16], kTableTotal);
    for (int s = 0; s < 16; ++s) {
      ASSERT_EQ(t.freq(s), f[size_t(s)]) << "trial " << trial << " symbol " << s;
      ASSERT_EQ(t.freq(s) == 0, w[size_t(s)] == 0);
    }
    for (uint32_t slot = 0; slot < kTableTotal; slot += 7) {
      const int s = t.find(slot);
      ASSERT_LE(t.start(s), slot);
      ASSERT_LT(slot, t.start(s) + t.freq(s));
    }
  }
}

TEST(StaticTables, TableBlockRoundTripsAndRefusesGarbage) {
  std::mt19937 g(8);
  std::vector<std::vector<uint32_t>> weights;
  BitWriter w;
  for (int t = 0; t < 300; ++t) {
    uint32_t counts[16] = {0};
    if (t % 5 != 0)  // every fifth table unused
      for (int k = 0; k < 1 + t % 16; ++k) counts[g() % 16] += 1 + uint32_t(g() % (t % 3 ? 100000 : 10));
    uint32_t weight[16];
    choose_weights(counts, weight);
    for (int s = 0; s < 16; ++s) ASSERT_EQ(weight[s] == 0, counts[s] == 0);
    write_table(w, weight);
    weights.emplace_back(weight, weight + 16);
  }
  const std::vector<uint8_t> block = w.finish();
  BitReader r(block.data(), block.size());
  for (const auto& expected : weights) {
    uint32_t weight[16];
    EXPECT_EQ(read_table(r, weight), expected[0] + expected[15] + expected[7] > 0 || [&] {
      for (uint32_t x : expected)
        if (x) return true;
      return false;
    }());
    for (int s = 0; s < 16; ++s) ASSERT_EQ(weight[s], expected[size_t(s)]);
  }
  EXPECT_FALSE(r.overrun());
  // A truncated block or random bytes: an overrun or valid tables, never more.
  for (size_t n = 0; n < block.size(); n += 3) {
    BitReader t(block.data(), n);
    for (size_t k = 0; k < weights.size(); ++k) {
      uint32_t weight[16];
      read_table(t, weight);
      for (uint32_t x : weight) ASSERT_LE(x, kMaxTableWeight);
    }
    EXPECT_TRUE(t.overrun()) << n;
  }
}

TEST(StaticRans, RoundTripDistributions) {
  for (double scale : {0.05, 0.5, 2.0, 10.0, 300.0, 1e6}) expect_round_trip(laplacian(scale, 20000, 3), {}, 1, "scale " + std::to_string(scale));
  std::vector<int32_t> extremes = {kMaxResidual, -kMaxResidual, 0, 7, -7, 8, -8, 22, 23, 1 << 20, -(1 << 30)};
  for (int n = 0; n <= 30; ++n) {
    const int64_t m1 = int64_t(1) << n;
    for (int64_t v : {m1 + 7, m1 + 6 + m1 / 2, 2 * m1 + 6})
      if (v <= kMaxResidual) extremes.push_back(int32_t(n % 2 ? v : -v));
  }
  expect_round_trip(extremes, {}, 1, "every Golomb length");
  // Contexts interleaved with different statistics.
  std::vector<int32_t> values;
  std::vector<int> ctx;
  const std::vector<int32_t> a = laplacian(0.3, 30000, 1), b = laplacian(40, 30000, 2);
  for (size_t i = 0; i < a.size(); ++i) {
    values.push_back(a[i]);
    ctx.push_back(0);
    values.push_back(b[i]);
    ctx.push_back(2);  // table 1 stays unused
  }
  expect_round_trip(values, ctx, 3, "contexts");
}

TEST(StaticRans, CloseToEmpiricalEntropy) {
  for (double scale : {0.5, 1.0, 3.0}) {  // below the escape: a static order-0 table is the entropy
    std::vector<int32_t> v = laplacian(scale, 200000, 42);
    const double bits = entropy_bits(v);
    const double coded = 8.0 * double(code_all(v, {}, 1, nullptr).size());
    EXPECT_LT(coded, bits * 1.01 + 400) << "scale " << scale;
  }
}

TEST(StaticRans, ChunkLayoutAndMalformedChunks) {
  std::vector<StaticTable> tables;
  size_t block = 0;
  const std::vector<int32_t> v = laplacian(4.0, 5000, 7);
  const std::vector<uint8_t> bytes = code_all(v, {}, 1, &tables, &block);
  const std::vector<uint8_t> chunk(bytes.begin() + long(block), bytes.end());
  ASSERT_GE(chunk.size(), 16u);
  EXPECT_EQ(chunk.size() % 2, 0u);
  auto decode = [&](const std::vector<uint8_t>& c) {
    StaticRansDecoder d(c.data(), c.size());
    for (size_t i = 0; i < v.size(); ++i) decode_residual(d, tables[0], tables[1]);
    return d.finished();
  };
  EXPECT_TRUE(decode(chunk));
  for (size_t n = 0; n < chunk.size(); n += 5) EXPECT_FALSE(decode(std::vector<uint8_t>(chunk.begin(), chunk.begin() + long(n)))) << n;
  std::vector<uint8_t> longer = chunk;
  longer.push_back(0);
  longer.push_back(0);
  EXPECT_FALSE(decode(longer));
  std::vector<uint8_t> low = chunk;
  low[3] = 0;
  low[2] = 0;  // state 0 below L
  StaticRansDecoder d(low.data(), low.size());
  EXPECT_TRUE(d.overrun());
  // Garbage: bounded work, a flag or wrong values, never a crash.
  std::mt19937 g(11);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> junk(16 + 2 * (g() % 64));
    for (uint8_t& b : junk) b = uint8_t(g());
    StaticRansDecoder j(junk.data(), junk.size());
    for (int i = 0; i < 500; ++i) decode_residual(j, tables[0], tables[1]);
    EXPECT_FALSE(j.finished());
  }
}

TEST(StaticRans, Crc32IsTheZlibOne) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(check.data()), check.size()), 0xCBF43926u);
  EXPECT_EQ(crc32(nullptr, 0), 0u);
}

// The golden segment body of spec/bitstream-entropy.md section 8: three tables (main tables 0
// and 1, escape table 2), residual values[i] with main table i mod 2, then 10 raw bits 0x2A5.
std::vector<uint8_t> golden_body() {
  const int32_t values[] = {0, 1, -1, 2, -3, 0, 0, 5, 14, 15, -16, 100, -1000, 70000, kMaxResidual, -kMaxResidual, 0, 1, 1, 1};
  SymbolLog log;
  int i = 0;
  for (int32_t x : values) log.residual(x, uint32_t(i++ % 2), 2);
  log.bits(0x2A5, 10);
  std::vector<uint32_t> counts(3 * kTableSymbols, 0);
  log.count(counts);
  BitWriter w;
  std::vector<StaticTable> tables(3);
  for (int t = 0; t < 3; ++t) {
    uint32_t weight[kTableSymbols];
    choose_weights(&counts[size_t(t) * kTableSymbols], weight);
    write_table(w, weight);
    tables[size_t(t)] = normalize_weights(weight);
  }
  std::vector<uint8_t> out = w.finish();
  const std::vector<uint8_t> chunk = log.code(tables);
  out.insert(out.end(), chunk.begin(), chunk.end());
  return out;
}

// Frozen format: these bytes change only together with spec/bitstream-entropy.md.
TEST(StaticRans, GoldenBytes) {
  std::string hex;
  for (uint8_t b : golden_body()) {
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02x", b);
    hex += buf;
  }
  EXPECT_EQ(hex, "dfd2f5ef2fd7d7f75f5aeb07d96201003a028c024387c96cba461400695946a1bfd408bfffffc07fff2d00aff80f9422");
}

// The spec's independent Python decoder reads the golden bytes too.
TEST(StaticRans, ReferenceDecoderAgrees) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 not available";
  const std::string command = std::string("python3 ") + STRATA_SOURCE_DIR "/tests/entropy/reference_decoder.py";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

}  // namespace
}  // namespace strata
