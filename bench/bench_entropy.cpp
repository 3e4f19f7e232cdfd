// Entropy coder throughput: residuals per second through ResidualCoder on Laplacian streams.
// The codec needs ~60M residuals/s decoded (20M vertex-frames/s x 3 coordinates).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "entropy/residual_coder.h"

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

// range(0) = scale x 10. Contexts rotate as the codec's would (axis x layer).
void BM_ResidualDecode(benchmark::State& state) {
  std::vector<int32_t> values = laplacian(double(state.range(0)) / 10.0, 1 << 20);
  strata::RansEncoder enc;
  strata::ResidualCoder coder(kContexts);
  for (size_t i = 0; i < values.size(); ++i) coder.encode(enc, values[i], int(i % kContexts));
  std::vector<uint8_t> bytes = enc.finish();
  for (auto _ : state) {
    strata::RansDecoder dec(bytes.data(), bytes.size());
    strata::ResidualCoder decoder(kContexts);
    int64_t sum = 0;
    for (size_t i = 0; i < values.size(); ++i) sum += decoder.decode(dec, int(i % kContexts));
    benchmark::DoNotOptimize(sum);
    if (!dec.finished()) state.SkipWithError("chunk did not end where it should");
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(values.size()));
  state.counters["bits/residual"] = 8.0 * double(bytes.size()) / double(values.size());
}
BENCHMARK(BM_ResidualDecode)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_ResidualEncode(benchmark::State& state) {
  std::vector<int32_t> values = laplacian(double(state.range(0)) / 10.0, 1 << 20);
  for (auto _ : state) {
    strata::RansEncoder enc;
    strata::ResidualCoder coder(kContexts);
    for (size_t i = 0; i < values.size(); ++i) coder.encode(enc, values[i], int(i % kContexts));
    std::vector<uint8_t> bytes = enc.finish();
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(values.size()));
}
BENCHMARK(BM_ResidualEncode)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_ResidualCost(benchmark::State& state) {
  std::vector<int32_t> values = laplacian(double(state.range(0)) / 10.0, 1 << 20);
  strata::ResidualCoder coder(kContexts);
  for (auto _ : state) {
    uint64_t sum = 0;
    for (size_t i = 0; i < values.size(); ++i) sum += coder.cost_bits_q8(values[i], int(i % kContexts));
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(values.size()));
}
BENCHMARK(BM_ResidualCost)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
