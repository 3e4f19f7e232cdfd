// The data a document carries besides its meshes' compressed geometry (animation keyframes,
// skins, attributes and indices Draco does not hold), made as small as gltfpack -cc makes it:
// keyframes quantized as gltfpack quantizes them, identical sampler inputs and outputs shared,
// min/max kept only where the spec requires them and written with binary32's shortest digits,
// the accessors of one kind gathered into one bufferView, and each such bufferView given an
// EXT_meshopt_compression request (document.h) that write_document carries out.
#pragma once

#include <cstddef>

#include "gltf/document.h"

namespace strata::gltf {

struct CompactOptions {
  // Keyframes of LINEAR and STEP samplers (CUBICSPLINE ones are only compressed, losslessly):
  int rotation_bits = 12;     // unit quaternions as normalized shorts on the grid of meshopt's QUATERNION
                              // filter of this many bits (4..16; gltfpack -ar, same default)
  int translation_bits = 16;  // float mantissa bits kept, meshopt's EXPONENTIAL filter (1..24; gltfpack -at)
  int scale_bits = 16;        // the same for scale (gltfpack -as)
  bool weights_as_shorts = true;  // morph weights in [0,1] ([-1,1]) as normalized (signed) shorts (gltfpack: bytes)
};

struct CompactReport {
  size_t quantized_outputs = 0;  // sampler outputs quantized
  size_t shared_inputs = 0;      // sampler inputs replaced by an identical earlier one
  size_t shared_outputs = 0;     // sampler outputs replaced by an identical earlier one (same path)
  size_t dropped_bounds = 0;     // accessors whose optional min/max were removed
  size_t gathered_views = 0;     // bufferViews with a compression request
  double rotation_error = 0;     // largest quaternion component change (sign of q chosen best)
  double translation_error = 0;  // largest change of a translation coordinate
  double scale_error = 0;        // largest change of a scale coordinate
  double weight_error = 0;       // largest change of a morph weight
};

// Rewrites the document in place as described above. Accessors that more than one place uses in
// different roles, sparse accessors and bufferViews shared with other users are left as they are.
CompactReport compact_document(Document& document, const CompactOptions& options = {});

}  // namespace strata::gltf
