// Which vertex of another file's animation is which vertex of the original's.
//
// Other tools reorder vertices (gltfpack's vertex cache and fetch optimisation), drop unreferenced
// ones, weld duplicates, and a --max-layer decode keeps only the layer's vertices. A vertex is
// identified by its trajectory (its positions in every frame): each reference vertex is measured
// against the test vertex whose trajectory is nearest (Euclidean over all frames). A reference
// vertex counts as absent from the test when no test vertex has it (or a reference vertex with
// exactly its trajectory) as its own nearest: that is what the test dropped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/mesh_sequence.h"

namespace strata {

struct VertexMatch {
  // Per reference vertex: the test vertex it is measured against, or -1 when it is absent.
  std::vector<int64_t> test_of_reference;
  size_t matched = 0;  // reference vertices with a test vertex
};

// Matches by trajectory (exact nearest neighbours, a k-d tree over the trajectories). Throws
// Error when the frame counts differ or either sequence has no vertex.
VertexMatch match_vertices_by_trajectory(const MeshSequence& reference, const MeshSequence& test);

// The positions of the matched reference vertices and of their test vertices, frame-major as in
// MeshSequence (match.matched vertices per frame), for compare_positions.
void matched_positions(const MeshSequence& reference, const MeshSequence& test, const VertexMatch& match,
                       std::vector<float>& reference_out, std::vector<float>& test_out);

}  // namespace strata
