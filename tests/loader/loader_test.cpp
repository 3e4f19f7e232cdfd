// The public loader (strata.h / strata_c.h) on a compressed sample: the same frames as the
// container decoder, layers 1..l, deltas, external buffers through the callback, errors as
// values on bad input, two decoders in two threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <thread>

#include <nlohmann/json.hpp>

#include "../container/authored_normals.h"
#include "container/container.h"
#include "glb.h"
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
  std::vector<uint32_t> layer_vertex_counts;
  ASSERT_TRUE(file_.layer_vertex_counts(0, &layer_vertex_counts).ok);
  EXPECT_EQ(layer_vertex_counts.size(), 4u);
  EXPECT_EQ(p.times, reference_.times);
  EXPECT_GT(p.step, 0);
  // uv-seam's seam copies are welded (spec: "Welded vertices"), so every test of this fixture
  // decodes a weld map: the stream codes fewer points than the glTF vertices it gives back.
  const nlohmann::json& ext = compressed_.json["meshes"][0]["primitives"][0]["extensions"][container::kExtensionName];
  ASSERT_TRUE(ext.contains("weldMap"));
  EXPECT_LT(ext["vertexCount"].get<uint32_t>(), p.vertex_count);
  uint32_t vertices = 0;
  for (uint32_t n : layer_vertex_counts) vertices += n;
  EXPECT_EQ(vertices, p.vertex_count) << "layer_vertex_counts count glTF vertices";
}

// The primitive is built on its first use: the open succeeds, every use fails with the weldMap's
// error, and keeps failing.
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
  ASSERT_TRUE(File::open(bytes.data(), bytes.size(), BufferLoader(), &file).ok);
  EXPECT_EQ(file.primitive(0).frame_count, coded.json["meshes"][0]["primitives"][0]["targets"].size() + 1);
  StaticMesh m;
  FrameDecoder d;
  std::vector<uint32_t> counts;
  for (int again = 0; again < 2; ++again)
    for (const Status& s : {file.decode_static(0, 0, &m), d.open(file, 0), file.layer_vertex_counts(0, &counts)}) {
      EXPECT_EQ(s.code, ErrorCode::corrupt);
      EXPECT_NE(s.message.find("weldMap"), std::string::npos) << s.message;
    }
  char error[256] = "";
  strata_file* c = strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof error);
  ASSERT_NE(c, nullptr) << error;
  size_t count = 0;
  EXPECT_EQ(strata_decode_indices(c, 0, 0, nullptr, 0, &count, error, sizeof error), STRATA_ERROR_CORRUPT);
  EXPECT_NE(std::string(error).find("weldMap"), std::string::npos) << error;
  EXPECT_EQ(strata_get_layers(c, 0, nullptr, nullptr, 0, &count), STRATA_ERROR_CORRUPT);
  EXPECT_EQ(strata_vertex_count(c, 0, 0), 0u);
  strata_close(c);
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

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// The indices of the frames d gives until it is done; with `sequential` (every frame of a
// sequential decode), each frame's bytes are checked against it.
std::vector<uint32_t> remaining_frames(FrameDecoder& d, const std::vector<std::vector<float>>* sequential = nullptr) {
  std::vector<uint32_t> got;
  std::vector<float> frame(size_t(d.vertex_count()) * 3);
  for (;;) {
    uint32_t f = 0;
    bool done = false;
    const Status s = d.next(frame.data(), &f, &done);
    EXPECT_TRUE(s.ok) << s.message;
    if (!s || done) return got;
    if (sequential) {
      EXPECT_TRUE(f < sequential->size() && same_bytes(frame, (*sequential)[f])) << "frame " << f;
    }
    got.push_back(f);
  }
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
  EXPECT_EQ(remaining_frames(d), (std::vector<uint32_t>{10, 11, 12}));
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

// A synthetic cloth animation (V = (n+1)^2 vertices) encoded with the given key-frame interval
// (written under the test's scratch folder).
std::vector<uint8_t> encoded_cloth(const std::string& name, int n, int frames, uint32_t keyframe_interval) {
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/loader/" + name;
  fs::create_directories(dir);
  gltf::Document doc = gltf::make_sequence_document(synth::cloth_sheet(n, frames));
  doc.name = "cloth.glb";
  container::ContainerOptions o;
  o.layers.layer_count = 3;
  o.codec.keyframe_interval = keyframe_interval;
  const std::string path = dir + "/k" + std::to_string(keyframe_interval) + ".glb";
  gltf::write_document(container::encode_document(doc, o).document, path, container::write_options());
  return slurp(path);
}

File open_file(const std::vector<uint8_t>& bytes) {
  File file;
  EXPECT_TRUE(File::open(bytes.data(), bytes.size(), BufferLoader(), &file).ok);
  return file;
}

// issue 17: after FrameDecoder::seek(k) and strata_decoder_seek, next() gives frame k and the
// frames after it, byte for byte those of a sequential decode: backwards, forwards, to the frame
// next() would give anyway, after the last frame; with and without key frames, on all layers and
// on layers 1..2. A frame out of range is an invalid argument that leaves the decoder as it was.
TEST(LoaderSeek, FramesAfterASeekEqualTheSequentialDecode) {
  const uint32_t F = 90;
  for (uint32_t keyframe : {0u, 7u, 16u, 32u}) {
    SCOPED_TRACE("key-frame interval " + std::to_string(keyframe));
    const std::vector<uint8_t> bytes = encoded_cloth("seek", 12, int(F), keyframe);
    File file = open_file(bytes);
    ASSERT_EQ(file.primitive_count(), 1u);
    for (uint32_t max_layer : {0u, 2u}) {
      const std::vector<std::vector<float>> sequential = all_frames(file, max_layer);
      ASSERT_EQ(sequential.size(), F);
      FrameDecoder d;
      ASSERT_TRUE(d.open(file, 0, max_layer).ok);
      std::vector<float> frame(sequential[0].size());
      uint32_t f = 0;
      bool done = false;
      // Each target is read for three frames; 3 then 6 is a seek to the frame next() gives anyway.
      for (uint32_t k : {40u, 3u, 6u, 5u, 89u, 0u, 16u, 15u, 31u, 32u, 88u, 17u, 1u}) {
        ASSERT_TRUE(d.seek(k).ok) << k;
        for (uint32_t want = k; want < std::min(k + 3, F); ++want) {
          ASSERT_TRUE(d.next(frame.data(), &f, &done).ok);
          ASSERT_FALSE(done);
          ASSERT_EQ(f, want);
          ASSERT_TRUE(same_bytes(frame, sequential[want])) << "frame " << want << " after a seek to " << k;
        }
      }
      // Out of range: refused, and the decoder carries on with frame 4 (after 1, 2, 3).
      EXPECT_EQ(d.seek(F).code, ErrorCode::invalid_argument);
      EXPECT_EQ(d.seek(UINT32_MAX).code, ErrorCode::invalid_argument);
      ASSERT_TRUE(d.next(frame.data(), &f, &done).ok);
      EXPECT_EQ(f, 4u);
      EXPECT_TRUE(same_bytes(frame, sequential[4]));
      // After the last frame.
      ASSERT_TRUE(d.seek(F - 1).ok);
      ASSERT_TRUE(d.next(frame.data(), &f, &done).ok && !done);
      ASSERT_TRUE(d.next(frame.data(), &f, &done).ok);
      ASSERT_TRUE(done);
      ASSERT_TRUE(d.seek(2).ok);
      ASSERT_TRUE(d.next(frame.data(), &f, &done).ok && !done);
      EXPECT_EQ(f, 2u);
      EXPECT_TRUE(same_bytes(frame, sequential[2]));
    }
    // A decoder of frames [10, 20): seeks inside the range only, and stops at its end.
    const std::vector<std::vector<float>> sequential = all_frames(file, 0);
    FrameDecoder range;
    ASSERT_TRUE(range.open(file, 0, 0, false, 10, 20).ok);
    EXPECT_EQ(range.seek(9).code, ErrorCode::invalid_argument);
    EXPECT_EQ(range.seek(20).code, ErrorCode::invalid_argument);
    ASSERT_TRUE(range.seek(15).ok);
    EXPECT_EQ(remaining_frames(range, &sequential), (std::vector<uint32_t>{15, 16, 17, 18, 19}));
    std::vector<float> frame(sequential[0].size());
    // The grid output after a seek equals the float frame's grid.
    FrameDecoder grid;
    ASSERT_TRUE(grid.open(file, 0).ok);
    ASSERT_TRUE(grid.seek(50).ok);
    std::vector<int32_t> g(frame.size());
    uint32_t f = 0;
    bool done = false;
    ASSERT_TRUE(grid.next_grid(g.data(), &f, &done).ok);
    ASSERT_EQ(f, 50u);
    for (size_t i = 0; i < g.size(); ++i) ASSERT_EQ(float(double(g[i]) * file.primitive(0).step), sequential[50][i]);
    // C: the same frames after strata_decoder_seek; out of range is STRATA_ERROR_INVALID_ARGUMENT.
    char error[256] = "";
    strata_file* c = strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof error);
    ASSERT_NE(c, nullptr) << error;
    strata_decoder* cd = strata_decoder_create(c, 0, 0, 0, 0, 0, error, sizeof error);
    ASSERT_NE(cd, nullptr) << error;
    for (uint32_t k : {60u, 2u, 2u, 33u, 89u, 0u}) {
      ASSERT_EQ(strata_decoder_seek(cd, k, error, sizeof error), STRATA_OK) << error;
      ASSERT_EQ(strata_decoder_next(cd, frame.data(), &f, error, sizeof error), 1) << error;
      ASSERT_EQ(f, k);
      ASSERT_TRUE(same_bytes(frame, sequential[k])) << k;
    }
    EXPECT_EQ(strata_decoder_seek(cd, F, error, sizeof error), STRATA_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(error).find("seek to frame 90"), std::string::npos) << error;
    ASSERT_EQ(strata_decoder_next(cd, frame.data(), &f, error, sizeof error), 1) << error;
    EXPECT_EQ(f, 1u);
    EXPECT_EQ(strata_decoder_seek(nullptr, 0, error, sizeof error), STRATA_ERROR_INVALID_ARGUMENT);
    strata_decoder_destroy(cd);
    strata_close(c);
  }
  FrameDecoder closed;
  EXPECT_EQ(closed.seek(0).code, ErrorCode::invalid_argument);
}

// decode_frame keeps a decoder per primitive. 240 frames with key frames every 8: played forwards,
// each frame costs one frame (restarting from the stream start for every frame would decode ~120x
// as many frames as one streamed pass); played backwards, each costs at most a segment (a seek of
// the kept decoder: it restarted from the stream start before, ~100x a pass).
TEST(LoaderPlayback, DecodeFrameCostsAFrameForwardsAndASegmentBackwards) {
  File file = open_file(encoded_cloth("playback", 16, 240, 8));
  const uint32_t F = file.primitive(0).frame_count;
  ASSERT_EQ(F, 240u);
  std::vector<float> frame(size_t(file.primitive(0).vertex_count) * 3);
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  for (int repeat = 0; repeat < 3; ++repeat) ASSERT_EQ(all_frames(file, 0).size(), F);
  const double streamed = std::chrono::duration<double>(clock::now() - t0).count() / 3;
  t0 = clock::now();
  for (uint32_t k = 0; k < F; ++k) ASSERT_TRUE(file.decode_frame(0, k, 0, false, frame.data()).ok);
  const double forwards = std::chrono::duration<double>(clock::now() - t0).count();
  EXPECT_LT(forwards, 10 * streamed + 0.01) << "decode_frame k = 0..F-1: " << forwards << " s, one pass " << streamed << " s";
  t0 = clock::now();
  for (uint32_t k = F; k-- > 0;) ASSERT_TRUE(file.decode_frame(0, k, 0, false, frame.data()).ok);
  const double backwards = std::chrono::duration<double>(clock::now() - t0).count();
  EXPECT_LT(backwards, 30 * streamed + 0.01) << "decode_frame k = F-1..0: " << backwards << " s, one pass " << streamed << " s";
}

TEST_F(Loader, CoarseLayers) {
  StaticMesh m;
  ASSERT_TRUE(file_.decode_static(0, 2, &m).ok);
  std::vector<uint32_t> layer_vertex_counts;
  ASSERT_TRUE(file_.layer_vertex_counts(0, &layer_vertex_counts).ok);
  uint32_t expected = layer_vertex_counts[0] + layer_vertex_counts[1];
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

// The NORMAL and TANGENT targets the loader gives (C++ and C) are, bit for bit, those `strata
// decode` writes: stored (int8, --normals keep) and regenerated, all layers and layer 1.
TEST(LoaderNormals, TargetsEqualTheContainerDecoder) {
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/loader/normals";
  fs::create_directories(dir);
  const gltf::Document input = test::authored_normals_animation();
  for (auto mode : {container::NormalsMode::kKeep, container::NormalsMode::kRegenerate}) {
    const bool keep = mode == container::NormalsMode::kKeep;
    SCOPED_TRACE(keep ? "keep" : "regenerate");
    container::ContainerOptions o;
    o.normals = mode;
    o.layers.layer_count = 3;
    gltf::write_document(container::encode_document(input, o).document, dir + "/c.glb", container::write_options());
    const std::vector<uint8_t> bytes = slurp(dir + "/c.glb");
    File file;
    ASSERT_TRUE(File::open(bytes.data(), bytes.size(), BufferLoader(), &file).ok);
    EXPECT_EQ(file.primitive(0).normals, keep ? "stored" : "regenerated");
    EXPECT_TRUE(file.primitive(0).tangent_targets);
    for (uint32_t max_layer : {0u, 1u}) {
      container::DecodeOptions d;
      d.max_layer = max_layer;
      const gltf::Document decoded = container::decode_document(gltf::read_document(dir + "/c.glb"), d);
      const nlohmann::json& prim = decoded.json["meshes"][0]["primitives"][0];
      const size_t count = gltf::accessor_info(decoded, prim["attributes"]["POSITION"].get<int>()).count;
      for (const char* name : {"NORMAL", "TANGENT"})
        for (uint32_t k = 1; k <= prim["targets"].size(); ++k) {
          const std::vector<float> want = gltf::read_accessor_floats(decoded, prim["targets"][k - 1][name].get<int>());
          std::vector<float> got(count * 3, -7.0f);
          Status s = file.decode_target(0, k, max_layer, name, got.data());
          ASSERT_TRUE(s.ok) << s.message;
          EXPECT_EQ(0, std::memcmp(got.data(), want.data(), want.size() * 4)) << name << " frame " << k << " layer " << max_layer;
        }
    }
    // The C API gives the same; a name without targets is an error.
    char error[256] = {0};
    strata_file* f = strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof error);
    ASSERT_NE(f, nullptr) << error;
    std::vector<float> a(file.primitive(0).vertex_count * 3), b(a.size());
    EXPECT_EQ(strata_decode_target(f, 0, 2, 0, "NORMAL", a.data(), error, sizeof error), 0) << error;
    ASSERT_TRUE(file.decode_target(0, 2, 0, "NORMAL", b.data()).ok);
    EXPECT_EQ(a, b);
    EXPECT_NE(strata_decode_target(f, 0, 2, 0, "TEXCOORD_0", a.data(), error, sizeof error), 0);
    EXPECT_NE(std::string(error).find("no TEXCOORD_0 morph targets"), std::string::npos) << error;
    strata_close(f);
  }
}

// issue 17: indices and attributes fetched one at a time (C++ and C) are decode_static's, for all
// layers and for layers 1..2, into the caller's memory: capacity 0 asks for the size, a short
// buffer gets a prefix.
TEST(LoaderStatic, IndicesAndAttributesOneAtATime) {
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/loader/static";
  fs::create_directories(dir);
  container::ContainerOptions o;
  o.layers.layer_count = 3;
  gltf::write_document(container::encode_document(test::authored_normals_animation(), o).document, dir + "/c.glb",
                       container::write_options());
  const std::vector<uint8_t> bytes = slurp(dir + "/c.glb");
  File file = open_file(bytes);
  char error[256] = "";
  strata_file* c = strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof error);
  ASSERT_NE(c, nullptr) << error;
  for (uint32_t max_layer : {0u, 2u}) {
    StaticMesh m;
    ASSERT_TRUE(file.decode_static(0, max_layer, &m).ok);
    ASSERT_GE(m.attributes.size(), 2u);
    size_t count = 0;
    ASSERT_TRUE(file.decode_indices(0, max_layer, nullptr, 0, &count).ok);
    ASSERT_EQ(count, m.indices.size());
    std::vector<uint32_t> indices(count + 1, 7);
    ASSERT_TRUE(file.decode_indices(0, max_layer, indices.data(), count, &count).ok);
    EXPECT_EQ(std::vector<uint32_t>(indices.begin(), indices.end() - 1), m.indices);
    EXPECT_EQ(indices.back(), 7u);
    std::vector<uint32_t> prefix(5, 0);
    ASSERT_TRUE(file.decode_indices(0, max_layer, prefix.data(), prefix.size(), &count).ok);
    EXPECT_EQ(prefix, std::vector<uint32_t>(m.indices.begin(), m.indices.begin() + 5));
    ASSERT_EQ(strata_decode_indices(c, 0, max_layer, indices.data(), count, &count, error, sizeof error), STRATA_OK);
    EXPECT_EQ(std::vector<uint32_t>(indices.begin(), indices.end() - 1), m.indices);
    for (const Attribute& a : m.attributes) {
      size_t size = 0;
      Attribute layout;
      ASSERT_TRUE(file.decode_attribute(0, max_layer, a.name, nullptr, 0, &size, &layout).ok) << a.name;
      ASSERT_EQ(size, a.data.size());
      EXPECT_EQ(layout.component_type, a.component_type);
      EXPECT_EQ(layout.components, a.components);
      EXPECT_EQ(layout.normalized, a.normalized);
      std::vector<uint8_t> data(size);
      ASSERT_TRUE(file.decode_attribute(0, max_layer, a.name, data.data(), data.size(), &size).ok);
      EXPECT_EQ(data, a.data) << a.name;
      int type = 0, components = 0;
      std::fill(data.begin(), data.end(), 0);
      ASSERT_EQ(strata_decode_attribute(c, 0, max_layer, a.name.c_str(), data.data(), data.size(), &size, &type,
                                        &components, error, sizeof error),
                STRATA_OK);
      EXPECT_EQ(data, a.data) << a.name;
      EXPECT_EQ(type, a.component_type);
      EXPECT_EQ(components, a.components);
    }
    size_t size = 0;
    EXPECT_EQ(file.decode_attribute(0, max_layer, "COLOR_3", nullptr, 0, &size).code, ErrorCode::invalid_argument);
  }
  strata_close(c);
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
  EXPECT_EQ(strata_decode_attribute(f, 0, 0, "NORMAL", nullptr, 0, &count, nullptr, nullptr, error, sizeof error),
            STRATA_ERROR_INVALID_ARGUMENT);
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
  std::vector<uint32_t> layer_vertex_counts;
  ASSERT_TRUE(file_.layer_vertex_counts(0, &layer_vertex_counts).ok);
  EXPECT_EQ(strata_vertex_count(f, 0, 1), layer_vertex_counts[0]);
  EXPECT_EQ(strata_decode_frame(f, 0, 3, 0, 0, frame.data(), error, sizeof error), 0);
  strata_close(f);
  EXPECT_EQ(strata_open(bytes_.data(), 10, nullptr, nullptr, error, sizeof error), nullptr);
  EXPECT_GT(std::string(error).size(), 0u);
}

// The GLB with its JSON chunk rewritten by edit (the BIN chunk kept as it is).
std::vector<uint8_t> edit_glb_json(const std::vector<uint8_t>& glb, const std::function<void(nlohmann::json&)>& edit) {
  strata_fuzz::GltfParts parts;
  EXPECT_TRUE(strata_fuzz::split_gltf(glb.data(), glb.size(), parts));
  nlohmann::json j = nlohmann::json::parse(parts.json);
  edit(j);
  parts.json = j.dump();
  return strata_fuzz::join_gltf(parts);
}

// Offset in the GLB of the stream header (its magic "STRM").
size_t stream_header_offset(const std::vector<uint8_t>& glb) {
  const char magic[] = "STRM";
  auto it = std::search(glb.begin(), glb.end(), magic, magic + 4);
  return size_t(it - glb.begin());
}

// issue 17: every failure carries a code an application can act on, in C++ and (negated) in C.
TEST_F(Loader, EveryFailureHasItsCode) {
  EXPECT_EQ(Status().code, ErrorCode::none);
  File f;
  auto open = [&f](const std::vector<uint8_t>& b, uint64_t cap = OpenOptions{}.max_memory) {
    OpenOptions o;
    o.max_memory = cap;
    return File::open(b.data(), b.size(), BufferLoader(), &f, o);
  };
  auto code_of = [&](const std::vector<uint8_t>& b) { return open(b).code; };
  // Corrupt or truncated data.
  EXPECT_EQ(code_of({bytes_.begin(), bytes_.begin() + std::ptrdiff_t(bytes_.size() / 2)}), ErrorCode::corrupt);
  EXPECT_EQ(code_of({bytes_.begin(), bytes_.begin() + 11}), ErrorCode::corrupt);
  std::vector<uint8_t> bad_json = bytes_;
  bad_json[21] = '!';
  EXPECT_EQ(code_of(bad_json), ErrorCode::corrupt);
  const size_t header = stream_header_offset(bytes_);
  ASSERT_LT(header, bytes_.size());
  std::vector<uint8_t> bad_magic = bytes_;
  bad_magic[header] = 'X';
  EXPECT_EQ(code_of(bad_magic), ErrorCode::corrupt);
  // Unsupported: a newer stream version, a required extension this loader lacks, a file without
  // the extension, a primitive that is not a triangle list.
  std::vector<uint8_t> v4 = bytes_;
  ++v4[header + 4];
  Status s = open(v4);
  EXPECT_EQ(s.code, ErrorCode::unsupported) << s.message;
  EXPECT_NE(s.message.find("version"), std::string::npos) << s.message;
  EXPECT_EQ(code_of(edit_glb_json(bytes_, [](nlohmann::json& j) { j["extensionsRequired"].push_back("EXT_unknown"); })),
            ErrorCode::unsupported);
  EXPECT_EQ(code_of(edit_glb_json(bytes_, [](nlohmann::json& j) { j["meshes"][0]["primitives"][0]["mode"] = 1; })),
            ErrorCode::unsupported);
  std::vector<uint8_t> plain = slurp(std::string(STRATA_SOURCE_DIR) + "/samples/cloth.glb");
  EXPECT_EQ(code_of(plain), ErrorCode::unsupported);
  // The memory cap.
  s = open(bytes_, 4096);
  EXPECT_EQ(s.code, ErrorCode::memory_limit) << s.message;
  // I/O: an external buffer the loader cannot supply.
  std::vector<uint8_t> text = slurp(dir_ + "/c.gltf");
  EXPECT_EQ(code_of(text), ErrorCode::io);
  // Invalid arguments.
  std::vector<float> out(size_t(file_.primitive(0).vertex_count) * 3);
  EXPECT_EQ(file_.decode_frame(7, 0, 0, false, out.data()).code, ErrorCode::invalid_argument);
  EXPECT_EQ(file_.decode_frame(0, 100000, 0, false, out.data()).code, ErrorCode::invalid_argument);
  EXPECT_EQ(file_.decode_frame(0, 0, 0, false, nullptr).code, ErrorCode::invalid_argument);
  FrameDecoder d;
  EXPECT_EQ(d.open(file_, 5).code, ErrorCode::invalid_argument);
  EXPECT_EQ(File::open(bytes_.data(), bytes_.size(), BufferLoader(), nullptr).code, ErrorCode::invalid_argument);

  // C: the same codes, negated.
  char error[256] = {0};
  strata_file* c = nullptr;
  EXPECT_EQ(strata_open_status(v4.data(), v4.size(), nullptr, nullptr, uint64_t(1) << 30, &c, error, sizeof error),
            STRATA_ERROR_UNSUPPORTED);
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(std::string(error).find("version"), std::string::npos) << error;
  EXPECT_EQ(strata_open_status(bytes_.data(), 11, nullptr, nullptr, uint64_t(1) << 30, &c, error, sizeof error),
            STRATA_ERROR_CORRUPT);
  EXPECT_EQ(strata_open_status(bytes_.data(), bytes_.size(), nullptr, nullptr, 4096, &c, error, sizeof error),
            STRATA_ERROR_MEMORY_LIMIT);
  EXPECT_EQ(strata_open_status(text.data(), text.size(), nullptr, nullptr, uint64_t(1) << 30, &c, error, sizeof error),
            STRATA_ERROR_IO);
  ASSERT_EQ(strata_open_status(bytes_.data(), bytes_.size(), nullptr, nullptr, uint64_t(1) << 30, &c, error, sizeof error),
            STRATA_OK);
  strata_decoder* cd = nullptr;
  EXPECT_EQ(strata_decoder_create_status(c, 3, 0, 0, 0, 0, &cd, error, sizeof error), STRATA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(strata_decode_frame(c, 0, 100000, 0, 0, out.data(), error, sizeof error), STRATA_ERROR_INVALID_ARGUMENT);
  strata_close(c);
}

// issue 17: after an error a FrameDecoder (and a strata_decoder) stays failed: it returns the
// same error and writes no further frame. Bytes of the first layer's chunk are flipped one at a
// time until decoding fails part-way.
TEST_F(Loader, ADecoderThatFailedStaysFailed) {
  const nlohmann::json& ext = compressed_.json["meshes"][0]["primitives"][0]["extensions"]["STRATA_morph_compression"];
  const nlohmann::json& view = compressed_.json["bufferViews"][ext["layers"][0].get<size_t>()];
  uint32_t json_size = 0;
  std::memcpy(&json_size, &bytes_[12], 4);
  const size_t chunk = 20 + json_size + 8 + view.value("byteOffset", size_t(0));
  const size_t length = view["byteLength"].get<size_t>();
  bool failed_midway = false;
  for (size_t at = chunk + length / 2; at < chunk + length && !failed_midway; ++at) {
    std::vector<uint8_t> bad = bytes_;
    bad[at] ^= 0xFF;
    File f;
    FrameDecoder d;
    if (!File::open(bad.data(), bad.size(), BufferLoader(), &f).ok || !d.open(f, 0).ok) continue;
    std::vector<float> frame(size_t(d.vertex_count()) * 3);
    uint32_t index = 0, frames = 0;
    bool done = false;
    Status s;
    while ((s = d.next(frame.data(), &index, &done)).ok && !done) ++frames;
    if (s.ok) continue;
    failed_midway = frames > 0;
    EXPECT_EQ(s.code, ErrorCode::corrupt) << s.message;
    for (int again = 0; again < 3; ++again) {
      std::fill(frame.begin(), frame.end(), -7.0f);
      Status t = d.next(frame.data(), &index, &done);
      EXPECT_FALSE(t.ok);
      EXPECT_EQ(t.code, s.code);
      EXPECT_EQ(t.message, s.message);
      EXPECT_EQ(frame[0], -7.0f);
      Status u = d.seek(0);  // a seek does not revive it
      EXPECT_EQ(u.code, s.code);
      EXPECT_EQ(u.message, s.message);
    }
    // The C decoder over the same bytes.
    char error[256] = {0}, again[256] = {0};
    strata_file* c = strata_open(bad.data(), bad.size(), nullptr, nullptr, error, sizeof error);
    ASSERT_NE(c, nullptr) << error;
    strata_decoder* cd = strata_decoder_create(c, 0, 0, 0, 0, 0, error, sizeof error);
    ASSERT_NE(cd, nullptr) << error;
    int r;
    while ((r = strata_decoder_next(cd, frame.data(), &index, error, sizeof error)) == 1) {
    }
    EXPECT_EQ(r, STRATA_ERROR_CORRUPT);
    EXPECT_EQ(strata_decoder_next(cd, frame.data(), &index, again, sizeof again), STRATA_ERROR_CORRUPT);
    EXPECT_STREQ(again, error);
    EXPECT_EQ(strata_decoder_seek(cd, 0, again, sizeof again), STRATA_ERROR_CORRUPT);
    EXPECT_STREQ(again, error);
    strata_decoder_destroy(cd);
    strata_close(c);
  }
  EXPECT_TRUE(failed_midway) << "no flipped byte made the decode fail after its first frame";
}

// issue 17: frames into an interleaved buffer (a stride) and as grid integers equal the packed
// float frames.
TEST_F(Loader, StridedAndGridOutput) {
  FrameDecoder packed, strided, grid, deltas;
  ASSERT_TRUE(packed.open(file_, 0, 2).ok);
  ASSERT_TRUE(strided.open(file_, 0, 2).ok);
  ASSERT_TRUE(grid.open(file_, 0, 2).ok);
  ASSERT_TRUE(deltas.open(file_, 0, 2, true).ok);
  const size_t V = packed.vertex_count();
  const double step = file_.primitive(0).step;
  std::vector<float> a(V * 3), b(V * 8, -1.0f);
  std::vector<int32_t> g(V * 4, 0);
  uint32_t fa = 0, fb = 0, fg = 0, frames = 0;
  bool done_a = false, done_b = false, done_g = false;
  for (;;) {
    ASSERT_TRUE(packed.next(a.data(), &fa, &done_a).ok);
    ASSERT_TRUE(strided.next(b.data() + 2, &fb, &done_b, 8 * sizeof(float)).ok);
    ASSERT_TRUE(grid.next_grid(g.data(), &fg, &done_g, 4 * sizeof(int32_t)).ok);
    ASSERT_EQ(done_a, done_b);
    ASSERT_EQ(done_a, done_g);
    if (done_a) break;
    ASSERT_EQ(fa, fb);
    ASSERT_EQ(fa, fg);
    for (size_t i = 0; i < V; ++i)
      for (size_t k = 0; k < 3; ++k) {
        ASSERT_EQ(b[i * 8 + 2 + k], a[i * 3 + k]);
        ASSERT_EQ(float(double(g[i * 4 + k]) * step), a[i * 3 + k]);
      }
    for (size_t i = 0; i < V; ++i) ASSERT_EQ(b[i * 8 + 5], -1.0f);  // between vertices: untouched
    ++frames;
  }
  EXPECT_EQ(frames, file_.primitive(0).frame_count);
  bool done = false;
  EXPECT_EQ(deltas.next_grid(g.data(), &fa, &done).code, ErrorCode::invalid_argument);
  FrameDecoder more;
  ASSERT_TRUE(more.open(file_, 0).ok);
  EXPECT_EQ(more.next(a.data(), &fa, &done, 8).code, ErrorCode::invalid_argument);
}

// issue 17: the C API reports everything PrimitiveInfo holds (times, name, layers, error bound)
// and decodes with a stride and as grid integers.
TEST_F(Loader, CApiIsComplete) {
  char error[256] = {0};
  strata_file* f = strata_open(bytes_.data(), bytes_.size(), nullptr, nullptr, error, sizeof error);
  ASSERT_NE(f, nullptr) << error;
  const PrimitiveInfo& p = file_.primitive(0);
  strata_primitive_info info;
  ASSERT_EQ(strata_get_primitive_info(f, 0, &info), STRATA_OK);
  EXPECT_EQ(info.error_bound, p.error_bound);
  EXPECT_GT(info.error_bound, 0);
  EXPECT_EQ(std::string(info.name), p.name);
  size_t count = 0;
  ASSERT_EQ(strata_get_frame_times(f, 0, nullptr, 0, &count), STRATA_OK);
  std::vector<float> times(count);
  ASSERT_EQ(strata_get_frame_times(f, 0, times.data(), times.size(), &count), STRATA_OK);
  EXPECT_EQ(times, p.times);
  ASSERT_EQ(strata_get_layers(f, 0, nullptr, nullptr, 0, &count), STRATA_OK);
  std::vector<uint32_t> vertices(count);
  std::vector<uint64_t> layer_bytes(count);
  ASSERT_EQ(strata_get_layers(f, 0, vertices.data(), layer_bytes.data(), count, &count), STRATA_OK);
  std::vector<uint32_t> layer_vertex_counts;
  ASSERT_TRUE(file_.layer_vertex_counts(0, &layer_vertex_counts).ok);
  EXPECT_EQ(vertices, layer_vertex_counts);
  EXPECT_EQ(layer_bytes, p.layer_bytes);
  EXPECT_EQ(strata_get_layers(f, 4, nullptr, nullptr, 0, &count), STRATA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(strata_version(), STRATA_VERSION);

  strata_decoder* packed = strata_decoder_create(f, 0, 0, 0, 0, 0, error, sizeof error);
  strata_decoder* strided = strata_decoder_create(f, 0, 0, 0, 0, 0, error, sizeof error);
  strata_decoder* grid = strata_decoder_create(f, 0, 0, 0, 0, 0, error, sizeof error);
  ASSERT_TRUE(packed && strided && grid) << error;
  const size_t V = info.vertex_count;
  std::vector<float> a(V * 3), b(V * 6);
  std::vector<int32_t> g(V * 3);
  uint32_t k = 0;
  size_t frames = 0;
  while (strata_decoder_next(packed, a.data(), &k, error, sizeof error) == 1) {
    ASSERT_EQ(strata_decoder_next_strided(strided, b.data(), 6 * sizeof(float), &k, error, sizeof error), 1) << error;
    ASSERT_EQ(strata_decoder_next_grid(grid, g.data(), 0, &k, error, sizeof error), 1) << error;
    for (size_t i = 0; i < V * 3; ++i) {
      ASSERT_EQ(b[i / 3 * 6 + i % 3], a[i]);
      ASSERT_EQ(float(double(g[i]) * info.step), a[i]);
    }
    ++frames;
  }
  EXPECT_EQ(frames, info.frame_count);
  EXPECT_EQ(strata_decoder_next_strided(strided, b.data(), 4, &k, error, sizeof error), STRATA_ERROR_INVALID_ARGUMENT);
  strata_decoder_destroy(packed);
  strata_decoder_destroy(strided);
  strata_decoder_destroy(grid);
  strata_close(f);
}

}  // namespace
}  // namespace strata
