// encode_document: a plain glTF document in, the same document with STRATA_morph_compression out.
//
// Per animated primitive: Draco codes the connectivity and every static attribute (not POSITION:
// the decoder takes the base from frame 0 of the stream, so Draco's position quantization never
// adds error and costs nothing). The encoder decodes its own Draco bytes and decomposes the
// connectivity as Draco returns it, which is what every decoder will see. The stream is decoded
// again to give the target accessors their exact min/max and to measure the error.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "common/error.h"
#include "container/container.h"
#include "container/internal.h"
#include "gltf/accessor.h"
#include "gltf/compact.h"
#include "gltf/json_util.h"
#include "gltf/prune.h"
#include "metrics/metrics.h"

namespace strata::container {

using detail::json;
using gltf::detail::array_size;
using gltf::detail::find_index;
using gltf::detail::get_index;
using gltf::detail::index_value;
using gltf::detail::member;

namespace {

// What a glTF viewer shows of every glTF vertex for frame k: the base (frame 0) plus the delta
// target, in float, of the vertex's point.
std::vector<float> viewer_frames(const std::vector<float>& decoded, const detail::Weld& weld, size_t frames) {
  const size_t points = size_t(weld.point_count) * 3;
  std::vector<float> out(frames * weld.vertex_count * 3);
  for (size_t k = 0; k < frames; ++k)
    for (uint32_t v = 0; v < weld.vertex_count; ++v)
      for (size_t c = 0; c < 3; ++c) {
        const size_t i = size_t(weld.point_of_vertex[v]) * 3 + c;
        const float base = decoded[i];
        out[(k * weld.vertex_count + v) * 3 + c] = base + detail::target_delta(base, decoded[k * points + i]);
      }
  return out;
}

// The error bound as it holds for what a viewer shows: the stream's bound on the grid values
// g * step, plus their rounding to binary32 (at most half an ulp of the largest coordinate, and
// the binary64 product's own rounding, far below the other half ulp), plus how far base + delta
// moves a coordinate from its decoded value (measured: target_delta makes it 0 almost everywhere).
// (Per point: every glTF vertex a viewer shows is its point's base + delta.)
double shown_error_bound(double stream_bound, const std::vector<float>& decoded, size_t values_per_frame) {
  float largest = 0;
  double moved = 0;
  for (size_t i = 0; i < decoded.size(); ++i) {
    largest = std::max(largest, std::abs(decoded[i]));
    const float base = decoded[i % values_per_frame];
    const float shown = base + detail::target_delta(base, decoded[i]);
    moved = std::max(moved, std::abs(double(shown) - double(decoded[i])));
  }
  const double ulp = double(std::nextafter(largest, std::numeric_limits<float>::infinity())) - double(largest);
  return stream_bound + ulp + moved;
}

struct Encoded {
  EncodeOptions options;  // what the stream was coded with (the searched step among them)
  Stream stream;
  std::vector<float> decoded;  // all frames as the stream decodes them
  ErrorMetrics metrics;        // of what a viewer shows (base + delta) against the original
  double shown_error_bound = 0;  // what the metrics' max_abs is guaranteed to stay within
};

// What a primitive's stream codes: the sequence of its points (the glTF vertices themselves
// when nothing is welded), and how the glTF vertices the error is measured on map to them.
struct CodedSequence {
  const MeshSequence& points;
  const MeshSequence& original;  // glTF vertices
  const detail::Weld& weld;
};

Encoded run_codec(const CodedSequence& s, const Layers& layers, const EncodeOptions& o) {
  Encoded e;
  e.options = o;
  e.stream = encode_sequence(s.points, layers, o);
  // Our own stream of a sequence already in memory: no cap beyond the machine's.
  e.decoded = decode_sequence(e.stream, layers, e.stream.header.layer_count, std::numeric_limits<uint64_t>::max());
  std::vector<float> shown = viewer_frames(e.decoded, s.weld, s.original.frame_count());
  e.metrics = compare_positions(s.original.positions.data(), shown.data(), s.original.vertex_count, s.original.frame_count());
  e.shown_error_bound = shown_error_bound(e.stream.header.error_bound, e.decoded, size_t(s.weld.point_count) * 3);
  return e;
}

double frame0_diagonal(const MeshSequence& s) {
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = s.positions[size_t(k)];
  for (uint32_t v = 0; v < s.vertex_count; ++v)
    for (int k = 0; k < 3; ++k) {
      double x = s.positions[size_t(v) * 3 + size_t(k)];
      lo[k] = std::min(lo[k], x);
      hi[k] = std::max(hi[k], x);
    }
  double d = 0;
  for (int k = 0; k < 3; ++k) d += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(d);
}

// The coarsest step whose KG is at most `target`, by running the codec: a secant step on the
// (nearly proportional) KG(step) curve, kept inside the bracket, then bisection.
Encoded search_step(const CodedSequence& s, const Layers& layers, const ContainerOptions& options, const std::string& label,
                    int* runs) {
  const double target = options.target_kg;
  double diag = frame0_diagonal(s.points);
  double d = diag > 0 ? diag / 4096.0 : 1e-3;
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  Encoded best;
  bool have = false;
  *runs = 0;
  for (int it = 0; it < 16; ++it) {
    EncodeOptions o = options.codec;
    o.step = d;
    Encoded e = run_codec(s, layers, o);
    ++*runs;
    double kg = e.metrics.kg;
    if (options.progress)
      options.progress(label + ": step " + std::to_string(d) + " -> KG " + std::to_string(kg));
    if (kg <= target) {
      if (d > lo) {
        lo = d;
        best = std::move(e);
        have = true;
      }
    } else {
      hi = std::min(hi, d);
    }
    if (have && hi < std::numeric_limits<double>::infinity() && hi / lo < 1.01) break;
    double guess = (kg > 0 && std::isfinite(kg)) ? d * target / kg * 0.995 : d * 4;
    if (have && std::isfinite(hi)) {
      if (!(guess > lo * 1.002 && guess < hi * 0.998)) guess = std::sqrt(lo * hi);
    } else if (have) {
      guess = std::min(std::max(guess, lo * 1.02), lo * 8);
    } else {
      guess = std::max(std::min(guess, hi * 0.98), hi / 8);
    }
    d = guess;
  }
  require(have, label + ": no quantization step reaches KG " + std::to_string(target));
  return best;
}

int quantization_bits(const std::string& name) {
  if (name == "NORMAL") return 12;
  if (name.compare(0, 9, "TEXCOORD_") == 0) return 14;
  if (name.compare(0, 6, "COLOR_") == 0) return 12;
  return 0;  // TANGENT, WEIGHTS_n, JOINTS_n, custom: unquantized (exact)
}

// Skin weights and tangents as KHR_mesh_quantization and gltfpack store them, so that Draco (which
// codes integer attributes exactly and quantizes only NORMAL, TEX_COORD and COLOR floats) codes
// them compactly: float WEIGHTS_0 (the only weight set) as normalized unsigned shorts whose sum
// per vertex stays exactly 65535 (a weight above 0 stays above 0), float TANGENT as normalized shorts (w stays exactly +-1).
// Changes each value by at most 1/65535 (tangents: 1/32767), the largest weight of a vertex by
// what makes the sum exact too (the input's sums are within 2^-12 of 1, else left as they are). Returns whether
// KHR_mesh_quantization is needed (the tangent; weights as unsigned shorts are core glTF).
bool quantize_for_draco(detail::DracoAttribute& a, bool several_weight_sets) {
  if (a.component_type != 5126) return false;
  const size_t values = a.bytes.size() / 4;
  std::vector<float> f(values);
  std::memcpy(f.data(), a.bytes.data(), values * 4);
  std::vector<uint8_t> out(values * 2);
  auto put = [&](size_t i, long q) {
    out[2 * i] = uint8_t(q & 0xff);
    out[2 * i + 1] = uint8_t((q >> 8) & 0xff);
  };
  if (a.name == "WEIGHTS_0" && !several_weight_sets) {
    const size_t n = size_t(a.components);
    for (size_t v = 0; v < values / n; ++v) {
      double sum = 0;
      for (size_t c = 0; c < n; ++c) {
        const float w = f[v * n + c];
        if (!(w >= 0 && w <= 1)) return false;
        sum += w;
      }
      if (!(std::abs(sum - 1) <= 0x1p-12)) return false;  // not normalized: left exact
      long q[4], total = 0;
      size_t big = 0;
      for (size_t c = 0; c < n; ++c) {
        // A weight above 0 stays above 0: its joint is still used (the validator warns otherwise).
        q[c] = f[v * n + c] > 0 ? std::max(1l, std::lround(f[v * n + c] * 65535.0)) : 0;
        total += q[c];
        if (q[c] > q[big]) big = c;
      }
      q[big] += 65535 - total;  // the largest weight takes the rounding (stays in 0..65535)
      for (size_t c = 0; c < n; ++c) put(v * n + c, q[c]);
    }
    a.bytes = std::move(out);
    a.component_type = 5123;
    a.normalized = true;
    return false;
  }
  if (a.name == "TANGENT" && a.components == 4) {
    for (size_t i = 0; i < values; ++i) {
      if (!(f[i] >= -1 && f[i] <= 1)) return false;
      put(i, std::lround(double(f[i]) * 32767.0));
    }
    a.bytes = std::move(out);
    a.component_type = 5122;
    a.normalized = true;
    return true;
  }
  return false;
}

// The primitive's attributes (all but those in `skip`) read for Draco, in key order.
std::vector<detail::DracoAttribute> static_attributes(const gltf::Document& input, const json& prim, bool with_position,
                                                      const std::string& where, bool* mesh_quantization) {
  std::vector<detail::DracoAttribute> out;
  const size_t accessors = array_size(input.json, "accessors", input.name);
  const json* attributes = member(prim, "attributes");
  require(attributes && attributes->is_object(), where + ".attributes: missing");
  for (auto it = attributes->begin(); it != attributes->end(); ++it) {
    if (it.key() == "POSITION" && !with_position) continue;
    int index = int(index_value(*it, accessors, where + ".attributes." + it.key()));
    gltf::AccessorInfo info = gltf::accessor_info(input, index);
    require(info.components >= 1 && info.components <= 4,
            where + ".attributes." + it.key() + ": matrices cannot be coded with Draco");
    detail::DracoAttribute a;
    a.name = it.key();
    a.component_type = info.component_type;
    a.components = info.components;
    a.normalized = info.normalized;
    a.bytes = detail::accessor_bytes(input, index);
    a.quantization_bits = quantization_bits(a.name);
    *mesh_quantization |= quantize_for_draco(a, attributes->contains("WEIGHTS_1"));
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<uint32_t> primitive_indices(const gltf::Document& input, const json& prim, size_t vertex_count,
                                        const std::string& where) {
  if (member(prim, "indices"))
    return gltf::read_indices(input, int(get_index(prim, "indices", array_size(input.json, "accessors", input.name), where)));
  std::vector<uint32_t> indices(vertex_count);
  for (size_t i = 0; i < vertex_count; ++i) indices[i] = uint32_t(i);
  return indices;
}

// Gives the primitive its KHR_draco_mesh_compression object and strips the data of the accessors
// Draco now carries (indices and the listed attributes).
void attach_draco(gltf::Document& doc, std::vector<size_t>& refs, json& prim, const detail::DracoMesh& draco,
                  const std::vector<detail::DracoAttribute>& attributes, size_t index_count, uint32_t vertex_count) {
  json ext = {{"bufferView", gltf::add_buffer_view(doc, draco.bytes.data(), draco.bytes.size(), 0)},
              {"attributes", json::object()}};
  for (size_t i = 0; i < attributes.size(); ++i) {
    int acc = detail::own_accessor(doc, refs, prim["attributes"][attributes[i].name], "attributes." + attributes[i].name);
    prim["attributes"][attributes[i].name] = acc;
    json& accessor = doc.json["accessors"][size_t(acc)];
    detail::strip_data(accessor);
    if (accessor.value("componentType", 0) != attributes[i].component_type) {  // quantize_for_draco changed it
      accessor["componentType"] = attributes[i].component_type;
      accessor["normalized"] = true;
      accessor.erase("min");  // optional here, and given as floats
      accessor.erase("max");
    }
    ext["attributes"][attributes[i].name] = draco.unique_ids[i];
  }
  if (prim.contains("indices")) {
    int acc = detail::own_accessor(doc, refs, prim["indices"], "indices");
    prim["indices"] = acc;
    detail::strip_data(doc.json["accessors"][size_t(acc)]);
  } else {
    int type = vertex_count < 255 ? 5121 : vertex_count < 65535 ? 5123 : 5125;
    prim["indices"] = detail::new_accessor(doc, refs, type, index_count, "SCALAR");
  }
  prim["extensions"][kDracoName] = ext;
}

std::string frame_order_name(uint32_t group_size) {
  return group_size == 1 ? "lopc" : group_size == 2 ? "lbpc" : "hier";
}

// `mesh_quantization` is set when an attribute or a NORMAL/TANGENT target became
// KHR_mesh_quantization data.
void encode_primitive(const gltf::Document& input, gltf::Document& doc, std::vector<size_t>& refs,
                      const gltf::SequencePrimitive& sp, const ContainerOptions& options, PrimitiveReport& report,
                      bool* mesh_quantization) {
  json& prim = doc.json["meshes"][size_t(sp.mesh)]["primitives"][size_t(sp.primitive)];
  const json& in_prim = input.json["meshes"][size_t(sp.mesh)]["primitives"][size_t(sp.primitive)];
  std::string where = input.name + ": meshes[" + std::to_string(sp.mesh) + "].primitives[" + std::to_string(sp.primitive) + "]";
  const MeshSequence& original = sp.sequence;
  const uint32_t V = original.vertex_count;
  const size_t F = original.frame_count();

  // Draco first: the stream is coded on the connectivity as Draco decodes it.
  std::vector<detail::DracoAttribute> attributes = static_attributes(input, in_prim, false, where, mesh_quantization);
  detail::DracoChoice choice;
  try {
    choice = detail::draco_encode_animated(V, original.indices, attributes, options.edgebreaker, where);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  const detail::DracoMesh& draco = choice.mesh;
  const std::vector<uint32_t>& indices = choice.indices;

  // The stream codes every distinct position trajectory once (spec: "Welded vertices"): split
  // copies of a seam or a triangle soup are one point, so layers and predictions see the surface.
  // Without welding the stream's copy table keeps the copies together at 8 bytes each; the weld
  // map replaces it where it is smaller (a bit per vertex, about a byte per copy), and then the
  // stream also codes fewer vertices. So a mesh with a stray copy or two stays as it was.
  detail::Weld weld = options.weld ? detail::weld_trajectories(original) : detail::identity_weld(V);
  if (detail::weld_map_bytes(weld).size() >= 8 * uint64_t(V - weld.point_count)) weld = detail::identity_weld(V);
  const MeshSequence s = detail::weld_sequence(original, weld, indices);
  const uint32_t W = weld.point_count;
  Layers layers = decompose(s.indices.data(), s.indices.size(), W, options.layers);
  std::string label = "mesh " + std::to_string(sp.mesh) + " primitive " + std::to_string(sp.primitive);
  if (options.progress)
    options.progress(label + ": " + std::to_string(V) + " vertices" +
                     (weld.identity() ? std::string() : " (" + std::to_string(W) + " distinct trajectories)") + ", " +
                     std::to_string(F) + " frames, " + std::to_string(layers.layer_count) + " layers");
  const CodedSequence coded{s, original, weld};
  Encoded e;
  if (options.target_kg > 0) {
    e = search_step(coded, layers, options, label, &report.search_steps);
  } else {
    e = run_codec(coded, layers, options.codec);
  }
  const StreamHeader& h = e.stream.header;

  // Bytes: Draco, the stream header, one bufferView per layer.
  attach_draco(doc, refs, prim, draco, attributes, indices.size(), V);
  std::vector<uint64_t> chunk_sizes;
  for (const auto& c : e.stream.layer_chunks) chunk_sizes.push_back(c.size());
  std::vector<uint8_t> header = serialize_header(h, chunk_sizes);
  json ext;
  ext["header"] = gltf::add_buffer_view(doc, header.data(), header.size(), 0);
  ext["layers"] = json::array();
  for (const auto& c : e.stream.layer_chunks) ext["layers"].push_back(gltf::add_buffer_view(doc, c.data(), c.size(), 0));
  ext["vertexCount"] = h.vertex_count;  // the stream's points
  ext["frameCount"] = F;
  ext["layerCount"] = h.layer_count;
  ext["step"] = quantization_step(h);
  ext["frameOrder"] = frame_order_name(h.group_size);
  ext["groupSize"] = h.group_size;
  ext["keyframeInterval"] = h.keyframe_interval;
  if (choice.edgebreaker) ext["dracoVertexMap"] = draco.vertex_map_id;
  if (!weld.identity()) {
    std::vector<uint8_t> map = detail::weld_map_bytes(weld);
    ext["weldMap"] = gltf::add_buffer_view(doc, map.data(), map.size(), 0);
    report.weld_map_bytes = map.size();
  }
  prim["extensions"][kExtensionName] = ext;

  // POSITION: no data; the decoder fills it with frame 0 of the stream. Exact min/max of that
  // (over the points: every point is some glTF vertex's position).
  const size_t per_frame = size_t(W) * 3;
  int pos = detail::own_accessor(doc, refs, prim["attributes"]["POSITION"], where + ".attributes.POSITION");
  prim["attributes"]["POSITION"] = pos;
  json& pa = doc.json["accessors"][size_t(pos)];
  detail::strip_data(pa);
  pa.erase("normalized");
  pa["componentType"] = 5126;
  detail::float_min_max(e.decoded.data(), W, 3, &pa["min"], &pa["max"]);

  // Targets: POSITION deltas without data (min/max exact), NORMAL and TANGENT as
  // code_normal_targets decides, any other target attribute kept as it is.
  json targets = json::array();
  std::vector<float> delta(per_frame);
  for (size_t k = 1; k < F; ++k) {
    json t = in_prim["targets"][k - 1];
    t.erase("NORMAL");
    t.erase("TANGENT");
    int acc = t.contains("POSITION") ? detail::own_accessor(doc, refs, t["POSITION"], where + ".targets.POSITION")
                                     : detail::new_accessor(doc, refs, 5126, V, "VEC3");
    t["POSITION"] = acc;
    for (size_t i = 0; i < per_frame; ++i) delta[i] = detail::target_delta(e.decoded[i], e.decoded[k * per_frame + i]);
    json& ta = doc.json["accessors"][size_t(acc)];
    detail::strip_data(ta);
    ta.erase("normalized");
    ta["componentType"] = 5126;
    detail::float_min_max(delta.data(), W, 3, &ta["min"], &ta["max"]);
    targets.push_back(t);
  }
  // Normals are per glTF vertex (split copies differ there): the decoded frames of every vertex.
  const std::vector<float> vertex_frames =
      weld.identity() ? e.decoded : detail::gather_positions(e.decoded, W, F, weld.point_of_vertex);
  report.normals = detail::code_normal_targets(input, in_prim, doc, refs, targets, vertex_frames, indices, V,
                                               options.normals, mesh_quantization, where);
  if (report.normals.action == "kept" || report.normals.action == "static")
    prim["extensions"][kExtensionName]["normals"] = "stored";
  prim["targets"] = targets;

  report.mesh = sp.mesh;
  report.primitive = sp.primitive;
  report.vertices = V;
  report.points = W;
  report.frames = uint32_t(F);
  report.layers = h.layer_count;
  report.step = quantization_step(h);
  report.error_bound = e.shown_error_bound;
  report.stream_error_bound = h.error_bound;
  report.kg = e.metrics.kg;
  report.max_abs = e.metrics.max_abs;
  report.draco_bytes = draco.bytes.size();
  report.draco_sequential_bytes = choice.sequential_bytes;
  report.edgebreaker = choice.edgebreaker;
  report.header_bytes = header.size();
  report.layer_bytes = chunk_sizes;
}

// A static triangle primitive (no targets) through Draco, POSITION included and quantized so
// that its error stays within `bound`. Returns nothing (primitive untouched) when Draco cannot
// carry it.
std::optional<StaticPrimitiveReport> encode_static(const gltf::Document& input, gltf::Document& doc,
                                                   std::vector<size_t>& refs, size_t m, size_t p, double bound,
                                                   bool* mesh_quantization) {
  const json& in_prim = input.json["meshes"][m]["primitives"][p];
  if (!in_prim.contains("attributes") || !in_prim["attributes"].contains("POSITION")) return {};
  std::string where = input.name + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
  if (gltf::detail::get_uint(in_prim, "mode", 4, where) != 4 || in_prim.contains("targets")) return {};
  if (in_prim.contains("extensions") && in_prim["extensions"].contains(kDracoName)) return {};
  int position = int(get_index(in_prim["attributes"], "POSITION", array_size(input.json, "accessors", input.name),
                               where + ".attributes"));
  gltf::AccessorInfo info = gltf::accessor_info(input, position);
  if (info.count > 0xffffffffu || info.components != 3) return {};
  uint32_t V = uint32_t(info.count);
  std::vector<uint32_t> indices = primitive_indices(input, in_prim, V, where);
  if (indices.empty() || indices.size() % 3 != 0 || uint64_t(V) > 3 * uint64_t(indices.size() / 3)) return {};
  bool mesh_quantized = false;  // reported only when Draco carries the primitive
  std::vector<detail::DracoAttribute> attributes = static_attributes(input, in_prim, true, where, &mesh_quantized);
  StaticPrimitiveReport report;
  report.mesh = int(m);
  report.primitive = int(p);
  std::vector<float> xyz;  // float POSITION: the values Draco quantizes
  size_t quantized = attributes.size();
  for (size_t i = 0; i < attributes.size(); ++i) {
    detail::DracoAttribute& a = attributes[i];
    if (a.name != "POSITION" || a.component_type != 5126) continue;
    xyz = gltf::read_accessor_floats(input, position);
    quantized = i;
    double range = 0, magnitude = 0;
    for (int k = 0; k < 3; ++k) {
      double lo = xyz[size_t(k)], hi = lo;
      for (uint32_t v = 0; v < V; ++v) {
        lo = std::min(lo, double(xyz[size_t(v) * 3 + size_t(k)]));
        hi = std::max(hi, double(xyz[size_t(v) * 3 + size_t(k)]));
      }
      range = std::max(range, hi - lo);
      magnitude = std::max({magnitude, std::abs(lo), std::abs(hi)});
    }
    // Draco's grid: range / (2^bits - 1), error at most half of that.
    int bits = 1;
    while (bits < 30 && range / (std::ldexp(1.0, bits) - 1) / 2 > bound) ++bits;
    a.quantization_bits = bits;
    report.position_bits = bits;
    // Plus the float rounding of Draco's arithmetic: (x - min) * (1 / step) to the grid, then
    // q * step + min back, each operation within half an ulp of its result (at most the range or
    // the magnitude of the coordinates).
    report.error_bound = range / (std::ldexp(1.0, bits) - 1) / 2 + (6 * range + magnitude) * std::ldexp(1.0, -24);
  }
  detail::DracoMesh draco;
  try {
    draco = detail::draco_encode(V, indices, attributes, {});
    if (quantized < attributes.size()) {
      std::vector<float> decoded = detail::draco_decoded_floats(draco, quantized, 3, V, indices.size(), where);
      for (size_t i = 0; i < xyz.size(); ++i)
        report.max_abs = std::max(report.max_abs, std::abs(double(decoded[i]) - double(xyz[i])));
    }
  } catch (const Error&) {
    return {};
  }
  json& prim = doc.json["meshes"][m]["primitives"][p];
  attach_draco(doc, refs, prim, draco, attributes, indices.size(), V);
  *mesh_quantization |= mesh_quantized;
  return report;
}

// A weights output accessor whose every keyframe is all zeros or has exactly one weight of 1
// (the rest 0) becomes sparse: the zeros need no bytes. Returns the bytes saved (0: unchanged).
// `output`: the sampler's output member, an accessor of the input.
bool compact_weights(const gltf::Document& input, gltf::Document& doc, std::vector<size_t>& refs, const json& output_slot,
                     uint64_t* before, uint64_t* after) {
  const int output = int(index_value(output_slot, array_size(input.json, "accessors", input.name), input.name + ": sampler output"));
  const json& a = input.json["accessors"][size_t(output)];
  if (a.contains("sparse") || !a.contains("bufferView") || a.value("componentType", 0) != 5126) return false;
  std::vector<float> w = gltf::read_accessor_floats(input, output);
  std::vector<uint32_t> ones;
  for (size_t i = 0; i < w.size(); ++i) {
    if (w[i] == 1.0f)
      ones.push_back(uint32_t(i));
    else if (w[i] != 0.0f)
      return false;
  }
  if (w.size() > 0xffffffffu) return false;
  int type = w.size() <= 256 ? 5121 : w.size() <= 65536 ? 5123 : 5125;
  size_t isize = detail::component_size(type);
  if (ones.size() * (isize + 4) * 2 >= w.size() * 4) return false;  // not worth it
  int acc = detail::own_accessor(doc, refs, output_slot, input.name + ": sampler output");
  json& out = doc.json["accessors"][size_t(acc)];
  detail::strip_data(out);
  *before += w.size() * 4;
  if (ones.empty()) return true;  // all zeros: an accessor without data reads as zeros
  std::vector<uint8_t> idx(ones.size() * isize);
  for (size_t i = 0; i < ones.size(); ++i) {
    uint32_t v = ones[i];
    for (size_t b = 0; b < isize; ++b) idx[i * isize + b] = uint8_t(v >> (8 * b));
  }
  std::vector<float> values(ones.size(), 1.0f);
  out["sparse"] = {{"count", ones.size()},
                   {"indices", {{"bufferView", gltf::add_buffer_view(doc, idx.data(), idx.size(), 0)}, {"componentType", type}}},
                   {"values", {{"bufferView", gltf::add_buffer_view(doc, values.data(), values.size() * 4, 0)}}}};
  *after += idx.size() + values.size() * 4;
  return true;
}

}  // namespace

EncodeOptions search_target_kg(const MeshSequence& sequence, const Layers& layers, const ContainerOptions& options,
                               const std::string& label, int* runs) {
  const detail::Weld none = detail::identity_weld(sequence.vertex_count);
  return search_step({sequence, sequence, none}, layers, options, label, runs).options;
}

EncodeResult encode_document(const gltf::Document& input, const ContainerOptions& options) {
  require(!is_compressed(input), input.name + ": already uses " + std::string(kExtensionName));
  // Memory, from the declared counts before any frame exists: the input and the copy the result
  // is made from, and the frames with the encoder's copies of them.
  MemoryBudget budget(options.max_memory);
  uint64_t input_bytes = 0;
  for (const auto& b : input.buffers) input_bytes += b.size();
  budget.take(2 * input_bytes, "the input document and its copy");
  budget.take(kEncodeFrameCopies * gltf::sequence_frame_bytes(input), "the frames to encode and their working copies");
  std::vector<gltf::SequencePrimitive> sequences = gltf::extract_sequences(input, options.max_memory);
  const size_t accessors = array_size(input.json, "accessors", input.name);
  EncodeResult result;
  result.document = input;
  gltf::Document& doc = result.document;
  // How many places use each accessor, so that a shared one is copied before it is changed.
  std::vector<size_t> refs = gltf::accessor_reference_counts(doc.json);
  // Some data became KHR_mesh_quantization: a TANGENT as normalized shorts (quantize_for_draco), a
  // NORMAL or TANGENT target as int8.
  bool mesh_quantization = false;

  for (const gltf::SequencePrimitive& sp : sequences) {
    const json& prim = input.json["meshes"][size_t(sp.mesh)]["primitives"][size_t(sp.primitive)];
    std::string where = input.name + ": meshes[" + std::to_string(sp.mesh) + "].primitives[" + std::to_string(sp.primitive) + "]";
    // Every target must be a POSITION (plus optional NORMAL/TANGENT, checked where they are
    // read) delta of the base's shape.
    for (size_t t = 0; t < prim["targets"].size(); ++t) {
      const json& target = prim["targets"][t];
      const std::string tw = where + ".targets[" + std::to_string(t) + "]";
      require(target.is_object(), tw + ": must be an object");
      if (!target.contains("POSITION")) continue;
      gltf::AccessorInfo info = gltf::accessor_info(input, int(get_index(target, "POSITION", accessors, tw)));
      require(info.components == 3 && info.count == sp.sequence.vertex_count,
              where + ".targets[" + std::to_string(t) + "].POSITION: not a VEC3 delta of the base's vertices");
    }
    PrimitiveReport report;
    encode_primitive(input, doc, refs, sp, options, report, &mesh_quantization);
    result.primitives.push_back(report);
  }

  // The error bound static primitives get: the finest of the animated ones, or the -q/--step rule.
  double bound = std::numeric_limits<double>::infinity();
  for (const auto& r : result.primitives) bound = std::min(bound, r.stream_error_bound);
  if (options.compress_static && doc.json.contains("meshes")) {
    for (size_t m = 0; m < doc.json["meshes"].size(); ++m) {
      const json& mesh = input.json["meshes"][m];
      if (!mesh.contains("primitives")) continue;
      for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
        double b = bound;
        if (!std::isfinite(b)) {
          if (options.codec.step > 0) {
            b = options.codec.step / 2;
          } else {
            // -q BITS on a static mesh: half of its bounding-box diagonal / 2^BITS, per axis range.
            b = 0;
          }
        }
        const json& in_prim = mesh["primitives"][p];
        if (b == 0 && in_prim.contains("attributes") && in_prim["attributes"].contains("POSITION")) {
          const std::string pw = input.name + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
          const json& acc = input.json["accessors"][get_index(in_prim["attributes"], "POSITION", accessors, pw + ".attributes")];
          double d = 0;
          if (acc.contains("min") && acc.contains("max") && acc["min"].size() == 3 && acc["max"].size() == 3)
            for (size_t k = 0; k < 3; ++k) {
              double e = acc["max"][k].get<double>() - acc["min"][k].get<double>();
              d += e * e;
            }
          b = d > 0 ? std::sqrt(d) / std::ldexp(1.0, options.codec.bits) / 2 : 1e-6;
        }
        if (auto report = encode_static(input, doc, refs, m, p, b, &mesh_quantization))
          result.static_primitives.push_back(*report);
      }
    }
  }

  // One-hot weights animations of the meshes with compressed primitives. References that lead
  // nowhere (a channel's node, a node's mesh, a sampler, an output) are the validator's business:
  // such a channel is left as it is.
  if (options.compact_weights && doc.json.contains("animations") && doc.json["animations"].is_array()) {
    std::vector<bool> animated_mesh(array_size(doc.json, "meshes", doc.name), false);
    for (const auto& r : result.primitives) animated_mesh[size_t(r.mesh)] = true;
    const size_t nodes = array_size(doc.json, "nodes", doc.name);
    std::vector<bool> done(accessors, false);  // the input's accessors (the weights are read from it)
    for (json& anim : doc.json["animations"]) {
      const json* channels = member(anim, "channels");
      if (!channels || !channels->is_array() || !member(anim, "samplers") || !anim["samplers"].is_array()) continue;
      for (const json& channel : *channels) {
        const json* target = member(channel, "target");
        const json* path = target ? member(*target, "path") : nullptr;
        if (!path || *path != "weights") continue;
        auto node = find_index(member(*target, "node"), nodes);
        if (!node) continue;
        auto mesh = find_index(member(doc.json["nodes"][*node], "mesh"), animated_mesh.size());
        if (!mesh || !animated_mesh[*mesh]) continue;
        auto sampler = find_index(member(channel, "sampler"), anim["samplers"].size());
        if (!sampler) continue;
        json& s = anim["samplers"][*sampler];
        const json* interpolation = member(s, "interpolation");
        if (interpolation && *interpolation == "CUBICSPLINE") continue;
        auto output = find_index(member(s, "output"), done.size());
        if (!output || done[*output]) continue;
        done[*output] = true;
        int before = int(doc.json["accessors"].size());
        if (compact_weights(input, doc, refs, s["output"], &result.weights_bytes_before, &result.weights_bytes_after)) {
          ++result.compacted_weight_accessors;
          if (int(doc.json["accessors"].size()) > before) s["output"] = before;  // took a copy
        }
      }
    }
  }

  gltf::prune_unused_accessors(doc, input.json);  // e.g. the replaced NORMAL/TANGENT targets
  if (options.meshopt) result.compact = gltf::compact_document(doc, options.compact);
  if (!result.primitives.empty()) detail::declare_required(doc.json, kExtensionName);
  if (!result.primitives.empty() || !result.static_primitives.empty()) detail::declare_required(doc.json, kDracoName);
  if (mesh_quantization) detail::declare_required(doc.json, "KHR_mesh_quantization");
  return result;
}

}  // namespace strata::container
