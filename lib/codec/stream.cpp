#include "codec/stream.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec/frame_order.h"
#include "common/error.h"

namespace strata {

namespace {

const uint8_t kMagic[4] = {'S', 'T', 'R', 'M'};

void put_u8(std::vector<uint8_t>& out, uint8_t v) { out.push_back(v); }
void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
void put_f64(std::vector<uint8_t>& out, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  for (int i = 0; i < 8; ++i) out.push_back(uint8_t(bits >> (8 * i)));
}

// Bounds-checked little-endian reader.
struct Reader {
  const uint8_t* data;
  size_t size;
  size_t pos = 0;
  void need(size_t n, const char* what) {
    if (size - pos < n) throw Error(std::string("stream truncated in ") + what);
  }
  uint8_t u8(const char* what) {
    need(1, what);
    return data[pos++];
  }
  uint32_t u32(const char* what) {
    need(4, what);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(data[pos + i]) << (8 * i);
    pos += 4;
    return v;
  }
  double f64(const char* what) {
    need(8, what);
    uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= uint64_t(data[pos + i]) << (8 * i);
    pos += 8;
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
};

}  // namespace

void check_header(const StreamHeader& h) {
  require(h.vertex_count > 0, "stream has no vertices");
  require(h.frame_count > 0, "stream has no frames");
  require(h.layer_count >= 1 && h.layer_count <= uint32_t(kMaxLayers),
          "stream layer count " + std::to_string(h.layer_count) + " is outside 1..32");
  require(h.group_size >= 1 && h.group_size <= 1024, "stream group size is outside 1..1024");
  // Every K is meaningful (0 and K >= F: one segment; else ceil(F / K) segments, section 4), but
  // segment_count() and coding_order() work in 32 bits: the segment bounds s * K + K reach
  // F + K - 1, which must not wrap (it would give a wrong segment count and frames never coded).
  require(h.keyframe_interval == 0 || h.keyframe_interval >= h.frame_count ||
              uint64_t(h.frame_count) + h.keyframe_interval - 1 <= 0xFFFFFFFFu,
          "stream key-frame interval " + std::to_string(h.keyframe_interval) + " with " +
              std::to_string(h.frame_count) + " frames: segment bounds overflow 32 bits");
  require(std::isfinite(h.step) && h.step > 0, "stream quantization step is not a positive finite number");
  require(uint8_t(h.predictor) <= 2, "unknown predictor mode " + std::to_string(int(h.predictor)));
  require(h.layer_vertex_counts.size() == h.layer_count, "layer vertex count table has the wrong size");
  uint64_t total = 0;
  for (uint32_t c : h.layer_vertex_counts) total += c;
  require(total == h.vertex_count, "layer vertex counts do not add up to the vertex count");
  require(!h.level_steps.empty() && h.level_steps.size() <= size_t(kMaxLevelSteps), "stream level step table must have 1..16 entries");
  uint8_t largest = 0;
  for (uint8_t m : h.level_steps) {
    require(m >= 1, "stream level step 0");
    largest = m > largest ? m : largest;
  }
  // The stated bound must be honest at least for the rounding: half a residual step.
  require(std::isfinite(h.error_bound) && h.error_bound >= double(largest) * h.step * 0.5,
          "stream error bound is below half its largest residual step");
  require(h.copies.size() < h.vertex_count, "stream copy table is larger than the mesh");
  for (size_t i = 0; i < h.copies.size(); ++i) {
    const VertexCopy& c = h.copies[i];
    require(c.vertex < h.vertex_count && c.source < h.vertex_count, "stream copy table names a vertex outside the mesh");
    require(i == 0 || h.copies[i - 1].vertex < c.vertex, "stream copy table is not in ascending vertex order");
  }
  // The table is sorted by vertex: a binary search tells whether a source is a copy. (Not a flag
  // per vertex: the header's vertex count is not yet checked against any data here, and a
  // 60-byte header must not make the parser allocate 4 GB.)
  for (const VertexCopy& c : h.copies) {
    auto it = std::lower_bound(h.copies.begin(), h.copies.end(), c.source,
                               [](const VertexCopy& a, uint32_t v) { return a.vertex < v; });
    require(it == h.copies.end() || it->vertex != c.source, "stream copy table: a copy's source is itself a copy");
  }
}

std::vector<uint8_t> serialize_header(const StreamHeader& h, const std::vector<uint64_t>& chunk_sizes) {
  check_header(h);
  require(chunk_sizes.size() == h.layer_count, "one chunk per layer expected");
  std::vector<uint8_t> out(kMagic, kMagic + 4);
  put_u8(out, kStreamVersion);
  put_u8(out, uint8_t(h.layer_count));
  put_u8(out, uint8_t(h.predictor));
  put_u8(out, 0);  // flags, reserved
  put_u32(out, h.vertex_count);
  put_u32(out, h.frame_count);
  put_u32(out, h.group_size);
  put_u32(out, h.keyframe_interval);
  put_f64(out, h.step);
  for (uint32_t c : h.layer_vertex_counts) put_u32(out, c);
  for (uint64_t c : chunk_sizes) {
    require(c <= 0xFFFFFFFFu, "layer chunk larger than 4 GiB");
    put_u32(out, uint32_t(c));
  }
  put_f64(out, h.error_bound);
  put_u8(out, uint8_t(h.level_steps.size()));
  for (uint8_t m : h.level_steps) put_u8(out, m);
  put_u32(out, uint32_t(h.copies.size()));
  for (const VertexCopy& c : h.copies) {
    put_u32(out, c.vertex);
    put_u32(out, c.source);
  }
  return out;
}

std::vector<uint8_t> serialize(const Stream& s) {
  std::vector<uint64_t> sizes;
  for (const auto& c : s.layer_chunks) sizes.push_back(c.size());
  std::vector<uint8_t> out = serialize_header(s.header, sizes);
  for (const auto& c : s.layer_chunks) out.insert(out.end(), c.begin(), c.end());
  return out;
}

StreamHeader parse_header(const uint8_t* data, size_t size, size_t* header_size, std::vector<uint64_t>* chunk_sizes) {
  Reader r{data, size};
  r.need(4, "magic");
  require(std::memcmp(data, kMagic, 4) == 0, "not a strata stream (bad magic)");
  r.pos = 4;
  const uint8_t version = r.u8("version");
  require(version == kStreamVersion, "unsupported stream version " + std::to_string(version), ErrorKind::unsupported);
  StreamHeader h;
  h.layer_count = r.u8("header");
  h.predictor = PredictorMode(r.u8("header"));
  const uint8_t flags = r.u8("header");
  require(flags == 0, "unknown stream flags " + std::to_string(flags));
  h.vertex_count = r.u32("header");
  h.frame_count = r.u32("header");
  h.group_size = r.u32("header");
  h.keyframe_interval = r.u32("header");
  h.step = r.f64("header");
  require(h.layer_count >= 1 && h.layer_count <= uint32_t(kMaxLayers), "stream layer count outside 1..32");
  for (uint32_t l = 0; l < h.layer_count; ++l) h.layer_vertex_counts.push_back(r.u32("layer table"));
  std::vector<uint64_t> sizes;
  for (uint32_t l = 0; l < h.layer_count; ++l) sizes.push_back(r.u32("chunk table"));
  h.error_bound = r.f64("header");
  const uint8_t levels = r.u8("level step table");
  require(levels >= 1 && levels <= kMaxLevelSteps, "stream level step table must have 1..16 entries");
  h.level_steps.clear();
  for (uint8_t i = 0; i < levels; ++i) h.level_steps.push_back(r.u8("level step table"));
  const uint32_t copies = r.u32("copy table");
  // Bounded by the bytes present before anything is allocated for it.
  r.need(size_t(copies) * 8, "copy table");
  h.copies.resize(copies);
  for (VertexCopy& c : h.copies) {
    c.vertex = r.u32("copy table");
    c.source = r.u32("copy table");
  }
  check_header(h);
  if (header_size) *header_size = r.pos;
  if (chunk_sizes) *chunk_sizes = sizes;
  return h;
}

Stream parse_stream(const uint8_t* data, size_t size) {
  size_t pos = 0;
  std::vector<uint64_t> sizes;
  Stream s;
  s.header = parse_header(data, size, &pos, &sizes);
  for (uint64_t c : sizes) {
    require(c <= size - pos, "stream truncated: a layer chunk runs past the end");
    s.layer_chunks.emplace_back(data + pos, data + pos + c);
    pos += size_t(c);
  }
  require(pos == size, "stream has " + std::to_string(size - pos) + " trailing bytes");
  return s;
}

std::vector<uint8_t> join_segments(const std::vector<std::vector<uint8_t>>& segments) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < segments.size(); ++i) {
    require(segments[i].size() <= 0xFFFFFFFFu, "segment larger than 4 GiB");
    put_u32(out, uint32_t(segments[i].size()));
  }
  for (const auto& s : segments) out.insert(out.end(), s.begin(), s.end());
  return out;
}

std::vector<SegmentView> split_chunk(const uint8_t* data, size_t size, uint32_t segment_count) {
  // Table of segment_count - 1 sizes; the last segment takes the rest.
  require(segment_count >= 1, "no segments");
  Reader r{data, size};
  r.need(size_t(segment_count - 1) * 4, "segment table");
  std::vector<uint64_t> sizes;
  uint64_t total = 0;
  for (uint32_t i = 0; i + 1 < segment_count; ++i) {
    sizes.push_back(r.u32("segment table"));
    total += sizes.back();
  }
  const size_t rest = size - r.pos;
  require(total <= rest, "segment table describes more bytes than the layer chunk holds");
  sizes.push_back(rest - total);
  std::vector<SegmentView> out;
  size_t pos = r.pos;
  for (uint64_t s : sizes) {
    out.push_back({data + pos, size_t(s)});
    pos += size_t(s);
  }
  return out;
}

}  // namespace strata
