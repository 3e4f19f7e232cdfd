// Small JSON and accessor helpers of the container.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "common/error.h"
#include "container/internal.h"
#include "gltf/accessor.h"
#include "gltf/json_util.h"

namespace strata::container::detail {

size_t component_size(int component_type) {
  switch (component_type) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: throw Error("unknown componentType " + std::to_string(component_type));
  }
}

namespace {

template <class T>
void put(std::vector<uint8_t>& out, size_t i, T v) {
  std::memcpy(out.data() + i * sizeof(T), &v, sizeof(T));
}

// A float back to the accessor's integer type: exact for values that came from that type.
template <class T>
T to_integer(float f, bool normalized) {
  double scale = normalized ? double(std::numeric_limits<T>::max()) : 1.0;
  double v = std::nearbyint(double(f) * scale);
  v = std::min(std::max(v, double(std::numeric_limits<T>::lowest())), double(std::numeric_limits<T>::max()));
  return T(v);
}

}  // namespace

std::vector<uint8_t> accessor_bytes(const gltf::Document& doc, int index) {
  gltf::AccessorInfo info = gltf::accessor_info(doc, index);
  const json& a = doc.json["accessors"][size_t(index)];
  size_t csize = component_size(info.component_type);
  size_t element = csize * size_t(info.components);
  std::vector<uint8_t> out(info.count * element);
  // Plain data (no sparse part, SCALAR..VEC4): copy the bytes, which keeps 32-bit integers exact.
  if (info.buffer_view >= 0 && !a.contains("sparse") && info.components <= 4) {
    const json& view = doc.json["bufferViews"][size_t(info.buffer_view)];
    size_t stride = view.contains("byteStride") ? view["byteStride"].get<size_t>() : element;
    size_t offset = view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
    const std::vector<uint8_t>& buffer = doc.buffers[view["buffer"].get<size_t>()];
    for (size_t i = 0; i < info.count; ++i) std::memcpy(out.data() + i * element, buffer.data() + offset + i * stride, element);
    return out;
  }
  std::vector<float> f = gltf::read_accessor_floats(doc, index);
  for (size_t i = 0; i < f.size(); ++i) {
    switch (info.component_type) {
      case 5120: put(out, i, to_integer<int8_t>(f[i], info.normalized)); break;
      case 5121: put(out, i, to_integer<uint8_t>(f[i], info.normalized)); break;
      case 5122: put(out, i, to_integer<int16_t>(f[i], info.normalized)); break;
      case 5123: put(out, i, to_integer<uint16_t>(f[i], info.normalized)); break;
      case 5125: put(out, i, to_integer<uint32_t>(f[i], false)); break;
      default: put(out, i, f[i]); break;
    }
  }
  return out;
}

float target_delta(float base, float frame) {
  float d = frame - base;
  if (base + d == frame) return d;
  float up = std::nextafter(d, std::numeric_limits<float>::infinity());
  if (base + up == frame) return up;
  float down = std::nextafter(d, -std::numeric_limits<float>::infinity());
  if (base + down == frame) return down;
  return d;
}

int own_accessor(gltf::Document& doc, std::vector<size_t>& refs, const json& slot, const std::string& where) {
  const size_t index = gltf::detail::index_value(slot, refs.size(), where);  // refs has one entry per accessor
  if (refs[index] <= 1) return int(index);
  --refs[index];
  json copy = doc.json["accessors"][index];
  doc.json["accessors"].push_back(std::move(copy));
  refs.push_back(1);
  return int(doc.json["accessors"].size() - 1);
}

int new_accessor(gltf::Document& doc, std::vector<size_t>& refs, int component_type, size_t count, const char* type) {
  doc.json["accessors"].push_back({{"componentType", component_type}, {"count", count}, {"type", type}});
  refs.push_back(1);
  return int(doc.json["accessors"].size() - 1);
}

void strip_data(json& accessor) {
  accessor.erase("bufferView");
  accessor.erase("byteOffset");
  accessor.erase("sparse");
}

json short_float(float f) {
  // The shortest decimal that reads back as exactly this binary32 (JSON size matters: a sequence
  // has two VEC3 bounds per frame). As a double it prints with the same few digits.
  char buf[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, double(f));
    if (std::strtof(buf, nullptr) == f) return json(std::strtod(buf, nullptr));
  }
  return json(double(f));
}

void float_min_max(const float* data, size_t count, int components, json* min, json* max) {
  std::vector<float> lo(data, data + components), hi(data, data + components);
  for (size_t i = 1; i < count; ++i)
    for (int j = 0; j < components; ++j) {
      float v = data[i * size_t(components) + size_t(j)];
      lo[size_t(j)] = std::min(lo[size_t(j)], v);
      hi[size_t(j)] = std::max(hi[size_t(j)], v);
    }
  *min = json::array();
  *max = json::array();
  for (int j = 0; j < components; ++j) {
    min->push_back(short_float(lo[size_t(j)]));
    max->push_back(short_float(hi[size_t(j)]));
  }
}

void set_float_data(gltf::Document& doc, int index, const float* data, size_t count, int components, bool min_max,
                    int target) {
  json& a = doc.json["accessors"][size_t(index)];
  strip_data(a);
  a.erase("normalized");
  bool had = a.contains("min") || a.contains("max");
  a["componentType"] = 5126;
  a["count"] = count;
  a["bufferView"] = gltf::add_buffer_view(doc, data, count * size_t(components) * 4, target);
  if (min_max || had) float_min_max(data, count, components, &a["min"], &a["max"]);
}

void set_raw_data(gltf::Document& doc, int index, const std::vector<uint8_t>& bytes, size_t count, int target) {
  json& a = doc.json["accessors"][size_t(index)];
  strip_data(a);
  a["count"] = count;
  a["bufferView"] = gltf::add_buffer_view(doc, bytes.data(), bytes.size(), target);
}

std::pair<const uint8_t*, size_t> view_bytes(const gltf::Document& doc, const json& index, const std::string& where) {
  require(index.is_number_integer() && index.get<int64_t>() >= 0, where + ": must be a bufferView index");
  size_t i = index.get<size_t>();
  require(doc.json.contains("bufferViews") && i < doc.json["bufferViews"].size(),
          where + ": bufferView " + std::to_string(i) + " does not exist");
  // The gltf reader has checked every bufferView against its buffer.
  const json& view = doc.json["bufferViews"][i];
  const std::vector<uint8_t>& buffer = doc.buffers[view["buffer"].get<size_t>()];
  size_t offset = view.value("byteOffset", size_t(0));
  size_t length = view["byteLength"].get<size_t>();
  require(offset <= buffer.size() && length <= buffer.size() - offset, where + ": bufferView outside its buffer");
  return {buffer.data() + offset, length};
}

void declare_required(json& root, const char* name) {
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!root.contains(key) || !root[key].is_array()) root[key] = json::array();
    bool present = false;
    for (const json& e : root[key]) present = present || (e.is_string() && e.get<std::string>() == name);
    if (!present) root[key].push_back(name);
  }
}

}  // namespace strata::container::detail
