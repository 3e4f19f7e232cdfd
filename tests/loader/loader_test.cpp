// The public loader (strata.h / strata_c.h) on a compressed sample: the same frames as the
// container decoder, layers 1..l, deltas, external buffers through the callback, errors as
// values on bad input, two decoders in two threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "container/container.h"
#include "gltf/gltf.h"
#include "strata/strata.h"
#include "strata/strata_c.h"
#include "synth/synth.h"

namespace strata {
namespace {
namespace fs = std::filesystem;

std::vector<uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class Loader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::string(STRATA_BINARY_DIR) + "/test-scratch/loader/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    gltf::Document doc = gltf::read_document(std::string(STRATA_SOURCE_DIR) + "/samples/uv-seam.glb");
    container::ContainerOptions o;
    o.layers.layer_count = 4;
    o.codec.group_size = 4;
    o.codec.keyframe_interval = 20;
    gltf::write_document(container::encode_document(doc, o).document, dir_ + "/c.glb", container::write_options());
    gltf::write_document(container::encode_document(doc, o).document, dir_ + "/c.gltf", container::write_options());
    bytes_ = slurp(dir_ + "/c.glb");
    compressed_ = gltf::read_document(dir_ + "/c.glb");
    reference_ = gltf::extract_sequences(container::decode_document(compressed_))[0].sequence;
    // What the stream decodes (the reference above is base + delta, exact except for rare roundings).
    ASSERT_TRUE(File::open(bytes_.data(), bytes_.size(), BufferLoader(), &file_).ok);
  }
  std::string dir_;
  std::vector<uint8_t> bytes_;
  gltf::Document compressed_;
  MeshSequence reference_;
  File file_;
};

TEST_F(Loader, ListsThePrimitive) {
  ASSERT_EQ(file_.primitive_count(), 1u);
  const PrimitiveInfo& p = file_.primitive(0);
  EXPECT_EQ(p.vertex_count, reference_.vertex_count);
  EXPECT_EQ(p.frame_count, reference_.frame_count());
  EXPECT_EQ(p.triangle_count, reference_.triangle_count());
  EXPECT_EQ(p.layer_count, 4u);
  EXPECT_EQ(p.layer_vertex_counts.size(), 4u);
  EXPECT_EQ(p.times, reference_.times);
  EXPECT_GT(p.step, 0);
  // uv-seam's seam copies are welded (spec: "Welded vertices"), so every test of this fixture
  // decodes a weld map: the stream codes fewer points than the glTF vertices it gives back.
  const nlohmann::json& ext = compressed_.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName];
  ASSERT_TRUE(ext.contains("weldMap"));
  EXPECT_LT(ext["vertexCount"].get<uint32_t>(), p.vertex_count);
  uint32_t vertices = 0;
  for (uint32_t n : p.layer_vertex_counts) vertices += n;
  EXPECT_EQ(vertices, p.vertex_count) << "layer_vertex_counts count glTF vertices";
}

TEST(LoaderWeld, MalformedWeldMapIsAStatus) {
  // Vertex 0 marked as a copy: the map no longer matches the stream's points.
  gltf::Document doc = gltf::read_document(std::string(STRATA_SOURCE_DIR) + "/samples/uv-seam.glb");
  gltf::Document coded = container::encode_document(doc, {}).document;
  const nlohmann::json& ext = coded.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName];
  const nlohmann::json& view = coded.json["bufferViews"][ext.at("weldMap").get<size_t>()];
  coded.buffers[view["buffer"].get<size_t>()][view.value("byteOffset", size_t(0))] |= 1;
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/loader/LoaderWeld";
  fs::create_directories(dir);
  gltf::write_document(coded, dir + "/bad.glb", container::write_options());
  const std::vector<uint8_t> bytes = slurp(dir + "/bad.glb");
  File file;
  const Status s = File::open(bytes.data(), bytes.size(), BufferLoader(), &file);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("weldMap"), std::string::npos) << s.message;
}

TEST_F(Loader, SequentialFramesMatchTheContainerDecoder) {
  StaticMesh m;
  ASSERT_TRUE(file_.decode_static(0, 0, &m).ok);
  EXPECT_EQ(m.indices, reference_.indices);
  EXPECT_TRUE(m.original_vertex.empty());
  FrameDecoder d;
  ASSERT_TRUE(d.open(file_, 0).ok);
  ASSERT_EQ(d.vertex_count(), reference_.vertex_count);
  std::vector<float> frame(size_t(d.vertex_count()) * 3);
  uint32_t expected = 0;
  for (;;) {
    uint32_t f = 0;
    bool done = false;
    ASSERT_TRUE(d.next(frame.data(), &f, &done).ok);
    if (done) break;
    ASSERT_EQ(f, expected++);
    for (size_t i = 0; i < frame.size(); ++i) ASSERT_NEAR(frame[i], reference_.frame(f)[i], 1e-6f) << f << " " << i;
  }
  EXPECT_EQ(expected, reference_.frame_count());
}

TEST_F(Loader, RandomFrameAndDeltasAndRange) {
  std::vector<float> a(size_t(reference_.vertex_count) * 3), b(a.size()), base(a.size());
  ASSERT_TRUE(file_.decode_frame(0, 0, 0, false, base.data()).ok);
  ASSERT_TRUE(file_.decode_frame(0, 37, 0, false, a.data()).ok);
  ASSERT_TRUE(file_.decode_frame(0, 37, 0, true, b.data()).ok);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i], reference_.frame(37)[i], 1e-6f);
    // base + delta gives the frame back up to one rounding of the sum's magnitude.
    float sum = base[i] + b[i];
    float scale = std::max(std::fabs(base[i]), std::fabs(b[i]));
    EXPECT_LE(std::fabs(sum - a[i]), scale * 1.2e-7f) << std::hexfloat << base[i] << " " << b[i] << " " << a[i];
  }
  FrameDecoder d;
  ASSERT_TRUE(d.open(file_, 0, 0, false, 10, 13).ok);
  std::vector<uint32_t> got;
  for (;;) {
    uint32_t f = 0;
    bool done = false;
    ASSERT_TRUE(d.next(a.data(), &f, &done).ok);
    if (done) break;
    got.push_back(f);
  }
  EXPECT_EQ(got, (std::vector<uint32_t>{10, 11, 12}));
  EXPECT_FALSE(file_.decode_frame(0, 1000, 0, false, a.data()).ok);
}

// All frames of layers 1..max_layer through one FrameDecoder pass.
std::vector<std::vector<float>> all_frames(const File& file, uint32_t max_layer) {
  std::vector<std::vector<float>> out;
  FrameDecoder d;
  if (!d.open(file, 0, max_layer).ok) return out;
  for (;;) {
    std::vector<float> frame(size_t(d.vertex_count()) * 3);
    uint32_t f = 0;
    bool done = false;
    if (!d.next(frame.data(), &f, &done).ok || done) break;
    out.push_back(std::move(frame));
  }
  return out;
}

TEST_F(Loader, DecodeFrameInAnyOrderEqualsTheStreamedDecode) {
  std::vector<std::vector<float>> full = all_frames(file_, 0), coarse = all_frames(file_, 2);
  ASSERT_EQ(full.size(), reference_.frame_count());
  ASSERT_EQ(coarse.size(), full.size());
  const uint32_t F = uint32_t(full.size());
  // In order (the kept decoder continues), then backwards, repeated, other layers in between.
  std::vector<std::pair<uint32_t, uint32_t>> calls;  // (frame, max_layer)
  for (uint32_t k = 0; k < F; ++k) calls.push_back({k, 0});
  for (uint32_t k : {F - 1, 5u, 5u, 6u, 0u, 3u}) calls.push_back({k, 0});
  for (uint32_t k : {7u, 8u, 2u}) calls.push_back({k, 2});
  calls.push_back({9, 0});
  for (auto [k, l] : calls) {
    const std::vector<float>& want = l == 0 ? full[k] : coarse[k];
    std::vector<float> got(want.size());
    ASSERT_TRUE(file_.decode_frame(0, k, l, false, got.data()).ok) << k;
    ASSERT_EQ(got, want) << "frame " << k << " layers " << l;
  }
  std::vector<float> out(full[0].size());
  EXPECT_FALSE(file_.decode_frame(0, F, 0, false, out.data()).ok);
  EXPECT_TRUE(file_.decode_frame(0, 1, 0, false, out.data()).ok);  // still works after the refusal
  EXPECT_EQ(out, full[1]);
}

TEST(LoaderPlayback, SequentialDecodeFrameCostsOneFrameEach) {
  // 240 frames: restarting from the stream start for every frame would decode ~120x as many
  // frames as one streamed pass; continuing the kept decoder decodes each frame once.
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/loader/playback";
  fs::create_directories(dir);
  gltf::Document doc = gltf::make_sequence_document(synth::cloth_sheet(16, 240));
  doc.name = "cloth.glb";
  gltf::write_document(container::encode_document(doc, {}).document, dir + "/c.glb", container::write_options());
  std::vector<uint8_t> bytes = slurp(dir + "/c.glb");
  File file;
  ASSERT_TRUE(File::open(bytes.data(), bytes.size(), BufferLoader(), &file).ok);
  const uint32_t F = file.primitive(0).frame_count;
  ASSERT_EQ(F, 240u);
  std::vector<float> frame(size_t(file.primitive(0).vertex_count) * 3);
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  for (int repeat = 0; repeat < 3; ++repeat) ASSERT_EQ(all_frames(file, 0).size(), F);
  double streamed = std::chrono::duration<double>(clock::now() - t0).count() / 3;
  t0 = clock::now();
  for (uint32_t k = 0; k < F; ++k) ASSERT_TRUE(file.decode_frame(0, k, 0, false, frame.data()).ok);
  double by_frame = std::chrono::duration<double>(clock::now() - t0).count();
  EXPECT_LT(by_frame, 10 * streamed + 0.01) << "decode_frame k = 0..F-1: " << by_frame << " s, one pass " << streamed << " s";
}

TEST_F(Loader, CoarseLayers) {
  const PrimitiveInfo& p = file_.primitive(0);
  StaticMesh m;
  ASSERT_TRUE(file_.decode_static(0, 2, &m).ok);
  uint32_t expected = p.layer_vertex_counts[0] + p.layer_vertex_counts[1];
  EXPECT_EQ(m.vertex_count, expected);
  EXPECT_EQ(m.original_vertex.size(), expected);
  EXPECT_FALSE(m.indices.empty());
  for (uint32_t i : m.indices) EXPECT_LT(i, expected);
  FrameDecoder d;
  ASSERT_TRUE(d.open(file_, 0, 2).ok);
  EXPECT_EQ(d.vertex_count(), expected);
  std::vector<float> frame(size_t(expected) * 3), normals(frame.size());
  bool done = false;
  uint32_t f = 0;
  ASSERT_TRUE(d.next(frame.data(), &f, &done).ok);
  // Coarse vertices decode exactly as in the full decode.
  for (uint32_t i = 0; i < expected; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(frame[i * 3 + k], reference_.frame(0)[m.original_vertex[i] * 3 + k], 1e-6f);
  ASSERT_TRUE(file_.compute_normals(0, 2, frame.data(), normals.data()).ok);
  for (uint32_t i = 0; i < expected; ++i) {
    float n = normals[i * 3] * normals[i * 3] + normals[i * 3 + 1] * normals[i * 3 + 1] + normals[i * 3 + 2] * normals[i * 3 + 2];
    EXPECT_NEAR(n, 1.0f, 1e-4f);
  }
}

TEST_F(Loader, ExternalBuffersThroughTheCallback) {
  std::vector<uint8_t> text = slurp(dir_ + "/c.gltf");
  File f;
  Status s = File::open(text.data(), text.size(), BufferLoader(), &f);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("c.bin"), std::string::npos) << s.message;
  std::map<std::string, std::vector<uint8_t>> buffers = {{"c.bin", slurp(dir_ + "/c.bin")}};
  ASSERT_TRUE(File::open(text.data(), text.size(), buffers, &f).ok);
  EXPECT_EQ(f.primitive(0).vertex_count, reference_.vertex_count);
}

// issue 18: the callback gets only names that stay beside the document (the rule the file reader
// applies: no scheme, no absolute path, no "..", no NUL, not empty), percent-decoded; anything
// else fails the open before the callback is called.
TEST(LoaderUris, CallbackNeverSeesANameOutsideTheFolder) {
  struct Seen {
    std::vector<std::string> uris;
    std::vector<uint8_t> bytes = std::vector<uint8_t>(12, 0);
  } seen;
  strata_buffer_callback callback = [](void* user, const char* uri, const uint8_t** data, size_t* size) {
    Seen* s = static_cast<Seen*>(user);
    s->uris.push_back(uri);
    *data = s->bytes.data();
    *size = s->bytes.size();
    return 0;
  };
  auto open_with_buffer = [&](const std::string& uri, std::string* message) {
    const std::string text =
        nlohmann::json{{"asset", {{"version", "2.0"}}}, {"buffers", {{{"byteLength", 12}, {"uri", uri}}}}}.dump();
    char error[512] = "";
    strata_file* f = strata_open(reinterpret_cast<const uint8_t*>(text.data()), text.size(), callback, &seen, error,
                                 sizeof error);
    strata_close(f);
    *message = error;
  };
  for (const std::string uri : {"../outside/c.bin", "%2e%2e/%00x", "%2E%2E/c.bin", "sub/../../c.bin", "sub%2F..%2F..%2Fc.bin",
                                "/etc/passwd", "%2Fetc/passwd", "file:///etc/passwd", "c.bin%00.txt", "%00", ""}) {
    std::string message;
    open_with_buffer(uri, &message);
    EXPECT_FALSE(message.empty()) << uri;
    EXPECT_NE(message.find("external buffer"), std::string::npos) << uri << ": " << message;
  }
  EXPECT_TRUE(seen.uris.empty()) << seen.uris.size() << " names reached the callback, the first: " << seen.uris[0];
  // A name beside the document arrives percent-decoded (then this file fails: it is not compressed).
  std::string message;
  open_with_buffer("sub/c%20d.bin", &message);
  ASSERT_EQ(seen.uris.size(), 1u);
  EXPECT_EQ(seen.uris[0], "sub/c d.bin");
  EXPECT_NE(message.find("STRATA_morph_compression"), std::string::npos) << message;
}

TEST_F(Loader, BadInputIsAValueNotACrash) {
  File f;
  for (size_t cut : {size_t(0), size_t(11), bytes_.size() / 2, bytes_.size() - 4}) {
    Status s = File::open(bytes_.data(), cut, BufferLoader(), &f);
    EXPECT_FALSE(s.ok) << cut;
    EXPECT_FALSE(s.message.empty());
  }
  std::vector<uint8_t> plain = slurp(std::string(STRATA_SOURCE_DIR) + "/samples/cloth.glb");
  Status s = File::open(plain.data(), plain.size(), BufferLoader(), &f);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("STRATA_morph_compression"), std::string::npos);
  FrameDecoder d;
  EXPECT_FALSE(d.open(file_, 5).ok);
  bool done;
  EXPECT_FALSE(d.next(nullptr, nullptr, &done).ok);
}

TEST_F(Loader, TwoThreadsTwoDecoders) {
  std::vector<float> out[2];
  auto run = [this](std::vector<float>* all) {
    FrameDecoder d;
    if (!d.open(file_, 0).ok) return;
    std::vector<float> frame(size_t(d.vertex_count()) * 3);
    for (;;) {
      uint32_t f;
      bool done = false;
      if (!d.next(frame.data(), &f, &done).ok || done) break;
      all->insert(all->end(), frame.begin(), frame.end());
    }
  };
  std::thread a(run, &out[0]), b(run, &out[1]);
  a.join();
  b.join();
  EXPECT_EQ(out[0].size(), reference_.positions.size());
  EXPECT_EQ(out[0], out[1]);
}

TEST_F(Loader, CApi) {
  char error[256] = {0};
  strata_file* f = strata_open(bytes_.data(), bytes_.size(), nullptr, nullptr, error, sizeof error);
  ASSERT_NE(f, nullptr) << error;
  ASSERT_EQ(strata_primitive_count(f), 1u);
  strata_primitive_info info;
  ASSERT_EQ(strata_get_primitive_info(f, 0, &info), 0);
  EXPECT_EQ(info.vertex_count, reference_.vertex_count);
  EXPECT_EQ(info.frame_count, reference_.frame_count());
  size_t count = 0;
  ASSERT_EQ(strata_decode_indices(f, 0, 0, nullptr, 0, &count, error, sizeof error), 0);
  std::vector<uint32_t> idx(count);
  ASSERT_EQ(strata_decode_indices(f, 0, 0, idx.data(), idx.size(), &count, error, sizeof error), 0);
  EXPECT_EQ(idx, reference_.indices);
  EXPECT_EQ(strata_decode_attribute(f, 0, 0, "NORMAL", nullptr, 0, &count, nullptr, nullptr, error, sizeof error), -1);
  EXPECT_NE(std::string(error).find("NORMAL"), std::string::npos);
  strata_decoder* d = strata_decoder_create(f, 0, 0, 0, 0, 0, error, sizeof error);
  ASSERT_NE(d, nullptr) << error;
  std::vector<float> frame(size_t(info.vertex_count) * 3);
  uint32_t k = 0, n = 0;
  while (strata_decoder_next(d, frame.data(), &k, error, sizeof error) == 1) {
    EXPECT_EQ(k, n);
    EXPECT_NEAR(frame[5], reference_.frame(k)[5], 1e-6f);
    ++n;
  }
  EXPECT_EQ(n, info.frame_count);
  strata_decoder_destroy(d);
  EXPECT_EQ(strata_vertex_count(f, 0, 1), file_.primitive(0).layer_vertex_counts[0]);
  EXPECT_EQ(strata_decode_frame(f, 0, 3, 0, 0, frame.data(), error, sizeof error), 0);
  strata_close(f);
  EXPECT_EQ(strata_open(bytes_.data(), 10, nullptr, nullptr, error, sizeof error), nullptr);
  EXPECT_GT(std::string(error).size(), 0u);
}

}  // namespace
}  // namespace strata
