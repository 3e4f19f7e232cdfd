// strata export: every glTF primitive with POSITION morph targets -> an OBJ frame sequence, or
// the one animated primitive -> a PC2/MDD point cache.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "common/error.h"
#include "common/os.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"

namespace strata::cli {
namespace {

struct ExportArgs {
  std::string input;
  std::string output;
  std::string format = "auto";  // obj, pc2 or mdd; auto: from the output's extension
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory
};

// One primitive's frames -> a.output as a point cache (its vertices in the primitive's order).
void write_point_cache(const ExportArgs& a, const std::vector<gltf::SequencePrimitive>& primitives,
                       io::PointCacheFormat format, const std::vector<SourceFile>& sources) {
  require(primitives.size() == 1, a.input + ": " + std::to_string(primitives.size()) +
                                      " animated primitives, but a point cache holds one mesh (export to OBJ instead)");
  const MeshSequence& s = primitives[0].sequence;
  OutputFiles out(sources);
  out.write(a.output, {io::format_point_cache(s, format)});
  const uint64_t bytes = total_bytes(out.commit());
  const double span = s.frame_count() > 1 ? double(s.times.back()) - s.times.front() : 0;
  const double fps = span > 0 ? double(s.frame_count() - 1) / span : 0;
  if (a.json) {
    nlohmann::json j;
    j["input"] = a.input;
    j["output"] = a.output;
    j["mesh"] = primitives[0].mesh;
    j["primitive"] = primitives[0].primitive;
    j["vertices"] = s.vertex_count;
    j["frames"] = s.frame_count();
    j["fps"] = fps;
    j["bytes"] = bytes;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "mesh " << primitives[0].mesh << " primitive " << primitives[0].primitive << ": " << s.frame_count()
              << " frames (" << s.vertex_count << " vertices) at " << fps << " fps -> " << a.output << ", " << bytes
              << " bytes";
    // PC2 counts in scene frames and stores no rate: say which one reads it back in time.
    if (format == io::PointCacheFormat::pc2 && fps > 0) std::cout << " (import with --fps " << fps << ")";
    std::cout << "\n";
  }
}

void run_export(const ExportArgs& a) {
  const gltf::Document document = gltf::read_document(a.input, a.max_memory_mib << 20);
  // A file strata compressed is decoded in memory: the frames it shows.
  const std::vector<gltf::SequencePrimitive> primitives = container::read_sequences(document, a.max_memory_mib << 20);
  require(!primitives.empty(), a.input + ": no mesh primitive with POSITION morph targets to export");
  const std::string format = a.format != "auto"                     ? a.format
                             : io::point_cache_format(a.output) == io::PointCacheFormat::pc2 ? "pc2"
                             : io::point_cache_format(a.output) == io::PointCacheFormat::mdd ? "mdd"
                                                                                              : "obj";
  if (format != "obj") {
    write_point_cache(a, primitives, format == "pc2" ? io::PointCacheFormat::pc2 : io::PointCacheFormat::mdd,
                      document.sources);
    return;
  }
  for (const gltf::SequencePrimitive& p : primitives) {
    // One primitive: straight into the output directory; several: a subfolder each.
    std::string directory = a.output;
    if (primitives.size() > 1)
      directory = (std::filesystem::path(a.output) /
                   ("mesh" + std::to_string(p.mesh) + "_primitive" + std::to_string(p.primitive)))
                      .string();
    io::Progress progress;
    if (os::stderr_is_terminal())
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
  auto* cmd = app.add_subcommand("export", "glTF morph-target animation -> OBJ frame sequence or PC2/MDD point cache");
  cmd->footer(
      "Writes DIR/frame_0000.obj, frame_0001.obj, ... (positions and triangles; positions exact, so\n"
      "`strata import DIR` gives back the same floats). With several animated primitives, each goes\n"
      "into DIR/mesh<M>_primitive<P>/. Refuses a directory that holds other .obj/.off files.\n"
      "-o x.pc2 / x.mdd (or --format pc2|mdd) writes the one animated primitive as a point cache, positions\n"
      "exact, vertices in the primitive's order (the glTF itself can be the --mesh of an import). PC2 gets one\n"
      "sample per frame and needs evenly spaced frames; MDD stores every frame's time.");
  cmd->add_option("input", args->input, "input .glb or .gltf")->required();
  cmd->add_option("-o,--output", args->output, "output directory (OBJ) or .pc2/.mdd file")->required();
  cmd->add_option("--format", args->format, "output format: obj, pc2 or mdd; auto: from the output name (.pc2, .mdd), else obj")
      ->check(CLI::IsMember({"auto", "obj", "pc2", "mdd"}));
  cmd->add_flag("--json", args->json, "print one JSON object per primitive");
  add_max_memory_option(*cmd, args->max_memory_mib, "the frames");
  cmd->callback([args] { run_guarded("export", [&] { run_export(*args); }); });
}

}  // namespace strata::cli
