// What a corrupt header can make the decoder allocate. In this test program any single allocation
// above 256 MiB fails with std::bad_alloc (the replaced operator new below), so that a buffer sized
// from an unchecked header count fails the test instead of taking the machine's memory.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "codec/codec.h"
#include "common/error.h"
#include "layers/layers.h"
#include "synth/synth.h"

namespace {
constexpr size_t kLargestAllocation = size_t(1) << 28;
}

void* operator new(size_t size) {
  if (size > kLargestAllocation) throw std::bad_alloc();
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

using namespace strata;

// The header's frame count is only bounded by the data (vertices * frames <= 4096 * (bytes + 16),
// spec/bitstream.md section 3), so decode_sequence() must not size its F*V*3 output from it
// before the frames exist: that is 49152 bytes per stream byte, about 1 GB for this 20 KB stream.
// The stream holds 24 frames; the decoder must run out of data soon after and say so.
TEST(DecodeBounds, FrameCountAtThePlausibilityBoundIsNotAllocatedUpFront) {
  const MeshSequence s = synth::closed_surface(3, 24);
  const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, DecomposeOptions{});
  EncodeOptions o;
  o.group_size = 2;
  Stream stream = encode_sequence(s, layers, o);
  uint64_t bytes = 0;
  for (const auto& c : stream.layer_chunks) bytes += c.size();
  stream.header.frame_count = uint32_t(4096 * (bytes + 16) / s.vertex_count);
  ASSERT_GT(uint64_t(stream.header.frame_count) * s.vertex_count * 3 * sizeof(float), kLargestAllocation);
  EXPECT_THROW(decode_sequence(stream, layers, stream.header.layer_count), Error);
  // The streaming decoder's working memory does not depend on the frame count either.
  std::vector<ChunkView> chunks;
  for (const auto& c : stream.layer_chunks) chunks.push_back({c.data(), c.size()});
  SequenceDecoder decoder(stream.header, chunks, layers, stream.header.layer_count);
  std::vector<float> frame(size_t(s.vertex_count) * 3);
  uint32_t frames = 0;
  EXPECT_THROW(
      while (decoder.next(frame.data(), nullptr)) ++frames, Error);
  EXPECT_GE(frames, 20u);
}
