// Accessor reading: quantized/normalized types, byteStride, sparse, no bufferView, non-indexed
// primitives, data: URIs and external buffers; and compressed input (Draco, meshopt).
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <gtest/gtest.h>
#include <meshoptimizer.h>

#include <cstring>
#include <fstream>

#include "common/error.h"
#include "gltf/gltf.h"
#include "gltf/internal.h"
#include "test_util.h"

namespace strata::gltf {
namespace {

using nlohmann::json;

// A document with one buffer holding `bytes` and one bufferView over all of it.
Document doc_with(const std::vector<uint8_t>& bytes, int stride = 0) {
  Document d;
  d.name = "test.gltf";
  d.json = {{"asset", {{"version", "2.0"}}}};
  add_buffer_view(d, bytes.data(), bytes.size(), 0);
  if (stride) d.json["bufferViews"][0]["byteStride"] = stride;
  return d;
}

template <class T>
std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
  std::vector<uint8_t> b(v.size() * sizeof(T));
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

TEST(Accessor, NormalizedAndIntegerTypes) {
  Document d = doc_with(bytes_of(std::vector<int16_t>{-32768, -32767, 0, 16384, 32767, 7}));
  d.json["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5122}, {"count", 2}, {"type", "VEC3"},
                                      {"normalized", true}},
                                     {{"bufferView", 0}, {"componentType", 5122}, {"count", 2}, {"type", "VEC3"}}});
  std::vector<float> n = read_accessor_floats(d, 0);
  ASSERT_EQ(n.size(), 6u);
  EXPECT_EQ(n[0], -1.0f);  // -32768 clamps to -1 (glTF: max(c / 32767, -1))
  EXPECT_EQ(n[1], -1.0f);
  EXPECT_EQ(n[2], 0.0f);
  EXPECT_EQ(n[3], 16384.0f / 32767.0f);
  EXPECT_EQ(n[4], 1.0f);
  std::vector<float> i = read_accessor_floats(d, 1);
  EXPECT_EQ(i[0], -32768.0f);
  EXPECT_EQ(i[5], 7.0f);

  Document u = doc_with({0, 255, 51, 128});
  u.json["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5121}, {"count", 1}, {"type", "VEC4"},
                                      {"normalized", true}},
                                     {{"bufferView", 0}, {"componentType", 5120}, {"count", 4}, {"type", "SCALAR"},
                                      {"normalized", true}}});
  std::vector<float> un = read_accessor_floats(u, 0);
  EXPECT_EQ(un[1], 1.0f);
  EXPECT_EQ(un[2], 51.0f / 255.0f);
  std::vector<float> sn = read_accessor_floats(u, 1);
  EXPECT_EQ(sn[1], -1.0f / 127.0f);  // 255 as int8 is -1
  EXPECT_EQ(sn[3], -1.0f);           // -128 clamps
}

TEST(Accessor, ByteStrideInterleaved) {
  // Two interleaved VEC3 floats per 24-byte vertex: position then normal.
  std::vector<float> v = {1, 2, 3, 9, 9, 9, 4, 5, 6, 8, 8, 8};
  Document d = doc_with(bytes_of(v), 24);
  d.json["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
                                     {{"bufferView", 0}, {"byteOffset", 12}, {"componentType", 5126}, {"count", 2},
                                      {"type", "VEC3"}}});
  EXPECT_EQ(read_accessor_floats(d, 0), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(read_accessor_floats(d, 1), (std::vector<float>{9, 9, 9, 8, 8, 8}));
}

TEST(Accessor, SparseAndNoBufferView) {
  // Base values 0..5 (SCALAR float), sparse replaces elements 1 and 4.
  std::vector<uint8_t> bytes = bytes_of(std::vector<float>{0, 1, 2, 3, 4, 5});
  std::vector<uint8_t> idx = bytes_of(std::vector<uint16_t>{1, 4});
  std::vector<uint8_t> val = bytes_of(std::vector<float>{10, 40});
  Document d = doc_with(bytes);
  add_buffer_view(d, idx.data(), idx.size(), 0);
  add_buffer_view(d, val.data(), val.size(), 0);
  json sparse = {{"count", 2},
                 {"indices", {{"bufferView", 1}, {"componentType", 5123}}},
                 {"values", {{"bufferView", 2}}}};
  d.json["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 6}, {"type", "SCALAR"},
                                      {"sparse", sparse}},
                                     {{"componentType", 5126}, {"count", 6}, {"type", "SCALAR"}, {"sparse", sparse}},
                                     {{"componentType", 5126}, {"count", 6}, {"type", "SCALAR"}}});
  EXPECT_EQ(read_accessor_floats(d, 0), (std::vector<float>{0, 10, 2, 3, 40, 5}));
  EXPECT_EQ(read_accessor_floats(d, 1), (std::vector<float>{0, 10, 0, 0, 40, 0}));
  EXPECT_EQ(read_accessor_floats(d, 2), (std::vector<float>(6, 0.0f)));
  // Sparse indices must increase.
  std::vector<uint8_t> bad = bytes_of(std::vector<uint16_t>{4, 1});
  std::memcpy(d.buffers[0].data() + d.json["bufferViews"][1]["byteOffset"].get<size_t>(), bad.data(), 4);
  EXPECT_THROW(read_accessor_floats(d, 0), Error);
}

TEST(Accessor, IndicesOfEveryType) {
  Document d = doc_with({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  d.json["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5121}, {"count", 3}, {"type", "SCALAR"}},
                                     {{"bufferView", 0}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}},
                                     {{"bufferView", 0}, {"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}},
                                     {{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}}});
  EXPECT_EQ(read_indices(d, 0), (std::vector<uint32_t>{1, 2, 3}));
  EXPECT_EQ(read_indices(d, 1), (std::vector<uint32_t>{0x0201, 0x0403, 0x0605}));
  EXPECT_EQ(read_indices(d, 2), (std::vector<uint32_t>{0x04030201, 0x08070605, 0x0c0b0a09}));
  EXPECT_THROW(read_indices(d, 3), Error);
}

// A quantized (KHR_mesh_quantization) non-indexed primitive with a short target: positions are
// read as their integer values, indices default to 0, 1, 2, ...
TEST(Accessor, QuantizedNonIndexedSequence) {
  // Element stride of a short VEC3 must be a multiple of 4 in a strided view; this one is tight.
  std::vector<int16_t> base = {0, 0, 0, 100, 0, 0, 0, 100, 0};
  std::vector<int8_t> delta = {0, 0, 1, 0, 0, 2, 0, 0, 3};
  std::vector<uint8_t> b = bytes_of(base);
  Document d = doc_with(b);
  std::vector<uint8_t> db = bytes_of(delta);
  add_buffer_view(d, db.data(), db.size(), 0);
  d.json["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5122}, {"count", 3}, {"type", "VEC3"}},
                                     {{"bufferView", 1}, {"componentType", 5120}, {"count", 3}, {"type", "VEC3"}}});
  d.json["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}},
                                                                 {"targets", json::array({{{"POSITION", 1}}})}}})}}});
  d.json["extensionsUsed"] = {"KHR_mesh_quantization"};
  d.json["extensionsRequired"] = {"KHR_mesh_quantization"};
  std::vector<SequencePrimitive> s = extract_sequences(d);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].sequence.indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(s[0].sequence.frame_count(), 2u);
  EXPECT_EQ(s[0].sequence.positions[3], 100.0f);
  EXPECT_EQ(s[0].sequence.frame(1)[2], 1.0f);
  EXPECT_EQ(s[0].sequence.frame(1)[8], 3.0f);
  EXPECT_FALSE(s[0].times_from_animation);
  EXPECT_EQ(s[0].sequence.times[1], 1.0f / 30.0f);
}

TEST(Accessor, DataUriAndExternalBuffers) {
  std::vector<float> v = {1.5f, -2.0f, 3.25f};
  std::string uri = "data:application/octet-stream;base64," +
                    detail::base64_encode(reinterpret_cast<const uint8_t*>(v.data()), 12);
  std::string dir = test::scratch_dir("external");
  std::ofstream(dir + "/my buffer.bin", std::ios::binary).write(reinterpret_cast<const char*>(v.data()), 12);
  json j = {{"asset", {{"version", "2.0"}}},
            {"buffers", json::array({{{"byteLength", 12}, {"uri", uri}}, {{"byteLength", 12}, {"uri", "my%20buffer.bin"}}})},
            {"bufferViews", json::array({{{"buffer", 0}, {"byteLength", 12}}, {{"buffer", 1}, {"byteLength", 12}}})},
            {"accessors", json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 1}, {"type", "VEC3"}},
                                       {{"bufferView", 1}, {"componentType", 5126}, {"count", 1}, {"type", "VEC3"}}})}};
  std::string text = j.dump();
  std::ofstream(dir + "/a.gltf") << text;
  Document d = read_document(dir + "/a.gltf");
  EXPECT_EQ(read_accessor_floats(d, 0), v);
  EXPECT_EQ(read_accessor_floats(d, 1), v);
}

// Draco-compressed input (sequential encoding keeps point order): decoded on read into plain
// accessors holding the original values, the extension removed from the document.
TEST(Compressed, DracoPrimitiveDecodesOnRead) {
  MeshSequence s = test::wave_grid(4, 3);
  uint32_t n = s.vertex_count;
  draco::Mesh mesh;
  mesh.set_num_points(n);
  draco::GeometryAttribute ga;
  ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  int att = mesh.AddAttribute(ga, true, n);
  for (uint32_t v = 0; v < n; ++v) mesh.attribute(att)->SetAttributeValue(draco::AttributeValueIndex(v), s.frame(0) + v * 3);
  for (size_t t = 0; t < s.triangle_count(); ++t)
    mesh.AddFace({draco::PointIndex(s.indices[t * 3]), draco::PointIndex(s.indices[t * 3 + 1]),
                  draco::PointIndex(s.indices[t * 3 + 2])});
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer encoded;
  ASSERT_TRUE(encoder.EncodeMeshToBuffer(mesh, &encoded).ok());

  // Start from a plain document of the sequence and swap its base and indices for Draco.
  Document d = make_sequence_document(s);
  int view = add_buffer_view(d, encoded.data(), encoded.size(), 0);
  json& prim = d.json["meshes"][0]["primitives"][0];
  for (int a : {prim["attributes"]["POSITION"].get<int>(), prim["indices"].get<int>()})
    d.json["accessors"][size_t(a)].erase("bufferView");
  prim["extensions"]["KHR_draco_mesh_compression"] = {{"bufferView", view},
                                                      {"attributes", {{"POSITION", mesh.attribute(att)->unique_id()}}}};
  d.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  d.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  std::string dir = test::scratch_dir("draco");
  write_document(d, dir + "/draco.glb");

  Document back = read_document(dir + "/draco.glb");
  EXPECT_EQ(back.decoded_extensions, (std::vector<std::string>{"KHR_draco_mesh_compression"}));
  EXPECT_FALSE(back.json.contains("extensionsRequired"));
  EXPECT_FALSE(back.json["meshes"][0]["primitives"][0].contains("extensions"));
  std::vector<SequencePrimitive> seqs = extract_sequences(back);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].sequence.indices, s.indices);
  std::vector<float> base(seqs[0].sequence.frame(0), seqs[0].sequence.frame(0) + n * 3);
  EXPECT_EQ(base, std::vector<float>(s.frame(0), s.frame(0) + n * 3));
  // Decoded output is plain glTF that the validator accepts.
  write_document(back, dir + "/plain.glb");
  std::string out;
  int rc = test::run_validator(dir + "/plain.glb", &out);
  if (rc != -1) {
    EXPECT_EQ(rc, 0) << out;
  }

  // Corrupt Draco bytes: a clear error, not a crash.
  Document bad = d;
  size_t offset = bad.json["bufferViews"][size_t(view)]["byteOffset"].get<size_t>();
  for (size_t i = 0; i < encoded.size(); i += 3) bad.buffers[0][offset + i] ^= 0x5a;
  write_document(bad, dir + "/bad.glb");
  try {
    read_document(dir + "/bad.glb");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("KHR_draco_mesh_compression"), std::string::npos) << e.what();
  }
}

// EXT_meshopt_compression input: ATTRIBUTES and TRIANGLES views decode into the fallback buffer.
TEST(Compressed, MeshoptBufferViewsDecodeOnRead) {
  MeshSequence s = test::wave_grid(5, 2);
  uint32_t n = s.vertex_count;
  std::vector<uint8_t> vbuf(meshopt_encodeVertexBufferBound(n, 12));
  vbuf.resize(meshopt_encodeVertexBuffer(vbuf.data(), vbuf.size(), s.frame(0), n, 12));
  std::vector<uint8_t> ibuf(meshopt_encodeIndexBufferBound(s.indices.size(), n));
  ibuf.resize(meshopt_encodeIndexBuffer(ibuf.data(), ibuf.size(), s.indices.data(), s.indices.size()));
  std::vector<uint8_t> compressed = vbuf;
  while (compressed.size() % 4) compressed.push_back(0);
  size_t ioff = compressed.size();
  compressed.insert(compressed.end(), ibuf.begin(), ibuf.end());
  size_t vbytes = size_t(n) * 12, ibytes = s.indices.size() * 4;
  json ext_v = {{"buffer", 0}, {"byteLength", vbuf.size()}, {"byteStride", 12}, {"count", n}, {"mode", "ATTRIBUTES"}};
  json ext_i = {{"buffer", 0}, {"byteOffset", ioff}, {"byteLength", ibuf.size()}, {"byteStride", 4},
                {"count", s.indices.size()}, {"mode", "TRIANGLES"}};
  json j = {
      {"asset", {{"version", "2.0"}}},
      {"extensionsUsed", {"EXT_meshopt_compression"}},
      {"extensionsRequired", {"EXT_meshopt_compression"}},
      {"buffers", json::array({{{"byteLength", compressed.size()},
                                {"uri", "data:application/octet-stream;base64," +
                                            detail::base64_encode(compressed.data(), compressed.size())}},
                               {{"byteLength", vbytes + ibytes},
                                {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}})},
      {"bufferViews", json::array({{{"buffer", 1}, {"byteLength", vbytes}, {"byteStride", 12},
                                    {"extensions", {{"EXT_meshopt_compression", ext_v}}}},
                                   {{"buffer", 1}, {"byteOffset", vbytes}, {"byteLength", ibytes},
                                    {"extensions", {{"EXT_meshopt_compression", ext_i}}}}})},
      {"accessors", json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}},
                                 {{"bufferView", 1}, {"componentType", 5125}, {"count", s.indices.size()},
                                  {"type", "SCALAR"}}})}};
  std::string text = j.dump();
  Document d = parse_document(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "", "meshopt.gltf");
  EXPECT_EQ(d.decoded_extensions, (std::vector<std::string>{"EXT_meshopt_compression"}));
  EXPECT_FALSE(d.json.contains("extensionsUsed"));
  EXPECT_EQ(read_accessor_floats(d, 0), std::vector<float>(s.frame(0), s.frame(0) + n * 3));
  // The meshopt index codec may rotate a triangle's corners (winding kept): compare up to rotation.
  std::vector<uint32_t> got = read_indices(d, 1);
  ASSERT_EQ(got.size(), s.indices.size());
  for (size_t t = 0; t < got.size(); t += 3) {
    const uint32_t* a = &got[t];
    const uint32_t* b = &s.indices[t];
    bool same = false;
    for (int r = 0; r < 3; ++r) same = same || (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]);
    EXPECT_TRUE(same) << "triangle " << t / 3;
  }

  // Truncated compressed data is reported, not decoded into garbage.
  j["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = vbuf.size() / 2;
  text = j.dump();
  EXPECT_THROW(parse_document(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "", "meshopt.gltf"), Error);
}

}  // namespace
}  // namespace strata::gltf
