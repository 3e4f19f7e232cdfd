// strata compare on files other tools write: quantized positions with the dequantization in the
// node (KHR_mesh_quantization, integer and normalized), vertices reordered and unreferenced ones
// dropped (as gltfpack does), and a --max-layer decode; optionally gltfpack's own output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "cli_fixture.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "synth/synth.h"

namespace strata::test {
namespace {

using nlohmann::json;

// `s` with its vertices in a shuffled order and the ones no triangle uses left out.
MeshSequence reordered_without_unreferenced(const MeshSequence& s) {
  std::vector<bool> used(s.vertex_count, false);
  for (uint32_t i : s.indices) used[i] = true;
  std::vector<uint32_t> old_of_new;
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    if (used[v]) old_of_new.push_back(v);
  std::shuffle(old_of_new.begin(), old_of_new.end(), std::mt19937(7));
  std::vector<uint32_t> new_of_old(s.vertex_count, 0);
  for (uint32_t n = 0; n < old_of_new.size(); ++n) new_of_old[old_of_new[n]] = n;
  MeshSequence out = s;
  out.vertex_count = uint32_t(old_of_new.size());
  for (uint32_t& i : out.indices) i = new_of_old[i];
  out.positions.clear();
  for (size_t f = 0; f < s.frame_count(); ++f)
    for (uint32_t old : old_of_new) out.positions.insert(out.positions.end(), s.frame(f) + old * 3, s.frame(f) + old * 3 + 3);
  return out;
}

// A KHR_mesh_quantization file of `s` as gltfpack writes one: every position q = round((p - offset)
// / step), stored as (normalized) 16-bit integers, base and targets alike, with the node's
// translation and scale turning them back into `s`'s units. Returns the quantization step.
double write_quantized(const MeshSequence& s, bool normalized, const std::string& path) {
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < s.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], s.positions[i]);
    hi[i % 3] = std::max(hi[i % 3], s.positions[i]);
  }
  const double range = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double step = range / 16383;  // 14 bits, as gltfpack's default
  // The sequence in quantized units (whole numbers, exact in float, so are their deltas).
  MeshSequence q = s;
  for (size_t i = 0; i < q.positions.size(); ++i) q.positions[i] = float(std::round((s.positions[i] - lo[i % 3]) / step));
  gltf::Document doc = gltf::make_sequence_document(q);
  json& root = doc.json;
  // Every POSITION accessor (base and targets) becomes 16-bit integers holding the same values.
  const double unit = normalized ? 32767.0 : 1.0;  // a normalized SHORT reads as value / 32767
  json& primitive = root["meshes"][0]["primitives"][0];
  std::vector<int> accessors = {primitive["attributes"]["POSITION"].get<int>()};
  for (const json& t : primitive["targets"]) accessors.push_back(t["POSITION"].get<int>());
  for (int a : accessors) {
    const std::vector<float> values = gltf::read_accessor_floats(doc, a);
    std::vector<int16_t> ints(values.size());
    json min = json::array({32767, 32767, 32767}), max = json::array({-32768, -32768, -32768});
    for (size_t i = 0; i < values.size(); ++i) {
      ints[i] = int16_t(values[i]);
      min[i % 3] = std::min(min[i % 3].get<int>(), int(ints[i]));
      max[i % 3] = std::max(max[i % 3].get<int>(), int(ints[i]));
    }
    json& accessor = root["accessors"][size_t(a)];
    accessor["bufferView"] = gltf::add_buffer_view(doc, ints.data(), ints.size() * 2, 34962);
    accessor["byteOffset"] = 0;
    accessor["componentType"] = 5122;  // SHORT
    if (normalized) {
      accessor["normalized"] = true;
      for (int k = 0; k < 3; ++k) {
        min[k] = min[k].get<double>() / unit;
        max[k] = max[k].get<double>() / unit;
      }
    }
    accessor["min"] = min;
    accessor["max"] = max;
  }
  root["nodes"][0]["translation"] = {lo[0], lo[1], lo[2]};
  root["nodes"][0]["scale"] = {step * unit, step * unit, step * unit};
  root["extensionsUsed"] = {"KHR_mesh_quantization"};
  root["extensionsRequired"] = {"KHR_mesh_quantization"};
  gltf::write_document(doc, path);
  return step;
}

class Compare : public ContainerCli {
 protected:
  // compare --json REF TEST: the primitive's object.
  json compare(const std::string& ref, const std::string& test) {
    const Result r = run("compare --json " + ref + " " + test);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? json::parse(r.out.substr(0, r.out.find('\n'))) : json();
  }
};

TEST_F(Compare, QuantizedReorderedCopiesAreMeasuredInTheOriginalsSpace) {
  // Three moving spheres and one vertex no triangle uses.
  const MeshSequence original = synth::components(1, 6, true);
  gltf::write_document(gltf::make_sequence_document(original), path("ref.glb"));
  const MeshSequence copy = reordered_without_unreferenced(original);
  ASSERT_EQ(copy.vertex_count + 1, original.vertex_count);
  for (bool normalized : {false, true}) {
    const std::string test = path(normalized ? "normalized.glb" : "integer.glb");
    const double step = write_quantized(copy, normalized, test);
    const json j = compare(path("ref.glb"), test);
    ASSERT_FALSE(j.is_null());
    EXPECT_EQ(j["matched_by_trajectory"], true);
    EXPECT_EQ(j["matched_vertices"], copy.vertex_count);
    EXPECT_EQ(j["unmatched_vertices"], 1);  // the unreferenced vertex
    EXPECT_EQ(j["test_vertices"], copy.vertex_count);
    // Rounding to the grid: at most half a step per coordinate (and float rounding).
    EXPECT_LE(j["max_abs"].get<double>(), 0.5 * step * 1.01) << normalized;
    EXPECT_GT(j["max_abs"].get<double>(), 0.0);
    EXPECT_LT(j["kg"].get<double>(), 0.1);
  }
  // A plain reordered copy: exactly the original's positions.
  gltf::write_document(gltf::make_sequence_document(copy), path("reordered.glb"));
  const json exact = compare(path("ref.glb"), path("reordered.glb"));
  EXPECT_EQ(exact["kg"], 0.0);
  EXPECT_EQ(exact["max_abs"], 0.0);
  // The human-readable line says how the vertices were paired.
  const Result text = run("compare " + path("ref.glb") + " " + path("integer.glb"));
  EXPECT_NE(text.out.find("matched by trajectory: " + std::to_string(copy.vertex_count) + " of " +
                          std::to_string(original.vertex_count) + " measured, 1 not in TEST"),
            std::string::npos)
      << text.out;
}

TEST_F(Compare, AMaxLayerDecodeIsMeasuredOnTheLayersVertices) {
  const MeshSequence original = synth::closed_surface(2, 8);
  gltf::write_document(gltf::make_sequence_document(original), path("ref.glb"));
  ASSERT_EQ(run("encode " + path("ref.glb") + " -o " + path("c.glb") + " --layers 3 -q 14").code, 0);
  ASSERT_EQ(run("decode " + path("c.glb") + " -o " + path("all.glb")).code, 0);
  ASSERT_EQ(run("decode " + path("c.glb") + " -o " + path("coarse.glb") + " --max-layer 2").code, 0);
  const json all = compare(path("ref.glb"), path("all.glb"));
  EXPECT_EQ(all["matched_by_trajectory"], false);  // same vertices: paired one to one
  const json coarse = compare(path("ref.glb"), path("coarse.glb"));
  ASSERT_FALSE(coarse.is_null());
  EXPECT_EQ(coarse["matched_by_trajectory"], true);
  EXPECT_LT(coarse["test_vertices"].get<int>(), int(original.vertex_count));
  // Every kept vertex is found, and is the decoded one: no larger error than the full decode's.
  EXPECT_EQ(coarse["matched_vertices"], coarse["test_vertices"]);
  EXPECT_LE(coarse["max_abs"].get<double>(), all["max_abs"].get<double>());
}

// gltfpack's own output (quantized, reordered, EXT_meshopt_compression), when gltfpack is installed.
TEST_F(Compare, GltfpackOutputIsMeasuredInTheOriginalsSpace) {
  if (std::system("command -v gltfpack >/dev/null 2>&1") != 0) GTEST_SKIP() << "gltfpack not installed";
  std::vector<std::string> inputs = {std::string(STRATA_SOURCE_DIR) + "/samples/closed-deform.glb"};
  if (std::filesystem::exists(std::string(STRATA_DATA_DIR) + "/dance.glb")) inputs.push_back(std::string(STRATA_DATA_DIR) + "/dance.glb");
  for (const std::string& input : inputs) {
    const std::string packed = path("packed.glb");
    ASSERT_EQ(run_shell("gltfpack -i " + input + " -o " + packed + " -cc").code, 0);
    const json j = compare(input, packed);
    ASSERT_FALSE(j.is_null());
    EXPECT_EQ(j["unmatched_vertices"], 0) << input;
    EXPECT_LT(j["kg"].get<double>(), 0.1) << input;  // 14-bit positions: KG 0.03 on both
  }
}

}  // namespace
}  // namespace strata::test
