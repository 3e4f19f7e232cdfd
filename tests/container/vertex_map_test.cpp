// Edgebreaker with a vertex map (spec/STRATA_morph_compression/README.md, "Vertex map"): the
// decoder rebuilds the glTF numbering exactly, even where Draco split non-manifold vertices into
// several points; static attributes come back in glTF order; primitives edgebreaker cannot give
// back exactly fall back to sequential; malformed maps are refused with a clear error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "common/error.h"
#include "documents.h"
#include "container/container.h"
#include "gltf/draco_decode.h"
#include "gltf/gltf.h"
#include "mesh/topology.h"
#include "metrics/metrics.h"
#include "synth/synth.h"

namespace strata {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/container/" + info->test_suite_name() + "." +
                    info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Triangles in mesh/topology's canonical form (each rotated to its smallest index, orientation
// kept, then sorted): equal exactly when the oriented triangle multisets are.
std::vector<uint32_t> triangle_set(std::vector<uint32_t> indices) {
  canonicalize_triangles(indices);
  return indices;
}

// Two icospheres touching at one vertex (a non-manifold vertex: two fans) plus a fin triangle on an
// edge of the first (a non-manifold edge: three faces), so Draco's edgebreaker must split points.
MeshSequence non_manifold_sequence(int frames) {
  MeshSequence a = synth::closed_surface(2, frames);
  const uint32_t V = a.vertex_count;
  MeshSequence s;
  s.vertex_count = 2 * V - 1 + 1;
  s.times = a.times;
  auto b_vertex = [V](uint32_t v) { return v == 0 ? 0u : V + v - 1; };
  s.indices = a.indices;
  // The second sphere: point reflection of the first through vertex 0, with reversed triangles so
  // it stays outward-oriented.
  for (size_t f = 0; f < a.indices.size(); f += 3)
    s.indices.insert(s.indices.end(), {b_vertex(a.indices[f]), b_vertex(a.indices[f + 2]), b_vertex(a.indices[f + 1])});
  const uint32_t fin = 2 * V - 1;
  const uint32_t e0 = a.indices[0], e1 = a.indices[1];
  s.indices.insert(s.indices.end(), {e0, e1, fin});
  for (int k = 0; k < frames; ++k) {
    const float* p = &a.positions[size_t(k) * V * 3];
    for (uint32_t v = 0; v < V; ++v) s.positions.insert(s.positions.end(), {p[v * 3], p[v * 3 + 1], p[v * 3 + 2]});
    for (uint32_t v = 1; v < V; ++v)
      for (int c = 0; c < 3; ++c) s.positions.push_back(2 * p[c] - p[v * 3 + size_t(c)]);
    for (int c = 0; c < 3; ++c) s.positions.push_back(0.5f * (p[e0 * 3 + size_t(c)] + p[e1 * 3 + size_t(c)]) + 0.3f);
  }
  return s;
}

using test::with_texcoords;

struct Coded {
  container::EncodeResult encoded;
  std::string path;
  gltf::Document compressed;  // read back (Draco decoded through the vertex map)
  gltf::Document decoded;     // decode_document of that
};

Coded code(const gltf::Document& doc, const std::string& dir, bool edgebreaker = true) {
  Coded c;
  container::ContainerOptions o;
  o.codec.bits = 12;
  o.edgebreaker = edgebreaker;
  c.encoded = container::encode_document(doc, o);
  c.path = dir + "/compressed.glb";
  gltf::write_document(c.encoded.document, c.path, container::write_options());
  c.compressed = gltf::read_document(c.path);
  c.decoded = container::decode_document(c.compressed);
  return c;
}

// The Draco bytes of primitive 0 as written.
std::unique_ptr<draco::Mesh> written_draco(const Coded& c) {
  const gltf::Document& d = c.encoded.document;
  const json& ext = d.json["meshes"][0]["primitives"][0]["extensions"][container::kDracoName];
  const json& view = d.json["bufferViews"][ext["bufferView"].get<size_t>()];
  const auto& buffer = d.buffers[view["buffer"].get<size_t>()];
  return gltf::decode_draco_mesh(buffer.data() + view.value("byteOffset", size_t(0)), view["byteLength"].get<size_t>(),
                                 1u << 20, "test");
}

void expect_same_primitive(const MeshSequence& s, const std::vector<float>& uv, const Coded& c) {
  ASSERT_EQ(c.encoded.primitives.size(), 1u);
  const auto seqs = gltf::extract_sequences(c.decoded);
  ASSERT_EQ(seqs.size(), 1u);
  const MeshSequence& d = seqs[0].sequence;
  ASSERT_EQ(d.vertex_count, s.vertex_count);
  EXPECT_EQ(triangle_set(d.indices), triangle_set(s.indices));
  ErrorMetrics m = compare_sequences(s, d);
  EXPECT_LE(m.max_abs, c.encoded.primitives[0].error_bound);
  // TEXCOORD_0 in glTF order, within Draco's 14-bit quantization.
  const json& prim = c.decoded.json["meshes"][0]["primitives"][0];
  std::vector<float> got = gltf::read_accessor_floats(c.decoded, prim["attributes"]["TEXCOORD_0"].get<int>());
  ASSERT_EQ(got.size(), uv.size());
  for (size_t i = 0; i < uv.size(); ++i) ASSERT_NEAR(got[i], uv[i], 1.0 / 8000) << "value " << i;
}

TEST(VertexMap, NonManifoldMeshRoundTripsInGltfNumbering) {
  MeshSequence s = non_manifold_sequence(6);
  std::vector<float> uv;
  gltf::Document doc = with_texcoords(s, &uv);
  Coded c = code(doc, scratch_dir());
  ASSERT_EQ(c.encoded.primitives.size(), 1u);
  const auto& report = c.encoded.primitives[0];
  EXPECT_TRUE(report.edgebreaker);
  EXPECT_LT(report.draco_bytes, report.draco_sequential_bytes);
  const json& ext = c.encoded.document.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName];
  ASSERT_TRUE(ext.contains("dracoVertexMap"));
  // Draco split the non-manifold vertex and edge: more points than glTF vertices.
  std::unique_ptr<draco::Mesh> mesh = written_draco(c);
  EXPECT_GT(mesh->num_points(), s.vertex_count);
  std::vector<uint32_t> map = gltf::draco_point_vertices(*mesh, ext["dracoVertexMap"].get<uint32_t>(), s.vertex_count, "t");
  std::vector<int> points_of(s.vertex_count, 0);
  for (uint32_t v : map) ++points_of[v];
  EXPECT_GE(*std::max_element(points_of.begin(), points_of.end()), 2);
  expect_same_primitive(s, uv, c);
  // The reader recorded the Draco bytes and the map.
  ASSERT_EQ(c.compressed.draco_primitives.size(), 1u);
  EXPECT_TRUE(c.compressed.draco_primitives[0].vertex_map);
  EXPECT_EQ(c.compressed.draco_primitives[0].bytes, report.draco_bytes);
}

TEST(VertexMap, ManifoldMeshWithSeamUsesEdgebreaker) {
  MeshSequence s = synth::uv_seam_cylinder(24, 10, 5);
  std::vector<float> uv;
  gltf::Document doc = with_texcoords(s, &uv);
  Coded c = code(doc, scratch_dir());
  EXPECT_TRUE(c.encoded.primitives[0].edgebreaker);
  expect_same_primitive(s, uv, c);
  // --sequential gives the same decoded geometry, in the input's triangle order.
  Coded q = code(doc, scratch_dir(), false);
  EXPECT_FALSE(q.encoded.primitives[0].edgebreaker);
  EXPECT_FALSE(q.encoded.document.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName].contains(
      "dracoVertexMap"));
  expect_same_primitive(s, uv, q);
  EXPECT_EQ(gltf::extract_sequences(q.decoded)[0].sequence.indices, s.indices);
  EXPECT_EQ(gltf::extract_sequences(q.decoded)[0].sequence.positions,
            gltf::extract_sequences(c.decoded)[0].sequence.positions);
}

TEST(VertexMap, DegenerateTriangleFallsBackToSequential) {
  // Draco's edgebreaker drops a triangle with a repeated vertex: not exact, so sequential.
  MeshSequence s = synth::closed_surface(2, 4);
  s.indices.insert(s.indices.end(), {3, 3, 7});
  std::vector<float> uv;
  Coded c = code(with_texcoords(s, &uv), scratch_dir());
  EXPECT_FALSE(c.encoded.primitives[0].edgebreaker);
  EXPECT_EQ(gltf::extract_sequences(c.decoded)[0].sequence.indices, s.indices);
  expect_same_primitive(s, uv, c);
}

TEST(VertexMap, UnreferencedVertexFallsBackToSequential) {
  // Edgebreaker drops the isolated vertex: no point would map to it.
  MeshSequence s = synth::components(1, 4, true);
  std::vector<float> uv;
  Coded c = code(with_texcoords(s, &uv), scratch_dir());
  EXPECT_FALSE(c.encoded.primitives[0].edgebreaker);
  expect_same_primitive(s, uv, c);
}

// The GLB's JSON chunk edited, the BIN chunk kept (the reader decodes Draco on parse).
std::vector<uint8_t> edit_glb(const std::string& path, const std::function<void(json&)>& edit) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, &glb[at], 4);
    return v;
  };
  uint32_t json_length = u32(12);
  json root = json::parse(glb.begin() + 20, glb.begin() + 20 + json_length);
  edit(root);
  std::string text = root.dump();
  while (text.size() % 4) text += ' ';
  std::vector<uint8_t> out(glb.begin(), glb.begin() + 12);
  auto put = [&](uint32_t v) {
    uint8_t b[4];
    std::memcpy(b, &v, 4);
    out.insert(out.end(), b, b + 4);
  };
  put(uint32_t(text.size()));
  put(0x4E4F534Au);
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), glb.begin() + 20 + json_length, glb.end());
  uint32_t total = uint32_t(out.size());
  std::memcpy(&out[8], &total, 4);
  return out;
}

class MalformedMap : public ::testing::Test {
 protected:
  void SetUp() override {
    MeshSequence s = non_manifold_sequence(4);
    std::vector<float> uv;
    Coded c = code(with_texcoords(s, &uv), scratch_dir());
    ASSERT_TRUE(c.encoded.primitives[0].edgebreaker);
    path_ = c.path;
    vertices_ = s.vertex_count;
  }
  json& strata(json& root) { return root["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName]; }
  json& position(json& root) {
    return root["accessors"][root["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>()];
  }
  void expect_refused(const std::function<void(json&)>& edit, const std::string& fragment) {
    std::vector<uint8_t> bytes = edit_glb(path_, edit);
    try {
      gltf::Document d = gltf::parse_document(bytes.data(), bytes.size(), "", "bad.glb");
      container::decode_document(d);
      ADD_FAILURE() << "accepted; expected an error containing '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
  std::string path_;
  uint32_t vertices_ = 0;
};

TEST_F(MalformedMap, IntactFileDecodes) {
  std::vector<uint8_t> bytes = edit_glb(path_, [](json&) {});
  gltf::Document d = gltf::parse_document(bytes.data(), bytes.size(), "", "ok.glb");
  EXPECT_NO_THROW(container::decode_document(d));
}
TEST_F(MalformedMap, NoSuchAttribute) {
  expect_refused([&](json& r) { strata(r)["dracoVertexMap"] = 77; }, "no Draco attribute with id 77");
}
TEST_F(MalformedMap, NotAnId) {
  expect_refused([&](json& r) { strata(r)["dracoVertexMap"] = "POSITION"; }, "must be a Draco attribute id");
}
TEST_F(MalformedMap, MapIsNotAnIntegerAttribute) {
  // The TEXCOORD_0 attribute (two floats per point) named as the map.
  expect_refused(
      [&](json& r) {
        strata(r)["dracoVertexMap"] =
            r["meshes"][0]["primitives"][0]["extensions"][container::kDracoName]["attributes"]["TEXCOORD_0"];
      },
      "one unsigned integer per point");
}
TEST_F(MalformedMap, IndexOutOfRange) {
  // One vertex fewer in the accessors: the last vertex's points map out of range.
  expect_refused(
      [&](json& r) {
        position(r)["count"] = vertices_ - 1;
      },
      "maps to vertex " + std::to_string(vertices_ - 1));
}
TEST_F(MalformedMap, MissingVertex) {
  expect_refused([&](json& r) { position(r)["count"] = vertices_ + 1; },
                 "no Draco point maps to vertex " + std::to_string(vertices_));
}

TEST_F(MalformedMap, HugeVertexCountIsRefusedBeforeAllocating) {
  expect_refused([&](json& r) { position(r)["count"] = 4000000000u; }, "Draco points: some vertex has no point");
}

TEST(VertexMapGather, PointsOfOneVertexMustAgree) {
  // Points 0 and 2 are both vertex 1.
  std::vector<uint32_t> point_vertex = {1, 0, 1};
  std::vector<uint8_t> same = {5, 6, 5}, differ = {5, 6, 9};
  EXPECT_EQ(gltf::points_to_vertices(same, 1, point_vertex, 2, "t"), (std::vector<uint8_t>{6, 5}));
  try {
    gltf::points_to_vertices(differ, 1, point_vertex, 2, "t");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 1 carry different values"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace strata
