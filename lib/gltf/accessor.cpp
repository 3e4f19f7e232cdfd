// Accessor reading (glTF 2.0 section 3.6, KHR_mesh_quantization) and appending.
#include "gltf/accessor.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "common/error.h"
#include "gltf/json_util.h"

namespace strata::gltf {

using detail::array_size;
using detail::at;
using detail::get_index;
using detail::get_uint;
using detail::member;
using nlohmann::json;

namespace {

size_t component_size(int type) {
  switch (type) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

int component_count(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

// Layout of one element in a bufferView: matrix columns start on 4-byte boundaries (glTF 2.0,
// "Data Alignment"), which matters for byte and short MAT2/MAT3.
struct Layout {
  size_t rows = 1, columns = 1, column_stride = 0, element_size = 0;
};

Layout layout_of(int components, size_t csize) {
  Layout l;
  l.rows = size_t(components);
  l.columns = 1;
  l.column_stride = l.rows * csize;
  l.element_size = l.column_stride;
  return l;
}

Layout layout_of(const std::string& type, int components, size_t csize) {
  if (type == "MAT2" || type == "MAT3" || type == "MAT4") {
    Layout l;
    l.rows = type == "MAT2" ? 2 : type == "MAT3" ? 3 : 4;
    l.columns = l.rows;
    l.column_stride = (l.rows * csize + 3) / 4 * 4;
    l.element_size = l.column_stride * l.columns;
    return l;
  }
  return layout_of(components, csize);
}

struct ViewSpan {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t stride = 0;  // 0 = not given
};

ViewSpan view_span(const Document& doc, size_t view_index, const std::string& where) {
  size_t views = array_size(doc.json, "bufferViews", doc.name);
  require(view_index < views, where + ": bufferView " + std::to_string(view_index) + " out of range");
  const json& view = doc.json["bufferViews"][view_index];
  std::string vw = doc.name + ": " + at("bufferViews", view_index);
  size_t buffer = get_index(view, "buffer", doc.buffers.size(), vw);
  uint64_t offset = get_uint(view, "byteOffset", 0, vw);
  uint64_t length = get_uint(view, "byteLength", -1, vw);
  const std::vector<uint8_t>& bytes = doc.buffers[buffer];
  require(offset <= bytes.size() && length <= bytes.size() - offset, vw + ": outside its buffer");
  ViewSpan s;
  s.data = bytes.data() + offset;
  s.size = size_t(length);
  s.stride = size_t(get_uint(view, "byteStride", 0, vw));
  return s;
}

float convert(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case 5126: { float f; std::memcpy(&f, p, 4); return f; }
    case 5120: { int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v); }
    case 5121: { uint8_t v = *p; return normalized ? float(v) / 255.0f : float(v); }
    case 5122: { int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v); }
    case 5123: { uint16_t v; std::memcpy(&v, p, 2); return normalized ? float(v) / 65535.0f : float(v); }
    case 5125: { uint32_t v; std::memcpy(&v, p, 4); return normalized ? float(double(v) / 4294967295.0) : float(v); }
    default: return 0.0f;
  }
}

uint32_t read_uint(const uint8_t* p, size_t size) {
  if (size == 1) return *p;
  if (size == 2) { uint16_t v; std::memcpy(&v, p, 2); return v; }
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

struct Checked {
  AccessorInfo info;
  std::string type;
  Layout layout;
  ViewSpan span;          // valid when info.buffer_view >= 0
  size_t offset = 0;      // accessor byteOffset
  size_t stride = 0;      // effective stride
  // sparse
  size_t sparse_count = 0;
  ViewSpan sparse_indices, sparse_values;
  size_t sparse_index_size = 0;
};

Checked check(const Document& doc, int index) {
  size_t n = array_size(doc.json, "accessors", doc.name);
  require(index >= 0 && size_t(index) < n, doc.name + ": accessor " + std::to_string(index) + " out of range (" +
                                               std::to_string(n) + " accessors)");
  const json& a = doc.json["accessors"][size_t(index)];
  std::string where = doc.name + ": " + at("accessors", size_t(index));
  require(a.is_object(), where + ": must be an object");
  Checked c;
  c.info.component_type = int(get_uint(a, "componentType", -1, where));
  size_t csize = component_size(c.info.component_type);
  require(csize != 0, where + ".componentType: " + std::to_string(c.info.component_type) + " is not a glTF component type");
  const json* type = member(a, "type");
  require(type && type->is_string(), where + ".type: missing");
  c.type = type->get<std::string>();
  c.info.components = component_count(c.type);
  require(c.info.components != 0, where + ".type: unknown type " + c.type);
  uint64_t count = get_uint(a, "count", -1, where);
  require(count >= 1, where + ".count: must be >= 1");
  const json* normalized = member(a, "normalized");
  c.info.normalized = normalized && normalized->is_boolean() && normalized->get<bool>();
  c.layout = layout_of(c.type, c.info.components, csize);
  if (member(a, "bufferView")) {
    c.info.buffer_view = int(get_index(a, "bufferView", array_size(doc.json, "bufferViews", doc.name), where));
    c.span = view_span(doc, size_t(c.info.buffer_view), where);
    c.offset = size_t(get_uint(a, "byteOffset", 0, where));
    c.stride = c.span.stride ? c.span.stride : c.layout.element_size;
    require(c.stride >= c.layout.element_size, where + ": byteStride " + std::to_string(c.stride) +
                                                   " is smaller than an element (" +
                                                   std::to_string(c.layout.element_size) + " bytes)");
    require(c.offset % csize == 0, where + ".byteOffset: not a multiple of the component size");
    // count - 1 strides plus one element must fit; divide first so nothing overflows.
    require(c.offset <= c.span.size && (count - 1) <= (c.span.size - c.offset) / c.stride &&
                (count - 1) * c.stride + c.layout.element_size <= c.span.size - c.offset,
            where + ": " + std::to_string(count) + " elements of " + std::to_string(c.layout.element_size) +
                " bytes (stride " + std::to_string(c.stride) + ", offset " + std::to_string(c.offset) +
                ") do not fit in bufferView " + std::to_string(c.info.buffer_view) + " (" +
                std::to_string(c.span.size) + " bytes)");
  } else {
    require(!member(a, "byteOffset") || get_uint(a, "byteOffset", 0, where) == 0,
            where + ": byteOffset without bufferView");
    // Its zeros are allocated when it is read: bounded by the reader's memory cap (Document::max_memory).
    const uint64_t limit = doc.max_memory / c.layout.element_size;
    require(count <= limit, where + ".count " + std::to_string(count) + " has no bufferView: its " +
                                std::to_string(c.layout.element_size) + "-byte zero elements would need more than the " +
                                "memory cap of " + std::to_string(doc.max_memory >> 20) + " MiB");
  }
  c.info.count = size_t(count);
  if (const json* sparse = member(a, "sparse")) {
    std::string sw = where + ".sparse";
    c.sparse_count = size_t(get_uint(*sparse, "count", -1, sw));
    require(c.sparse_count >= 1 && c.sparse_count <= count, sw + ".count: must be in 1..accessor count");
    const json* ind = member(*sparse, "indices");
    const json* val = member(*sparse, "values");
    require(ind && val, sw + ": needs indices and values");
    size_t views = array_size(doc.json, "bufferViews", doc.name);
    int itype = int(get_uint(*ind, "componentType", -1, sw + ".indices"));
    require(itype == 5121 || itype == 5123 || itype == 5125, sw + ".indices.componentType: must be unsigned");
    c.sparse_index_size = component_size(itype);
    c.sparse_indices = view_span(doc, get_index(*ind, "bufferView", views, sw + ".indices"), sw);
    size_t ioff = size_t(get_uint(*ind, "byteOffset", 0, sw + ".indices"));
    require(ioff <= c.sparse_indices.size && c.sparse_count <= (c.sparse_indices.size - ioff) / c.sparse_index_size,
            sw + ".indices: outside its bufferView");
    c.sparse_indices.data += ioff;
    c.sparse_values = view_span(doc, get_index(*val, "bufferView", views, sw + ".values"), sw);
    size_t voff = size_t(get_uint(*val, "byteOffset", 0, sw + ".values"));
    require(voff <= c.sparse_values.size && c.sparse_count <= (c.sparse_values.size - voff) / c.layout.element_size,
            sw + ".values: outside its bufferView");
    c.sparse_values.data += voff;
    uint32_t previous = 0;
    for (size_t i = 0; i < c.sparse_count; ++i) {
      uint32_t k = read_uint(c.sparse_indices.data + i * c.sparse_index_size, c.sparse_index_size);
      require(k < count, sw + ".indices: index " + std::to_string(k) + " out of range");
      require(i == 0 || k > previous, sw + ".indices: not strictly increasing");
      previous = k;
    }
  }
  return c;
}

void read_element(const Checked& c, const uint8_t* p, float* out) {
  size_t csize = component_size(c.info.component_type);
  for (size_t col = 0; col < c.layout.columns; ++col)
    for (size_t row = 0; row < c.layout.rows; ++row)
      *out++ = convert(p + col * c.layout.column_stride + row * csize, c.info.component_type, c.info.normalized);
}

}  // namespace

AccessorInfo accessor_info(const Document& document, int index) { return check(document, index).info; }

std::vector<float> read_accessor_floats(const Document& document, int index) {
  Checked c = check(document, index);
  size_t k = size_t(c.info.components);
  std::vector<float> out(c.info.count * k, 0.0f);
  if (c.info.buffer_view >= 0) {
    const uint8_t* base = c.span.data + c.offset;
    if (c.info.component_type == 5126 && c.stride == k * 4) {
      std::memcpy(out.data(), base, out.size() * 4);  // the common case: tightly packed floats
    } else {
      for (size_t i = 0; i < c.info.count; ++i) read_element(c, base + i * c.stride, out.data() + i * k);
    }
  }
  for (size_t i = 0; i < c.sparse_count; ++i) {
    uint32_t target = read_uint(c.sparse_indices.data + i * c.sparse_index_size, c.sparse_index_size);
    read_element(c, c.sparse_values.data + i * c.layout.element_size, out.data() + size_t(target) * k);
  }
  return out;
}

std::vector<uint32_t> read_indices(const Document& document, int index) {
  Checked c = check(document, index);
  std::string where = document.name + ": " + at("accessors", size_t(index));
  require(c.info.components == 1, where + ": index accessor must be SCALAR");
  require(c.info.component_type == 5121 || c.info.component_type == 5123 || c.info.component_type == 5125,
          where + ": index accessor must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  size_t csize = component_size(c.info.component_type);
  std::vector<uint32_t> out(c.info.count, 0);
  if (c.info.buffer_view >= 0)
    for (size_t i = 0; i < c.info.count; ++i) out[i] = read_uint(c.span.data + c.offset + i * c.stride, csize);
  for (size_t i = 0; i < c.sparse_count; ++i) {
    uint32_t target = read_uint(c.sparse_indices.data + i * c.sparse_index_size, c.sparse_index_size);
    out[target] = read_uint(c.sparse_values.data + i * csize, csize);
  }
  return out;
}

int add_buffer_view(Document& doc, const void* data, size_t size, int target) {
  json& root = doc.json;
  if (!root.contains("buffers") || root["buffers"].empty()) {
    root["buffers"] = json::array({json{{"byteLength", 0}}});
    doc.buffers.assign(1, {});
  }
  std::vector<uint8_t>& buffer = doc.buffers[0];
  buffer.resize((buffer.size() + 3) / 4 * 4, 0);
  size_t offset = buffer.size();
  const uint8_t* bytes = static_cast<const uint8_t*>(data);
  buffer.insert(buffer.end(), bytes, bytes + size);
  root["buffers"][0]["byteLength"] = buffer.size();
  json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
  if (target) view["target"] = target;
  if (!root.contains("bufferViews")) root["bufferViews"] = json::array();
  root["bufferViews"].push_back(view);
  return int(root["bufferViews"].size() - 1);
}

int add_float_accessor(Document& doc, const float* data, size_t count, const std::string& type, bool min_max,
                       int target) {
  int k = component_count(type);
  require(k != 0, "add_float_accessor: unknown type " + type);
  require(count >= 1, "add_float_accessor: empty accessor");
  int view = add_buffer_view(doc, data, count * size_t(k) * 4, target);
  json accessor = {{"bufferView", view}, {"componentType", 5126}, {"count", count}, {"type", type}};
  if (min_max) {
    std::vector<float> lo(data, data + k), hi(data, data + k);
    for (size_t i = 1; i < count; ++i)
      for (int j = 0; j < k; ++j) {
        lo[size_t(j)] = std::min(lo[size_t(j)], data[i * size_t(k) + size_t(j)]);
        hi[size_t(j)] = std::max(hi[size_t(j)], data[i * size_t(k) + size_t(j)]);
      }
    accessor["min"] = lo;
    accessor["max"] = hi;
  }
  if (!doc.json.contains("accessors")) doc.json["accessors"] = json::array();
  doc.json["accessors"].push_back(accessor);
  return int(doc.json["accessors"].size() - 1);
}

int add_index_accessor(Document& doc, const uint32_t* indices, size_t count) {
  require(count >= 1, "add_index_accessor: empty index list");
  uint32_t largest = *std::max_element(indices, indices + count);
  // 65535 and 4294967295 are primitive-restart values, which the validator rejects as indices.
  int type = largest < 65535 ? 5123 : 5125;
  require(largest < 4294967295u, "add_index_accessor: index 4294967295 is reserved");
  int view;
  if (type == 5123) {
    std::vector<uint16_t> small(indices, indices + count);
    view = add_buffer_view(doc, small.data(), count * 2, 34963);
  } else {
    view = add_buffer_view(doc, indices, count * 4, 34963);
  }
  json accessor = {{"bufferView", view}, {"componentType", type}, {"count", count}, {"type", "SCALAR"}};
  if (!doc.json.contains("accessors")) doc.json["accessors"] = json::array();
  doc.json["accessors"].push_back(accessor);
  return int(doc.json["accessors"].size() - 1);
}

}  // namespace strata::gltf
