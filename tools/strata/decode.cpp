// strata decode IN -o OUT: a STRATA_morph_compression file back to standard glTF with float
// morph targets (and regenerated NORMAL targets), optionally only layers 1..l, and one summary
// line (or one JSON object with --json).
#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/stored.h"
#include "summary.h"

namespace strata::cli {
namespace {

struct DecodeArgs {
  std::string input;
  std::string output;
  uint32_t max_layer = 0;
  bool no_normals = false;
  uint64_t max_memory_mib = 0;  // --max-memory
  bool verbose = false;
  bool json = false;
  std::chrono::steady_clock::time_point started;  // when the command began: the summary's seconds
};

// --max-layer above every primitive's layer count would decode the whole file as if it had been
// asked for: refused, naming the file's layer count. A primitive with fewer layers than a
// --max-layer that fits another one decodes all of its layers.
void require_max_layer_fits(const DecodeArgs& a, const std::vector<container::CompressedInfo>& primitives) {
  if (a.max_layer == 0) return;
  uint32_t fewest = ~0u, most = 0;
  for (const auto& p : primitives) {
    fewest = std::min(fewest, p.header.layer_count);
    most = std::max(most, p.header.layer_count);
  }
  const std::string counts =
      fewest == most ? std::to_string(most) + " layers" : std::to_string(fewest) + " to " + std::to_string(most) + " layers per primitive";
  require(a.max_layer <= most, "--max-layer " + std::to_string(a.max_layer) + ": " + a.input + " has " + counts +
                                   " (use 1.." + std::to_string(most) + ")");
}

// One primitive as --max-layer decodes it.
struct DecodedPrimitive {
  const container::CompressedInfo& info;
  uint32_t layers;    // decoded: 1..layers of info.header.layer_count
  uint64_t vertices;  // those layers' vertices
};

// `out`: the decoded document, whose POSITION counts the glTF vertices of the decoded layers.
DecodedPrimitive decoded(const container::CompressedInfo& info, uint32_t max_layer, const gltf::Document& out) {
  const StreamHeader& h = info.header;
  const nlohmann::json& prim = out.json["meshes"][size_t(info.mesh)]["primitives"][size_t(info.primitive)];
  const uint64_t vertices = gltf::accessor_info(out, prim["attributes"]["POSITION"].get<int>()).count;
  return {info, max_layer == 0 ? h.layer_count : std::min(max_layer, h.layer_count), vertices};
}

// output_bytes: what this run wrote (the file and its external buffers and images).
void print_summary(const DecodeArgs& a, const std::vector<container::CompressedInfo>& primitives, const gltf::Document& out,
                   uint64_t output_bytes) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - a.started).count();
  const gltf::StoredFiles in_files = gltf::stored_files(a.input);
  const std::vector<std::string> out_files = gltf::stored_files(a.output).files;
  std::vector<DecodedPrimitive> prims;
  uint64_t vertices = 0;
  uint32_t frames = 0;
  for (const auto& info : primitives) {
    prims.push_back(decoded(info, a.max_layer, out));
    vertices += prims.back().vertices;
    frames = std::max(frames, info.header.frame_count);
  }
  if (a.json) {
    nlohmann::json j = {{"input", a.input}, {"output", a.output}, {"input_files", in_files.files},
                        {"output_files", out_files}, {"input_bytes", in_files.bytes}, {"output_bytes", output_bytes},
                        {"vertices", vertices}, {"frames", frames}, {"seconds", seconds}};
    j["max_layer"] = a.max_layer > 0 ? nlohmann::json(a.max_layer) : nlohmann::json();  // all layers: null
    j["primitives"] = nlohmann::json::array();
    for (const DecodedPrimitive& p : prims)
      j["primitives"].push_back({{"mesh", p.info.mesh}, {"primitive", p.info.primitive}, {"vertices", p.vertices},
                                 {"all_vertices", p.info.vertex_count}, {"frames", p.info.header.frame_count},
                                 {"layers", p.info.header.layer_count}, {"layers_decoded", p.layers},
                                 {"step", quantization_step(p.info.header)}, {"grid_unit", p.info.header.step},
                                 {"error_bound", p.info.header.error_bound}});
    std::cout << j.dump() << "\n";
    return;
  }
  if (a.verbose)
    for (const DecodedPrimitive& p : prims) {
      const StreamHeader& h = p.info.header;
      std::cout << "  mesh " << p.info.mesh << " primitive " << p.info.primitive << ": " << p.vertices << " of "
                << p.info.vertex_count << " vertices, " << h.frame_count << " frames, layers 1.." << p.layers << " of "
                << h.layer_count << ", step " << quantization_step(h) << ", error bound of all layers " << h.error_bound
                << " (before binary32 rounding)\n";
    }
  // "layers 1..2 of 3" when every primitive decoded alike.
  bool alike = true;
  for (const DecodedPrimitive& p : prims)
    alike = alike && p.layers == prims[0].layers && p.info.header.layer_count == prims[0].info.header.layer_count;
  const std::string layers = prims.empty() ? "no layers"
                             : alike ? "layers 1.." + std::to_string(prims[0].layers) + " of " +
                                           std::to_string(prims[0].info.header.layer_count)
                                     : "layers per primitive differ (-v)";
  std::cout << file_list(in_files.files) << " -> " << file_list(out_files) << ": " << in_files.bytes << " -> " << output_bytes
            << " bytes, " << vertices << " vertices, " << frames << " frames, " << layers << ", " << fixed(seconds, 2)
            << " s\n";
}

void run_decode(const DecodeArgs& a) {
  container::DecodeOptions o;
  o.max_layer = a.max_layer;
  o.normals = !a.no_normals;
  o.max_memory = a.max_memory_mib << 20;
  gltf::Document doc = gltf::read_document(a.input, o.max_memory);
  require_not_source(a.output, doc.sources);  // at once, not after the decode
  require(container::is_compressed(doc), a.input + ": does not use " + std::string(container::kExtensionName));
  const std::vector<container::CompressedInfo> primitives = container::list_compressed(doc);
  require_max_layer_fits(a, primitives);
  gltf::Document out = container::decode_document(std::move(doc), o);
  const std::vector<WrittenFile> written = gltf::write_document(out, a.output);
  print_summary(a, primitives, out, total_bytes(written));
}

}  // namespace

void add_decode_command(CLI::App& app) {
  auto args = std::make_shared<DecodeArgs>();
  auto* cmd = app.add_subcommand("decode", "Decode a STRATA_morph_compression file into standard glTF (float morph targets)");
  cmd->add_option("input", args->input, "compressed .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  cmd->add_option("--max-layer", args->max_layer, "decode only layers 1..l: the coarser mesh sequence on its own connectivity (0: all layers)")
      ->check(CLI::Range(1, 32));
  cmd->add_flag("--no-normals", args->no_normals, "do not regenerate NORMAL morph targets (stored NORMAL and TANGENT targets are kept)");
  add_max_memory_option(*cmd, args->max_memory_mib, "decoded frames, output targets, decoder");
  cmd->add_flag("-v,--verbose", args->verbose, "per-primitive details");
  cmd->add_flag("--json", args->json, "print the summary as one JSON object");
  cmd->callback([args] {
    args->started = std::chrono::steady_clock::now();
    run_guarded("decode", [&] { run_decode(*args); });
  });
}

}  // namespace strata::cli
