// strata decode IN -o OUT: a STRATA_morph_compression file back to standard glTF with float
// morph targets (and regenerated NORMAL targets), optionally only layers 1..l.
#include <iostream>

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
  uint64_t max_memory_mib = 0;  // --max-memory
};

void run_decode(const DecodeArgs& a) {
  container::DecodeOptions o;
  o.max_layer = a.max_layer;
  o.normals = !a.no_normals;
  o.max_memory = a.max_memory_mib << 20;
  gltf::Document doc = gltf::read_document(a.input, o.max_memory);
  require_not_source(a.output, doc.sources);  // at once, not after the decode
  require(container::is_compressed(doc), a.input + ": does not use " + std::string(container::kExtensionName));
  gltf::Document out = container::decode_document(std::move(doc), o);
  gltf::write_document(out, a.output);
}

}  // namespace

void add_decode_command(CLI::App& app) {
  auto args = std::make_shared<DecodeArgs>();
  auto* cmd = app.add_subcommand("decode", "Decode a STRATA_morph_compression file into standard glTF (float morph targets)");
  cmd->add_option("input", args->input, "compressed .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  cmd->add_option("--max-layer", args->max_layer, "decode only layers 1..l: the coarser mesh sequence on its own connectivity")
      ->check(CLI::Range(1, 32));
  cmd->add_flag("--no-normals", args->no_normals, "do not regenerate NORMAL morph targets");
  add_max_memory_option(*cmd, args->max_memory_mib, "decoded frames, output targets, decoder");
  cmd->callback([args] { run_guarded("decode", [&] { run_decode(*args); }); });
}

}  // namespace strata::cli
