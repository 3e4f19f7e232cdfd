// Mesh sequences in glTF: a primitive with POSITION morph targets is F frames of one mesh.
#pragma once

#include <vector>

#include "common/mesh_sequence.h"
#include "gltf/document.h"

namespace strata::gltf {

struct SequencePrimitive {
  int mesh = -1;
  int primitive = -1;
  MeshSequence sequence;
  // True when the frame times came from a one-hot weights animation; false = k/30 s.
  bool times_from_animation = false;
};

// Every triangle primitive (mode 4) with at least one POSITION morph target, in mesh/primitive
// order. Frame 0 = base POSITION, frame k = base + (delta of target k-1), summed in float; targets
// without POSITION contribute zero. Non-indexed primitives get indices 0,1,2,... Primitives with
// other modes are skipped (no triangles to code). Frame times: see sequence.cpp.
// Throws Error naming the file on malformed data or on a required extension that affects geometry
// and is not understood.
// max_memory caps the frames materialised (12 bytes per vertex and frame, all primitives
// together), checked from the declared counts before any is read.
std::vector<SequencePrimitive> extract_sequences(const Document& document, uint64_t max_memory = kDefaultMaxMemory);

// The first triangle primitive (mode 4, in mesh order) as one frame: its POSITION and triangles,
// named after its mesh. The connectivity for a point cache. Throws Error when there is none.
MeshSequence first_triangle_mesh(const Document& document);

// The bytes of the frames extract_sequences would materialise (12 per vertex and frame, summed
// over the primitives), from the declared counts: for callers that need a multiple of that (an
// encoder) to check their cap before extracting. Throws Error as extract_sequences does.
uint64_t sequence_frame_bytes(const Document& document);

// A standard morph-target animation of one sequence: base = frame 0, one POSITION target per
// further frame (as deltas), min/max on every POSITION accessor, mesh.weights all 0,
// extras.targetNames, one node and scene, and a STEP weights animation at the frame times
// (for sequences of more than one frame; times must then be strictly increasing).
Document make_sequence_document(const MeshSequence& sequence);

// Writes the sequences back into their primitives (new base POSITION and targets, new indices if
// the connectivity changed, weights animation rewritten if frame count or times changed).
// Everything else is left unchanged; write_document drops the orphaned old data.
void replace_sequences(Document& document, const std::vector<SequencePrimitive>& sequences);

}  // namespace strata::gltf
