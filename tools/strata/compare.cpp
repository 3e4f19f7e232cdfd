// strata compare: error (KG, max abs, RMSE) and rate (bpvf) of TEST against REF, per primitive.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"
#include "metrics/metrics.h"

namespace strata::cli {
namespace {
namespace fs = std::filesystem;

struct CompareArgs {
  std::string ref;
  std::string test;
  bool json = false;
};

struct Loaded {
  std::vector<gltf::SequencePrimitive> primitives;
  uintmax_t bytes = 0;  // the file plus the external buffers (or all frame files) it needs
};

// A glTF file through the glTF reader (so compressed files work as they become readable), or an
// OBJ/OFF sequence (a directory, or one frame file) as mesh 0 primitive 0.
Loaded load(const std::string& path) {
  Loaded l;
  std::error_code ec;
  if (fs::is_directory(path, ec) || io::is_mesh_file_name(path)) {
    gltf::SequencePrimitive p;
    p.mesh = 0;
    p.primitive = 0;
    p.sequence = io::read_sequence({path});
    l.primitives.push_back(std::move(p));
    for (const std::string& file : io::list_frame_files({path})) l.bytes += fs::file_size(file);
    return l;
  }
  const gltf::Document document = gltf::read_document(path);
  l.primitives = container::read_sequences(document);  // plain or STRATA_morph_compression
  require(!l.primitives.empty(), path + ": no mesh primitive with POSITION morph targets");
  l.bytes = total_bytes(document.sources);  // the file and its external buffers
  return l;
}

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

void run_compare(const CompareArgs& a) {
  const Loaded ref = load(a.ref);
  const Loaded test = load(a.test);
  ErrorMetrics total;
  size_t total_vertex_frames = 0;
  for (const gltf::SequencePrimitive& r : ref.primitives) {
    const gltf::SequencePrimitive* t = nullptr;
    for (const gltf::SequencePrimitive& candidate : test.primitives)
      if (candidate.mesh == r.mesh && candidate.primitive == r.primitive) t = &candidate;
    const std::string label = "mesh " + std::to_string(r.mesh) + " primitive " + std::to_string(r.primitive);
    require(t != nullptr, a.test + ": has no animated " + label + " (present in " + a.ref + ")");
    ErrorMetrics m;
    try {
      m = compare_sequences(r.sequence, t->sequence);
    } catch (const Error& e) {
      throw Error(label + ": " + e.what());
    }
    total = combine(total, m);
    const size_t vertex_frames = size_t(r.sequence.vertex_count) * r.sequence.frame_count();
    total_vertex_frames += vertex_frames;
    const bool single = ref.primitives.size() == 1;
    if (a.json) {
      nlohmann::json j;
      j["mesh"] = r.mesh;
      j["primitive"] = r.primitive;
      j["vertices"] = r.sequence.vertex_count;
      j["triangles"] = r.sequence.triangle_count();
      j["frames"] = r.sequence.frame_count();
      j["kg"] = m.kg;
      j["max_abs"] = m.max_abs;
      j["rmse"] = m.rmse;
      if (single) j["bpvf"] = bpvf(uint64_t(test.bytes) * 8, r.sequence.vertex_count, r.sequence.frame_count());
      std::cout << j.dump() << "\n";
    } else {
      std::cout << label << ": " << r.sequence.vertex_count << " vertices, " << r.sequence.frame_count()
                << " frames: KG " << number(m.kg) << ", max abs " << number(m.max_abs) << ", RMSE "
                << number(m.rmse) << "\n";
    }
  }
  for (const gltf::SequencePrimitive& t : test.primitives) {
    bool found = false;
    for (const gltf::SequencePrimitive& r : ref.primitives) found = found || (r.mesh == t.mesh && r.primitive == t.primitive);
    require(found, a.test + ": animated mesh " + std::to_string(t.mesh) + " primitive " + std::to_string(t.primitive) +
                       " is not in " + a.ref);
  }
  const double rate = bpvf(uint64_t(test.bytes) * 8, total_vertex_frames, 1);
  if (a.json) {
    nlohmann::json j;
    j["total"] = true;
    j["primitives"] = ref.primitives.size();
    j["ref_bytes"] = ref.bytes;
    j["test_bytes"] = test.bytes;
    j["vertex_frames"] = total_vertex_frames;
    j["bpvf"] = rate;
    j["kg"] = total.kg;
    j["max_abs"] = total.max_abs;
    j["rmse"] = total.rmse;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "total: " << a.ref << " " << ref.bytes << " bytes, " << a.test << " " << test.bytes << " bytes, "
              << number(rate) << " bpvf, KG " << number(total.kg) << ", max abs " << number(total.max_abs) << ", RMSE "
              << number(total.rmse) << "\n";
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  auto* cmd = app.add_subcommand("compare", "error and rate of TEST against the original REF, per animated primitive");
  cmd->footer(
      "Primitives are matched by mesh and primitive index and must have the same vertex and frame\n"
      "counts. KG = 100 * ||A - A'|| / ||A - E(A)|| (E: per-frame centroid of REF), in percent; max abs\n"
      "is the largest coordinate error; RMSE is the RMS vertex distance. bpvf = 8 * (TEST's file size,\n"
      "with external buffers) / (V * F summed over REF's primitives). REF and TEST may also be OBJ/OFF\n"
      "sequences (a directory). --json: one object per primitive (with bpvf when there is only one),\n"
      "then one with \"total\": true.");
  cmd->add_option("ref", args->ref, "original: .glb/.gltf, or an OBJ/OFF sequence directory")->required();
  cmd->add_option("test", args->test, "file to measure (e.g. decoded or compressed)")->required();
  cmd->add_flag("--json", args->json, "print one JSON object per line");
  cmd->callback([args] { run_guarded("compare", [&] { run_compare(*args); }); });
}

}  // namespace strata::cli
