// STRATA_morph_compression: encode_document / decode_document on the bundled samples, the
// Khronos samples and the real sequences (skipped when absent), the validator on both files,
// error bounds, untouched JSON, --max-layer output, and refused inconsistent extension data.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <string>

#include "common/error.h"
#include "documents.h"
#include "container/container.h"
#include "gltf/gltf.h"
#include "mesh/topology.h"
#include "metrics/metrics.h"
#include "synth/synth.h"

namespace strata {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string scratch(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/container/" + info->test_suite_name() + "." +
                    info->name() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Khronos validator: 0 = clean, 1 = errors or warnings, -1 = not installed. `allow_ours`: the
// compressed file may carry UNSUPPORTED_EXTENSION information (infos never fail anyway).
int validate(const std::string& file, std::string* log, bool allow_ours) {
  std::string script = std::string(STRATA_SOURCE_DIR) + "/scripts/validate-gltf.mjs";
  if (!fs::exists(std::string(STRATA_SOURCE_DIR) + "/node_modules/gltf-validator")) return -1;
  // The log goes to the build tree, never beside the file (which may be in the source tree).
  const std::string log_dir = std::string(STRATA_BINARY_DIR) + "/validator-logs";
  std::filesystem::create_directories(log_dir);
  std::string out = log_dir + "/" + std::to_string(std::hash<std::string>{}(file)) + ".txt";
  std::string cmd = "node '" + script + "' " + (allow_ours ? "--allow UNSUPPORTED_EXTENSION " : "") + "'" + file +
                    "' > '" + out + "' 2>&1";
  int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream s;
  s << in.rdbuf();
  *log = s.str();
  return WEXITSTATUS(rc);
}

// Triangles in mesh/topology's canonical form (each rotated to its smallest index, orientation
// kept, then sorted): equal exactly when the oriented triangle multisets are.
std::vector<uint32_t> triangle_set(std::vector<uint32_t> indices) {
  canonicalize_triangles(indices);
  return indices;
}

struct RoundTrip {
  container::EncodeResult encoded;
  gltf::Document compressed;  // as read back from the file
  gltf::Document decoded;     // decode_document of that, read back from its file
  std::string compressed_path, decoded_path;
};

RoundTrip round_trip(const std::string& input, const container::ContainerOptions& o, const std::string& dir,
                     const container::DecodeOptions& d = {}) {
  RoundTrip r;
  gltf::Document doc = gltf::read_document(input);
  r.encoded = container::encode_document(doc, o);
  r.compressed_path = dir + "/compressed.glb";
  gltf::write_document(r.encoded.document, r.compressed_path, container::write_options());
  r.compressed = gltf::read_document(r.compressed_path);
  r.decoded_path = dir + "/decoded.glb";
  gltf::write_document(container::decode_document(r.compressed, d), r.decoded_path);
  r.decoded = gltf::read_document(r.decoded_path);
  return r;
}

// "errors E warnings W" of a validator log.
std::pair<int, int> counts(const std::string& log) {
  int e = -1, w = -1;
  size_t at = log.find(": errors ");
  if (at != std::string::npos) std::sscanf(log.c_str() + at, ": errors %d warnings %d", &e, &w);
  return {e, w};
}

// Both files pass the validator: no errors, and no warnings beyond those the input already had
// (RobotExpressive's skinned nodes are not roots, for one).
void expect_valid(const std::string& input, const RoundTrip& r) {
  std::string log;
  if (validate(input, &log, false) == -1) return;
  int input_warnings = counts(log).second;
  validate(r.compressed_path, &log, true);
  auto c = counts(log);
  EXPECT_EQ(c.first, 0) << log;
  EXPECT_LE(c.second, input_warnings) << log;
  validate(r.decoded_path, &log, false);
  c = counts(log);
  EXPECT_EQ(c.first, 0) << log;
  EXPECT_LE(c.second, input_warnings) << log;
}

// Every compressed primitive of the file within its bound, checked on what a viewer shows.
void expect_within_bounds(const std::string& input, const RoundTrip& r, double max_kg) {
  std::vector<gltf::SequencePrimitive> original = gltf::extract_sequences(gltf::read_document(input));
  std::vector<gltf::SequencePrimitive> from_compressed = container::read_sequences(r.compressed);
  std::vector<gltf::SequencePrimitive> from_decoded = gltf::extract_sequences(r.decoded);
  ASSERT_EQ(original.size(), r.encoded.primitives.size());
  ASSERT_EQ(from_compressed.size(), original.size());
  ASSERT_EQ(from_decoded.size(), original.size());
  for (size_t i = 0; i < original.size(); ++i) {
    const container::PrimitiveReport& p = r.encoded.primitives[i];
    ErrorMetrics a = compare_sequences(original[i].sequence, from_compressed[i].sequence);
    ErrorMetrics b = compare_sequences(original[i].sequence, from_decoded[i].sequence);
    // The reported bound holds as stated, binary32 rounding of what a viewer shows included.
    EXPECT_LE(a.max_abs, p.error_bound) << input << " primitive " << i;
    EXPECT_GE(p.error_bound, p.stream_error_bound);
    EXPECT_EQ(a.max_abs, b.max_abs);
    EXPECT_NEAR(a.kg, p.kg, 1e-9 + 1e-6 * p.kg);
    if (max_kg > 0) {
      EXPECT_LE(a.kg, max_kg);
    }
    // The same oriented triangles (edgebreaker may reorder them and rotate their corners).
    EXPECT_EQ(triangle_set(from_decoded[i].sequence.indices), triangle_set(original[i].sequence.indices));
    EXPECT_EQ(from_decoded[i].sequence.times, original[i].sequence.times);
  }
}

std::vector<std::string> bundled_samples() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(std::string(STRATA_SOURCE_DIR) + "/samples"))
    if (e.path().extension() == ".glb") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Container, BundledSamplesRoundTrip) {
  auto samples = bundled_samples();
  ASSERT_FALSE(samples.empty());
  for (const std::string& s : samples) {
    SCOPED_TRACE(s);
    container::ContainerOptions o;
    o.codec.bits = 10;
    o.codec.group_size = 16;
    RoundTrip r = round_trip(s, o, scratch(fs::path(s).stem().string()));
    EXPECT_TRUE(container::is_compressed(r.compressed));
    EXPECT_FALSE(container::is_compressed(r.decoded));
    expect_valid(s, r);
    expect_within_bounds(s, r, 0);
    // The weights animation went sparse and still plays the same frames.
    EXPECT_EQ(r.encoded.compacted_weight_accessors, 1);
    EXPECT_LT(r.encoded.weights_bytes_after * 4, r.encoded.weights_bytes_before);
    EXPECT_LT(fs::file_size(r.compressed_path), fs::file_size(s) / 3);
  }
}

TEST(Container, ErrorSearchMeetsTargetAndIsCoarse) {
  std::string s = std::string(STRATA_SOURCE_DIR) + "/samples/cloth.glb";
  container::ContainerOptions o;
  o.target_kg = 0.5;
  RoundTrip r = round_trip(s, o, scratch("cloth"));
  expect_within_bounds(s, r, 0.5);
  ASSERT_EQ(r.encoded.primitives.size(), 1u);
  const auto& p = r.encoded.primitives[0];
  EXPECT_GT(p.search_steps, 1);
  // Coarse: a step 3% larger would break the target (KG is close to it).
  EXPECT_GT(p.kg, 0.5 * 0.9);
}

TEST(Container, MaxLayerGivesACoarserValidMesh) {
  std::string s = std::string(STRATA_SOURCE_DIR) + "/samples/closed-deform.glb";
  container::ContainerOptions o;
  container::DecodeOptions d;
  d.max_layer = 1;
  RoundTrip r = round_trip(s, o, scratch("lod"), d);
  ASSERT_GE(r.encoded.primitives[0].layers, 2u);
  expect_valid(s, r);
  auto seq = gltf::extract_sequences(r.decoded);
  ASSERT_EQ(seq.size(), 1u);
  EXPECT_LT(seq[0].sequence.vertex_count, r.encoded.primitives[0].vertices);
  EXPECT_EQ(seq[0].sequence.frame_count(), r.encoded.primitives[0].frames);
  EXPECT_GT(seq[0].sequence.triangle_count(), 0u);
}

TEST(Container, NormalTargetsFollowTheDecodedPositions) {
  // closed-deform has NORMAL? If not, normals are simply not generated; check either way.
  std::string s = std::string(STRATA_SOURCE_DIR) + "/samples/uv-seam.glb";
  RoundTrip r = round_trip(s, {}, scratch("normals"));
  const json& prim = r.decoded.json["meshes"][0]["primitives"][0];
  bool has_normal = prim["attributes"].contains("NORMAL");
  for (const json& t : prim["targets"]) EXPECT_EQ(t.contains("NORMAL"), has_normal);
  container::DecodeOptions d;
  d.normals = false;
  gltf::Document plain = container::decode_document(r.compressed, d);
  for (const json& t : plain.json["meshes"][0]["primitives"][0]["targets"]) EXPECT_FALSE(t.contains("NORMAL"));
}

TEST(Container, TooManyUnreferencedVerticesIsRefusedClearly) {
  // One triangle over 20 vertices: Draco 1.5.5 cannot decode more than 3 points per face.
  MeshSequence s;
  s.vertex_count = 20;
  s.indices = {0, 1, 2};
  for (int f = 0; f < 3; ++f) {
    for (int v = 0; v < 20; ++v) s.positions.insert(s.positions.end(), {float(v), float(v % 3) + 0.1f * float(f), 0.0f});
    s.times.push_back(float(f) / 30.0f);
  }
  gltf::Document doc = gltf::make_sequence_document(s);
  doc.name = "seq.glb";
  try {
    container::encode_document(doc, {});
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("3 vertices per triangle"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unreferenced"), std::string::npos) << e.what();
  }
}

// A file may let two compressed primitives name the same POSITION and target accessors (another
// tool's output, or a hand edit). Decoding rewrites those accessors: each primitive must still show
// its own stream's frames, not the last one decoded.
TEST(Container, PrimitivesSharingAccessorsDecodeSeparately) {
  const MeshSequence a = synth::closed_surface(2, 4);
  MeshSequence b = a;
  for (float& x : b.positions) x = 2.0f * x + 0.5f;
  // Mesh 0 gets a second primitive: b's positions and deltas in accessors of its own.
  gltf::Document doc = gltf::make_sequence_document(a);
  doc.name = "two.glb";
  json second = doc.json["meshes"][0]["primitives"][0];
  const size_t per_frame = size_t(b.vertex_count) * 3;
  second["attributes"]["POSITION"] = gltf::add_float_accessor(doc, b.positions.data(), b.vertex_count, "VEC3", true, 34962);
  std::vector<float> delta(per_frame);
  for (size_t k = 1; k < b.frame_count(); ++k) {
    for (size_t i = 0; i < per_frame; ++i) delta[i] = b.positions[k * per_frame + i] - b.positions[i];
    second["targets"][k - 1]["POSITION"] = gltf::add_float_accessor(doc, delta.data(), b.vertex_count, "VEC3", true, 34962);
  }
  doc.json["meshes"][0]["primitives"].push_back(second);
  container::EncodeResult encoded = container::encode_document(doc, {});
  ASSERT_EQ(encoded.primitives.size(), 2u);

  // Make primitive 1 name primitive 0's POSITION and target accessors, as a sharing file would.
  gltf::Document shared = encoded.document;
  json& prims = shared.json["meshes"][0]["primitives"];
  prims[1]["attributes"]["POSITION"] = prims[0]["attributes"]["POSITION"];
  for (size_t t = 0; t < prims[1]["targets"].size(); ++t) prims[1]["targets"][t]["POSITION"] = prims[0]["targets"][t]["POSITION"];
  const std::string path = scratch("shared") + "/shared.glb";
  gltf::write_document(shared, path, container::write_options());

  std::vector<gltf::SequencePrimitive> decoded =
      gltf::extract_sequences(container::decode_document(gltf::read_document(path)));
  ASSERT_EQ(decoded.size(), 2u);
  const MeshSequence* expected[] = {&a, &b};
  for (size_t i = 0; i < 2; ++i) {
    ErrorMetrics e = compare_positions(expected[i]->positions.data(), decoded[i].sequence.positions.data(),
                                       a.vertex_count, a.frame_count());
    EXPECT_LE(e.max_abs, encoded.primitives[i].error_bound) << "primitive " << i;
  }
}

TEST(Container, VertexNormalsShareSeams) {
  // Two triangles of a flat square, the shared edge's vertices duplicated (a seam).
  float p[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, /* split copies: */ 0, 0, 0, 1, 1, 0, 0, 1, 0};
  uint32_t idx[] = {0, 1, 2, 3, 4, 5};
  std::vector<uint32_t> groups = container::position_groups(p, 6);
  EXPECT_EQ(groups[3], 0u);
  EXPECT_EQ(groups[4], 2u);
  float n[18];
  container::vertex_normals(p, 6, idx, 6, groups, n);
  for (int v = 0; v < 6; ++v) {
    EXPECT_FLOAT_EQ(n[v * 3 + 2], 1.0f);
    EXPECT_FLOAT_EQ(n[v * 3 + 0], 0.0f);
  }
}

// JSON of `a` and `b` equal apart from accessors, bufferViews, buffers, the declarations and the
// compressed primitives' attributes/indices/targets/extensions. Animation inputs and skins'
// inverse bind matrices compare by the accessor they name (its JSON without its bufferView):
// pruning the accessors the encoder stopped using renumbers the rest. Bounds compare as binary32
// (the encoder writes them with binary32's shortest digits) and only where the spec requires them
// (the encoder drops the inverse bind matrices' ones).
void expect_same_apart_from_geometry(json a, json b) {
  for (json* j : {&a, &b}) {
    auto resolve = [&](json& reference, bool bounds) {
      if (!reference.is_number_integer() || !j->contains("accessors")) return;
      json accessor = (*j)["accessors"].at(reference.get<size_t>());
      accessor.erase("bufferView");
      accessor.erase("byteOffset");
      for (const char* bound : {"min", "max"}) {
        if (!bounds) accessor.erase(bound);
        if (accessor.contains(bound))
          for (json& v : accessor[bound]) v = double(v.get<float>());
      }
      reference = accessor;
    };
    if (j->contains("animations"))
      for (json& an : (*j)["animations"])
        for (json& s : an["samplers"]) resolve(s["input"], true);
    if (j->contains("skins"))
      for (json& skin : (*j)["skins"])
        if (skin.contains("inverseBindMatrices")) resolve(skin["inverseBindMatrices"], false);
    for (const char* k : {"accessors", "bufferViews", "buffers", "extensionsUsed", "extensionsRequired"}) j->erase(k);
    if (j->contains("meshes"))
      for (json& m : (*j)["meshes"])
        for (json& p : m["primitives"])
          for (const char* k : {"attributes", "indices", "targets", "extensions"}) p.erase(k);
    if (j->contains("images"))  // a GLB embeds external images: uri becomes bufferView
      for (json& im : (*j)["images"])
        for (const char* k : {"uri", "bufferView", "mimeType"}) im.erase(k);
    if (j->contains("animations"))
      for (json& an : (*j)["animations"])
        for (json& s : an["samplers"]) {
          s.erase("output");  // a copy when the accessor was shared, quantized keyframes
          if (s.value("interpolation", "LINEAR") == "LINEAR") s.erase("interpolation");  // the default
        }
  }
  EXPECT_EQ(a.dump(1), b.dump(1));
}

void khronos_sample(const std::string& name, size_t min_primitives) {
  std::string path = std::string(STRATA_DATA_DIR) + "/gltf-samples/" + name;
  std::string file;
  if (fs::exists(path))
    for (const auto& e : fs::recursive_directory_iterator(path))
      if (e.path().extension() == ".glb" || e.path().extension() == ".gltf") {
        if (file.empty() || e.path().string() < file) file = e.path().string();
      }
  if (file.empty()) GTEST_SKIP() << name << " not in " << STRATA_DATA_DIR;
  container::ContainerOptions o;
  o.codec.bits = 14;
  RoundTrip r = round_trip(file, o, scratch(name));
  EXPECT_GE(r.encoded.primitives.size(), min_primitives);
  expect_valid(file, r);
  expect_within_bounds(file, r, 0);
  // Regenerated NORMAL targets wherever the primitive has normals.
  for (const auto& p : r.encoded.primitives) {
    const json& prim = r.decoded.json["meshes"][size_t(p.mesh)]["primitives"][size_t(p.primitive)];
    for (const json& t : prim["targets"]) EXPECT_EQ(t.contains("NORMAL"), prim["attributes"].contains("NORMAL"));
  }
  gltf::Document original = gltf::read_document(file);
  // Static attributes of the compressed primitives come back in glTF vertex order (through the
  // vertex map where edgebreaker coded them): exact, or within Draco's quantization.
  for (const auto& p : r.encoded.primitives) {
    const json& in = original.json["meshes"][size_t(p.mesh)]["primitives"][size_t(p.primitive)]["attributes"];
    const json& out = r.decoded.json["meshes"][size_t(p.mesh)]["primitives"][size_t(p.primitive)]["attributes"];
    for (auto it = in.begin(); it != in.end(); ++it) {
      if (it.key() == "POSITION") continue;
      SCOPED_TRACE(name + " " + it.key());
      std::vector<float> a = gltf::read_accessor_floats(original, it->get<int>());
      std::vector<float> b = gltf::read_accessor_floats(r.decoded, out[it.key()].get<int>());
      ASSERT_EQ(a.size(), b.size());
      bool quantized = it.key() == "NORMAL" || it.key().rfind("TEXCOORD_", 0) == 0 || it.key().rfind("COLOR_", 0) == 0;
      double lo = *std::min_element(a.begin(), a.end()), hi = *std::max_element(a.begin(), a.end());
      double tolerance = quantized ? 2e-3 * (1 + hi - lo) : 0;
      // Skin weights and tangents become normalized shorts (as KHR_mesh_quantization and gltfpack have them).
      if (it.key() == "WEIGHTS_0") tolerance = 0x1p-12;  // the largest takes the rounding, sums exact
      if (it.key() == "TANGENT") tolerance = 1.0 / 32767;
      for (size_t i = 0; i < a.size(); ++i) ASSERT_LE(std::fabs(double(a[i]) - double(b[i])), tolerance) << "value " << i;
    }
  }
  expect_same_apart_from_geometry(original.json, r.decoded.json);
  expect_same_apart_from_geometry(original.json, r.compressed.json);
}

TEST(Container, SkinPlusMorphRoundTrip) { khronos_sample("RobotExpressive", 1); }
TEST(Container, MultiPrimitiveRoundTrip) { khronos_sample("MorphPrimitivesTest", 2); }
TEST(Container, AnimatedMorphCubeRoundTrip) { khronos_sample("AnimatedMorphCube", 1); }
TEST(Container, MorphStressTestRoundTrip) { khronos_sample("MorphStressTest", 1); }

// Corrupting the compressed JSON: each case must be refused with a message naming the problem.
class Corrupt : public ::testing::Test {
 protected:
  void SetUp() override {
    gltf::Document doc = gltf::read_document(std::string(STRATA_SOURCE_DIR) + "/samples/cloth.glb");
    container::ContainerOptions o;
    o.layers.layer_count = 3;
    path_ = scratch("c") + "/c.glb";
    gltf::write_document(container::encode_document(doc, o).document, path_, container::write_options());
    doc_ = gltf::read_document(path_);
  }
  json& ext() { return doc_.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName]; }
  void expect_refused(const std::string& fragment) { test::expect_decode_refused(doc_, fragment); }
  std::string path_;
  gltf::Document doc_;
};

TEST_F(Corrupt, Intact) { EXPECT_NO_THROW(container::decode_document(doc_)); }
TEST_F(Corrupt, MissingLayer) {
  ext()["layers"].erase(ext()["layers"].size() - 1);
  expect_refused("layers");
}
TEST_F(Corrupt, LayerViewsSwapped) {
  std::swap(ext()["layers"][0], ext()["layers"][1]);
  expect_refused("bytes");
}
TEST_F(Corrupt, TruncatedHeaderView) {
  size_t v = ext()["header"].get<size_t>();
  doc_.json["bufferViews"][v]["byteLength"] = doc_.json["bufferViews"][v]["byteLength"].get<size_t>() - 4;
  expect_refused("header");
}
TEST_F(Corrupt, HeaderPointsAtALayer) {
  ext()["header"] = ext()["layers"][0];
  expect_refused("header");
}
TEST_F(Corrupt, BadBufferViewIndex) {
  ext()["layers"][0] = 100000;
  expect_refused("does not exist");
}
TEST_F(Corrupt, WrongFrameCount) {
  ext()["frameCount"] = 7;
  expect_refused("frameCount");
}
TEST_F(Corrupt, MissingTarget) {
  doc_.json["meshes"][0]["primitives"][0]["targets"].erase(0);
  expect_refused("morph targets");
}
TEST_F(Corrupt, ConnectivityDoesNotMatch) {
  // Other triangles (a valid index list of the same length) give another decomposition.
  json& prim = doc_.json["meshes"][0]["primitives"][0];
  std::vector<uint32_t> idx = gltf::read_indices(doc_, prim["indices"].get<int>());
  std::vector<uint32_t> fewer(idx.begin(), idx.begin() + std::ptrdiff_t(idx.size() / 2));
  prim["indices"] = gltf::add_index_accessor(doc_, fewer.data(), fewer.size());
  expect_refused("");
}
TEST_F(Corrupt, CorruptChunkBytes) {
  size_t v = ext()["layers"][0].get<size_t>();
  const json& view = doc_.json["bufferViews"][v];
  size_t off = view.value("byteOffset", size_t(0)), len = view["byteLength"].get<size_t>();
  for (size_t i = 0; i < len; ++i) doc_.buffers[0][off + i] = uint8_t(i * 37 + 11);
  // Either refused or decoded to something: never a crash or hang. (Random bytes rarely end like a
  // valid rANS chunk, but the requirement here is only: no crash.)
  try {
    container::decode_document(doc_);
  } catch (const Error&) {
  }
}
TEST_F(Corrupt, EncodingTwiceIsRefused) {
  try {
    container::encode_document(doc_, {});
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("already"), std::string::npos) << e.what();
  }
}

// The real sequences at KG 0.15: the targets of the issue (whole .glb, bpvf).
void real_sequence(const std::string& name, double max_bpvf) {
  std::string file = std::string(STRATA_DATA_DIR) + "/" + name;
  if (!fs::exists(file)) GTEST_SKIP() << file << " absent";
  container::ContainerOptions o;
  o.target_kg = 0.15;
  o.codec.group_size = 16;
  o.codec.threads = 2;
  RoundTrip r = round_trip(file, o, scratch(name));
  expect_valid(file, r);
  expect_within_bounds(file, r, 0.15);
  uint64_t vf = 0;
  for (const auto& p : r.encoded.primitives) vf += uint64_t(p.vertices) * p.frames;
  double bpvf = double(fs::file_size(r.compressed_path)) * 8 / double(vf);
  ::testing::Test::RecordProperty("bpvf", std::to_string(bpvf));
  std::printf("%s: %llu bytes, %.3f bpvf at KG %.4f\n", name.c_str(), (unsigned long long)fs::file_size(r.compressed_path),
              bpvf, r.encoded.primitives[0].kg);
  EXPECT_LE(bpvf, max_bpvf);
}

TEST(ContainerRealData, Chicken) { real_sequence("chicken.glb", 4.4); }
// The target for cow: 5.3 bpvf, one fifth of gltfpack -cc (measured 5.13, spec: Sizes).
TEST(ContainerRealData, Cow) { real_sequence("cow.glb", 5.3); }
// The other two sequences of the anchors (1.95 and 3.43 bpvf measured): the bound as stated on each.
TEST(ContainerRealData, Dance) { real_sequence("dance.glb", 2.1); }
TEST(ContainerRealData, HorseGallop) { real_sequence("horse-gallop.glb", 3.6); }

}  // namespace
}  // namespace strata
