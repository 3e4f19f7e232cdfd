// The layer decomposition spec (spec/layers.md) against the library: reference_layers.py, written
// from the spec text alone, must reproduce decompose() exactly (layer of every vertex, coding order
// of every layer, rings with their start and orientation, base traversal and neighbourhoods, LOD
// triangle multisets), through the CLI on the bundled samples and real data, and in-process on
// hand-made hard cases (non-manifold, duplicated, degenerate, flipped, random soups, bad input).
// Skipped when python3 (or, for the CLI tests, the built CLI) is missing.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/gltf.h"
#include "layers/layers.h"
#include "synth/synth.h"

namespace strata::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kScript = std::string(STRATA_SOURCE_DIR) + "/tests/layers_reference/reference_layers.py";
const std::string kCli = std::string(STRATA_BINARY_DIR) + "/bin/strata";

bool have_python() { return std::system("python3 --version > /dev/null 2>&1") == 0; }

// Runs a command with stdout and stderr captured; returns its exit status and output.
int run(const std::string& command, std::string& output) {
  output.clear();
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buffer[65536];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) output.append(buffer, n);
  int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The last lines of a long log, for failure messages.
std::string tail(const std::string& s, size_t lines = 20) {
  size_t pos = s.size();
  for (size_t k = 0; k <= lines && pos > 0; ++k) pos = s.rfind('\n', pos - 1);
  return pos == std::string::npos ? s : s.substr(pos + 1);
}

std::string scratch(const std::string& name) {
  fs::path dir = fs::path(STRATA_BINARY_DIR) / "layers_reference";
  fs::create_directories(dir);
  return (dir / name).string();
}

// One case for `reference_layers.py compare`: the input and everything decompose() returned.
json make_case(const std::string& name, const std::vector<uint32_t>& indices, uint32_t vertex_count, int layer_count) {
  json c = {{"name", name}, {"vertex_count", vertex_count}, {"indices", indices}, {"layer_count", layer_count}};
  DecomposeOptions options;
  options.layer_count = layer_count;
  try {
    Layers layers = decompose(indices.data(), indices.size(), vertex_count, options);
    json neighbours = json::array();
    for (uint32_t v = 0; v < vertex_count; ++v)
      neighbours.push_back(
          std::vector<uint32_t>(layers.neighbours_begin(v), layers.neighbours_begin(v) + layers.neighbour_count(v)));
    std::vector<int> layer_of_vertex(layers.layer_of_vertex.begin(), layers.layer_of_vertex.end());
    c["expected"] = {{"layer_count", layers.layer_count},
                     {"layer_of_vertex", layer_of_vertex},
                     {"vertices", layers.vertices},
                     {"neighbours", neighbours},
                     {"lod_triangles", layers.lod_indices}};
  } catch (const Error&) {
    c["error"] = true;
  }
  return c;
}

void expect_reference_agrees(const json& cases, const std::string& file) {
  const std::string path = scratch(file);
  {
    std::ofstream out(path);
    out << cases.dump();
  }
  std::string log;
  int status = run("python3 " + kScript + " compare " + path, log);
  EXPECT_EQ(status, 0) << tail(log);
  EXPECT_NE(log.find("all " + std::to_string(cases.size()) + " decompositions match"), std::string::npos)
      << tail(log);
}

std::vector<std::string> samples() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(std::string(STRATA_SOURCE_DIR) + "/samples"))
    if (e.path().extension() == ".glb") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(LayersReference, CliMatchesOnSamples) {
  if (!have_python()) GTEST_SKIP() << "python3 not available";
  if (!fs::exists(kCli)) GTEST_SKIP() << "CLI not built";
  std::vector<std::string> files = samples();
  ASSERT_FALSE(files.empty());
  std::string command = "python3 " + kScript + " cli --strata " + kCli + " --layers auto,1,2,4,9";
  for (const std::string& f : files) command += " " + f;
  std::string log;
  EXPECT_EQ(run(command, log), 0) << tail(log);
  EXPECT_NE(log.find("all " + std::to_string(5 * files.size()) + " decompositions match"), std::string::npos)
      << tail(log);
}

TEST(LayersReference, CliMatchesOnRealData) {
  if (!have_python()) GTEST_SKIP() << "python3 not available";
  if (!fs::exists(kCli)) GTEST_SKIP() << "CLI not built";
  std::string command = "python3 " + kScript + " cli --strata " + kCli + " --layers auto";
  int present = 0;
  for (const char* name : {"chicken.glb", "cow.glb"}) {
    std::string f = std::string(STRATA_DATA_DIR) + "/" + name;
    if (fs::exists(f)) command += " " + f, present++;
  }
  if (present == 0) GTEST_SKIP() << "no real data in " STRATA_DATA_DIR;
  std::string log;
  EXPECT_EQ(run(command, log), 0) << tail(log);
  EXPECT_NE(log.find("all " + std::to_string(present) + " decompositions match"), std::string::npos) << tail(log);
}

// The CLI does not print the coding order of layers > 1; compare it (and everything else) here.
TEST(LayersReference, FullResultMatchesOnSamples) {
  if (!have_python()) GTEST_SKIP() << "python3 not available";
  json cases = json::array();
  for (const std::string& f : samples()) {
    std::vector<gltf::SequencePrimitive> prims = gltf::extract_sequences(gltf::read_document(f));
    for (size_t i = 0; i < prims.size(); ++i)
      for (int layers : {0, 3, 12}) {
        const MeshSequence& s = prims[i].sequence;
        cases.push_back(make_case(fs::path(f).filename().string() + "#" + std::to_string(i) + " L=" +
                                      std::to_string(layers),
                                  s.indices, s.vertex_count, layers));
      }
  }
  ASSERT_FALSE(cases.empty());
  expect_reference_agrees(cases, "samples.json");
}

// Meshes that exercise the clean-up, the centre test, the safety rules and the tie-breaks.
TEST(LayersReference, FullResultMatchesOnHardInputs) {
  if (!have_python()) GTEST_SKIP() << "python3 not available";
  json cases = json::array();
  auto add = [&](const std::string& name, const std::vector<uint32_t>& t, uint32_t vc, std::vector<int> counts) {
    for (int l : counts) cases.push_back(make_case(name + " L=" + std::to_string(l), t, vc, l));
  };

  MeshSequence sphere = synth::closed_surface(2, 1);
  const uint32_t V = sphere.vertex_count;
  add("sphere", sphere.indices, V, {0, 2, 7});
  add("torus", synth::torus(12, 8, 1).indices, synth::torus(12, 8, 1).vertex_count, {0, 5});
  add("components", synth::components(1, 1, true).indices, synth::components(1, 1, true).vertex_count, {0, 4});
  add("seam", synth::uv_seam_cylinder(10, 6, 1).indices, synth::uv_seam_cylinder(10, 6, 1).vertex_count, {0, 6});

  // Duplicate, flipped duplicate, fin, degenerate triangles, an isolated degenerate vertex, bow-tie.
  {
    std::vector<uint32_t> t = sphere.indices;
    const std::vector<uint32_t>& s = sphere.indices;
    t.insert(t.end(), {s[0], s[1], s[2], s[5], s[4], s[3], s[6], s[7], V, s[9], s[9], s[10], V + 1, V + 1, V + 1,
                       100, V + 2, V + 3});
    add("non-manifold sphere", t, V + 4, {0, 3, 8});
  }
  {
    std::vector<uint32_t> t = sphere.indices;
    std::swap(t[31], t[32]);
    add("flipped triangle", t, V, {0, 4});
  }
  {
    // Every triangle twice: no vertex passes the centre test.
    std::vector<uint32_t> t = sphere.indices;
    t.insert(t.end(), sphere.indices.begin(), sphere.indices.end());
    add("doubled sphere", t, V, {0, 3});
  }
  {
    // Reverse the vertex numbering: other seeds, ring starts and tie-breaks.
    std::vector<uint32_t> t = sphere.indices;
    for (uint32_t& x : t) x = V - 1 - x;
    add("reversed sphere", t, V, {0, 5});
  }
  {
    // A random vertex permutation of the cloth sheet (boundary rings start at the open end).
    MeshSequence sheet = synth::cloth_sheet(9, 1);
    std::vector<uint32_t> perm(sheet.vertex_count);
    for (uint32_t i = 0; i < sheet.vertex_count; ++i) perm[i] = i;
    std::mt19937 rng(99);
    for (uint32_t i = sheet.vertex_count - 1; i > 0; --i) std::swap(perm[i], perm[rng() % (i + 1)]);
    std::vector<uint32_t> t = sheet.indices;
    for (uint32_t& x : t) x = perm[x];
    add("permuted sheet", t, sheet.vertex_count, {0, 6});
  }
  // Small solids: tetrahedron (valence-3 holes whose triangle exists), octahedron, a single
  // triangle, two triangles, a closed fan of 7 (hub too big), an open fan of 5, an empty mesh.
  add("tetrahedron", {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2}, 4, {0, 3});
  add("octahedron", {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1, 5, 2, 1, 5, 3, 2, 5, 4, 3, 5, 1, 4}, 6, {0, 4});
  add("triangle", {0, 1, 2}, 3, {0, 2});
  add("quad", {0, 1, 2, 0, 2, 3}, 5, {0, 3});
  {
    std::vector<uint32_t> closed7, open5;
    for (uint32_t i = 0; i < 7; ++i) closed7.insert(closed7.end(), {0, 1 + i, 1 + (i + 1) % 7});
    for (uint32_t i = 0; i < 5; ++i) open5.insert(open5.end(), {0, 1 + i, 2 + i});
    add("closed fan 7", closed7, 8, {0, 3});
    add("open fan 5", open5, 7, {0, 3});
    std::vector<uint32_t> hub;
    for (uint32_t i = 0; i < 40; ++i) hub.insert(hub.end(), {0, 1 + i, 1 + (i + 1) % 40});
    add("hub 40", hub, 41, {0, 5});
  }
  add("empty", {}, 0, {0, 3});
  add("unused vertices only", {}, 5, {0, 2});
  // Holey sheets: pinched vertices, dangling triangles, boundary holes that cannot be closed.
  {
    std::mt19937 rng(7);
    MeshSequence m = synth::cloth_sheet(10, 1);
    for (int trial = 0; trial < 8; ++trial) {
      std::vector<uint32_t> t;
      for (size_t i = 0; i < m.indices.size(); i += 3)
        if (rng() % 5 != 0) t.insert(t.end(), m.indices.begin() + long(i), m.indices.begin() + long(i) + 3);
      add("holey sheet " + std::to_string(trial), t, m.vertex_count, {trial % 2 ? 0 : 2 + trial});
    }
  }
  // Random soups: anything goes.
  {
    std::mt19937 rng(12345);
    for (int trial = 0; trial < 60; ++trial) {
      uint32_t vc = 4 + rng() % 40;
      size_t n = 1 + rng() % 80;
      std::vector<uint32_t> t;
      for (size_t i = 0; i < 3 * n; ++i) t.push_back(rng() % vc);
      add("soup " + std::to_string(trial), t, vc, {trial % 4 == 0 ? 0 : 1 + trial % 7});
    }
  }
  // Input the spec refuses.
  add("index out of range", {0, 1, 3}, 3, {0});
  add("not a multiple of 3", {0, 1, 2, 0}, 3, {0});
  add("layer count too large", {0, 1, 2}, 3, {256});
  add("negative layer count", {0, 1, 2}, 3, {-1});

  expect_reference_agrees(cases, "hard.json");
}

}  // namespace
}  // namespace strata::test
