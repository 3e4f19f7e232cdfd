// The browser side (web/): the WebAssembly build of the decoder must decode every stream to the
// same bytes as this native build, in node and in Chromium.
//
// The native side writes each case into a scratch directory: the connectivity, the stream (or a
// prefix of its layers, or a corrupted copy) and what the native decoder made of it (the frames,
// or its error message). tests/web/node_equivalence.mjs then decodes the same bytes with the
// WASM module in node and requires identical bytes / the identical error; tests/web/browser_test.mjs
// does the same in headless Chromium through the viewer page. Both also time the decode, as does
// this file, so the test output reports vertex-frames/s for native, node and Chromium.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../container/authored_normals.h"
#include "codec/codec.h"
#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/gltf.h"
#include "gltf/sequence.h"
#include "layers/layers.h"
#include "synth/synth.h"
#include "wasm/strata_wasm.h"

namespace {

using namespace strata;

struct RunResult {
  int status = -1;
  std::string output;
};

RunResult run(const std::string& command) {
  RunResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), p)) > 0) r.output.append(buffer, n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

bool has_program(const std::string& name) { return run("command -v " + name + " >/dev/null").status == 0; }

std::string source(const std::string& path) { return std::string(STRATA_SOURCE_DIR) + "/" + path; }

void write_file(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), std::streamsize(size));
  ASSERT_TRUE(bool(out)) << "cannot write " << path;
}

// One decode the WASM build has to reproduce.
struct Case {
  std::string name;
  const MeshSequence* sequence;
  std::vector<uint8_t> stream;  // possibly a prefix or corrupted
  uint32_t max_layer;           // 0 = all
};

struct Writer {
  std::string dir;
  std::string manifest;  // one JSON object per line

  // Decodes the case natively through the very C ABI the WASM module exports, and writes the files.
  void add(const Case& c) {
    const std::string base = dir + "/" + c.name;
    write_file(base + ".idx", c.sequence->indices.data(), c.sequence->indices.size() * 4);
    write_file(base + ".stream", c.stream.data(), c.stream.size());
    std::string error;
    std::vector<float> frames;
    strata_wasm_decoder* d = strata_wasm_create(c.sequence->indices.data(), uint32_t(c.sequence->indices.size()),
                                                c.sequence->vertex_count, c.stream.data(), uint32_t(c.stream.size()),
                                                c.max_layer);
    if (!d) {
      error = strata_wasm_last_error();
    } else {
      const size_t frame = size_t(strata_wasm_vertex_count(d)) * 3;
      frames.resize(frame * strata_wasm_frame_count(d));
      for (uint32_t f = 0;; ++f) {
        const int32_t index = strata_wasm_next(d);
        if (index == -1) break;
        if (index < 0) {
          error = strata_wasm_last_error();
          break;
        }
        ASSERT_EQ(uint32_t(index), f);
        std::copy(strata_wasm_frame(d), strata_wasm_frame(d) + frame, frames.begin() + std::ptrdiff_t(f * frame));
      }
      strata_wasm_free(d);
    }
    if (error.empty()) write_file(base + ".f32", frames.data(), frames.size() * 4);
    std::string escaped;
    for (char ch : error) {
      if (ch == '"' || ch == '\\') escaped += '\\';
      escaped += ch;
    }
    manifest += "{\"name\":\"" + c.name + "\",\"vertexCount\":" + std::to_string(c.sequence->vertex_count) +
                ",\"maxLayer\":" + std::to_string(c.max_layer) + ",\"error\":" +
                (error.empty() ? std::string("null") : "\"" + escaped + "\"") + "}\n";
  }

  void finish() { write_file(dir + "/manifest.jsonl", manifest.data(), manifest.size()); }
};

// The stream cut after chunk `keep` (the header and layers 1..keep only).
std::vector<uint8_t> prefix(const std::vector<uint8_t>& bytes, uint32_t keep) {
  size_t header_size = 0;
  std::vector<uint64_t> sizes;
  parse_header(bytes.data(), bytes.size(), &header_size, &sizes);
  size_t end = header_size;
  for (uint32_t l = 0; l < keep; ++l) end += size_t(sizes[l]);
  return std::vector<uint8_t>(bytes.begin(), bytes.begin() + std::ptrdiff_t(end));
}

std::vector<uint8_t> encode_bytes(const MeshSequence& s, int layer_count, const EncodeOptions& o) {
  DecomposeOptions d;
  d.layer_count = layer_count;
  const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, d);
  return serialize(encode_sequence(s, layers, o));
}

EncodeOptions options(uint32_t group, PredictorMode predictor, uint32_t key, bool rdo) {
  EncodeOptions o;
  o.group_size = group;
  o.predictor = predictor;
  o.keyframe_interval = key;
  o.rdo_lambda = rdo ? 0.1 : 0;
  return o;
}

// Native speed on a stream, best of `runs`: the decomposition (ms) and the decoding of all frames
// (vertex-frames per second), timed apart as tests/web/node_equivalence.mjs does.
std::string native_speed(const std::string& name, const MeshSequence& s, const std::vector<uint8_t>& bytes, int runs) {
  const Stream stream = parse_stream(bytes.data(), bytes.size());
  DecomposeOptions d;
  d.layer_count = int(stream.header.layer_count);
  double best_layers = 1e30, best_decode = 1e30;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, d);
    const auto t1 = std::chrono::steady_clock::now();
    const std::vector<float> out = decode_sequence(stream, layers, stream.header.layer_count);
    const auto t2 = std::chrono::steady_clock::now();
    best_layers = std::min(best_layers, std::chrono::duration<double>(t1 - t0).count());
    best_decode = std::min(best_decode, std::chrono::duration<double>(t2 - t1).count());
    EXPECT_EQ(out.size(), s.positions.size());
  }
  const double vertex_frames = double(s.vertex_count) * double(stream.header.frame_count);
  char line[200];
  std::snprintf(line, sizeof(line), "native %s: decompose %.2f ms, decode %.2f M vertex-frames/s (best of %d)\n", name.c_str(),
                best_layers * 1e3, vertex_frames / best_decode / 1e6, runs);
  return line;
}

std::string wasm_module() { return source("web/dist/strata_wasm.mjs"); }

// Skips (returns false) when this machine cannot build the WASM module at all; fails when it can
// but the build did not produce it.
bool wasm_available() {
  if (std::filesystem::exists(wasm_module())) return true;
  if (!has_program("emcc")) return false;
  ADD_FAILURE() << "emcc is installed but " << wasm_module() << " was not built (the strata_wasm target)";
  return false;
}

MeshSequence first_sequence(const std::string& glb) {
  return gltf::extract_sequences(gltf::read_document(glb)).at(0).sequence;
}

// Writes the standard set of cases into dir; returns the native speeds line for the report.
std::string write_cases(const std::string& dir, bool with_real_data) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Writer w{dir, ""};
  static const MeshSequence sphere = synth::closed_surface(3, 24);
  static const MeshSequence cloth = synth::cloth_sheet(16, 21);
  static const MeshSequence parts = synth::components(2, 19, true);
  static const MeshSequence seam = synth::uv_seam_cylinder(24, 10, 17);

  struct Config {
    const char* name;
    EncodeOptions o;
    int layers;
  };
  const Config configs[] = {
      {"lopc-auto-k0-rdo", options(1, PredictorMode::adaptive, 0, true), 0},
      {"lbpc-patch-k7-q", options(2, PredictorMode::patch, 7, false), 0},
      {"hier8-auto-k7-rdo", options(8, PredictorMode::adaptive, 7, true), 0},
      {"hier4-linear-k5-rdo-L3", options(4, PredictorMode::linear, 5, true), 3},
      {"lopc-linear-L1", options(1, PredictorMode::linear, 0, false), 1},
  };
  const std::pair<const char*, const MeshSequence*> inputs[] = {
      {"sphere", &sphere}, {"cloth", &cloth}, {"components", &parts}, {"seam", &seam}};
  for (const auto& [input, seq] : inputs) {
    for (const Config& c : configs) {
      const std::vector<uint8_t> bytes = encode_bytes(*seq, c.layers, c.o);
      const std::string name = std::string(input) + "-" + c.name;
      w.add({name, seq, bytes, 0});
      // Coarse decodes, from the stream cut after the layers they need (what a client fetching
      // only some layers' bufferViews has), and from the whole stream.
      const uint32_t layers = bytes[5];
      if (layers > 1) {
        w.add({name + "-max1", seq, prefix(bytes, 1), 1});
        w.add({name + "-max" + std::to_string(layers - 1) + "-whole", seq, bytes, layers - 1});
      }
    }
  }
  // Corrupt and truncated streams: the WASM build must fail with the same message, or decode the
  // same bytes, as the native one (a deterministic handful; tests/fuzz covers many more natively).
  {
    const std::vector<uint8_t> good = encode_bytes(sphere, 0, options(2, PredictorMode::adaptive, 7, true));
    uint64_t rng = 12345;
    for (int i = 0; i < 12; ++i) {
      std::vector<uint8_t> bad = good;
      rng = rng * 6364136223846793005ull + 1442695040888963407ull;
      const size_t pos = size_t((rng >> 33) % bad.size());
      if (i % 3 == 2) {
        bad.resize(pos);
      } else {
        bad[pos] = uint8_t(bad[pos] ^ (1u << ((rng >> 20) & 7)));
      }
      w.add({"corrupt-" + std::to_string(i), &sphere, bad, 0});
    }
    w.add({"bad-max-layer", &sphere, good, 40});
  }

  std::string speeds;
  if (with_real_data) {
    for (const char* name : {"chicken", "cow"}) {
      const std::string path = std::string(STRATA_DATA_DIR) + "/" + name + ".glb";
      if (!std::filesystem::exists(path)) continue;
      static std::vector<MeshSequence> keep;  // outlives the writer's pointers
      keep.reserve(2);
      keep.push_back(first_sequence(path));
      const MeshSequence& s = keep.back();
      const std::vector<uint8_t> bytes = encode_bytes(s, 0, EncodeOptions{});
      w.add({name, &s, bytes, 0});
      w.add({std::string(name) + "-max2", &s, prefix(bytes, 2), 2});
      speeds += native_speed(name, s, bytes, 3);
    }
  }
  w.finish();
  return speeds;
}

TEST(WebWasm, NodeDecodesTheSameBytesAsNative) {
  if (!has_program("node")) GTEST_SKIP() << "node is not installed";
  if (!wasm_available()) GTEST_SKIP() << "emcc is not installed (apt-get install emscripten); web/dist not built";
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/web-test/node";
  const std::string speeds = write_cases(dir, true);
  std::printf("%s", speeds.c_str());
  const RunResult r = run("node " + source("tests/web/node_equivalence.mjs") + " " + dir);
  std::printf("%s", r.output.c_str());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("0 mismatches"), std::string::npos) << r.output;
}

TEST(WebWasm, DecoderModuleRejectsBadArguments) {
  if (!has_program("node")) GTEST_SKIP() << "node is not installed";
  if (!wasm_available()) GTEST_SKIP() << "emcc is not installed (apt-get install emscripten); web/dist not built";
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/web-test/api";
  write_cases(dir, false);
  const RunResult r = run("node " + source("tests/web/node_api.mjs") + " " + dir);
  EXPECT_EQ(r.status, 0) << r.output;
}

// The C ABI's random access and owning create (what the streaming worker uses), natively: the
// owning decoder gives the copying one's frames, seek(k) then next() gives frame k after cold,
// backward and forward seeks, a bad seek fails with a message and the decoder goes on; a failing
// owning create frees the block (ASan builds check it).
TEST(WebWasm, SeekAndOwningCreateGiveTheSequentialFrames) {
  const MeshSequence sphere = synth::closed_surface(3, 24);
  const std::vector<uint8_t> bytes = encode_bytes(sphere, 0, options(4, PredictorMode::adaptive, 7, true));
  const uint32_t n = sphere.vertex_count * 3;
  std::vector<float> sequential;
  strata_wasm_decoder* copy = strata_wasm_create(sphere.indices.data(), uint32_t(sphere.indices.size()), sphere.vertex_count,
                                                 bytes.data(), uint32_t(bytes.size()), 0);
  ASSERT_NE(copy, nullptr) << strata_wasm_last_error();
  while (strata_wasm_next(copy) >= 0) sequential.insert(sequential.end(), strata_wasm_frame(copy), strata_wasm_frame(copy) + n);
  ASSERT_EQ(sequential.size(), size_t(n) * 24);
  strata_wasm_free(copy);

  auto* block = static_cast<uint8_t*>(strata_wasm_alloc(uint32_t(bytes.size())));
  std::copy(bytes.begin(), bytes.end(), block);
  strata_wasm_decoder* d = strata_wasm_create_owning(sphere.indices.data(), uint32_t(sphere.indices.size()), sphere.vertex_count,
                                                     block, uint32_t(bytes.size()), 0);
  ASSERT_NE(d, nullptr) << strata_wasm_last_error();
  for (uint32_t k : {17u, 3u, 23u, 0u, 8u, 9u, 15u, 10u}) {
    ASSERT_EQ(strata_wasm_seek(d, k), 0) << strata_wasm_last_error();
    ASSERT_EQ(strata_wasm_next(d), int32_t(k));
    EXPECT_TRUE(std::equal(strata_wasm_frame(d), strata_wasm_frame(d) + n, sequential.begin() + std::ptrdiff_t(k) * n)) << "frame " << k;
  }
  EXPECT_EQ(strata_wasm_seek(d, 24), -2);
  EXPECT_NE(std::string(strata_wasm_last_error()).find("seek to frame 24 of 24"), std::string::npos) << strata_wasm_last_error();
  EXPECT_EQ(strata_wasm_next(d), 11);  // the failed seek left the decoder where it was
  strata_wasm_free(d);

  block = static_cast<uint8_t*>(strata_wasm_alloc(uint32_t(bytes.size())));
  std::copy(bytes.begin(), bytes.end(), block);
  EXPECT_EQ(strata_wasm_create_owning(sphere.indices.data(), uint32_t(sphere.indices.size()), sphere.vertex_count + 1, block,
                                      uint32_t(bytes.size()), 0),
            nullptr);
  EXPECT_NE(std::string(strata_wasm_last_error()).find("vertices"), std::string::npos) << strata_wasm_last_error();
}

// The plugin's vertex map (web/strata-vertex-map.js) in node: points mapped back to vertices, and
// an Error for each malformed map (no WebAssembly needed; skipped without three in node_modules).
TEST(WebPlugin, VertexMapRefusesMalformedMaps) {
  if (!has_program("node")) GTEST_SKIP() << "node is not installed";
  const RunResult r = run("node " + source("tests/web/node_vertex_map.mjs"));
  if (r.status == 77) GTEST_SKIP() << r.output;
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("11 passed"), std::string::npos) << r.output;
}

// Container cases for the browser test: INPUT encoded by `strata encode FLAGS`, and as reference
// the arrays `strata decode` writes for its first primitive (base POSITION = frame 0, then each
// target's POSITION = frame k - frame 0; and when it has normals the same for NORMAL, regenerated
// or stored), which the plugin must reproduce bit for bit. Returns false (and why) when the CLI
// cannot encode. The decoded file is NAME.decoded.glb.
bool write_glb_case(const std::string& dir, const std::string& input, const std::string& name, std::string* why,
                    std::string* manifest, const std::string& flags = "") {
  const std::string cli = std::string(STRATA_BINARY_DIR) + "/bin/strata";
  const std::string glb = dir + "/" + name + ".glb", decoded = dir + "/" + name + ".decoded.glb";
  RunResult r = run(cli + " encode " + input + " -o " + glb + " " + flags);
  if (r.status != 0) {
    *why = "strata encode " + input + ": " + r.output;
    return false;
  }
  r = run(cli + " decode " + glb + " -o " + decoded);
  if (r.status != 0) {
    *why = "strata decode " + glb + ": " + r.output;
    return false;
  }
  const gltf::Document doc = gltf::read_document(decoded);
  const nlohmann::json& prim = doc.json.at("meshes").at(0).at("primitives").at(0);
  std::vector<float> ref = gltf::read_accessor_floats(doc, prim.at("attributes").at("POSITION").get<int>());
  const uint32_t vertex_count = uint32_t(ref.size() / 3);
  size_t frames = 1;
  for (const auto& target : prim.at("targets")) {
    const std::vector<float> delta = gltf::read_accessor_floats(doc, target.at("POSITION").get<int>());
    ref.insert(ref.end(), delta.begin(), delta.end());
    ++frames;
  }
  write_file(dir + "/" + name + ".ref.f32", ref.data(), ref.size() * 4);
  std::string normals;
  if (prim.at("attributes").contains("NORMAL")) {
    std::vector<float> n = gltf::read_accessor_floats(doc, prim["attributes"]["NORMAL"].get<int>());
    for (const auto& target : prim.at("targets")) {
      const std::vector<float> delta = gltf::read_accessor_floats(doc, target.at("NORMAL").get<int>());
      n.insert(n.end(), delta.begin(), delta.end());
    }
    write_file(dir + "/" + name + ".nref.f32", n.data(), n.size() * 4);
    normals = ",\"normals\":\"" + name + ".nref.f32\"";
  }
  *manifest += "{\"name\":\"" + name + ".glb\",\"vertexCount\":" + std::to_string(vertex_count) + ",\"frameCount\":" +
               std::to_string(frames) + ",\"reference\":\"" + name + ".ref.f32\"" + normals + "}\n";
  return true;
}

// Files for the viewer's manners (browser_test.mjs, "viewer" checks), listed in viewer.json: a
// .gltf in a subfolder whose .bin must resolve against the file's URL (not the page's), a file with
// two animations for the clip picker, the plain decoded file (no extension) for the framing of
// morph targets, and two broken files that must get a message a person understands.
bool write_viewer_cases(const std::string& dir, const std::string& glb, const std::string& decoded, std::string* why) {
  const std::string cli = std::string(STRATA_BINARY_DIR) + "/bin/strata";
  std::filesystem::create_directories(dir + "/sub");
  RunResult r = run(cli + " encode " + source("samples/cloth.glb") + " -o " + dir + "/sub/cloth-sep.gltf");
  if (r.status != 0) {
    *why = "strata encode to .gltf: " + r.output;
    return false;
  }
  // Two clips: the file's one, and a copy under another name.
  std::ifstream in(dir + "/sub/cloth-sep.gltf");
  nlohmann::json two = nlohmann::json::parse(in);
  two["animations"][0]["name"] = "first";
  nlohmann::json second = two["animations"][0];
  second["name"] = "second";
  two["animations"].push_back(second);
  const std::string text = two.dump();
  write_file(dir + "/sub/two-clips.gltf", text.data(), text.size());
  // A GLB cut short (an interrupted download) and a text file named .glb.
  std::ifstream whole(glb, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(whole)), std::istreambuf_iterator<char>());
  write_file(dir + "/truncated.glb", bytes.data(), std::min<size_t>(bytes.size(), 399));
  const std::string notes = "these are my notes, not a model\n";
  write_file(dir + "/notes.glb", notes.data(), notes.size());
  const std::string list = "{\"gltf\":\"sub/cloth-sep.gltf\",\"twoClips\":\"sub/two-clips.gltf\",\"plain\":\"" +
                           std::filesystem::path(decoded).filename().string() +
                           "\",\"broken\":[\"truncated.glb\",\"notes.glb\"]}\n";
  write_file(dir + "/viewer.json", list.data(), list.size());
  return true;
}

// The viewer page in headless Chromium: the raw streams written above (and the .glb cases, once
// written) decode to the native bytes, play, and render. Skips only when chromium or
// playwright-core is not installed (the script exits 77).
TEST(WebBrowser, ViewerDecodesPlaysAndRenders) {
  if (!has_program("node")) GTEST_SKIP() << "node is not installed";
  if (!wasm_available()) GTEST_SKIP() << "emcc is not installed (apt-get install emscripten); web/dist not built";
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/web-test/browser";
  const std::string speeds = write_cases(dir, true);
  std::printf("%s", speeds.c_str());
  // Container files made by `strata encode` (when the CLI is built).
  std::string glbs, why;
  const std::string chicken = std::string(STRATA_DATA_DIR) + "/chicken.glb";
  if (write_glb_case(dir, source("samples/cloth.glb"), "cloth", &why, &glbs)) {
    // A welded file (its seam copies are one stream point each; spec: "Welded vertices").
    if (write_glb_case(dir, source("samples/uv-seam.glb"), "uv-seam", &why, &glbs)) {
      const gltf::Document welded = gltf::read_document(dir + "/uv-seam.glb");
      const nlohmann::json& prim = welded.json.at("meshes").at(0).at("primitives").at(0);
      EXPECT_TRUE(prim.at("extensions").at("STRATA_morph_compression").contains("weldMap")) << "samples/uv-seam.glb should be coded with a weld map";
    }
    if (std::filesystem::exists(chicken)) write_glb_case(dir, chicken, "chicken", &why, &glbs);
  }
  // Normals of a morph animation with authored NORMAL and TANGENT targets: stored as int8 targets
  // (GLTFLoader loads them), and regenerated by the plugin.
  gltf::write_document(test::authored_normals_animation(), dir + "/authored-normals.glb");
  if (write_glb_case(dir, dir + "/authored-normals.glb", "normals-kept", &why, &glbs, "--normals keep"))
    write_glb_case(dir, dir + "/authored-normals.glb", "normals-regenerated", &why, &glbs, "--normals regenerate");
  // The container has landed: when the CLI is built, failing to encode the sample is a failure.
  if (glbs.empty()) {
    if (std::filesystem::exists(std::string(STRATA_BINARY_DIR) + "/bin/strata")) ADD_FAILURE() << why;
    std::printf("no STRATA_morph_compression files tested: %s\n", why.c_str());
  }
  write_file(dir + "/glb.jsonl", glbs.data(), glbs.size());
  std::filesystem::remove(dir + "/viewer.json");
  if (!glbs.empty() && !write_viewer_cases(dir, dir + "/cloth.glb", dir + "/cloth.decoded.glb", &why)) ADD_FAILURE() << why;
  const RunResult r = run("node " + source("tests/web/browser_test.mjs") + " " + dir + " " + dir + "/screenshot.png");
  std::printf("%s", r.output.c_str());
  if (r.status == 77) GTEST_SKIP() << r.output;
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("all checks passed"), std::string::npos) << r.output;
}

// The streaming mode on a long sequence (issue 17): synth::torus(200, 100, F), 20,000 vertices,
// encoded by `strata encode --keyframe 32` (a cold seek decodes at most 32 frames), plays in
// Chromium from the viewer's automatic streaming mode: frames reached through the mixer (seeking
// back and forth) equal `strata decode`'s, playback keeps up with the file's 30 frames per second,
// and the page holds under 100 MB (browser_stream_test.mjs). F is 300 here (6 M vertex-frames,
// above the 4 M from which the viewer streams; generated, encoded and decoded in about 15 s on
// the shared 2-core machine, and its 10 s loop wraps during the 10 s of playback);
// STRATA_WEB_STREAM_FRAMES=3000 makes the 60 M vertex-frame sequence of results/web.md
// (scripts/results.py sets it; about 4 minutes to generate and encode).
TEST(WebBrowser, StreamsALongSequence) {
  if (!has_program("node")) GTEST_SKIP() << "node is not installed";
  if (!wasm_available()) GTEST_SKIP() << "emcc is not installed (apt-get install emscripten); web/dist not built";
  const std::string cli = std::string(STRATA_BINARY_DIR) + "/bin/strata";
  if (!std::filesystem::exists(cli)) GTEST_SKIP() << cli << " is not built";
  const char* env = std::getenv("STRATA_WEB_STREAM_FRAMES");
  const int frames = env ? std::atoi(env) : 300;
  ASSERT_GE(frames, 10) << "STRATA_WEB_STREAM_FRAMES=" << env;
  const std::string dir = std::string(STRATA_BINARY_DIR) + "/web-test/stream";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string input = dir + "/long-input.glb", glb = dir + "/long.glb", decoded = dir + "/long.decoded.glb";
  const auto t0 = std::chrono::steady_clock::now();
  uint32_t vertex_count = 0;
  {
    const MeshSequence sequence = synth::torus(200, 100, frames);
    vertex_count = sequence.vertex_count;
    gltf::write_document(gltf::make_sequence_document(sequence), input);
  }
  RunResult r = run(cli + " encode " + input + " -o " + glb + " --keyframe 32 --threads 2 --max-memory 16384");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto t1 = std::chrono::steady_clock::now();
  r = run(cli + " decode " + glb + " -o " + decoded + " --max-memory 16384");
  ASSERT_EQ(r.status, 0) << r.output;
  // The reference: strata decode's POSITION and the targets of the frames the browser visits.
  const std::vector<uint32_t> visit = {0, 1, uint32_t(frames) / 2, uint32_t(frames) - 1, uint32_t(frames) / 3, 33, 2};
  {
    const gltf::Document doc = gltf::read_document(decoded, 16384ull << 20);
    const nlohmann::json& prim = doc.json.at("meshes").at(0).at("primitives").at(0);
    std::vector<float> ref;
    for (uint32_t k : visit) {
      const int accessor = k == 0 ? prim.at("attributes").at("POSITION").get<int>() : prim.at("targets").at(k - 1).at("POSITION").get<int>();
      const std::vector<float> a = gltf::read_accessor_floats(doc, accessor);
      ASSERT_EQ(a.size(), size_t(vertex_count) * 3);
      ref.insert(ref.end(), a.begin(), a.end());
    }
    write_file(dir + "/long.ref.f32", ref.data(), ref.size() * 4);
  }
  std::filesystem::remove(input);
  std::filesystem::remove(decoded);
  const auto t2 = std::chrono::steady_clock::now();
  std::string list;
  for (uint32_t k : visit) list += (list.empty() ? "" : ",") + std::to_string(k);
  const std::string spec = "{\"name\":\"long.glb\",\"vertexCount\":" + std::to_string(vertex_count) + ",\"frameCount\":" +
                           std::to_string(frames) + ",\"frames\":[" + list + "],\"reference\":\"long.ref.f32\",\"bytes\":" +
                           std::to_string(std::filesystem::file_size(glb)) + "}\n";
  write_file(dir + "/stream.json", spec.data(), spec.size());
  std::printf("long sequence: %u vertices x %d frames, generated and encoded in %.1f s, reference decoded in %.1f s, %ju bytes\n",
              vertex_count, frames, std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
              uintmax_t(std::filesystem::file_size(glb)));
  r = run("node " + source("tests/web/browser_stream_test.mjs") + " " + dir);
  std::printf("%s", r.output.c_str());
  if (r.status == 77) GTEST_SKIP() << r.output;
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("all checks passed"), std::string::npos) << r.output;
}

}  // namespace
