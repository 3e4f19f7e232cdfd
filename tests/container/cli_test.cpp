// strata encode / decode / info / compare on compressed files, run as a user runs them (skips
// when the CLI is not built): summary line, --json, --max-layer, one clear error line on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.h"

namespace {

using strata::test::ContainerCli;
using strata::test::Result;
namespace fs = std::filesystem;

const std::string kSample = STRATA_SOURCE_DIR "/samples/components.glb";

TEST_F(ContainerCli, EncodeDecodeInfoCompare) {
  Result e = run("encode " + kSample + " -o " + path("c.glb") + " -q 11");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("bpvf"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("KG"), std::string::npos) << e.out;
  EXPECT_FALSE(fs::exists(path("c.glb.strata-tmp")));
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
  EXPECT_LE(j["max_abs"].get<double>(), j["error_bound"].get<double>() * (1 + 1e-6));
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
  auto slurp = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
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
  static const std::regex option(R"(^  (-[^ ]+) ((INT|UINT|FLOAT|TEXT)[^ ]*( in \[[^\]]*\])?[^ ]*))");
  std::map<std::string, std::string> defaults;
  std::istringstream lines(help);
  std::smatch m;
  for (std::string line; std::getline(lines, line);) {
    if (!std::regex_search(line, m, option)) continue;
    const std::string type = m[2];
    const size_t eq = type.rfind('=');
    defaults[m[1]] = eq == std::string::npos ? "" : type.substr(eq + 1);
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

}  // namespace
