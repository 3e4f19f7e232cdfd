// strata/tinygltf.h with Debian's tinygltf: a compressed file loaded by tinygltf and passed through
// strata::decode_tinygltf holds the same indices, base positions and morph targets as the file
// `strata decode` writes, and no longer names STRATA_morph_compression or KHR_draco_mesh_compression.
#include <tiny_gltf.h>

#include "strata/tinygltf.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "container/container.h"
#include "glb.h"
#include "gltf/gltf.h"

namespace strata {
namespace {
namespace fs = std::filesystem;

// Loads a GLB with tinygltf. Debian 12's tinygltf 2.7.0 refuses a primitive whose indices
// accessor has no bufferView ("accessor[N] invalid bufferView"), which every
// KHR_draco_mesh_compression primitive has (tinygltf accepts it since syoyo/tinygltf#456, 2023):
// with `draco_indices`, such accessors get bufferView 0 in the JSON for the load and -1 after
// it, the model a newer tinygltf makes.
tinygltf::Model load(const std::string& path, bool draco_indices = false) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<size_t> patched;
  if (draco_indices) {
    strata_fuzz::GltfParts parts;
    EXPECT_TRUE(strata_fuzz::split_gltf(glb.data(), glb.size(), parts));
    nlohmann::json j = nlohmann::json::parse(parts.json);
    for (const auto& mesh : j["meshes"])
      for (const auto& primitive : mesh["primitives"])
        if (primitive.contains("indices") && !j["accessors"][primitive["indices"].get<size_t>()].contains("bufferView")) {
          patched.push_back(primitive["indices"].get<size_t>());
          j["accessors"][patched.back()]["bufferView"] = 0;
        }
    parts.json = j.dump();
    glb = strata_fuzz::join_gltf(parts);
  }
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  EXPECT_TRUE(loader.LoadBinaryFromMemory(&model, &error, &warning, glb.data(), unsigned(glb.size()))) << error;
  for (size_t a : patched) model.accessors[a].bufferView = -1;
  return model;
}

// The elements of an accessor as bytes (tightly packed).
std::vector<uint8_t> accessor_bytes(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& a = model.accessors.at(size_t(index));
  const tinygltf::BufferView& view = model.bufferViews.at(size_t(a.bufferView));
  const size_t element = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)) *
                                tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  const size_t stride = view.byteStride ? view.byteStride : element;
  const unsigned char* base = model.buffers.at(size_t(view.buffer)).data.data() + view.byteOffset + a.byteOffset;
  std::vector<uint8_t> out(a.count * element);
  for (size_t i = 0; i < a.count; ++i) std::memcpy(&out[i * element], base + i * stride, element);
  return out;
}

std::vector<uint32_t> indices(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& a = model.accessors.at(size_t(index));
  std::vector<uint8_t> bytes = accessor_bytes(model, index);
  std::vector<uint32_t> out(a.count);
  for (size_t i = 0; i < a.count; ++i) {
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) std::memcpy(&out[i], &bytes[i * 4], 4);
    else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) out[i] = uint32_t(bytes[i * 2] | bytes[i * 2 + 1] << 8);
    else out[i] = bytes[i];
  }
  return out;
}

bool names(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

class TinyGltf : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::string(STRATA_BINARY_DIR) + "/test-scratch/tinygltf/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    gltf::Document doc = gltf::read_document(std::string(STRATA_SOURCE_DIR) + "/samples/uv-seam.glb");
    container::ContainerOptions o;
    o.layers.layer_count = 4;
    gltf::write_document(container::encode_document(doc, o).document, dir_ + "/c.glb", container::write_options());
  }
  // `strata decode` of c.glb with extra arguments, loaded by tinygltf.
  tinygltf::Model cli_decode(const std::string& args) {
    const std::string out = dir_ + "/plain.glb";
    const std::string command = std::string(STRATA_BINARY_DIR) + "/bin/strata decode '" + dir_ + "/c.glb' -o '" + out + "' " + args;
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return load(out);
  }
  std::string dir_;
};

void expect_same_primitive(const tinygltf::Model& ours, const tinygltf::Model& cli) {
  ASSERT_EQ(ours.meshes.size(), cli.meshes.size());
  const tinygltf::Primitive& a = ours.meshes[0].primitives[0];
  const tinygltf::Primitive& b = cli.meshes[0].primitives[0];
  EXPECT_EQ(indices(ours, a.indices), indices(cli, b.indices));
  EXPECT_EQ(accessor_bytes(ours, a.attributes.at("POSITION")), accessor_bytes(cli, b.attributes.at("POSITION")));
  for (const auto& [name, index] : b.attributes) {
    ASSERT_TRUE(a.attributes.count(name)) << name;
    EXPECT_EQ(accessor_bytes(ours, a.attributes.at(name)), accessor_bytes(cli, index)) << name;
  }
  ASSERT_EQ(a.targets.size(), b.targets.size());
  for (size_t t = 0; t < a.targets.size(); ++t)
    ASSERT_EQ(accessor_bytes(ours, a.targets[t].at("POSITION")), accessor_bytes(cli, b.targets[t].at("POSITION"))) << t;
  EXPECT_TRUE(a.extensions.empty());
  for (const auto* list : {&ours.extensionsUsed, &ours.extensionsRequired}) {
    EXPECT_FALSE(names(*list, "STRATA_morph_compression"));
    EXPECT_FALSE(names(*list, "KHR_draco_mesh_compression"));
  }
}

TEST_F(TinyGltf, FramesEqualStrataDecode) {
  tinygltf::Model model = load(dir_ + "/c.glb", /*draco_indices=*/true);
  ASSERT_TRUE(names(model.extensionsRequired, "STRATA_morph_compression"));
  Status s = decode_tinygltf(&model);
  ASSERT_TRUE(s.ok) << s.message;
  expect_same_primitive(model, cli_decode(""));
}

TEST_F(TinyGltf, CoarseLayersEqualStrataDecodeMaxLayer) {
  tinygltf::Model model = load(dir_ + "/c.glb", /*draco_indices=*/true);
  Status s = decode_tinygltf(&model, 2);
  ASSERT_TRUE(s.ok) << s.message;
  expect_same_primitive(model, cli_decode("--max-layer 2"));
}

TEST_F(TinyGltf, AFailureLeavesTheModelAsItWas) {
  tinygltf::Model model = load(dir_ + "/c.glb", /*draco_indices=*/true);
  const tinygltf::Model before = model;
  OpenOptions tiny;
  tiny.max_memory = 4096;
  Status s = decode_tinygltf(&model, 0, tiny);
  EXPECT_EQ(s.code, ErrorCode::memory_limit) << s.message;
  EXPECT_TRUE(model == before);
  EXPECT_EQ(decode_tinygltf(nullptr).code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace strata
