// make_sequence_document: a MeshSequence as a standard glTF morph-target animation.
#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/sequence.h"
#include "gltf/sequence_internal.h"

namespace strata::gltf {

using nlohmann::json;

namespace detail {

namespace {

// The float delta d with base + d == target when one exists near target - base. Readers add
// base + delta in float, so a plain difference can come back one ulp off; trying its neighbours
// makes export/import round trips bit-exact in practice.
float exact_delta(float base, float target) {
  float d = target - base;
  if (base + d == target) return d;
  float up = d, down = d;
  for (int step = 0; step < 4; ++step) {
    up = std::nextafter(up, INFINITY);
    if (base + up == target) return up;
    down = std::nextafter(down, -INFINITY);
    if (base + down == target) return down;
  }
  return d;
}

}  // namespace

std::vector<int> add_position_accessors(Document& doc, const MeshSequence& s) {
  size_t v = s.vertex_count;
  std::vector<int> out;
  out.push_back(add_float_accessor(doc, s.frame(0), v, "VEC3", true, 34962));
  std::vector<float> delta(v * 3);
  const float* base = s.frame(0);
  for (size_t k = 1; k < s.frame_count(); ++k) {
    const float* frame = s.frame(k);
    for (size_t i = 0; i < v * 3; ++i) delta[i] = exact_delta(base[i], frame[i]);
    out.push_back(add_float_accessor(doc, delta.data(), v, "VEC3", true, 34962));
  }
  return out;
}

std::pair<int, int> add_one_hot_animation(Document& doc, const std::vector<float>& times) {
  size_t frames = times.size();
  require(frames >= 2, "weights animation needs at least two frames");
  for (size_t k = 1; k < frames; ++k)
    require(times[k] > times[k - 1], "frame times must be strictly increasing for a weights animation (frame " +
                                         std::to_string(k) + ")");
  size_t targets = frames - 1;
  std::vector<float> weights(frames * targets, 0.0f);
  for (size_t k = 1; k < frames; ++k) weights[k * targets + (k - 1)] = 1.0f;
  int input = add_float_accessor(doc, times.data(), frames, "SCALAR", true, 0);
  int output = add_float_accessor(doc, weights.data(), weights.size(), "SCALAR", false, 0);
  return {input, output};
}

}  // namespace detail

Document make_sequence_document(const MeshSequence& s) {
  validate(s, s.name);
  Document doc;
  doc.name = s.name;
  doc.json = {{"asset", {{"version", "2.0"}, {"generator", "strata 0.1.0"}}}};
  std::vector<int> positions = detail::add_position_accessors(doc, s);
  json primitive = {{"attributes", {{"POSITION", positions[0]}}}, {"mode", 4}};
  if (!s.indices.empty()) primitive["indices"] = add_index_accessor(doc, s.indices.data(), s.indices.size());
  json mesh = {{"primitives", json::array()}};
  if (!s.name.empty()) mesh["name"] = s.name;
  size_t targets = positions.size() - 1;
  if (targets > 0) {
    json list = json::array(), names = json::array();
    for (size_t k = 1; k <= targets; ++k) {
      list.push_back({{"POSITION", positions[k]}});
      names.push_back("frame_" + std::to_string(k));
    }
    primitive["targets"] = list;
    mesh["weights"] = std::vector<float>(targets, 0.0f);
    mesh["extras"] = {{"targetNames", names}};
  }
  mesh["primitives"].push_back(primitive);
  doc.json["meshes"] = json::array({mesh});
  json node = {{"mesh", 0}};
  if (!s.name.empty()) node["name"] = s.name;
  doc.json["nodes"] = json::array({node});
  json scene = {{"nodes", json::array({0})}};
  doc.json["scenes"] = json::array({scene});
  doc.json["scene"] = 0;
  if (targets > 0) {
    auto [input, output] = detail::add_one_hot_animation(doc, s.times);
    json sampler = {{"input", input}, {"output", output}, {"interpolation", "STEP"}};
    json channel = {{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}};
    json animation = {{"samplers", json::array({sampler})}, {"channels", json::array({channel})}};
    if (!s.name.empty()) animation["name"] = s.name;
    doc.json["animations"] = json::array({animation});
  }
  return doc;
}

}  // namespace strata::gltf
