// strata decode IN -o OUT: a STRATA_morph_compression file back to standard glTF with float
// morph targets (and regenerated NORMAL targets), optionally only layers 1..l.
#include <algorithm>
#include <iostream>
#include <vector>

#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"

namespace strata::cli {
namespace {

struct DecodeArgs {
  std::string input;
  std::string output;
  uint32_t max_layer = 0;
  bool no_normals = false;
  uint64_t max_memory_mib = kDefaultMaxMemory >> 20;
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

void run_decode(const DecodeArgs& a) {
  require(a.output != a.input, "the output must not be the input");
  gltf::Document doc = gltf::read_document(a.input);
  require(container::is_compressed(doc), a.input + ": does not use " + std::string(container::kExtensionName));
  const std::vector<container::CompressedInfo> primitives = container::list_compressed(doc);
  require_max_layer_fits(a, primitives);
  container::DecodeOptions o;
  o.max_layer = a.max_layer;
  o.normals = !a.no_normals;
  o.max_memory = a.max_memory_mib << 20;
  gltf::Document out = container::decode_document(doc, o);
  gltf::write_document(out, a.output);
}

}  // namespace

void add_decode_command(CLI::App& app) {
  auto args = std::make_shared<DecodeArgs>();
  auto* cmd = app.add_subcommand("decode", "Decode a STRATA_morph_compression file into standard glTF (float morph targets)");
  cmd->add_option("input", args->input, "compressed .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  cmd->add_option("--max-layer", args->max_layer, "decode only layers 1..l: the coarser mesh sequence on its own connectivity (0: all layers)")
      ->check(CLI::Range(1, 32));
  cmd->add_flag("--no-normals", args->no_normals, "do not regenerate NORMAL morph targets");
  cmd->add_option("--max-memory", args->max_memory_mib,
                  "refuse files whose decoding needs more than this many MiB (input, frames, output targets, decoder)")
      ->check(CLI::Range(uint64_t(1), uint64_t(1) << 24))
      ->default_val(kDefaultMaxMemory >> 20);
  cmd->callback([args] { run_guarded("decode", [&] { run_decode(*args); }); });
}

}  // namespace strata::cli
