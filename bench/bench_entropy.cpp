// Entropy coder throughput: residuals per second through the static-table rANS coder on Laplacian
// streams (tables built from the values, as the encoder builds them per segment).
// The codec needs ~60M residuals/s decoded (20M vertex-frames/s x 3 coordinates).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "entropy/cost_model.h"
#include "entropy/static_rans.h"

namespace {

constexpr int kContexts = 8;

std::vector<int32_t> laplacian(double scale, size_t n) {
  std::mt19937_64 g(1234);
  std::exponential_distribution<double> magnitude(1.0 / scale);
  std::bernoulli_distribution negative(0.5);
  std::vector<int32_t> v(n);
  for (int32_t& x : v) {
    x = int32_t(std::floor(magnitude(g) + 0.5));
    if (negative(g)) x = -x;
  }
  return v;
}

// Codes values with main table i mod kContexts and one escape table, as the codec does.
struct Coded {
  std::vector<strata::StaticTable> tables;
  std::vector<uint8_t> bytes;
};
Coded code(const std::vector<int32_t>& values) {
  strata::SymbolLog log;
  for (size_t i = 0; i < values.size(); ++i) log.residual(values[i], uint32_t(i % kContexts), kContexts);
  std::vector<uint32_t> counts(size_t(kContexts + 1) * strata::kTableSymbols, 0);
  log.count(counts);
  Coded c;
  c.tables.resize(kContexts + 1);
  for (int t = 0; t <= kContexts; ++t) {
    uint32_t weight[strata::kTableSymbols];
    strata::choose_weights(&counts[size_t(t) * strata::kTableSymbols], weight);
    c.tables[size_t(t)] = strata::normalize_weights(weight);
  }
  c.bytes = log.code(c.tables);
  return c;
}

// range(0) = scale x 10. Contexts rotate as the codec's would (axis x layer).
void BM_ResidualDecode(benchmark::State& state) {
  std::vector<int32_t> values = laplacian(double(state.range(0)) / 10.0, 1 << 20);
  const Coded c = code(values);
  for (auto _ : state) {
    strata::StaticRansDecoder dec(c.bytes.data(), c.bytes.size());
    int64_t sum = 0;
    for (size_t i = 0; i < values.size(); ++i) sum += strata::decode_residual(dec, c.tables[i % kContexts], c.tables[kContexts]);
    benchmark::DoNotOptimize(sum);
    if (!dec.finished()) state.SkipWithError("chunk did not end where it should");
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(values.size()));
  state.counters["bits/residual"] = 8.0 * double(c.bytes.size()) / double(values.size());
}
BENCHMARK(BM_ResidualDecode)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_ResidualEncode(benchmark::State& state) {
  std::vector<int32_t> values = laplacian(double(state.range(0)) / 10.0, 1 << 20);
  for (auto _ : state) {
    const Coded c = code(values);
    benchmark::DoNotOptimize(c.bytes.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(values.size()));
}
BENCHMARK(BM_ResidualEncode)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_ResidualCost(benchmark::State& state) {
  std::vector<int32_t> values = laplacian(double(state.range(0)) / 10.0, 1 << 20);
  strata::ResidualCostModel coder(kContexts);
  for (auto _ : state) {
    uint64_t sum = 0;
    for (size_t i = 0; i < values.size(); ++i) sum += coder.cost_bits_q8(values[i], int(i % kContexts));
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(values.size()));
}
BENCHMARK(BM_ResidualCost)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
