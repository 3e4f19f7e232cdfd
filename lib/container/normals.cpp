// Vertex normals regenerated from decoded positions: area-weighted (the unnormalised cross
// product of each triangle's edges is its normal times twice its area), summed over all vertices
// at the same position so that split vertices of a seam get one shared normal.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "container/container.h"
#include "container/internal.h"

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

std::vector<float> regenerated_normal_targets(const float* frames, uint32_t vertex_count, size_t frame_count,
                                              const std::vector<uint32_t>& indices) {
  const size_t per_frame = size_t(vertex_count) * 3;
  if (frame_count < 2) return {};
  std::vector<float> targets((frame_count - 1) * per_frame);
  std::vector<uint32_t> groups = position_groups(frames, vertex_count);
  std::vector<float> n0(per_frame);
  vertex_normals(frames, vertex_count, indices.data(), indices.size(), groups, n0.data());
  for (size_t k = 1; k < frame_count; ++k) {
    float* nk = targets.data() + (k - 1) * per_frame;
    vertex_normals(frames + k * per_frame, vertex_count, indices.data(), indices.size(), groups, nk);
    for (size_t i = 0; i < per_frame; ++i) nk[i] -= n0[i];
  }
  return targets;
}

namespace detail {

double angle_degrees(const float* a, const float* b) {
  const double c[3] = {double(a[1]) * b[2] - double(a[2]) * b[1], double(a[2]) * b[0] - double(a[0]) * b[2],
                       double(a[0]) * b[1] - double(a[1]) * b[0]};
  const double cross = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  const double dot = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2];
  return std::atan2(cross, dot) * (180.0 / 3.14159265358979323846);
}

AngleStats normal_angles(const std::vector<float>& base, const std::vector<float>& authored,
                         const std::vector<float>& shown) {
  std::vector<double> angles;
  angles.reserve(authored.size() / 3);
  for (size_t i = 0; i < authored.size(); i += 3) {
    const size_t b = i % base.size();
    const float a[3] = {base[b] + authored[i], base[b + 1] + authored[i + 1], base[b + 2] + authored[i + 2]};
    const float s[3] = {base[b] + shown[i], base[b + 1] + shown[i + 1], base[b + 2] + shown[i + 2]};
    if (a[0] == 0 && a[1] == 0 && a[2] == 0) continue;  // no authored direction to compare with
    angles.push_back(angle_degrees(a, s));
  }
  AngleStats stats;
  if (angles.empty()) return stats;
  stats.max = *std::max_element(angles.begin(), angles.end());
  auto p99 = angles.begin() + std::ptrdiff_t(std::min(angles.size() - 1, size_t(0.99 * double(angles.size()))));
  std::nth_element(angles.begin(), p99, angles.end());
  stats.p99 = *p99;
  return stats;
}

}  // namespace detail

}  // namespace strata::container
