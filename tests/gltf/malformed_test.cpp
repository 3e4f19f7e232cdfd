// Bad input: every malformed file gets an Error whose message names the file and the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/gltf.h"
#include "test_util.h"

namespace strata::gltf {
namespace {

using nlohmann::json;

// A valid one-triangle, two-frame sequence document as GLB bytes.
std::vector<uint8_t> valid_glb() {
  MeshSequence s;
  s.name = "tri";
  s.vertex_count = 3;
  s.indices = {0, 1, 2};
  s.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1};
  s.times = {0.0f, 0.5f};
  std::string dir = test::scratch_dir("malformed_src");
  write_document(make_sequence_document(s), dir + "/tri.glb");
  std::vector<uint8_t> bytes;
  FILE* f = std::fopen((dir + "/tri.glb").c_str(), "rb");
  int c;
  while ((c = std::fgetc(f)) != EOF) bytes.push_back(uint8_t(c));
  std::fclose(f);
  return bytes;
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void set_u32(std::vector<uint8_t>& b, size_t at, uint32_t v) { std::memcpy(b.data() + at, &v, 4); }

// Splits the GLB into its JSON and BIN, lets `edit` change them, and packs them again.
template <class Edit>
std::vector<uint8_t> edited(const std::vector<uint8_t>& glb, Edit&& edit) {
  uint32_t json_len = u32(glb, 12);
  json j = json::parse(glb.begin() + 20, glb.begin() + 20 + json_len);
  std::vector<uint8_t> bin(glb.begin() + 20 + json_len + 8, glb.end());
  edit(j, bin);
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin.push_back(0);
  std::vector<uint8_t> out(12, 0);
  set_u32(out, 0, 0x46546C67);
  set_u32(out, 4, 2);
  auto chunk = [&](uint32_t type, const uint8_t* data, size_t size) {
    size_t at = out.size();
    out.resize(at + 8);
    set_u32(out, at, uint32_t(size));
    set_u32(out, at + 4, type);
    out.insert(out.end(), data, data + size);
  };
  chunk(0x4E4F534A, reinterpret_cast<const uint8_t*>(text.data()), text.size());
  if (!bin.empty()) chunk(0x004E4942, bin.data(), bin.size());
  set_u32(out, 8, uint32_t(out.size()));
  return out;
}

// Parses and extracts; returns the error message ("" when it succeeded).
std::string error_of(const std::vector<uint8_t>& bytes) {
  try {
    Document doc = parse_document(bytes.data(), bytes.size(), "", "bad.glb");
    extract_sequences(doc);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_ERROR(bytes, fragment)                                      \
  do {                                                                     \
    std::string message = error_of(bytes);                                 \
    EXPECT_NE(message.find("bad.glb"), std::string::npos) << message;      \
    EXPECT_NE(message.find(fragment), std::string::npos) << message;       \
  } while (0)

TEST(Malformed, ValidFileParses) { EXPECT_EQ(error_of(valid_glb()), ""); }

TEST(Malformed, TruncatedGlb) {
  std::vector<uint8_t> glb = valid_glb();
  for (size_t cut : {size_t(0), size_t(5), size_t(11), size_t(30), glb.size() - 1}) {
    std::vector<uint8_t> t(glb.begin(), glb.begin() + long(cut));
    std::string message = error_of(t);
    EXPECT_NE(message, "") << "cut at " << cut;
  }
  std::vector<uint8_t> t(glb.begin(), glb.end() - 4);
  EXPECT_ERROR(t, "truncated");
}

TEST(Malformed, TotalLengthMismatch) {
  std::vector<uint8_t> glb = valid_glb();
  set_u32(glb, 8, uint32_t(glb.size() + 100));
  EXPECT_ERROR(glb, "GLB header says");
  glb = valid_glb();
  glb.insert(glb.end(), 4, 0);
  EXPECT_ERROR(glb, "GLB header says");
}

TEST(Malformed, WrongChunkLengthsAndTypes) {
  std::vector<uint8_t> glb = valid_glb();
  set_u32(glb, 12, 0x7ffffff0);  // JSON chunk length far past the end
  EXPECT_ERROR(glb, "runs past the end");
  glb = valid_glb();
  set_u32(glb, 16, 0x004E4942);  // first chunk claims to be BIN
  EXPECT_ERROR(glb, "first GLB chunk is not JSON");
  glb = valid_glb();
  set_u32(glb, 4, 1);
  EXPECT_ERROR(glb, "unsupported GLB version");
  glb = valid_glb();
  uint32_t json_len = u32(glb, 12);
  set_u32(glb, 20 + json_len, u32(glb, 20 + json_len) - 4);  // BIN shorter than the buffer
  EXPECT_NE(error_of(glb), "");
}

TEST(Malformed, BadJson) {
  std::string text = "{\"asset\": {\"version\": \"2.0\"}, ";
  std::vector<uint8_t> bytes(text.begin(), text.end());
  EXPECT_ERROR(bytes, "invalid JSON");
  text = "[1, 2]";
  EXPECT_ERROR(std::vector<uint8_t>(text.begin(), text.end()), "not an object");
  text = "{\"meshes\": []}";
  EXPECT_ERROR(std::vector<uint8_t>(text.begin(), text.end()), "asset");
}

TEST(Malformed, MissingBuffers) {
  std::string text = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"no-such-file.bin"}]})";
  EXPECT_ERROR(std::vector<uint8_t>(text.begin(), text.end()), "cannot open");
  text = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12}]})";
  EXPECT_ERROR(std::vector<uint8_t>(text.begin(), text.end()), "missing buffer");
  text = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAA"}]})";
  EXPECT_ERROR(std::vector<uint8_t>(text.begin(), text.end()), "missing data");
}

// A downloaded .gltf must not make strata read a file outside its own folder: an external buffer
// or image URI that is absolute, has a scheme or a ".." segment (also %-escaped) is an Error,
// thrown before any file is opened, and nothing is written. The same names inside the folder
// (also in a subfolder) are read and embedded as before.
TEST(Malformed, ExternalUrisOutsideTheDocumentFolderAreRefused) {
  namespace fs = std::filesystem;
  const std::string root = test::scratch_dir("uris");
  const std::string folder = root + "/doc";
  fs::create_directories(folder + "/textures");
  const std::string secret = "SECRET-OUTSIDE-THE-FOLDER";
  std::ofstream(root + "/secret.png", std::ios::binary) << secret;
  std::ofstream(root + "/secret.bin", std::ios::binary) << secret;
  std::ofstream(folder + "/textures/tex.png", std::ios::binary) << "TEXTURE-INSIDE";
  std::ofstream(folder + "/data.bin", std::ios::binary) << std::string(12, 'b');
  auto write = [&](const json& j) {
    std::ofstream(folder + "/a.gltf") << j.dump();
    return folder + "/a.gltf";
  };
  auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::vector<std::string> hostile = {
      "../secret.png", "%2E%2E/secret.png", "textures/../../secret.png", "textures%2F..%2F..%2Fsecret.png",
      root + "/secret.png", "file://" + root + "/secret.png", "%2F" + root.substr(1) + "/secret.png",
      "tex.png%00/../../secret.png"};
  for (const std::string& uri : hostile) {
    const std::string image_uri = uri;  // same names, with .bin, for the buffer
    std::string bin_uri = uri.substr(0, uri.size() - 4) + ".bin";
    if (uri.find("%00") != std::string::npos) bin_uri = uri;
    // Buffers: refused on read.
    json j = {{"asset", {{"version", "2.0"}}}, {"buffers", json::array({{{"byteLength", 12}, {"uri", bin_uri}}})}};
    try {
      read_document(write(j));
      ADD_FAILURE() << "buffer URI " << bin_uri << " was read";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("buffers[0]"), std::string::npos) << m;
      EXPECT_TRUE(m.find("folder") != std::string::npos || m.find("scheme") != std::string::npos ||
                  m.find("NUL") != std::string::npos)
          << m;
    }
    // Images: the document reads (images are not opened on read), writing a GLB (which embeds
    // external images) or a .gltf elsewhere (which copies them) is refused and leaves no file.
    j = {{"asset", {{"version", "2.0"}}}, {"images", json::array({{{"uri", image_uri}}})}};
    const Document doc = read_document(write(j));
    for (const std::string& out : {root + "/out.glb", root + "/elsewhere/out.gltf"}) {
      fs::create_directories(root + "/elsewhere");
      try {
        write_document(doc, out);
        ADD_FAILURE() << "image URI " << image_uri << " was read for " << out;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("images[0]"), std::string::npos) << e.what();
      }
      EXPECT_FALSE(fs::exists(out)) << out;
    }
    EXPECT_FALSE(fs::exists(root + "/elsewhere/secret.png"));
  }
  // Inside the folder: read, embedded, copied.
  json j = {{"asset", {{"version", "2.0"}}},
            {"buffers", json::array({{{"byteLength", 12}, {"uri", "data.bin"}}})},
            {"images", json::array({{{"uri", "textures/tex.png"}}})}};
  const Document doc = read_document(write(j));
  EXPECT_EQ(doc.buffers.at(0), std::vector<uint8_t>(12, 'b'));
  write_document(doc, root + "/out.glb");
  EXPECT_NE(slurp(root + "/out.glb").find("TEXTURE-INSIDE"), std::string::npos);
  write_document(doc, root + "/elsewhere/out.gltf");
  EXPECT_EQ(slurp(root + "/elsewhere/textures/tex.png"), "TEXTURE-INSIDE");
}

TEST(Malformed, BufferViewOutsideBuffer) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) { j["bufferViews"][1]["byteOffset"] = 1u << 20; });
  EXPECT_ERROR(glb, "outside buffer");
  glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["bufferViews"][1]["byteLength"] = std::numeric_limits<uint64_t>::max();
  });
  EXPECT_ERROR(glb, "outside buffer");
}

TEST(Malformed, AccessorOutsideBufferView) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) { j["accessors"][0]["count"] = 4; });
  EXPECT_ERROR(glb, "do not fit in bufferView");
  glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) { j["accessors"][0]["byteOffset"] = 8; });
  EXPECT_ERROR(glb, "do not fit in bufferView");
  // Counts chosen so that count * stride overflows 64 bits.
  glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["accessors"][0]["count"] = uint64_t(1) << 62;
  });
  EXPECT_ERROR(glb, "do not fit in bufferView");
  glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) { j["accessors"][0]["bufferView"] = 99; });
  EXPECT_ERROR(glb, "out of range");
}

TEST(Malformed, CountWithoutBufferViewIsBounded) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["accessors"].push_back({{"componentType", 5126}, {"type", "VEC3"}, {"count", uint64_t(1) << 40}});
  });
  EXPECT_ERROR(glb, "has no bufferView");
}

TEST(Malformed, BadByteStride) {
  for (int stride : {2, 6, 256}) {
    auto glb = edited(valid_glb(), [stride](json& j, std::vector<uint8_t>&) { j["bufferViews"][1]["byteStride"] = stride; });
    EXPECT_ERROR(glb, "byteStride");
  }
  // A legal stride smaller than the element (VEC3 float = 12 bytes).
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    int view = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()]["bufferView"];
    j["bufferViews"][size_t(view)]["byteStride"] = 8;
  });
  EXPECT_ERROR(glb, "smaller than an element");
}

TEST(Malformed, IndexOutOfRange) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>& bin) {
    const json& acc = j["accessors"][j["meshes"][0]["primitives"][0]["indices"].get<size_t>()];
    size_t offset = j["bufferViews"][acc["bufferView"].get<size_t>()].value("byteOffset", size_t(0));
    uint16_t big = 7;
    std::memcpy(bin.data() + offset + 2, &big, 2);
  });
  EXPECT_ERROR(glb, "out of range (vertex count 3)");
}

TEST(Malformed, NonFinitePositions) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    auto glb = edited(valid_glb(), [bad](json& j, std::vector<uint8_t>& bin) {
      // The second target value of the first delta: frame 1 becomes non-finite.
      size_t acc = j["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<size_t>();
      size_t offset = j["bufferViews"][j["accessors"][acc]["bufferView"].get<size_t>()].value("byteOffset", size_t(0));
      std::memcpy(bin.data() + offset + 4, &bad, 4);
    });
    EXPECT_ERROR(glb, "non-finite position");
    EXPECT_ERROR(glb, "frame 1");
  }
}

TEST(Malformed, IndexCountNotMultipleOfThree) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["accessors"][j["meshes"][0]["primitives"][0]["indices"].get<size_t>()]["count"] = 2;
  });
  EXPECT_ERROR(glb, "not a multiple of 3");
}

TEST(Malformed, TargetCountMismatch) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    size_t acc = j["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<size_t>();
    j["accessors"][acc]["count"] = 2;
  });
  EXPECT_ERROR(glb, "base's count");
}

// A target member that is not an accessor index (here an `extras` object, found by fuzz_cli: the
// encoder copied it into its output, which the decoder then refused) or one out of range.
TEST(Malformed, TargetMembersAreAccessorIndices) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["meshes"][0]["primitives"][0]["targets"][0]["extras"] = json::array({json::array({0})});
  });
  EXPECT_ERROR(glb, "targets[0].extras: must be a non-negative integer");
  glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["meshes"][0]["primitives"][0]["targets"][0]["NORMAL"] = j["accessors"].size();
  });
  EXPECT_ERROR(glb, "targets[0].NORMAL: index");
}

TEST(Malformed, UnknownRequiredExtensionIsRefusedByName) {
  auto glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["extensionsUsed"] = {"VENDOR_magic_geometry"};
    j["extensionsRequired"] = {"VENDOR_magic_geometry"};
  });
  EXPECT_ERROR(glb, "VENDOR_magic_geometry");
  // Required but harmless: quantization is read, not refused.
  glb = edited(valid_glb(), [](json& j, std::vector<uint8_t>&) {
    j["extensionsUsed"] = {"KHR_mesh_quantization"};
    j["extensionsRequired"] = {"KHR_mesh_quantization"};
  });
  EXPECT_EQ(error_of(glb), "");
}

TEST(Malformed, RandomCorruptionNeverCrashes) {
  std::vector<uint8_t> glb = valid_glb();
  uint32_t state = 12345;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> bad = glb;
    for (int k = 0; k < 4; ++k) {
      state = state * 1664525u + 1013904223u;
      bad[(state >> 8) % bad.size()] = uint8_t(state >> 24);
    }
    error_of(bad);  // any outcome but a crash or hang is fine
  }
  SUCCEED();
}

// Every JSON value replaced, one at a time, by values of the wrong type or range: the reader
// either accepts the file or throws Error (never another exception, a crash or a hang).
TEST(Malformed, EveryJsonValueMutated) {
  std::vector<uint8_t> glb = valid_glb();
  uint32_t json_len = u32(glb, 12);
  json original = json::parse(glb.begin() + 20, glb.begin() + 20 + json_len);
  std::vector<json::json_pointer> pointers;
  json flat = original.flatten();
  for (auto it = flat.begin(); it != flat.end(); ++it) pointers.emplace_back(it.key());
  const json replacements[] = {json(-1), json("x"), json(1e30), json(uint64_t(1) << 63), json(nullptr),
                               json::object(), json::array({1, 2}), json(0), json(3.5)};
  size_t accepted = 0, refused = 0;
  for (const auto& pointer : pointers)
    for (const json& r : replacements) {
      auto bytes = edited(glb, [&](json& j, std::vector<uint8_t>&) { j[pointer] = r; });
      try {
        Document doc = parse_document(bytes.data(), bytes.size(), "", "bad.glb");
        extract_sequences(doc);
        write_document(doc, test::scratch_dir("mutated") + "/out.glb");
        ++accepted;
      } catch (const Error&) {
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << pointer.to_string() << " = " << r.dump() << ": " << e.what();
      }
    }
  EXPECT_GT(refused, 0u);
  EXPECT_GT(accepted, 0u);
}

}  // namespace
}  // namespace strata::gltf
