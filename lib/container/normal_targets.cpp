// The NORMAL and TANGENT morph targets of a compressed primitive (spec: "Normals and tangents").
//
// Authored targets are kept unless regenerating them from the decoded positions is measured to
// give the same normals (auto) or the user asks for it. Kept targets stay ordinary glTF
// accessors, so every glTF reader applies them; they are stored as int8 normalized deltas
// (KHR_mesh_quantization), 4 bytes per vertex instead of 12, which moves a normal by at most
// 0.4 degrees. The two other codings considered are measured, not written: the int8 targets
// through meshoptimizer's vertex codec (what EXT_meshopt_compression would store), and the int8
// residual against the regenerated normal (what predicting from it would code).
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "common/error.h"
#include "container/internal.h"
#include "gltf/accessor.h"
#include "gltf/json_util.h"

namespace strata::container::detail {

namespace {

using gltf::detail::array_size;
using gltf::detail::index_value;
using gltf::detail::member;

// One VEC3 per vertex of an attribute or target accessor, checked against the vertex count.
std::vector<float> read_vec3(const gltf::Document& input, const json& slot, uint32_t vertex_count, const std::string& where) {
  const int index = int(index_value(slot, array_size(input.json, "accessors", input.name), where));
  const gltf::AccessorInfo info = gltf::accessor_info(input, index);
  require(info.components == 3 && info.count == vertex_count,
          where + ": not a VEC3 with one element per vertex (" + std::to_string(vertex_count) + ")");
  return gltf::read_accessor_floats(input, index);
}

int8_t to_snorm8(float x) { return int8_t(std::lround(std::clamp(x, -1.0f, 1.0f) * 127.0f)); }
float from_snorm8(int8_t q) { return std::max(float(q) / 127.0f, -1.0f); }  // glTF 2.0, 3.11

// int8 xyz padded to 4 bytes per vertex (the alignment glTF requires of vertex attributes).
std::vector<uint8_t> snorm8_vertices(const float* xyz, uint32_t vertex_count) {
  std::vector<uint8_t> bytes(size_t(vertex_count) * 4, 0);
  for (size_t v = 0; v < vertex_count; ++v)
    for (size_t k = 0; k < 3; ++k) bytes[v * 4 + k] = uint8_t(to_snorm8(xyz[v * 3 + k]));
  return bytes;
}

uint64_t meshopt_vertex_bytes(const std::vector<uint8_t>& vertices, uint32_t vertex_count) {
  std::vector<unsigned char> out(meshopt_encodeVertexBufferBound(vertex_count, 4));
  return meshopt_encodeVertexBuffer(out.data(), out.size(), vertices.data(), vertex_count, 4);
}

// Writes one delta target (V * 3 floats) as a new accessor and replaces `delta` by what a reader
// gets back from it: no data when all are zero, int8 normalized when every value fits in [-1, 1],
// else float.
int store_delta(gltf::Document& doc, std::vector<size_t>& refs, std::vector<float>& delta, uint32_t vertex_count,
                NormalsReport& report, bool* quantized) {
  report.float_bytes += uint64_t(vertex_count) * 12;
  refs.push_back(1);
  if (std::all_of(delta.begin(), delta.end(), [](float x) { return x == 0.0f; })) {
    // An accessor without bufferView reads as zeros (glTF 2.0, 3.6.2.3): no bytes at all.
    doc.json["accessors"].push_back({{"componentType", 5126}, {"count", vertex_count}, {"type", "VEC3"}});
    return int(doc.json["accessors"].size() - 1);
  }
  const bool fits = std::all_of(delta.begin(), delta.end(), [](float x) { return x >= -1.0f && x <= 1.0f; });
  if (!fits) {
    report.stored_bytes += uint64_t(vertex_count) * 12;
    return gltf::add_float_accessor(doc, delta.data(), vertex_count, "VEC3", false, 34962);
  }
  const std::vector<uint8_t> bytes = snorm8_vertices(delta.data(), vertex_count);
  for (size_t v = 0; v < vertex_count; ++v)
    for (size_t k = 0; k < 3; ++k) delta[v * 3 + k] = from_snorm8(int8_t(bytes[v * 4 + k]));
  report.stored_bytes += bytes.size();
  report.meshopt_bytes += meshopt_vertex_bytes(bytes, vertex_count);
  const int view = gltf::add_buffer_view(doc, bytes.data(), bytes.size(), 34962);
  doc.json["bufferViews"][size_t(view)]["byteStride"] = 4;
  doc.json["accessors"].push_back({{"bufferView", view}, {"componentType", 5120}, {"normalized", true},
                                   {"count", vertex_count}, {"type", "VEC3"}});
  *quantized = true;
  return int(doc.json["accessors"].size() - 1);
}

// The authored deltas of one target attribute, frame-major ((F - 1) * V * 3 floats, zero for a
// target without it), and whether any target has it.
std::vector<float> authored_deltas(const gltf::Document& input, const json& in_targets, const char* name,
                                   uint32_t vertex_count, bool* any, const std::string& where) {
  const size_t per_frame = size_t(vertex_count) * 3;
  std::vector<float> out(in_targets.size() * per_frame, 0.0f);
  *any = false;
  for (size_t t = 0; t < in_targets.size(); ++t) {
    const json* slot = member(in_targets[t], name);
    if (!slot) continue;
    *any = true;
    std::vector<float> d = read_vec3(input, *slot, vertex_count, where + ".targets[" + std::to_string(t) + "]." + name);
    std::copy(d.begin(), d.end(), out.begin() + std::ptrdiff_t(t * per_frame));
  }
  return out;
}

// Writes the targets' `name` accessors from `deltas` (replaced by what readers get back). Targets
// that share an input accessor share the output one.
void store_targets(const json& in_targets, const char* name, std::vector<float>& deltas, gltf::Document& doc,
                   std::vector<size_t>& refs, json& targets, uint32_t vertex_count, NormalsReport& report, bool* quantized,
                   int* stored) {
  const size_t per_frame = size_t(vertex_count) * 3;
  std::map<size_t, std::pair<int, size_t>> written;  // input accessor -> output accessor, its target
  for (size_t t = 0; t < in_targets.size(); ++t) {
    const json* slot = member(in_targets[t], name);
    if (!slot) continue;
    const size_t input_accessor = slot->get<size_t>();  // checked by authored_deltas
    auto it = written.find(input_accessor);
    if (it == written.end()) {
      std::vector<float> d(deltas.begin() + std::ptrdiff_t(t * per_frame), deltas.begin() + std::ptrdiff_t((t + 1) * per_frame));
      const int acc = store_delta(doc, refs, d, vertex_count, report, quantized);
      std::copy(d.begin(), d.end(), deltas.begin() + std::ptrdiff_t(t * per_frame));
      it = written.emplace(input_accessor, std::make_pair(acc, t)).first;
      ++*stored;
    } else {
      const size_t from = it->second.second * per_frame;
      std::copy(deltas.begin() + std::ptrdiff_t(from), deltas.begin() + std::ptrdiff_t(from + per_frame),
                deltas.begin() + std::ptrdiff_t(t * per_frame));
    }
    if (input_accessor < refs.size() && refs[input_accessor] > 0) --refs[input_accessor];
    targets[t][name] = it->second.first;
  }
}

}  // namespace

NormalsReport code_normal_targets(const gltf::Document& input, const json& in_prim, gltf::Document& doc,
                                  std::vector<size_t>& refs, json& targets, const std::vector<float>& decoded,
                                  const std::vector<uint32_t>& indices, uint32_t vertex_count, NormalsMode mode,
                                  bool* quantized, const std::string& where) {
  // Memory: at most two arrays of (F - 1) * V * 3 floats at a time (the authored targets and the
  // regenerated or shown ones), the size of the two frame copies the codec run no longer holds
  // (what a viewer shows, the encoder's tables), which kEncodeFrameCopies counts.
  NormalsReport report;
  const json& in_targets = in_prim["targets"];
  const size_t frames = in_targets.size() + 1;
  {
    bool any_tangent = false;
    std::vector<float> tangents = authored_deltas(input, in_targets, "TANGENT", vertex_count, &any_tangent, where);
    if (any_tangent) {
      int stored = 0;
      store_targets(in_targets, "TANGENT", tangents, doc, refs, targets, vertex_count, report, quantized, &stored);
      report.tangent_targets = stored;
    }
  }

  std::vector<float> authored = authored_deltas(input, in_targets, "NORMAL", vertex_count, &report.authored_targets, where);
  const json* base_slot = member(in_prim["attributes"], "NORMAL");
  if (!base_slot) {
    // Nothing to regenerate from (decoders regenerate only over a NORMAL attribute).
    if (!report.authored_targets) return report;
    int stored = 0;
    store_targets(in_targets, "NORMAL", authored, doc, refs, targets, vertex_count, report, quantized, &stored);
    report.action = "kept";
    return report;
  }
  const std::vector<float> base = read_vec3(input, *base_slot, vertex_count, where + ".attributes.NORMAL");
  std::vector<float> regenerated = regenerated_normal_targets(decoded.data(), vertex_count, frames, indices);
  const AngleStats regen = normal_angles(base, authored, regenerated);
  report.regenerated_p99 = regen.p99;
  report.regenerated_max = regen.max;

  bool regenerate = mode == NormalsMode::kRegenerate;
  // A mesh sequence without NORMAL targets carries frame 0's normals only: auto regenerates them.
  if (mode == NormalsMode::kAuto)
    regenerate = !report.authored_targets || regen.p99 <= kRegenerateToleranceDegrees;
  if (regenerate) {
    report.action = "regenerated";
    report.shown_p99 = regen.p99;
    report.shown_max = regen.max;
    return report;
  }
  if (!report.authored_targets) {
    report.action = "static";  // kept as authored: no NORMAL targets
    return report;
  }
  // What predicting from the regenerated normal would code: the residual, as int8, measured.
  const size_t per_frame = size_t(vertex_count) * 3;
  std::vector<float> residual(per_frame);
  for (size_t t = 0; t + 1 < frames; ++t) {
    if (!member(in_targets[t], "NORMAL")) continue;
    for (size_t i = 0; i < per_frame; ++i) residual[i] = authored[t * per_frame + i] - regenerated[t * per_frame + i];
    report.meshopt_residual_bytes += meshopt_vertex_bytes(snorm8_vertices(residual.data(), vertex_count), vertex_count);
  }

  std::vector<float>& shown = regenerated;  // no longer needed: reused for what readers get back
  shown = authored;
  int stored = 0;
  store_targets(in_targets, "NORMAL", shown, doc, refs, targets, vertex_count, report, quantized, &stored);
  const AngleStats kept = normal_angles(base, authored, shown);
  report.action = "kept";
  report.shown_p99 = kept.p99;
  report.shown_max = kept.max;
  return report;
}

}  // namespace strata::container::detail
