// The decomposition on the real sequences in STRATA_DATA_DIR (skipped when absent): the growth
// targets of issue 3 and the full property checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "layers/layers.h"
#include "reference.h"

namespace strata::test {
namespace {

struct GlbMesh {
  uint32_t vertex_count = 0;
  std::vector<uint32_t> indices;
};

// Just enough GLB to get the first primitive's triangles (the data files are plain, uncompressed
// glTF with uint16/uint32 indices). Keeps this test independent of the gltf module.
bool read_glb(const std::string& path, GlbMesh& mesh) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto u32 = [&](size_t at) {
    uint32_t x;
    std::memcpy(&x, &b[at], 4);
    return x;
  };
  if (b.size() < 20 || u32(0) != 0x46546C67) return false;
  nlohmann::json js;
  size_t bin = 0;
  for (size_t at = 12; at + 8 <= b.size();) {
    uint32_t len = u32(at), type = u32(at + 4);
    if (at + 8 + len > b.size()) return false;
    if (type == 0x4E4F534A) js = nlohmann::json::parse(b.begin() + long(at + 8), b.begin() + long(at + 8 + len));
    if (type == 0x004E4942) bin = at + 8;
    at += 8 + len;
  }
  const auto& prim = js["meshes"][0]["primitives"][0];
  const auto& acc = js["accessors"][prim["indices"].get<int>()];
  const auto& view = js["bufferViews"][acc["bufferView"].get<int>()];
  size_t start = bin + view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0));
  size_t count = acc["count"];
  int type = acc["componentType"];
  for (size_t i = 0; i < count; ++i) {
    uint32_t v = 0;
    if (type == 5125) {
      v = u32(start + 4 * i);
    } else if (type == 5123) {
      v = uint32_t(b[start + 2 * i]) | uint32_t(b[start + 2 * i + 1]) << 8;
    } else {
      return false;
    }
    mesh.indices.push_back(v);
  }
  mesh.vertex_count = js["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"];
  return true;
}

// Vertex counts of LOD 1..L.
std::vector<size_t> cumulative(const Layers& layers) {
  std::vector<size_t> c;
  size_t sum = 0;
  for (const auto& v : layers.vertices) c.push_back(sum += v.size());
  return c;
}

void growth_targets(const char* name, int layer_count) {
  GlbMesh mesh;
  if (!read_glb(std::string(STRATA_DATA_DIR) + "/" + name, mesh)) GTEST_SKIP() << name << " not available";
  DecomposeOptions options;
  options.layer_count = layer_count;
  Layers layers = decompose(mesh.indices.data(), mesh.indices.size(), mesh.vertex_count, options);
  ASSERT_EQ(layers.layer_count, layer_count);
  std::vector<size_t> c = cumulative(layers);
  double sum = 0, lowest = 1e9;
  std::string counts;
  for (int l = 2; l <= layer_count; ++l) {
    double g = double(c[l - 1]) / double(c[l - 2]);
    sum += g;
    lowest = std::min(lowest, g);
  }
  for (size_t x : c) counts += std::to_string(x) + " ";
  double average = sum / (layer_count - 1);
  std::printf("%s: LOD vertex counts %s average growth %.3f, lowest %.3f\n", name, counts.c_str(), average, lowest);
  EXPECT_GE(average, 1.30);
  EXPECT_LE(average, 1.45);
  EXPECT_GE(lowest, 1.20);
  check_decomposition(mesh.indices, mesh.vertex_count, layers, true, name);
}

TEST(RealData, ChickenEightLayers) { growth_targets("chicken.glb", 8); }
TEST(RealData, CowSixLayers) { growth_targets("cow.glb", 6); }

TEST(RealData, AutomaticOnAllSequences) {
  int found = 0;
  for (const char* name : {"chicken.glb", "cow.glb", "dance.glb", "horse-gallop.glb"}) {
    GlbMesh mesh;
    if (!read_glb(std::string(STRATA_DATA_DIR) + "/" + name, mesh)) continue;
    found++;
    Layers layers = decompose(mesh.indices.data(), mesh.indices.size(), mesh.vertex_count, {});
    EXPECT_GE(layers.layer_count, 6) << name;
    check_decomposition(mesh.indices, mesh.vertex_count, layers, true, name);
  }
  if (!found) GTEST_SKIP() << "no sequences in " << STRATA_DATA_DIR;
}

}  // namespace
}  // namespace strata::test
