// Local frames of the non-linear predictor, memoised per (frame, vertex).
//
// The patch predictor needs the orthonormal frame of a vertex's ring in the current frame and in
// each reference frame. A frame is a reference for several later frames, and in a B frame each
// ring is seen from the current frame twice, so computing each (frame, vertex) local frame once
// and keeping it saves most of the predictor's work. The values are a pure function of the ring's
// grid positions: a memo can never change a prediction, only avoid recomputing it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

struct LocalFrame {
  double m[3];           // the ring's mean, S * (1 / n)
  double x[3], y[3], z[3];
};

class LocalFrameCache {
 public:
  void reset(uint32_t vertex_count) {
    state_.assign(vertex_count, kUnknown);
    frames_.resize(vertex_count);
  }
  size_t bytes() const { return state_.capacity() + frames_.capacity() * sizeof(LocalFrame); }

  // Returns the memoised frame of v, or null when degenerate; `compute(LocalFrame&) -> bool`
  // runs the first time only.
  template <class Compute>
  const LocalFrame* get(uint32_t v, Compute compute) {
    uint8_t& s = state_[v];
    if (s == kUnknown) s = compute(frames_[v]) ? kValid : kDegenerate;
    return s == kValid ? &frames_[v] : nullptr;
  }

 private:
  static constexpr uint8_t kUnknown = 0, kValid = 1, kDegenerate = 2;
  std::vector<uint8_t> state_;
  std::vector<LocalFrame> frames_;
};

}  // namespace strata
