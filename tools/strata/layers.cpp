// strata layers IN.glb [--layers N|auto] [--json]: the layer decomposition of every animated
// primitive: vertices per layer, per LOD, and the growth factor between LODs. With --json, one
// object per line per primitive, also with "layer_of_vertex" (1..L in vertex order),
// "lod_triangles" (LOD 1..L, flat original indices) and "neighbours" (prediction neighbourhood of
// every vertex).
// strata layers IN.glb --lod l -o OUT.glb [--primitive k]: the sequence of one primitive reduced to
// layers 1..l (vertices compacted in their original order, LOD-l triangles) as a standard morph
// animation.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/gltf.h"
#include "layers/layers.h"

namespace strata::cli {
namespace {

using nlohmann::json;

struct LayersArgs {
  std::string file;
  std::string layers = "auto";
  bool json = false;
  int lod = 0;
  int primitive = 0;
  std::string output;
};

int parse_layer_count(const std::string& s) {
  if (s == "auto") return 0;
  size_t used = 0;
  int n = -1;
  try {
    n = std::stoi(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  require(used == s.size() && n >= 1 && n <= 255, "--layers must be 'auto' or a number from 1 to 255, not '" + s + "'");
  return n;
}

Layers decompose_sequence(const MeshSequence& s, int layer_count) {
  DecomposeOptions options;
  options.layer_count = layer_count;
  return decompose(s.indices.data(), s.indices.size(), s.vertex_count, options);
}

// The sequence restricted to V_1..V_l: kept vertices in ascending original order, LOD-l triangles.
MeshSequence restrict_to_lod(const MeshSequence& s, const Layers& layers, int lod) {
  MeshSequence out;
  out.name = s.name;
  out.times = s.times;
  std::vector<uint32_t> remap(s.vertex_count, ~0u);
  std::vector<uint32_t> kept;
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    if (layers.layer_of_vertex[v] <= lod) remap[v] = uint32_t(kept.size()), kept.push_back(v);
  out.vertex_count = uint32_t(kept.size());
  for (uint32_t v : layers.lod_indices[size_t(lod) - 1]) out.indices.push_back(remap[v]);
  size_t frames = s.frame_count();
  out.positions.resize(frames * kept.size() * 3);
  for (size_t f = 0; f < frames; ++f)
    for (size_t i = 0; i < kept.size(); ++i)
      for (int a = 0; a < 3; ++a) out.positions[(f * kept.size() + i) * 3 + a] = s.frame(f)[size_t(kept[i]) * 3 + a];
  return out;
}

void report_text(const gltf::SequencePrimitive& p, size_t index, const Layers& layers) {
  const MeshSequence& s = p.sequence;
  std::cout << "primitive " << index << " (mesh " << p.mesh << ", primitive " << p.primitive;
  if (!s.name.empty()) std::cout << ", \"" << s.name << "\"";
  std::cout << "): " << s.vertex_count << " vertices, " << s.triangle_count() << " triangles, " << layers.layer_count
            << " layers\n";
  std::cout << "  layer  vertices  LOD vertices  LOD triangles  growth\n";
  size_t total = 0, previous = 0;
  double sum = 0, lowest = 0;
  for (int l = 1; l <= layers.layer_count; ++l) {
    total += layers.vertices[size_t(l) - 1].size();
    std::ostringstream growth;
    if (l > 1 && previous > 0) {
      double g = double(total) / double(previous);
      growth << std::fixed << std::setprecision(3) << g;
      sum += g;
      lowest = l == 2 ? g : std::min(lowest, g);
    } else {
      growth << "-";
    }
    std::cout << "  " << std::left << std::setw(7) << l << std::setw(10) << layers.vertices[size_t(l) - 1].size()
              << std::setw(14) << total << std::setw(15) << layers.lod_indices[size_t(l) - 1].size() / 3 << growth.str()
              << std::right << "\n";
    previous = total;
  }
  if (layers.layer_count > 1)
    std::cout << "  average growth " << std::fixed << std::setprecision(3) << sum / (layers.layer_count - 1)
              << ", lowest " << lowest << std::defaultfloat << "\n";
}

void report_json(const gltf::SequencePrimitive& p, size_t index, const Layers& layers) {
  const MeshSequence& s = p.sequence;
  json layer_vertices = json::array(), lod_vertices = json::array(), growth = json::array();
  json lod_triangles = json::array(), neighbours = json::array();
  size_t total = 0, previous = 0;
  for (int l = 1; l <= layers.layer_count; ++l) {
    total += layers.vertices[size_t(l) - 1].size();
    layer_vertices.push_back(layers.vertices[size_t(l) - 1].size());
    lod_vertices.push_back(total);
    if (l > 1) growth.push_back(previous ? double(total) / double(previous) : 0.0);
    lod_triangles.push_back(layers.lod_indices[size_t(l) - 1]);
    previous = total;
  }
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    neighbours.push_back(std::vector<uint32_t>(layers.neighbours_begin(v), layers.neighbours_begin(v) + layers.neighbour_count(v)));
  json out = {{"sequence", index},
              {"mesh", p.mesh},
              {"primitive", p.primitive},
              {"name", s.name},
              {"vertex_count", s.vertex_count},
              {"triangle_count", s.triangle_count()},
              {"layer_count", layers.layer_count},
              {"layer_vertices", layer_vertices},
              {"lod_vertices", lod_vertices},
              {"growth", growth},
              {"layer_of_vertex", layers.layer_of_vertex},
              {"base_order", layers.vertices[0]},
              {"lod_triangles", lod_triangles},
              {"neighbours", neighbours}};
  std::cout << out.dump() << "\n";
}

void run(const LayersArgs& args) {
  const int layer_count = parse_layer_count(args.layers);
  gltf::Document doc = gltf::read_document(args.file);
  // A file strata compressed is decoded in memory: the decomposition of what it shows.
  std::vector<gltf::SequencePrimitive> sequences = container::read_sequences(doc);
  require(!sequences.empty(), args.file + ": no triangle primitive with POSITION morph targets");

  if (args.lod > 0 || !args.output.empty()) {
    require(args.lod > 0 && !args.output.empty(), "--lod and -o go together");
    require(args.primitive >= 0 && size_t(args.primitive) < sequences.size(),
            "--primitive " + std::to_string(args.primitive) + " is out of range (" + std::to_string(sequences.size()) +
                " sequences)");
    const MeshSequence& s = sequences[size_t(args.primitive)].sequence;
    Layers layers = decompose_sequence(s, layer_count);
    require(args.lod <= layers.layer_count, "--lod " + std::to_string(args.lod) + " exceeds the layer count " +
                                                std::to_string(layers.layer_count));
    MeshSequence reduced = restrict_to_lod(s, layers, args.lod);
    gltf::Document out = gltf::make_sequence_document(reduced);
    out.sources = doc.sources;  // never written over
    gltf::write_document(out, args.output);
    std::cout << args.output << ": LOD " << args.lod << " of " << layers.layer_count << ", " << reduced.vertex_count
              << " vertices, " << reduced.triangle_count() << " triangles, " << reduced.frame_count() << " frames\n";
    return;
  }
  for (size_t i = 0; i < sequences.size(); ++i) {
    Layers layers = decompose_sequence(sequences[i].sequence, layer_count);
    if (args.json) report_json(sequences[i], i, layers);
    else report_text(sequences[i], i, layers);
  }
}

}  // namespace

void add_layers_command(CLI::App& app) {
  auto args = std::make_shared<LayersArgs>();
  auto* cmd = app.add_subcommand("layers", "Show the layer decomposition of every animated primitive, or write one LOD");
  cmd->add_option("file", args->file, "glTF file (.glb or .gltf)")->required();
  cmd->add_option("--layers", args->layers, "number of layers (1..255) or 'auto'");
  cmd->add_flag("--json", args->json, "one JSON object per line per primitive, with layer_of_vertex and lod_triangles");
  cmd->add_option("--lod", args->lod, "write the sequence reduced to layers 1..LOD (needs -o; 0: none)");
  cmd->add_option("-o,--output", args->output, "output .glb/.gltf for --lod");
  cmd->add_option("--primitive", args->primitive, "which animated primitive --lod writes (0-based)");
  cmd->callback([args] { run_guarded("layers", [args] { run(*args); }); });
}

}  // namespace strata::cli
