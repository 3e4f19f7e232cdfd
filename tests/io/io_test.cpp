#include "io/io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "common/error.h"
#include "expect_error.h"
#include "synth/synth.h"

namespace strata {
namespace {
namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("strata_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name, const std::string& content) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};


const std::string kQuadObj =
    "# a unit square as one quad, plus a triangle\r\n"
    "mtllib none.mtl\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0 1.0\n"
    "vt 0 0\nvn 0 0 1\n"
    "v +0 1 -0.5e1 0.1 0.2 0.3\n"
    "g group\nusemtl m\ns off\no  my object \no second\n"
    "f 1/1/1 2/2/1 3//1 4/1\n"
    "f -4 -3 -1   # relative\n";

TEST(Obj, ParsesVerticesFacesAndForms) {
  const io::MeshFrame m = io::parse_obj(kQuadObj, "quad.obj");
  ASSERT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.positions[11], -5.0f);
  EXPECT_EQ(m.positions[6], 1.0f);
  EXPECT_EQ(m.object_name, "my object");
  // Quad 1 2 3 4 fans into (0,1,2) (0,2,3); -4 -3 -1 after four vertices is 1 2 4 = (0,1,3).
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 3}));
}

TEST(Obj, ForwardReferenceIsResolvedAtTheEnd) {
  const io::MeshFrame m = io::parse_obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "fwd.obj");
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(Obj, BadInputNamesFileLineAndProblem) {
  const std::string three = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_error([&] { io::parse_obj(three + "f 1 2 4\n", "a.obj"); }, {"a.obj:4:", "face index 4", "out of range", "3 vertices"});
  expect_error([&] { io::parse_obj(three + "f 1 2 0\n", "a.obj"); }, {"a.obj:4:", "bad face index '0'"});
  expect_error([&] { io::parse_obj(three + "f 1 2 -4\n", "a.obj"); }, {"a.obj:4:", "-4", "out of range"});
  expect_error([&] { io::parse_obj(three + "f 1 2 x\n", "a.obj"); }, {"a.obj:4:", "bad face index 'x'"});
  expect_error([&] { io::parse_obj(three + "f 1 2\n", "a.obj"); }, {"a.obj:4:", "fewer than 3 vertices"});
  expect_error([&] { io::parse_obj("v 0 nan 0\n", "a.obj"); }, {"a.obj:1:", "'nan'", "NaN or Inf"});
  expect_error([&] { io::parse_obj("v 0 0 -inf\n", "a.obj"); }, {"a.obj:1:", "NaN or Inf"});
  expect_error([&] { io::parse_obj("v 0 0 1e50\n", "a.obj"); }, {"a.obj:1:", "out of float range"});
  expect_error([&] { io::parse_obj("v 0 0 1.5x\n", "a.obj"); }, {"a.obj:1:", "'1.5x'", "not a number"});
  expect_error([&] { io::parse_obj("v 0 0\n", "a.obj"); }, {"a.obj:1:", "fewer than 3 coordinates"});
  expect_error([&] { io::parse_obj("# nothing\nf 1 2 3\n", "a.obj"); }, {"a.obj", "no vertices"});
  expect_error([&] { io::parse_obj("", "empty.obj"); }, {"empty.obj", "no vertices"});
}

const std::string kCubeOff =
    "OFF\n"
    "# a tetrahedron and a quad face\n"
    "5 3 0\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n\n1 1 0\n"
    "3 0 2 1\n"
    "3 0 1 3   0.5 0.5 0.5\n"  // trailing colour
    "4 0 1 4 2\n";

TEST(Off, ParsesHeaderVerticesAndFaces) {
  const io::MeshFrame m = io::parse_off(kCubeOff, "t.off");
  ASSERT_EQ(m.vertex_count(), 5u);
  EXPECT_EQ(m.positions[12], 1.0f);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 2, 1, 0, 1, 3, 0, 1, 4, 0, 4, 2}));
  // Counts on the header line and a colour variant.
  const io::MeshFrame c = io::parse_off("COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 0 0 0\n0 1 0 0 0 0 0\n3 0 1 2\n", "c.off");
  EXPECT_EQ(c.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(Off, BadInputNamesFileAndProblem) {
  const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  expect_error([&] { io::parse_off("OFF\n3 1 0\n0 0 0\n1 0 0\n", "t.off"); }, {"t.off", "truncated", "3 vertices", "after 2"});
  expect_error([&] { io::parse_off(head, "t.off"); }, {"t.off", "truncated", "1 faces", "after 0"});
  expect_error([&] { io::parse_off(head + "3 0 1 3\n", "t.off"); }, {"t.off:6:", "face index 3", "out of range"});
  expect_error([&] { io::parse_off(head + "3 0 1 -1\n", "t.off"); }, {"t.off:6:", "out of range"});
  expect_error([&] { io::parse_off(head + "3 0 1\n", "t.off"); }, {"t.off:6:", "declares 3 vertices but lists 2"});
  expect_error([&] { io::parse_off(head + "2 0 1\n", "t.off"); }, {"t.off:6:", "bad face size"});
  expect_error([&] { io::parse_off(head + "3 0 1 2\n3 0 1 2\n", "t.off"); }, {"t.off:7:", "more data than the header"});
  expect_error([&] { io::parse_off("OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "t.off"); }, {"t.off:4:", "NaN or Inf"});
  expect_error([&] { io::parse_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "t.off"); }, {"t.off:5:", "fewer than 3"});
  // Absurd counts are refused before any allocation.
  expect_error([&] { io::parse_off("OFF\n4000000000000 1 0\n0 0 0\n", "t.off"); }, {"t.off:2:", "more than the file can hold"});
  expect_error([&] { io::parse_off("OFF\n-3 1 0\n", "t.off"); }, {"t.off:2:", "bad count '-3'"});
  expect_error([&] { io::parse_off("OFF\n", "t.off"); }, {"t.off", "truncated", "counts"});
  expect_error([&] { io::parse_off("", "t.off"); }, {"t.off", "empty file"});
  expect_error([&] { io::parse_off("PLY\n3 1 0\n", "t.off"); }, {"t.off:1:", "not an OFF file"});
  expect_error([&] { io::parse_off("OFF BINARY\n", "t.off"); }, {"t.off:1:", "binary OFF"});
  expect_error([&] { io::parse_off("OFF\n0 0 0\n", "t.off"); }, {"t.off:2:", "no vertices"});
}

TEST(Sequence, FramesAreOrderedByTheNumberInTheName) {
  TempDir dir;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  for (const char* name : {"10.obj", "2.obj", "1.obj", "frame_007.obj", "rest.obj", "alpha.OBJ", "notes.txt"})
    dir.file(name, tri);
  const std::vector<std::string> files = io::list_frame_files({dir.str()});
  std::vector<std::string> names;
  for (const std::string& f : files) names.push_back(fs::path(f).filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"1.obj", "2.obj", "frame_007.obj", "10.obj", "alpha.OBJ", "rest.obj"}));
  // An explicit list (as a shell glob gives it, 10 before 2) is ordered the same way.
  const std::vector<std::string> listed =
      io::list_frame_files({dir.str() + "/10.obj", dir.str() + "/2.obj", dir.str() + "/1.obj"});
  EXPECT_EQ(fs::path(listed[0]).filename(), "1.obj");
  EXPECT_EQ(fs::path(listed[2]).filename(), "10.obj");
}

TEST(Sequence, ReadsFramesWithTimesAndMixedFormats) {
  TempDir dir;
  dir.file("0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n");
  dir.file("1.off", "OFF\n4 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n4 0 1 3 2\n");
  dir.file("2.obj", "v 0 0 2\nv 1 0 2\nv 0 1 2\nv 1 1 2\nf 1 2 4 3\n");
  const MeshSequence s = io::read_sequence({dir.str()}, 10.0);
  EXPECT_EQ(s.vertex_count, 4u);
  ASSERT_EQ(s.frame_count(), 3u);
  EXPECT_EQ(s.triangle_count(), 2u);
  EXPECT_EQ(s.frame(1)[2], 1.0f);
  EXPECT_EQ(s.frame(2)[11], 2.0f);
  EXPECT_EQ(s.times, (std::vector<float>{0.0f, 0.1f, 0.2f}));
  EXPECT_EQ(s.name, fs::path(dir.str()).filename().string());
}

TEST(Sequence, DifferentFramesAreNamed) {
  TempDir dir;
  const std::string a = dir.file("1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  const std::string b = dir.file("2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string c = dir.file("3.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n");
  const std::string d = dir.file("4.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n");
  expect_error([&] { io::read_sequence({a, b}); }, {"2.obj: 3 vertices", "first frame", "1.obj) has 4"});
  expect_error([&] { io::read_sequence({a, c}); }, {"3.obj: connectivity differs", "1.obj", "triangle 1 is (1, 2, 3) instead of (1, 3, 2)"});
  expect_error([&] { io::read_sequence({a, d}); }, {"4.obj: connectivity differs", "1 triangles instead of 2"});
}

TEST(Sequence, MissingEmptyAndUnreadableInputs) {
  TempDir dir;
  expect_error([&] { io::read_sequence({}); }, {"zero frames"});
  expect_error([&] { io::read_sequence({dir.str()}); }, {dir.str().c_str(), "no .obj or .off files"});
  expect_error([&] { io::read_sequence({dir.str() + "/missing.obj"}); }, {"missing.obj", "no such file"});
  expect_error([&] { io::read_sequence({dir.file("x.ply", "ply\n")}); }, {"x.ply", "unknown file type"});
  expect_error([&] { io::read_sequence({dir.file("1.obj", "v 0 0 0\n")}, 0.0); }, {"frame rate"});
  // A frame that is listed but cannot be opened (a dangling link; works even as root).
  TempDir frames;
  frames.file("1.obj", "v 0 0 0\n");
  fs::create_symlink(frames.str() + "/nowhere", frames.str() + "/2.obj");
  expect_error([&] { io::read_sequence({frames.str()}); }, {"2.obj", "cannot open"});
  // Without read permission (not testable as root, who may read anything).
  const std::string locked = dir.file("3.obj", "v 0 0 0\n");
  fs::permissions(locked, fs::perms::none);
  if (!std::ifstream(locked).good()) expect_error([&] { io::read_sequence({locked}); }, {"3.obj", "cannot open"});
  fs::permissions(locked, fs::perms::owner_all);
}

void expect_bit_identical(const MeshSequence& a, const MeshSequence& b) {
  ASSERT_EQ(a.vertex_count, b.vertex_count);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(float)), 0);
}

TEST(Sequence, WriteThenReadIsBitIdentical) {
  for (const MeshSequence& s : {synth::closed_surface(2, 12), synth::components(1, 7, true), synth::cloth_sheet(5, 3)}) {
    TempDir dir;
    const std::vector<std::string> written = io::write_obj_sequence(s, dir.str() + "/out");
    ASSERT_EQ(written.size(), s.frame_count());
    const MeshSequence back = io::read_sequence({dir.str() + "/out"}, 30.0);
    expect_bit_identical(s, back);
    EXPECT_EQ(back.times, s.times);
    EXPECT_EQ(back.name, s.name);
  }
}

TEST(Sequence, FloatEdgeCasesRoundTrip) {
  MeshSequence s;
  s.vertex_count = 4;
  s.positions = {FLT_MAX, -FLT_MAX, FLT_MIN, std::numeric_limits<float>::denorm_min(), -0.0f, 0.1f,
                 1.0f / 3.0f, 16777217.0f, -1e-30f, 123456.789f, 3.4e38f, std::nextafter(1.0f, 2.0f)};
  s.times = {0};
  TempDir dir;
  io::write_obj_sequence(s, dir.str());
  const MeshSequence back = io::read_sequence({dir.str()});
  expect_bit_identical(s, back);
  EXPECT_TRUE(std::signbit(back.positions[4]));
}

TEST(Sequence, FrameFileNamesSortAndWriterRefusesStaleFrames) {
  EXPECT_EQ(io::obj_frame_file_name(7, 400), "frame_0007.obj");
  EXPECT_EQ(io::obj_frame_file_name(12345, 20000), "frame_12345.obj");
  EXPECT_EQ(io::obj_frame_file_name(7, 20000), "frame_00007.obj");
  TempDir dir;
  const MeshSequence s = synth::cloth_sheet(2, 3);
  io::write_obj_sequence(s, dir.str());
  io::write_obj_sequence(s, dir.str());  // same names again: fine
  dir.file("other.off", "OFF\n");
  expect_error([&] { io::write_obj_sequence(s, dir.str()); }, {"other.off", "empty directory"});
  expect_error([&] { io::write_obj_sequence(s, dir.file("plain", "x")); }, {"not a directory"});
}

// A symlink planted at a frame's name is replaced, never written through (the victim keeps its
// bytes), and a frame file that is one of the sources (a glTF named frame_0000.obj exported into
// its own folder) is refused, not overwritten. No temporary is left either way.
TEST(Sequence, WriterNeitherFollowsLinksNorReplacesSources) {
  TempDir dir;
  const MeshSequence s = synth::cloth_sheet(2, 3);
  const std::string victim = dir.file("victim.txt", "VICTIM");
  fs::create_directories(dir.str() + "/out");
  fs::create_symlink(victim, dir.str() + "/out/frame_0000.obj");
  io::write_obj_sequence(s, dir.str() + "/out");
  std::ifstream in(victim);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), "VICTIM");
  EXPECT_FALSE(fs::is_symlink(dir.str() + "/out/frame_0000.obj"));
  expect_bit_identical(io::read_sequence({dir.str() + "/out"}), s);

  const std::string input = dir.str() + "/out/frame_0001.obj";
  const uintmax_t size = fs::file_size(input);
  expect_error([&] { io::write_obj_sequence(s, dir.str() + "/out", {}, {source_file(input)}); },
               {"frame_0001.obj", "same file"});
  EXPECT_EQ(fs::file_size(input), size);
  for (const auto& entry : fs::directory_iterator(dir.str() + "/out"))
    EXPECT_EQ(entry.path().filename().string().find("strata-tmp"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// Deterministic mutation fuzzing: truncations and byte changes of valid files either parse or
// throw Error, never crash or hang (run under -DSTRATA_SANITIZE=ON to catch memory errors).
TEST(IoFuzz, MutatedFilesParseOrThrowError) {
  const std::string obj = io::format_obj(synth::cloth_sheet(3, 1), 0);
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n4 1 3 2 0\n";
  const char alphabet[] = "0123456789 -+./#\nvfeEnaiOF";
  uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  size_t parsed = 0, rejected = 0;
  for (int round = 0; round < 3000; ++round) {
    const bool is_obj = round % 2 == 0;
    std::string text = is_obj ? obj : off;
    if (next() % 4 == 0) text.resize(next() % (text.size() + 1));
    for (uint32_t k = 0, n = next() % 4; k < n && !text.empty(); ++k)
      text[next() % text.size()] = alphabet[next() % (sizeof(alphabet) - 1)];
    try {
      const io::MeshFrame m = is_obj ? io::parse_obj(text, "fuzz") : io::parse_off(text, "fuzz");
      for (uint32_t i : m.indices) ASSERT_LT(i, m.vertex_count());
      ++parsed;
    } catch (const Error&) {
      ++rejected;
    }
  }
  EXPECT_GT(parsed, 0u);
  EXPECT_GT(rejected, 0u);
}

}  // namespace
}  // namespace strata
