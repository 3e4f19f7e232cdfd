// What the predictors remember about a coded frame while later frames still reference it.
//
// A frame is a reference for several later frames, and every prediction of a vertex reads its
// ring in the current frame and in the reference frame(s). Two things about a ring are a pure
// function of the ring's grid positions in one frame, so they are computed once per
// (frame, vertex), when the frame is coded, and kept:
// - the ring sum S(N) (every predictor needs it: linear, intra, and the patch predictor's mean);
// - the local frame of the ring (the patch predictor only; computed per layer on first request,
//   since in adaptive mode a layer that codes linear never needs them).
// A memo can never change a prediction, only avoid recomputing it.
//
// Everything is indexed by the vertex's coding position k (its index in the concatenation of the
// layers' vertex lists), so that the loops over a layer read and write the memo contiguously.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

// A ring's local frame: its mean and orthonormal axes.
struct LocalFrame {
  double m[3];  // S(N) * (1 / n)
  double x[3], y[3], z[3];
};

class FrameMemo {
 public:
  // Prepares the memo for a frame about to be coded: forgets the previous frame's values.
  void reset(uint32_t vertex_count, uint32_t layer_count) {
    vertex_count_ = vertex_count;
    sums_.resize(size_t(vertex_count) * 3);
    magnitude_.resize(vertex_count);
    has_local_.assign(layer_count, 0);
  }

  // S(N)[axis] of the vertex at coding position k: 3 consecutive values per vertex.
  int64_t* ring_sum(size_t k) { return sums_.data() + 3 * k; }
  const int64_t* ring_sum(size_t k) const { return sums_.data() + 3 * k; }

  // |r_x| + |r_y| + |r_z| of each vertex's coded residuals in this frame (by vertex index,
  // saturating): the entropy contexts of later vertices of the frame and of the frames that
  // reference it.
  uint32_t* magnitude() { return magnitude_.data(); }
  const uint32_t* magnitude() const { return magnitude_.data(); }

  // Local frames: that of the vertex at coding position k is local()[k]; valid()[k] is 0 where the
  // ring is degenerate (or has fewer than 3 vertices). Defined only for the layers marked by
  // set_has_local_frames() (which allocates them on first use).
  bool has_local_frames(uint32_t layer) const { return has_local_[layer] != 0; }
  void set_has_local_frames(uint32_t layer) {
    if (local_.size() != vertex_count_) {
      local_.resize(vertex_count_);
      valid_.resize(vertex_count_);
    }
    has_local_[layer] = 1;
  }
  LocalFrame* local() { return local_.data(); }
  const LocalFrame* local() const { return local_.data(); }
  uint8_t* valid() { return valid_.data(); }
  const uint8_t* valid() const { return valid_.data(); }

  size_t bytes() const {
    return sums_.capacity() * sizeof(int64_t) + magnitude_.capacity() * sizeof(uint32_t) + local_.capacity() * sizeof(LocalFrame) + valid_.capacity() + has_local_.capacity();
  }

 private:
  uint32_t vertex_count_ = 0;
  std::vector<int64_t> sums_;
  std::vector<uint32_t> magnitude_;
  std::vector<LocalFrame> local_;
  std::vector<uint8_t> valid_;
  std::vector<uint8_t> has_local_;
};

}  // namespace strata
