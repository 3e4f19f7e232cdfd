#include "common/mesh_sequence.h"

#include <cmath>

#include "common/error.h"

namespace strata {

void validate(const MeshSequence& s, const std::string& what) {
  const std::string prefix = what.empty() ? std::string() : what + ": ";
  require(s.vertex_count > 0, prefix + "no vertices");
  require(s.positions.size() % (size_t(s.vertex_count) * 3) == 0,
          prefix + "position count is not a whole number of frames");
  const size_t frames = s.frame_count();
  require(frames > 0, prefix + "zero frames");
  require(s.times.size() == frames, prefix + "frame times do not match the frame count");
  require(s.indices.size() % 3 == 0, prefix + "index count is not a multiple of 3");
  for (size_t i = 0; i < s.indices.size(); ++i)
    if (s.indices[i] >= s.vertex_count)
      throw Error(prefix + "index " + std::to_string(s.indices[i]) + " at position " + std::to_string(i) +
                  " is out of range (vertex count " + std::to_string(s.vertex_count) + ")");
  for (size_t i = 0; i < s.positions.size(); ++i)
    if (!std::isfinite(s.positions[i]))
      throw Error(prefix + "non-finite position (NaN or Inf) in frame " +
                  std::to_string(i / (size_t(s.vertex_count) * 3)) + ", vertex " +
                  std::to_string((i / 3) % s.vertex_count));
  for (size_t f = 0; f < frames; ++f) {
    // (A frame rate so low that a frame's time passes the largest float would write null to glTF.)
    require(std::isfinite(s.times[f]), prefix + "the time of frame " + std::to_string(f) + " is not finite");
    require(f == 0 || s.times[f] >= s.times[f - 1], prefix + "frame times decrease at frame " + std::to_string(f));
  }
}

}  // namespace strata
