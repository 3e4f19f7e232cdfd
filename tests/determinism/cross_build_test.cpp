// Bit-exact determinism across compilers and optimisation levels. tests/determinism/subbuilds.cmake
// builds tools/stream_tool from the codec's sources with g++ -O0, g++ -O3 -march=native and (when
// installed) clang++ -O2 -march=native, all with -ffp-contract=off. Every build encodes the same
// inputs in many configurations (stream_tool checks its own round trip within d/2); the streams
// must be byte-identical, and every build must decode every build's streams to identical floats.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "golden.h"
#include "tool_runner.h"

using namespace strata_test;

namespace {

struct Build {
  std::string name;
  std::string tool;
};

std::vector<Build> builds() {
  std::vector<Build> out;
  for (const char* name : {"O0", "O3", "clang"}) {
    const std::string tool = build_path(std::string("determinism-") + name + "/stream_tool");
    if (exists(tool)) out.push_back({name, tool});
  }
  return out;
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += " " + w;
  return out;
}

// Offset of the first difference, for the failure message.
size_t first_difference(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  return i;
}

// Encodes `input` in every configuration with every build, then decodes every stream with every
// build, and compares everything with the first build's results. Without `all_pairs` a build
// decodes only its own and the O0 build's streams (enough while the streams are identical; for
// the large real sequences, where -O0 decoding is slow).
void cross_check(const std::string& input, const std::vector<std::string>& configs, const std::string& work,
                 bool all_pairs = true) {
  const std::vector<Build> all = builds();
  ASSERT_GE(all.size(), 2u) << "the -O0 and -O3 builds of stream_tool are missing (built with the main build)";
  ASSERT_EQ(all[0].name, "O0");
  ASSERT_EQ(all[1].name, "O3");
  const std::string names = join(configs);
  for (const Build& b : all) {
    const std::string dir = work + "/streams-" + b.name;
    fresh_dir(dir);
    const RunResult r = run(b.tool + " encode " + input + " " + dir + names);
    ASSERT_EQ(r.status, 0) << b.name << " encode failed:\n" << r.output;
    if (&b == &all[0]) std::printf("%s", r.output.c_str());
  }
  for (const std::string& c : configs) {
    const std::vector<uint8_t> reference = read_bytes(work + "/streams-O0/" + c + ".stream");
    ASSERT_FALSE(reference.empty()) << c;
    for (size_t k = 1; k < all.size(); ++k) {
      const std::vector<uint8_t> other = read_bytes(work + "/streams-" + all[k].name + "/" + c + ".stream");
      EXPECT_TRUE(other == reference) << input << " " << c << ": the " << all[k].name << " stream differs from the O0 stream ("
                                      << other.size() << " vs " << reference.size() << " bytes, first difference at byte "
                                      << first_difference(other, reference) << ")";
    }
  }
  auto decodes = [&](const Build& decoder, const Build& producer) {
    return all_pairs || &producer == &all[0] || &producer == &decoder;
  };
  for (const Build& decoder : all)
    for (const Build& producer : all) {
      if (!decodes(decoder, producer)) continue;
      const std::string dir = work + "/decoded-" + decoder.name + "-from-" + producer.name;
      fresh_dir(dir);
      const RunResult r = run(decoder.tool + " decode " + input + " " + work + "/streams-" + producer.name + " " + dir + names);
      ASSERT_EQ(r.status, 0) << decoder.name << " decoding " << producer.name << "'s streams failed:\n" << r.output;
    }
  for (const std::string& c : configs) {
    const std::vector<uint8_t> reference = read_bytes(work + "/decoded-O0-from-O0/" + c + ".f32");
    ASSERT_FALSE(reference.empty()) << c;
    for (const Build& decoder : all)
      for (const Build& producer : all) {
        if (!decodes(decoder, producer)) continue;
        const std::vector<uint8_t> other = read_bytes(work + "/decoded-" + decoder.name + "-from-" + producer.name + "/" + c + ".f32");
        EXPECT_TRUE(other == reference) << input << " " << c << ": " << decoder.name << " decoding " << producer.name
                                        << "'s stream differs from O0 decoding O0's (first difference at byte "
                                        << first_difference(other, reference) << ")";
      }
  }
}

// The configurations stream_tool's "matrix" stands for (also the file names it writes).
std::vector<std::string> matrix_names() {
  const RunResult r = run(build_path("determinism-O0/stream_tool") + " configs");
  std::vector<std::string> out;
  size_t begin = 0;
  for (size_t end; (end = r.output.find('\n', begin)) != std::string::npos; begin = end + 1)
    out.push_back(r.output.substr(begin, end - begin));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_GE(out.size(), 20u) << r.output;
  return out;
}

}  // namespace

TEST(CrossBuild, ClosedSurfaceMatrix) {
  const std::string work = fresh_dir(build_path("determinism-work/closed_surface"));
  cross_check("synth:closed_surface", matrix_names(), work);
  // The golden configuration is part of the matrix: every build wrote the pinned stream.
  const std::vector<uint8_t> golden = read_bytes(work + "/streams-O0/lbpc-auto-k7-rdo-L0.stream");
  EXPECT_EQ(fnv1a64(golden), kGoldenStreamHash) << "see tests/determinism/golden.h";
}

TEST(CrossBuild, ClothMatrix) { cross_check("synth:cloth", matrix_names(), fresh_dir(build_path("determinism-work/cloth"))); }

TEST(CrossBuild, ComponentsWithIsolatedVertexMatrix) {
  cross_check("synth:components", matrix_names(), fresh_dir(build_path("determinism-work/components")));
}

TEST(CrossBuild, RealSequences) {
  if (!exists(data_file("chicken.glb")) || !exists(data_file("cow.glb"))) GTEST_SKIP() << "no " << STRATA_DATA_DIR;
  const std::string work = fresh_dir(build_path("determinism-work/real"));
  struct Real {
    const char* name;
    std::vector<std::string> configs;
  };
  for (const Real& r : {Real{"chicken", {"lbpc-auto-k0-rdo-L0", "hier8-patch-k16-q-L0"}},
                        Real{"cow", {"lopc-auto-k0-rdo-L0", "hier4-linear-k0-q-L1"}}}) {
    std::string error;
    const std::string seq = dump_glb(r.name, work, &error);
    ASSERT_TRUE(error.empty()) << error;
    SCOPED_TRACE(r.name);
    cross_check(seq, r.configs, fresh_dir(build_path(std::string("determinism-work/real/") + r.name)), false);
  }
}
