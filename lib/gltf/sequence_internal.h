// Pieces of the sequence code shared by extraction, creation and replacement (internal).
#pragma once

#include <optional>
#include <vector>

#include "common/mesh_sequence.h"
#include "gltf/document.h"

namespace strata::gltf::detail {

// The frame times of a mesh with `targets` morph targets, from the first weights animation
// channel that targets a node using the mesh, when that animation is one-hot (see sequence.cpp).
std::optional<std::vector<float>> animation_frame_times(const Document& document, size_t mesh, size_t targets);

// The default times when there is no usable animation: k / 30 s.
std::vector<float> default_frame_times(size_t frames);

// Appends the base POSITION accessor (frame 0, with min/max) and one delta accessor per further
// frame (with min/max). Deltas are chosen so that base + delta, summed in float as every viewer
// does, gives back the frame's position exactly wherever a float delta can. Returns the indices.
std::vector<int> add_position_accessors(Document& document, const MeshSequence& sequence);

// Appends a STEP sampler input/output pair for a one-hot weights animation over the frame times:
// at times[0] all weights 0, at times[k] weight k-1 is 1. Returns {input, output} accessors.
std::pair<int, int> add_one_hot_animation(Document& document, const std::vector<float>& times);

}  // namespace strata::gltf::detail
