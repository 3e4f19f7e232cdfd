// MeshSequence: an animated triangle mesh with fixed connectivity.
//
// This is the data model every module works on: F frames of V float positions over one triangle
// list. Static per-vertex attributes (normals, UVs, colours, skin) are not part of it: the glTF
// layer keeps them in its document and puts them back untouched.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace strata {

struct MeshSequence {
  std::string name;
  uint32_t vertex_count = 0;
  // Triangle list, 3 indices per triangle, each < vertex_count.
  std::vector<uint32_t> indices;
  // Frame-major positions: positions[(f * vertex_count + v) * 3 + axis].
  std::vector<float> positions;
  // Presentation time of each frame in seconds, one per frame, non-decreasing.
  std::vector<float> times;

  size_t frame_count() const { return vertex_count ? positions.size() / (size_t(vertex_count) * 3) : 0; }
  size_t triangle_count() const { return indices.size() / 3; }
  const float* frame(size_t f) const { return positions.data() + f * size_t(vertex_count) * 3; }
  float* frame(size_t f) { return positions.data() + f * size_t(vertex_count) * 3; }
};

// Throws Error unless the sequence is well formed: at least one frame, a whole number of frames,
// indices in range, a whole number of triangles, finite positions, one time per frame.
// `what` names the sequence in the message (a file name, say).
void validate(const MeshSequence& sequence, const std::string& what);

}  // namespace strata
