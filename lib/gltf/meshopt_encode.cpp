// EXT_meshopt_compression output: the bufferViews a document asks to have compressed
// (document.h) are encoded by the writer's repack (write.cpp). Input is meshopt_decode.cpp.
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "gltf/internal.h"
#include "gltf/json_util.h"

namespace strata::gltf::detail {

namespace {

// The filtered form of `data` (count elements of `stride` bytes) with the fewest bits whose
// decoding gives `data` back exactly, or nothing when no bit count does.
std::optional<std::vector<uint8_t>> exact_filter(const std::string& filter, const uint8_t* data, size_t count,
                                                 size_t stride) {
  const size_t size = count * stride;
  const bool quaternion = filter == "QUATERNION";
  if (!(quaternion ? stride == 8 : filter == "EXPONENTIAL")) return std::nullopt;
  std::vector<float> values(quaternion ? count * 4 : size / 4);  // what the encoding filters take
  if (quaternion) {
    for (size_t i = 0; i < values.size(); ++i) {
      int16_t q;
      std::memcpy(&q, data + 2 * i, 2);
      values[i] = std::max(float(q) / 32767.0f, -1.0f);
    }
  } else {
    std::memcpy(values.data(), data, size);
    for (float v : values)
      if (!std::isfinite(v)) return std::nullopt;
  }
  std::vector<uint8_t> filtered(size), decoded(size);
  for (int bits = quaternion ? 4 : 1; bits <= (quaternion ? 16 : 24); ++bits) {
    if (quaternion) {
      meshopt_encodeFilterQuat(filtered.data(), count, stride, bits, values.data());
      decoded = filtered;
      meshopt_decodeFilterQuat(decoded.data(), count, stride);
    } else {
      meshopt_encodeFilterExp(filtered.data(), count, stride, bits, values.data());
      decoded = filtered;
      meshopt_decodeFilterExp(decoded.data(), count, stride);
    }
    if (std::memcmp(decoded.data(), data, size) == 0) return filtered;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::vector<uint8_t>> encode_meshopt(const uint8_t* data, size_t size, json& request) {
  const json* stride_value = member(request, "byteStride");
  if (!stride_value || !is_index(*stride_value)) return std::nullopt;
  const size_t stride = stride_value->get<size_t>();
  if (stride == 0 || stride > 256 || stride % 4 != 0 || size == 0 || size % stride != 0) return std::nullopt;
  const size_t count = size / stride;
  const uint8_t* source = data;
  std::optional<std::vector<uint8_t>> filtered;
  if (const json* f = member(request, "filter"); f && f->is_string()) {
    filtered = exact_filter(f->get<std::string>(), data, count, stride);
    if (filtered)
      source = filtered->data();
    else
      request.erase("filter");  // the data is not exactly what the filter gives: stored unfiltered
  }
  std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
  out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), source, count, stride));
  if (out.empty() || out.size() >= size) return std::nullopt;
  request["mode"] = "ATTRIBUTES";
  request["count"] = count;
  return out;
}

}  // namespace strata::gltf::detail
