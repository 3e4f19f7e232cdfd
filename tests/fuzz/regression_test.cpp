// Replays the libFuzzer regression corpus: every file in tests/fuzz/regressions/<harness>/ goes
// through the same entry point as in the harness (tests/fuzz/harness/entry_points.h) and must
// end in a success or a strata::Error (the entry point returns), never in another exception; in
// the sanitizer build (scripts/test-sanitize.sh) never in a memory error, UB or leak either.
// Also checks that each entry point really decodes valid input, so a harness cannot silently
// refuse everything (and fuzz nothing but its first check).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../determinism/tool_runner.h"
#include "allocation_limit.h"
#include "codec/codec.h"
#include "common/error.h"
#include "container/container.h"
#include "entry_points.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"
#include "layers/layers.h"
#include "stream_meshes.h"
#include "synth/synth.h"

using namespace strata;
namespace fs = std::filesystem;

namespace {

// Every entry point, by the name of its harness (fuzz_<name>) and regression folder.
struct EntryPoint {
  const char* name;
  bool (*run)(const uint8_t* data, size_t size);
};
const EntryPoint kEntryPoints[] = {
    {"gltf", strata_fuzz::gltf},           {"mesh_text", strata_fuzz::mesh_text}, {"point_cache", strata_fuzz::point_cache},
    {"stream", strata_fuzz::stream},       {"container", strata_fuzz::container}, {"c_api", strata_fuzz::c_api},
    {"cli", strata_fuzz::cli},
};

std::vector<uint8_t> as_bytes(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

// A small compressed .glb, made the way the seed generator makes them.
std::vector<uint8_t> compressed_glb(const std::string& work) {
  container::ContainerOptions o;
  o.codec.bits = 8;
  o.codec.group_size = 2;
  const container::EncodeResult r = container::encode_document(gltf::make_sequence_document(synth::cloth_sheet(4, 5)), o);
  const std::string path = work + "/cloth.glb";
  gltf::write_document(r.document, path, container::write_options());
  return strata_test::read_bytes(path);
}

}  // namespace

TEST(FuzzRegressions, EveryInputEndsInSuccessOrError) {
  const fs::path root = fs::path(STRATA_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  size_t replayed = 0;
  for (const EntryPoint& e : kEntryPoints) {
    const fs::path dir = root / e.name;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(dir))
      if (f.is_regular_file()) files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      const std::vector<uint8_t> bytes = strata_test::read_bytes(f.string());
      EXPECT_NO_THROW(e.run(bytes.data(), bytes.size())) << e.name << ": " << f.filename().string();
      ++replayed;
    }
  }
  std::printf("replayed %zu regression inputs\n", replayed);
  EXPECT_GT(replayed, 0u) << "no regression inputs under " << root;
}

TEST(FuzzRegressions, EntryPointsDecodeValidInput) {
  const std::string work = strata_test::fresh_dir(strata_test::build_path("fuzz-work/entry_points"));
  const std::vector<uint8_t> glb = compressed_glb(work);
  // The glTF reader parses the compressed file, but leaves the sequence (a required extension it
  // does not decode) to the container: refused. The plain file decodes.
  EXPECT_FALSE(strata_fuzz::gltf(glb.data(), glb.size()));
  gltf::write_document(gltf::make_sequence_document(synth::cloth_sheet(4, 5)), work + "/plain.glb");
  const std::vector<uint8_t> plain = strata_test::read_bytes(work + "/plain.glb");
  EXPECT_TRUE(strata_fuzz::gltf(plain.data(), plain.size()));
  EXPECT_TRUE(strata_fuzz::container(glb.data(), glb.size()));
  EXPECT_TRUE(strata_fuzz::c_api(glb.data(), glb.size()));
  // A byte of the container's JSON changed to garbage: refused, not decoded.
  std::vector<uint8_t> bad = glb;
  bad[30] = '}';
  EXPECT_FALSE(strata_fuzz::container(bad.data(), bad.size()));
  EXPECT_FALSE(strata_fuzz::c_api(bad.data(), bad.size()));
  EXPECT_FALSE(strata_fuzz::cli(bad.data(), bad.size()));

  // The CLI path: a plain file is decoded (even size) or shown (odd), then encoded and decoded
  // again; a compressed one only decoded or shown, since encode refuses it.
  gltf::WriteOptions embed;
  embed.embed_buffers = true;
  gltf::write_document(gltf::make_sequence_document(synth::cloth_sheet(4, 5)), work + "/plain.gltf", embed);
  std::vector<uint8_t> plain_text = strata_test::read_bytes(work + "/plain.gltf");
  for (size_t parity : {0, 1}) {
    if (plain_text.size() % 2 != parity) plain_text.push_back(' ');  // JSON allows trailing blanks
    EXPECT_TRUE(strata_fuzz::cli(plain_text.data(), plain_text.size())) << parity;
  }
  EXPECT_TRUE(strata_fuzz::cli(glb.data(), glb.size()));

  const MeshSequence s = strata_fuzz::stream_mesh(1, 6);
  const std::string obj = "\0" + io::format_obj(s, 0);
  std::vector<uint8_t> text = as_bytes(obj);
  text[0] = 0;
  EXPECT_TRUE(strata_fuzz::mesh_text(text.data(), text.size()));
  text.push_back('f');  // "f" without indices
  EXPECT_FALSE(strata_fuzz::mesh_text(text.data(), text.size()));

  // Point caches of the same mesh: PC2 (first byte even) and MDD (odd); cut short, refused.
  for (io::PointCacheFormat format : {io::PointCacheFormat::pc2, io::PointCacheFormat::mdd}) {
    std::vector<uint8_t> cache = {uint8_t(format == io::PointCacheFormat::mdd ? 1 : 0)};
    const std::vector<uint8_t> bytes = io::format_point_cache(s, format);
    cache.insert(cache.end(), bytes.begin(), bytes.end());
    EXPECT_TRUE(strata_fuzz::point_cache(cache.data(), cache.size()));
    cache.pop_back();
    EXPECT_FALSE(strata_fuzz::point_cache(cache.data(), cache.size()));
  }

  const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, DecomposeOptions{});
  EncodeOptions o;
  o.bits = 8;
  std::vector<uint8_t> stream = serialize(encode_sequence(s, layers, o));
  for (uint8_t mode : {0x00, 0x81, 0x02}) {
    std::vector<uint8_t> input = {1, mode};
    input.insert(input.end(), stream.begin(), stream.end());
    EXPECT_TRUE(strata_fuzz::stream(input.data(), input.size())) << int(mode);
    input[0] = 0;  // another mesh's connectivity: a different vertex count, refused
    EXPECT_FALSE(strata_fuzz::stream(input.data(), input.size())) << int(mode);
  }
}

// Bytes from an untrusted source never pull in a local file: with external_files = false (the
// loader API and the harnesses) a buffer URI that is not a data: URI is an error, even when the
// file exists; read_document's default still resolves it in the document's folder (and only
// there: an absolute path is refused either way, tests/gltf Malformed.ExternalUris...).
TEST(FuzzRegressions, UntrustedDocumentsDoNotReadLocalFiles) {
  const std::string work = strata_test::fresh_dir(strata_test::build_path("fuzz-work/external"));
  { std::ofstream(work + "/secret.bin", std::ios::binary) << std::string(16, 'x'); }
  for (const std::string& uri : {std::string("secret.bin"), work + "/secret.bin"}) {
    const std::string text = R"({"asset":{"version":"2.0"},"buffers":[{"uri":")" + uri + R"(","byteLength":16}]})";
    const auto* data = reinterpret_cast<const uint8_t*>(text.data());
    try {
      gltf::parse_document(data, text.size(), work, "untrusted.gltf", /*external_files=*/false);
      ADD_FAILURE() << "the external buffer was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("external buffer"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(strata_fuzz::c_api(data, text.size()));
    if (uri == "secret.bin")
      EXPECT_EQ(gltf::parse_document(data, text.size(), work, "trusted.gltf").buffers.at(0).size(), 16u);
    else
      EXPECT_THROW(gltf::parse_document(data, text.size(), work, "trusted.gltf"), Error);
  }
}

// The cli harness's memory watch (allocation_limit.h) sees what is allocated while it runs, and
// aborts the process at the first allocation past its limit, naming what it guards.
TEST(FuzzRegressions, PeakMemoryWatchMeasuresAndHoldsItsLimit) {
  // Through a volatile pointer, so the compiler cannot elide the allocation.
  void* (*volatile allocate)(size_t) = ::operator new;
  const size_t mib = size_t(1) << 20;
  {
    PeakMemoryWatch watch(0, "measuring only");
    void* p = allocate(3 * mib);
    EXPECT_GE(watch.peak(), 3 * mib);
    ::operator delete(p);
  }
  EXPECT_DEATH(
      {
        PeakMemoryWatch watch(mib, "a 1 MiB test limit");
        ::operator delete(allocate(2 * mib));
      },
      "a 1 MiB test limit");
}
