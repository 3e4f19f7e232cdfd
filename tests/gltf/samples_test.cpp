// Whole-document round trips and replacement on the Khronos samples and the real sequences
// (skipped when /work/shared/data is absent), and replacement on generated sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/error.h"
#include "gltf/gltf.h"
#include "test_util.h"

namespace strata::gltf {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const char* kSamples[] = {
    "gltf-samples/AnimatedMorphCube/AnimatedMorphCube.gltf",
    "gltf-samples/AnimatedMorphSphere/AnimatedMorphSphere.gltf",
    "gltf-samples/CesiumMan/CesiumMan.glb",
    "gltf-samples/Fox/Fox.gltf",
    "gltf-samples/Horse/Horse.glb",
    "gltf-samples/MorphPrimitivesTest/MorphPrimitivesTest.gltf",
    "gltf-samples/MorphStressTest/MorphStressTest.gltf",
    "gltf-samples/RobotExpressive/RobotExpressive.glb",
    "gltf-samples/SimpleMorph/SimpleMorph.gltf",
    "gltf-samples/SimpleSkin/simple_skin.gltf",
};

// The JSON without what repacking legitimately changes: buffers, bufferViews, the bufferView
// links of accessors and images (images may also be embedded).
json without_storage(json j) {
  j.erase("buffers");
  j.erase("bufferViews");
  if (j.contains("accessors"))
    for (json& a : j["accessors"]) {
      a.erase("bufferView");
      a.erase("byteOffset");
      if (a.contains("sparse")) {
        a["sparse"]["indices"].erase("bufferView");
        a["sparse"]["indices"].erase("byteOffset");
        a["sparse"]["values"].erase("bufferView");
        a["sparse"]["values"].erase("byteOffset");
      }
    }
  if (j.contains("images"))
    for (json& i : j["images"]) {
      i.erase("uri");
      i.erase("bufferView");
      i.erase("mimeType");
    }
  return j;
}

void expect_same_sequences(const std::vector<SequencePrimitive>& a, const std::vector<SequencePrimitive>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].mesh, b[i].mesh);
    EXPECT_EQ(a[i].primitive, b[i].primitive);
    EXPECT_EQ(a[i].sequence.indices, b[i].sequence.indices);
    EXPECT_EQ(a[i].sequence.positions, b[i].sequence.positions);
    EXPECT_EQ(a[i].sequence.times, b[i].sequence.times);
  }
}

int validate_file(const std::string& file, std::string* out) { return test::run_validator(file, out); }

TEST(Samples, ReadWriteKeepsEverything) {
  size_t tried = 0;
  for (const char* sample : kSamples) {
    if (!test::have_data(sample)) continue;
    ++tried;
    SCOPED_TRACE(sample);
    Document doc = read_document(test::data_path(sample));
    std::vector<SequencePrimitive> seqs = extract_sequences(doc);
    std::string dir = test::scratch_dir(std::string("samples_") + fs::path(sample).stem().string());
    std::string in_log;
    bool input_clean = validate_file(test::data_path(sample), &in_log) == 0;
    for (const char* out_name : {"/out.glb", "/out.gltf"}) {
      write_document(doc, dir + out_name);
      Document back = read_document(dir + out_name);
      EXPECT_EQ(without_storage(back.json), without_storage(doc.json));
      size_t accessors = back.json.contains("accessors") ? back.json["accessors"].size() : 0;
      for (size_t a = 0; a < accessors; ++a)
        EXPECT_EQ(read_accessor_floats(back, int(a)), read_accessor_floats(doc, int(a))) << "accessor " << a;
      expect_same_sequences(extract_sequences(back), seqs);
      std::string log;
      int rc = validate_file(dir + out_name, &log);
      if (rc != -1 && input_clean) {
        EXPECT_EQ(rc, 0) << log;
      }
    }
  }
  if (tried == 0) GTEST_SKIP() << "no gltf-samples";
}

// Scaled positions written back: the geometry changes, nothing else does, and the file validates.
TEST(Samples, ReplaceScaledPositions) {
  size_t tried = 0;
  for (const char* sample : kSamples) {
    if (!test::have_data(sample)) continue;
    Document doc = read_document(test::data_path(sample));
    std::vector<SequencePrimitive> seqs = extract_sequences(doc);
    if (seqs.empty()) continue;
    ++tried;
    SCOPED_TRACE(sample);
    json before = doc.json;
    for (auto& sp : seqs)
      for (float& x : sp.sequence.positions) x = x * 1.5f + 0.25f;
    replace_sequences(doc, seqs);
    std::string dir = test::scratch_dir(std::string("replace_") + fs::path(sample).stem().string());
    write_document(doc, dir + "/out.glb");
    Document back = read_document(dir + "/out.glb");
    std::vector<SequencePrimitive> got = extract_sequences(back);
    ASSERT_EQ(got.size(), seqs.size());
    for (size_t i = 0; i < seqs.size(); ++i) {
      const MeshSequence& want = seqs[i].sequence;
      EXPECT_EQ(got[i].sequence.indices, want.indices);
      EXPECT_EQ(got[i].sequence.times, want.times);
      ASSERT_EQ(got[i].sequence.positions.size(), want.positions.size());
      for (size_t k = 0; k < want.positions.size(); ++k) {
        float base = want.positions[k % (size_t(want.vertex_count) * 3)];
        float delta = std::fabs(want.positions[k] - base);
        ASSERT_LE(std::fabs(got[i].sequence.positions[k] - want.positions[k]), std::nextafter(delta, INFINITY) - delta);
      }
    }
    // Everything but geometry storage is as it was (same accessor count: replaced in place by
    // the orphan removal; min/max of POSITION accessors change with the data).
    json a = without_storage(back.json), b = without_storage(before);
    for (json* j : {&a, &b})
      for (json& acc : (*j)["accessors"]) {
        acc.erase("min");
        acc.erase("max");
      }
    for (const char* key : {"nodes", "scenes", "materials", "textures", "images", "samplers", "skins", "extensionsUsed",
                            "asset", "extras"})
      EXPECT_EQ(a.value(key, json()), b.value(key, json())) << key;
    for (size_t m = 0; m < b["meshes"].size(); ++m) {
      EXPECT_EQ(a["meshes"][m].value("weights", json()), b["meshes"][m].value("weights", json()));
      EXPECT_EQ(a["meshes"][m].value("extras", json()), b["meshes"][m].value("extras", json()));
      EXPECT_EQ(a["meshes"][m].value("name", json()), b["meshes"][m].value("name", json()));
    }
    EXPECT_EQ(a["accessors"].size(), b["accessors"].size());
    std::string in_log, log;
    bool input_clean = validate_file(test::data_path(sample), &in_log) == 0;
    int rc = validate_file(dir + "/out.glb", &log);
    if (rc != -1 && input_clean) {
      EXPECT_EQ(rc, 0) << log;
    }
  }
  if (tried == 0) GTEST_SKIP() << "no gltf-samples";
}

// Fewer frames at new times: targets, weights, target names and the animation follow.
TEST(Replace, FrameCountAndTimesChange) {
  MeshSequence s = test::wave_grid(4, 9);
  Document doc = make_sequence_document(s);
  std::vector<SequencePrimitive> seqs = extract_sequences(doc);
  ASSERT_EQ(seqs.size(), 1u);
  MeshSequence& t = seqs[0].sequence;
  MeshSequence half = t;
  half.positions.clear();
  half.times.clear();
  for (size_t f = 0; f < t.frame_count(); f += 2) {
    half.positions.insert(half.positions.end(), t.frame(f), t.frame(f) + t.vertex_count * 3);
    half.times.push_back(float(f) * 0.1f);
  }
  seqs[0].sequence = half;
  replace_sequences(doc, seqs);
  std::string dir = test::scratch_dir("replace_half");
  write_document(doc, dir + "/half.glb");
  Document back = read_document(dir + "/half.glb");
  std::vector<SequencePrimitive> got = extract_sequences(back);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sequence.frame_count(), 5u);
  EXPECT_EQ(got[0].sequence.times, half.times);
  EXPECT_TRUE(got[0].times_from_animation);
  EXPECT_EQ(back.json["meshes"][0]["weights"].size(), 4u);
  EXPECT_EQ(back.json["meshes"][0]["extras"]["targetNames"].size(), 4u);
  // Orphaned accessors are gone: base, 4 targets, indices, animation input and output.
  EXPECT_EQ(back.json["accessors"].size(), 8u);
  std::string log;
  int rc = validate_file(dir + "/half.glb", &log);
  if (rc != -1) {
    EXPECT_EQ(rc, 0) << log;
  }
}

TEST(Replace, NewConnectivityAndBadInput) {
  MeshSequence s = test::wave_grid(3, 3);
  Document doc = make_sequence_document(s);
  std::vector<SequencePrimitive> seqs = extract_sequences(doc);
  std::swap(seqs[0].sequence.indices[0], seqs[0].sequence.indices[1]);
  replace_sequences(doc, seqs);
  EXPECT_EQ(extract_sequences(doc)[0].sequence.indices, seqs[0].sequence.indices);

  std::vector<SequencePrimitive> wrong = seqs;
  wrong[0].sequence.vertex_count -= 1;
  wrong[0].sequence.positions.resize(wrong[0].sequence.positions.size() - 9);
  wrong[0].sequence.indices = {0, 1, 2};
  EXPECT_THROW(replace_sequences(doc, wrong), Error);  // other attributes would no longer match
  wrong = seqs;
  wrong[0].primitive = 3;
  EXPECT_THROW(replace_sequences(doc, wrong), Error);
}

// All primitives of a mesh share one target count, so changing it for one alone is refused.
TEST(Replace, PrimitivesOfOneMeshKeepEqualTargetCounts) {
  const char* sample = "gltf-samples/MorphPrimitivesTest/MorphPrimitivesTest.gltf";
  if (!test::have_data(sample)) GTEST_SKIP() << "no sample";
  Document doc = read_document(test::data_path(sample));
  std::vector<SequencePrimitive> seqs = extract_sequences(doc);
  ASSERT_EQ(seqs.size(), 2u);
  for (auto& sp : seqs) {
    MeshSequence& s = sp.sequence;
    s.positions.insert(s.positions.end(), s.frame(1), s.frame(1) + s.vertex_count * 3);
    s.times.push_back(s.times.back() + 1.0f);
  }
  Document one = doc;
  EXPECT_THROW(replace_sequences(one, {seqs[0]}), Error);
  replace_sequences(doc, seqs);
  std::string dir = test::scratch_dir("replace_prims");
  write_document(doc, dir + "/out.gltf");
  std::vector<SequencePrimitive> got = extract_sequences(read_document(dir + "/out.gltf"));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].sequence.frame_count(), 3u);
  std::string log;
  int rc = validate_file(dir + "/out.gltf", &log);
  if (rc != -1) {
    EXPECT_EQ(rc, 0) << log;
  }
}

TEST(RealData, ChickenWriteReadIsBitExact) {
  if (!test::have_data("chicken.glb")) GTEST_SKIP() << "no chicken.glb";
  Document doc = read_document(test::data_path("chicken.glb"));
  std::vector<SequencePrimitive> seqs = extract_sequences(doc);
  std::string dir = test::scratch_dir("chicken");
  write_document(make_sequence_document(seqs[0].sequence), dir + "/chicken.glb");
  expect_same_sequences(extract_sequences(read_document(dir + "/chicken.glb")), seqs);
  std::string log;
  int rc = validate_file(dir + "/chicken.glb", &log);
  if (rc != -1) {
    EXPECT_EQ(rc, 0) << log;
  }
}

}  // namespace
}  // namespace strata::gltf
