// Speed of the layer predictors alone (lib/codec/predictors.cpp), items_per_second = predicted
// vertices per second: the finest layer of a subdivided icosphere (10,242 vertices, 4 layers),
// three animated frames on a 2^12 grid. This is the prediction half of decoding a layer > 1 (the
// other half is entropy decoding, bench_entropy.cpp), so a change to the predictors can be timed
// without the rest of the decoder.
//   Patch/cold: local frames of the current and reference frames computed, then the predictions
//               (a frame whose references were coded linearly)
//   Patch/warm: the reference's local frames already memoized (the usual case when decoding)
//   Linear:     motion-vector averaging
// Arg(0): P frame (one reference), Arg(1): B frame (two).
#include <benchmark/benchmark.h>

#include <vector>

#include "codec/predictors.h"
#include "codec/quantizer.h"
#include "layers/layers.h"
#include "synth/synth.h"

namespace {

struct Scene {
  strata::Layers layers;
  std::vector<int32_t> grid[3];  // past, cur, future
  strata::FrameMemo memo[3];
  strata::LayerSpan span;
};

Scene& scene() {
  static Scene* shared = [] {
    auto* s = new Scene;
    const strata::MeshSequence seq = strata::synth::closed_surface(5, 3);
    strata::DecomposeOptions options;
    options.layer_count = 4;
    s->layers = strata::decompose(seq.indices.data(), seq.indices.size(), seq.vertex_count, options);
    const double step = strata::step_for_bits(seq, 12);
    for (int t = 0; t < 3; ++t) {
      s->grid[t].resize(size_t(seq.vertex_count) * 3);
      strata::quantize_frame(seq.frame(size_t(t)), seq.vertex_count, step, s->grid[t].data());
    }
    size_t first = 0;
    for (int l = 0; l + 1 < s->layers.layer_count; ++l) first += s->layers.vertices[size_t(l)].size();
    const std::vector<uint32_t>& finest = s->layers.vertices[size_t(s->layers.layer_count - 1)];
    s->span = strata::LayerSpan{finest.data(), uint32_t(finest.size()), first};
    return s;
  }();
  return *shared;
}

// A fresh memo of frame t with the layer's ring sums (what the traversal computes first).
void reset_memo(Scene& s, int t) {
  s.memo[t].reset(uint32_t(s.layers.layer_of_vertex.size()), uint32_t(s.layers.layer_count));
  strata::compute_ring_sums(s.layers, s.span, strata::FrameRefs{s.grid[t].data(), &s.memo[t], {}, {}});
}

void reset_memos(Scene& s) {
  for (int t = 0; t < 3; ++t) reset_memo(s, t);
}

strata::FrameRefs refs(Scene& s, bool bidirectional) {
  strata::FrameRefs f{s.grid[1].data(), &s.memo[1], {s.grid[0].data(), &s.memo[0]}, {}};
  if (bidirectional) f.future = strata::FrameData{s.grid[2].data(), &s.memo[2]};
  return f;
}

void run(benchmark::State& state, int mode, bool cold) {
  Scene& s = scene();
  const bool bidirectional = state.range(0) != 0;
  const uint32_t layer = uint32_t(s.layers.layer_count - 1);
  std::vector<int32_t> out(size_t(s.span.count) * 3);
  reset_memos(s);
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      reset_memos(s);
      state.ResumeTiming();
    } else {
      // Only the current frame's local frames are new in a decoded frame.
      state.PauseTiming();
      reset_memo(s, 1);
      state.ResumeTiming();
    }
    strata::predict_layer(mode, s.layers, layer, s.span, refs(s, bidirectional), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.span.count));
  state.counters["vertices"] = double(s.span.count);
}

void BM_PredictPatchCold(benchmark::State& state) { run(state, strata::kPredictPatch, true); }
void BM_PredictPatchWarm(benchmark::State& state) { run(state, strata::kPredictPatch, false); }
void BM_PredictLinear(benchmark::State& state) { run(state, strata::kPredictLinear, false); }

}  // namespace

BENCHMARK(BM_PredictPatchCold)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PredictPatchWarm)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PredictLinear)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
