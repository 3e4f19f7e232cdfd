// Pruning accessors a document no longer uses, so that replaced data does not ride along in the
// output (write_document's repack then drops the bufferViews, and their bytes, that only those
// accessors referenced).
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gltf/document.h"

namespace strata::gltf {

// The JSON paths (with "*" for any array index or object key) whose integer values are accessor
// indices: primitives' attributes, indices and targets, animation samplers, skins, and
// EXT_mesh_gpu_instancing. An extension not listed here that points at accessors is not seen.
const std::vector<std::string>& accessor_reference_paths();

// For each accessor of `root`, how many times accessor_reference_paths() name it.
std::vector<size_t> accessor_reference_counts(const nlohmann::json& root);

// Removes every accessor i with removable[i] (i < removable.size()) that nothing references, and
// renumbers the references to the accessors that stay. Returns how many were removed.
size_t remove_unreferenced_accessors(Document& document, const std::vector<bool>& removable);

// Removes the accessors `output` stopped using: every accessor nothing in `output` references,
// except those `input` already left unreferenced (an extension strata does not know may use them,
// so they stay as the input had them). For documents edited by appending accessors only (encode,
// decode): output's first accessors are input's, in the same order. Returns how many were removed.
size_t prune_unused_accessors(Document& output, const nlohmann::json& input);
// The same with accessor_reference_counts(input) taken earlier (for a document edited in place).
size_t prune_unused_accessors(Document& output, const std::vector<size_t>& input_references);

}  // namespace strata::gltf
