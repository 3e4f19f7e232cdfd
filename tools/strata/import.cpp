// strata import: an OBJ/OFF sequence (files or a directory), or a PC2/MDD point cache on a base
// mesh's connectivity (--mesh), -> glTF morph-target animation.
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "command.h"
#include "common/error.h"
#include "common/os.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"

namespace strata::cli {
namespace {

struct ImportArgs {
  std::vector<std::string> inputs;
  std::string output;
  std::string mesh;  // --mesh: the base mesh of a point cache
  double fps = io::kDefaultFps;
  bool fps_given = false;  // --fps on the command line (MDD files have their own times)
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory: the largest input file read
};

// A point cache on the triangles of the base mesh (.obj/.off, or the first triangle primitive of a
// .gltf/.glb). `sources` receives the files read.
MeshSequence read_cached_sequence(const ImportArgs& a, std::vector<SourceFile>& sources) {
  require(a.inputs.size() == 1, "a point cache is imported alone: give one .pc2 or .mdd file with --mesh");
  const std::string& cache_path = a.inputs[0];
  const uint64_t max_bytes = a.max_memory_mib << 20;
  io::MeshFrame base;
  if (io::is_mesh_file_name(a.mesh)) {
    SourceFile mesh_source;
    base = io::read_mesh_file(a.mesh, max_bytes, &mesh_source);
    sources.push_back(mesh_source);
  } else {
    const gltf::Document document = gltf::read_document(a.mesh, max_bytes);
    MeshSequence mesh = gltf::first_triangle_mesh(document);
    base.positions = std::move(mesh.positions);
    base.indices = std::move(mesh.indices);
    base.object_name = mesh.name;
    sources.insert(sources.end(), document.sources.begin(), document.sources.end());
  }
  SourceFile cache_source;
  io::PointCache cache = io::read_point_cache(cache_path, a.fps_given ? std::optional<double>(a.fps) : std::nullopt,
                                              &cache_source, max_bytes);
  sources.push_back(cache_source);
  return io::apply_point_cache(std::move(cache), base, cache_path, a.mesh);
}

void run_import(const ImportArgs& a) {
  io::Progress progress;
  // Progress only for a person watching: never into a pipe or a log.
  if (os::stderr_is_terminal())
    progress = [](size_t done, size_t total) {
      std::cerr << "\rreading frame " << done << "/" << total << (done == total ? "\n" : "") << std::flush;
    };
  std::vector<SourceFile> sources;
  MeshSequence sequence;
  if (!a.mesh.empty()) {
    sequence = read_cached_sequence(a, sources);
  } else {
    for (const std::string& input : a.inputs)
      require(!io::point_cache_format(input), input + ": a point cache holds no triangles: give the mesh with --mesh");
    sequence = io::read_sequence(a.inputs, a.fps, progress, a.max_memory_mib << 20);
    for (const std::string& frame : io::list_frame_files(a.inputs)) sources.push_back(source_file(frame));
  }
  gltf::Document document = gltf::make_sequence_document(sequence);
  document.sources = sources;
  const uint64_t bytes = total_bytes(gltf::write_document(document, a.output));
  // The rate the frames play at (an MDD file's own times may say other than --fps).
  const double span = sequence.frame_count() > 1 ? double(sequence.times.back()) - sequence.times.front() : 0;
  const double fps = span > 0 ? double(sequence.frame_count() - 1) / span : a.fps;
  if (a.json) {
    nlohmann::json j;
    j["output"] = a.output;
    j["name"] = sequence.name;
    j["vertices"] = sequence.vertex_count;
    j["triangles"] = sequence.triangle_count();
    j["frames"] = sequence.frame_count();
    j["fps"] = fps;
    j["bytes"] = bytes;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "wrote " << a.output << ": " << sequence.vertex_count << " vertices, " << sequence.triangle_count()
              << " triangles, " << sequence.frame_count() << " frames at " << fps << " fps, " << bytes
              << " bytes\n";
  }
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand(
      "import", "OBJ/OFF frame sequence, or PC2/MDD point cache with --mesh -> glTF morph-target animation (.glb or .gltf)");
  cmd->footer(
      "Frames are ordered by the last number in each file name (2.obj before 10.obj); files\n"
      "without a number come last. Every frame must have the same vertices and faces; polygons\n"
      "are fan-triangulated. Frame k is shown at time k/FPS.\n"
      "Point caches: `strata import cache.pc2 --mesh base.obj -o anim.glb` (or cache.mdd; the base may\n"
      "be .obj/.off or the first triangle primitive of a .gltf/.glb) moves the base's vertices, in their\n"
      "order, by the cache. PC2 sample k is at k * sampleRate / FPS; MDD keeps its own frame times\n"
      "unless --fps is given.");
  cmd->add_option("inputs", args->inputs, "frame files (.obj/.off) and/or directories holding them, or one .pc2/.mdd")
      ->required();
  cmd->add_option("-o,--output", args->output, "output .glb or .gltf")->required();
  cmd->add_option("--mesh", args->mesh, "base mesh of a point cache: .obj, .off, .gltf or .glb")->default_str("none");
  CLI::Option* fps = cmd->add_option("--fps", args->fps, "frames per second (MDD: the file's times unless given)")
                         ->check(CLI::PositiveNumber);
  add_max_memory_option(*cmd, args->max_memory_mib, "each input file");
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args, fps] {
    args->fps_given = fps->count() > 0;
    run_guarded("import", [&] { run_import(*args); });
  });
}

}  // namespace strata::cli
