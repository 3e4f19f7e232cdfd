// Welded vertices (spec/STRATA_morph_compression/README.md, "Welded vertices"): glTF vertices whose
// positions are bit-equal in every frame are one stream point. A triangle soup and a UV-seam mesh
// code fewer bytes than without welding at the same step, decode to every glTF vertex within the
// bound (also unreferenced ones), keep their per-vertex attributes; the weld map's bytes are the
// spec's, and malformed maps are refused with a clear error (the loader: tests/loader).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "common/error.h"
#include "documents.h"
#include "container/container.h"
#include "container/internal.h"
#include "gltf/gltf.h"
#include "metrics/metrics.h"
#include "synth/synth.h"

namespace strata {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string scratch_file(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/container/" + info->test_suite_name() + "." +
                          info->name();
  fs::create_directories(dir);
  return dir + "/" + name;
}

// Every triangle with three vertices of its own (index list 0..3T-1), as some exporters write:
// each position is split once per triangle around it.
MeshSequence triangle_soup(const MeshSequence& s) {
  MeshSequence soup;
  soup.times = s.times;
  soup.vertex_count = uint32_t(s.indices.size());
  for (uint32_t i = 0; i < soup.vertex_count; ++i) soup.indices.push_back(i);
  for (size_t f = 0; f < s.frame_count(); ++f)
    for (uint32_t i : s.indices) soup.positions.insert(soup.positions.end(), s.frame(f) + i * 3, s.frame(f) + i * 3 + 3);
  return soup;
}

struct Coded {
  container::PrimitiveReport report;
  uint64_t file_bytes = 0;
  gltf::Document compressed;  // read back
  std::string path;
};

Coded code(const gltf::Document& doc, bool weld, const std::string& name) {
  container::ContainerOptions o;
  o.codec.step = 0.002;
  o.weld = weld;
  container::EncodeResult r = container::encode_document(doc, o);
  Coded c;
  c.report = r.primitives.at(0);
  c.path = scratch_file(name);
  gltf::write_document(r.document, c.path, container::write_options());
  c.file_bytes = fs::file_size(c.path);
  c.compressed = gltf::read_document(c.path);
  return c;
}

const json& extension_of(const gltf::Document& doc) {
  return doc.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName];
}

// The decoded document has every glTF vertex, each within the stream's bound of its original
// position in every frame (plus a float rounding of base + delta), and the same per-vertex UVs
// (up to Draco's 14-bit quantization).
void expect_every_vertex_back(const MeshSequence& original, const std::vector<float>& uv, const Coded& c) {
  const gltf::Document decoded = container::decode_document(c.compressed);
  const auto sequences = gltf::extract_sequences(decoded);
  ASSERT_EQ(sequences.size(), 1u);
  const MeshSequence& d = sequences[0].sequence;
  ASSERT_EQ(d.vertex_count, original.vertex_count);
  ASSERT_EQ(d.frame_count(), original.frame_count());
  const ErrorMetrics m = compare_sequences(original, d);
  EXPECT_LE(m.max_abs, c.report.error_bound) << "some glTF vertex is off its trajectory";
  EXPECT_NEAR(m.kg, c.report.kg, 1e-5 * c.report.kg) << "the encoder measured the error on the glTF vertices";
  const json& prim = decoded.json["meshes"][0]["primitives"][0];
  const std::vector<float> got = gltf::read_accessor_floats(decoded, prim["attributes"]["TEXCOORD_0"].get<int>());
  ASSERT_EQ(got.size(), uv.size());
  for (size_t i = 0; i < uv.size(); ++i) ASSERT_NEAR(got[i], uv[i], 1e-4) << "TEXCOORD_0 of vertex " << i / 2;
}

TEST(Weld, TriangleSoupCodesItsSurfaceOnce) {
  const MeshSequence surface = synth::closed_surface(2, 24);  // 162 positions, 320 triangles
  const MeshSequence soup = triangle_soup(surface);            // 960 vertices
  std::vector<float> uv;
  const gltf::Document doc = test::with_texcoords(soup, &uv);
  const Coded welded = code(doc, true, "welded.glb");
  const Coded split = code(doc, false, "split.glb");
  EXPECT_EQ(welded.report.vertices, 960u);
  EXPECT_EQ(welded.report.points, 162u);
  EXPECT_TRUE(extension_of(welded.compressed).contains("weldMap"));
  EXPECT_EQ(extension_of(welded.compressed)["vertexCount"], 162);
  // The layers see the closed surface, not 320 isolated triangles.
  EXPECT_GE(welded.report.layers, 3u);
  EXPECT_EQ(split.report.layers, 1u);
  // The same step, so the same error bound; far fewer bytes.
  EXPECT_EQ(welded.report.stream_error_bound, split.report.stream_error_bound);
  EXPECT_LT(welded.file_bytes * 2, split.file_bytes) << welded.file_bytes << " vs " << split.file_bytes;
  expect_every_vertex_back(soup, uv, welded);
  expect_every_vertex_back(soup, uv, split);
}

// The UV-seam cylinder with two vertices no triangle uses: one a copy of vertex 5's trajectory,
// one with a trajectory of its own.
MeshSequence seam_with_unreferenced_vertices() {
  MeshSequence s = synth::uv_seam_cylinder(24, 10, 20);
  const uint32_t V = s.vertex_count;
  MeshSequence out = s;
  out.vertex_count = V + 2;
  out.positions.clear();
  for (size_t f = 0; f < s.frame_count(); ++f) {
    const float* p = s.frame(f);
    out.positions.insert(out.positions.end(), p, p + size_t(V) * 3);
    out.positions.insert(out.positions.end(), p + 5 * 3, p + 5 * 3 + 3);
    out.positions.insert(out.positions.end(), {2.0f + 0.01f * float(f), -1.0f, 0.5f});
  }
  return out;
}

TEST(Weld, UvSeamCopiesAndUnreferencedVerticesComeBack) {
  const MeshSequence seam = seam_with_unreferenced_vertices();
  std::vector<float> uv;
  const gltf::Document doc = test::with_texcoords(seam, &uv);
  const Coded welded = code(doc, true, "welded.glb");
  const Coded split = code(doc, false, "split.glb");
  // 10 seam copies and the copy of vertex 5 are welded; the lone vertex is a point of its own.
  EXPECT_EQ(welded.report.vertices, 25u * 10u + 2u);
  EXPECT_EQ(welded.report.points, 24u * 10u + 1u);
  EXPECT_EQ(welded.report.stream_error_bound, split.report.stream_error_bound);
  EXPECT_LT(welded.file_bytes, split.file_bytes) << welded.file_bytes << " vs " << split.file_bytes;
  expect_every_vertex_back(seam, uv, welded);

  // Layers 1..2: each kept glTF vertex at its point's position; the LOD triangles use the
  // points' first vertices.
  container::DecodeOptions coarse;
  coarse.max_layer = 2;
  const gltf::Document lod = container::decode_document(welded.compressed, coarse);
  const auto sequences = gltf::extract_sequences(lod);
  ASSERT_EQ(sequences.size(), 1u);
  EXPECT_LT(sequences[0].sequence.vertex_count, seam.vertex_count);
  EXPECT_GT(sequences[0].sequence.triangle_count(), 0u);
}

TEST(Weld, PrimitivesWithoutCopiesAreCodedAsBefore) {
  // No copies: no weldMap, and the same bytes as with welding off.
  const MeshSequence s = synth::cloth_sheet(10, 12);
  std::vector<float> uv;
  const gltf::Document doc = test::with_texcoords(s, &uv);
  const Coded on = code(doc, true, "on.glb");
  const Coded off = code(doc, false, "off.glb");
  EXPECT_FALSE(extension_of(on.compressed).contains("weldMap"));
  EXPECT_EQ(on.report.points, on.report.vertices);
  std::FILE* a = std::fopen(on.path.c_str(), "rb");
  std::FILE* b = std::fopen(off.path.c_str(), "rb");
  ASSERT_TRUE(a && b);
  std::vector<char> x(on.file_bytes), y(off.file_bytes);
  ASSERT_EQ(std::fread(x.data(), 1, x.size(), a), x.size());
  ASSERT_EQ(std::fread(y.data(), 1, y.size(), b), y.size());
  std::fclose(a);
  std::fclose(b);
  EXPECT_EQ(x, y);
}

TEST(Weld, AStrayCopyKeepsTheCopyTable) {
  // One copy among 122 vertices: the map (16 + 1 bytes) would cost more than the copy table's
  // 8 bytes, so the primitive is coded as without welding.
  MeshSequence s = synth::cloth_sheet(10, 12);
  MeshSequence copy = s;
  copy.vertex_count = s.vertex_count + 1;
  copy.positions.clear();
  for (size_t f = 0; f < s.frame_count(); ++f) {
    copy.positions.insert(copy.positions.end(), s.frame(f), s.frame(f) + size_t(s.vertex_count) * 3);
    copy.positions.insert(copy.positions.end(), s.frame(f) + 3 * 3, s.frame(f) + 3 * 3 + 3);
  }
  std::vector<float> uv;
  const Coded c = code(test::with_texcoords(copy, &uv), true, "stray.glb");
  EXPECT_FALSE(extension_of(c.compressed).contains("weldMap"));
  EXPECT_EQ(c.report.points, c.report.vertices);
  expect_every_vertex_back(copy, uv, c);
}

TEST(Weld, MapBytesAreTheSpecs) {
  // 10 vertices; 3 and 4 copy vertices 0 and 2, 9 copies vertex 8 (point 6). A vertex equal to
  // another in frame 0 only (7 vs 1), and -0 against +0 (6 vs 5), are not welded.
  MeshSequence s;
  s.vertex_count = 10;
  s.indices = {0, 1, 2};
  const float frame0[10][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0, 1, 0},
                               {0, 0, 2}, {-0.0f, 0, 2}, {1, 0, 0}, {3, 3, 3}, {3, 3, 3}};
  for (int f = 0; f < 2; ++f) {
    for (uint32_t v = 0; v < 10; ++v) {
      float p[3] = {frame0[v][0], frame0[v][1], frame0[v][2]};
      if (f == 1 && v == 7) p[2] = 1;
      s.positions.insert(s.positions.end(), p, p + 3);
    }
    s.times.push_back(float(f) / 30);
  }
  const container::detail::Weld w = container::detail::weld_trajectories(s);
  EXPECT_EQ(w.point_count, 7u);
  EXPECT_EQ(w.point_of_vertex, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 5, 6, 6}));
  EXPECT_EQ(w.vertex_of_point, (std::vector<uint32_t>{0, 1, 2, 5, 6, 7, 8}));
  const std::vector<uint8_t> bytes = container::detail::weld_map_bytes(w);
  // The same bytes tests/web/node_vertex_map.mjs parses in the browser's parser.
  // Copies 3, 4, 9 of points 0, 2, 6: 2, 0 and 0 back from the newest point before each.
  EXPECT_EQ(bytes, (std::vector<uint8_t>{0b00011000, 0b10, 2, 0, 0}));
  const container::detail::Weld back = container::detail::parse_weld_map(bytes.data(), bytes.size(), 10, 7, "map");
  EXPECT_EQ(back.point_of_vertex, w.point_of_vertex);
  EXPECT_EQ(back.vertex_of_point, w.vertex_of_point);
}

// A welded file whose weld map or counts are then damaged: decode_document refuses it with a
// message, never a crash or a wrong mesh.
class CorruptWeld : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<float> uv;
    const gltf::Document doc = test::with_texcoords(seam_with_unreferenced_vertices(), &uv);
    doc_ = code(doc, true, "welded.glb").compressed;
    ASSERT_TRUE(ext().contains("weldMap"));
  }
  json& ext() { return doc_.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName]; }
  json& map_view() { return doc_.json["bufferViews"][ext()["weldMap"].get<size_t>()]; }
  uint8_t* map_bytes() {
    json& v = map_view();
    return doc_.buffers[v["buffer"].get<size_t>()].data() + v.value("byteOffset", size_t(0));
  }
  void expect_refused(const std::string& fragment) { test::expect_decode_refused(doc_, fragment); }
  gltf::Document doc_;
};

TEST_F(CorruptWeld, Intact) { EXPECT_NO_THROW(container::decode_document(doc_)); }
TEST_F(CorruptWeld, BadBufferViewIndex) {
  ext()["weldMap"] = 100000;
  expect_refused("weldMap");
}
TEST_F(CorruptWeld, ShortMap) {
  map_view()["byteLength"] = map_view()["byteLength"].get<size_t>() - 1;
  expect_refused("ends inside the entry");
}
TEST_F(CorruptWeld, CopyOfAPointBeforeTheFirst) {
  // The first copy (vertex 24: 24 points start before it) made 100 points back.
  const size_t mask = (252 + 7) / 8;
  map_bytes()[mask] = 100;
  expect_refused("points start before it");
}
TEST_F(CorruptWeld, EntryNotInItsShortestForm) {
  const size_t mask = (252 + 7) / 8;
  map_bytes()[mask] |= 0x80;  // continued by the next entry's byte, 0 (vertex 49: 0 back)
  expect_refused("weldMap");
}
TEST_F(CorruptWeld, VertexZeroMarkedAsCopy) {
  map_bytes()[0] |= 1;
  expect_refused("weldMap");
}
TEST_F(CorruptWeld, PositionCountDisagrees) {
  // One vertex fewer in POSITION than the map marks: the bits no longer add up.
  const size_t position = doc_.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>();
  doc_.json["accessors"][position]["count"] = doc_.json["accessors"][position]["count"].get<size_t>() - 9;
  expect_refused("weldMap");
}
TEST_F(CorruptWeld, MapRemoved) {
  ext().erase("weldMap");
  expect_refused("no weldMap");
}

}  // namespace
}  // namespace strata
