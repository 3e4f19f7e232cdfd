// What a corrupt header can make the decoder allocate. In this test program any single allocation
// above 256 MiB fails with std::bad_alloc (the replaced operator new, allocation_limit.cpp), so
// that a buffer sized from an unchecked header count fails the test instead of taking the
// machine's memory.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>

#include "../determinism/tool_runner.h"
#include "allocation_limit.h"
#include "error_of.h"
#include "codec/codec.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/sequence.h"
#include "layers/layers.h"
#include "strata/strata_c.h"
#include "synth/synth.h"

namespace {
constexpr size_t kLargestAllocation = kAllocationLimit;
}

using namespace strata;

// The header's frame count is only bounded by the data (vertices * frames <= 8192 * (bytes + 16),
// spec/bitstream.md section 3), so decode_sequence() must not size its F*V*3 output from it
// before the frames exist: that is 98304 bytes per stream byte, about 2 GB for this 20 KB stream.
// The stream holds 24 frames; the decoder must run out of data soon after and say so.
TEST(DecodeBounds, FrameCountAtThePlausibilityBoundIsNotAllocatedUpFront) {
  const MeshSequence s = synth::closed_surface(3, 24);
  const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, DecomposeOptions{});
  EncodeOptions o;
  o.group_size = 2;
  Stream stream = encode_sequence(s, layers, o);
  uint64_t bytes = 0;
  for (const auto& c : stream.layer_chunks) bytes += c.size();
  stream.header.frame_count = uint32_t(8192 * (bytes + 16) / s.vertex_count);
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

namespace {

Stream small_stream(MeshSequence* sequence, Layers* layers) {
  *sequence = synth::closed_surface(2, 12);
  *layers = decompose(sequence->indices.data(), sequence->indices.size(), sequence->vertex_count, DecomposeOptions{});
  EncodeOptions o;
  o.group_size = 4;
  return encode_sequence(*sequence, *layers, o);
}

}  // namespace

// A header whose frame count is at the plausibility bound (the data cannot disprove it before
// decoding) but whose output exceeds the memory cap is refused up front: the message names the
// cap, and nothing near the claimed size is ever allocated.
TEST(DecodeBounds, HugeDeclaredOutputIsRefusedByTheMemoryCapWithoutAllocating) {
  MeshSequence s;
  Layers layers;
  Stream stream = small_stream(&s, &layers);
  uint64_t bytes = 0;
  for (const auto& c : stream.layer_chunks) bytes += c.size();
  stream.header.frame_count = uint32_t(8192 * (bytes + 16) / s.vertex_count);
  const uint64_t output = uint64_t(stream.header.frame_count) * s.vertex_count * 12;
  const uint64_t cap = uint64_t(1) << 24;  // 16 MiB
  ASSERT_GT(output, 4 * cap);
  largest_allocation = 0;
  const std::string message = error_of([&] { decode_sequence(stream, layers, stream.header.layer_count, cap); });
  EXPECT_NE(message.find("memory cap"), std::string::npos) << message;
  EXPECT_NE(message.find("16 MiB"), std::string::npos) << message;
  EXPECT_LT(largest_allocation.load(), size_t(1) << 20);
  // The streaming decoder: its per-frame tables (about 25 bytes a frame) against a cap below them.
  std::vector<ChunkView> chunks;
  for (const auto& c : stream.layer_chunks) chunks.push_back({c.data(), c.size()});
  largest_allocation = 0;
  const std::string streaming = error_of([&] { SequenceDecoder d(stream.header, chunks, layers, stream.header.layer_count, 1 << 20); });
  EXPECT_NE(streaming.find("memory cap"), std::string::npos) << streaming;
  EXPECT_LT(largest_allocation.load(), size_t(64) << 10);
  // Within the cap the same decoder gets going (and fails later, on the missing data).
  EXPECT_NO_THROW(SequenceDecoder(stream.header, chunks, layers, stream.header.layer_count, cap));
}

// The group size bounds how many frames the decoder holds; each frame slot is checked against
// the cap before it is allocated, so a cap below two frames' state stops the decode cleanly.
TEST(DecodeBounds, FrameSlotsStayWithinTheCap) {
  MeshSequence s;
  Layers layers;
  const Stream stream = small_stream(&s, &layers);
  std::vector<ChunkView> chunks;
  for (const auto& c : stream.layer_chunks) chunks.push_back({c.data(), c.size()});
  const uint64_t cap = decoder_table_bytes(stream.header) + 2 * decoder_slot_bytes(stream.header);
  SequenceDecoder d(stream.header, chunks, layers, stream.header.layer_count, cap);
  std::vector<float> frame(size_t(s.vertex_count) * 3);
  const std::string message = error_of([&] {
    while (d.next(frame.data(), nullptr)) {
    }
  });
  EXPECT_NE(message.find("memory cap"), std::string::npos) << message;
  EXPECT_LE(d.peak_working_bytes(), cap);
  // The default cap decodes it, well within.
  EXPECT_EQ(decode_sequence(stream, layers, stream.header.layer_count).size(), s.positions.size());
}

// The same for the container and the public loader: a compressed file whose decoding needs more
// than the cap is refused with the cap in the message (library, C API and `strata decode`).
TEST(DecodeBounds, ContainerLoaderAndCliTakeAMemoryCap) {
  const MeshSequence s = synth::cloth_sheet(16, 200);
  container::ContainerOptions o;
  o.codec.bits = 10;
  const container::EncodeResult r = container::encode_document(gltf::make_sequence_document(s), o);
  const std::string work = strata_test::fresh_dir(strata_test::build_path("fuzz-work/limits"));
  const std::string path = work + "/cloth.glb";
  gltf::write_document(r.document, path, container::write_options());
  const gltf::Document doc = gltf::read_document(path);
  const uint64_t output = uint64_t(s.positions.size()) * 4;  // the decoded frames alone

  container::DecodeOptions d;
  d.max_memory = output;  // below frames + targets
  largest_allocation = 0;
  std::string message = error_of([&] { container::decode_document(doc, d); });
  EXPECT_NE(message.find("memory cap"), std::string::npos) << message;
  EXPECT_LT(largest_allocation.load(), size_t(output / 2));
  d.max_memory = 8 * output;
  EXPECT_NO_THROW(container::decode_document(doc, d));

  const std::vector<uint8_t> bytes = strata_test::read_bytes(path);
  char error[256] = "";
  strata_file* f = strata_open_with_limit(bytes.data(), bytes.size(), nullptr, nullptr, 4096, error, sizeof(error));
  EXPECT_EQ(f, nullptr);
  EXPECT_NE(std::string(error).find("memory cap"), std::string::npos) << error;
  f = strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof(error));
  ASSERT_NE(f, nullptr) << error;
  strata_close(f);

  const std::string cli = strata_test::build_path("bin/strata");
  strata_test::RunResult run = strata_test::run(cli + " decode " + path + " -o " + work + "/out.glb --max-memory 1");
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.output.find("memory cap"), std::string::npos) << run.output;
  run = strata_test::run(cli + " decode " + path + " -o " + work + "/out.glb");
  EXPECT_EQ(run.status, 0) << run.output;
}

// A header that claims 2^32 - 1 vertices (one layer) is self-consistent on its own; parsing and
// checking it must not allocate anything per claimed vertex (it once allocated a 4 GB flag table
// for the copy check). The decoder then refuses it against the data.
TEST(DecodeBounds, HugeVertexCountInTheHeaderIsNotAllocated) {
  const MeshSequence s = synth::cloth_sheet(4, 3);
  DecomposeOptions one;
  one.layer_count = 1;
  const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, one);
  std::vector<uint8_t> bytes = serialize(encode_sequence(s, layers, EncodeOptions{}));
  // V at byte 8, the one layer's vertex count at byte 32 (spec/bitstream.md 3).
  for (size_t at : {size_t(8), size_t(32)})
    for (size_t i = 0; i < 4; ++i) bytes[at + i] = 0xff;
  largest_allocation = 0;
  size_t header_size = 0;
  const StreamHeader h = parse_header(bytes.data(), bytes.size(), &header_size, nullptr);
  EXPECT_EQ(h.vertex_count, 0xffffffffu);
  EXPECT_LT(largest_allocation.load(), size_t(1) << 16);
  const Stream stream = parse_stream(bytes.data(), bytes.size());
  EXPECT_THROW(decode_sequence(stream, layers, 1), Error);
  EXPECT_LT(largest_allocation.load(), size_t(1) << 20);
}
