#include "peers.h"

#include <draco/animation/keyframe_animation.h>
#include <draco/animation/keyframe_animation_decoder.h>
#include <draco/animation/keyframe_animation_encoder.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "common/error.h"
#include "metrics/metrics.h"

namespace strata::peers {

namespace {

constexpr uint32_t kKeyframeVertices = 85;  // 255 components, the most a Draco attribute has
constexpr int kDracoMaxBits = 30;
// draco_encoder's and gltf-pipeline's default compression level 7 (speed 10 - 7).
constexpr int kDracoSpeed = 3;
constexpr int kGltfpackMaxBits = 16;        // gltfpack -vp 1..16

// The fewest bits (1..max_bits) whose grid over `range` has a step of at most `step_goal`.
int bits_for_step(double range, double step_goal, int max_bits) {
  for (int bits = 1; bits < max_bits; ++bits)
    if (range / double((1u << bits) - 1) <= step_goal) return bits;
  return max_bits;
}

std::string bits_setting(int lo, int hi, const std::string& over) {
  return "bits " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + ".." + std::to_string(hi)) + over;
}

void require_ok(const draco::Status& status, const std::string& what) {
  require(status.ok(), what + ": " + status.error_msg_string());
}

// The largest extent over the components of `count` rows of `width` floats, `stride` apart.
float largest_extent(const float* data, size_t count, size_t width, size_t stride) {
  float extent = 0;
  for (size_t c = 0; c < width; ++c) {
    float lo = data[c], hi = data[c];
    for (size_t i = 1; i < count; ++i) {
      lo = std::min(lo, data[i * stride + c]);
      hi = std::max(hi, data[i * stride + c]);
    }
    extent = std::max(extent, hi - lo);
  }
  return extent;
}

// ---- Draco keyframe animation ----

Coded encode_draco_keyframe(const MeshSequence& s, double error_goal) {
  Coded out;
  const uint32_t V = s.vertex_count, F = uint32_t(s.frame_count());
  draco::KeyframeAnimation animation;
  require(animation.SetTimestamps(s.times), "draco keyframe: timestamps");
  draco::EncoderOptions options = draco::EncoderOptions::CreateDefaultOptions();
  options.SetSpeed(kDracoSpeed, kDracoSpeed);
  int lo = kDracoMaxBits, hi = 0;
  for (uint32_t first = 0; first < V; first += kKeyframeVertices) {
    const uint32_t n = std::min(kKeyframeVertices, V - first);
    std::vector<float> data(size_t(F) * n * 3);
    for (uint32_t f = 0; f < F; ++f) std::memcpy(&data[size_t(f) * n * 3], s.frame(f) + size_t(first) * 3, size_t(n) * 12);
    // Draco's quantization: one grid over the largest component range, error half its step.
    const int bits = bits_for_step(largest_extent(data.data(), F, n * 3, n * 3), 2 * error_goal, kDracoMaxBits);
    const int id = animation.AddKeyframes(draco::DT_FLOAT32, n * 3, data);
    require(id >= 0, "draco keyframe: AddKeyframes failed");
    options.SetAttributeInt(id, "quantization_bits", bits);
    lo = std::min(lo, bits);
    hi = std::max(hi, bits);
  }
  draco::KeyframeAnimationEncoder encoder;
  draco::EncoderBuffer buffer;
  require_ok(encoder.EncodeKeyframeAnimation(animation, options, &buffer), "draco keyframe encode");
  out.bytes.assign(buffer.data(), buffer.data() + buffer.size());
  out.part_ends = {out.bytes.size()};
  out.finest = lo == kDracoMaxBits;
  out.setting = bits_setting(lo, hi, " over " + std::to_string(animation.num_animations()) + " attributes");
  return out;
}

std::vector<float> decode_draco_keyframe(const Coded& c) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(c.bytes.data()), c.bytes.size());
  draco::KeyframeAnimationDecoder decoder;
  draco::KeyframeAnimation animation;
  require_ok(decoder.Decode(draco::DecoderOptions(), &buffer, &animation), "draco keyframe decode");
  const size_t V = c.vertex_count, F = c.frame_count;
  require(size_t(animation.num_frames()) == F, "draco keyframe decode: frame count");
  std::vector<float> out(F * V * 3);
  size_t first = 0;
  for (int a = 1; a < animation.num_attributes(); ++a) {  // attribute 0 holds the timestamps
    const draco::PointAttribute* att = animation.attribute(a);
    const size_t n = att->num_components() / 3;
    require(att->data_type() == draco::DT_FLOAT32 && first + n <= V, "draco keyframe decode: attribute layout");
    for (size_t f = 0; f < F; ++f)
      std::memcpy(&out[(f * V + first) * 3], att->GetAddressOfMappedIndex(draco::PointIndex(uint32_t(f))), n * 12);
    first += n;
  }
  require(first == V, "draco keyframe decode: vertex count");
  return out;
}

// ---- Draco mesh per frame ----

// The sequence's connectivity, one point per vertex, with POSITION (attribute 0) as float xyz, or
// as each point's vertex index (what the container's vertex map does, lib/container/draco_mesh.cpp),
// which tells where edgebreaker put every vertex: edgebreaker's order depends on the connectivity
// alone, which both give it the same (POSITION values one per vertex).
std::unique_ptr<draco::Mesh> frame_mesh(const MeshSequence& s, bool vertex_ids) {
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(s.vertex_count);
  const size_t faces = s.triangle_count();
  mesh->SetNumFaces(faces);
  for (size_t f = 0; f < faces; ++f) {
    draco::Mesh::Face face;
    for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(s.indices[f * 3 + size_t(k)]);
    mesh->SetFace(draco::FaceIndex(uint32_t(f)), face);
  }
  draco::GeometryAttribute position;
  if (vertex_ids)
    position.Init(draco::GeometryAttribute::POSITION, nullptr, 1, draco::DT_UINT32, false, 4, 0);
  else
    position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  draco::PointAttribute* att = mesh->attribute(mesh->AddAttribute(position, true, s.vertex_count));
  if (vertex_ids)
    for (uint32_t v = 0; v < s.vertex_count; ++v) att->SetAttributeValue(draco::AttributeValueIndex(v), &v);
  return mesh;
}

// Frame f's positions into the mesh; returns the bits of its POSITION grid for error_goal.
int set_frame(draco::Mesh& mesh, const MeshSequence& s, size_t f, double error_goal) {
  draco::PointAttribute* position = mesh.attribute(0);
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    position->SetAttributeValue(draco::AttributeValueIndex(v), s.frame(f) + size_t(v) * 3);
  return bits_for_step(largest_extent(s.frame(f), s.vertex_count, 3, 3), 2 * error_goal, kDracoMaxBits);
}

// Edgebreaker, POSITION quantized to `bits` (0: not quantized).
std::vector<uint8_t> encode_frame(const draco::Mesh& mesh, int bits) {
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  encoder.SetSpeedOptions(kDracoSpeed, kDracoSpeed);
  if (bits > 0) encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
  draco::EncoderBuffer buffer;
  require_ok(encoder.EncodeMeshToBuffer(mesh, &buffer), "draco mesh encode");
  return std::vector<uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

std::unique_ptr<draco::Mesh> decode_frame(const uint8_t* bytes, size_t size) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes), size);
  draco::Decoder decoder;
  auto mesh = decoder.DecodeMeshFromBuffer(&buffer);
  require_ok(mesh.status(), "draco mesh decode");
  return std::move(mesh).value();
}

Coded encode_draco_mesh(const MeshSequence& s, double error_goal) {
  Coded out;
  {  // Edgebreaker's vertex order is the same for every frame: learn it once.
    const std::vector<uint8_t> bytes = encode_frame(*frame_mesh(s, true), 0);
    std::unique_ptr<draco::Mesh> decoded = decode_frame(bytes.data(), bytes.size());
    const draco::PointAttribute* ids = decoded->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    require(ids != nullptr, "draco mesh: the vertex ids did not survive");
    out.vertex_order.resize(decoded->num_points());
    for (uint32_t p = 0; p < decoded->num_points(); ++p) {
      ids->GetMappedValue(draco::PointIndex(p), &out.vertex_order[p]);
      require(out.vertex_order[p] < s.vertex_count, "draco mesh: vertex id out of range");
    }
  }
  std::unique_ptr<draco::Mesh> mesh = frame_mesh(s, false);
  int lo = kDracoMaxBits, hi = 0;
  for (size_t f = 0; f < s.frame_count(); ++f) {
    const int bits = set_frame(*mesh, s, f, error_goal);
    const std::vector<uint8_t> bytes = encode_frame(*mesh, bits);
    out.bytes.insert(out.bytes.end(), bytes.begin(), bytes.end());
    out.part_ends.push_back(out.bytes.size());
    lo = std::min(lo, bits);
    hi = std::max(hi, bits);
  }
  out.finest = lo == kDracoMaxBits;
  out.setting = bits_setting(lo, hi, " over the frames");
  return out;
}

std::vector<float> decode_draco_mesh(const Coded& c) {
  const size_t points = c.vertex_order.size();
  std::vector<float> out(c.part_ends.size() * points * 3);
  size_t begin = 0;
  for (size_t f = 0; f < c.part_ends.size(); ++f) {
    std::unique_ptr<draco::Mesh> mesh = decode_frame(c.bytes.data() + begin, c.part_ends[f] - begin);
    begin = c.part_ends[f];
    const draco::PointAttribute* position = mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    require(position && mesh->num_points() == points && position->data_type() == draco::DT_FLOAT32 &&
                position->num_components() == 3,
            "draco mesh decode: frame " + std::to_string(f) + " has another vertex layout than frame 0");
    for (uint32_t p = 0; p < points; ++p)
      std::memcpy(&out[(f * points + p) * 3], position->GetAddressOfMappedIndex(draco::PointIndex(p)), 12);
  }
  return out;
}

// ---- meshopt as gltfpack 0.18 -cc writes it (gltf/mesh.cpp optimizeMesh, gltf/stream.cpp) ----
//
// gltfpack puts the streams of one stride into one bufferView, in the order written (the base
// POSITION, then the targets), and meshopt-encodes each bufferView as one vertex buffer: part 0
// holds the 8-byte streams (base and int16 targets), part 1 the 4-byte ones (int8 targets).

void append_encoded(Coded& out, const std::vector<uint8_t>& view, size_t stride) {
  const size_t count = view.size() / stride;
  std::vector<uint8_t> encoded(meshopt_encodeVertexBufferBound(count, stride));
  encoded.resize(meshopt_encodeVertexBuffer(encoded.data(), encoded.size(), view.data(), count, stride));
  out.bytes.insert(out.bytes.end(), encoded.begin(), encoded.end());
  out.part_ends.push_back(out.bytes.size());
}

template <typename T>
void append_stream(std::vector<uint8_t>& view, const std::vector<int>& values) {
  for (int v : values) {
    const T t = T(v);
    const uint8_t* b = reinterpret_cast<const uint8_t*>(&t);
    view.insert(view.end(), b, b + sizeof(T));
  }
}

Coded encode_meshopt(const MeshSequence& s, double error_goal) {
  Coded out;
  const uint32_t V = s.vertex_count;
  const size_t F = s.frame_count();
  std::vector<uint32_t> indices = s.indices;
  meshopt_optimizeVertexCacheStrip(indices.data(), indices.data(), indices.size(), V);
  std::vector<uint32_t> remap(V);
  const size_t kept = meshopt_optimizeVertexFetchRemap(remap.data(), indices.data(), indices.size(), V);
  out.vertex_order.resize(kept);
  for (uint32_t v = 0; v < V; ++v)
    if (remap[v] != ~0u) out.vertex_order[remap[v]] = v;
  // Bounds of the base, padded by the largest |delta| of any target (prepareQuantizationPosition).
  float lo[3], hi[3], pad[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = s.frame(0)[size_t(out.vertex_order[0]) * 3 + size_t(k)];
  for (uint32_t v : out.vertex_order)
    for (size_t k = 0; k < 3; ++k) {
      const float base = s.frame(0)[size_t(v) * 3 + k];
      lo[k] = std::min(lo[k], base);
      hi[k] = std::max(hi[k], base);
      for (size_t f = 1; f < F; ++f) pad[k] = std::max(pad[k], std::fabs(s.frame(f)[size_t(v) * 3 + k] - base));
    }
  float scale = 0;
  for (int k = 0; k < 3; ++k) {
    out.offset[k] = lo[k] - pad[k];
    scale = std::max(scale, (hi[k] + pad[k]) - out.offset[k]);
  }
  // Base and delta are each rounded to the grid: the error is within one step.
  const int bits = bits_for_step(scale, error_goal, kGltfpackMaxBits);
  out.grid = scale / float((1 << bits) - 1);
  const float rscale = scale == 0.f ? 0.f : 1.f / scale;
  std::vector<uint8_t> view8, view4;
  std::vector<int> stream(kept * 4, 0);  // x y z and gltfpack's padding 0
  for (size_t i = 0; i < kept; ++i)
    for (size_t k = 0; k < 3; ++k)
      stream[i * 4 + k] = meshopt_quantizeUnorm((s.frame(0)[size_t(out.vertex_order[i]) * 3 + k] - out.offset[k]) * rscale, bits);
  append_stream<uint16_t>(view8, stream);
  for (size_t f = 1; f < F; ++f) {
    int largest = 0;
    for (size_t i = 0; i < kept; ++i)
      for (size_t k = 0; k < 3; ++k) {
        const size_t at = size_t(out.vertex_order[i]) * 3 + k;
        const float d = s.frame(f)[at] - s.frame(0)[at];
        const int q = meshopt_quantizeUnorm(std::fabs(d) * rscale, bits);
        stream[i * 4 + k] = d >= 0.f ? q : -q;
        largest = std::max(largest, q);
      }
    const bool int8 = largest <= 127;
    out.target_strides.push_back(int8 ? 4 : 8);
    if (int8)
      append_stream<int8_t>(view4, stream);
    else
      append_stream<int16_t>(view8, stream);
  }
  append_encoded(out, view8, 8);
  if (!view4.empty()) append_encoded(out, view4, 4);
  out.finest = bits == kGltfpackMaxBits;
  out.setting = "-vp " + std::to_string(bits);
  return out;
}

template <typename T>
std::vector<T> decode_meshopt_view(const Coded& c, size_t part, size_t streams) {
  const size_t begin = part == 0 ? 0 : c.part_ends[part - 1];
  const size_t count = streams * c.vertex_order.size();
  std::vector<T> view(count * 4);
  require(part < c.part_ends.size() && meshopt_decodeVertexBuffer(view.data(), count, 4 * sizeof(T), c.bytes.data() + begin,
                                                                  c.part_ends[part] - begin) == 0,
          "meshopt decode: bufferView " + std::to_string(part) + " is corrupt");
  return view;
}

// One frame: (base + delta) on the grid, then the node's scale and translation.
template <typename T>
void dequantize(float* frame, const uint16_t* base, const T* delta, size_t vertices, const Coded& c) {
  const float grid = c.grid, offset[3] = {c.offset[0], c.offset[1], c.offset[2]};  // not aliased by frame
  for (size_t i = 0; i < vertices; ++i)
    for (size_t k = 0; k < 3; ++k)
      frame[i * 3 + k] = float(int(base[i * 4 + k]) + int(delta[i * 4 + k])) * grid + offset[k];
}

std::vector<float> decode_meshopt(const Coded& c) {
  const size_t vertices = c.vertex_order.size(), F = c.frame_count;
  require(c.target_strides.size() + 1 == F, "meshopt decode: target count");
  const size_t int8_targets = size_t(std::count(c.target_strides.begin(), c.target_strides.end(), uint8_t(4)));
  // The 8-byte view decodes as uint16 (the base) and int16 (the targets) alike: same bits.
  const std::vector<uint16_t> view8 = decode_meshopt_view<uint16_t>(c, 0, F - int8_targets);
  const std::vector<int8_t> view4 = int8_targets ? decode_meshopt_view<int8_t>(c, 1, int8_targets) : std::vector<int8_t>();
  std::vector<float> out(F * vertices * 3);
  const std::vector<uint16_t> no_delta(vertices * 4, 0);
  dequantize(out.data(), view8.data(), no_delta.data(), vertices, c);
  size_t next8 = 1, next4 = 0;
  for (size_t f = 1; f < F; ++f) {
    float* frame = &out[f * vertices * 3];
    if (c.target_strides[f - 1] == 4)
      dequantize(frame, view8.data(), &view4[next4++ * vertices * 4], vertices, c);
    else
      dequantize(frame, view8.data(), reinterpret_cast<const int16_t*>(&view8[next8++ * vertices * 4]), vertices, c);
  }
  return out;
}

}  // namespace

const std::vector<Coder>& all_coders() {
  static const std::vector<Coder> coders = {Coder::draco_keyframe, Coder::draco_mesh, Coder::meshopt};
  return coders;
}

const char* coder_name(Coder coder) {
  switch (coder) {
    case Coder::draco_keyframe: return "draco_keyframe";
    case Coder::draco_mesh: return "draco_mesh";
    case Coder::meshopt: return "meshopt";
  }
  return "?";
}

Coded encode(Coder coder, const MeshSequence& sequence, double error_goal) {
  require(sequence.vertex_count > 0 && sequence.frame_count() > 0 && sequence.times.size() == sequence.frame_count(),
          "peers: an empty sequence");
  Coded out = coder == Coder::draco_keyframe ? encode_draco_keyframe(sequence, error_goal)
              : coder == Coder::draco_mesh   ? encode_draco_mesh(sequence, error_goal)
                                             : encode_meshopt(sequence, error_goal);
  out.coder = coder;
  out.vertex_count = sequence.vertex_count;
  out.frame_count = uint32_t(sequence.frame_count());
  return out;
}

std::vector<float> decode(const Coded& coded) {
  switch (coded.coder) {
    case Coder::draco_keyframe: return decode_draco_keyframe(coded);
    case Coder::draco_mesh: return decode_draco_mesh(coded);
    case Coder::meshopt: return decode_meshopt(coded);
  }
  return {};
}

std::vector<float> in_original_order(const Coded& coded, const std::vector<float>& decoded, const MeshSequence& original) {
  if (coded.vertex_order.empty()) return decoded;
  const size_t V = original.vertex_count, n = coded.vertex_order.size();
  require(decoded.size() == original.frame_count() * n * 3, "peers: decoded size");
  std::vector<float> out = original.positions;
  for (size_t f = 0; f < original.frame_count(); ++f)
    for (size_t i = 0; i < n; ++i)
      std::memcpy(&out[(f * V + coded.vertex_order[i]) * 3], &decoded[(f * n + i) * 3], 12);
  return out;
}

Matched encode_matched(Coder coder, const MeshSequence& sequence, double max_error) {
  Matched m;
  // The grids follow from the goal, so the first encode holds but for rounding; 16 tries reach
  // 5 bits finer than it. Past that the coder does not do what it says: give up, unmatched.
  double goal = max_error;
  for (int attempt = 0; attempt < 16; ++attempt, goal *= 0.8) {
    m.coded = encode(coder, sequence, goal);
    m.goal = goal;
    const std::vector<float> decoded = in_original_order(m.coded, decode(m.coded), sequence);
    const ErrorMetrics e = compare_positions(sequence.positions.data(), decoded.data(), sequence.vertex_count, sequence.frame_count());
    m.max_abs = e.max_abs;
    m.kg = e.kg;
    m.matched = e.max_abs <= max_error;
    if (m.matched || m.coded.finest) break;
  }
  return m;
}

}  // namespace strata::peers
