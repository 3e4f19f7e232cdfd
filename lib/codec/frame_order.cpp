#include "codec/frame_order.h"

namespace strata {

namespace {

// Frames strictly between anchors a and b, by recursive bisection (explicit stack: no recursion
// depth limit on long groups).
void bisect(uint32_t a, uint32_t b, uint32_t segment, std::vector<CodedFrame>& out) {
  struct Span { uint32_t a, b, level; };
  std::vector<Span> stack{{a, b, 1}};
  while (!stack.empty()) {
    Span s = stack.back();
    stack.pop_back();
    if (s.b - s.a < 2) continue;
    uint32_t m = s.a + (s.b - s.a) / 2;
    out.push_back({m, int32_t(s.a), int32_t(s.b), segment, s.level});
    // Left half first: push it last.
    stack.push_back({m, s.b, s.level + 1});
    stack.push_back({s.a, m, s.level + 1});
  }
}

}  // namespace

uint32_t segment_count(uint32_t frame_count, uint32_t keyframe_interval) {
  if (frame_count == 0) return 0;
  if (keyframe_interval == 0 || keyframe_interval >= frame_count) return 1;
  return (frame_count + keyframe_interval - 1) / keyframe_interval;
}

std::vector<CodedFrame> coding_order(uint32_t frame_count, uint32_t group_size, uint32_t keyframe_interval) {
  std::vector<CodedFrame> order;
  order.reserve(frame_count);
  if (group_size == 0) group_size = 1;
  const uint32_t segments = segment_count(frame_count, keyframe_interval);
  for (uint32_t seg = 0; seg < segments; ++seg) {
    const uint32_t s = segments == 1 ? 0 : seg * keyframe_interval;
    const uint32_t e = segments == 1 ? frame_count : (s + keyframe_interval < frame_count ? s + keyframe_interval : frame_count);
    order.push_back({s, -1, -1, seg});
    uint32_t prev = s;
    while (prev + 1 < e) {
      uint32_t next = (e - 1 - prev > group_size) ? prev + group_size : e - 1;
      order.push_back({next, int32_t(prev), -1, seg});
      bisect(prev, next, seg, order);
      prev = next;
    }
  }
  return order;
}

}  // namespace strata
