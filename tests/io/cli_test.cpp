// The io commands of the strata CLI (import, export, compare) and the committed samples, run as
// a user runs them. Skips when the CLI has not been built into STRATA_BINARY_DIR; the real-data
// checks skip when STRATA_DATA_DIR is absent.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/io.h"
#include "synth/synth.h"

namespace strata {
namespace {
namespace fs = std::filesystem;

const std::string kStrata = STRATA_BINARY_DIR "/bin/strata";
const std::string kMakeSamples = STRATA_BINARY_DIR "/bin/make_samples";
const std::string kData = STRATA_DATA_DIR;

struct Result {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kStrata)) GTEST_SKIP() << kStrata << " not built";
    static int counter = 0;
    dir_ = fs::temp_directory_path() / ("strata_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                                        "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Runs a shell command line, capturing stdout and stderr.
  Result run(const std::string& command) const {
    Result r;
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    const int status = std::system((command + " >" + out + " 2>" + err).c_str());
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  Result strata(const std::string& args) const { return run(kStrata + " " + args); }

  // The JSON objects printed one per line.
  static std::vector<nlohmann::json> json_lines(const std::string& text) {
    std::vector<nlohmann::json> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }

  fs::path dir_;
};

void expect_bit_identical(const MeshSequence& a, const MeshSequence& b) {
  ASSERT_EQ(a.vertex_count, b.vertex_count);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(float)), 0);
}

// glTF stores frame k as base + delta, added in float by readers. For a target p there may be no
// float delta d with fl(base + d) == p (when p - base falls on a rounding tie, or |p| is far below
// |base|), so positions that did not come from a morph target can come back off by rounding: at
// most one ulp of max(|base|, |p|), which this checks (2^-23 relative, doubled for the margin).
void expect_within_rounding(const MeshSequence& a, const MeshSequence& b) {
  ASSERT_EQ(a.vertex_count, b.vertex_count);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_EQ(a.indices, b.indices);
  const size_t per_frame = size_t(a.vertex_count) * 3;
  size_t bad = 0;
  for (size_t i = 0; i < a.positions.size(); ++i) {
    const double base = std::fabs(double(a.positions[i % per_frame])), target = std::fabs(double(a.positions[i]));
    const double bound = std::max(base, target) * std::ldexp(1.0, -22);
    if (std::fabs(double(a.positions[i]) - double(b.positions[i])) > bound) ++bad;
  }
  EXPECT_EQ(bad, 0u);
  // Frame 0 is the base itself and always exact.
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), per_frame * sizeof(float)), 0);
}

TEST_F(Cli, ImportExportRoundTripAndCompare) {
  const MeshSequence original = synth::components(1, 9, true);
  io::write_obj_sequence(original, path("in"));
  const Result imported = strata("import " + path("in") + " -o " + path("a.glb") + " --fps 24 --json");
  ASSERT_EQ(imported.code, 0) << imported.err;
  const std::vector<nlohmann::json> info = json_lines(imported.out);
  ASSERT_EQ(info.size(), 1u);
  EXPECT_EQ(info[0]["vertices"], original.vertex_count);
  EXPECT_EQ(info[0]["frames"], 9);
  EXPECT_EQ(info[0]["bytes"], fs::file_size(path("a.glb")));

  const Result exported = strata("export " + path("a.glb") + " -o " + path("out") + " --json");
  ASSERT_EQ(exported.code, 0) << exported.err;
  EXPECT_EQ(json_lines(exported.out).at(0)["files"], 9);
  const MeshSequence once = io::read_sequence({path("out")});
  expect_within_rounding(original, once);
  // Positions that came out of a glTF morph target are representable as base + delta: a second
  // import/export cycle is bit-identical.
  ASSERT_EQ(strata("import " + path("out") + " -o " + path("b.glb")).code, 0);
  ASSERT_EQ(strata("export " + path("b.glb") + " -o " + path("out2")).code, 0);
  expect_bit_identical(once, io::read_sequence({path("out2")}));

  const Result compared = strata("compare " + path("a.glb") + " " + path("b.glb") + " --json");
  ASSERT_EQ(compared.code, 0) << compared.err;
  const std::vector<nlohmann::json> lines = json_lines(compared.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["kg"], 0.0);
  EXPECT_EQ(lines[0]["max_abs"], 0.0);
  EXPECT_EQ(lines[1]["total"], true);
  EXPECT_GT(lines[1]["bpvf"].get<double>(), 0.0);
}

TEST_F(Cli, CompareMeasuresAKnownError) {
  // Shift every x of frame 0 of the copy by 0.5: max abs 0.5, RMSE 0.5 / sqrt(F).
  MeshSequence a = synth::cloth_sheet(4, 4);
  MeshSequence b = a;
  for (uint32_t v = 0; v < b.vertex_count; ++v) b.frame(0)[v * 3] += 0.5f;
  io::write_obj_sequence(a, path("a"));
  io::write_obj_sequence(b, path("b"));
  const Result r = strata("compare --json " + path("a") + " " + path("b"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = json_lines(r.out).at(0);
  EXPECT_NEAR(j["max_abs"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(j["rmse"].get<double>(), 0.25, 1e-6);
  EXPECT_GT(j["kg"].get<double>(), 1.0);
  // Human-readable form too.
  const Result text = strata("compare " + path("a") + " " + path("b"));
  EXPECT_NE(text.out.find("mesh 0 primitive 0: 25 vertices, 4 frames: KG"), std::string::npos) << text.out;
}

TEST_F(Cli, BadInputGivesOneErrorLineAndNonZeroExit) {
  std::ofstream(path("1.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(path("2.obj")) << "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  const Result bad = strata("import " + path("1.obj") + " " + path("2.obj") + " -o " + path("x.glb"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_EQ(bad.out, "");
  EXPECT_NE(bad.err.find("strata import: error: " + path("2.obj") + ":3: face index 3 is out of range"), std::string::npos)
      << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(path("x.glb")));

  const Result missing = strata("export " + path("none.glb") + " -o " + path("o"));
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("strata export: error:"), std::string::npos);

  // Other vertex counts are paired by trajectory (tests/container/compare_test.cpp); other frame
  // counts cannot be.
  io::write_obj_sequence(synth::cloth_sheet(2, 3), path("c"));
  io::write_obj_sequence(synth::cloth_sheet(2, 4), path("d"));
  const Result mismatch = strata("compare " + path("c") + " " + path("d"));
  EXPECT_EQ(mismatch.code, 1);
  EXPECT_NE(mismatch.err.find("frame counts differ (3 vs 4)"), std::string::npos) << mismatch.err;

  // A frame rate so low that frame 1's time passes the largest float: refused, nothing written.
  const Result slow = strata("import " + path("c") + " -o " + path("slow.glb") + " --fps 1e-40");
  EXPECT_EQ(slow.code, 1);
  EXPECT_NE(slow.err.find("the time of frame 1 is not finite"), std::string::npos) << slow.err;
  EXPECT_FALSE(fs::exists(path("slow.glb")));

  EXPECT_NE(strata("import -o " + path("y.glb")).code, 0);  // no inputs
  EXPECT_NE(strata("export " + path("c") + " -o " + path("e") + " --format ply").code, 0);
}

TEST_F(Cli, EveryIoCommandHasHelp) {
  for (const char* command : {"import", "export", "compare"}) {
    const Result r = strata(std::string(command) + " --help");
    EXPECT_EQ(r.code, 0) << command;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << command;
  }
}

// Keep in sync with tools/make_samples/make_samples.cpp and samples/README.md.
struct SampleSpec {
  const char* file;
  MeshSequence (*make)();
};
const SampleSpec kSamples[] = {
    {"closed-deform.glb", [] { return synth::closed_surface(3, 30); }},
    {"cloth.glb", [] { return synth::cloth_sheet(16, 60); }},
    {"components.glb", [] { return synth::components(2, 40, true); }},
    {"uv-seam.glb", [] { return synth::uv_seam_cylinder(24, 13, 60); }},
};

TEST_F(Cli, SamplesHoldExactlyWhatTheirGeneratorsMake) {
  for (const SampleSpec& sample : kSamples) {
    const std::string file = STRATA_SOURCE_DIR "/samples/" + std::string(sample.file);
    ASSERT_TRUE(fs::exists(file)) << file;
    EXPECT_LE(fs::file_size(file), 300u * 1024) << file;
    const std::string out = path(sample.file + std::string(".frames"));
    const Result r = strata("export " + file + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    expect_within_rounding(sample.make(), io::read_sequence({out}));
  }
}

TEST_F(Cli, SamplesRegenerateByteForByte) {
  if (!fs::exists(kMakeSamples)) GTEST_SKIP() << kMakeSamples << " not built";
  const Result r = run(kMakeSamples + " " + path("samples"));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const SampleSpec& sample : kSamples)
    EXPECT_TRUE(slurp(path("samples/") + sample.file) == slurp(STRATA_SOURCE_DIR "/samples/" + std::string(sample.file)))
        << sample.file << " differs from a fresh make_samples run: regenerate samples/ (see samples/README.md)";
}

TEST_F(Cli, SamplesAndImportOutputPassTheGltfValidator) {
  const std::string script = STRATA_SOURCE_DIR "/scripts/validate-gltf.mjs";
  if (!fs::exists(STRATA_SOURCE_DIR "/node_modules/gltf-validator") || run("node --version").code != 0)
    GTEST_SKIP() << "glTF-Validator not installed (run scripts/setup.sh)";
  io::write_obj_sequence(synth::uv_seam_cylinder(8, 4, 5), path("frames"));
  ASSERT_EQ(strata("import " + path("frames") + " -o " + path("seam.gltf")).code, 0);
  std::string files = path("seam.gltf");
  for (const SampleSpec& sample : kSamples) files += " " STRATA_SOURCE_DIR "/samples/" + std::string(sample.file);
  const Result r = run("node " + script + " " + files);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << r.out;
}

TEST_F(Cli, CowObjFramesImportToTheSamePositionsAsCowGlb) {
  const std::string archive = kData + "/cow-obj-frames.tar.xz";
  if (!fs::exists(archive) || !fs::exists(kData + "/cow.glb")) GTEST_SKIP() << "no cow data in " << kData;
  ASSERT_EQ(run("tar -xJf " + archive + " -C " + dir_.string()).code, 0);
  const Result imported = strata("import " + path("frames") + " -o " + path("cow.glb"));
  ASSERT_EQ(imported.code, 0) << imported.err;
  const Result r = strata("compare --json " + kData + "/cow.glb " + path("cow.glb"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = json_lines(r.out).at(0);
  EXPECT_EQ(j["vertices"], 2904);
  EXPECT_EQ(j["frames"], 204);
  EXPECT_LT(j["kg"].get<double>(), 1e-6);
}

TEST_F(Cli, ChickenExportImportIsBitIdentical) {
  const std::string chicken = kData + "/chicken.glb";
  if (!fs::exists(chicken)) GTEST_SKIP() << "no " << chicken;
  ASSERT_EQ(strata("export " + chicken + " -o " + path("a")).code, 0);
  const Result imported = strata("import " + path("a") + " -o " + path("back.glb"));
  ASSERT_EQ(imported.code, 0) << imported.err;
  ASSERT_EQ(strata("export " + path("back.glb") + " -o " + path("b")).code, 0);
  // The OBJ text is the shortest exact form of each float, so equal files = equal bits.
  const MeshSequence a = io::read_sequence({path("a")});
  const MeshSequence b = io::read_sequence({path("b")});
  EXPECT_EQ(a.vertex_count, 3030u);
  EXPECT_EQ(a.triangle_count(), 5664u);
  EXPECT_EQ(a.frame_count(), 400u);
  expect_bit_identical(a, b);
  const Result r = strata("compare --json " + chicken + " " + path("back.glb"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_lines(r.out).at(0)["max_abs"], 0.0);
}

TEST_F(Cli, SeveralPrimitivesExportToSubfolders) {
  const std::string file = kData + "/gltf-samples/MorphPrimitivesTest/MorphPrimitivesTest.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file;
  const Result r = strata("export " + file + " -o " + path("out") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_lines(r.out).size(), 2u);
  EXPECT_EQ(io::read_sequence({path("out/mesh0_primitive0")}).vertex_count, 21u);
  EXPECT_EQ(io::read_sequence({path("out/mesh0_primitive1")}).vertex_count, 9u);
  const Result c = strata("compare --json " + file + " " + file);
  ASSERT_EQ(c.code, 0) << c.err;
  const std::vector<nlohmann::json> lines = json_lines(c.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_FALSE(lines[0].contains("bpvf"));
  // bpvf = 8 * (.gltf + .bin bytes) / (21*2 + 9*2).
  const double bytes = double(fs::file_size(file) + fs::file_size(fs::path(file).replace_extension(".bin")));
  EXPECT_DOUBLE_EQ(lines[2]["bpvf"].get<double>(), 8.0 * bytes / 60.0);
}

// PC2 / MDD point caches (layouts in lib/io/point_cache.cpp).

// `s` as a little-endian PC2 file (startFrame 1), built here byte by byte.
std::string pc2_bytes(const MeshSequence& s, float sample_rate) {
  std::string out("POINTCACHE2\0", 12);
  auto u32 = [&](uint32_t v) {
    for (int k = 0; k < 4; ++k) out += char(v >> (8 * k));
  };
  auto f32 = [&](float f) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    u32(bits);
  };
  u32(1);
  u32(s.vertex_count);
  f32(1.0f);
  f32(sample_rate);
  u32(uint32_t(s.frame_count()));
  for (float v : s.positions) f32(v);
  return out;
}

TEST_F(Cli, PointCacheExportThenImportIsBitExact) {
  const MeshSequence original = synth::cloth_sheet(5, 8);
  io::write_obj_sequence(original, path("frames"));
  ASSERT_EQ(strata("import " + path("frames") + " -o " + path("a.glb") + " --fps 24").code, 0);
  for (const char* format : {"pc2", "mdd"}) {
    const std::string cache = path(std::string("x.") + format);
    const Result exported = strata("export " + path("a.glb") + " -o " + cache + " --json");
    ASSERT_EQ(exported.code, 0) << exported.err;
    EXPECT_EQ(json_lines(exported.out).at(0)["bytes"], fs::file_size(cache));
    // PC2 holds no frame rate: --fps says it; MDD keeps its times. The base: the glTF or an OBJ.
    const std::string base = format == std::string("pc2") ? path("a.glb") : path("frames/frame_0000.obj");
    const Result imported =
        strata("import " + cache + " --mesh " + base + " -o " + path("b.glb") + " --json" + (format == std::string("pc2") ? " --fps 24" : ""));
    ASSERT_EQ(imported.code, 0) << imported.err;
    EXPECT_NEAR(json_lines(imported.out).at(0)["fps"].get<double>(), 24.0, 1e-3) << format;
    ASSERT_EQ(strata("export " + path("a.glb") + " -o " + path("a_frames")).code, 0);
    ASSERT_EQ(strata("export " + path("b.glb") + " -o " + path(std::string("b_frames_") + format)).code, 0);
    expect_bit_identical(io::read_sequence({path("a_frames")}), io::read_sequence({path(std::string("b_frames_") + format)}));
  }
}

TEST_F(Cli, ImportsAHandBuiltPc2OnAnObjMesh) {
  const MeshSequence s = synth::closed_surface(1, 4);
  std::ofstream(path("base.obj"), std::ios::binary) << io::format_obj(s, 0);
  std::ofstream(path("take.pc2"), std::ios::binary) << pc2_bytes(s, 2.0f);
  const Result r = strata("import " + path("take.pc2") + " --mesh " + path("base.obj") + " -o " + path("a.glb") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  // Two scene frames per sample at the default 30 fps: 15 samples per second.
  EXPECT_NEAR(json_lines(r.out).at(0)["fps"].get<double>(), 15.0, 1e-3);
  ASSERT_EQ(strata("export " + path("a.glb") + " -o " + path("out")).code, 0);
  const MeshSequence back = io::read_sequence({path("out")});
  expect_within_rounding(s, back);
}

TEST_F(Cli, BadPointCachesGiveOneClearError) {
  const MeshSequence s = synth::cloth_sheet(3, 3);
  std::ofstream(path("base.obj"), std::ios::binary) << io::format_obj(s, 0);
  const std::string good = pc2_bytes(s, 1.0f);
  std::ofstream(path("short.pc2"), std::ios::binary) << good.substr(0, good.size() - 5);
  std::ofstream(path("good.pc2"), std::ios::binary) << good;
  std::ofstream(path("other.obj"), std::ios::binary) << io::format_obj(synth::cloth_sheet(2, 1), 0);
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"import " + path("good.pc2") + " -o " + path("x.glb"), "holds no triangles: give the mesh with --mesh"},
           {"import " + path("short.pc2") + " --mesh " + path("base.obj") + " -o " + path("x.glb"), "short.pc2: truncated"},
           {"import " + path("good.pc2") + " --mesh " + path("other.obj") + " -o " + path("x.glb"),
            "16 points, but " + path("other.obj") + " has 9 vertices"},
           {"import " + path("good.pc2") + " --mesh " + path("missing.obj") + " -o " + path("x.glb"), "missing.obj"},
       }) {
    const Result r = strata(c.args);
    EXPECT_EQ(r.code, 1) << c.args;
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(path("x.glb")));
  }
  // An export never replaces its input.
  ASSERT_EQ(strata("import " + path("good.pc2") + " --mesh " + path("base.obj") + " -o " + path("a.glb")).code, 0);
  const uintmax_t size = fs::file_size(path("a.glb"));
  const Result self = strata("export " + path("a.glb") + " -o " + path("a.glb") + " --format mdd");
  EXPECT_EQ(self.code, 1);
  EXPECT_EQ(fs::file_size(path("a.glb")), size);
}

// The --mesh base and the OBJ/OFF frames are read like every other input (read_regular_file): a
// directory, a FIFO (which must not hang the import: each run is under `timeout`), a file over
// --max-memory and a path that cannot be opened each give one error line naming the file.
TEST_F(Cli, MeshFilesAreReadLikeEveryOtherInput) {
  std::ofstream(path("good.pc2"), std::ios::binary) << pc2_bytes(synth::cloth_sheet(3, 3), 1.0f);
  fs::create_directories(path("folder.obj"));
  ASSERT_EQ(::mkfifo(path("pipe.off").c_str(), 0600), 0);
  std::ofstream(path("huge.obj")).close();
  fs::resize_file(path("huge.obj"), (uintmax_t(2) << 20) + 1);  // sparse: 2 MiB + 1 byte
  fs::create_symlink(path("nowhere.obj"), path("dangling.obj"));
  const std::string cache = "import " + path("good.pc2") + " --mesh ";
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {cache + path("folder.obj"), path("folder.obj") + ": is a directory"},
           {cache + path("pipe.off"), path("pipe.off") + ": is not a regular file (a FIFO, device or socket)"},
           {cache + path("huge.obj") + " --max-memory 2", path("huge.obj") + ": 2097153 bytes is more than the memory cap"},
           {cache + path("dangling.obj"), path("dangling.obj") + ": cannot open: No such file or directory"},
           {"import " + path("pipe.off"), path("pipe.off") + ": is not a regular file"},
           {"import " + path("huge.obj") + " --max-memory 2", path("huge.obj") + ": 2097153 bytes is more than the memory cap"},
       }) {
    const Result r = run("timeout 60 " + kStrata + " " + c.args + " -o " + path("x.glb"));
    EXPECT_EQ(r.code, 1) << c.args;
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(path("x.glb")));
  }
}

}  // namespace
}  // namespace strata
