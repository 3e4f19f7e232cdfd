// strata encode IN -o OUT: compresses every morph-animated primitive of a glTF file into the
// STRATA_morph_compression container (Draco connectivity + the layered stream) and prints one
// summary line (or one JSON object with --json). A file without morph animation is written too
// (static meshes as --keep-static says), with a note on stderr, and exits 0.
#include <unistd.h>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "codec_options.h"
#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/stored.h"
#include "summary.h"

namespace strata::cli {
namespace {

struct EncodeArgs {
  std::string input;
  std::string output;
  CodecFlags codec;
  bool keep_static = false;
  bool sequential = false;
  bool no_weld = false;
  bool dense_weights = false;
  bool verbose = false;
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory
};

void run_encode(const EncodeArgs& a, CLI::App* cmd) {
  auto t0 = std::chrono::steady_clock::now();
  gltf::Document doc = gltf::read_document(a.input, a.max_memory_mib << 20);
  require_not_source(a.output, doc.sources);  // at once, not after the encode
  container::ContainerOptions o;
  o.max_memory = a.max_memory_mib << 20;
  o.codec = a.codec.encode_options();
  if (cmd->count("--step") == 0) o.codec.step = 0;
  o.layers = a.codec.decompose_options();
  o.target_kg = a.codec.target_kg;
  o.compress_static = !a.keep_static;
  o.edgebreaker = !a.sequential;
  o.weld = !a.no_weld;
  o.compact_weights = !a.dense_weights;
  if (a.verbose || isatty(2)) o.progress = [](const std::string& m) { std::cerr << "strata encode: " << m << "\n"; };
  container::EncodeResult r = container::encode_document(doc, o);
  const std::vector<WrittenFile> written = gltf::write_document(r.document, a.output, container::write_options());
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // A pipeline runs encode on every asset: a file without morph animation is written all the same.
  std::vector<std::string> notes;
  if (r.primitives.empty())
    notes.push_back("no morph animation to compress (no triangle primitive with POSITION morph targets); " +
                    std::string(r.static_primitives.empty() ? "meshes written unchanged"
                                                            : "static meshes written as KHR_draco_mesh_compression"));
  for (const std::string& n : notes) std::cerr << "strata encode: " << a.input << ": " << n << "\n";

  // Input and output counted alike: the file with every external buffer and image it references
  // (named in the same order on both sides); the output's bytes are the ones this run wrote.
  const gltf::StoredFiles in_files = gltf::stored_files(a.input);
  const std::vector<std::string> out_files = gltf::stored_files(a.output).files;
  const uint64_t in_bytes = in_files.bytes, out_bytes = total_bytes(written);
  uint64_t vertex_frames = 0;
  double kg = 0, max_abs = 0, bound = 0;
  for (const auto& p : r.primitives) {
    vertex_frames += uint64_t(p.vertices) * p.frames;
    kg = std::max(kg, p.kg);
    max_abs = std::max(max_abs, p.max_abs);
    bound = std::max(bound, p.error_bound);
  }
  double static_bound = 0, static_max_abs = 0;
  for (const auto& p : r.static_primitives) {
    static_bound = std::max(static_bound, p.error_bound);
    static_max_abs = std::max(static_max_abs, p.max_abs);
  }
  const double ratio = double(in_bytes) / double(out_bytes);
  const double bpvf = vertex_frames > 0 ? double(out_bytes) * 8 / double(vertex_frames) : 0;
  if (a.json) {
    nlohmann::json j = {{"input", a.input}, {"output", a.output}, {"input_files", in_files.files},
                        {"output_files", out_files}, {"input_bytes", in_bytes}, {"output_bytes", out_bytes},
                        {"ratio", ratio}, {"kg", kg}, {"max_abs", max_abs}, {"error_bound", bound},
                        {"seconds", seconds}, {"static_primitives", r.static_primitives.size()},
                        {"static_error_bound", static_bound}, {"static_max_abs", static_max_abs},
                        {"weights_bytes_before", r.weights_bytes_before}, {"weights_bytes_after", r.weights_bytes_after},
                        {"notes", notes}};
    j["bpvf"] = vertex_frames > 0 ? nlohmann::json(bpvf) : nlohmann::json();  // no vertex frames: null
    j["primitives"] = nlohmann::json::array();
    for (const auto& p : r.primitives)
      j["primitives"].push_back({{"mesh", p.mesh}, {"primitive", p.primitive}, {"vertices", p.vertices},
                                 {"points", p.points}, {"weld_map_bytes", p.weld_map_bytes}, {"frames", p.frames}, {"layers", p.layers}, {"step", p.step},
                                 {"error_bound", p.error_bound}, {"kg", p.kg}, {"max_abs", p.max_abs},
                                 {"draco_bytes", p.draco_bytes}, {"draco_sequential_bytes", p.draco_sequential_bytes},
                                 {"draco_coding", p.edgebreaker ? "edgebreaker+vertex map" : "sequential"},
                                 {"header_bytes", p.header_bytes},
                                 {"layer_bytes", p.layer_bytes}, {"search_steps", p.search_steps}});
    j["static"] = nlohmann::json::array();
    for (const auto& p : r.static_primitives)
      j["static"].push_back({{"mesh", p.mesh}, {"primitive", p.primitive}, {"position_bits", p.position_bits},
                             {"error_bound", p.error_bound}, {"max_abs", p.max_abs}});
    std::cout << j.dump() << "\n";
    return;
  }
  if (a.verbose) {
    for (const auto& p : r.primitives) {
      uint64_t stream = p.header_bytes;
      for (uint64_t b : p.layer_bytes) stream += b;
      std::cout << "  mesh " << p.mesh << " primitive " << p.primitive << ": " << p.vertices << " vertices"
                << (p.points < p.vertices ? " (" + std::to_string(p.points) + " distinct trajectories, weld map " +
                                                std::to_string(p.weld_map_bytes) + " B)"
                                          : std::string())
                << ", " << p.frames << " frames, " << p.layers << " layers, step " << p.step << ", Draco " << p.draco_bytes << " B (" << (p.edgebreaker ? "edgebreaker" : "sequential") << "), stream "
                << stream << " B, KG " << fixed(p.kg, 4) << ", max error " << p.max_abs << " (bound " << p.error_bound
                << ")" << (p.search_steps ? ", " + std::to_string(p.search_steps) + " search runs" : std::string())
                << "\n";
    }
    for (const auto& p : r.static_primitives)
      std::cout << "  mesh " << p.mesh << " primitive " << p.primitive << ": static, Draco POSITION " << p.position_bits
                << " bits, max error " << p.max_abs << " (bound " << p.error_bound << ")\n";
  }
  std::cout << file_list(in_files.files) << " -> " << file_list(out_files) << ": " << in_bytes << " -> " << out_bytes
            << " bytes (ratio " << fixed(ratio, 2) << ")";
  if (!r.primitives.empty())
    std::cout << ", " << fixed(bpvf, 3) << " bpvf, KG " << fixed(kg, 4) << ", max error " << max_abs;
  if (!r.static_primitives.empty())
    std::cout << ", " << r.static_primitives.size() << " static primitive" << (r.static_primitives.size() == 1 ? "" : "s")
              << " as lossy Draco (max error " << static_max_abs << ", bound " << static_bound << ")";
  std::cout << ", " << fixed(seconds, 2) << " s\n";
}

}  // namespace

void add_encode_command(CLI::App& app) {
  auto args = std::make_shared<EncodeArgs>();
  auto* cmd = app.add_subcommand("encode", "Compress the morph-target animations of a glTF file (STRATA_morph_compression)");
  cmd->add_option("input", args->input, "input .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  args->codec.add_to(*cmd);
  cmd->add_flag("--no-weld", args->no_weld,
                "code every glTF vertex in the stream, also split copies with the same trajectory (default: each distinct trajectory once, with a weld map)");
  cmd->add_flag("--sequential", args->sequential,
                "code connectivity with Draco's sequential encoding only (default: edgebreaker + vertex map where exact and smaller)");
  cmd->add_flag("--keep-static", args->keep_static, "leave primitives without morph targets uncompressed (default: KHR_draco, lossy: POSITION quantized within the animated primitives' error bound or the --bits/--step rule)");
  cmd->add_flag("--dense-weights", args->dense_weights, "keep a one-hot weights animation dense (default: sparse accessor)");
  cmd->add_flag("-v,--verbose", args->verbose, "progress and per-primitive details");
  cmd->add_flag("--json", args->json, "print the summary as one JSON object");
  add_max_memory_option(*cmd, args->max_memory_mib, "the frames and the encoder's copies of them");
  cmd->callback([args, cmd] { run_guarded("encode", [&] { run_encode(*args, cmd); }); });
}

}  // namespace strata::cli
