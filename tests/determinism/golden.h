// The golden stream: one fixed synthetic input coded with fixed options, pinned by the FNV-1a 64
// hash of its bytes. It is stream_tool's configuration "lbpc-auto-k7-rdo-L0" of
// "synth:closed_surface" (synth::closed_surface(3, 24), automatic layers, 12 bits, LBPC, adaptive
// predictor, key frame every 7 frames, RDO lambda 0.1), so the cross-build test checks every
// build against the same value.
//
// After an INTENTIONAL format change: run `build/tests/determinism/test_determinism
// --gtest_filter=Golden.*` (or any build's `stream_tool encode synth:closed_surface DIR
// lbpc-auto-k7-rdo-L0`, which prints the hash), paste the new value below, and say in the commit
// message why the stream changed. This is the only place the value lives.
#pragma once

#include <cstdint>
#include <vector>

namespace strata_test {

constexpr uint64_t kGoldenStreamHash = 0xa82ccb95380e98d5ull;

inline uint64_t fnv1a64(const std::vector<uint8_t>& bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint8_t b : bytes) h = (h ^ b) * 0x100000001b3ull;
  return h;
}

}  // namespace strata_test
