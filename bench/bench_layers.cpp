// Layer decomposition speed, items_per_second = input vertices per second. The decoder runs
// decompose() at load time, so this is part of the decode cost.
#include <benchmark/benchmark.h>

#include <string>

#include "gltf/gltf.h"
#include "layers/layers.h"
#include "synth/synth.h"

namespace {

void run(benchmark::State& state, const strata::MeshSequence& s, int layer_count) {
  strata::DecomposeOptions options;
  options.layer_count = layer_count;
  int layers = 0;
  for (auto _ : state) {
    strata::Layers l = strata::decompose(s.indices.data(), s.indices.size(), s.vertex_count, options);
    layers = l.layer_count;
    benchmark::DoNotOptimize(l.layer_of_vertex.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.vertex_count));
  state.counters["vertices"] = double(s.vertex_count);
  state.counters["triangles"] = double(s.triangle_count());
  state.counters["layers"] = double(layers);
}

void BM_DecomposeChicken(benchmark::State& state) {
  static const strata::MeshSequence* chicken = [] {
    try {
      auto doc = strata::gltf::read_document(std::string(STRATA_DATA_DIR) + "/chicken.glb");
      auto seqs = strata::gltf::extract_sequences(doc);
      if (seqs.empty()) return static_cast<strata::MeshSequence*>(nullptr);
      auto* s = new strata::MeshSequence(std::move(seqs[0].sequence));
      s->positions.resize(size_t(s->vertex_count) * 3);  // connectivity is all that matters here
      return s;
    } catch (const std::exception&) {
      return static_cast<strata::MeshSequence*>(nullptr);
    }
  }();
  if (!chicken) {
    state.SkipWithError("chicken.glb not available");
    return;
  }
  run(state, *chicken, int(state.range(0)));
}
BENCHMARK(BM_DecomposeChicken)->Arg(8)->Arg(0)->Unit(benchmark::kMicrosecond);

// synth::large: a 1024 x 512 torus, 524,288 vertices and 1,048,576 triangles.
void BM_DecomposeLarge(benchmark::State& state) {
  static const strata::MeshSequence large = strata::synth::large(1);
  run(state, large, int(state.range(0)));
}
BENCHMARK(BM_DecomposeLarge)->Arg(8)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

// main() comes from benchmark::benchmark_main (bench/CMakeLists.txt).

