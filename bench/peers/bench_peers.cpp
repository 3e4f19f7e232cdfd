// strata_peers_bench: strata beside Draco's keyframe animation coder, Draco's mesh coder per frame
// and meshopt (gltfpack -cc) on the same sequences at a matched max error, one thread each.
//
// For every sequence found (--data DIR: chicken, cow, dance, horse-gallop; absent ones are skipped
// with a note) and every target KG (0.15 and 0.02): strata encodes as `strata bench IN --error KG`
// does (encode's defaults, the step container::search_target_kg finds), and writes the whole file
// as `strata encode --error KG` would, to count its bytes. strata's measured max error is then the
// bound every peer is matched to (peers::encode_matched: its coarsest quantization whose own
// decode stays within it). The searches run once, before any timing.
//
// Then Google Benchmark times, per sequence, KG and coder, one encode and one decode of the whole
// sequence (items_per_second = vertex-frames per CPU second of the thread); every row carries the
// bytes and the errors as counters. scripts/results.py runs it with --benchmark_repetitions and
// --benchmark_enable_random_interleaving and takes the best repetition of each row.
//
// --synthetic runs a small generated sequence instead (the test that keeps this program working).
#include <benchmark/benchmark.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/stream.h"
#include "codec_options.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "metrics/metrics.h"
#include "peers.h"
#include "synth/synth.h"

namespace {

using namespace strata;

const char* const kSequences[] = {"chicken", "cow", "dance", "horse-gallop"};
const double kTargetKgs[] = {0.15, 0.02};

struct Input {
  std::string name;
  gltf::Document document;
  MeshSequence sequence;  // its first animated primitive
};

// The bytes `strata encode --error target_kg` writes for the document.
uint64_t whole_file_bytes(const gltf::Document& document, const container::ContainerOptions& options) {
  char dir[] = "/tmp/strata-peers-XXXXXX";
  require(mkdtemp(dir) != nullptr, "cannot make a temporary folder");
  const std::string path = std::string(dir) + "/out.glb";
  uint64_t bytes = 0;
  try {
    for (const WrittenFile& w : gltf::write_document(container::encode_document(document, options).document, path,
                                                     container::write_options()))
      bytes += w.bytes;
  } catch (...) {
    std::remove(path.c_str());
    rmdir(dir);
    throw;
  }
  std::remove(path.c_str());
  rmdir(dir);
  return bytes;
}

// One sequence at one target KG: strata's stream and numbers, and every peer matched to its max error.
struct Case {
  std::shared_ptr<const Input> input;
  double target_kg = 0;
  Layers layers;
  EncodeOptions options;
  Stream stream;
  uint64_t stream_bytes = 0, file_bytes = 0;
  ErrorMetrics error;
  std::vector<peers::Coder> coders;
  std::vector<peers::Matched> matched;
};

Case prepare(std::shared_ptr<const Input> input, double target_kg) {
  Case c;
  c.input = input;
  c.target_kg = target_kg;
  const MeshSequence& s = input->sequence;
  const cli::CodecFlags flags;  // encode's and bench's defaults
  container::ContainerOptions search;
  search.codec = flags.encode_options();
  search.codec.step = 0;
  search.layers = flags.decompose_options();
  search.target_kg = target_kg;
  c.layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, search.layers);
  int runs = 0;
  c.options = container::search_target_kg(s, c.layers, search, input->name, &runs);
  c.options.threads = 1;
  c.stream = encode_sequence(s, c.layers, c.options);
  c.stream_bytes = serialize(c.stream).size();
  const std::vector<float> decoded = decode_sequence(c.stream, c.layers, c.stream.header.layer_count);
  c.error = compare_positions(s.positions.data(), decoded.data(), s.vertex_count, s.frame_count());
  c.file_bytes = whole_file_bytes(input->document, search);
  for (peers::Coder coder : peers::all_coders()) {
    peers::Matched m = peers::encode_matched(coder, s, c.error.max_abs);
    require(!m.coded.bytes.empty() && std::isfinite(m.max_abs), input->name + ": " + peers::coder_name(coder) + " failed");
    if (!m.matched)
      std::cerr << input->name << " KG " << target_kg << ": " << peers::coder_name(coder) << " cannot reach max error "
                << c.error.max_abs << " (best " << m.max_abs << " at " << m.coded.setting << ")\n";
    c.coders.push_back(coder);
    c.matched.push_back(std::move(m));
  }
  return c;
}

double bpvf_of(uint64_t bytes, const MeshSequence& s) { return bpvf(bytes * 8, s.vertex_count, s.frame_count()); }

void set_counters(benchmark::State& state, const MeshSequence& s, uint64_t bytes, const ErrorMetrics& e, double bound) {
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.vertex_count) * int64_t(s.frame_count()));
  state.counters["vertices"] = s.vertex_count;
  state.counters["frames"] = double(s.frame_count());
  state.counters["bytes"] = double(bytes);
  state.counters["bpvf"] = bpvf_of(bytes, s);
  state.counters["kg"] = e.kg;
  state.counters["max_abs"] = e.max_abs;
  state.counters["max_error_bound"] = bound;
}

void register_case(const std::shared_ptr<const Case>& c) {
  const MeshSequence& s = c->input->sequence;
  char kg[32];
  std::snprintf(kg, sizeof kg, "%g", c->target_kg);
  const std::string prefix = c->input->name + "/kg" + kg + "/";
  auto add = [&](const std::string& name, std::function<void(benchmark::State&)> run) {
    benchmark::RegisterBenchmark((prefix + name).c_str(), [run](benchmark::State& state) { run(state); })
        ->Unit(benchmark::kMillisecond);
  };
  auto strata_counters = [c, &s](benchmark::State& state) {
    set_counters(state, s, c->stream_bytes, c->error, c->error.max_abs);
    state.counters["file_bytes"] = double(c->file_bytes);
    state.counters["file_bpvf"] = bpvf_of(c->file_bytes, s);
    state.counters["layers"] = c->stream.header.layer_count;
    state.counters["step"] = c->stream.header.step;
  };
  add("strata/encode", [c, &s, strata_counters](benchmark::State& state) {
    for (auto _ : state) benchmark::DoNotOptimize(encode_sequence(s, c->layers, c->options).layer_chunks.data());
    strata_counters(state);
  });
  add("strata/decode", [c, strata_counters](benchmark::State& state) {
    for (auto _ : state) benchmark::DoNotOptimize(decode_sequence(c->stream, c->layers, c->stream.header.layer_count).data());
    strata_counters(state);
  });
  for (size_t i = 0; i < c->coders.size(); ++i) {
    const std::string name = peers::coder_name(c->coders[i]);
    const peers::Matched* m = &c->matched[i];
    auto peer_counters = [c, m, &s](benchmark::State& state) {
      ErrorMetrics e;
      e.kg = m->kg;
      e.max_abs = m->max_abs;
      set_counters(state, s, m->coded.bytes.size(), e, c->error.max_abs);
      state.counters["matched"] = m->matched ? 1 : 0;
      state.SetLabel(m->coded.setting);
    };
    add(name + "/encode", [c, m, &s, peer_counters](benchmark::State& state) {
      for (auto _ : state) benchmark::DoNotOptimize(peers::encode(m->coded.coder, s, m->goal).bytes.data());
      peer_counters(state);
    });
    add(name + "/decode", [m, peer_counters](benchmark::State& state) {
      for (auto _ : state) benchmark::DoNotOptimize(peers::decode(m->coded).data());
      peer_counters(state);
    });
  }
}

std::shared_ptr<const Input> read_input(const std::string& dir, const std::string& name) {
  const std::string path = dir + "/" + name + ".glb";
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    std::cerr << "strata_peers_bench: " << path << " not found: skipped\n";
    return nullptr;
  }
  auto input = std::make_shared<Input>();
  input->name = name;
  input->document = gltf::read_document(path);
  std::vector<gltf::SequencePrimitive> prims = gltf::extract_sequences(input->document);
  require(!prims.empty(), path + ": no primitive with POSITION morph targets");
  input->sequence = std::move(prims[0].sequence);
  return input;
}

std::shared_ptr<const Input> synthetic_input() {
  auto input = std::make_shared<Input>();
  input->name = "synthetic";
  input->sequence = synth::closed_surface(3, 24);  // 642 vertices: several keyframe attributes
  input->document = gltf::make_sequence_document(input->sequence);
  return input;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = STRATA_DATA_DIR;
  bool synthetic = false;
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--data=", 0) == 0)
      data = arg.substr(7);
    else if (arg == "--synthetic")
      synthetic = true;
    else
      rest.push_back(argv[i]);
  }
  int rest_count = int(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 2;
  try {
    std::vector<std::shared_ptr<const Input>> inputs;
    if (synthetic) {
      inputs.push_back(synthetic_input());
    } else {
      for (const char* name : kSequences)
        if (auto input = read_input(data, name)) inputs.push_back(input);
    }
    for (const auto& input : inputs)
      for (double kg : kTargetKgs) {
        std::cerr << "strata_peers_bench: " << input->name << " at KG " << kg << ": searching each coder's quantization\n";
        register_case(std::make_shared<const Case>(prepare(input, kg)));
      }
  } catch (const std::exception& e) {
    std::cerr << "strata_peers_bench: " << e.what() << "\n";
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
