// Nothing outside the output is written, nothing outside the document's folder is read:
// outputs are refused when they are the input or a file it references (by identity: "./",
// absolute paths, symlinks, hard links); temporaries are new files of their own (a planted symlink
// is never followed, two writers never share one) and gone after every error and on a signal;
// resources must be regular files inside the folder (FIFOs never hang, directories are named).
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "common/error.h"
#include "common/files.h"
#include "gltf/gltf.h"
#include "test_util.h"

namespace strata::gltf {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using test::scratch_dir;
using test::wave_grid;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void spit(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// The message of the Error `body` throws ("" when it throws none).
std::string error_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Files in `dir` whose name holds "strata-tmp" (leftover temporaries).
size_t temporaries_in(const std::string& dir) {
  size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir))
    n += entry.path().filename().string().find("strata-tmp") != std::string::npos;
  return n;
}

// Runs `body` in a child process that SIGALRM kills after `seconds`, so a hang fails the test
// instead of hanging it. Returns the child's exit code, or 128 + the signal that ended it.
int in_child(const std::function<int()>& body, unsigned seconds = 10) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::alarm(seconds);
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// 0 when `body` throws an Error containing `expected`, 1 when it throws nothing, 2 otherwise.
int expect_error_code(const std::function<void()>& body, const std::string& expected) {
  try {
    body();
    return 1;
  } catch (const Error& e) {
    return std::string(e.what()).find(expected) != std::string::npos ? 0 : 2;
  }
}

// A .gltf beside its sidecar: a.gltf + a.bin in dir.
std::string write_gltf_with_bin(const std::string& dir) {
  write_document(make_sequence_document(wave_grid(3, 4)), dir + "/a.gltf");
  return dir + "/a.gltf";
}

// The input given again as the output, spelled five ways: every one is refused, naming both
// paths, and the input keeps its bytes.
TEST(Files, OutputThatIsTheInputIsRefusedByIdentity) {
  const std::string dir = scratch_dir("identity");
  write_document(make_sequence_document(wave_grid(3, 4)), dir + "/in.glb");
  const std::string before = slurp(dir + "/in.glb");
  fs::create_symlink("in.glb", dir + "/link.glb");
  fs::create_hard_link(dir + "/in.glb", dir + "/hard.glb");
  const Document doc = read_document(dir + "/in.glb");
  for (const std::string& out : {dir + "/in.glb", dir + "/./in.glb", fs::absolute(dir + "/../identity/in.glb").string(),
                                 dir + "/link.glb", dir + "/hard.glb"}) {
    const std::string m = error_of([&] { write_document(doc, out); });
    EXPECT_NE(m.find("same file"), std::string::npos) << out << ": " << m;
    EXPECT_NE(m.find(out), std::string::npos) << m;
    EXPECT_NE(m.find(dir + "/in.glb"), std::string::npos) << m;
  }
  EXPECT_TRUE(slurp(dir + "/in.glb") == before) << "the input changed";
  EXPECT_TRUE(fs::is_symlink(dir + "/link.glb"));
  EXPECT_EQ(temporaries_in(dir), 0u);
}

// issue 15: a .gltf whose buffer is out.bin, written as out.gltf beside it: the sidecar would
// replace the input's buffer. Refused before anything is written; the input keeps its bytes.
TEST(Files, SidecarBinThatIsABufferOfTheInputIsRefused) {
  const std::string dir = scratch_dir("sidecar");
  write_gltf_with_bin(dir);
  fs::rename(dir + "/a.bin", dir + "/out.bin");
  json j = json::parse(slurp(dir + "/a.gltf"));
  j["buffers"][0]["uri"] = "out.bin";
  spit(dir + "/a.gltf", j.dump());
  const std::string gltf_before = slurp(dir + "/a.gltf"), bin_before = slurp(dir + "/out.bin");
  const Document doc = read_document(dir + "/a.gltf");
  const std::string m = error_of([&] { write_document(doc, dir + "/out.gltf"); });
  EXPECT_NE(m.find("out.bin"), std::string::npos) << m;
  EXPECT_NE(m.find("same file"), std::string::npos) << m;
  EXPECT_TRUE(slurp(dir + "/out.bin") == bin_before) << "the input's out.bin changed";
  EXPECT_TRUE(slurp(dir + "/a.gltf") == gltf_before) << "the input changed";
  EXPECT_FALSE(fs::exists(dir + "/out.gltf"));
  EXPECT_EQ(temporaries_in(dir), 0u);
  // An image the output would be written over is protected the same way, also when not read.
  j["images"] = json::array({{{"uri", "pic.glb"}}});
  spit(dir + "/a.gltf", j.dump());
  spit(dir + "/pic.glb", "PICTURE");
  const std::string m2 = error_of([&] { write_document(read_document(dir + "/a.gltf"), dir + "/pic.glb"); });
  EXPECT_NE(m2.find("same file"), std::string::npos) << m2;
  EXPECT_EQ(slurp(dir + "/pic.glb"), "PICTURE");
}

// The old temporary name OUT.strata-tmp, planted as a symlink to a victim file: the write must
// neither follow it (victim unchanged) nor leave the output a symlink.
TEST(Files, PlantedSymlinkAtATemporaryNameIsNotFollowed) {
  const std::string dir = scratch_dir("planted");
  spit(dir + "/victim", "VICTIM");
  for (const std::string name : {"out.glb", "out.gltf", "out.bin"})
    fs::create_symlink(dir + "/victim", dir + "/" + name + ".strata-tmp");
  const Document doc = make_sequence_document(wave_grid(3, 4));
  write_document(doc, dir + "/out.glb");
  write_document(doc, dir + "/out.gltf");
  EXPECT_EQ(slurp(dir + "/victim"), "VICTIM");
  for (const std::string name : {"out.glb", "out.gltf", "out.bin"}) {
    EXPECT_FALSE(fs::is_symlink(dir + "/" + name)) << name;
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + name)) << name;
  }
  EXPECT_EQ(read_document(dir + "/out.gltf").json["meshes"].size(), 1u);
  EXPECT_EQ(temporaries_in(dir), 3u);  // only the three planted links
}

// Two writers of one output at once (threads here, processes in the CLI test): each writes a
// complete file of its own and reports its own bytes; the output is one of the two, never a mix.
TEST(Files, TwoWritersOfOneOutputNeverShareATemporary) {
  const std::string dir = scratch_dir("race");
  // Nearly the same size, so the two writes overlap in time.
  const Document small = make_sequence_document(wave_grid(30, 40)), large = make_sequence_document(wave_grid(30, 41));
  write_document(small, dir + "/small.glb");
  write_document(large, dir + "/large.glb");
  const std::string small_bytes = slurp(dir + "/small.glb"), large_bytes = slurp(dir + "/large.glb");
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<WrittenFile> a, b;
    std::string error_a, error_b;
    std::thread t1([&] { error_a = error_of([&] { a = write_document(small, dir + "/out.glb"); }); });
    std::thread t2([&] { error_b = error_of([&] { b = write_document(large, dir + "/out.glb"); }); });
    t1.join();
    t2.join();
    ASSERT_EQ(error_a, "");
    ASSERT_EQ(error_b, "");
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(a[0].bytes, small_bytes.size());
    EXPECT_EQ(b[0].bytes, large_bytes.size());
    const std::string out = slurp(dir + "/out.glb");
    ASSERT_TRUE(out == small_bytes || out == large_bytes) << "trial " << trial << ": " << out.size() << " bytes";
  }
  EXPECT_EQ(temporaries_in(dir), 0u);
}

// A missing output folder: the message names the output, not a temporary.
TEST(Files, MissingOutputFolderNamesTheOutput) {
  const std::string dir = scratch_dir("nofolder");
  const std::string m = error_of([&] { write_document(make_sequence_document(wave_grid(3, 4)), dir + "/no/out.glb"); });
  EXPECT_NE(m.find(dir + "/no/out.glb"), std::string::npos) << m;
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
  EXPECT_EQ(m.find("strata-tmp"), std::string::npos) << m;
}

// What a SIGINT/SIGTERM handler does: every live temporary is removed.
TEST(Files, LiveTemporariesAreRemovedForASignalHandler) {
  const std::string dir = scratch_dir("signal");
  OutputFiles out;
  out.write(dir + "/a.glb", {std::string("A")});
  out.write(dir + "/b.bin", {std::string("B")});
  EXPECT_EQ(temporaries_in(dir), 2u);
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name.rfind(".a.glb.strata-tmp-", 0) == 0 || name.rfind(".b.bin.strata-tmp-", 0) == 0) << name;
  }
  remove_live_temporaries();
  EXPECT_EQ(temporaries_in(dir), 0u);
  EXPECT_THROW(out.commit(), Error);  // nothing left to rename: an Error, not a silent success
  EXPECT_FALSE(fs::exists(dir + "/a.glb"));
}

// Reading: a directory or FIFO as the input path, a FIFO or directory as a buffer: clear Errors,
// and never a hang (run in a child that an alarm kills: exit 0 = the expected Error).
TEST(Files, DirectoriesAndFifosAreNotRead) {
  const std::string dir = scratch_dir("special");
  EXPECT_NE(error_of([&] { read_document(dir); }).find("is a directory"), std::string::npos);
  ASSERT_EQ(::mkfifo((dir + "/pipe.glb").c_str(), 0600), 0);
  EXPECT_EQ(in_child([&] { return expect_error_code([&] { read_document(dir + "/pipe.glb"); }, "not a regular file"); }), 0);
  const std::string gltf = write_gltf_with_bin(dir);
  json j = json::parse(slurp(gltf));
  ASSERT_EQ(::mkfifo((dir + "/pipe.bin").c_str(), 0600), 0);
  j["buffers"][0]["uri"] = "pipe.bin";
  spit(dir + "/fifo.gltf", j.dump());
  EXPECT_EQ(in_child([&] { return expect_error_code([&] { read_document(dir + "/fifo.gltf"); }, "not a regular file"); }), 0);
  fs::create_directory(dir + "/sub.bin");
  j["buffers"][0]["uri"] = "sub.bin";
  spit(dir + "/dir.gltf", j.dump());
  EXPECT_NE(error_of([&] { read_document(dir + "/dir.gltf"); }).find("is a directory"), std::string::npos);
  // An image that is a FIFO, embedded into a GLB.
  j["buffers"][0]["uri"] = "a.bin";
  j["images"] = json::array({{{"uri", "pipe.png"}}});
  ASSERT_EQ(::mkfifo((dir + "/pipe.png").c_str(), 0600), 0);
  spit(dir + "/image.gltf", j.dump());
  EXPECT_EQ(in_child([&] {
              return expect_error_code([&] { write_document(read_document(dir + "/image.gltf"), dir + "/o.glb"); },
                                       "not a regular file");
            }),
            0);
  EXPECT_FALSE(fs::exists(dir + "/o.glb"));
}

// A text file named .glb: "not a GLB file", not a JSON parse error. A JSON glTF named .glb is
// still read (glTF readers go by the content).
TEST(Files, TextNamedGlbIsNotAGlb) {
  const std::string dir = scratch_dir("text");
  spit(dir + "/t.glb", "hello, this is text\n");
  EXPECT_NE(error_of([&] { read_document(dir + "/t.glb"); }).find("not a GLB file (no glTF magic)"), std::string::npos);
  write_document(make_sequence_document(wave_grid(3, 4)), dir + "/j.gltf", [] {
    WriteOptions o;
    o.embed_buffers = true;
    return o;
  }());
  fs::copy_file(dir + "/j.gltf", dir + "/j.glb");
  EXPECT_EQ(read_document(dir + "/j.glb").json["meshes"].size(), 1u);
}

// Symbolic links in the document's folder: to a file inside it, read; to a file outside it (the
// system's password file in the issue), refused for buffers and for images (a GLB embeds them).
TEST(Files, SymlinksOutOfTheFolderAreRefused) {
  const std::string root = scratch_dir("links");
  const std::string dir = root + "/doc";
  fs::create_directories(dir);
  spit(root + "/secret.png", "SECRET");
  const std::string gltf = write_gltf_with_bin(dir);
  json j = json::parse(slurp(gltf));
  fs::create_symlink(root + "/secret.png", dir + "/outside.png");
  fs::create_symlink("a.bin", dir + "/inside.bin");
  fs::create_directory(dir + "/textures");
  spit(dir + "/textures/real.png", "INSIDE");
  fs::create_symlink("textures/real.png", dir + "/inside.png");
  fs::create_symlink(root, dir + "/up");  // a folder link that leads out
  j["buffers"][0]["uri"] = "inside.bin";
  j["images"] = json::array({{{"uri", "inside.png"}}});
  spit(dir + "/ok.gltf", j.dump());
  const std::vector<WrittenFile> written = write_document(read_document(dir + "/ok.gltf"), root + "/ok.glb");
  EXPECT_NE(slurp(root + "/ok.glb").find("INSIDE"), std::string::npos);
  EXPECT_EQ(written.size(), 1u);
  for (const std::string image : {"outside.png", "up/secret.png"}) {
    j["images"] = json::array({{{"uri", image}}});
    spit(dir + "/bad.gltf", j.dump());
    const Document doc = read_document(dir + "/bad.gltf");  // images are not read on read
    const std::string m = error_of([&] { write_document(doc, root + "/bad.glb"); });
    EXPECT_NE(m.find("outside the document's folder"), std::string::npos) << image << ": " << m;
    EXPECT_FALSE(fs::exists(root + "/bad.glb"));
    const std::string copied = error_of([&] { write_document(doc, root + "/bad.gltf"); });
    EXPECT_NE(copied.find("outside the document's folder"), std::string::npos) << image << ": " << copied;
  }
  j.erase("images");
  fs::create_symlink(root + "/secret.png", dir + "/outside.bin");
  j["buffers"][0]["uri"] = "outside.bin";
  spit(dir + "/bad.gltf", j.dump());
  EXPECT_NE(error_of([&] { read_document(dir + "/bad.gltf"); }).find("outside the document's folder"), std::string::npos);
  EXPECT_EQ(temporaries_in(root), 0u);
}

// The document records what it was read from, which write_document protects and encode reports.
TEST(Files, DocumentRecordsItsSources) {
  const std::string dir = scratch_dir("sources");
  const std::string gltf = write_gltf_with_bin(dir);
  const Document doc = read_document(gltf);
  ASSERT_EQ(doc.sources.size(), 2u);
  EXPECT_EQ(doc.sources[0].path, gltf);
  EXPECT_EQ(doc.sources[0].bytes, fs::file_size(gltf));
  EXPECT_EQ(doc.sources[1].bytes, fs::file_size(dir + "/a.bin"));
  EXPECT_EQ(total_bytes(doc.sources), fs::file_size(gltf) + fs::file_size(dir + "/a.bin"));
  const std::vector<WrittenFile> written = write_document(doc, dir + "/copy.gltf");
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[0].path, dir + "/copy.bin");
  EXPECT_EQ(written[1].path, dir + "/copy.gltf");
  EXPECT_EQ(written[1].bytes, fs::file_size(dir + "/copy.gltf"));
}

}  // namespace
}  // namespace strata::gltf
