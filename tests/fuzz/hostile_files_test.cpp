// Hostile glTF files built in the test from a sample (issue 18): an index out of range, JSON
// nested 10^5 levels, memory claims whose sum (not each part) exceeds the cap, and one stream
// repeated in 200 primitives. Each must end in a clean Error (or be passed through), never a
// crash, and the CLI runs them as a child under an address-space limit (ulimit -v), so growing
// towards the claimed memory fails the test instead of taking the machine's.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "../determinism/tool_runner.h"
#include "allocation_limit.h"
#include "error_of.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "strata/strata_c.h"
#include "synth/synth.h"

using namespace strata;
using nlohmann::json;

namespace {

const std::string kCloth = STRATA_SOURCE_DIR "/samples/cloth.glb";

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

// A GLB of exactly this JSON text and BIN chunk (no repack, so hostile JSON stays as it is).
std::vector<uint8_t> glb(std::string text, std::vector<uint8_t> bin) {
  text.resize((text.size() + 3) / 4 * 4, ' ');
  bin.resize((bin.size() + 3) / 4 * 4, 0);
  std::vector<uint8_t> out;
  put_u32(out, 0x46546C67);
  put_u32(out, 2);
  put_u32(out, uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  put_u32(out, uint32_t(text.size()));
  put_u32(out, 0x4E4F534A);
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    put_u32(out, uint32_t(bin.size()));
    put_u32(out, 0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

std::vector<uint8_t> glb(const gltf::Document& doc) { return glb(doc.json.dump(), doc.buffers.at(0)); }

std::string write(const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::string path = strata_test::build_path("test-scratch/hostile/") + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return path;
}

// AddressSanitizer reserves terabytes of shadow address space at start, so a sanitized CLI cannot
// run under ulimit -v at all: in that build (scripts/test-sanitize.sh) the children run unlimited
// and these tests check errors and sanitizer reports, the release build checks the memory.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSpaceLimited = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSpaceLimited = false;
#else
constexpr bool kAddressSpaceLimited = true;
#endif
#else
constexpr bool kAddressSpaceLimited = true;
#endif

// The CLI as a child limited to `mib` MiB of address space; the output and how long it took.
struct Limited {
  strata_test::RunResult run;
  double seconds = 0;
};
Limited run_cli(const std::string& args, uint64_t mib) {
  const std::string cli = strata_test::build_path("bin/strata");
  auto t0 = std::chrono::steady_clock::now();
  Limited l;
  l.run = strata_test::run(kAddressSpaceLimited ? "ulimit -v " + std::to_string(mib << 10) + "; " + cli + " " + args
                                                : cli + " " + args);
  l.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return l;
}

// cloth.glb compressed, as read back (the reader's document, Draco decoded) and as bytes.
std::vector<uint8_t> compressed_cloth() {
  container::EncodeResult r = container::encode_document(gltf::read_document(kCloth), container::ContainerOptions{});
  const std::string path = strata_test::build_path("test-scratch/hostile/cloth-c.glb");
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  gltf::write_document(r.document, path, container::write_options());
  return strata_test::read_bytes(path);
}

// The JSON and BIN chunk of a GLB file as stored.
std::pair<json, std::vector<uint8_t>> split(const std::vector<uint8_t>& file) {
  uint32_t json_length = 0, bin_length = 0;
  std::memcpy(&json_length, file.data() + 12, 4);
  std::memcpy(&bin_length, file.data() + 20 + json_length, 4);
  const uint8_t* bin = file.data() + 28 + json_length;
  return {json::parse(file.begin() + 20, file.begin() + 20 + json_length), std::vector<uint8_t>(bin, bin + bin_length)};
}

}  // namespace

// nodes[0].mesh out of range (2^40: SIGSEGV; meshes.size(): a silent out-of-bounds read in the
// weights compaction): the channel leads nowhere, so encode passes it through untouched.
TEST(HostileFiles, NodeMeshIndexOutOfRange) {
  gltf::Document doc = gltf::read_document(kCloth);
  for (uint64_t mesh : {uint64_t(1) << 40, uint64_t(doc.json["meshes"].size())}) {
    doc.json["nodes"][0]["mesh"] = mesh;
    const std::string in = write("mesh-index.glb", glb(doc));
    Limited l = run_cli("encode " + in + " -o " + in + ".out.glb", 1024);
    EXPECT_EQ(l.run.status, 0) << mesh << ": " << l.run.output;
  }
}

// Indices strata needs are an Error naming the member; a huge one is not truncated into range.
TEST(HostileFiles, TargetIndexOutOfRangeIsAnError) {
  gltf::Document doc = gltf::read_document(kCloth);
  doc.json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = (uint64_t(1) << 32) + 1;
  std::string message = error_of([&] { container::encode_document(doc, {}); });
  EXPECT_NE(message.find("targets[0].POSITION: index 4294967297 out of range"), std::string::npos) << message;
}

// 10^5 nested arrays in extras: refused at parse time by every command (was: stack overflow in the
// recursive copy of the JSON). Nesting within the limit still reads.
TEST(HostileFiles, DeepJsonIsRefusedAtParseTime) {
  const std::vector<uint8_t> compressed = compressed_cloth();
  auto [root, bin] = split(compressed);
  root["extras"] = "DEEP";
  auto nested = [&](size_t depth) {
    std::string text = root.dump();
    return glb(text.replace(text.find("\"DEEP\""), 6, std::string(depth, '[') + std::string(depth, ']')), bin);
  };
  const std::string deep = write("deep.glb", nested(100000));
  for (const std::string& args : {"info " + deep, "decode " + deep + " -o " + deep + ".out.glb", "compare " + deep + " " + deep}) {
    Limited l = run_cli(args, 1024);
    EXPECT_EQ(l.run.status, 1) << args << ": " << l.run.output;
    EXPECT_NE(l.run.output.find("JSON nested deeper than 512 levels"), std::string::npos) << l.run.output;
  }
  gltf::Document plain = gltf::read_document(kCloth);
  plain.json["extras"] = "DEEP";
  std::string text = plain.json.dump();
  const std::string deep_plain =
      write("deep-plain.glb", glb(text.replace(text.find("\"DEEP\""), 6, std::string(100000, '[') + std::string(100000, ']')),
                                  plain.buffers[0]));
  Limited l = run_cli("encode " + deep_plain + " -o " + deep_plain + ".out.glb", 1024);
  EXPECT_EQ(l.run.status, 1) << l.run.output;
  EXPECT_NE(l.run.output.find("JSON nested deeper than 512 levels"), std::string::npos) << l.run.output;

  const std::string fine = write("nested-500.glb", nested(500));
  EXPECT_EQ(run_cli("info " + fine, 1024).run.status, 0);
}

// 1000 EXT_meshopt_compression fallback buffers of 1.6 MB each (each within the per-buffer bound)
// in a 110 KB file: their sum is refused against --max-memory 64 before it is allocated.
TEST(HostileFiles, FallbackBuffersCountTogether) {
  auto [root, bin] = split(compressed_cloth());
  root["extensionsUsed"].push_back("EXT_meshopt_compression");
  for (int i = 0; i < 1000; ++i)
    root["buffers"].push_back({{"byteLength", 1600000}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  const std::vector<uint8_t> bytes = glb(root.dump(), bin);
  const std::string path = write("fallbacks.glb", bytes);
  Limited l = run_cli("decode " + path + " -o " + path + ".out.glb --max-memory 64", 300);
  EXPECT_EQ(l.run.status, 1) << l.run.output;
  EXPECT_NE(l.run.output.find("memory cap"), std::string::npos) << l.run.output;
  EXPECT_NE(l.run.output.find("cap 64 MiB"), std::string::npos) << l.run.output;
  std::string message = error_of([&] { gltf::parse_document(bytes.data(), bytes.size(), "", "f.glb", false, 64 << 20); });
  EXPECT_NE(message.find("memory cap"), std::string::npos) << message;
  char error[256] = "";
  EXPECT_EQ(strata_open_with_limit(bytes.data(), bytes.size(), nullptr, nullptr, 64 << 20, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("memory cap"), std::string::npos) << error;
}

// 10^5 morph targets all naming one accessor (a 1.7 MB file; 347 MB of frames, several times that
// to encode): encode refuses before materialising the frames, naming --max-memory, and quickly.
TEST(HostileFiles, ManyTargetsOnOneAccessorAreRefusedBeforeTheFrames) {
  gltf::Document doc = gltf::read_document(kCloth);
  json& prim = doc.json["meshes"][0]["primitives"][0];
  const json target = prim["targets"][0];
  prim["targets"] = json::array();
  for (int i = 0; i < 100000; ++i) prim["targets"].push_back(target);
  doc.json["meshes"][0].erase("weights");
  doc.json["meshes"][0].erase("extras");
  const std::string path = write("targets.glb", glb(doc));
  Limited l = run_cli("encode " + path + " -o " + path + ".out.glb", 700);
  EXPECT_EQ(l.run.status, 1) << l.run.output;
  EXPECT_NE(l.run.output.find("memory cap"), std::string::npos) << l.run.output;
  EXPECT_NE(l.run.output.find("--max-memory"), std::string::npos) << l.run.output;
  EXPECT_LT(l.seconds, 10);
  std::string message = error_of([&] { gltf::extract_sequences(doc, 64 << 20); });
  EXPECT_NE(message.find("memory cap"), std::string::npos) << message;
}

// One compressed primitive repeated 200 times: the streams share their bytes, which the readers
// refuse (each stream is decoded once per file, so the work is bounded by the file's bytes), in
// the CLI, the container and the loader alike, without first decoding every copy.
TEST(HostileFiles, RepeatedStreamIsRefusedUpFront) {
  auto [root, bin] = split(compressed_cloth());
  json& primitives = root["meshes"][0]["primitives"];
  const json prim = primitives[0];
  for (int i = 1; i < 200; ++i) primitives.push_back(prim);
  const std::vector<uint8_t> bytes = glb(root.dump(), bin);
  const std::string path = write("repeated.glb", bytes);
  for (const std::string& command : {"info " + path, "decode " + path + " -o " + path + ".out.glb"}) {
    Limited l = run_cli(command, 400);
    EXPECT_EQ(l.run.status, 1) << l.run.output;
    EXPECT_NE(l.run.output.find("share bytes"), std::string::npos) << l.run.output;
    EXPECT_LT(l.seconds, 10);
  }
  char error[256] = "";
  EXPECT_EQ(strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("share bytes"), std::string::npos) << error;
}

// Two primitives whose decodes fit the cap one at a time but not together: the cap is the file's,
// and the refusal comes before either is decoded.
TEST(HostileFiles, DecodeCapCoversAllPrimitives) {
  const MeshSequence s = synth::cloth_sheet(16, 200);
  gltf::Document doc = gltf::make_sequence_document(s);
  // A second primitive with the same accessors: its own stream once encoded.
  json& primitives = doc.json["meshes"][0]["primitives"];
  primitives.push_back(primitives[0]);
  container::EncodeResult r = container::encode_document(doc, container::ContainerOptions{});
  ASSERT_EQ(r.primitives.size(), 2u);
  const std::string path = strata_test::build_path("test-scratch/hostile/two.glb");
  gltf::write_document(r.document, path, container::write_options());
  const gltf::Document compressed = gltf::read_document(path);
  const uint64_t frames = uint64_t(s.positions.size()) * 4;
  container::DecodeOptions o;
  o.normals = false;
  o.max_memory = 7 * frames / 2;  // one primitive's frames, targets and their growth fit; two do not
  largest_allocation = 0;
  std::string message = error_of([&] { container::decode_document(compressed, o); });
  EXPECT_NE(message.find("memory cap"), std::string::npos) << message;
  EXPECT_LT(largest_allocation.load(), size_t(frames / 2));  // no primitive's frames were made
  o.max_memory = 8 * frames;
  EXPECT_NO_THROW(container::decode_document(compressed, o));
}
