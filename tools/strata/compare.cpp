// strata compare: error (KG, max abs, RMSE) and rate (bpvf) of TEST against REF, per primitive.
#include <algorithm>
#include <array>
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
#include "gltf/nodes.h"
#include "gltf/sequence.h"
#include "io/io.h"
#include "metrics/metrics.h"
#include "metrics/vertex_match.h"

namespace strata::cli {
namespace {
namespace fs = std::filesystem;

struct CompareArgs {
  std::string ref;
  std::string test;
  bool json = false;
  uint64_t max_memory_mib = 0;  // --max-memory, for each of the two files
};

struct Loaded {
  std::vector<gltf::SequencePrimitive> primitives;
  std::vector<gltf::Matrix4> world;  // per primitive: where its mesh's node puts it (identity for OBJ/OFF)
  uintmax_t bytes = 0;  // the file plus the external buffers (or all frame files) it needs
};

// A glTF file through the glTF reader (so compressed files work as they become readable), or an
// OBJ/OFF sequence (a directory, or one frame file) as mesh 0 primitive 0.
Loaded load(const std::string& path, uint64_t max_memory) {
  Loaded l;
  std::error_code ec;
  if (fs::is_directory(path, ec) || io::is_mesh_file_name(path)) {
    gltf::SequencePrimitive p;
    p.mesh = 0;
    p.primitive = 0;
    p.sequence = io::read_sequence({path});
    l.primitives.push_back(std::move(p));
    l.world.push_back(gltf::kIdentity);
    for (const std::string& file : io::list_frame_files({path})) l.bytes += fs::file_size(file);
    return l;
  }
  const gltf::Document document = gltf::read_document(path, max_memory);
  l.primitives = container::read_sequences(document, max_memory);  // plain or STRATA_morph_compression
  require(!l.primitives.empty(), path + ": no mesh primitive with POSITION morph targets");
  for (const gltf::SequencePrimitive& p : l.primitives) l.world.push_back(gltf::mesh_world_matrix(document, size_t(p.mesh)));
  l.bytes = total_bytes(document.sources);  // the file and its external buffers
  return l;
}

// TEST's positions in REF's mesh space: TEST's node transform, then the inverse of REF's. A
// quantized file (KHR_mesh_quantization) carries its dequantization in the node, so its integer
// positions only mean something after it. Unchanged when both files place the mesh alike.
MeshSequence in_reference_space(const MeshSequence& test, const gltf::Matrix4& test_world,
                                const gltf::Matrix4& reference_world) {
  MeshSequence out = test;
  if (test_world != reference_world) {
    const gltf::Matrix4 m = gltf::multiply(gltf::inverse_affine(reference_world), test_world);
    gltf::transform_positions(m, out.positions.data(), out.positions.size() / 3);
  }
  return out;
}

// How TEST's vertices were paired with REF's.
struct Pairing {
  bool by_trajectory = false;  // false: vertex i is vertex i
  size_t matched = 0;          // REF vertices measured
};

// Metrics of TEST against REF: vertex by vertex when both have the same vertices and triangles
// (same_triangles),
// else each REF vertex against the TEST vertex with the nearest trajectory (reordered, dropped or
// welded vertices, a --max-layer decode), leaving out the REF vertices TEST does not have.
// The same triangles over the same vertex numbers, in any order and any rotation of their corners
// (a decoder may store the triangles in another order: the vertices are still vertex i for i).
bool same_triangles(const MeshSequence& a, const MeshSequence& b) {
  if (a.vertex_count != b.vertex_count || a.indices.size() != b.indices.size()) return false;
  auto canonical = [](const std::vector<uint32_t>& indices) {
    std::vector<std::array<uint32_t, 3>> triangles(indices.size() / 3);
    for (size_t t = 0; t < triangles.size(); ++t) {
      const uint32_t* c = indices.data() + t * 3;
      const int first = c[0] <= c[1] && c[0] <= c[2] ? 0 : c[1] <= c[2] ? 1 : 2;  // keep the winding
      triangles[t] = {c[first], c[(first + 1) % 3], c[(first + 2) % 3]};
    }
    std::sort(triangles.begin(), triangles.end());
    return triangles;
  };
  return a.indices == b.indices || canonical(a.indices) == canonical(b.indices);
}

ErrorMetrics compare_primitive(const MeshSequence& ref, const MeshSequence& test, Pairing& pairing) {
  if (same_triangles(ref, test)) {
    pairing = {false, ref.vertex_count};
    return compare_sequences(ref, test);
  }
  const VertexMatch match = match_vertices_by_trajectory(ref, test);
  pairing = {true, match.matched};
  std::vector<float> ref_positions, test_positions;
  matched_positions(ref, test, match, ref_positions, test_positions);
  return compare_positions(ref_positions.data(), test_positions.data(), match.matched, ref.frame_count());
}

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

void run_compare(const CompareArgs& a) {
  const Loaded ref = load(a.ref, a.max_memory_mib << 20);
  const Loaded test = load(a.test, a.max_memory_mib << 20);
  ErrorMetrics total;
  size_t total_vertex_frames = 0;
  for (size_t ri = 0; ri < ref.primitives.size(); ++ri) {
    const gltf::SequencePrimitive& r = ref.primitives[ri];
    const gltf::SequencePrimitive* t = nullptr;
    size_t ti = 0;
    for (size_t i = 0; i < test.primitives.size(); ++i)
      if (test.primitives[i].mesh == r.mesh && test.primitives[i].primitive == r.primitive) {
        t = &test.primitives[i];
        ti = i;
      }
    const std::string label = "mesh " + std::to_string(r.mesh) + " primitive " + std::to_string(r.primitive);
    require(t != nullptr, a.test + ": has no animated " + label + " (present in " + a.ref + ")");
    ErrorMetrics m;
    Pairing pairing;
    try {
      const MeshSequence placed = in_reference_space(t->sequence, test.world[ti], ref.world[ri]);
      m = compare_primitive(r.sequence, placed, pairing);
    } catch (const Error& e) {
      throw Error(label + ": " + e.what());
    }
    total = combine(total, m);
    const size_t vertex_frames = size_t(r.sequence.vertex_count) * r.sequence.frame_count();  // for the rate: all of REF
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
      j["matched_by_trajectory"] = pairing.by_trajectory;
      j["matched_vertices"] = pairing.matched;
      j["unmatched_vertices"] = r.sequence.vertex_count - pairing.matched;
      j["test_vertices"] = t->sequence.vertex_count;
      if (single) j["bpvf"] = bpvf(uint64_t(test.bytes) * 8, r.sequence.vertex_count, r.sequence.frame_count());
      std::cout << j.dump() << "\n";
    } else {
      std::cout << label << ": " << r.sequence.vertex_count << " vertices, " << r.sequence.frame_count()
                << " frames: KG " << number(m.kg) << ", max abs " << number(m.max_abs) << ", RMSE "
                << number(m.rmse);
      if (pairing.by_trajectory)
        std::cout << " (vertices matched by trajectory: " << pairing.matched << " of " << r.sequence.vertex_count
                  << " measured, " << r.sequence.vertex_count - pairing.matched << " not in TEST; TEST has "
                  << t->sequence.vertex_count << ")";
      std::cout << "\n";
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
      "Primitives are matched by mesh and primitive index and must have the same frame count. TEST is\n"
      "measured in REF's mesh space (TEST's node transform, then the inverse of REF's: quantized files,\n"
      "KHR_mesh_quantization, carry their dequantization in the node). When the vertices or triangles\n"
      "differ (another tool reordered, welded or dropped vertices; a --max-layer decode), each REF vertex\n"
      "is measured against the TEST vertex with the nearest trajectory, and REF vertices that no TEST\n"
      "vertex has are left out and counted. KG = 100 * ||A - A'|| / ||A - E(A)|| (E: per-frame centroid of REF), in percent; max abs\n"
      "is the largest coordinate error; RMSE is the RMS vertex distance. bpvf = 8 * (TEST's file size,\n"
      "with external buffers) / (V * F summed over REF's primitives). REF and TEST may also be OBJ/OFF\n"
      "sequences (a directory). --json: one object per primitive (with bpvf when there is only one;\n"
      "matched_by_trajectory, matched_vertices, unmatched_vertices = REF vertices left out,\n"
      "test_vertices), then one with \"total\": true.");
  cmd->add_option("ref", args->ref, "original: .glb/.gltf, or an OBJ/OFF sequence directory")->required();
  cmd->add_option("test", args->test, "file to measure (e.g. decoded or compressed)")->required();
  cmd->add_flag("--json", args->json, "print one JSON object per line");
  add_max_memory_option(*cmd, args->max_memory_mib, "decoded frames; for each file");
  cmd->callback([args] { run_guarded("compare", [&] { run_compare(*args); }); });
}

}  // namespace strata::cli
