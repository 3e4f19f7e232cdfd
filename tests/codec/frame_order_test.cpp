#include "codec/frame_order.h"

#include <gtest/gtest.h>

#include <vector>

#include "codec/stream.h"
#include "common/error.h"

using namespace strata;

namespace {

std::vector<uint32_t> frames_of(const std::vector<CodedFrame>& order) {
  std::vector<uint32_t> out;
  for (const auto& c : order) out.push_back(c.frame);
  return out;
}

// Every frame coded once, references coded before use and in the same segment, intra exactly at
// segment starts.
void check_valid(uint32_t frames, uint32_t group, uint32_t key) {
  auto order = coding_order(frames, group, key);
  ASSERT_EQ(order.size(), frames);
  std::vector<int> position(frames, -1);
  for (size_t i = 0; i < order.size(); ++i) {
    ASSERT_LT(order[i].frame, frames);
    ASSERT_EQ(position[order[i].frame], -1) << "frame coded twice";
    position[order[i].frame] = int(i);
  }
  for (const auto& c : order) {
    if (c.past >= 0) {
      EXPECT_GE(position[c.past], 0);
      EXPECT_LT(position[c.past], position[c.frame]);
      EXPECT_LT(uint32_t(c.past), c.frame);
      EXPECT_EQ(order[position[c.past]].segment, c.segment);
    }
    if (c.future >= 0) {
      ASSERT_GE(c.past, 0);
      EXPECT_LT(position[c.future], position[c.frame]);
      EXPECT_GT(uint32_t(c.future), c.frame);
      EXPECT_EQ(order[position[c.future]].segment, c.segment);
    }
  }
  EXPECT_EQ(segment_count(frames, key), key == 0 || key >= frames ? 1u : (frames + key - 1) / key);
}

}  // namespace

TEST(FrameOrder, LopcIsSequential) {
  auto order = coding_order(5, 1, 0);
  EXPECT_EQ(frames_of(order), (std::vector<uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(order[0].past, -1);
  for (int i = 1; i < 5; ++i) {
    EXPECT_EQ(order[i].past, i - 1);
    EXPECT_EQ(order[i].future, -1);
  }
}

TEST(FrameOrder, LbpcMatchesPaperSection4) {
  // Odd frame f (1-based) from f-2, then f-1 from f-2 and f. 0-based: 0, 2, 1, 4, 3, 6, 5.
  auto order = coding_order(7, 2, 0);
  EXPECT_EQ(frames_of(order), (std::vector<uint32_t>{0, 2, 1, 4, 3, 6, 5}));
  EXPECT_EQ(order[1].past, 0);
  EXPECT_EQ(order[2].past, 0);
  EXPECT_EQ(order[2].future, 2);
  // With an even count the last frame has no future: it is a P frame from the one before.
  auto even = coding_order(6, 2, 0);
  EXPECT_EQ(frames_of(even), (std::vector<uint32_t>{0, 2, 1, 4, 3, 5}));
  EXPECT_EQ(even.back().past, 4);
  EXPECT_EQ(even.back().future, -1);
}

TEST(FrameOrder, HierarchicalBisects) {
  auto order = coding_order(9, 8, 0);
  EXPECT_EQ(frames_of(order), (std::vector<uint32_t>{0, 8, 4, 2, 1, 3, 6, 5, 7}));
  EXPECT_EQ(order[2].past, 0);
  EXPECT_EQ(order[2].future, 8);
  // Temporal levels: anchors 0, then the bisection depth (frames 0 8 4 2 1 3 6 5 7).
  std::vector<uint32_t> levels;
  for (const auto& c : order) levels.push_back(c.level);
  EXPECT_EQ(levels, (std::vector<uint32_t>{0, 0, 1, 2, 3, 3, 2, 3, 3}));
}

TEST(FrameOrder, KeyFramesStartIndependentSegments) {
  auto order = coding_order(10, 2, 4);
  EXPECT_EQ(frames_of(order), (std::vector<uint32_t>{0, 2, 1, 3, 4, 6, 5, 7, 8, 9}));
  EXPECT_EQ(order[4].past, -1);  // frame 4 is intra
  EXPECT_EQ(order[8].past, -1);  // frame 8 is intra
}

TEST(FrameOrder, AllCombinationsAreValid) {
  for (uint32_t frames : {1u, 2u, 3u, 16u, 17u, 33u, 100u})
    for (uint32_t group : {1u, 2u, 3u, 4u, 8u, 16u, 32u})
      for (uint32_t key : {0u, 1u, 5u, 16u, 1000u}) check_valid(frames, group, key);
}

// The header's key-frame interval K is refused exactly when the 32-bit segment arithmetic of
// segment_count() / coding_order() would wrap (K < F and F + K - 1 >= 2^32); every accepted
// (F, K) gets the spec's ceil(F / K) segments (one for K = 0 and K >= F).
TEST(FrameOrder, HeaderRefusesKeyFrameIntervalsWhoseSegmentBoundsWrap) {
  StreamHeader h;
  h.vertex_count = 3;
  h.layer_vertex_counts = {3};
  h.step = 1;
  h.level_steps = {1};
  h.error_bound = 0.5;
  struct Case {
    uint32_t frames, key;
    bool valid;
  };
  const uint32_t max = 0xFFFFFFFFu;
  for (const Case& c : {Case{10, 0, true}, Case{10, 1, true}, Case{10, 4, true}, Case{10, max, true},
                        Case{max, 1, true}, Case{max, max, true}, Case{max, max - 1, false}, Case{max, 0x80000001u, false},
                        Case{0x80000001u, 0x7FFFFFFFu, true}, Case{0x80000002u, 0x7FFFFFFFu, false},
                        Case{0x80000000u, 0x80000001u, true}}) {
    h.frame_count = c.frames;
    h.keyframe_interval = c.key;
    if (!c.valid) {
      EXPECT_THROW(check_header(h), Error) << c.frames << " " << c.key;
      continue;
    }
    EXPECT_NO_THROW(check_header(h)) << c.frames << " " << c.key;
    const uint64_t expected = (c.key == 0 || c.key >= c.frames) ? 1 : (uint64_t(c.frames) + c.key - 1) / c.key;
    EXPECT_EQ(segment_count(c.frames, c.key), expected) << c.frames << " " << c.key;
  }
}
