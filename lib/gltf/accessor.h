// Reading accessors (glTF 2.0 section 3.6 and KHR_mesh_quantization) and appending new ones.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gltf/document.h"

namespace strata::gltf {

// The checked shape of one accessor.
struct AccessorInfo {
  int component_type = 0;     // 5120..5126
  int components = 0;         // 1 (SCALAR) .. 16 (MAT4)
  size_t count = 0;
  bool normalized = false;
  int buffer_view = -1;       // -1: no bufferView (reads as zeros, then sparse)
};

// Checks accessor `index` (type, component type, count, bounds of its bufferView and buffer,
// byteStride, sparse parts) and returns its shape. Throws Error naming the document and accessor.
AccessorInfo accessor_info(const Document& document, int index);

// All elements as floats, count * components values. Normalized integers map to [-1,1] / [0,1]
// as the spec defines; other integers convert to their value. Sparse substitution applied.
std::vector<float> read_accessor_floats(const Document& document, int index);

// An index accessor (SCALAR of UNSIGNED_BYTE/SHORT/INT) as uint32.
std::vector<uint32_t> read_indices(const Document& document, int index);

// Appends bytes as a new bufferView of buffer 0 (created if missing) and returns its index.
// target: 34962 (ARRAY_BUFFER), 34963 (ELEMENT_ARRAY_BUFFER) or 0 for none.
int add_buffer_view(Document& document, const void* data, size_t size, int target);

// Appends a float accessor ("SCALAR", "VEC3", ...) with its own bufferView. With min_max the
// accessor gets exact per-component min/max of the stored values. Returns the accessor index.
int add_float_accessor(Document& document, const float* data, size_t count, const std::string& type,
                       bool min_max, int target);

// Appends an index accessor, using the smallest of UNSIGNED_BYTE/SHORT/INT that fits.
int add_index_accessor(Document& document, const uint32_t* indices, size_t count);

}  // namespace strata::gltf
