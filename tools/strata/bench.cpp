// strata bench: measures the codec on a glTF morph animation without writing anything:
// rate (bpvf), error (KG, max, RMSE) and single-thread encode/decode throughput.
#include <time.h>

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "codec/codec.h"
#include "codec/frame_order.h"
#include "codec_options.h"
#include "command.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "metrics/metrics.h"

namespace strata::cli {

namespace {

struct BenchArgs {
  std::string input;
  CodecFlags codec;
  int repeat = 3;
  bool json = false;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the calling thread: on a shared machine the wall clock also counts the time other
// processes held the core, the thread's CPU time does not (it still includes their cache misses).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void run_bench(const BenchArgs& a) {
  gltf::Document doc = gltf::read_document(a.input);
  // Its rate and error would be of a second lossy pass, against an already decoded animation.
  require(!container::is_compressed(doc),
          a.input + ": already uses " + std::string(container::kExtensionName) +
              "; bench measures the codec against an original animation: run it on the uncompressed file, "
              "or `strata decode` this one first to bench its decoded animation");
  std::vector<gltf::SequencePrimitive> prims = gltf::extract_sequences(doc);
  require(!prims.empty(), a.input + ": no primitive with POSITION morph targets");
  for (const auto& p : prims) {
    const MeshSequence& s = p.sequence;
    const uint64_t vf = uint64_t(s.vertex_count) * s.frame_count();
    auto t0 = std::chrono::steady_clock::now();
    Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, a.codec.decompose_options());
    const double t_layers = seconds_since(t0);
    EncodeOptions eo = a.codec.encode_options();
    int search_runs = 0;
    if (a.codec.target_kg > 0) {  // the step encode --error would search, on this sequence
      container::ContainerOptions search;
      search.codec = eo;
      search.target_kg = a.codec.target_kg;
      const std::string label = "mesh " + std::to_string(p.mesh) + " primitive " + std::to_string(p.primitive);
      eo = container::search_target_kg(s, layers, search, label, &search_runs);
    }
    eo.threads = 1;
    Stream stream;
    double t_encode = 1e30, t_decode = 1e30, cpu_encode = 1e30, cpu_decode = 1e30;
    std::vector<float> decoded;
    for (int r = 0; r < a.repeat; ++r) {
      t0 = std::chrono::steady_clock::now();
      double c0 = thread_cpu_seconds();
      stream = encode_sequence(s, layers, eo);
      t_encode = std::min(t_encode, seconds_since(t0));
      cpu_encode = std::min(cpu_encode, thread_cpu_seconds() - c0);
      t0 = std::chrono::steady_clock::now();
      c0 = thread_cpu_seconds();
      decoded = decode_sequence(stream, layers, stream.header.layer_count);
      t_decode = std::min(t_decode, seconds_since(t0));
      cpu_decode = std::min(cpu_decode, thread_cpu_seconds() - c0);
    }
    const std::vector<uint8_t> bytes = serialize(stream);
    // A streamed decode (one output frame buffer): the decoder's own peak working memory.
    std::vector<ChunkView> chunks;
    for (const auto& c : stream.layer_chunks) chunks.push_back({c.data(), c.size()});
    size_t streamed_peak = 0;
    {
      SequenceDecoder decoder(stream.header, chunks, layers, stream.header.layer_count);
      std::vector<float> frame(size_t(s.vertex_count) * 3);
      uint32_t index = 0;
      while (decoder.next(frame.data(), &index)) {
      }
      streamed_peak = decoder.peak_working_bytes();
    }
    // Random access: a cold seek (a new decoder, seek, one frame) to the frame whose seek decodes
    // the most frames (the one coded last in its segment), against decoding the whole sequence.
    const std::vector<CodedFrame> order = coding_order(stream.header.frame_count, stream.header.group_size,
                                                       stream.header.keyframe_interval);
    uint32_t worst_frame = 0;
    size_t worst_cost = 0, segment_start = 0;
    for (size_t i = 0; i < order.size(); ++i) {
      if (i == 0 || order[i].segment != order[i - 1].segment) segment_start = i;
      if (i - segment_start + 1 > worst_cost) {
        worst_cost = i - segment_start + 1;
        worst_frame = order[i].frame;
      }
    }
    double cpu_seek = 1e30;
    {
      std::vector<float> frame(size_t(s.vertex_count) * 3);
      for (int r = 0; r < a.repeat; ++r) {
        const double c0 = thread_cpu_seconds();
        SequenceDecoder decoder(stream.header, chunks, layers, stream.header.layer_count);
        decoder.seek(worst_frame);
        uint32_t index = 0;
        decoder.next(frame.data(), &index);
        cpu_seek = std::min(cpu_seek, thread_cpu_seconds() - c0);
      }
    }
    ErrorMetrics e = compare_positions(s.positions.data(), decoded.data(), s.vertex_count, s.frame_count());
    nlohmann::json j;
    j["input"] = a.input;
    j["mesh"] = p.mesh;
    j["primitive"] = p.primitive;
    j["vertices"] = s.vertex_count;
    j["frames"] = s.frame_count();
    j["layers"] = stream.header.layer_count;
    std::vector<uint32_t> counts = stream.header.layer_vertex_counts;
    j["layer_vertices"] = counts;
    std::vector<size_t> chunk_bytes;
    for (const auto& c : stream.layer_chunks) chunk_bytes.push_back(c.size());
    j["layer_bytes"] = chunk_bytes;
    j["order"] = a.codec.order;
    j["group_size"] = eo.group_size;
    j["predictor"] = a.codec.predictor;
    j["step"] = quantization_step(stream.header);
    j["grid_unit"] = stream.header.step;
    j["target_kg"] = a.codec.target_kg > 0 ? nlohmann::json(a.codec.target_kg) : nlohmann::json();
    j["search_runs"] = search_runs;
    j["stream_bytes"] = bytes.size();
    j["bpvf"] = bpvf(uint64_t(bytes.size()) * 8, s.vertex_count, s.frame_count());
    j["kg"] = e.kg;
    j["max_abs"] = e.max_abs;
    j["rmse"] = e.rmse;
    j["decompose_seconds"] = t_layers;
    j["encode_vertex_frames_per_second"] = double(vf) / t_encode;
    j["decode_vertex_frames_per_second"] = double(vf) / t_decode;
    j["encode_cpu_vertex_frames_per_second"] = double(vf) / cpu_encode;
    j["decode_cpu_vertex_frames_per_second"] = double(vf) / cpu_decode;
    j["streamed_decode_peak_bytes"] = streamed_peak;
    j["keyframe_interval"] = stream.header.keyframe_interval;
    j["seek_worst_frame"] = worst_frame;
    j["seek_worst_decoded_frames"] = worst_cost;
    j["seek_worst_cpu_seconds"] = cpu_seek;
    j["seek_worst_fraction_of_decode"] = cpu_seek / cpu_decode;
    if (a.json) {
      std::cout << j.dump() << "\n";
    } else {
      std::cout << a.input << " mesh " << p.mesh << " primitive " << p.primitive << ": " << s.vertex_count << " vertices, "
                << s.frame_count() << " frames, " << stream.header.layer_count << " layers, step " << quantization_step(stream.header) << "\n"
                << "  stream " << bytes.size() << " bytes, " << j["bpvf"].get<double>() << " bpvf, KG " << e.kg << ", max error "
                << e.max_abs << "\n"
                << "  encode " << double(vf) / t_encode / 1e6 << " M vertex-frames/s, decode " << double(vf) / t_decode / 1e6
                << " M vertex-frames/s (one thread, best of " << a.repeat << ")\n"
                << "  per CPU second of the thread: encode " << double(vf) / cpu_encode / 1e6 << ", decode "
                << double(vf) / cpu_decode / 1e6 << " M vertex-frames/s\n"
                << "  streamed decode working memory " << streamed_peak / 1024 << " KiB (" << double(streamed_peak) / s.vertex_count
                << " bytes per vertex)\n"
                << "  cold seek to frame " << worst_frame << " (the worst: " << worst_cost << " frames decoded) "
                << 1e3 * cpu_seek << " ms CPU, " << 100 * cpu_seek / cpu_decode << "% of the whole decode\n";
    }
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "Measure rate, error and codec speed on a glTF morph animation (writes nothing)");
  cmd->add_option("input", args->input, "input .glb or .gltf")->required();
  args->codec.add_to(*cmd);
  cmd->add_option("--repeat", args->repeat, "timing runs (the best is reported)")->check(CLI::Range(1, 100));
  cmd->add_flag("--json", args->json, "one JSON object per primitive and line");
  cmd->callback([args] { run_guarded("bench", [&] { run_bench(*args); }); });
}

}  // namespace strata::cli
