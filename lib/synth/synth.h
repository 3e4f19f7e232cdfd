// Procedural mesh animations for tests, samples and benchmarks.
//
// Every generator is deterministic and platform independent: positions are computed in double with
// + - * / and a polynomial sine (synth::sine), never std::sin, then rounded to float once. So golden
// values (hashes, committed sample files) do not change with the C library or the CPU.
// Frame k has time k / 30 seconds.
#pragma once

#include <cstdint>

#include "common/mesh_sequence.h"

namespace strata::synth {

// sin / cos by range reduction and a degree-15 odd polynomial; |error| < 1e-9 for any |x| < 1e6.
double sine(double x);
double cosine(double x);

// (a) Closed genus-0 surface: an icosphere subdivided `subdivisions` times (10*4^s+2 vertices,
// 20*4^s triangles; every vertex has valence 6 except 12 of valence 5), consistently oriented
// outwards. Smooth non-rigid bulging, plus a large rigid motion: one and a half turns about a tilted
// axis and a translation of several radii over the sequence.
MeshSequence closed_surface(int subdivisions, int frames);

// Closed torus grid, `major` x `minor` segments: major*minor vertices, 2*major*minor triangles,
// every vertex valence 6, consistently oriented. Twists and travels. Used for large benchmarks.
MeshSequence torus(int major, int minor, int frames);

// (b) Open sheet: a (resolution+1)^2 grid of vertices, 2*resolution^2 triangles, with a boundary,
// waving like cloth in the wind while drifting slowly.
MeshSequence cloth_sheet(int resolution, int frames);

// (c) Several components moving independently: three icospheres of `subdivisions` levels and one
// cube (8 vertices, 12 triangles). With isolated_vertex, one more vertex that no triangle uses is
// appended last (it moves too).
MeshSequence components(int subdivisions, int frames, bool isolated_vertex);

// (d) UV seam: an open cylinder of `segments` around and `rings` rows of vertices, with the seam
// column stored twice (segments+1 columns): vertex (row, segments) is a separate index with exactly
// the position of vertex (row, 0) in every frame. Index of (row, column) = row*(segments+1)+column.
// It bends and twists.
MeshSequence uv_seam_cylinder(int segments, int rings, int frames);

// (e) Large closed mesh for benchmarks: torus(1024, 512, frames), 1,048,576 triangles.
MeshSequence large(int frames);

}  // namespace strata::synth
