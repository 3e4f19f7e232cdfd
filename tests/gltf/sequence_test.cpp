// Sequence extraction, creation, writing and replacement.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/error.h"
#include "gltf/gltf.h"
#include "test_util.h"

namespace strata::gltf {
namespace {

using test::scratch_dir;
using test::wave_grid;

void expect_same_positions(const MeshSequence& a, const MeshSequence& b) {
  ASSERT_EQ(a.vertex_count, b.vertex_count);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  size_t mismatches = 0;
  for (size_t i = 0; i < a.positions.size(); ++i) mismatches += a.positions[i] != b.positions[i];
  EXPECT_EQ(mismatches, 0u);
}

// Targets store deltas, and base + delta cannot always hit a float exactly (when the delta's
// ulp is coarser than the position's), so the first trip is exact only up to the delta's rounding;
// what the reader returns is then reproduced bit for bit by every further trip.
TEST(Sequence, MakeWriteReadRoundTrip) {
  MeshSequence s = wave_grid(6, 12);
  std::string dir = scratch_dir("roundtrip");
  for (const char* name : {"/grid.glb", "/grid.gltf"}) {
    write_document(make_sequence_document(s), dir + name);
    std::vector<SequencePrimitive> first = extract_sequences(read_document(dir + name));
    ASSERT_EQ(first.size(), 1u);
    const MeshSequence& r = first[0].sequence;
    EXPECT_EQ(r.indices, s.indices);
    EXPECT_EQ(r.times, s.times);
    EXPECT_TRUE(first[0].times_from_animation);
    ASSERT_EQ(r.positions.size(), s.positions.size());
    for (size_t f = 0; f < s.frame_count(); ++f)
      for (size_t i = 0; i < size_t(s.vertex_count) * 3; ++i) {
        float base = s.positions[i], want = s.frame(f)[i], got = r.frame(f)[i];
        float delta = std::fabs(want - base);
        EXPECT_LE(std::fabs(got - want), std::nextafter(delta, INFINITY) - delta) << "frame " << f << " value " << i;
      }
    write_document(make_sequence_document(r), dir + "/second_" + (name + 1));
    std::vector<SequencePrimitive> second = extract_sequences(read_document(dir + "/second_" + (name + 1)));
    ASSERT_EQ(second.size(), 1u);
    expect_same_positions(second[0].sequence, r);
  }
}

TEST(Sequence, WriterOutputPassesValidator) {
  MeshSequence s = wave_grid(5, 8);
  std::string dir = scratch_dir("validator");
  for (const char* name : {"/grid.glb", "/grid.gltf", "/with space.gltf"}) {
    write_document(make_sequence_document(s), dir + name);
    std::string out;
    int rc = test::run_validator(dir + name, &out);
    if (rc == -1) GTEST_SKIP() << "gltf-validator not installed";
    EXPECT_EQ(rc, 0) << out;
  }
}

TEST(Sequence, EmbeddedGltfAndNoTemporariesLeft) {
  MeshSequence s = wave_grid(3, 4);
  std::string dir = scratch_dir("embedded");
  WriteOptions options;
  options.embed_buffers = true;
  write_document(make_sequence_document(s), dir + "/e.gltf", options);
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename().string(), "e.gltf");
  }
  EXPECT_EQ(files, 1u);  // no .bin, no leftover temporary
  Document doc = read_document(dir + "/e.gltf");
  EXPECT_EQ(extract_sequences(doc)[0].sequence.frame_count(), 4u);
  EXPECT_THROW(write_document(doc, dir + "/e.obj"), Error);
  EXPECT_THROW(write_document(doc, dir + "/no-such-dir/e.glb"), Error);
}

// Repacking keeps only referenced bufferViews: an orphaned view's bytes are dropped.
TEST(Sequence, RepackDropsUnreferencedViews) {
  Document doc = make_sequence_document(wave_grid(3, 3));
  std::vector<uint8_t> junk(1000, 7);
  add_buffer_view(doc, junk.data(), junk.size(), 0);
  size_t views = doc.json["bufferViews"].size();
  Document packed = repack(doc);
  EXPECT_EQ(packed.json["bufferViews"].size(), views - 1);
  EXPECT_EQ(packed.buffers.size(), 1u);
  EXPECT_LT(packed.buffers[0].size(), doc.buffers[0].size() - 999);
  EXPECT_EQ(extract_sequences(packed)[0].sequence.positions, extract_sequences(doc)[0].sequence.positions);
  // A bufferView referenced only from a registered extension path survives.
  int view = add_buffer_view(doc, junk.data(), junk.size(), 0);
  doc.json["extensions"]["VENDOR_blob"]["bufferView"] = view;
  WriteOptions options;
  options.buffer_view_paths = {"/extensions/VENDOR_blob/bufferView"};
  Document kept = repack(doc, options);
  EXPECT_EQ(kept.json["bufferViews"].size(), views);
  EXPECT_EQ(kept.json["bufferViews"][kept.json["extensions"]["VENDOR_blob"]["bufferView"].get<size_t>()]["byteLength"],
            1000);
}

TEST(Sequence, ChickenCounts) {
  if (!test::have_data("chicken.glb")) GTEST_SKIP() << "no chicken.glb";
  Document doc = read_document(test::data_path("chicken.glb"));
  std::vector<SequencePrimitive> seqs = extract_sequences(doc);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].sequence.vertex_count, 3030u);
  EXPECT_EQ(seqs[0].sequence.triangle_count(), 5664u);
  EXPECT_EQ(seqs[0].sequence.frame_count(), 400u);
  EXPECT_TRUE(seqs[0].times_from_animation);
}

}  // namespace
}  // namespace strata::gltf
