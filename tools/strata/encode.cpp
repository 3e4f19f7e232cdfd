// strata encode IN -o OUT: compresses every morph-animated primitive of a glTF file into the
// STRATA_morph_compression container (Draco connectivity + the layered stream) and prints one
// summary line (or one JSON object with --json).
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "codec_options.h"
#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"

namespace strata::cli {
namespace {
namespace fs = std::filesystem;

struct EncodeArgs {
  std::string input;
  std::string output;
  CodecFlags codec;
  double error = 0;
  bool keep_static = false;
  bool sequential = false;
  bool dense_weights = false;
  bool verbose = false;
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory
};

// The file plus the external buffers it references.
uint64_t stored_bytes(const std::string& path, const gltf::Document& doc) {
  uint64_t total = fs::file_size(path);
  if (doc.json.contains("buffers"))
    for (const auto& b : doc.json["buffers"]) {
      if (!b.contains("uri") || !b["uri"].is_string()) continue;
      std::string uri = b["uri"].get<std::string>();
      if (uri.compare(0, 5, "data:") == 0) continue;
      std::error_code ec;
      fs::path file = fs::path(path).parent_path() / uri;
      if (fs::is_regular_file(file, ec)) total += fs::file_size(file);
    }
  return total;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void run_encode(const EncodeArgs& a, CLI::App* cmd) {
  auto t0 = std::chrono::steady_clock::now();
  require(a.output != a.input, "the output must not be the input");
  gltf::Document doc = gltf::read_document(a.input, a.max_memory_mib << 20);
  container::ContainerOptions o;
  o.max_memory = a.max_memory_mib << 20;
  o.codec = a.codec.encode_options();
  if (cmd->count("--step") == 0) o.codec.step = 0;
  o.layers = a.codec.decompose_options();
  o.target_kg = a.error;
  o.compress_static = !a.keep_static;
  o.edgebreaker = !a.sequential;
  o.compact_weights = !a.dense_weights;
  if (a.verbose || isatty(2)) o.progress = [](const std::string& m) { std::cerr << "strata encode: " << m << "\n"; };
  container::EncodeResult r = container::encode_document(doc, o);
  require(!r.primitives.empty(), a.input + ": no triangle primitive with POSITION morph targets to compress");
  gltf::write_document(r.document, a.output, container::write_options());
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  uint64_t in_bytes = stored_bytes(a.input, doc);
  uint64_t out_bytes = stored_bytes(a.output, r.document);
  uint64_t vertex_frames = 0;
  double kg = 0, max_abs = 0, bound = 0;
  for (const auto& p : r.primitives) {
    vertex_frames += uint64_t(p.vertices) * p.frames;
    kg = std::max(kg, p.kg);
    max_abs = std::max(max_abs, p.max_abs);
    bound = std::max(bound, p.error_bound);
  }
  double bpvf = double(out_bytes) * 8 / double(vertex_frames);
  if (a.json) {
    nlohmann::json j = {{"input", a.input}, {"output", a.output}, {"input_bytes", in_bytes}, {"output_bytes", out_bytes},
                        {"ratio", double(in_bytes) / double(out_bytes)}, {"bpvf", bpvf}, {"kg", kg},
                        {"max_abs", max_abs}, {"error_bound", bound}, {"seconds", seconds},
                        {"static_primitives", r.static_primitives},
                        {"weights_bytes_before", r.weights_bytes_before}, {"weights_bytes_after", r.weights_bytes_after}};
    j["primitives"] = nlohmann::json::array();
    for (const auto& p : r.primitives)
      j["primitives"].push_back({{"mesh", p.mesh}, {"primitive", p.primitive}, {"vertices", p.vertices},
                                 {"frames", p.frames}, {"layers", p.layers}, {"step", p.step},
                                 {"error_bound", p.error_bound}, {"kg", p.kg}, {"max_abs", p.max_abs},
                                 {"draco_bytes", p.draco_bytes}, {"draco_sequential_bytes", p.draco_sequential_bytes},
                                 {"draco_coding", p.edgebreaker ? "edgebreaker+vertex map" : "sequential"},
                                 {"header_bytes", p.header_bytes},
                                 {"layer_bytes", p.layer_bytes}, {"search_steps", p.search_steps}});
    std::cout << j.dump() << "\n";
    return;
  }
  if (a.verbose)
    for (const auto& p : r.primitives) {
      uint64_t stream = p.header_bytes;
      for (uint64_t b : p.layer_bytes) stream += b;
      std::cout << "  mesh " << p.mesh << " primitive " << p.primitive << ": " << p.vertices << " vertices, " << p.frames
                << " frames, " << p.layers << " layers, step " << p.step << ", Draco " << p.draco_bytes << " B (" << (p.edgebreaker ? "edgebreaker" : "sequential") << "), stream "
                << stream << " B, KG " << fixed(p.kg, 4) << ", max error " << p.max_abs << " (bound " << p.error_bound
                << ")" << (p.search_steps ? ", " + std::to_string(p.search_steps) + " search runs" : std::string())
                << "\n";
    }
  std::cout << a.input << " -> " << a.output << ": " << in_bytes << " -> " << out_bytes << " bytes (ratio "
            << fixed(double(in_bytes) / double(out_bytes), 2) << "), " << fixed(bpvf, 3) << " bpvf, KG " << fixed(kg, 4)
            << ", max error " << max_abs << ", " << fixed(seconds, 2) << " s\n";
}

}  // namespace

void add_encode_command(CLI::App& app) {
  auto args = std::make_shared<EncodeArgs>();
  auto* cmd = app.add_subcommand("encode", "Compress the morph-target animations of a glTF file (STRATA_morph_compression)");
  cmd->add_option("input", args->input, "input .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  args->codec.order = "hier";
  args->codec.add_to(*cmd);
  auto* error = cmd->add_option("--error", args->error,
                                "target KG error (percent): the coarsest step whose KG on every compressed primitive is at most this")
                    ->check(CLI::PositiveNumber);
  error->excludes(cmd->get_option("--step"));
  error->excludes(cmd->get_option("--bits"));
  cmd->add_flag("--sequential", args->sequential,
                "code connectivity with Draco's sequential encoding only (default: edgebreaker + vertex map where exact and smaller)");
  cmd->add_flag("--keep-static", args->keep_static, "leave primitives without morph targets uncompressed (default: KHR_draco)");
  cmd->add_flag("--dense-weights", args->dense_weights, "keep a one-hot weights animation dense (default: sparse accessor)");
  cmd->add_flag("-v,--verbose", args->verbose, "progress and per-primitive details");
  cmd->add_flag("--json", args->json, "print the summary as one JSON object");
  add_max_memory_option(*cmd, args->max_memory_mib, "the frames and the encoder's copies of them");
  cmd->callback([args, cmd] { run_guarded("encode", [&] { run_encode(*args, cmd); }); });
}

}  // namespace strata::cli
