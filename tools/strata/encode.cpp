// strata encode IN -o OUT: compresses every morph-animated primitive of a glTF file into the
// STRATA_morph_compression container (Draco connectivity + the layered stream) and prints one
// summary line (or one JSON object with --json). A file without morph animation is written too
// (static meshes as --keep-static says), with a note on stderr, and exits 0.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "codec_options.h"
#include "command.h"
#include "common/error.h"
#include "common/os.h"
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
  std::string normals = "auto";  // --normals keep|regenerate|auto
  bool no_meshopt = false;
  bool verbose = false;
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory
};

nlohmann::json normals_json(const container::NormalsReport& n) {
  return {{"action", n.action}, {"authored_targets", n.authored_targets}, {"regenerated_p99_degrees", n.regenerated_p99},
          {"regenerated_max_degrees", n.regenerated_max}, {"p99_degrees", n.shown_p99}, {"max_degrees", n.shown_max},
          {"tangent_targets", n.tangent_targets}, {"float_bytes", n.float_bytes}, {"stored_bytes", n.stored_bytes},
          {"meshopt_bytes", n.meshopt_bytes}, {"meshopt_residual_bytes", n.meshopt_residual_bytes}};
}

// "normals kept (99% within 0.21 deg, max 0.39; regenerated would be 14.2 / 179), 2 TANGENT targets kept, 12 KB"
std::string normals_line(const container::NormalsReport& n) {
  std::string out = "normals " + n.action;
  if (n.action == "none") out += " (no NORMAL attribute)";
  if (n.action == "static") out += " (the input has no NORMAL targets)";
  if (n.action == "kept" || n.action == "regenerated")
    out += " (against the authored: 99% within " + fixed(n.shown_p99, 2) + " deg, max " + fixed(n.shown_max, 2) + ")";
  if (n.action == "regenerated" && !n.authored_targets) out += ", the input has no NORMAL targets";
  if (n.action == "kept" && n.regenerated_p99 > 0)
    out += "; regenerated would be " + fixed(n.regenerated_p99, 2) + " / " + fixed(n.regenerated_max, 2) + " deg";
  if (n.tangent_targets) out += ", " + std::to_string(n.tangent_targets) + " TANGENT targets kept";
  if (n.stored_bytes) out += ", " + std::to_string(n.stored_bytes) + " B of targets";
  return out;
}

// "normals kept on 1, regenerated on 2 (99% within 0.8 deg)": what happened to the normals.
std::string normals_summary(const std::vector<container::PrimitiveReport>& primitives) {
  std::map<std::string, int> count;
  double p99 = 0;
  for (const auto& p : primitives) {
    ++count[p.normals.action];
    p99 = std::max(p99, p.normals.shown_p99);
  }
  std::string out;
  for (const char* action : {"kept", "regenerated", "static", "none"}) {
    if (!count[action]) continue;
    out += std::string(out.empty() ? "normals " : ", ") + action;
    if (count[action] != int(primitives.size())) out += " on " + std::to_string(count[action]);
  }
  if (count["kept"] || count["regenerated"]) out += " (99% within " + fixed(p99, 2) + " deg of the authored)";
  return out;
}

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
  o.normals = a.normals == "keep" ? container::NormalsMode::kKeep
              : a.normals == "regenerate" ? container::NormalsMode::kRegenerate
                                          : container::NormalsMode::kAuto;
  o.meshopt = !a.no_meshopt;
  if (a.verbose || os::stderr_is_terminal()) o.progress = [](const std::string& m) { std::cerr << "strata encode: " << m << "\n"; };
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
                                 {"layer_bytes", p.layer_bytes}, {"search_steps", p.search_steps},
                                 {"normals", normals_json(p.normals)}});
    const gltf::CompactReport& c = r.compact;
    j["meshopt"] = {{"quantized_outputs", c.quantized_outputs}, {"shared_inputs", c.shared_inputs},
                    {"shared_outputs", c.shared_outputs}, {"dropped_bounds", c.dropped_bounds},
                    {"buffer_views", c.gathered_views}, {"rotation_error", c.rotation_error},
                    {"translation_error", c.translation_error}, {"scale_error", c.scale_error},
                    {"weight_error", c.weight_error}};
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
                << "\n    " << normals_line(p.normals) << "\n";
    }
    const gltf::CompactReport& c = r.compact;
    if (c.gathered_views > 0)
      std::cout << "  EXT_meshopt_compression: " << c.gathered_views << " bufferViews, " << c.quantized_outputs
                << " keyframe outputs quantized (largest change: rotation " << c.rotation_error << ", translation "
                << c.translation_error << ", scale " << c.scale_error << ", weight " << c.weight_error << "), "
                << c.shared_inputs << " sampler inputs and " << c.shared_outputs << " outputs shared, optional min/max of "
                << c.dropped_bounds << " accessors dropped\n";
    for (const auto& p : r.static_primitives)
      std::cout << "  mesh " << p.mesh << " primitive " << p.primitive << ": static, Draco POSITION " << p.position_bits
                << " bits, max error " << p.max_abs << " (bound " << p.error_bound << ")\n";
  }
  std::cout << file_list(in_files.files) << " -> " << file_list(out_files) << ": " << in_bytes << " -> " << out_bytes
            << " bytes (ratio " << fixed(ratio, 2) << ")";
  if (!r.primitives.empty())
    std::cout << ", " << fixed(bpvf, 3) << " bpvf, KG " << fixed(kg, 4) << ", max error " << max_abs;
  if (!r.primitives.empty()) std::cout << ", " << normals_summary(r.primitives);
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
  cmd->add_option("--normals", args->normals,
                  "NORMAL morph targets: keep the authored ones (int8), regenerate them from the decoded positions, "
                  "or auto: regenerate where the 99th percentile of the angle to the authored normals is within " +
                      fixed(container::kRegenerateToleranceDegrees, 1) + " degree (TANGENT targets are always kept)")
      ->check(CLI::IsMember({"keep", "regenerate", "auto"}))
      ->default_val("auto");
  cmd->add_flag("--no-meshopt", args->no_meshopt,
                "leave animations, skins and data outside Draco as they are (default: keyframes quantized as gltfpack -cc "
                "does, rotations on a 12-bit grid, translation/scale 16-bit mantissa, weights 16-bit; all of it EXT_meshopt_compression)");
  cmd->add_flag("-v,--verbose", args->verbose, "progress and per-primitive details");
  cmd->add_flag("--json", args->json, "print the summary as one JSON object");
  add_max_memory_option(*cmd, args->max_memory_mib, "the frames and the encoder's copies of them");
  cmd->callback([args, cmd] { run_guarded("encode", [&] { run_encode(*args, cmd); }); });
}

}  // namespace strata::cli
