// Welded vertices (spec/STRATA_morph_compression/README.md, "Welded vertices"): glTF vertices
// whose positions are bit-equal in every frame (the split copies of a triangle soup or of a UV
// or normal seam) are one point of the stream, and the weld map gives every glTF vertex its point.
#include <algorithm>
#include <cstring>

#include "common/error.h"
#include "container/internal.h"

namespace strata::container::detail {

namespace {

size_t mask_bytes(uint32_t vertex_count) { return (size_t(vertex_count) + 7) / 8; }

// Numbers the points in the order of their first vertex and fills vertex_of_point.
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

}  // namespace

Weld identity_weld(uint32_t vertex_count) {
  std::vector<uint32_t> representative(vertex_count);
  for (uint32_t v = 0; v < vertex_count; ++v) representative[v] = v;
  return weld_from_representatives(representative);
}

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
  std::vector<uint8_t> out(mask_bytes(w.vertex_count), 0);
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

Weld parse_weld_map(const uint8_t* data, size_t size, uint32_t vertex_count, uint32_t point_count,
                    const std::string& where) {
  const size_t mask = mask_bytes(vertex_count);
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

MeshSequence weld_sequence(const MeshSequence& s, const Weld& w, const std::vector<uint32_t>& vertex_indices) {
  MeshSequence points;
  points.name = s.name;
  points.times = s.times;
  points.vertex_count = w.point_count;
  points.indices = point_indices(w, vertex_indices);
  points.positions = gather_positions(s.positions, s.vertex_count, s.frame_count(), w.vertex_of_point);
  return points;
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
