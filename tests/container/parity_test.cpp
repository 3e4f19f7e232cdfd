// Never larger than gltfpack (issue 15): what strata does not code itself (skeletal clips, skins,
// keyframes) comes out compressed as gltfpack -cc compresses it (EXT_meshopt_compression, keyframes
// quantized), within stated errors, valid, and read back by strata; a generated blend-shape file
// and the gltf-samples (optional, ../shared/data) are at most gltfpack -cc's size (5% + 1 KB).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "../gltf/test_util.h"
#include "cli_fixture.h"
#include "container/container.h"
#include "gltf/gltf.h"
#include "gltf/stored.h"
#include "synth/synth.h"

namespace strata {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::ContainerCli;

constexpr double kPi = 3.14159265358979323846;

int add_accessor(gltf::Document& doc, const void* data, size_t bytes, int component_type, size_t count,
                 const std::string& type, int target) {
  doc.json["accessors"].push_back({{"bufferView", gltf::add_buffer_view(doc, data, bytes, target)},
                                   {"componentType", component_type}, {"count", count}, {"type", type}});
  return int(doc.json["accessors"].size() - 1);
}

// A morph-animated cloth that is also skinned to a chain of three joints, with two clips of
// translation, rotation and scale keyframes (each clip its own copy of the same times).
struct Skinned {
  gltf::Document doc;
  std::vector<float> times;
  std::map<std::string, std::vector<float>> keys;  // "translation", "rotation", "scale" of clip 0, joint 0
};

Skinned skinned_document() {
  Skinned s;
  MeshSequence cloth = synth::cloth_sheet(12, 6);
  s.doc = gltf::make_sequence_document(cloth);
  gltf::Document& doc = s.doc;
  const size_t V = cloth.vertex_count;
  std::vector<uint8_t> joints(V * 4, 0);
  std::vector<float> weights(V * 4, 0);
  for (size_t v = 0; v < V; ++v) {
    joints[v * 4] = uint8_t(v % 3);
    joints[v * 4 + 1] = uint8_t((v + 1) % 3);
    weights[v * 4] = 0.7f;
    weights[v * 4 + 1] = 0.3f;
  }
  json& prim = doc.json["meshes"][0]["primitives"][0];
  prim["attributes"]["JOINTS_0"] = add_accessor(doc, joints.data(), joints.size(), 5121, V, "VEC4", 34962);
  prim["attributes"]["WEIGHTS_0"] = gltf::add_float_accessor(doc, weights.data(), V, "VEC4", false, 34962);
  // Joints 1 -> 2 -> 3 under the scene, the mesh node 0 a root (skinned meshes ignore their parents).
  json& nodes = doc.json["nodes"];
  nodes.push_back({{"name", "j0"}, {"children", {2}}});
  nodes.push_back({{"name", "j1"}, {"children", {3}}, {"translation", {0, 1, 0}}});
  nodes.push_back({{"name", "j2"}, {"translation", {0, 1, 0}}});
  doc.json["scenes"][0]["nodes"].push_back(1);
  std::vector<float> ibm(3 * 16, 0);
  for (int j = 0; j < 3; ++j) {
    for (int d = 0; d < 4; ++d) ibm[size_t(j) * 16 + size_t(d) * 5] = 1;
    ibm[size_t(j) * 16 + 13] = -float(j);
  }
  doc.json["skins"] = json::array({{{"joints", {1, 2, 3}},
                                    {"inverseBindMatrices", gltf::add_float_accessor(doc, ibm.data(), 3, "MAT4", false, 0)}}});
  nodes[0]["skin"] = 0;

  const size_t K = 240;
  for (size_t k = 0; k < K; ++k) s.times.push_back(float(k) / 30.0f);
  for (int clip = 0; clip < 2; ++clip) {
    json anim = {{"name", "clip" + std::to_string(clip)}, {"channels", json::array()}, {"samplers", json::array()}};
    for (int j = 0; j < 3; ++j) {
      std::vector<float> t, r, sc;
      for (size_t k = 0; k < K; ++k) {
        const double a = double(k) * 0.05 + j + clip;
        t.insert(t.end(), {float(0.1 * std::sin(a)), float(1 + 0.05 * std::cos(a)), float(0.02 * a)});
        const double angle = 0.5 * std::sin(a), c = std::cos(angle / 2), h = std::sin(angle / 2);
        r.insert(r.end(), {float(h * 0.6), float(h * 0.8), 0.0f, float(c)});
        sc.insert(sc.end(), {float(1 + 0.1 * std::sin(a)), 1.0f, float(1 - 0.1 * std::sin(a))});
      }
      if (clip == 0 && j == 0) s.keys = {{"translation", t}, {"rotation", r}, {"scale", sc}};
      const int input = gltf::add_float_accessor(doc, s.times.data(), K, "SCALAR", true, 0);
      for (const auto& [path, values] : std::map<std::string, std::vector<float>>{{"translation", t}, {"rotation", r}, {"scale", sc}}) {
        const int output = gltf::add_float_accessor(doc, values.data(), K, path == "rotation" ? "VEC4" : "VEC3", false, 0);
        anim["channels"].push_back({{"sampler", anim["samplers"].size()}, {"target", {{"node", 1 + j}, {"path", path}}}});
        anim["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
      }
    }
    doc.json["animations"].push_back(anim);
  }
  return s;
}

int validator_errors(const std::string& file, std::string* log) {
  const int rc = test::run_validator(file, log, "--allow UNSUPPORTED_EXTENSION");
  if (rc == -1) return -1;
  const size_t at = log->find(": errors ");
  int errors = -1, warnings = -1;
  if (at != std::string::npos) std::sscanf(log->c_str() + at, ": errors %d warnings %d", &errors, &warnings);
  return errors;
}

TEST(Parity, SkeletalClipsAndSkinsComeOutMeshoptCompressed) {
  Skinned s = skinned_document();
  const std::string dir = test::scratch_dir("skinned");
  container::EncodeResult encoded = container::encode_document(s.doc, {});
  gltf::write_document(encoded.document, dir + "/out.glb", container::write_options());
  container::ContainerOptions raw;
  raw.meshopt = false;
  gltf::write_document(container::encode_document(s.doc, raw).document, dir + "/raw.glb", container::write_options());

  // As stored: every keyframe and skin bufferView is meshopt-coded, rotations and translations with
  // their filters, in a fallback buffer without data; the extension is required.
  const json stored = gltf::read_stored_json(dir + "/out.glb");
  auto view_of = [&](const json& accessor) { return stored["bufferViews"][stored["accessors"][accessor.get<size_t>()]["bufferView"].get<size_t>()]; };
  auto ext_of = [&](const json& accessor) { return view_of(accessor)["extensions"]["EXT_meshopt_compression"]; };
  for (const json& anim : stored["animations"])
    for (const json& channel : anim["channels"]) {
      const json& sampler = anim["samplers"][channel["sampler"].get<size_t>()];
      const std::string path = channel["target"]["path"];
      if (path == "weights") continue;  // the morph animation's one-hot weights: sparse, no bufferView
      ASSERT_TRUE(view_of(sampler["input"]).contains("extensions")) << path << " input";
      ASSERT_TRUE(view_of(sampler["output"]).contains("extensions")) << path << " output";
      const json ext = ext_of(sampler["output"]);
      EXPECT_EQ(ext["mode"], "ATTRIBUTES");
      EXPECT_EQ(ext.value("filter", ""), path == "rotation" ? "QUATERNION" : "EXPONENTIAL") << path;
      EXPECT_EQ(view_of(sampler["output"])["buffer"], 1);
    }
  EXPECT_TRUE(view_of(stored["skins"][0]["inverseBindMatrices"]).contains("extensions"));
  ASSERT_EQ(stored["buffers"].size(), 2u);
  EXPECT_FALSE(stored["buffers"][1].contains("uri"));
  EXPECT_EQ(stored["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"], true);
  const json required = stored["extensionsRequired"];
  EXPECT_NE(std::find(required.begin(), required.end(), "EXT_meshopt_compression"), required.end());
  // Each joint of each clip had its own copy of the same times: one accessor now, so 15 of the 18
  // samplers point elsewhere.
  EXPECT_EQ(encoded.compact.shared_inputs, 15u);
  EXPECT_EQ(encoded.compact.quantized_outputs, 18u);
  EXPECT_LT(fs::file_size(dir + "/out.glb"), fs::file_size(dir + "/raw.glb") * 6 / 10);

  // Read back (meshopt decoded): times and matrices exact, keyframes within the stated errors.
  gltf::Document back = gltf::read_document(dir + "/out.glb");
  const json& anim = back.json["animations"][1];  // clip 0 (animation 0 is the morph weights)
  EXPECT_EQ(gltf::read_accessor_floats(back, anim["samplers"][0]["input"].get<int>()), s.times);
  const std::vector<float> ibm = gltf::read_accessor_floats(back, back.json["skins"][0]["inverseBindMatrices"].get<int>());
  EXPECT_EQ(ibm, gltf::read_accessor_floats(s.doc, s.doc.json["skins"][0]["inverseBindMatrices"].get<int>()));
  const gltf::CompactReport& c = encoded.compact;
  EXPECT_LE(c.rotation_error, 1.0 / 2048);  // 12-bit filter grid over +-1/sqrt(2)
  EXPECT_LE(c.translation_error, 1.2 * std::ldexp(1.0, -15));  // 16-bit mantissa of values below 1.2
  EXPECT_LE(c.scale_error, 1.1 * std::ldexp(1.0, -15));
  for (size_t ch = 0; ch < 3; ++ch) {
    const std::string path = anim["channels"][ch]["target"]["path"];
    const std::vector<float>& want = s.keys[path];
    const std::vector<float> got = gltf::read_accessor_floats(back, anim["samplers"][ch]["output"].get<int>());
    ASSERT_EQ(got.size(), want.size()) << path;
    const double bound = path == "rotation" ? c.rotation_error : path == "scale" ? c.scale_error : c.translation_error;
    for (size_t i = 0; i < want.size(); i += 4) {
      // q and -q are one rotation.
      const double sign = path == "rotation" && got[i + 3] * want[i + 3] < 0 ? -1 : 1;
      for (size_t k = i; k < std::min(i + 4, want.size()); ++k)
        EXPECT_LE(std::abs(sign * got[k] - want[k]), bound + 1e-6) << path << " value " << k;
    }
  }
  // Skin weights: normalized shorts that still sum to 1.
  const json& prim = back.json["meshes"][0]["primitives"][0];
  const std::vector<float> w = gltf::read_accessor_floats(back, prim["attributes"]["WEIGHTS_0"].get<int>());
  for (size_t v = 0; v < w.size(); v += 4) {
    EXPECT_NEAR(w[v], 0.7, 1.0 / 65535);
    EXPECT_NEAR(w[v] + w[v + 1] + w[v + 2] + w[v + 3], 1.0, 1e-6);
  }

  std::string log;
  if (validator_errors(dir + "/out.glb", &log) == -1) GTEST_SKIP() << "glTF-Validator not installed";
  EXPECT_EQ(validator_errors(dir + "/out.glb", &log), 0) << log;
  gltf::write_document(container::decode_document(back), dir + "/decoded.glb");
  EXPECT_EQ(validator_errors(dir + "/decoded.glb", &log), 0) << log;
}

// Exporters repeat what a clip needs: one copy of the times per channel, the same keyframes for
// several targets, constant tracks as accessors without a bufferView (all zeros), and min/max on
// every accessor. Copies become one accessor, min/max stay only where the spec requires them (and
// with binary32's shortest digits), and the animation reads back the same.
TEST(Parity, SamplerCopiesAreSharedAndOptionalBoundsDropped) {
  Skinned s = skinned_document();
  gltf::Document& doc = s.doc;
  const size_t targets = doc.json["meshes"][0]["primitives"][0]["targets"].size();
  const size_t K = s.times.size();
  for (size_t clip = 0; clip < 2; ++clip) {
    json& anim = doc.json["animations"][clip + 1];  // animation 0 is the morph sequence
    // Joints 1 and 2 turn as joint 0 does, each from its own copy of the keyframes.
    // (Samplers j * 3 + 0, 1, 2: rotation, scale and translation of joint j.)
    ASSERT_EQ(anim["channels"][0]["target"]["path"], "rotation");
    const std::vector<float> rotation = gltf::read_accessor_floats(doc, anim["samplers"][0]["output"].get<int>());
    for (size_t j = 1; j < 3; ++j)
      anim["samplers"][j * 3]["output"] = gltf::add_float_accessor(doc, rotation.data(), K, "VEC4", true, 0);
    // A constant zero weights track: no bufferView.
    doc.json["accessors"].push_back({{"componentType", 5126}, {"count", K * targets}, {"type", "SCALAR"},
                                     {"min", {0}}, {"max", {0}}});
    anim["channels"].push_back({{"sampler", anim["samplers"].size()}, {"target", {{"node", 0}, {"path", "weights"}}}});
    anim["samplers"].push_back({{"input", anim["samplers"][0]["input"]}, {"output", doc.json["accessors"].size() - 1}});
  }
  const std::string dir = test::scratch_dir("copies");
  gltf::write_document(doc, dir + "/in.glb");
  gltf::Document in = gltf::read_document(dir + "/in.glb");
  container::EncodeResult encoded = container::encode_document(in, {});
  gltf::write_document(encoded.document, dir + "/out.glb", container::write_options());
  // Per clip two rotation copies; the second clip's zero track is the first's; and clip 1's joint j
  // moves as clip 0's joint j + 1 does (skinned_document's phase is j + clip), so two of its scale
  // and two of its translation tracks are copies as well.
  EXPECT_EQ(encoded.compact.shared_outputs, 4u + 1u + 4u);

  const json stored = gltf::read_stored_json(dir + "/out.glb");
  for (size_t clip = 0; clip < 2; ++clip) {
    const json& samplers = stored["animations"][clip + 1]["samplers"];
    EXPECT_EQ(samplers[3]["output"], samplers[0]["output"]);
    EXPECT_EQ(samplers[6]["output"], samplers[0]["output"]);
    EXPECT_NE(samplers[4]["output"], samplers[1]["output"]);  // the scales differ
  }
  EXPECT_EQ(stored["animations"][1]["samplers"][9]["output"], stored["animations"][2]["samplers"][9]["output"]);
  // Bounds: required ones kept (POSITION, sampler inputs) with the fewest digits, the others gone.
  const json& prim = stored["meshes"][0]["primitives"][0];
  std::vector<bool> required(stored["accessors"].size(), false);
  required[prim["attributes"]["POSITION"].get<size_t>()] = true;
  for (const json& t : prim["targets"]) required[t["POSITION"].get<size_t>()] = true;
  for (const json& anim : stored["animations"])
    for (const json& sampler : anim["samplers"]) required[sampler["input"].get<size_t>()] = true;
  for (size_t i = 0; i < required.size(); ++i) {
    const json& a = stored["accessors"][i];
    EXPECT_EQ(a.contains("min") && a.contains("max"), bool(required[i])) << "accessor " << i;
    if (!a.contains("max") || a["componentType"] != 5126) continue;
    for (const json& v : a["max"]) {  // at most 9 significant digits: binary32's shortest
      const std::string text = v.dump();
      const std::string mantissa = text.substr(0, text.find_first_of("eE"));
      const size_t first = mantissa.find_first_of("123456789");
      size_t digits = 0;
      for (size_t c = first == std::string::npos ? mantissa.size() : first; c < mantissa.size(); ++c)
        digits += mantissa[c] >= '0' && mantissa[c] <= '9';
      EXPECT_LE(digits, 9u) << text;
    }
  }
  const json& times = stored["accessors"][stored["animations"][1]["samplers"][0]["input"].get<size_t>()];
  EXPECT_EQ(times["max"][0].get<float>(), s.times.back());
  EXPECT_EQ(times["max"][0].dump(), "7.9666667");

  gltf::Document back = gltf::read_document(dir + "/out.glb");
  for (size_t clip = 0; clip < 2; ++clip) {
    const json& samplers = back.json["animations"][clip + 1]["samplers"];
    const std::vector<float> zeros = gltf::read_accessor_floats(back, samplers[9]["output"].get<int>());
    EXPECT_EQ(zeros, std::vector<float>(K * targets, 0.0f));
  }
  std::string log;
  if (validator_errors(dir + "/out.glb", &log) == -1) GTEST_SKIP() << "glTF-Validator not installed";
  EXPECT_EQ(validator_errors(dir + "/out.glb", &log), 0) << log;
  gltf::write_document(container::decode_document(back), dir + "/decoded.glb");
  EXPECT_EQ(validator_errors(dir + "/decoded.glb", &log), 0) << log;
}

// gltfpack -cc's size with the slack, or -1 when gltfpack is not installed.
int64_t gltfpack_bound(const std::string& input, const std::string& output) {
  if (std::system("command -v gltfpack >/dev/null 2>&1") != 0) return -1;
  const std::string command = "gltfpack -i '" + input + "' -o '" + output + "' -cc >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) return -1;
  return int64_t(fs::file_size(output) * 105 / 100 + 1024);
}

// A blend-shape file (base and two expressions, mixed by a smooth weights animation) is not
// larger than gltfpack -cc's: the weights keyframes are shorts coded with meshopt, and nothing
// else of the file is left raw.
TEST(Parity, BlendShapeFileIsNotLargerThanGltfpack) {
  MeshSequence s = synth::cloth_sheet(24, 3);
  gltf::Document doc = gltf::make_sequence_document(s);
  // Replace the one-hot STEP animation by a smooth mix of the two targets.
  const size_t K = 300;
  std::vector<float> times, weights;
  for (size_t k = 0; k < K; ++k) {
    times.push_back(float(k) / 30.0f);
    weights.push_back(float(0.5 + 0.5 * std::sin(double(k) * 0.07)));
    weights.push_back(float(0.5 + 0.5 * std::cos(double(k) * 0.05)));
  }
  json& sampler = doc.json["animations"][0]["samplers"][0];
  sampler["input"] = gltf::add_float_accessor(doc, times.data(), K, "SCALAR", true, 0);
  sampler["output"] = gltf::add_float_accessor(doc, weights.data(), weights.size(), "SCALAR", false, 0);
  sampler["interpolation"] = "LINEAR";
  const std::string dir = test::scratch_dir("blend");
  gltf::write_document(doc, dir + "/in.glb");
  gltf::Document in = gltf::read_document(dir + "/in.glb");
  container::EncodeResult encoded = container::encode_document(in, {});
  gltf::write_document(encoded.document, dir + "/out.glb", container::write_options());
  EXPECT_LE(encoded.compact.weight_error, 0.5 / 65535 + 1e-9);
  const json stored = gltf::read_stored_json(dir + "/out.glb");
  const json& out_sampler = stored["animations"][0]["samplers"][0];
  EXPECT_EQ(stored["accessors"][out_sampler["output"].get<size_t>()]["componentType"], 5123);
  const int64_t bound = gltfpack_bound(dir + "/in.glb", dir + "/gltfpack.glb");
  if (bound < 0) GTEST_SKIP() << "gltfpack not installed (scripts/setup.sh installs it)";
  EXPECT_LE(int64_t(fs::file_size(dir + "/out.glb")), bound);
}

// The morph-animated gltf-samples and the sequences of ../shared/data (skipped when absent): the
// default encode is at most gltfpack -cc's size plus the slack. Files still over it are listed
// with the reason, and the test fails once one of them comes within the bound (so the list is
// kept honest).
TEST_F(ContainerCli, GltfSamplesAndSequencesAreNotLargerThanGltfpack) {
  const std::map<std::string, std::string> still_over = {};
  const std::vector<std::string> files = {
      "gltf-samples/AnimatedMorphCube/AnimatedMorphCube.gltf", "gltf-samples/AnimatedMorphSphere/AnimatedMorphSphere.gltf",
      "gltf-samples/MorphStressTest/MorphStressTest.gltf",     "gltf-samples/MorphPrimitivesTest/MorphPrimitivesTest.gltf",
      "gltf-samples/SimpleMorph/SimpleMorph.gltf",             "gltf-samples/RobotExpressive/RobotExpressive.glb",
      "gltf-samples/Horse/Horse.glb", "chicken.glb", "cow.glb", "dance.glb", "horse-gallop.glb"};
  size_t measured = 0;
  for (const std::string& f : files) {
    if (!test::have_data(f)) continue;
    const std::string name = fs::path(f).stem().string();
    const int64_t bound = gltfpack_bound(test::data_path(f), path(name + ".gltfpack.glb"));
    if (bound < 0) GTEST_SKIP() << "gltfpack not installed";
    const test::Result r = run("encode " + test::data_path(f) + " -o " + path(name + ".glb"));
    ASSERT_EQ(r.code, 0) << r.err;
    const int64_t size = int64_t(fs::file_size(path(name + ".glb")));
    ++measured;
    auto over = still_over.find(name);
    if (over == still_over.end())
      EXPECT_LE(size, bound) << name << ": " << size << " bytes, gltfpack -cc + slack " << bound;
    else
      EXPECT_GT(size, bound) << name << " is within the bound now: take it off the list (" << over->second << ")";
  }
  if (measured == 0) GTEST_SKIP() << "no files in " << STRATA_DATA_DIR;
}

}  // namespace
}  // namespace strata
