// Vertex normals regenerated from decoded positions: area-weighted (the unnormalised cross
// product of each triangle's edges is its normal times twice its area), summed over all vertices
// at the same position so that split vertices of a seam get one shared normal.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "container/container.h"

namespace strata::container {

std::vector<uint32_t> position_groups(const float* positions, uint32_t vertex_count) {
  std::vector<uint32_t> order(vertex_count);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [positions](uint32_t a, uint32_t b) {
    for (int k = 0; k < 3; ++k) {
      float x = positions[size_t(a) * 3 + size_t(k)], y = positions[size_t(b) * 3 + size_t(k)];
      if (x != y) return x < y;
    }
    return a < b;  // total order: ties broken by index
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<uint32_t> groups(vertex_count);
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    const float* p = positions + size_t(order[i]) * 3;
    // order[i] is the smallest index of its run because ties sort by index.
    while (j < order.size()) {
      const float* q = positions + size_t(order[j]) * 3;
      if (q[0] != p[0] || q[1] != p[1] || q[2] != p[2]) break;
      groups[order[j]] = order[i];
      ++j;
    }
    i = j;
  }
  return groups;
}

void vertex_normals(const float* positions, uint32_t vertex_count, const uint32_t* indices, size_t index_count,
                    const std::vector<uint32_t>& groups, float* normals) {
  std::vector<double> sum(size_t(vertex_count) * 3, 0.0);
  for (size_t t = 0; t + 2 < index_count; t += 3) {
    const float* a = positions + size_t(indices[t]) * 3;
    const float* b = positions + size_t(indices[t + 1]) * 3;
    const float* c = positions + size_t(indices[t + 2]) * 3;
    double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    double w[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (size_t k = 0; k < 3; ++k) {
      size_t g = groups[indices[t + k]];
      for (size_t j = 0; j < 3; ++j) sum[g * 3 + j] += n[j];
    }
  }
  for (uint32_t v = 0; v < vertex_count; ++v) {
    const double* s = sum.data() + size_t(groups[v]) * 3;
    double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    float* out = normals + size_t(v) * 3;
    if (len > 0) {
      for (int j = 0; j < 3; ++j) out[j] = float(s[j] / len);
    } else {
      out[0] = 0.0f;  // no triangle (or only degenerate ones): an arbitrary unit normal
      out[1] = 0.0f;
      out[2] = 1.0f;
    }
  }
}

}  // namespace strata::container
