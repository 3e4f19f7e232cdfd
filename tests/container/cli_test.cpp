// strata encode / decode / info / compare on compressed files, run as a user runs them (skips
// when the CLI is not built): summary line, --json, --max-layer, one clear error line on bad input.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.h"
#include "gltf/accessor.h"
#include "gltf/document.h"

namespace {

using strata::test::ContainerCli;
using strata::test::Result;
using strata::test::kStrata;
namespace fs = std::filesystem;

const std::string kSample = STRATA_SOURCE_DIR "/samples/components.glb";

TEST_F(ContainerCli, EncodeDecodeInfoCompare) {
  Result e = run("encode " + kSample + " -o " + path("c.glb") + " -q 11");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("bpvf"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("KG"), std::string::npos) << e.out;
  EXPECT_EQ(temporaries(), 0u);
  Result d = run("decode " + path("c.glb") + " -o " + path("d.glb"));
  ASSERT_EQ(d.code, 0) << d.err;
  Result i = run("info " + path("c.glb"));
  ASSERT_EQ(i.code, 0) << i.err;
  EXPECT_NE(i.out.find("STRATA_morph_compression"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("layers"), std::string::npos);
  Result c = run("compare --json " + kSample + " " + path("c.glb"));
  ASSERT_EQ(c.code, 0) << c.err;
  nlohmann::json total;
  std::istringstream lines(c.out);
  for (std::string line; std::getline(lines, line);) total = nlohmann::json::parse(line);
  EXPECT_GT(total["kg"].get<double>(), 0);
  EXPECT_LT(total["kg"].get<double>(), 1);
  Result c2 = run("compare --json " + kSample + " " + path("d.glb"));
  ASSERT_EQ(c2.code, 0) << c2.err;
}

TEST_F(ContainerCli, InfoReportsTheBytesInTheFile) {
  Result e = run("encode " + kSample + " -o " + path("c.glb") + " --json");
  ASSERT_EQ(e.code, 0) << e.err;
  nlohmann::json enc = nlohmann::json::parse(e.out);
  const nlohmann::json& ep = enc["primitives"][0];
  Result i = run("info --json " + path("c.glb"));
  ASSERT_EQ(i.code, 0) << i.err;
  std::istringstream lines(i.out);
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  nlohmann::json file = nlohmann::json::parse(first), p = nlohmann::json::parse(second);
  // The Draco bufferView and the stream as written, not the accessors the reader decoded them into.
  EXPECT_EQ(p["bytes"]["draco"], ep["draco_bytes"]) << second;
  EXPECT_EQ(p["bytes"]["draco_coding"], ep["draco_coding"]) << second;
  uint64_t stream = ep["header_bytes"].get<uint64_t>();
  for (const auto& b : ep["layer_bytes"]) stream += b.get<uint64_t>();
  EXPECT_EQ(p["bytes"]["stream"].get<uint64_t>(), stream);
  EXPECT_FALSE(p["bytes"].contains("indices"));
  EXPECT_LE(file["buffers"][0]["bytes"].get<uint64_t>(), file["bytes"].get<uint64_t>());
  Result t = run("info " + path("c.glb"));
  EXPECT_NE(t.out.find("Draco " + std::to_string(ep["draco_bytes"].get<uint64_t>()) + " B"), std::string::npos) << t.out;
}

TEST_F(ContainerCli, JsonSummaryAndMaxLayer) {
  Result e = run("encode " + kSample + " -o " + path("c.gltf") + " --layers 3 --order lbpc --keyframe 10 --json");
  ASSERT_EQ(e.code, 0) << e.err;
  nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["primitives"][0]["layers"], 3);
  EXPECT_LE(j["max_abs"].get<double>(), j["error_bound"].get<double>());
  EXPECT_TRUE(fs::exists(path("c.bin")));
  Result d = run("decode " + path("c.gltf") + " -o " + path("lod.glb") + " --max-layer 2 --no-normals");
  ASSERT_EQ(d.code, 0) << d.err;
  Result i = run("info --json " + path("lod.glb"));
  ASSERT_EQ(i.code, 0) << i.err;
  std::istringstream lines(i.out);
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  nlohmann::json p = nlohmann::json::parse(second);
  EXPECT_LT(p["vertices"].get<int>(), j["primitives"][0]["vertices"].get<int>());
}

TEST_F(ContainerCli, BadInputGetsOneErrorLine) {
  std::ofstream(path("junk.glb")) << "not a gltf file";
  for (const std::string& args :
       {"encode " + path("junk.glb") + " -o " + path("o.glb"), "encode " + path("missing.glb") + " -o " + path("o.glb"),
        "decode " + kSample + " -o " + path("o.glb"), "decode " + path("junk.glb") + " -o " + path("o.glb"),
        "encode " + kSample + " -o " + path("o.glb") + " --error 0.1 --step 0.01"}) {
    Result r = run(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 3) << r.err;  // CLI11 usage errors add a hint line
    EXPECT_FALSE(fs::exists(path("o.glb"))) << args;
  }
}

// `strata decode` of a downloaded .gltf: an image URI outside the file's folder ("..", absolute)
// is refused with one error line and no output, instead of the file being embedded in the GLB;
// an image beside the file is embedded.
TEST_F(ContainerCli, DecodeDoesNotEmbedFilesOutsideTheInputFolder) {
  fs::create_directories(path("in"));
  ASSERT_EQ(run("encode " + kSample + " -o " + path("in/c.gltf") + " -q 11").code, 0);
  std::ofstream(path("secret.png"), std::ios::binary) << "SECRET-OUTSIDE";
  std::ofstream(path("in/tex.png"), std::ios::binary) << "TEXTURE-BESIDE";
  const nlohmann::json original = nlohmann::json::parse(slurp(path("in/c.gltf")));
  for (const std::string& uri : {std::string("../secret.png"), path("secret.png"), std::string("tex.png")}) {
    nlohmann::json j = original;
    j["images"] = nlohmann::json::array({{{"uri", uri}}});
    std::ofstream(path("in/c.gltf")) << j.dump();
    fs::remove(path("o.glb"));
    Result r = run("decode " + path("in/c.gltf") + " -o " + path("o.glb"));
    if (uri == "tex.png") {
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_NE(slurp(path("o.glb")).find("TEXTURE-BESIDE"), std::string::npos);
      continue;
    }
    EXPECT_NE(r.code, 0) << uri;
    EXPECT_NE(r.err.find("images[0]"), std::string::npos) << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(path("o.glb"))) << uri;
  }
}

// --max-layer beyond the file's layers is refused with the layer count, instead of decoding
// every layer as if it had been asked for.
TEST_F(ContainerCli, DecodeRefusesMaxLayerBeyondTheFilesLayers) {
  ASSERT_EQ(run("encode " + kSample + " -o " + path("c.glb") + " --layers 3").code, 0);
  Result r = run("decode " + path("c.glb") + " -o " + path("d.glb") + " --max-layer 20");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--max-layer 20"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 layers"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(path("d.glb")));
  EXPECT_EQ(run("decode " + path("c.glb") + " -o " + path("d.glb") + " --max-layer 3").code, 0);
}

// A file strata compressed: layers and export decode it in memory and run on the decoded
// animation; bench, which measures the codec against the original, refuses and says to decode it.
TEST_F(ContainerCli, CommandsOnACompressedFile) {
  ASSERT_EQ(run("encode " + kSample + " -o " + path("c.glb") + " --layers 3").code, 0);
  Result plain = run("layers --json " + kSample), compressed = run("layers --json " + path("c.glb") + " --layers 3");
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(compressed.code, 0) << compressed.err;
  const nlohmann::json p = nlohmann::json::parse(plain.out.substr(0, plain.out.find('\n')));
  const nlohmann::json c = nlohmann::json::parse(compressed.out.substr(0, compressed.out.find('\n')));
  EXPECT_EQ(c["vertex_count"], p["vertex_count"]);
  EXPECT_EQ(c["layer_count"], 3);
  Result lod = run("layers " + path("c.glb") + " --layers 3 --lod 2 -o " + path("lod.glb"));
  EXPECT_EQ(lod.code, 0) << lod.err;

  Result e = run("export --json " + path("c.glb") + " -o " + path("frames"));
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["vertices"], p["vertex_count"]);
  EXPECT_GT(ej["frames"].get<int>(), 1);
  EXPECT_TRUE(fs::exists(path("frames/frame_0000.obj")));

  Result b = run("bench " + path("c.glb"));
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.err.find("strata decode"), std::string::npos) << b.err;
  EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
}

// "--order TEXT:{lopc,lbpc,hier}=hier" -> {"--order", "hier"}: every option of a --help that
// takes a value, with the default it shows ("" when it shows none).
std::map<std::string, std::string> help_defaults(const std::string& help) {
  // Parsed by hand: std::regex trips GCC 12's -Wmaybe-uninitialized in the sanitized build.
  std::map<std::string, std::string> defaults;
  std::istringstream lines(help);
  for (std::string line; std::getline(lines, line);) {
    if (line.compare(0, 3, "  -") != 0) continue;
    const size_t name_end = line.find(' ', 2);
    if (name_end == std::string::npos) continue;
    const std::string name = line.substr(2, name_end - 2);
    const size_t type_begin = name_end + 1;
    bool typed = false;
    for (const char* t : {"INT", "UINT", "FLOAT", "TEXT"}) typed = typed || line.compare(type_begin, std::strlen(t), t) == 0;
    if (!typed) continue;
    // TYPE[...] [" in [a - b]"][...]: up to the first space outside a range's brackets.
    size_t end = type_begin;
    while (end < line.size()) {
      if (line.compare(end, 5, " in [") == 0) {
        const size_t close = line.find(']', end);
        end = close == std::string::npos ? line.size() : close + 1;
      } else if (line[end] == ' ') {
        break;
      } else {
        ++end;
      }
    }
    const std::string type = line.substr(type_begin, end - type_begin);
    const size_t eq = type.rfind('=');
    defaults[name] = eq == std::string::npos ? "" : type.substr(eq + 1);
  }
  return defaults;
}

// --help shows the default of every option that takes a value (but required ones and -o of
// layers, which has none); bench runs the codec with encode's defaults and takes --error like
// encode (the same step search: same step and KG on this file).
TEST_F(ContainerCli, HelpShowsDefaultsAndBenchRunsEncodesDefaults) {
  std::map<std::string, std::map<std::string, std::string>> defaults;
  for (const std::string command : {"encode", "decode", "bench", "layers", "export", "import", "info", "compare"}) {
    Result r = run(command + " --help");
    ASSERT_EQ(r.code, 0) << command;
    defaults[command] = help_defaults(r.out);
    EXPECT_FALSE(defaults[command].empty()) << command << ": no option with a value found in\n" << r.out;
    for (const auto& [name, value] : defaults[command]) {
      if (name == "-o,--output") continue;  // required, or (layers) no default
      EXPECT_FALSE(value.empty()) << command << " " << name << "\n" << r.out;
    }
  }
  for (const auto& [name, value] : defaults["bench"]) {
    if (defaults["encode"].count(name)) {
      EXPECT_EQ(value, defaults["encode"][name]) << name;
    }
  }
  EXPECT_EQ(defaults["encode"]["-q,--bits"], "12");
  EXPECT_EQ(defaults["bench"]["--order"], "hier");

  Result b = run("bench --json --repeat 1 " + kSample);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["order"], "hier");
  Result e = run("encode --json --error 0.05 " + kSample + " -o " + path("c.glb"));
  ASSERT_EQ(e.code, 0) << e.err;
  b = run("bench --json --repeat 1 --error 0.05 " + kSample);
  ASSERT_EQ(b.code, 0) << b.err;
  const nlohmann::json bench = nlohmann::json::parse(b.out), encode = nlohmann::json::parse(e.out)["primitives"][0];
  EXPECT_LE(bench["kg"].get<double>(), 0.05);
  EXPECT_GT(bench["kg"].get<double>(), 0.04);
  EXPECT_GT(bench["search_runs"].get<int>(), 0);
  EXPECT_EQ(bench["step"], encode["step"]);
  EXPECT_NE(run("bench --error 0.05 -q 10 " + kSample).code, 0);
}

// The step the user sets is the step every tool reports (encode --json and -v, info, decode,
// bench), and the error bound is half of it before binary32 rounding.
TEST_F(ContainerCli, StepMeansTheSameEverywhere) {
  const double step = 0.000562;
  Result e = run("encode --json --step 0.000562 " + kSample + " -o " + path("c.glb"));
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json encoded = nlohmann::json::parse(e.out);
  for (const auto& p : encoded["primitives"]) {
    EXPECT_DOUBLE_EQ(p["step"].get<double>(), step);
    EXPECT_GE(p["error_bound"].get<double>(), step / 2);
    EXPECT_LE(p["max_abs"].get<double>(), p["error_bound"].get<double>());
  }
  Result v = run("encode -v --step 0.000562 " + kSample + " -o " + path("v.glb"));
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("step 0.000562,"), std::string::npos) << v.out;
  Result i = run("info --json " + path("c.glb"));
  ASSERT_EQ(i.code, 0) << i.err;
  size_t compressed = 0;  // info --json: a line for the file, then one per primitive
  std::istringstream lines(i.out);
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json p = nlohmann::json::parse(line);
    if (!p.contains("compression")) continue;
    ++compressed;
    EXPECT_DOUBLE_EQ(p["compression"]["step"].get<double>(), step);
    EXPECT_DOUBLE_EQ(p["compression"]["error_bound"].get<double>(), step / 2);
  }
  EXPECT_EQ(compressed, encoded["primitives"].size());
  Result d = run("decode --json " + path("c.glb") + " -o " + path("d.glb"));
  ASSERT_EQ(d.code, 0) << d.err;
  const nlohmann::json decoded = nlohmann::json::parse(d.out);  // kept: a loop over a temporary's member dangles
  for (const auto& p : decoded["primitives"]) EXPECT_DOUBLE_EQ(p["step"].get<double>(), step);
}

// decode says what it wrote: one line (input -> output, bytes of every file, vertices, frames,
// layers decoded, seconds), one JSON object with --json, a line per primitive with -v.
TEST_F(ContainerCli, DecodePrintsASummary) {
  ASSERT_EQ(run("encode " + kSample + " -o " + path("c.glb") + " --layers 3").code, 0);
  Result d = run("decode " + path("c.glb") + " -o " + path("d.gltf") + " --max-layer 2");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(std::count(d.out.begin(), d.out.end(), '\n'), 1) << d.out;
  EXPECT_NE(d.out.find(path("c.glb") + " -> " + path("d.gltf") + " + d.bin: "), std::string::npos) << d.out;
  EXPECT_NE(d.out.find(std::to_string(fs::file_size(path("d.gltf")) + fs::file_size(path("d.bin"))) + " bytes"),
            std::string::npos) << d.out;
  EXPECT_NE(d.out.find("40 frames"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("layers 1..2 of 3"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find(" s\n"), std::string::npos) << d.out;

  Result j = run("decode --json " + path("c.glb") + " -o " + path("e.glb"));
  ASSERT_EQ(j.code, 0) << j.err;
  const nlohmann::json s = nlohmann::json::parse(j.out);
  EXPECT_EQ(s["output_files"], nlohmann::json::array({path("e.glb")}));
  EXPECT_EQ(s["output_bytes"].get<uint64_t>(), fs::file_size(path("e.glb")));
  EXPECT_EQ(s["input_bytes"].get<uint64_t>(), fs::file_size(path("c.glb")));
  EXPECT_EQ(s["vertices"], 495);
  EXPECT_EQ(s["frames"], 40);
  EXPECT_EQ(s["primitives"][0]["layers"], 3);
  EXPECT_EQ(s["primitives"][0]["layers_decoded"], 3);
  EXPECT_GE(s["seconds"].get<double>(), 0);

  Result v = run("decode -v " + path("c.glb") + " -o " + path("f.glb") + " --max-layer 1");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("mesh 0 primitive 0: "), std::string::npos) << v.out;
  EXPECT_EQ(std::count(v.out.begin(), v.out.end(), '\n'), 2) << v.out;
}

// issue 18: the input given as the output in any spelling ("./", absolute, a symlink, a hard
// link) is refused by identity before anything is encoded, naming both paths; the input keeps
// its bytes. Same for decode.
TEST_F(ContainerCli, OutputThatIsTheInputIsRefused) {
  fs::copy_file(kSample, path("in.glb"));
  ASSERT_EQ(run("encode " + path("in.glb") + " -o " + path("c.glb")).code, 0);
  fs::create_symlink("in.glb", path("link.glb"));
  fs::create_hard_link(path("in.glb"), path("hard.glb"));
  fs::create_symlink("c.glb", path("clink.glb"));
  const std::string in = slurp(path("in.glb")), c = slurp(path("c.glb"));
  const std::string cwd_relative = fs::relative(path("in.glb")).string();
  for (const std::string& args :
       {"encode " + path("in.glb") + " -o " + dir_ + "/./in.glb", "encode " + cwd_relative + " -o ./" + cwd_relative,
        "encode " + path("in.glb") + " -o " + path("link.glb"), "encode " + path("in.glb") + " -o " + path("hard.glb"),
        "decode " + path("c.glb") + " -o " + dir_ + "/./c.glb", "decode " + path("c.glb") + " -o " + path("clink.glb")}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_NE(r.err.find("same file"), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_TRUE(slurp(path("in.glb")) == in) << "the input changed";
  EXPECT_TRUE(slurp(path("c.glb")) == c) << "the input changed";
  EXPECT_TRUE(fs::is_symlink(path("link.glb")));
  EXPECT_EQ(temporaries(), 0u);
}

// issue 15: a .gltf whose buffer is out.bin, encoded to out.gltf beside it: the sidecar out.bin
// would replace the input's buffer. Refused (exit 1, naming out.bin); the input keeps its md5.
TEST_F(ContainerCli, GltfWhoseBufferIsTheSidecarKeepsItsBytes) {
  ASSERT_EQ(run("encode " + kSample + " -o " + path("c.glb")).code, 0);
  ASSERT_EQ(run("decode " + path("c.glb") + " -o " + path("g.gltf")).code, 0);
  fs::rename(path("g.bin"), path("out.bin"));
  nlohmann::json j = nlohmann::json::parse(slurp(path("g.gltf")));
  j["buffers"][0]["uri"] = "out.bin";
  std::ofstream(path("g.gltf")) << j.dump();
  const std::string bin = slurp(path("out.bin"));
  Result r = run("encode " + path("g.gltf") + " -o " + path("out.gltf"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(path("out.bin")), std::string::npos) << r.err;
  EXPECT_TRUE(slurp(path("out.bin")) == bin) << "the input's out.bin changed";
  EXPECT_FALSE(fs::exists(path("out.gltf")));
  EXPECT_EQ(temporaries(), 0u);
  // Elsewhere the sidecar name is free: the encode works, and reports every file it wrote.
  fs::create_directories(path("o"));
  r = run("encode " + path("g.gltf") + " -o " + path("o/out.gltf") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["output_bytes"].get<uint64_t>(),
            fs::file_size(path("o/out.gltf")) + fs::file_size(path("o/out.bin")));
}

// issue 15 "Errors and manners": a directory as input says so (not std::bad_alloc), a text file
// named .glb is "not a GLB file", a missing output folder names the output (not the temporary),
// a FIFO as input or as a buffer is an error instead of a hang (`timeout` exits 124 on a hang).
TEST_F(ContainerCli, InputsThatAreNotGlbFilesAndMissingFolders) {
  fs::create_directories(path("folder.glb"));
  for (const std::string command : {"encode", "info", "decode", "bench", "export"}) {
    const std::string output = command == "info" || command == "bench" ? "" : " -o " + path("o.glb");
    Result r = run(command + " " + path("folder.glb") + output);
    EXPECT_EQ(r.code, 1) << command;
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << command << ": " << r.err;
  }
  std::ofstream(path("text.glb")) << "this is a text file\n";
  Result t = run("info " + path("text.glb"));
  EXPECT_EQ(t.code, 1);
  EXPECT_NE(t.err.find("not a GLB file (no glTF magic)"), std::string::npos) << t.err;
  Result m = run("encode " + kSample + " -o " + path("no/such/folder/o.glb"));
  EXPECT_EQ(m.code, 1);
  EXPECT_NE(m.err.find(path("no/such/folder/o.glb")), std::string::npos) << m.err;
  EXPECT_EQ(m.err.find("strata-tmp"), std::string::npos) << m.err;

  ASSERT_EQ(::mkfifo(path("pipe.glb").c_str(), 0600), 0);
  Result f = run("info " + path("pipe.glb"), "timeout 20 ");
  EXPECT_EQ(f.code, 1) << "124 = hung";
  EXPECT_NE(f.err.find("not a regular file"), std::string::npos) << f.err;
  ASSERT_EQ(run("encode " + kSample + " -o " + path("c.gltf")).code, 0);
  nlohmann::json j = nlohmann::json::parse(slurp(path("c.gltf")));
  ASSERT_EQ(::mkfifo(path("pipe.bin").c_str(), 0600), 0);
  j["buffers"][0]["uri"] = "pipe.bin";
  std::ofstream(path("fifo.gltf")) << j.dump();
  Result b = run("decode " + path("fifo.gltf") + " -o " + path("o.glb"), "timeout 20 ");
  EXPECT_EQ(b.code, 1) << "124 = hung";
  EXPECT_NE(b.err.find("not a regular file"), std::string::npos) << b.err;
}

// `strata ARGS...` started in the background, its stdout into `out_file`, stderr discarded.
pid_t spawn_strata(const std::vector<std::string>& args, const std::string& out_file) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), null = ::open("/dev/null", O_WRONLY);
    ::dup2(out, 1);
    ::dup2(null, 2);
    std::vector<char*> argv = {const_cast<char*>(kStrata.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(kStrata.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Watches `folder` for the first file created whose name holds `name_part` (an output's
// temporary) while `pid` runs. True when it appeared; false when the process ended first (its
// wait status in *status) or after a minute.
bool wait_for_file_created(const std::string& folder, const std::string& name_part, pid_t pid, int* status) {
  const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (watch < 0 || ::inotify_add_watch(watch, folder.c_str(), IN_CREATE) < 0) return false;
  bool created = false;
  for (int waited = 0; !created && waited < 60000; waited += 10) {
    pollfd event{watch, POLLIN, 0};
    alignas(inotify_event) char buffer[4096];
    const ssize_t n = ::poll(&event, 1, 10) > 0 ? ::read(watch, buffer, sizeof buffer) : 0;
    for (ssize_t at = 0; at < n;) {
      const auto* e = reinterpret_cast<const inotify_event*>(buffer + at);
      created = created || (e->len > 0 && std::string(e->name).find(name_part) != std::string::npos);
      at += ssize_t(sizeof(inotify_event) + e->len);
    }
    if (!created && ::waitpid(pid, status, WNOHANG) == pid) break;
  }
  ::close(watch);
  return created;
}

// The sample with a 24 MB embedded image: encoding it is quick, writing it is not, so a signal
// sent when the output's temporary appears lands while it is being written.
class SlowWrite : public ContainerCli {
 protected:
  void SetUp() override {
    ContainerCli::SetUp();
    if (IsSkipped()) return;
    strata::gltf::Document doc = strata::gltf::read_document(kSample);
    const std::vector<uint8_t> picture(24 << 20, 0x5a);
    const int view = strata::gltf::add_buffer_view(doc, picture.data(), picture.size(), 0);
    doc.json["images"] = nlohmann::json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
    strata::gltf::write_document(doc, path("big.glb"));
  }
};

// issue 18: SIGTERM while the output is written removes the temporary (the handler main.cpp
// installs) and strata still dies of the signal. (kill -9 cannot be handled: see the README.)
TEST_F(SlowWrite, SigtermWhileWritingLeavesNoTemporary) {
  fs::create_directories(path("out"));
  for (int attempt = 0; attempt < 5; ++attempt) {
    const pid_t pid = spawn_strata({"encode", path("big.glb"), "-o", path("out/c.glb")}, path("stdout.txt"));
    int status = 0;
    if (wait_for_file_created(path("out"), "c.glb", pid, &status)) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, &status, 0);
    }
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), SIGTERM);
      for (const auto& entry : fs::directory_iterator(path("out")))
        EXPECT_EQ(entry.path().filename().string().find("strata-tmp"), std::string::npos) << entry.path();
      if (!fs::exists(path("out/c.glb"))) return;
      // On a loaded machine the signal can land after the rename: then the output is complete.
      EXPECT_NO_THROW(strata::gltf::read_document(path("out/c.glb")));
      fs::remove(path("out/c.glb"));
      continue;
    }
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "strata encode failed";
    fs::remove(path("out/c.glb"));  // it finished writing before the signal arrived: again
  }
  GTEST_SKIP() << "strata finished writing before SIGTERM arrived, 5 times";  // no temporary was left either
}

// issue 18: two processes writing one output. The first is stopped (SIGSTOP) the moment its
// temporary exists; the second runs to the end; then the first goes on. Each must have written a
// complete file of its own and report its own bytes, neither fails for the other, and the output
// is the one renamed last (the first's), never a mix.
TEST_F(SlowWrite, TwoProcessesWritingOneOutput) {
  ASSERT_EQ(run("encode " + path("big.glb") + " -o " + path("coarse.glb") + " -q 8").code, 0);
  ASSERT_EQ(run("encode " + path("big.glb") + " -o " + path("fine.glb") + " -q 14").code, 0);
  const std::string coarse = slurp(path("coarse.glb")), fine = slurp(path("fine.glb"));
  for (int attempt = 0; attempt < 5; ++attempt) {
    fs::remove(path("out.glb"));
    const pid_t first =
        spawn_strata({"encode", "--json", path("big.glb"), "-o", path("out.glb"), "-q", "8"}, path("first.json"));
    int status = 0;
    ASSERT_TRUE(wait_for_file_created(dir_, "out.glb", first, &status)) << "no temporary appeared";
    ::kill(first, SIGSTOP);
    if (fs::exists(path("out.glb"))) {  // it got to its rename before the stop: again
      ::kill(first, SIGCONT);
      ::waitpid(first, &status, 0);
      continue;
    }
    const Result second = run("encode --json " + path("big.glb") + " -o " + path("out.glb") + " -q 14");
    ::kill(first, SIGCONT);
    ::waitpid(first, &status, 0);
    EXPECT_EQ(second.code, 0) << second.err;
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the first encode failed";
    EXPECT_EQ(nlohmann::json::parse(slurp(path("first.json")))["output_bytes"].get<uint64_t>(), coarse.size());
    EXPECT_EQ(nlohmann::json::parse(second.out)["output_bytes"].get<uint64_t>(), fine.size());
    EXPECT_TRUE(slurp(path("out.glb")) == coarse) << "the output is not the first's file";
    EXPECT_EQ(temporaries(), 0u);
    return;
  }
  GTEST_SKIP() << "the first encode finished writing before it could be stopped, 5 times";
}

}  // namespace
