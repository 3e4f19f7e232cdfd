// Node transforms: world matrices of the nodes that instance a mesh.
#include "gltf/nodes.h"

#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/json_util.h"

namespace strata::gltf {

using detail::array_size;
using detail::member;
using nlohmann::json;

namespace {

// `count` finite numbers of member `key`, or `fallback` when absent.
template <size_t N>
std::array<double, N> numbers(const json& node, const char* key, const std::array<double, N>& fallback,
                              const std::string& where) {
  const json* v = member(node, key);
  if (!v) return fallback;
  require(v->is_array() && v->size() == N, where + "." + key + ": must be an array of " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) {
    require((*v)[i].is_number() && std::isfinite((*v)[i].get<double>()), where + "." + key + ": holds a non-number");
    out[i] = (*v)[i].get<double>();
  }
  return out;
}

// The node's local matrix: `matrix`, else translation * rotation * scale.
Matrix4 local_matrix(const json& node, const std::string& where) {
  if (member(node, "matrix")) return numbers<16>(node, "matrix", kIdentity, where);
  const auto t = numbers<3>(node, "translation", {0, 0, 0}, where);
  const auto q = numbers<4>(node, "rotation", {0, 0, 0, 1}, where);  // x y z w
  const auto s = numbers<3>(node, "scale", {1, 1, 1}, where);
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // Rotation columns of a unit quaternion, each scaled by its axis' scale.
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  Matrix4 m = kIdentity;
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[size_t(c * 4 + row)] = r[c * 3 + row] * s[size_t(c)];
  for (int row = 0; row < 3; ++row) m[size_t(12 + row)] = t[size_t(row)];
  return m;
}

}  // namespace

Matrix4 multiply(const Matrix4& a, const Matrix4& b) {
  Matrix4 out{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double sum = 0;
      for (int k = 0; k < 4; ++k) sum += a[size_t(k * 4 + row)] * b[size_t(c * 4 + k)];
      out[size_t(c * 4 + row)] = sum;
    }
  return out;
}

Matrix4 inverse_affine(const Matrix4& m) {
  // The 3x3 part by cofactors, then the translation moved back.
  const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  require(std::isfinite(det) && det != 0, "node transform is singular (a scale of 0?)");
  const double inv[9] = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
                         (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
                         (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};  // row-major
  Matrix4 out = kIdentity;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) out[size_t(col * 4 + row)] = inv[row * 3 + col];
  for (int row = 0; row < 3; ++row)
    out[size_t(12 + row)] = -(inv[row * 3] * m[12] + inv[row * 3 + 1] * m[13] + inv[row * 3 + 2] * m[14]);
  return out;
}

void transform_positions(const Matrix4& m, float* xyz, size_t count) {
  for (size_t v = 0; v < count; ++v) {
    float* p = xyz + v * 3;
    const double x = p[0], y = p[1], z = p[2];
    for (int row = 0; row < 3; ++row)
      p[row] = float(m[size_t(row)] * x + m[size_t(4 + row)] * y + m[size_t(8 + row)] * z + m[size_t(12 + row)]);
  }
}

Matrix4 mesh_world_matrix(const Document& doc, size_t mesh) {
  const json& root = doc.json;
  const size_t count = array_size(root, "nodes", doc.name);
  std::vector<int64_t> parent(count, -1);
  int64_t instance = -1;
  for (size_t n = 0; n < count; ++n) {
    const json& node = root["nodes"][n];
    const std::string where = doc.name + ": nodes[" + std::to_string(n) + "]";
    if (const json* m = member(node, "mesh"); instance < 0 && m && detail::is_index(*m) && m->get<uint64_t>() == mesh)
      instance = int64_t(n);
    const json* children = member(node, "children");
    if (!children) continue;
    require(children->is_array(), where + ".children: must be an array");
    for (const json& c : *children) {
      const size_t child = detail::index_value(c, count, where + ".children");
      require(parent[child] < 0, doc.name + ": nodes[" + std::to_string(child) + "] has two parents");
      parent[child] = int64_t(n);
    }
  }
  Matrix4 world = kIdentity;
  size_t steps = 0;
  for (int64_t n = instance; n >= 0; n = parent[size_t(n)]) {
    require(++steps <= count, doc.name + ": the node hierarchy has a cycle");
    world = multiply(local_matrix(root["nodes"][size_t(n)], doc.name + ": nodes[" + std::to_string(n) + "]"), world);
  }
  return world;
}

}  // namespace strata::gltf
