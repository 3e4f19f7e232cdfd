// Re-triangulation of the hole a removed patch centre leaves (paper 3.1, Fig. 4).
//
// The hole is the ring r_0 .. r_{d-1} of the centre, counter-clockwise. For an interior centre
// (closed ring) the candidates are the fan triangulations with apex r_k (a half-edge collapse of the
// centre onto r_k), only the distinct ones: 1, 2, 5, 6 fans for d = 3, 4, 5, 6, plus for d = 6 the
// two "inner triangle" patterns (r_0 r_2 r_4 or r_1 r_3 r_5): 1, 2, 5, 8 candidates. For a boundary
// centre (open ring: r_0 .. r_{d-1} is a path, the centre sits on the boundary between r_{d-1} and
// r_0) the hole is closed by the new boundary edge r_{d-1} r_0 and only the fans apply.
//
// The chosen candidate minimises the sum over the ring of |new valence - 6|; ties keep the first
// candidate in the order above (fans by k, then r_0 r_2 r_4, then r_1 r_3 r_5). A candidate is unsafe
// when one of its new edges already exists (it would make a non-manifold edge or a duplicate
// triangle), or, for an interior valence-3 centre, when the triangle r_0 r_1 r_2 already exists.
#pragma once

#include <cstdint>

namespace strata {

constexpr int kMinPatchDegree = 3;
constexpr int kMaxPatchDegree = 6;
constexpr int kMaxRetriangulations = 8;

struct PatchHole {
  int degree = 0;         // d, 3..6
  bool closed = true;     // interior centre (d triangles around it) or boundary (d - 1)
  int valence[kMaxPatchDegree] = {};  // current valence of r_i, still counting the centre
  // Bit j of adjacent[i]: r_i and r_j are joined by an edge other than a side of the hole.
  // (Sides r_i r_{i+1} may be set too; they are ignored.)
  uint8_t adjacent[kMaxPatchDegree] = {};
  // Interior d = 3 only: a triangle on r_0, r_1, r_2 (either orientation) exists outside the patch.
  bool ring_triangle_exists = false;
};

struct Retriangulation {
  int triangle_count = 0;                 // d - 2
  uint8_t triangles[kMaxPatchDegree - 2][3] = {};  // ring positions, same orientation as the ring
  int new_edge_count = 0;
  uint8_t new_edges[kMaxPatchDegree - 2][2] = {};  // edges not on the hole's existing sides
  int valence_change[kMaxPatchDegree] = {};        // new valence - old valence of r_i
};

// Number of candidates for a hole (0 when degree is outside 3..6).
int retriangulation_count(int degree, bool closed);
// Candidate c (0 <= c < retriangulation_count) of a hole.
const Retriangulation& retriangulation(int degree, bool closed, int candidate);
// Sum over the ring of |new valence - 6| for candidate c, or -1 when it is unsafe.
int retriangulation_cost(const PatchHole& hole, int candidate);
// The safe candidate of smallest cost, the first on ties; -1 when none is safe.
int choose_retriangulation(const PatchHole& hole);

}  // namespace strata
