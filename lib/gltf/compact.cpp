// compact_document (compact.h): quantize keyframes, share sampler accessors, trim bounds, gather
// bufferViews, request meshopt.
#include "gltf/compact.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "gltf/accessor.h"
#include "gltf/json_util.h"
#include "gltf/prune.h"

namespace strata::gltf {

using detail::array_size;
using detail::member;
using nlohmann::json;

namespace {

size_t component_bytes(int component_type) {
  switch (component_type) {
    case 5120:
    case 5121: return 1;
    case 5122:
    case 5123: return 2;
    default: return 4;
  }
}

// What each accessor is used as: "attribute", "index", "target", "input", "output:<path>",
// "skin", "instancing"; "" when unused or used in two different roles (left alone then).
std::vector<std::string> accessor_roles(const json& root) {
  const size_t n = array_size(root, "accessors", "document");
  std::vector<std::string> roles(n);
  std::vector<bool> mixed(n, false);
  auto use = [&](const json* slot, const std::string& role) {
    if (!slot || !detail::is_index(*slot) || slot->get<uint64_t>() >= n) return;
    std::string& r = roles[slot->get<size_t>()];
    if (!r.empty() && r != role) mixed[slot->get<size_t>()] = true;
    r = role;
  };
  // (A pair, not a structured binding: C++17 lambdas cannot capture bindings, and clang refuses.)
  for (const auto& role_path : std::vector<std::pair<std::string, std::string>>{
           {"attribute", "/meshes/*/primitives/*/attributes/*"},
           {"index", "/meshes/*/primitives/*/indices"},
           {"target", "/meshes/*/primitives/*/targets/*/*"},
           {"skin", "/skins/*/inverseBindMatrices"},
           {"instancing", "/nodes/*/extensions/EXT_mesh_gpu_instancing/attributes/*"}})
    detail::walk(root, detail::split_path(role_path.second), 0, [&](const json& v) { use(&v, role_path.first); });
  if (const json* animations = member(root, "animations"); animations && animations->is_array())
    for (const json& anim : *animations) {
      const json* samplers = member(anim, "samplers");
      if (!samplers || !samplers->is_array()) continue;
      std::vector<std::string> paths(samplers->size());
      if (const json* channels = member(anim, "channels"); channels && channels->is_array())
        for (const json& c : *channels) {
          auto s = detail::find_index(member(c, "sampler"), paths.size());
          const json* target = member(c, "target");
          const json* path = target ? member(*target, "path") : nullptr;
          if (!s || !path || !path->is_string()) continue;
          std::string p = path->get<std::string>();
          paths[*s] = paths[*s].empty() || paths[*s] == p ? p : "?";
        }
      for (size_t s = 0; s < samplers->size(); ++s) {
        use(member((*samplers)[s], "input"), "input");
        use(member((*samplers)[s], "output"), "output:" + paths[s]);
      }
    }
  for (size_t i = 0; i < n; ++i)
    if (mixed[i]) roles[i].clear();
  return roles;
}

// How many references each bufferView has (accessors, sparse parts, images, extensions).
std::vector<size_t> view_references(const json& root) {
  std::vector<size_t> refs(array_size(root, "bufferViews", "document"), 0);
  for (const std::string& p : default_buffer_view_paths())
    detail::walk(root, detail::split_path(p), 0, [&](const json& v) {
      if (detail::is_index(v) && v.get<uint64_t>() < refs.size()) ++refs[v.get<size_t>()];
    });
  return refs;
}

// The sampler of each output accessor used by exactly one sampler (its interpolation decides
// whether keyframes may be quantized).
std::map<size_t, std::string> output_interpolations(const json& root) {
  std::map<size_t, std::string> out;
  if (const json* animations = member(root, "animations"); animations && animations->is_array())
    for (const json& anim : *animations)
      if (const json* samplers = member(anim, "samplers"); samplers && samplers->is_array())
        for (const json& s : *samplers) {
          const json* o = member(s, "output");
          if (!o || !detail::is_index(*o)) continue;
          const json* i = member(s, "interpolation");
          out[o->get<size_t>()] = i && i->is_string() ? i->get<std::string>() : "LINEAR";
        }
  return out;
}

// Replaces accessor `index`'s data by `bytes` (count elements) of a new component type.
void set_data(Document& doc, size_t index, const void* bytes, size_t size, int component_type, bool normalized) {
  json& a = doc.json["accessors"][index];
  a["bufferView"] = add_buffer_view(doc, bytes, size, 0);
  a.erase("byteOffset");
  a["componentType"] = component_type;
  if (normalized)
    a["normalized"] = true;
  else
    a.erase("normalized");
  a.erase("min");  // optional for keyframe outputs; the old bounds no longer hold exactly
  a.erase("max");
}

// One quaternion on the grid of meshopt's QUATERNION filter with `bits` bits, as normalized shorts;
// false when the filter would not code that result exactly (the writer checks every view):
// quantizing a decoded quaternion again can pick another largest component where two are equal.
bool filter_quaternion(const float in[4], int bits, int16_t out[4]) {
  int16_t again[4];
  float f[4];
  meshopt_encodeFilterQuat(out, 1, 8, bits, in);
  meshopt_decodeFilterQuat(out, 1, 8);
  for (int c = 0; c < 4; ++c) f[c] = std::max(float(out[c]) / 32767.0f, -1.0f);
  meshopt_encodeFilterQuat(again, 1, 8, bits, f);
  meshopt_decodeFilterQuat(again, 1, 8);
  return std::memcmp(again, out, sizeof(again)) == 0;
}

// Quaternions quantized for the filter. Where two components tie for the largest, the second is
// made smaller by a small step (at most 2^-8 of it) until the filter codes the result exactly
// (the filter rebuilds the largest from the others, so this is what separates them).
std::vector<int16_t> filter_quaternions(const std::vector<float>& v, size_t n, int bits) {
  std::vector<int16_t> q(n * 4);
  for (size_t k = 0; k < n; ++k) {
    const float* in = &v[k * 4];
    int order[4] = {0, 1, 2, 3};
    std::sort(order, order + 4, [&](int a, int b) { return std::abs(in[a]) > std::abs(in[b]); });
    float x[4] = {in[0], in[1], in[2], in[3]};
    for (int nudge = 16; !filter_quaternion(x, bits, &q[k * 4]) && nudge >= 8; --nudge) {
      std::copy(in, in + 4, x);
      x[order[1]] *= 1.0f - std::ldexp(1.0f, -nudge);
    }
  }
  return q;
}

// Quantizes one sampler output as gltfpack does, keeping what the filters give back exactly.
bool quantize_output(Document& doc, size_t index, const std::string& path, const CompactOptions& o,
                     CompactReport& report) {
  const AccessorInfo info = accessor_info(doc, int(index));
  if (info.component_type != 5126 || info.normalized || info.buffer_view < 0 ||
      doc.json["accessors"][index].contains("sparse"))
    return false;
  std::vector<float> v = read_accessor_floats(doc, int(index));
  for (float x : v)
    if (!std::isfinite(x)) return false;
  const size_t n = info.count;
  if (path == "rotation" && info.components == 4) {
    std::vector<int16_t> q = filter_quaternions(v, n, o.rotation_bits);
    for (size_t k = 0; k < n; ++k) {
      double same = 0, flipped = 0;  // q and -q are one rotation; the filter may pick either
      for (size_t c = 0; c < 4; ++c) {
        double d = double(q[k * 4 + c]) / 32767.0;
        same = std::max(same, std::abs(d - v[k * 4 + c]));
        flipped = std::max(flipped, std::abs(d + v[k * 4 + c]));
      }
      report.rotation_error = std::max(report.rotation_error, std::min(same, flipped));
    }
    set_data(doc, index, q.data(), q.size() * 2, 5122, true);
  } else if ((path == "translation" || path == "scale") && info.components == 3) {
    std::vector<float> e(v.size());
    meshopt_encodeFilterExp(e.data(), n, 12, path == "scale" ? o.scale_bits : o.translation_bits, v.data());
    meshopt_decodeFilterExp(e.data(), n, 12);
    double& error = path == "scale" ? report.scale_error : report.translation_error;
    for (size_t i = 0; i < v.size(); ++i) error = std::max(error, std::abs(double(e[i]) - double(v[i])));
    set_data(doc, index, e.data(), e.size() * 4, 5126, false);
  } else if (path == "weights" && info.components == 1 && o.weights_as_shorts) {
    // Normalized unsigned shorts for weights in [0,1], signed ones for [-1,1].
    const bool is_signed = std::any_of(v.begin(), v.end(), [](float x) { return x < 0; });
    const double scale = is_signed ? 32767.0 : 65535.0;
    std::vector<uint16_t> w(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] < -1 || v[i] > 1) return false;
      const long q = std::lround(double(v[i]) * scale);
      w[i] = uint16_t(q);  // two's complement for the signed kind
      report.weight_error = std::max(report.weight_error, std::abs(double(q) / scale - v[i]));
    }
    set_data(doc, index, w.data(), w.size() * 2, is_signed ? 5122 : 5123, true);
  } else {
    return false;
  }
  ++report.quantized_outputs;
  return true;
}

// Removes "interpolation": "LINEAR" from samplers (the default: the same animation, fewer bytes).
void drop_default_interpolation(json& root) {
  if (!root.contains("animations") || !root["animations"].is_array()) return;
  for (json& anim : root["animations"])
    if (anim.contains("samplers") && anim["samplers"].is_array())
      for (json& s : anim["samplers"])
        if (s.is_object() && s.value("interpolation", json()) == "LINEAR") s.erase("interpolation");
}

// Tightly packed elements of an accessor (elem bytes each) from its bufferView.
std::vector<uint8_t> element_bytes(const Document& doc, const json& a, size_t count, size_t elem) {
  const json& view = doc.json["bufferViews"][a["bufferView"].get<size_t>()];
  const size_t stride = view.value("byteStride", size_t(0)) ? view["byteStride"].get<size_t>() : elem;
  const size_t offset = view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
  const uint8_t* src = doc.buffers[view["buffer"].get<size_t>()].data() + offset;
  std::vector<uint8_t> out(count * elem);
  for (size_t i = 0; i < count; ++i) std::memcpy(out.data() + i * elem, src + i * stride, elem);
  return out;
}

// Points every sampler input at the first input, and every sampler output at the first output of the
// same animated path, with the same type and bytes. (Exporters write one copy of the times per
// channel, and a constant track per clip and target: RobotExpressive's 14 clips each hold three
// all-zero weights tracks, accessors without a bufferView.) Returns {inputs, outputs} shared.
std::pair<size_t, size_t> share_sampler_accessors(Document& doc, const std::vector<std::string>& roles) {
  std::map<std::string, size_t> first;  // role, type and bytes -> accessor
  std::vector<int64_t> replace(roles.size(), -1);
  std::vector<bool> removable(roles.size(), false);
  for (size_t i = 0; i < roles.size(); ++i) {
    const json& a = doc.json["accessors"][i];
    const bool sampler = roles[i] == "input" || roles[i].compare(0, 7, "output:") == 0;
    if (!sampler || a.contains("sparse")) continue;
    const AccessorInfo info = accessor_info(doc, int(i));
    std::string key = roles[i] + ":" + std::to_string(info.component_type) + a.value("type", "") +
                      (info.normalized ? "n" : "") + ":" + std::to_string(info.count) + ":";
    if (info.buffer_view < 0) {
      key += "zeros";
    } else {
      const std::vector<uint8_t> bytes =
          element_bytes(doc, a, info.count, component_bytes(info.component_type) * size_t(info.components));
      key.append(bytes.begin(), bytes.end());
    }
    auto [it, fresh] = first.emplace(std::move(key), i);
    if (!fresh) replace[i] = int64_t(it->second), removable[i] = true;
  }
  std::pair<size_t, size_t> shared{0, 0};
  if (json* animations = doc.json.contains("animations") ? &doc.json["animations"] : nullptr; animations && animations->is_array())
    for (json& anim : *animations)
      if (anim.contains("samplers") && anim["samplers"].is_array())
        for (json& s : anim["samplers"])
          for (const char* slot : {"input", "output"})
            if (s.contains(slot) && detail::is_index(s[slot]) && s[slot].get<uint64_t>() < replace.size() &&
                replace[s[slot].get<size_t>()] >= 0) {
              s[slot] = replace[s[slot].get<size_t>()];
              ++(slot[0] == 'i' ? shared.first : shared.second);
            }
  remove_unreferenced_accessors(doc, removable);
  return shared;
}

// Removes the min and max that the glTF spec does not require (it requires them of POSITION
// attributes and targets and of sampler inputs): elsewhere they restate the data, and in a file
// of many small accessors they are a large part of the JSON (RobotExpressive: 5 KB of inverse bind
// matrix, normal, index and keyframe bounds). Accessors of unknown or mixed use keep theirs.
size_t drop_optional_bounds(json& root, const std::vector<std::string>& roles) {
  std::vector<bool> required(roles.size(), false);
  for (const char* path : {"/meshes/*/primitives/*/attributes/POSITION", "/meshes/*/primitives/*/targets/*/POSITION"})
    detail::walk(root, detail::split_path(path), 0, [&](const json& v) {
      if (detail::is_index(v) && v.get<uint64_t>() < required.size()) required[v.get<size_t>()] = true;
    });
  size_t dropped = 0;
  for (size_t i = 0; i < roles.size(); ++i) {
    json& a = root["accessors"][i];
    if (required[i] || roles[i].empty() || roles[i] == "input" || !a.is_object()) continue;
    dropped += a.erase("min") + a.erase("max") > 0 ? 1 : 0;
  }
  return dropped;
}

// Writes the bounds of float accessors with the fewest digits that still read back as the same
// binary32 value (0.8204300403594971 becomes 0.82043004), as gltfpack does: the data are binary32,
// so a reader compares in binary32 and nothing changes. Values that are not binary32 (a bound
// written by hand) are left as they are.
void shorten_float_bounds(json& root) {
  const json* accessors = member(root, "accessors");
  if (!accessors || !accessors->is_array()) return;
  for (json& a : root["accessors"]) {
    if (!a.is_object() || a.value("componentType", 0) != 5126) continue;  // (read_document checked every accessor)
    for (const char* bound : {"min", "max"}) {
      if (!a.contains(bound) || !a[bound].is_array()) continue;
      for (json& v : a[bound]) {
        if (!v.is_number_float()) continue;
        const double d = v.get<double>();
        if (!(std::abs(d) <= double(std::numeric_limits<float>::max())) || double(float(d)) != d) continue;
        char text[48];
        const std::to_chars_result printed = std::to_chars(text, text + sizeof(text), float(d));  // shortest
        double shortest = 0;
        if (printed.ec != std::errc() || std::from_chars(text, printed.ptr, shortest).ec != std::errc()) continue;
        if (float(shortest) == float(d)) v = shortest;
      }
    }
  }
}

// Gathers the accessors of one role and element size into one bufferView each, with a meshopt
// request; accessors whose bufferView has other users stay where they are.
size_t gather(Document& doc, const std::vector<std::string>& roles) {
  const std::vector<size_t> view_refs = view_references(doc.json);
  struct Group {
    std::vector<uint8_t> bytes;
    std::vector<std::pair<size_t, size_t>> members;  // accessor, byteOffset
    size_t stride = 4;
    std::string filter;
    int target = 0;
    bool vertex = false;
  };
  std::map<std::pair<std::string, size_t>, Group> groups;
  for (size_t i = 0; i < roles.size(); ++i) {
    const json& a = doc.json["accessors"][i];
    if (roles[i].empty() || a.contains("sparse") || !a.contains("bufferView")) continue;
    const AccessorInfo info = accessor_info(doc, int(i));
    if (view_refs[size_t(info.buffer_view)] != 1 || info.count == 0) continue;
    const size_t comp = component_bytes(info.component_type);
    if (info.components > 4 && comp < 4) continue;  // small-component matrices have column padding
    const size_t elem = comp * size_t(info.components);
    const bool vertex = roles[i] == "attribute" || roles[i] == "target" || roles[i] == "instancing";
    // A vertex view's byteStride is a multiple of 4: smaller elements (int8 NORMAL/TANGENT targets,
    // 3 bytes) are padded to it, as gltfpack stores them.
    const size_t slot = vertex ? (elem + 3) / 4 * 4 : elem;
    if (slot > 252) continue;  // beyond the largest byteStride
    Group& g = groups[{roles[i], slot}];
    g.stride = slot % 4 == 0 ? slot : 4;
    g.vertex = vertex;
    g.target = vertex ? 34962 : roles[i] == "index" ? 34963 : 0;
    if (roles[i] == "output:rotation" && info.component_type == 5122 && info.components == 4) g.filter = "QUATERNION";
    if ((roles[i] == "output:translation" || roles[i] == "output:scale") && info.component_type == 5126)
      g.filter = "EXPONENTIAL";
    g.bytes.resize((g.bytes.size() + g.stride - 1) / g.stride * g.stride, 0);
    g.members.emplace_back(i, g.bytes.size());
    const std::vector<uint8_t> data = element_bytes(doc, a, info.count, elem);
    if (slot == elem) {
      g.bytes.insert(g.bytes.end(), data.begin(), data.end());
    } else {
      for (size_t e = 0; e < info.count; ++e) {
        g.bytes.insert(g.bytes.end(), data.begin() + std::ptrdiff_t(e * elem), data.begin() + std::ptrdiff_t((e + 1) * elem));
        g.bytes.resize(g.bytes.size() + slot - elem, 0);
      }
    }
  }
  size_t made = 0;
  for (auto& [key, g] : groups) {
    g.bytes.resize((g.bytes.size() + g.stride - 1) / g.stride * g.stride, 0);
    int view = add_buffer_view(doc, g.bytes.data(), g.bytes.size(), g.target);
    json& v = doc.json["bufferViews"][size_t(view)];
    if (g.vertex) v["byteStride"] = g.stride;
    json request = {{"byteStride", g.stride}};
    if (!g.filter.empty()) request["filter"] = g.filter;
    v["extensions"][kMeshoptName] = request;
    for (auto [accessor, offset] : g.members) {
      json& a = doc.json["accessors"][accessor];
      a["bufferView"] = view;
      if (offset)
        a["byteOffset"] = offset;
      else
        a.erase("byteOffset");
    }
    ++made;
  }
  return made;
}

}  // namespace

CompactReport compact_document(Document& doc, const CompactOptions& options) {
  CompactReport report;
  std::vector<std::string> roles = accessor_roles(doc.json);
  const std::vector<size_t> refs = accessor_reference_counts(doc.json);
  const std::map<size_t, std::string> interpolation = output_interpolations(doc.json);
  for (size_t i = 0; i < roles.size(); ++i) {
    if (roles[i].compare(0, 7, "output:") != 0 || refs[i] != 1) continue;
    auto it = interpolation.find(i);
    if (it == interpolation.end() || it->second == "CUBICSPLINE") continue;
    quantize_output(doc, i, roles[i].substr(7), options, report);
  }
  drop_default_interpolation(doc.json);
  std::tie(report.shared_inputs, report.shared_outputs) = share_sampler_accessors(doc, roles);
  roles = accessor_roles(doc.json);  // renumbered by the removal
  report.dropped_bounds = drop_optional_bounds(doc.json, roles);
  shorten_float_bounds(doc.json);
  report.gathered_views = gather(doc, roles);
  return report;
}

}  // namespace strata::gltf
