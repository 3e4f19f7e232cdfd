// The stream of a fixed input with fixed options is pinned by a hash (golden.h): any change to
// the bytes the encoder writes, intended or not, shows up here.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>

#include "codec/codec.h"
#include "layers/layers.h"
#include "synth/synth.h"
#include "golden.h"

using namespace strata;

TEST(Golden, FixedInputStreamHash) {
  const MeshSequence s = synth::closed_surface(3, 24);
  const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, DecomposeOptions{});
  EncodeOptions o;
  o.bits = 12;
  o.group_size = 2;
  o.keyframe_interval = 7;
  o.predictor = PredictorMode::adaptive;
  o.rdo_lambda = 0.1;
  const std::vector<uint8_t> bytes = serialize(encode_sequence(s, layers, o));
  ASSERT_GT(bytes.size(), 1000u);
  char actual[32];
  std::snprintf(actual, sizeof(actual), "0x%016" PRIx64 "ull", strata_test::fnv1a64(bytes));
  EXPECT_EQ(strata_test::fnv1a64(bytes), strata_test::kGoldenStreamHash)
      << "the golden stream changed (" << bytes.size() << " bytes, hash " << actual
      << "). If the format change is intended, set kGoldenStreamHash in tests/determinism/golden.h to " << actual;
  // The same encoder with several threads writes the same bytes.
  o.threads = 3;
  EXPECT_EQ(serialize(encode_sequence(s, layers, o)), bytes);
}
