// Node transforms (glTF 2.0 section 3.5): where a mesh's vertices land in the scene.
//
// Files made by other tools put part of the geometry in the nodes: KHR_mesh_quantization stores
// integer positions and carries the dequantization (scale and offset) in the node that instances
// the mesh, as gltfpack does. Comparing two files' vertices is only meaningful in one space.
#pragma once

#include <array>

#include "gltf/document.h"

namespace strata::gltf {

// A column-major 4x4 affine matrix, as glTF's node.matrix.
using Matrix4 = std::array<double, 16>;

constexpr Matrix4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

// The world matrix of the first node (by index) that instances mesh `mesh`: its own matrix or TRS
// times its parents'. Identity when no node instances it. Throws Error on a malformed node (a
// matrix that is not 16 numbers, a node with two parents, a cycle).
Matrix4 mesh_world_matrix(const Document& document, size_t mesh);

// a * b.
Matrix4 multiply(const Matrix4& a, const Matrix4& b);

// The inverse of an affine matrix (last row 0 0 0 1); throws Error when it is singular.
Matrix4 inverse_affine(const Matrix4& m);

// Applies an affine matrix to `count` xyz positions in place (in double, rounded to float once).
void transform_positions(const Matrix4& m, float* xyz, size_t count);

}  // namespace strata::gltf
