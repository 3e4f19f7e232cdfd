// strata import: an OBJ/OFF sequence (files or a directory) -> glTF morph-target animation.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"

namespace strata::cli {
namespace {

struct ImportArgs {
  std::vector<std::string> inputs;
  std::string output;
  double fps = 30.0;
  bool json = false;
};

void run_import(const ImportArgs& a) {
  io::Progress progress;
  // Progress only for a person watching: never into a pipe or a log.
  if (::isatty(2))
    progress = [](size_t done, size_t total) {
      std::cerr << "\rreading frame " << done << "/" << total << (done == total ? "\n" : "") << std::flush;
    };
  const MeshSequence sequence = io::read_sequence(a.inputs, a.fps, progress);
  gltf::Document document = gltf::make_sequence_document(sequence);
  for (const std::string& frame : io::list_frame_files(a.inputs)) document.sources.push_back(source_file(frame));
  const uint64_t bytes = total_bytes(gltf::write_document(document, a.output));
  if (a.json) {
    nlohmann::json j;
    j["output"] = a.output;
    j["name"] = sequence.name;
    j["vertices"] = sequence.vertex_count;
    j["triangles"] = sequence.triangle_count();
    j["frames"] = sequence.frame_count();
    j["fps"] = a.fps;
    j["bytes"] = bytes;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "wrote " << a.output << ": " << sequence.vertex_count << " vertices, " << sequence.triangle_count()
              << " triangles, " << sequence.frame_count() << " frames at " << a.fps << " fps, " << bytes
              << " bytes\n";
  }
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand("import", "OBJ/OFF frame sequence -> glTF morph-target animation (.glb or .gltf)");
  cmd->footer(
      "Frames are ordered by the last number in each file name (2.obj before 10.obj); files\n"
      "without a number come last. Every frame must have the same vertices and faces; polygons\n"
      "are fan-triangulated. Frame k is shown at time k/FPS.");
  cmd->add_option("inputs", args->inputs, "frame files (.obj/.off) and/or directories holding them")->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  cmd->add_option("--fps", args->fps, "frames per second (default 30)")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args] { run_guarded("import", [&] { run_import(*args); }); });
}

}  // namespace strata::cli
