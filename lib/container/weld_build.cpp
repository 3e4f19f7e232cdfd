// Welded vertices, the encoder's part (weld.cpp has the decoder's): which glTF vertices share a
// trajectory, the weld map's bytes, and the sequence of the points the stream codes.
#include <algorithm>
#include <cstring>

#include "container/internal.h"

namespace strata::container::detail {

Weld weld_trajectories(const MeshSequence& s) {
  const uint32_t n = s.vertex_count;
  const size_t frames = s.frame_count();
  // FNV-1a of every vertex's trajectory bytes, frame by frame (frame-major reads), then the
  // vertices sorted by hash; equal hashes are compared exactly, so a collision never welds.
  std::vector<uint64_t> hash(n, 0xcbf29ce484222325ull);
  for (size_t f = 0; f < frames; ++f) {
    const uint8_t* frame = reinterpret_cast<const uint8_t*>(s.frame(f));
    for (uint32_t v = 0; v < n; ++v)
      for (size_t b = 0; b < 12; ++b) hash[v] = (hash[v] ^ frame[size_t(v) * 12 + b]) * 0x100000001b3ull;
  }
  std::vector<uint32_t> order(n);
  for (uint32_t v = 0; v < n; ++v) order[v] = v;
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return hash[a] != hash[b] ? hash[a] < hash[b] : a < b; });
  auto same_trajectory = [&](uint32_t a, uint32_t b) {
    for (size_t f = 0; f < frames; ++f)
      if (std::memcmp(s.frame(f) + size_t(a) * 3, s.frame(f) + size_t(b) * 3, 3 * sizeof(float)) != 0) return false;
    return true;
  };
  // Within a run of equal hashes (ascending vertex order) each vertex joins the first earlier
  // class whose representative (its smallest vertex) has the same trajectory.
  std::vector<uint32_t> representative(n);
  std::vector<uint32_t> classes;
  for (uint32_t i = 0; i < n;) {
    uint32_t j = i;
    while (j < n && hash[order[j]] == hash[order[i]]) ++j;
    classes.clear();
    for (uint32_t k = i; k < j; ++k) {
      const uint32_t v = order[k];
      representative[v] = v;
      for (uint32_t r : classes)
        if (same_trajectory(r, v)) {
          representative[v] = r;
          break;
        }
      if (representative[v] == v) classes.push_back(v);
    }
    i = j;
  }
  return weld_from_representatives(representative);
}

// Each copy's point is stored as its distance back from the newest point started before the
// copy (0: that point), an unsigned LEB128: seams and soups copy recent points, so mostly 1 byte.
std::vector<uint8_t> weld_map_bytes(const Weld& w) {
  std::vector<uint8_t> out(weld_mask_bytes(w.vertex_count), 0);
  uint32_t points = 0;  // started before v
  for (uint32_t v = 0; v < w.vertex_count; ++v) {
    const uint32_t p = w.point_of_vertex[v];
    if (w.vertex_of_point[p] == v) {  // the point's first vertex
      ++points;
      continue;
    }
    out[v / 8] = uint8_t(out[v / 8] | (1u << (v % 8)));
    for (uint32_t back = points - 1 - p;; back >>= 7) {
      out.push_back(uint8_t((back & 0x7f) | (back >= 0x80 ? 0x80 : 0)));
      if (back < 0x80) break;
    }
  }
  return out;
}

MeshSequence weld_sequence(const MeshSequence& s, const Weld& w, const std::vector<uint32_t>& vertex_indices) {
  MeshSequence points;
  points.name = s.name;
  points.times = s.times;
  points.vertex_count = w.point_count;
  points.indices = point_indices(w, vertex_indices);
  points.positions = gather_positions(s.positions, s.vertex_count, s.frame_count(), w.vertex_of_point);
  return points;
}

}  // namespace strata::container::detail
