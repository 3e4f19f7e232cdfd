// The connectivities the stream harness decodes against (a stream only decodes with the
// connectivity it was encoded for, which lives outside the stream). Shared by the harness
// (entry_points.cpp) and the seed generator (make_seeds.cpp), which encodes these same meshes.
#pragma once

#include <cstdint>

#include "common/mesh_sequence.h"
#include "synth/synth.h"

namespace strata_fuzz {

constexpr uint32_t kStreamMeshCount = 4;

// Small on purpose (tens to a few hundred vertices): more executions per second, and every
// topology class the codec treats differently: closed, open with boundary, several components with
// an isolated vertex, a seam.
inline strata::MeshSequence stream_mesh(uint32_t index, int frames) {
  switch (index % kStreamMeshCount) {
    case 0: return strata::synth::closed_surface(1, frames);      // 42 vertices, closed
    case 1: return strata::synth::cloth_sheet(6, frames);         // 49 vertices, boundary
    case 2: return strata::synth::components(0, frames, true);    // 3 icosahedra + cube + isolated vertex
    default: return strata::synth::uv_seam_cylinder(8, 4, frames);  // seam column stored twice
  }
}

}  // namespace strata_fuzz
