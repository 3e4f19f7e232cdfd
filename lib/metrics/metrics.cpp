#include "metrics/metrics.h"

#include <cmath>
#include <limits>
#include <string>

#include "common/error.h"

namespace strata {
namespace {

ErrorMetrics finish(double error_sq, double spread_sq, double vertex_frames, double max_abs) {
  ErrorMetrics m;
  if (spread_sq > 0)
    m.kg = 100.0 * std::sqrt(error_sq) / std::sqrt(spread_sq);
  else
    m.kg = error_sq > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  m.max_abs = max_abs;
  m.rmse = vertex_frames > 0 ? std::sqrt(error_sq / vertex_frames) : 0.0;
  m.error_sq = error_sq;
  m.spread_sq = spread_sq;
  m.vertex_frames = vertex_frames;
  return m;
}

}  // namespace

ErrorMetrics compare_positions(const float* original, const float* decoded, size_t vertex_count, size_t frames) {
  ErrorMetrics m;
  if (vertex_count == 0 || frames == 0) return m;
  double error_sq = 0, spread_sq = 0, max_abs = 0;
  for (size_t f = 0; f < frames; ++f) {
    const float* a = original + f * vertex_count * 3;
    const float* b = decoded + f * vertex_count * 3;
    double centroid[3] = {0, 0, 0};
    for (size_t v = 0; v < vertex_count; ++v)
      for (int k = 0; k < 3; ++k) centroid[k] += a[v * 3 + k];
    for (int k = 0; k < 3; ++k) centroid[k] /= double(vertex_count);
    for (size_t v = 0; v < vertex_count; ++v)
      for (int k = 0; k < 3; ++k) {
        const double d = double(a[v * 3 + k]) - double(b[v * 3 + k]);
        const double s = double(a[v * 3 + k]) - centroid[k];
        error_sq += d * d;
        spread_sq += s * s;
        const double abs_d = d < 0 ? -d : d;
        if (abs_d > max_abs) max_abs = abs_d;
      }
  }
  return finish(error_sq, spread_sq, double(vertex_count) * double(frames), max_abs);
}

ErrorMetrics combine(const ErrorMetrics& a, const ErrorMetrics& b) {
  return finish(a.error_sq + b.error_sq, a.spread_sq + b.spread_sq, a.vertex_frames + b.vertex_frames,
                a.max_abs > b.max_abs ? a.max_abs : b.max_abs);
}

ErrorMetrics compare_sequences(const MeshSequence& original, const MeshSequence& decoded) {
  require(original.vertex_count == decoded.vertex_count,
          "compare: vertex counts differ (" + std::to_string(original.vertex_count) + " vs " +
              std::to_string(decoded.vertex_count) + ")");
  require(original.frame_count() == decoded.frame_count(),
          "compare: frame counts differ (" + std::to_string(original.frame_count()) + " vs " +
              std::to_string(decoded.frame_count()) + ")");
  require(original.positions.size() == decoded.positions.size(), "compare: position array sizes differ");
  return compare_positions(original.positions.data(), decoded.positions.data(), original.vertex_count,
                           original.frame_count());
}

double bpvf(uint64_t bits, uint64_t vertex_count, uint64_t frame_count) {
  require(vertex_count > 0 && frame_count > 0, "bpvf: vertex count and frame count must be positive");
  return double(bits) / (double(vertex_count) * double(frame_count));
}

}  // namespace strata
