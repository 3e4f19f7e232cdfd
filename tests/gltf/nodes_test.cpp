// Node transforms: TRS and matrix nodes, parents, and malformed hierarchies.
#include "gltf/nodes.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace strata::gltf {
namespace {

Document with_nodes(const nlohmann::json& nodes) {
  Document doc;
  doc.name = "t.gltf";
  doc.json = {{"asset", {{"version", "2.0"}}}, {"nodes", nodes}};
  return doc;
}

TEST(Nodes, WorldMatrixComposesParentsAndTrs) {
  // Parent: translate (1,2,3). Child: rotate 90 degrees about z, scale 2, instancing mesh 0.
  const double h = std::sqrt(0.5);
  const Document doc = with_nodes(nlohmann::json::array(
      {{{"children", {1}}, {"translation", {1, 2, 3}}}, {{"mesh", 0}, {"rotation", {0, 0, h, h}}, {"scale", {2, 2, 2}}}}));
  float p[3] = {1, 0, 0};
  transform_positions(mesh_world_matrix(doc, 0), p, 1);
  // x -> scaled to 2, rotated onto y, then moved: (1, 4, 3).
  EXPECT_NEAR(p[0], 1, 1e-6);
  EXPECT_NEAR(p[1], 4, 1e-6);
  EXPECT_NEAR(p[2], 3, 1e-6);
  // The inverse takes it back.
  transform_positions(inverse_affine(mesh_world_matrix(doc, 0)), p, 1);
  EXPECT_NEAR(p[0], 1, 1e-6);
  EXPECT_NEAR(p[1], 0, 1e-6);
  EXPECT_NEAR(p[2], 0, 1e-6);
  // A mesh no node instances stays where it is.
  EXPECT_EQ(mesh_world_matrix(doc, 5), kIdentity);
}

TEST(Nodes, MatrixNodesAreColumnMajor) {
  const Document doc = with_nodes(nlohmann::json::array({{{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1}}}}));
  float p[3] = {0, 0, 0};
  transform_positions(mesh_world_matrix(doc, 0), p, 1);
  EXPECT_EQ(p[0], 5);
  EXPECT_EQ(p[1], 6);
  EXPECT_EQ(p[2], 7);
}

TEST(Nodes, MalformedHierarchiesAreErrors) {
  EXPECT_THROW(mesh_world_matrix(with_nodes(nlohmann::json::array({{{"mesh", 0}, {"children", {0}}}})), 0), Error);
  EXPECT_THROW(mesh_world_matrix(with_nodes(nlohmann::json::array({{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}})), 0), Error);
  EXPECT_THROW(mesh_world_matrix(with_nodes(nlohmann::json::array({{{"mesh", 0}, {"matrix", {1, 2}}}})), 0), Error);
  EXPECT_THROW(mesh_world_matrix(with_nodes(nlohmann::json::array({{{"children", {9}}}})), 0), Error);
  EXPECT_THROW(inverse_affine(Matrix4{}), Error);
}

}  // namespace
}  // namespace strata::gltf
