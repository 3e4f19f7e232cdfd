// strata export: every glTF primitive with POSITION morph targets -> an OBJ frame sequence.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"

namespace strata::cli {
namespace {

struct ExportArgs {
  std::string input;
  std::string output;
  std::string format = "obj";
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory
};

void run_export(const ExportArgs& a) {
  const gltf::Document document = gltf::read_document(a.input, a.max_memory_mib << 20);
  // A file strata compressed is decoded in memory: the frames it shows.
  const std::vector<gltf::SequencePrimitive> primitives = container::read_sequences(document, a.max_memory_mib << 20);
  require(!primitives.empty(), a.input + ": no mesh primitive with POSITION morph targets to export");
  for (const gltf::SequencePrimitive& p : primitives) {
    // One primitive: straight into the output directory; several: a subfolder each.
    std::string directory = a.output;
    if (primitives.size() > 1)
      directory = (std::filesystem::path(a.output) /
                   ("mesh" + std::to_string(p.mesh) + "_primitive" + std::to_string(p.primitive)))
                      .string();
    io::Progress progress;
    if (::isatty(2))
      progress = [&p](size_t done, size_t total) {
        std::cerr << "\rmesh " << p.mesh << " primitive " << p.primitive << ": writing frame " << done << "/"
                  << total << (done == total ? "\n" : "") << std::flush;
      };
    const std::vector<std::string> files = io::write_obj_sequence(p.sequence, directory, progress, document.sources);
    if (a.json) {
      nlohmann::json j;
      j["input"] = a.input;
      j["mesh"] = p.mesh;
      j["primitive"] = p.primitive;
      j["directory"] = directory;
      j["vertices"] = p.sequence.vertex_count;
      j["triangles"] = p.sequence.triangle_count();
      j["frames"] = p.sequence.frame_count();
      j["files"] = files.size();
      std::cout << j.dump() << "\n";
    } else {
      std::cout << "mesh " << p.mesh << " primitive " << p.primitive << ": " << files.size() << " frames ("
                << p.sequence.vertex_count << " vertices, " << p.sequence.triangle_count() << " triangles) -> "
                << directory << "\n";
    }
  }
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "glTF morph-target animation -> OBJ frame sequence");
  cmd->footer(
      "Writes DIR/frame_0000.obj, frame_0001.obj, ... (positions and triangles; positions exact, so\n"
      "`strata import DIR` gives back the same floats). With several animated primitives, each goes\n"
      "into DIR/mesh<M>_primitive<P>/. Refuses a directory that holds other .obj/.off files.");
  cmd->add_option("input", args->input, "input .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output directory")->required();
  cmd->add_option("--format", args->format, "output format (obj)")->check(CLI::IsMember({"obj"}));
  cmd->add_flag("--json", args->json, "print one JSON object per primitive");
  add_max_memory_option(*cmd, args->max_memory_mib, "the frames");
  cmd->callback([args] { run_guarded("export", [&] { run_export(*args); }); });
}

}  // namespace strata::cli
