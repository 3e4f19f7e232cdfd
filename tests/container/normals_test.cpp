// Authored NORMAL and TANGENT morph targets through encode and decode (issue 15, "Attributes are
// never changed silently"): kept by default where regenerating would change the shading, within
// 2 degrees (99th percentile) after decode, TANGENT targets kept, --normals keep|regenerate|auto,
// and the Khronos samples that have such targets (skipped when ../shared/data is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "authored_normals.h"
#include "cli_fixture.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/gltf.h"
#include "synth/synth.h"

namespace strata {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json& primitive0(gltf::Document& doc) { return doc.json["meshes"][0]["primitives"][0]; }

// The normals a viewer shows for frame k of a primitive (base NORMAL + NORMAL target k-1),
// normalised; frame 0 is the base.
std::vector<float> shown_normals(const gltf::Document& doc, const json& prim, size_t frame) {
  std::vector<float> n = gltf::read_accessor_floats(doc, prim["attributes"]["NORMAL"].get<int>());
  if (frame > 0 && prim["targets"][frame - 1].contains("NORMAL")) {
    std::vector<float> d = gltf::read_accessor_floats(doc, prim["targets"][frame - 1]["NORMAL"].get<int>());
    for (size_t i = 0; i < n.size(); ++i) n[i] += d[i];
  }
  for (size_t i = 0; i < n.size(); i += 3) {
    double len = std::sqrt(double(n[i]) * n[i] + double(n[i + 1]) * n[i + 1] + double(n[i + 2]) * n[i + 2]);
    if (len > 0)
      for (size_t k = 0; k < 3; ++k) n[i + k] = float(n[i + k] / len);
  }
  return n;
}

struct Angles {
  double p99 = 0, max = 0;
};

// Angles (degrees) between the normals two documents show, over every vertex of frames 1..F-1
// of one primitive (the same vertex order on both sides; frame 0 is the base NORMAL either way).
Angles normal_angles(const gltf::Document& a, const json& pa, const gltf::Document& b, const json& pb) {
  std::vector<double> angles;
  for (size_t f = 1; f <= pa["targets"].size(); ++f) {
    std::vector<float> x = shown_normals(a, pa, f), y = shown_normals(b, pb, f);
    EXPECT_EQ(x.size(), y.size());
    for (size_t i = 0; i + 2 < std::min(x.size(), y.size()); i += 3) {
      double dot = double(x[i]) * y[i] + double(x[i + 1]) * y[i + 1] + double(x[i + 2]) * y[i + 2];
      angles.push_back(std::acos(std::clamp(dot, -1.0, 1.0)) * 180 / 3.14159265358979);
    }
  }
  Angles r;
  if (angles.empty()) return r;
  std::sort(angles.begin(), angles.end());
  r.p99 = angles[std::min(angles.size() - 1, size_t(0.99 * double(angles.size())))];
  r.max = angles.back();
  return r;
}

// The compressed file as a reader sees it (Draco decoded): written and read back, in a folder of
// the test's own (ctest runs tests in parallel).
gltf::Document written_and_read(const gltf::Document& doc, const std::string& name) {
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/normals/" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(dir);
  gltf::write_document(doc, dir + "/" + name + ".glb", container::write_options());
  return gltf::read_document(dir + "/" + name + ".glb");
}

gltf::Document round_trip(const gltf::Document& input, container::NormalsMode mode, container::EncodeResult* encoded,
                          const container::DecodeOptions& d = {}) {
  container::ContainerOptions o;
  o.normals = mode;
  *encoded = container::encode_document(input, o);
  return container::decode_document(written_and_read(encoded->document, "round-trip"), d);
}

TEST(Normals, AuthoredNormalAndTangentTargetsSurviveEncodeAndDecode) {
  const gltf::Document input = test::authored_normals_animation();
  container::EncodeResult encoded;
  gltf::Document decoded = round_trip(input, container::NormalsMode::kAuto, &encoded);
  const json& in = input.json["meshes"][0]["primitives"][0];
  const json& out = primitive0(decoded);
  const Angles angles = normal_angles(input, in, decoded, out);
  EXPECT_LE(angles.p99, 2.0);
  EXPECT_LE(angles.max, 1.0) << "int8 deltas move a normal by at most ~0.4 degrees";
  ASSERT_EQ(out["targets"].size(), in["targets"].size());
  for (size_t t = 0; t < in["targets"].size(); ++t) {
    ASSERT_TRUE(out["targets"][t].contains("TANGENT")) << "targets[" << t << "]";
    std::vector<float> a = gltf::read_accessor_floats(input, in["targets"][t]["TANGENT"].get<int>());
    std::vector<float> b = gltf::read_accessor_floats(decoded, out["targets"][t]["TANGENT"].get<int>());
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 0.5 / 127 + 1e-6) << "targets[" << t << "] value " << i;
  }
  const container::NormalsReport& r = encoded.primitives.at(0).normals;
  EXPECT_EQ(r.action, "kept");
  EXPECT_GT(r.regenerated_p99, container::kRegenerateToleranceDegrees);
  EXPECT_LE(r.shown_max, 1.0);
  EXPECT_EQ(r.tangent_targets, int(in["targets"].size()));
  EXPECT_EQ(r.stored_bytes * 3, r.float_bytes) << "int8 VEC3 (4 bytes per vertex) instead of float (12)";
}

TEST(Normals, RegenerateModeRegeneratesNormalsAndKeepsTangents) {
  const gltf::Document input = test::authored_normals_animation();
  container::EncodeResult encoded;
  gltf::Document decoded = round_trip(input, container::NormalsMode::kRegenerate, &encoded);
  const container::NormalsReport& r = encoded.primitives.at(0).normals;
  EXPECT_EQ(r.action, "regenerated");
  EXPECT_EQ(r.shown_p99, r.regenerated_p99);
  const json& prim = encoded.document.json["meshes"][0]["primitives"][0];
  EXPECT_FALSE(prim["extensions"][container::kExtensionName].contains("normals"));
  for (const json& t : prim["targets"]) {
    EXPECT_FALSE(t.contains("NORMAL"));
    EXPECT_TRUE(t.contains("TANGENT"));
  }
  for (const json& t : primitive0(decoded)["targets"]) {
    EXPECT_TRUE(t.contains("NORMAL")) << "regenerated by the decoder";
    EXPECT_TRUE(t.contains("TANGENT"));
  }
  // What the encoder measured is what the decode shows.
  const Angles angles = normal_angles(input, input.json["meshes"][0]["primitives"][0], decoded, primitive0(decoded));
  EXPECT_NEAR(angles.p99, r.regenerated_p99, 0.05);
}

TEST(Normals, AutoRegeneratesNormalsThatMatchTheAuthoredOnes) {
  // Authored targets that are the regenerated normals of the original positions: within the
  // tolerance of what a decoder regenerates from the decoded ones, so auto regenerates them.
  const MeshSequence s = synth::cloth_sheet(10, 6);
  gltf::Document input = gltf::make_sequence_document(s);
  const std::vector<float> targets = container::regenerated_normal_targets(s.positions.data(), s.vertex_count,
                                                                           s.frame_count(), s.indices);
  std::vector<float> base(size_t(s.vertex_count) * 3);
  container::vertex_normals(s.positions.data(), s.vertex_count, s.indices.data(), s.indices.size(),
                            container::position_groups(s.positions.data(), s.vertex_count), base.data());
  json& prim = primitive0(input);
  prim["attributes"]["NORMAL"] = gltf::add_float_accessor(input, base.data(), s.vertex_count, "VEC3", false, 34962);
  for (size_t k = 1; k < s.frame_count(); ++k)
    prim["targets"][k - 1]["NORMAL"] = gltf::add_float_accessor(
        input, targets.data() + (k - 1) * base.size(), s.vertex_count, "VEC3", false, 34962);
  container::EncodeResult encoded;
  gltf::Document decoded = round_trip(input, container::NormalsMode::kAuto, &encoded);
  EXPECT_EQ(encoded.primitives.at(0).normals.action, "regenerated");
  EXPECT_LE(encoded.primitives.at(0).normals.regenerated_p99, container::kRegenerateToleranceDegrees);
  EXPECT_LE(normal_angles(input, primitive0(input), decoded, primitive0(decoded)).p99, 2.0);
  // --normals keep stores them all the same.
  round_trip(input, container::NormalsMode::kKeep, &encoded);
  EXPECT_EQ(encoded.primitives.at(0).normals.action, "kept");
  EXPECT_EQ(encoded.document.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName]["normals"],
            "stored");
}

TEST(Normals, KeptNormalsSurviveACoarserLayerDecode) {
  const gltf::Document input = test::authored_normals_animation();
  container::DecodeOptions d;
  d.max_layer = 1;
  container::EncodeResult encoded;
  gltf::Document decoded = round_trip(input, container::NormalsMode::kKeep, &encoded, d);
  const json& prim = primitive0(decoded);
  const size_t kept = gltf::accessor_info(decoded, prim["attributes"]["POSITION"].get<int>()).count;
  for (const json& t : prim["targets"]) {
    EXPECT_EQ(gltf::accessor_info(decoded, t["NORMAL"].get<int>()).count, kept);
    EXPECT_EQ(gltf::accessor_info(decoded, t["TANGENT"].get<int>()).count, kept);
  }
}

TEST(Normals, NormalTargetsTheExtensionDoesNotDeclareStoredAreRefused) {
  const gltf::Document input = test::authored_normals_animation();
  container::ContainerOptions o;
  gltf::Document compressed = written_and_read(container::encode_document(input, o).document, "refused");
  json& ext = primitive0(compressed)["extensions"][container::kExtensionName];
  ASSERT_EQ(ext["normals"], "stored");
  ext.erase("normals");  // a decoder would add regenerated normals to the stored ones
  try {
    container::decode_document(compressed);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"normals\": \"stored\""), std::string::npos) << e.what();
  }
  ext["normals"] = "maybe";
  EXPECT_THROW(container::decode_document(compressed), Error);
}

// The Khronos samples with NORMAL targets: decoded normals within 2 degrees (99th percentile)
// of the authored ones at default settings, TANGENT targets kept.
void khronos_normals(const std::string& name) {
  const std::string file = std::string(STRATA_DATA_DIR) + "/gltf-samples/" + name + "/" + name + ".gltf";
  if (!fs::exists(file)) GTEST_SKIP() << file << " not present";
  const gltf::Document input = gltf::read_document(file);
  container::EncodeResult encoded;
  const std::string out = std::string(STRATA_BINARY_DIR) + "/test-scratch/normals-" + name + ".glb";
  fs::create_directories(fs::path(out).parent_path());
  encoded = container::encode_document(input, {});
  gltf::write_document(encoded.document, out, container::write_options());
  const gltf::Document decoded = container::decode_document(gltf::read_document(out));
  for (const auto& p : encoded.primitives) {
    SCOPED_TRACE(name + " mesh " + std::to_string(p.mesh) + " primitive " + std::to_string(p.primitive));
    const json& a = input.json["meshes"][size_t(p.mesh)]["primitives"][size_t(p.primitive)];
    const json& b = decoded.json["meshes"][size_t(p.mesh)]["primitives"][size_t(p.primitive)];
    if (!a["attributes"].contains("NORMAL")) continue;
    const Angles angles = normal_angles(input, a, decoded, b);
    std::printf("%s mesh %d primitive %d: normals %s, decoded against authored: p99 %.3f deg, max %.3f deg\n",
                name.c_str(), p.mesh, p.primitive, p.normals.action.c_str(), angles.p99, angles.max);
    EXPECT_LE(angles.p99, 2.0) << p.normals.action;
    for (size_t t = 0; t < a["targets"].size(); ++t)
      EXPECT_EQ(b["targets"][t].contains("TANGENT"), a["targets"][t].contains("TANGENT"));
  }
}

TEST(Normals, AnimatedMorphSphere) { khronos_normals("AnimatedMorphSphere"); }
TEST(Normals, MorphStressTest) { khronos_normals("MorphStressTest"); }

class NormalsCli : public test::ContainerCli {};

TEST_F(NormalsCli, NormalsOptionSummaryAndJson) {
  gltf::write_document(test::authored_normals_animation(), path("in.glb"));
  for (const char* mode : {"keep", "regenerate", "auto"}) {
    SCOPED_TRACE(mode);
    test::Result r = run("encode " + path("in.glb") + " -o " + path("out.glb") + " --json --normals " + mode);
    ASSERT_EQ(r.code, 0) << r.err;
    const json j = json::parse(r.out);
    const json& n = j["primitives"][0]["normals"];
    EXPECT_EQ(n["action"], std::string(mode) == "regenerate" ? "regenerated" : "kept");
    EXPECT_GT(n["regenerated_p99_degrees"].get<double>(), 1.0);
    EXPECT_EQ(n["tangent_targets"], 29);
    EXPECT_GT(n["stored_bytes"].get<uint64_t>(), 0u);
  }
  test::Result r = run("encode " + path("in.glb") + " -o " + path("out.glb"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("normals kept (99% within"), std::string::npos) << r.out;
  r = run("encode " + path("in.glb") + " -o " + path("out.glb") + " -v --normals regenerate");
  EXPECT_NE(r.out.find("normals regenerated (against the authored: 99% within"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("29 TANGENT targets kept"), std::string::npos) << r.out;
  r = run("encode " + path("in.glb") + " -o " + path("out.glb") + " --normals sometimes");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--normals"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace strata
