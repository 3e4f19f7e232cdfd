// A generated morph animation with authored NORMAL and TANGENT targets, shared by the container
// and loader tests.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "gltf/gltf.h"
#include "synth/synth.h"

namespace strata::test {

// A cloth animation whose authored normals lean away from the surface normal by an angle that
// changes per vertex and frame (as a normal map baked into the morph targets would), with TANGENT
// targets: regenerating would change the shading by up to ~20 degrees.
inline gltf::Document authored_normals_animation() {
  const MeshSequence s = synth::cloth_sheet(10, 30);  // 1 s at 30 fps: the browser test sees it advance
  gltf::Document doc = gltf::make_sequence_document(s);
  const size_t V = s.vertex_count, F = s.frame_count();
  auto normal = [&](size_t f, size_t v, float* n) {
    const double a = 0.35 * std::sin(0.7 * double(v) + 0.9 * double(f)), b = 0.2 * std::cos(1.3 * double(v) + 0.4 * double(f));
    const double x = std::sin(a), y = std::sin(b) * std::cos(a), z = std::cos(a) * std::cos(b);
    n[0] = float(x);
    n[1] = float(y);
    n[2] = float(z);
  };
  std::vector<float> base(V * 3), tangent(V * 4, 0), delta(V * 3);
  for (size_t v = 0; v < V; ++v) {
    normal(0, v, &base[v * 3]);
    tangent[v * 4] = 1;
    tangent[v * 4 + 3] = 1;
  }
  nlohmann::json& prim = doc.json["meshes"][0]["primitives"][0];
  prim["attributes"]["NORMAL"] = gltf::add_float_accessor(doc, base.data(), V, "VEC3", false, 34962);
  prim["attributes"]["TANGENT"] = gltf::add_float_accessor(doc, tangent.data(), V, "VEC4", false, 34962);
  for (size_t k = 1; k < F; ++k) {
    for (size_t v = 0; v < V; ++v) {
      float n[3];
      normal(k, v, n);
      for (size_t j = 0; j < 3; ++j) delta[v * 3 + j] = n[j] - base[v * 3 + j];
    }
    prim["targets"][k - 1]["NORMAL"] = gltf::add_float_accessor(doc, delta.data(), V, "VEC3", false, 34962);
    for (size_t i = 0; i < V * 3; ++i) delta[i] = 0.05f * float(std::sin(double(i) + double(k)));
    prim["targets"][k - 1]["TANGENT"] = gltf::add_float_accessor(doc, delta.data(), V, "VEC3", false, 34962);
  }
  return doc;
}

}  // namespace strata::test
