// Point caches as DCC tools write them: PC2 (Blender, 3ds Max, Maya, Houdini) and MDD (LightWave,
// Maya, Blender, Houdini). Both hold F frames of V xyz float positions and nothing else; the
// connectivity comes from a base mesh whose vertices are in the cache's point order.
//
// Layouts, checked against the public writers and readers (Blender's addons in
// github.com/blender/blender-addons: io_export_pc2.py packs the header with '<12siiffi';
// io_shape_mdd/export_mdd.py and import_mdd.py use '>2i', then '>%df' times and '>3f' points;
// Blender's MeshCache modifier, MOD_meshcache_pc2.cc / MOD_meshcache_mdd.cc, reads the same):
//
//   PC2, little-endian, 32-byte header:
//     char  signature[12] = "POINTCACHE2\0"
//     int32 version = 1
//     int32 numPoints
//     float startFrame     (in scene frames)
//     float sampleRate     (scene frames per sample)
//     int32 numSamples
//     then numSamples * numPoints * float32 xyz
//
//   MDD, big-endian:
//     int32 numFrames
//     int32 numPoints
//     float times[numFrames]  (seconds)
//     then numFrames * numPoints * float32 xyz
//   Blender's exporter writes one extra "rest" frame before the first (a copy of it), so its files
//   hold numFrames + 1 position blocks; such a file is accepted and the rest frame skipped.
//
// Every count is checked against the file's size before anything is allocated, so the positions
// never take more memory than the file itself.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "common/error.h"
#include "io/io.h"

namespace strata::io {
namespace {

constexpr char kPc2Signature[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
constexpr size_t kPc2HeaderBytes = 32;
constexpr size_t kMddHeaderBytes = 8;

// The 4 bytes at `p` as an unsigned 32-bit number, in the given byte order.
uint32_t load_u32(const uint8_t* p, bool big_endian) {
  if (big_endian) return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
  return uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | uint32_t(p[0]);
}

float load_float(const uint8_t* p, bool big_endian) {
  const uint32_t bits = load_u32(p, big_endian);
  float value;
  std::memcpy(&value, &bits, 4);
  return value;
}

void store_u32(std::vector<uint8_t>& out, uint32_t value, bool big_endian) {
  for (int k = 0; k < 4; ++k) out.push_back(uint8_t(value >> (big_endian ? 24 - 8 * k : 8 * k)));
}

void store_float(std::vector<uint8_t>& out, float value, bool big_endian) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  store_u32(out, bits, big_endian);
}

// A signed int32 count from the header, which must be at least 1.
uint32_t positive_count(const uint8_t* p, bool big_endian, const std::string& what, const char* name) {
  const int32_t value = int32_t(load_u32(p, big_endian));
  require(value > 0, what + ": " + name + " is " + std::to_string(value) + ", must be at least 1");
  return uint32_t(value);
}

// Reads `frames` blocks of `points` xyz floats starting at `p` (the caller checked the size), all finite.
std::vector<float> load_positions(const uint8_t* p, uint32_t frames, uint32_t points, bool big_endian,
                                  const std::string& what) {
  std::vector<float> positions(size_t(frames) * points * 3);
  for (size_t i = 0; i < positions.size(); ++i) {
    positions[i] = load_float(p + 4 * i, big_endian);
    if (!std::isfinite(positions[i]))
      throw Error(what + ": frame " + std::to_string(i / (size_t(points) * 3)) + " point " +
                  std::to_string(i / 3 % points) + " has a non-finite coordinate (NaN or infinity)");
  }
  return positions;
}

std::string byte_count(uint64_t bytes) { return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes"); }

// Frame k at k * scene_frames / fps seconds, each time a finite float.
std::vector<float> evenly_spaced_times(uint32_t frames, double scene_frames, double fps, const std::string& what) {
  require(double(frames - 1) * scene_frames / fps <= std::numeric_limits<float>::max(),
          what + ": frame " + std::to_string(frames - 1) + " would be beyond the largest float time (" +
              std::to_string(fps) + " fps is too low for it)");
  std::vector<float> times(frames);
  for (uint32_t k = 0; k < frames; ++k) times[k] = float(double(k) * scene_frames / fps);
  return times;
}

// Frame times evenly spaced? PC2 stores a start and a fixed step only.
bool evenly_spaced(const std::vector<float>& times) {
  if (times.size() < 2) return true;
  const double step = (double(times.back()) - times.front()) / double(times.size() - 1);
  for (size_t k = 0; k < times.size(); ++k)
    if (std::fabs(double(times[k]) - (times.front() + step * double(k))) > 1e-3 * step) return false;
  return step > 0;
}

}  // namespace

std::optional<PointCacheFormat> point_cache_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  if (ext == ".pc2") return PointCacheFormat::pc2;
  if (ext == ".mdd") return PointCacheFormat::mdd;
  return std::nullopt;
}

PointCache parse_pc2(const std::vector<uint8_t>& bytes, const std::string& what, double fps) {
  require(std::isfinite(fps) && fps > 0, what + ": frame rate must be positive and finite");
  require(bytes.size() >= kPc2HeaderBytes, what + ": truncated PC2 header (" + byte_count(bytes.size()) + ", needs " +
                                               byte_count(kPc2HeaderBytes) + ")");
  require(std::memcmp(bytes.data(), kPc2Signature, sizeof(kPc2Signature)) == 0,
          what + ": not a PC2 file (it does not start with \"POINTCACHE2\\0\")");
  const uint8_t* p = bytes.data();
  const int32_t version = int32_t(load_u32(p + 12, false));
  require(version == 1, what + ": PC2 version " + std::to_string(version) + " is not supported (only version 1)");
  const uint32_t points = positive_count(p + 16, false, what, "numPoints");
  const float start_frame = load_float(p + 20, false);
  const float sample_rate = load_float(p + 24, false);
  const uint32_t samples = positive_count(p + 28, false, what, "numSamples");
  require(std::isfinite(start_frame), what + ": startFrame is not finite");
  require(std::isfinite(sample_rate) && sample_rate > 0,
          what + ": sampleRate " + std::to_string(sample_rate) + " must be positive and finite");
  // Both counts are below 2^31, so this product fits in 64 bits.
  const uint64_t expected = kPc2HeaderBytes + uint64_t(samples) * points * 12;
  require(bytes.size() >= expected, what + ": truncated: " + std::to_string(samples) + " samples of " +
                                        std::to_string(points) + " points need " + byte_count(expected) +
                                        ", the file has " + byte_count(bytes.size()));
  require(bytes.size() == expected, what + ": " + byte_count(bytes.size() - expected) + " after the last of " +
                                        std::to_string(samples) + " samples (numSamples or numPoints is wrong)");
  PointCache cache;
  cache.point_count = points;
  cache.positions = load_positions(p + kPc2HeaderBytes, samples, points, false, what);
  // Sample k is at scene frame startFrame + k * sampleRate; the animation starts at time 0.
  cache.times = evenly_spaced_times(samples, sample_rate, fps, what);
  return cache;
}

PointCache parse_mdd(const std::vector<uint8_t>& bytes, const std::string& what) {
  require(bytes.size() >= kMddHeaderBytes, what + ": truncated MDD header (" + byte_count(bytes.size()) + ", needs " +
                                               byte_count(kMddHeaderBytes) + ")");
  const uint8_t* p = bytes.data();
  const uint32_t frames = positive_count(p, true, what, "numFrames");
  const uint32_t points = positive_count(p + 4, true, what, "numPoints");
  const uint64_t frame_bytes = uint64_t(points) * 12;
  const uint64_t expected = kMddHeaderBytes + uint64_t(frames) * 4 + uint64_t(frames) * frame_bytes;
  const bool rest_frame = bytes.size() == expected + frame_bytes;  // Blender's exporter, see the top
  require(bytes.size() >= expected, what + ": truncated: " + std::to_string(frames) + " frames of " +
                                        std::to_string(points) + " points need " + byte_count(expected) +
                                        ", the file has " + byte_count(bytes.size()));
  require(bytes.size() == expected || rest_frame,
          what + ": " + byte_count(bytes.size() - expected) + " after the last of " + std::to_string(frames) +
              " frames (numFrames or numPoints is wrong)");
  PointCache cache;
  cache.point_count = points;
  cache.times.resize(frames);
  for (uint32_t k = 0; k < frames; ++k) {
    cache.times[k] = load_float(p + kMddHeaderBytes + 4 * size_t(k), true);
    require(std::isfinite(cache.times[k]), what + ": the time of frame " + std::to_string(k) + " is not finite");
  }
  const size_t first = kMddHeaderBytes + size_t(frames) * 4 + (rest_frame ? size_t(frame_bytes) : 0);
  cache.positions = load_positions(p + first, frames, points, true, what);
  return cache;
}

PointCache read_point_cache(const std::string& path, std::optional<double> fps, SourceFile* source, uint64_t max_bytes) {
  const std::optional<PointCacheFormat> format = point_cache_format(path);
  require(format.has_value(), path + ": unknown point cache type (expected .pc2 or .mdd)");
  const std::vector<uint8_t> bytes = read_regular_file(path, path, source, false, max_bytes);
  if (*format == PointCacheFormat::pc2) return parse_pc2(bytes, path, fps.value_or(kDefaultFps));
  PointCache cache = parse_mdd(bytes, path);
  if (fps) {
    require(std::isfinite(*fps) && *fps > 0, path + ": frame rate must be positive and finite");
    cache.times = evenly_spaced_times(uint32_t(cache.times.size()), 1.0, *fps, path);
  }
  return cache;
}

MeshSequence apply_point_cache(PointCache cache, const MeshFrame& base, const std::string& cache_name,
                               const std::string& base_name) {
  require(cache.point_count == base.vertex_count(),
          cache_name + ": " + std::to_string(cache.point_count) + " points, but " + base_name + " has " +
              std::to_string(base.vertex_count()) + " vertices (the cache must come from this mesh, points in its vertex order)");
  for (size_t k = 1; k < cache.times.size(); ++k)
    require(cache.times[k] > cache.times[k - 1],
            cache_name + ": frame " + std::to_string(k) + " is at " + std::to_string(cache.times[k]) +
                " s, not after frame " + std::to_string(k - 1) + " (" + std::to_string(cache.times[k - 1]) +
                " s); use --fps to space the frames evenly");
  MeshSequence s;
  s.name = base.object_name.empty() ? std::filesystem::path(cache_name).stem().string() : base.object_name;
  s.vertex_count = cache.point_count;
  s.indices = base.indices;
  s.positions = std::move(cache.positions);
  s.times = std::move(cache.times);
  validate(s, cache_name);
  return s;
}

std::vector<uint8_t> format_point_cache(const MeshSequence& sequence, PointCacheFormat format) {
  validate(sequence, sequence.name);
  const size_t frames = sequence.frame_count();
  require(sequence.vertex_count <= uint32_t(INT32_MAX) && frames <= size_t(INT32_MAX),
          sequence.name + ": too many vertices or frames for a point cache");
  const bool big_endian = format == PointCacheFormat::mdd;
  std::vector<uint8_t> out;
  out.reserve(kPc2HeaderBytes + frames * 4 + sequence.positions.size() * 4);
  if (format == PointCacheFormat::pc2) {
    require(evenly_spaced(sequence.times),
            sequence.name + ": frame times are not evenly spaced; PC2 stores a start frame and a fixed rate only "
                            "(MDD stores every frame's time)");
    // One sample per frame: the cache's scene frame rate is the animation's own.
    const double step = frames > 1 ? (double(sequence.times.back()) - sequence.times.front()) / double(frames - 1) : 1.0;
    out.insert(out.end(), kPc2Signature, kPc2Signature + sizeof(kPc2Signature));
    store_u32(out, 1, false);
    store_u32(out, sequence.vertex_count, false);
    store_float(out, float(double(sequence.times.front()) / step), false);
    store_float(out, 1.0f, false);
    store_u32(out, uint32_t(frames), false);
  } else {
    store_u32(out, uint32_t(frames), true);
    store_u32(out, sequence.vertex_count, true);
    for (float t : sequence.times) store_float(out, t, true);
  }
  for (float v : sequence.positions) store_float(out, v, big_endian);
  return out;
}

}  // namespace strata::io
