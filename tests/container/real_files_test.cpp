// Files as a pipeline has them (issue 15): encode and decode leave no data behind that they
// stopped using, a file without morph animation is written with a note (exit 0), static meshes
// made lossy by Draco are said with their error, and the summary counts the input's and the
// output's files alike. The files are made here; the Khronos samples in ../shared/data are used
// when present.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "../gltf/test_util.h"
#include "cli_fixture.h"
#include "container/container.h"
#include "gltf/gltf.h"
#include "gltf/prune.h"
#include "gltf/stored.h"
#include "synth/synth.h"

namespace strata {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::ContainerCli;
using test::Result;

json& primitive0(gltf::Document& doc) { return doc.json["meshes"][0]["primitives"][0]; }

// A morph animation whose primitive has authored NORMAL and TANGENT attributes and targets (as
// exporters write them): the encoder rewrites both (int8 normalized, or regenerated normals), so
// the input's float accessors must not stay behind.
gltf::Document morph_with_normal_targets(const MeshSequence& s) {
  gltf::Document doc = gltf::make_sequence_document(s);
  const size_t V = s.vertex_count;
  std::vector<float> normal(V * 3), tangent(V * 4), delta(V * 3);
  for (size_t v = 0; v < V; ++v) {
    normal[v * 3 + 2] = 1;
    tangent[v * 4] = 1;
    tangent[v * 4 + 3] = 1;
  }
  json& prim = primitive0(doc);
  prim["attributes"]["NORMAL"] = gltf::add_float_accessor(doc, normal.data(), V, "VEC3", false, 34962);
  prim["attributes"]["TANGENT"] = gltf::add_float_accessor(doc, tangent.data(), V, "VEC4", false, 34962);
  for (size_t k = 0; k < prim["targets"].size(); ++k) {
    for (size_t i = 0; i < delta.size(); ++i) delta[i] = 0.01f * float(std::sin(double(i + k)));
    prim["targets"][k]["NORMAL"] = gltf::add_float_accessor(doc, delta.data(), V, "VEC3", false, 34962);
    prim["targets"][k]["TANGENT"] = gltf::add_float_accessor(doc, delta.data(), V, "VEC3", false, 34962);
  }
  return doc;
}

// One frame of a sequence: a static mesh (no targets, no animation).
gltf::Document static_mesh() {
  MeshSequence s = synth::cloth_sheet(6, 1);
  return gltf::make_sequence_document(s);
}

// A skinned mesh without morph targets (as CesiumMan, Fox and SimpleSkin are): every vertex bound
// to one joint, which a rotation animation turns.
gltf::Document skinned_mesh() {
  gltf::Document doc = static_mesh();
  const size_t V = gltf::accessor_info(doc, primitive0(doc)["attributes"]["POSITION"].get<int>()).count;
  std::vector<uint8_t> joints(V * 4, 0);
  std::vector<float> weights(V * 4, 0);
  for (size_t v = 0; v < V; ++v) weights[v * 4] = 1;
  const int joint_view = gltf::add_buffer_view(doc, joints.data(), joints.size(), 34962);
  doc.json["accessors"].push_back({{"bufferView", joint_view}, {"componentType", 5121}, {"count", V}, {"type", "VEC4"}});
  primitive0(doc)["attributes"]["JOINTS_0"] = doc.json["accessors"].size() - 1;
  primitive0(doc)["attributes"]["WEIGHTS_0"] = gltf::add_float_accessor(doc, weights.data(), V, "VEC4", false, 34962);
  const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const int bind = gltf::add_float_accessor(doc, identity, 1, "MAT4", false, 0);
  const float times[2] = {0, 1};
  const float rotations[8] = {0, 0, 0, 1, 0, 0.70710677f, 0, 0.70710677f};
  const int input = gltf::add_float_accessor(doc, times, 2, "SCALAR", true, 0);
  const int output = gltf::add_float_accessor(doc, rotations, 2, "VEC4", false, 0);
  const size_t joint = doc.json["nodes"].size();
  doc.json["nodes"].push_back({{"name", "joint"}});
  doc.json["nodes"][0]["skin"] = 0;
  doc.json["scenes"][0]["nodes"].push_back(joint);
  doc.json["skins"] = json::array({{{"joints", {joint}}, {"inverseBindMatrices", bind}}});
  json sampler = {{"input", input}, {"output", output}};
  json channel = {{"sampler", 0}, {"target", {{"node", joint}, {"path", "rotation"}}}};
  doc.json["animations"] = json::array({{{"samplers", {sampler}}, {"channels", {channel}}}});
  return doc;
}

// A morph animation plus a static mesh beside it (a prop in the scene).
gltf::Document morph_and_static_mesh() {
  gltf::Document doc = gltf::make_sequence_document(synth::cloth_sheet(6, 8));
  const MeshSequence s = synth::closed_surface(1, 1);
  std::vector<float> position(s.positions);
  for (size_t i = 0; i < position.size(); i += 3) position[i] += 3;  // beside the sheet
  const int pos = gltf::add_float_accessor(doc, position.data(), s.vertex_count, "VEC3", true, 34962);
  const int ind = gltf::add_index_accessor(doc, s.indices.data(), s.indices.size());
  doc.json["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"indices", ind}}}}});
  doc.json["nodes"].push_back({{"mesh", doc.json["meshes"].size() - 1}});
  doc.json["scenes"][0]["nodes"].push_back(doc.json["nodes"].size() - 1);
  return doc;
}

// What the Khronos validator says of a file, as far as these tests compare it with the input's.
struct Validation {
  bool ran = false;
  std::map<std::string, int> errors;  // code -> how many
  // UNUSED_OBJECT issues, less the bufferViews of primitive extensions: the validator does not
  // read KHR_draco_mesh_compression or STRATA_morph_compression, so it cannot see those used;
  // nor does it count a buffer that only EXT_meshopt_compression bufferViews read as used.
  int unused = 0;
  std::string log;
};

std::set<std::string> extension_buffer_views(const std::string& file) {
  std::set<std::string> views;
  const json root = gltf::read_stored_json(file);
  for (const json& mesh : root.value("meshes", json::array()))
    for (const json& prim : mesh.value("primitives", json::array()))
      for (const json& ext : prim.value("extensions", json::object()))
        for (const char* key : {"bufferView", "header", "layers", "weldMap"}) {
          if (!ext.contains(key)) continue;
          const json& v = ext[key];
          for (const json& i : v.is_array() ? v : json::array({v})) views.insert("/bufferViews/" + i.dump());
        }
  for (const json& view : root.value("bufferViews", json::array()))
    if (view.contains("extensions") && view["extensions"].contains("EXT_meshopt_compression"))
      views.insert("/buffers/" + view["extensions"]["EXT_meshopt_compression"].value("buffer", json(0)).dump());
  return views;
}

Validation validate(const std::string& file) {
  Validation v;
  if (test::run_validator(file, &v.log, "--count UNUSED_OBJECT") == -1) return v;
  v.ran = true;
  const std::set<std::string> extension_views = extension_buffer_views(file);
  std::istringstream lines(v.log);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string severity, code, pointer;
    if (!(words >> severity >> code >> pointer)) continue;
    if (!pointer.empty() && pointer.back() == ':') pointer.pop_back();
    if (severity == "error") ++v.errors[code];
    if (code == "UNUSED_OBJECT" && !extension_views.count(pointer)) ++v.unused;
  }
  return v;
}

// The output has no more unused objects than the input, and no error code the input did not have
// as often.
void expect_no_worse(const Validation& input, const Validation& output, const std::string& what) {
  EXPECT_LE(output.unused, input.unused) << what << "\n" << output.log;
  for (const auto& [code, count] : output.errors) {
    auto it = input.errors.find(code);
    EXPECT_LE(count, it == input.errors.end() ? 0 : it->second) << what << ": " << code << "\n" << output.log;
  }
}

// Every accessor of the document is referenced by something.
void expect_every_accessor_used(const gltf::Document& doc, const std::string& what) {
  const std::vector<size_t> references = gltf::accessor_reference_counts(doc.json);
  for (size_t i = 0; i < references.size(); ++i) EXPECT_GT(references[i], 0u) << what << ": accessors[" << i << "]";
}

TEST(DeadData, ReplacedNormalAndDroppedTangentTargetsLeaveNothingBehind) {
  const std::string dir = test::scratch_dir("dead-data");
  const MeshSequence s = synth::cloth_sheet(8, 10);
  gltf::write_document(morph_with_normal_targets(s), dir + "/in.glb");
  const gltf::Document input = gltf::read_document(dir + "/in.glb");

  const container::EncodeResult encoded = container::encode_document(input, {});
  expect_every_accessor_used(encoded.document, "encode");
  gltf::write_document(encoded.document, dir + "/compressed.glb", container::write_options());
  // The authored NORMAL and TANGENT targets alone are more than the whole compressed file.
  const uint64_t target_bytes = (s.frame_count() - 1) * s.vertex_count * 2 * 12;
  EXPECT_LT(fs::file_size(dir + "/compressed.glb"), target_bytes);

  const gltf::Document decoded = container::decode_document(gltf::read_document(dir + "/compressed.glb"));
  expect_every_accessor_used(decoded, "decode");
  gltf::write_document(decoded, dir + "/decoded.glb");

  const Validation in = validate(dir + "/in.glb");
  if (!in.ran) GTEST_SKIP() << "glTF-Validator not installed (run scripts/setup.sh)";
  expect_no_worse(in, validate(dir + "/compressed.glb"), "encode");
  expect_no_worse(in, validate(dir + "/decoded.glb"), "decode");
}

TEST(DeadData, AccessorsTheInputLeftUnusedStay) {
  gltf::Document input = gltf::make_sequence_document(synth::cloth_sheet(4, 4));
  const float unused[3] = {1, 2, 3};
  gltf::add_float_accessor(input, unused, 1, "VEC3", false, 0);  // e.g. used by an unknown extension
  const size_t last = input.json["accessors"].size() - 1;
  const container::EncodeResult encoded = container::encode_document(input, {});
  const json& accessors = encoded.document.json["accessors"];
  size_t found = 0;
  for (const json& a : accessors) found += a.contains("bufferView") && a["count"] == 1 && a["type"] == "VEC3";
  EXPECT_EQ(found, 1u) << "accessors[" << last << "] of the input is gone";
}

TEST_F(ContainerCli, FileWithoutMorphAnimationIsWrittenWithANote) {
  const std::map<std::string, gltf::Document> inputs = {{"static", static_mesh()}, {"skinned", skinned_mesh()}};
  for (const auto& [name, doc] : inputs) {
    const std::string in = path(name + ".glb");
    gltf::write_document(doc, in);
    const Validation in_validation = validate(in);
    for (const std::string& flags : {std::string(), std::string(" --keep-static")}) {
      const std::string out = path(name + (flags.empty() ? "-draco" : "-kept") + ".glb");
      const Result r = run("encode " + in + " -o " + out + flags);
      ASSERT_EQ(r.code, 0) << name << flags << ": " << r.err;
      EXPECT_NE(r.err.find("no morph animation to compress"), std::string::npos) << r.err;
      ASSERT_TRUE(fs::exists(out)) << name << flags;
      const json stored = gltf::read_stored_json(out);
      EXPECT_EQ(gltf::extract_sequences(gltf::read_document(out)).size(), 0u);
      const bool draco = stored.contains("extensionsUsed") &&
                         stored["extensionsUsed"].dump().find(container::kDracoName) != std::string::npos;
      EXPECT_EQ(draco, flags.empty()) << name << flags << ": " << stored.dump();
      EXPECT_EQ(stored.contains("skins"), name == "skinned");
      if (in_validation.ran) expect_no_worse(in_validation, validate(out), name + flags);

      const Result j = run("encode " + in + " -o " + out + flags + " --json");
      ASSERT_EQ(j.code, 0) << j.err;
      const json summary = json::parse(j.out);
      EXPECT_TRUE(summary["primitives"].empty());
      EXPECT_TRUE(summary["bpvf"].is_null());
      ASSERT_EQ(summary["notes"].size(), 1u) << j.out;
      EXPECT_NE(summary["notes"][0].get<std::string>().find("no morph animation to compress"), std::string::npos);
      EXPECT_EQ(summary["static_primitives"], flags.empty() ? 1 : 0);
    }
  }
}

TEST_F(ContainerCli, StaticMeshesMadeLossyByDracoAreSaidWithTheirError) {
  gltf::write_document(morph_and_static_mesh(), path("in.glb"));
  const Result text = run("encode " + path("in.glb") + " -o " + path("out.glb"));
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find(", 1 static primitive as lossy Draco (max error "), std::string::npos) << text.out;
  EXPECT_TRUE(text.err.empty()) << text.err;

  const Result r = run("encode " + path("in.glb") + " -o " + path("out.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["static_primitives"], 1);
  ASSERT_EQ(j["static"].size(), 1u);
  const json& p = j["static"][0];
  EXPECT_EQ(p["mesh"], 1);
  EXPECT_GT(p["position_bits"].get<int>(), 0);
  EXPECT_GT(p["max_abs"].get<double>(), 0);  // lossy
  EXPECT_LE(p["max_abs"].get<double>(), p["error_bound"].get<double>());
  EXPECT_EQ(j["static_max_abs"], p["max_abs"]);
  EXPECT_EQ(j["static_error_bound"], p["error_bound"]);
  EXPECT_TRUE(j["notes"].empty());

  // The error stated is the one a reader of the file sees.
  gltf::Document in = gltf::read_document(path("in.glb")), out = gltf::read_document(path("out.glb"));
  const std::vector<float> a = gltf::read_accessor_floats(in, in.json["meshes"][1]["primitives"][0]["attributes"]["POSITION"].get<int>());
  const std::vector<float> b = gltf::read_accessor_floats(out, out.json["meshes"][1]["primitives"][0]["attributes"]["POSITION"].get<int>());
  ASSERT_EQ(a.size(), b.size());
  double max_abs = 0;
  for (size_t i = 0; i < a.size(); ++i) max_abs = std::max(max_abs, std::abs(double(a[i]) - double(b[i])));
  EXPECT_EQ(max_abs, p["max_abs"].get<double>());

  const Result kept = run("encode " + path("in.glb") + " -o " + path("kept.glb") + " --keep-static");
  ASSERT_EQ(kept.code, 0) << kept.err;
  EXPECT_EQ(kept.out.find("static primitive"), std::string::npos) << kept.out;
}

TEST_F(ContainerCli, BytesCountEveryFileOfTheInputAndOfTheOutput) {
  fs::create_directories(path("in"));
  fs::create_directories(path("out"));
  gltf::Document doc = gltf::make_sequence_document(synth::cloth_sheet(6, 8));
  doc.base_dir = path("in");
  doc.json["images"] = json::array({{{"uri", "tex.png"}}});
  std::ofstream(path("in/tex.png"), std::ios::binary) << std::string(5000, 'x');
  gltf::write_document(doc, path("in/in.gltf"));
  auto size = [&](const std::string& n) { return uint64_t(fs::file_size(path(n))); };
  const uint64_t in_bytes = size("in/in.gltf") + size("in/in.bin") + size("in/tex.png");

  Result r = run("encode " + path("in/in.gltf") + " -o " + path("out/o.gltf") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["input_bytes"].get<uint64_t>(), in_bytes);
  EXPECT_EQ(j["input_files"].size(), 3u) << j["input_files"];
  ASSERT_TRUE(fs::exists(path("out/tex.png")));  // copied beside the output
  EXPECT_EQ(j["output_bytes"].get<uint64_t>(), size("out/o.gltf") + size("out/o.bin") + size("out/tex.png"));
  EXPECT_EQ(j["output_files"].size(), 3u) << j["output_files"];
  EXPECT_DOUBLE_EQ(j["ratio"].get<double>(), double(in_bytes) / double(j["output_bytes"].get<uint64_t>()));

  r = run("encode " + path("in/in.gltf") + " -o " + path("out/o.gltf"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(path("in/in.gltf") + " + in.bin + tex.png -> " + path("out/o.gltf") + " + o.bin + tex.png: " +
                       std::to_string(in_bytes) + " -> " + std::to_string(j["output_bytes"].get<uint64_t>()) + " bytes"),
            std::string::npos)
      << r.out;

  // A GLB holds the image itself.
  r = run("encode " + path("in/in.gltf") + " -o " + path("out/o.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = json::parse(r.out);
  EXPECT_EQ(j["output_bytes"].get<uint64_t>(), size("out/o.glb"));
  EXPECT_EQ(j["output_files"].size(), 1u);
  EXPECT_GT(size("out/o.glb"), 5000u);
}

// The Khronos and three.js samples, when present: every file encodes (exit 0), and neither the
// encoded nor the decoded file has more unused objects or an error the input did not have.
TEST_F(ContainerCli, GltfSamplesLeaveNoDeadDataAndAddNoErrors) {
  const std::string root = test::data_path("gltf-samples");
  if (!fs::is_directory(root)) GTEST_SKIP() << "no " << root;
  if (!validate(STRATA_SOURCE_DIR "/samples/cloth.glb").ran) GTEST_SKIP() << "glTF-Validator not installed";
  size_t files = 0;
  for (const auto& folder : fs::directory_iterator(root))
    for (const auto& entry : fs::directory_iterator(folder.path())) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".gltf" && ext != ".glb") continue;
      ++files;
      const std::string in = entry.path().string(), name = entry.path().stem().string();
      const Result e = run("encode " + in + " -o " + path(name + ".glb") + " --json");
      ASSERT_EQ(e.code, 0) << in << ": " << e.err;
      const json summary = json::parse(e.out);
      EXPECT_LE(summary["static_max_abs"].get<double>(), summary["static_error_bound"].get<double>()) << in;
      const Validation input = validate(in);
      expect_no_worse(input, validate(path(name + ".glb")), in + " encoded");
      if (summary["primitives"].empty()) continue;
      const Result d = run("decode " + path(name + ".glb") + " -o " + path(name + ".decoded.glb"));
      ASSERT_EQ(d.code, 0) << in << ": " << d.err;
      expect_no_worse(input, validate(path(name + ".decoded.glb")), in + " decoded");
    }
  EXPECT_GT(files, 0u);
}

}  // namespace
}  // namespace strata
