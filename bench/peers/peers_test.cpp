// The peer coders of the benchmark (bench/peers) on a small generated animation: each one, matched
// to a max error, writes bytes, stays within the bound on its own decode, and does not sit far
// below it (a grid much finer than the bound would make its bytes meaningless).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "metrics/metrics.h"
#include "peers.h"
#include "synth/synth.h"

namespace strata::peers {
namespace {

double bbox_diagonal(const MeshSequence& s) {
  float lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = s.positions[size_t(k)];
  for (size_t i = 0; i < s.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], s.positions[i]);
    hi[i % 3] = std::max(hi[i % 3], s.positions[i]);
  }
  double d = 0;
  for (int k = 0; k < 3; ++k) d += double(hi[k] - lo[k]) * double(hi[k] - lo[k]);
  return std::sqrt(d);
}

class PeersTest : public ::testing::TestWithParam<Coder> {};

TEST_P(PeersTest, MatchedEncodeDecodesWithinTheBound) {
  // 495 vertices (6 Draco keyframe attributes, the last one partial), among them one vertex no
  // triangle uses, which the mesh coders drop.
  const MeshSequence s = synth::components(2, 12, true);
  for (double fraction : {1e-3, 1e-4}) {
    const double bound = fraction * bbox_diagonal(s);
    SCOPED_TRACE(std::string(coder_name(GetParam())) + " at max error " + std::to_string(bound));
    const Matched m = encode_matched(GetParam(), s, bound);
    EXPECT_TRUE(m.matched) << m.coded.setting;
    EXPECT_GT(m.coded.bytes.size(), 0u);
    EXPECT_EQ(m.coded.part_ends.back(), m.coded.bytes.size());
    // Decode again, independently of the search: positions within the bound, as reported.
    const std::vector<float> decoded = in_original_order(m.coded, decode(m.coded), s);
    ASSERT_EQ(decoded.size(), s.positions.size());
    const ErrorMetrics e = compare_positions(s.positions.data(), decoded.data(), s.vertex_count, s.frame_count());
    EXPECT_LE(e.max_abs, bound);
    EXPECT_DOUBLE_EQ(e.max_abs, m.max_abs);
    EXPECT_DOUBLE_EQ(e.kg, m.kg);
    EXPECT_GT(e.max_abs, bound / 8) << "the grid is far finer than the bound: " << m.coded.setting;
    EXPECT_GT(e.kg, 0);
    // The same encode again gives the same bytes (the benchmark times it at the matched goal).
    EXPECT_EQ(encode(GetParam(), s, m.goal).bytes, m.coded.bytes);
  }
}

TEST_P(PeersTest, AFinerBoundCostsBytes) {
  const MeshSequence s = synth::cloth_sheet(12, 10);
  const double diagonal = bbox_diagonal(s);
  const Matched coarse = encode_matched(GetParam(), s, 1e-2 * diagonal);
  const Matched fine = encode_matched(GetParam(), s, 1e-4 * diagonal);
  EXPECT_LT(coarse.coded.bytes.size(), fine.coded.bytes.size());
  EXPECT_LT(fine.max_abs, coarse.max_abs);
}

INSTANTIATE_TEST_SUITE_P(Coders, PeersTest, ::testing::ValuesIn(all_coders()),
                         [](const ::testing::TestParamInfo<Coder>& p) { return std::string(coder_name(p.param)); });

}  // namespace
}  // namespace strata::peers
