// An application in C++ built against an installed strata with find_package(strata CONFIG)
// (scripts/test-install.sh): the same output as the C consumer (../c), through the C++ API.
#include <strata/strata.h>

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

static_assert(STRATA_VERSION >= 100, "strata/version.h is reachable through strata.h");

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer FILE.glb\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  strata::File file;
  strata::Status s = strata::File::open(bytes.data(), bytes.size(), strata::BufferLoader(), &file);
  if (!s) {
    std::fprintf(stderr, "%s: %s\n", argv[1], s.message.c_str());
    return 1;
  }
  for (size_t i = 0; i < file.primitive_count(); ++i) {
    const strata::PrimitiveInfo& info = file.primitive(i);
    std::printf("primitive %d/%d: %u vertices, %u triangles, %u frames, %u layers\n", info.mesh, info.primitive,
                info.vertex_count, info.triangle_count, info.frame_count, info.layer_count);
    strata::FrameDecoder decoder;
    if (!(s = decoder.open(file, i))) {
      std::fprintf(stderr, "%s\n", s.message.c_str());
      return 1;
    }
    std::vector<float> frame(size_t(decoder.vertex_count()) * 3);
    uint64_t hash = 14695981039346656037ull;
    uint32_t index = 0;
    for (bool done = false;;) {
      if (!(s = decoder.next(frame.data(), &index, &done))) {
        std::fprintf(stderr, "%s\n", s.message.c_str());
        return 1;
      }
      if (done) break;
      const unsigned char* p = reinterpret_cast<const unsigned char*>(frame.data());
      for (size_t b = 0; b < frame.size() * sizeof(float); ++b) hash = (hash ^ p[b]) * 1099511628211ull;
    }
    std::printf("frames hash %016" PRIx64 ", last frame %u\n", hash, index);
  }
  return 0;
}
