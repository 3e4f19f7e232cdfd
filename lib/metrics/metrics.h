// Error and rate measures for decoded animations (see ../shared/docs/algorithm-notes.md).
//
// All sums are accumulated in double. The reference is always the ORIGINAL animation: the KG
// denominator uses its per-frame centroid.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/mesh_sequence.h"

namespace strata {

struct ErrorMetrics {
  // Karni-Gotsman error in percent: 100 * ||A - A'||_F / ||A - E(A)||_F, where E(A) puts every
  // vertex of frame f at the per-axis centroid of the original frame f (all V vertices).
  // When the original has no spread (||A - E(A)|| = 0): 0 if A' == A, else +infinity.
  double kg = 0;
  // Largest |a - a'| over all frames, vertices and axes.
  double max_abs = 0;
  // Root mean square of the per-vertex Euclidean distance |p - p'| over all V * F vertex positions.
  double rmse = 0;
  // The sums behind them, so that metrics of several primitives can be combined (combine()):
  // sum of squared coordinate errors, sum of squared distances from the original frame centroid,
  // and the number of vertex positions compared (V * F).
  double error_sq = 0;
  double spread_sq = 0;
  double vertex_frames = 0;
};

// Metrics of several parts together, as if their errors and spreads were one animation
// (each part keeps its own frame centroids).
ErrorMetrics combine(const ErrorMetrics& a, const ErrorMetrics& b);

// Compares `frames` frames of `vertex_count` xyz positions (frame-major, as in MeshSequence).
ErrorMetrics compare_positions(const float* original, const float* decoded, size_t vertex_count, size_t frames);

// Same, on sequences; throws Error if their vertex or frame counts differ.
ErrorMetrics compare_sequences(const MeshSequence& original, const MeshSequence& decoded);

// Bits per vertex per frame: bits / (V * F). Throws Error if V or F is 0.
double bpvf(uint64_t bits, uint64_t vertex_count, uint64_t frame_count);

}  // namespace strata
