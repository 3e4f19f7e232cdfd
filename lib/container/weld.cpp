// Welded vertices (spec/STRATA_morph_compression/README.md, "Welded vertices"): glTF vertices
// whose positions are bit-equal in every frame (the split copies of a triangle soup or of a UV
// or normal seam) are one point of the stream, and the weld map gives every glTF vertex its point.
// This file reads a weld map and applies a weld (the decoder's part); weld_build.cpp finds the
// welded vertices and writes the map (the encoder's).
#include <cstring>

#include "common/error.h"
#include "container/internal.h"

namespace strata::container::detail {

size_t weld_mask_bytes(uint32_t vertex_count) { return (size_t(vertex_count) + 7) / 8; }

Weld weld_from_representatives(const std::vector<uint32_t>& representative) {
  Weld w;
  w.vertex_count = uint32_t(representative.size());
  w.point_of_vertex.resize(representative.size());
  for (uint32_t v = 0; v < w.vertex_count; ++v) {
    if (representative[v] == v) {
      w.point_of_vertex[v] = uint32_t(w.vertex_of_point.size());
      w.vertex_of_point.push_back(v);
    } else {
      w.point_of_vertex[v] = w.point_of_vertex[representative[v]];
    }
  }
  w.point_count = uint32_t(w.vertex_of_point.size());
  return w;
}

Weld identity_weld(uint32_t vertex_count) {
  std::vector<uint32_t> representative(vertex_count);
  for (uint32_t v = 0; v < vertex_count; ++v) representative[v] = v;
  return weld_from_representatives(representative);
}

Weld parse_weld_map(const uint8_t* data, size_t size, uint32_t vertex_count, uint32_t point_count,
                    const std::string& where) {
  const size_t mask = weld_mask_bytes(vertex_count);
  require(size >= mask, where + ": " + std::to_string(size) + " bytes cannot mark " + std::to_string(vertex_count) +
                            " vertices (" + std::to_string(mask) + " bytes needed)");
  uint64_t copies = 0;
  for (uint32_t v = 0; v < vertex_count; ++v) copies += (data[v / 8] >> (v % 8)) & 1u;
  if (vertex_count % 8 != 0)
    require((data[mask - 1] >> (vertex_count % 8)) == 0, where + ": bits set beyond the last vertex");
  require(copies < vertex_count && vertex_count - copies == point_count,
          where + ": " + std::to_string(vertex_count - copies) + " points (vertices not marked as copies), the stream has " +
              std::to_string(point_count));
  std::vector<uint32_t> representative(vertex_count);
  std::vector<uint32_t> first_vertex;  // of each point started so far
  first_vertex.reserve(point_count);
  size_t at = mask;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (((data[v / 8] >> (v % 8)) & 1u) == 0) {
      representative[v] = v;
      first_vertex.push_back(v);
      continue;
    }
    // The distance back, LEB128 in its shortest form: at most 5 bytes, no final zero byte after the first.
    uint64_t back = 0;
    for (int k = 0;; ++k) {
      require(at < size, where + ": ends inside the entry of vertex " + std::to_string(v));
      require(k < 5, where + ": the entry of vertex " + std::to_string(v) + " is longer than 5 bytes");
      const uint8_t byte = data[at++];
      require(k == 0 || byte != 0, where + ": the entry of vertex " + std::to_string(v) + " is not in its shortest form");
      back |= uint64_t(byte & 0x7f) << (7 * k);
      if ((byte & 0x80) == 0) break;
    }
    require(back < first_vertex.size(), where + ": vertex " + std::to_string(v) + " is a copy of the point " +
                                            std::to_string(back) + " back, but only " + std::to_string(first_vertex.size()) +
                                            " points start before it");
    representative[v] = first_vertex[first_vertex.size() - 1 - size_t(back)];
  }
  require(at == size, where + ": " + std::to_string(size - at) + " bytes after the last copy's entry");
  return weld_from_representatives(representative);
}

std::vector<uint32_t> point_indices(const Weld& w, std::vector<uint32_t> vertex_indices) {
  for (uint32_t& i : vertex_indices) i = w.point_of_vertex[i];
  return vertex_indices;
}

std::vector<float> gather_positions(const std::vector<float>& frames, uint32_t count, size_t frame_count,
                                    const std::vector<uint32_t>& chosen) {
  std::vector<float> out(frame_count * chosen.size() * 3);
  for (size_t f = 0; f < frame_count; ++f) {
    const float* in = frames.data() + f * size_t(count) * 3;
    float* o = out.data() + f * chosen.size() * 3;
    for (size_t i = 0; i < chosen.size(); ++i) std::memcpy(o + i * 3, in + size_t(chosen[i]) * 3, 3 * sizeof(float));
  }
  return out;
}

}  // namespace strata::container::detail
