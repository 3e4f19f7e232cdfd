// Frame orders: the sequence in which frames are coded and which frames each one is predicted from.
//
// One generic scheme covers the paper's orders. Frames are split into segments of
// `keyframe_interval` frames (the whole sequence when 0); segments share nothing, so each can be
// decoded (and encoded) on its own. Inside a segment [s, e): the first frame is intra; anchors at
// s + k*G and the last frame e-1 are each predicted from the previous anchor (P); the frames between
// two anchors a < b are coded by recursive bisection, m = (a+b)/2 predicted bi-directionally from
// (a, b), then (a, m) and (m, b) (B). G = 1 is LOPC (I P P P ...), G = 2 is the paper's LBPC
// (0, 2, 1, 4, 3, ...), G = 2^k is hierarchical B-frames with k temporal levels.
#pragma once

#include <cstdint>
#include <vector>

namespace strata {

struct CodedFrame {
  uint32_t frame = 0;
  int32_t past = -1;    // reference frame before `frame`, or -1 (intra)
  int32_t future = -1;  // reference frame after `frame`, or -1 (not bi-directional)
  uint32_t segment = 0; // index of the segment the frame belongs to
  uint32_t level = 0;   // temporal level: 0 intra and P anchors, k for B frames at bisection depth k
};

// The coding order of frame_count frames. group_size G >= 1 (a power of two is usual but not
// required); keyframe_interval 0 means one segment.
std::vector<CodedFrame> coding_order(uint32_t frame_count, uint32_t group_size, uint32_t keyframe_interval);

// Number of segments coding_order() makes.
uint32_t segment_count(uint32_t frame_count, uint32_t keyframe_interval);

}  // namespace strata
