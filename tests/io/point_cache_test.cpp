// PC2 and MDD point caches: hand-built files in the layouts DCC tools write, hostile headers and
// sizes, and format -> parse giving back the same bits.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/error.h"
#include "expect_error.h"
#include "io/io.h"
#include "synth/synth.h"

namespace strata {
namespace {

// Builds files byte by byte, independently of the writer under test.
struct Bytes {
  std::vector<uint8_t> data;
  bool big_endian = false;
  Bytes& u32(uint32_t v) {
    for (int k = 0; k < 4; ++k) data.push_back(uint8_t(v >> (big_endian ? 24 - 8 * k : 8 * k)));
    return *this;
  }
  Bytes& f32(float f) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    return u32(bits);
  }
  Bytes& text(const std::string& s) {
    for (char c : s) data.push_back(uint8_t(c));
    return *this;
  }
};

// Two points, three samples: point p of sample k at (k, p, -k * p + 0.5).
float coordinate(uint32_t k, uint32_t p, int axis) { return axis == 0 ? float(k) : axis == 1 ? float(p) : -float(k * p) + 0.5f; }

Bytes pc2_header(int32_t version, int32_t points, float start, float rate, int32_t samples) {
  Bytes b;
  b.text(std::string("POINTCACHE2\0", 12)).u32(uint32_t(version)).u32(uint32_t(points)).f32(start).f32(rate).u32(uint32_t(samples));
  return b;
}

Bytes hand_built_pc2() {
  Bytes b = pc2_header(1, 2, 1.0f, 0.5f, 3);
  for (uint32_t k = 0; k < 3; ++k)
    for (uint32_t p = 0; p < 2; ++p)
      for (int a = 0; a < 3; ++a) b.f32(coordinate(k, p, a));
  return b;
}

Bytes hand_built_mdd(bool rest_frame) {
  Bytes b;
  b.big_endian = true;
  b.u32(3).u32(2).f32(0.0f).f32(0.04f).f32(0.08f);
  for (uint32_t k = rest_frame ? 0 : 1; k < 4; ++k)
    for (uint32_t p = 0; p < 2; ++p)
      for (int a = 0; a < 3; ++a) b.f32(coordinate(k == 0 ? 0 : k - 1, p, a));
  return b;
}

void expect_hand_built_positions(const io::PointCache& c) {
  ASSERT_EQ(c.point_count, 2u);
  ASSERT_EQ(c.positions.size(), 18u);
  for (uint32_t k = 0; k < 3; ++k)
    for (uint32_t p = 0; p < 2; ++p)
      for (int a = 0; a < 3; ++a) EXPECT_EQ(c.positions[(k * 2 + p) * 3 + a], coordinate(k, p, a)) << k << " " << p;
}

TEST(PointCache, ReadsAHandBuiltPc2) {
  const io::PointCache c = io::parse_pc2(hand_built_pc2().data, "a.pc2", 25.0);
  expect_hand_built_positions(c);
  // Sample k at k * sampleRate / fps, from time 0.
  ASSERT_EQ(c.times.size(), 3u);
  EXPECT_EQ(c.times[0], 0.0f);
  EXPECT_FLOAT_EQ(c.times[1], 0.02f);
  EXPECT_FLOAT_EQ(c.times[2], 0.04f);
}

TEST(PointCache, ReadsAHandBuiltMddWithAndWithoutBlendersRestFrame) {
  for (bool rest : {false, true}) {
    const io::PointCache c = io::parse_mdd(hand_built_mdd(rest).data, "a.mdd");
    expect_hand_built_positions(c);
    EXPECT_EQ(c.times, (std::vector<float>{0.0f, 0.04f, 0.08f}));
  }
}

TEST(PointCache, BadHeadersAreRefused) {
  Bytes wrong_signature = hand_built_pc2();
  wrong_signature.data[10] = '3';
  expect_error([&] { io::parse_pc2(wrong_signature.data, "a.pc2", 30); }, {"a.pc2", "not a PC2 file"});
  expect_error([&] { io::parse_pc2(std::vector<uint8_t>(31, 0), "a.pc2", 30); }, {"a.pc2", "truncated PC2 header"});
  expect_error([&] { io::parse_pc2(pc2_header(2, 2, 0, 1, 3).data, "a.pc2", 30); }, {"version 2"});
  expect_error([&] { io::parse_pc2(pc2_header(1, 0, 0, 1, 3).data, "a.pc2", 30); }, {"numPoints is 0"});
  expect_error([&] { io::parse_pc2(pc2_header(1, -5, 0, 1, 3).data, "a.pc2", 30); }, {"numPoints is -5"});
  expect_error([&] { io::parse_pc2(pc2_header(1, 2, 0, 1, 0).data, "a.pc2", 30); }, {"numSamples is 0"});
  expect_error([&] { io::parse_pc2(pc2_header(1, 2, 0, 0, 3).data, "a.pc2", 30); }, {"sampleRate"});
  expect_error([&] { io::parse_pc2(pc2_header(1, 2, 0, std::nanf(""), 3).data, "a.pc2", 30); }, {"sampleRate"});
  expect_error([&] { io::parse_pc2(pc2_header(1, 2, INFINITY, 1, 3).data, "a.pc2", 30); }, {"startFrame"});
  expect_error([&] { io::parse_mdd({0, 0, 0, 1, 0, 0}, "a.mdd"); }, {"a.mdd", "truncated MDD header"});
  Bytes negative;
  negative.big_endian = true;
  negative.u32(uint32_t(-1)).u32(2);
  expect_error([&] { io::parse_mdd(negative.data, "a.mdd"); }, {"numFrames is -1"});
}

TEST(PointCache, AbsurdCountsAreRefusedBeforeAllocating) {
  // 2^31-1 points and samples declared in a 32-byte file: the size check comes first.
  expect_error([&] { io::parse_pc2(pc2_header(1, INT32_MAX, 0, 1, INT32_MAX).data, "a.pc2", 30); },
               {"truncated", "2147483647 samples of 2147483647 points need", "the file has 32 bytes"});
  Bytes mdd;
  mdd.big_endian = true;
  mdd.u32(uint32_t(INT32_MAX)).u32(uint32_t(INT32_MAX));
  expect_error([&] { io::parse_mdd(mdd.data, "a.mdd"); }, {"truncated", "the file has 8 bytes"});
}

TEST(PointCache, TruncatedAndOverlongFilesAreRefused) {
  Bytes pc2 = hand_built_pc2();
  pc2.data.pop_back();
  expect_error([&] { io::parse_pc2(pc2.data, "a.pc2", 30); }, {"truncated", "need 104 bytes", "has 103 bytes"});
  pc2 = hand_built_pc2();
  pc2.data.push_back(0);
  expect_error([&] { io::parse_pc2(pc2.data, "a.pc2", 30); }, {"1 byte after the last of 3 samples"});
  Bytes mdd = hand_built_mdd(false);
  mdd.data.resize(mdd.data.size() - 12);
  expect_error([&] { io::parse_mdd(mdd.data, "a.mdd"); }, {"truncated", "3 frames of 2 points"});
  mdd = hand_built_mdd(true);
  mdd.data.resize(mdd.data.size() + 4);
  expect_error([&] { io::parse_mdd(mdd.data, "a.mdd"); }, {"after the last of 3 frames"});
}

TEST(PointCache, NonFiniteValuesAreRefused) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Bytes pc2 = hand_built_pc2();
    std::memcpy(pc2.data.data() + 32 + 4 * 10, &bad, 4);  // sample 1, point 1, y
    expect_error([&] { io::parse_pc2(pc2.data, "a.pc2", 30); }, {"a.pc2", "frame 1 point 1", "non-finite"});
    Bytes mdd = hand_built_mdd(false);
    uint32_t bits;
    std::memcpy(&bits, &bad, 4);
    for (int k = 0; k < 4; ++k) mdd.data[12 + k] = uint8_t(bits >> (24 - 8 * k));  // time of frame 1, big-endian
    expect_error([&] { io::parse_mdd(mdd.data, "a.mdd"); }, {"time of frame 1 is not finite"});
  }
}

// A finite sampleRate whose last sample's time is beyond a float at the frame rate: the time
// would be infinite (written to glTF as null).
TEST(PointCache, SampleTimesBeyondAFloatAreRefused) {
  Bytes pc2 = pc2_header(1, 2, 0.0f, std::numeric_limits<float>::max(), 3);
  for (int i = 0; i < 3 * 2 * 3; ++i) pc2.f32(0.0f);
  expect_error([&] { io::parse_pc2(pc2.data, "a.pc2", 1.0); }, {"a.pc2", "frame 2 would be beyond the largest float time"});
  EXPECT_NO_THROW(io::parse_pc2(pc2.data, "a.pc2", 30.0));  // 2 * FLT_MAX / 30: a float
}

// The same for an MDD file's frames spaced by --fps (read_point_cache): 1e-38 fps puts the last
// of its 3 frames at 2e38 s, a float; 1e-39 fps at 2e39 s.
TEST(PointCache, MddFramesSpacedBeyondAFloatAreRefused) {
  const std::string path = (std::filesystem::temp_directory_path() / ("strata_mdd_" + std::to_string(::getpid()) + ".mdd")).string();
  const std::vector<uint8_t> mdd = hand_built_mdd(false).data;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(mdd.data()), std::streamsize(mdd.size()));
  EXPECT_NO_THROW(io::read_point_cache(path, 1e-38));
  expect_error([&] { io::read_point_cache(path, 1e-39); }, {".mdd", "frame 2 would be beyond the largest float time"});
  std::filesystem::remove(path);
}

TEST(PointCache, CountsThatDisagreeWithTheMeshAreRefused) {
  io::MeshFrame base;
  base.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  base.indices = {0, 1, 2};
  io::PointCache cache = io::parse_pc2(hand_built_pc2().data, "a.pc2", 30);
  expect_error([&] { io::apply_point_cache(cache, base, "a.pc2", "base.obj"); },
               {"a.pc2: 2 points, but base.obj has 3 vertices"});
  // Times that do not increase (an MDD with zero times, as some writers leave them).
  base.positions.resize(6);
  base.indices = {0, 1, 1};
  cache.times = {0, 0, 0};
  expect_error([&] { io::apply_point_cache(cache, base, "a.mdd", "base.obj"); }, {"frame 1", "--fps"});
}

TEST(PointCache, FormatThenParseIsBitExact) {
  MeshSequence s = synth::cloth_sheet(4, 7);
  // Values that text or doubles would disturb: the smallest subnormal, negative zero.
  s.positions[4] = std::numeric_limits<float>::denorm_min();
  s.positions[5] = -0.0f;
  for (io::PointCacheFormat format : {io::PointCacheFormat::pc2, io::PointCacheFormat::mdd}) {
    const std::vector<uint8_t> bytes = io::format_point_cache(s, format);
    const io::PointCache c = format == io::PointCacheFormat::pc2 ? io::parse_pc2(bytes, "x", 30) : io::parse_mdd(bytes, "x");
    ASSERT_EQ(c.point_count, s.vertex_count);
    ASSERT_EQ(c.positions.size(), s.positions.size());
    EXPECT_EQ(std::memcmp(c.positions.data(), s.positions.data(), s.positions.size() * 4), 0);
    ASSERT_EQ(c.times.size(), s.times.size());
    for (size_t k = 0; k < s.times.size(); ++k) EXPECT_NEAR(c.times[k], s.times[k], 1e-6) << k;
  }
  // PC2 stores a start and a step only.
  s.times[3] += 0.01f;
  expect_error([&] { io::format_point_cache(s, io::PointCacheFormat::pc2); }, {"not evenly spaced"});
  EXPECT_NO_THROW(io::format_point_cache(s, io::PointCacheFormat::mdd));
}

TEST(PointCache, FormatByExtension) {
  EXPECT_EQ(io::point_cache_format("a/B.PC2"), io::PointCacheFormat::pc2);
  EXPECT_EQ(io::point_cache_format("x.mdd"), io::PointCacheFormat::mdd);
  EXPECT_FALSE(io::point_cache_format("x.obj").has_value());
}

}  // namespace
}  // namespace strata
