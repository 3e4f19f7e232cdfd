// strata info FILE [--json]: what a glTF file holds (meshes, primitives, vertices, triangles,
// frames, duration) and where its bytes go in the file (JSON, each buffer; per primitive its
// indices, base, targets and other attributes, or for a Draco-coded primitive the Draco bytes, and
// for STRATA_morph_compression the stream). With --json: one object per line, first the file,
// then one per primitive.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/gltf.h"
#include "gltf/json_util.h"
#include "gltf/stored.h"

namespace strata::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct InfoArgs {
  std::string file;
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory
};

// Bytes of the bufferViews behind a set of accessors, each view counted once.
uint64_t view_bytes(const gltf::Document& doc, const std::set<int>& accessors) {
  std::set<int> views;
  for (int a : accessors) {
    gltf::AccessorInfo info = gltf::accessor_info(doc, a);
    if (info.buffer_view >= 0) views.insert(info.buffer_view);
    const json& acc = doc.json["accessors"][size_t(a)];
    if (acc.contains("sparse")) {
      const json& sp = acc["sparse"];
      views.insert(sp["indices"]["bufferView"].get<int>());
      views.insert(sp["values"]["bufferView"].get<int>());
    }
  }
  uint64_t total = 0;
  for (int v : views) total += doc.json["bufferViews"][size_t(v)]["byteLength"].get<uint64_t>();
  return total;
}

// The JSON's size as stored: the GLB JSON chunk, or the whole .gltf file.
uint64_t json_bytes(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return 0;
  unsigned char h[20] = {};
  size_t n = std::fread(h, 1, sizeof h, f);
  std::fclose(f);
  if (n == 20 && h[0] == 'g' && h[1] == 'l' && h[2] == 'T' && h[3] == 'F')
    return uint64_t(h[12]) | uint64_t(h[13]) << 8 | uint64_t(h[14]) << 16 | uint64_t(h[15]) << 24;
  return fs::file_size(path);
}

std::string human_bytes(uint64_t b) {
  std::ostringstream s;
  if (b < 10000)
    s << b << " B";
  else if (b < 10000000)
    s << (b + 512) / 1024 << " KiB";
  else
    s << (b + 524288) / 1048576 << " MiB";
  return s.str();
}

void run(const InfoArgs& args) {
  gltf::Document doc = gltf::read_document(args.file, args.max_memory_mib << 20);
  // Compressed files: the sequences as decoded, plus the extension's own numbers.
  std::vector<gltf::SequencePrimitive> sequences = container::read_sequences(doc, args.max_memory_mib << 20);
  std::map<std::pair<int, int>, container::CompressedInfo> compressed;
  for (auto& c : container::list_compressed(doc)) compressed[{c.mesh, c.primitive}] = c;
  std::map<std::pair<size_t, size_t>, gltf::Document::DracoPrimitive> draco;
  for (const auto& d : doc.draco_primitives) draco[{d.mesh, d.primitive}] = d;
  std::map<std::pair<int, int>, const gltf::SequencePrimitive*> by_primitive;
  for (const auto& sp : sequences) by_primitive[{sp.mesh, sp.primitive}] = &sp;

  json file = {{"file", args.file}, {"bytes", fs::file_size(args.file)}, {"json_bytes", json_bytes(args.file)}};
  json buffers = json::array();
  // The JSON as stored: the document read has more, since the reader gives decoded Draco data
  // bufferViews of its own.
  const json stored = gltf::read_stored_json(args.file);
  const json buffer_list = stored.is_object() && stored.contains("buffers") && stored["buffers"].is_array()
                               ? stored["buffers"]
                               : doc.json.value("buffers", json::array());
  for (size_t i = 0; i < buffer_list.size(); ++i) {
    const json& b = buffer_list[i];
    json entry = {{"index", i}, {"bytes", b.value("byteLength", uint64_t(0))}};
    // EXT_meshopt_compression's fallback buffer declares the decoded size and holds nothing.
    const json* ext = gltf::detail::member(b, "extensions");
    const json* meshopt = ext ? gltf::detail::member(*ext, "EXT_meshopt_compression") : nullptr;
    if (meshopt && meshopt->is_object() && meshopt->value("fallback", false)) entry["fallback"] = true;
    if (b.contains("uri") && b["uri"].is_string()) {
      std::string uri = b["uri"].get<std::string>();
      entry["uri"] = uri.compare(0, 5, "data:") == 0 ? std::string("data:...") : uri;
    }
    buffers.push_back(entry);
  }
  file["buffers"] = buffers;
  file["decoded_extensions"] = doc.decoded_extensions;
  size_t meshes = doc.json.contains("meshes") ? doc.json["meshes"].size() : 0;
  file["meshes"] = meshes;
  file["sequences"] = sequences.size();

  std::vector<json> primitives;
  const size_t accessors = gltf::detail::array_size(doc.json, "accessors", doc.name);
  for (size_t m = 0; m < meshes; ++m) {
    const json& mesh = doc.json["meshes"][m];
    const json* prims = gltf::detail::member(mesh, "primitives");
    for (size_t p = 0; prims && prims->is_array() && p < prims->size(); ++p) {
      const json& prim = (*prims)[p];
      const std::string where = args.file + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
      json out = {{"mesh", m}, {"primitive", p}, {"name", mesh.value("name", std::string())}};
      out["mode"] = gltf::detail::get_uint(prim, "mode", 4, where);
      std::set<int> index_acc, base_acc, target_acc, other_acc;
      auto add = [&](std::set<int>& set, const json& value, const std::string& what) {
        set.insert(int(gltf::detail::index_value(value, accessors, where + what)));
      };
      if (const json* indices = gltf::detail::member(prim, "indices")) add(index_acc, *indices, ".indices");
      if (const json* attributes = gltf::detail::member(prim, "attributes"))
        for (const auto& [key, value] : attributes->items())
          add(key == "POSITION" ? base_acc : other_acc, value, ".attributes." + key);
      if (const json* targets = gltf::detail::member(prim, "targets"))
        for (const json& t : *targets)
          for (const auto& [key, value] : t.items()) add(target_acc, value, ".targets." + key);
      auto it = by_primitive.find({int(m), int(p)});
      if (it != by_primitive.end()) {
        const MeshSequence& s = it->second->sequence;
        out["vertices"] = s.vertex_count;
        out["triangles"] = s.triangle_count();
        out["frames"] = s.frame_count();
        out["duration"] = s.times.back() - s.times.front();
        out["times_from_animation"] = it->second->times_from_animation;
      } else {
        size_t v = base_acc.empty() ? 0 : gltf::accessor_info(doc, *base_acc.begin()).count;
        size_t i = index_acc.empty() ? v : gltf::accessor_info(doc, *index_acc.begin()).count;
        out["vertices"] = v;
        out["triangles"] = out["mode"] == 4 ? i / 3 : 0;
        out["frames"] = 1;
        out["duration"] = 0.0;
      }
      if (auto c = compressed.find({int(m), int(p)}); c != compressed.end()) {
        const StreamHeader& h = c->second.header;
        out["compression"] = {{"extension", container::kExtensionName},
                              {"layers", h.layer_count},
                              {"frames", h.frame_count},
                              {"step", quantization_step(h)},
                              {"grid_unit", h.step},
                              {"error_bound", h.error_bound},
                              {"frame_order", h.group_size == 1 ? "lopc" : h.group_size == 2 ? "lbpc" : "hier"},
                              {"group_size", h.group_size},
                              {"keyframe_interval", h.keyframe_interval},
                              {"layer_vertices", h.layer_vertex_counts},
                              {"points", h.vertex_count},
                              {"weld_map_bytes", c->second.weld_map_bytes},
                              {"header_bytes", c->second.header_bytes},
                              {"layer_bytes", c->second.layer_bytes}};
      }
      // Bytes in the file: the reader gave Draco's indices and attributes new bufferViews, which are
      // not in the file, so a Draco primitive reports its Draco bufferView instead.
      auto d = draco.find({m, p});
      if (d != draco.end()) {
        // (Its base attributes are in the Draco bytes.)
        out["bytes"] = {{"draco", d->second.bytes},
                        {"draco_coding", d->second.vertex_map ? "edgebreaker+vertex map" : "sequential"},
                        {"targets", view_bytes(doc, target_acc)}};
      } else {
        out["bytes"] = {{"indices", view_bytes(doc, index_acc)},
                        {"base", view_bytes(doc, base_acc)},
                        {"targets", view_bytes(doc, target_acc)},
                        {"other_attributes", view_bytes(doc, other_acc)}};
      }
      if (out.contains("compression")) {
        uint64_t stream = out["compression"]["header_bytes"].get<uint64_t>();
        for (const json& b : out["compression"]["layer_bytes"]) stream += b.get<uint64_t>();
        out["bytes"]["stream"] = stream;
        out["bytes"]["weld_map"] = out["compression"]["weld_map_bytes"];
      }
      primitives.push_back(out);
    }
  }

  if (args.json) {
    std::cout << file.dump() << "\n";
    for (const json& p : primitives) std::cout << p.dump() << "\n";
    return;
  }
  std::cout << args.file << ": " << human_bytes(file["bytes"]) << " (JSON " << human_bytes(file["json_bytes"])
            << "), " << meshes << " mesh" << (meshes == 1 ? "" : "es") << ", " << sequences.size() << " sequence"
            << (sequences.size() == 1 ? "" : "s") << "\n";
  for (const json& b : buffers)
    std::cout << "  buffer " << b["index"] << ": "
              << (b.contains("fallback") ? "EXT_meshopt_compression fallback (no data in the file; " +
                                               human_bytes(b["bytes"]) + " decoded)"
                                         : human_bytes(b["bytes"]))
              << (b.contains("uri") ? " (" + b["uri"].get<std::string>() + ")" : std::string()) << "\n";
  if (!doc.decoded_extensions.empty()) {
    std::cout << "  compressed with:";
    for (const auto& e : doc.decoded_extensions) std::cout << " " << e;
    std::cout << "\n";
  }
  for (const json& p : primitives) {
    std::cout << "  mesh " << p["mesh"] << " primitive " << p["primitive"];
    if (!p["name"].get<std::string>().empty()) std::cout << " \"" << p["name"].get<std::string>() << "\"";
    std::cout << ": " << p["vertices"] << " vertices, " << p["triangles"] << " triangles, " << p["frames"]
              << " frame" << (p["frames"] == 1 ? "" : "s");
    if (p["frames"] != 1) std::cout << ", " << p["duration"].get<double>() << " s";
    if (p["mode"] != 4) std::cout << " (mode " << p["mode"] << ", not coded)";
    const json& b = p["bytes"];
    std::cout << "\n    bytes:";
    if (b.contains("draco"))
      std::cout << " Draco " << human_bytes(b["draco"]) << " (" << b["draco_coding"].get<std::string>() << ": indices and attributes),";
    if (b.contains("stream")) std::cout << " stream " << human_bytes(b["stream"]) << ",";
    if (b.contains("indices")) std::cout << " indices " << human_bytes(b["indices"]) << ",";
    if (b.contains("base")) std::cout << " base " << human_bytes(b["base"]) << ",";
    std::cout << " targets " << human_bytes(b["targets"]);
    if (b.contains("other_attributes")) std::cout << ", other attributes " << human_bytes(b["other_attributes"]);
    std::cout << "\n";
    if (p.contains("compression")) {
      const json& c = p["compression"];
      uint64_t stream = p["bytes"]["stream"].get<uint64_t>();
      std::cout << "    " << container::kExtensionName << ": " << c["layers"] << " layers, " << c["frames"]
                << " frames, step " << c["step"].get<double>() << " (error bound " << c["error_bound"].get<double>()
                << " before binary32 rounding, grid unit " << c["grid_unit"].get<double>() << "), frame order " << c["frame_order"].get<std::string>()
                << " (group " << c["group_size"] << ", "
                << (c["keyframe_interval"] == 0 ? std::string("one segment: no key frames")
                                                 : "key frames every " + c["keyframe_interval"].dump() + " frames")
                << ")"
                << ", stream " << human_bytes(stream) << " (header " << c["header_bytes"] << " B; per layer";
      for (size_t l = 0; l < c["layer_bytes"].size(); ++l)
        std::cout << (l ? ", " : " ") << human_bytes(c["layer_bytes"][l]) << " (" << c["layer_vertices"][l] << " v)";
      std::cout << ")";
      if (c["weld_map_bytes"].get<uint64_t>() > 0)
        std::cout << ", " << c["points"] << " distinct trajectories (weld map " << c["weld_map_bytes"] << " B)";
      std::cout << "\n";
    }
  }
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  auto* cmd = app.add_subcommand("info", "Show meshes, primitives, vertices, triangles, frames, duration and bytes per part");
  cmd->add_option("file", args->file, "glTF file (.glb or .gltf)")->required();
  cmd->add_flag("--json", args->json, "one JSON object per line: the file, then each primitive");
  add_max_memory_option(*cmd, args->max_memory_mib, "decoded frames");
  cmd->callback([args] { run_guarded("info", [args] { run(*args); }); });
}

}  // namespace strata::cli
