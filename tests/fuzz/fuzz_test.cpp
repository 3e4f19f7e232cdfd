// Corrupt-stream loop under AddressSanitizer + UndefinedBehaviorSanitizer (also float-cast-overflow)
// without recovery: tests/determinism/subbuilds.cmake builds tools/stream_tool so into
// <build>/fuzz-asan. Its `fuzz` command takes a valid stream and decodes thousands of corruptions
// of it (bit flips, random bytes, bursts, truncation, inserted/erased bytes, header and table
// fields set to 0, 1, 0xFFFFFFFF, NaN steps, huge counts, ...; see mutate() there), each under a
// time limit; every case must end in a clean strata::Error or a complete decode. A sanitizer
// report aborts the tool, a hang ends it with status 3, anything else thrown is counted unclean.
//
// Longer runs: STRATA_FUZZ_SEED=<n> and STRATA_FUZZ_CASES=<cases per stream>. A failing case is
// replayed with `stream_tool fuzz INPUT CONFIG STREAM --first K --cases 1 --seed S --write F`.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "../determinism/tool_runner.h"

using namespace strata_test;

namespace {

// The ASan + UBSan stream_tool: the fuzz-asan subbuild, or in a build that is sanitized as a
// whole (STRATA_SUBBUILDS=OFF) the main one.
#ifndef STRATA_FUZZ_STREAM_TOOL
#define STRATA_FUZZ_STREAM_TOOL "fuzz-asan/stream_tool"
#endif
std::string tool() { return build_path(STRATA_FUZZ_STREAM_TOOL); }

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// Encodes `input` with the sanitized build (its round trip is checked there too), then fuzzes the
// stream.
void fuzz(const std::string& input, const std::string& config, int cases, const std::string& work) {
  ASSERT_TRUE(exists(tool())) << tool() << " is missing (built with the main build)";
  const RunResult e = run(tool() + " encode " + input + " " + work + " " + config);
  ASSERT_EQ(e.status, 0) << e.output;
  const std::string stream = work + "/" + config + ".stream";
  // No single allocation may exceed 256 MiB (these streams are a few hundred KB at most): a
  // buffer sized from a corrupt count ends the run with a report naming the case.
  const RunResult r = run("ASAN_OPTIONS=max_allocation_size_mb=256:detect_leaks=1 " + tool() + " fuzz " + input + " " + config + " " + stream + " --cases " +
                          env_or("STRATA_FUZZ_CASES", std::to_string(cases)) + " --seed " + env_or("STRATA_FUZZ_SEED", "1") +
                          " --timeout-ms 20000");
  std::printf("%s", r.output.c_str());
  EXPECT_EQ(r.status, 0) << "status " << r.status << " (1: unclean end, 3: time limit, other: sanitizer or crash)\n"
                         << r.output;
  EXPECT_NE(r.output.find(", 0 unclean"), std::string::npos) << r.output;
}

}  // namespace

TEST(Fuzz, ClosedSurfaceLbpcKeyframes) {
  fuzz("synth:closed_surface", "lbpc-auto-k7-rdo-L0", 1200, fresh_dir(build_path("fuzz-work/closed_surface")));
}

TEST(Fuzz, ClosedSurfaceHierPatch) {
  fuzz("synth:closed_surface", "hier8-patch-k0-q-L0", 800, fresh_dir(build_path("fuzz-work/closed_surface_hier")));
}

TEST(Fuzz, ClothLopc) { fuzz("synth:cloth", "lopc-auto-k0-rdo-L0", 800, fresh_dir(build_path("fuzz-work/cloth"))); }

TEST(Fuzz, ComponentsLinear) {
  fuzz("synth:components", "hier4-linear-k5-rdo-L3", 800, fresh_dir(build_path("fuzz-work/components")));
}

TEST(Fuzz, RealSequences) {
  if (!exists(data_file("chicken.glb")) || !exists(data_file("cow.glb"))) GTEST_SKIP() << "no " << STRATA_DATA_DIR;
  const std::string work = fresh_dir(build_path("fuzz-work/real"));
  for (const char* name : {"chicken", "cow"}) {
    std::string error;
    const std::string seq = dump_glb(name, work, &error);
    ASSERT_TRUE(error.empty()) << error;
    // The first 30 frames: the real connectivity and motion, at a cost the loop can afford.
    fuzz(seq + "@30", "lbpc-auto-k0-rdo-L0", 300, fresh_dir(work + "/" + name));
  }
}
