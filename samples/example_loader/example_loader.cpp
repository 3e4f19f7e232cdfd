// example_loader FILE.glb OUT_DIR [MAX_LAYER]: loads a STRATA_morph_compression file with the
// public loader API only (strata/strata.h) and writes every frame of every compressed primitive
// as a Wavefront OBJ (OUT_DIR/mesh<M>_prim<P>_frame<K>.obj), decoding frames one after another
// with O(V) memory.
#include <strata/strata.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: example_loader FILE.glb OUT_DIR [MAX_LAYER]\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 1;
  }
  uint32_t max_layer = argc > 3 ? uint32_t(std::stoul(argv[3])) : 0;

  // External .bin files of a .gltf are read from beside it.
  std::string dir = argv[1];
  dir = dir.find('/') == std::string::npos ? std::string(".") : dir.substr(0, dir.rfind('/'));
  strata::BufferLoader loader = [&dir](const std::string& uri, std::vector<uint8_t>* out) {
    std::ifstream f(dir + "/" + uri, std::ios::binary);
    if (!f) return false;
    out->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    return true;
  };
  strata::File file;
  strata::Status s = strata::File::open(bytes.data(), bytes.size(), loader, &file);
  if (!s) {
    std::fprintf(stderr, "%s: %s\n", argv[1], s.message.c_str());
    return 1;
  }
  for (size_t i = 0; i < file.primitive_count(); ++i) {
    const strata::PrimitiveInfo& info = file.primitive(i);
    std::printf("mesh %d primitive %d: %u vertices, %u triangles, %u frames, %u layers\n", info.mesh, info.primitive,
                info.vertex_count, info.triangle_count, info.frame_count, info.layer_count);
    strata::StaticMesh mesh;
    if (!(s = file.decode_static(i, max_layer, &mesh))) {
      std::fprintf(stderr, "%s\n", s.message.c_str());
      return 1;
    }
    strata::FrameDecoder decoder;
    if (!(s = decoder.open(file, i, max_layer))) {
      std::fprintf(stderr, "%s\n", s.message.c_str());
      return 1;
    }
    std::vector<float> positions(size_t(decoder.vertex_count()) * 3);
    for (;;) {
      uint32_t frame = 0;
      bool done = false;
      if (!(s = decoder.next(positions.data(), &frame, &done))) {
        std::fprintf(stderr, "%s\n", s.message.c_str());
        return 1;
      }
      if (done) break;
      std::string name = std::string(argv[2]) + "/mesh" + std::to_string(info.mesh) + "_prim" +
                         std::to_string(info.primitive) + "_frame" + std::to_string(frame) + ".obj";
      FILE* out = std::fopen(name.c_str(), "w");
      if (!out) {
        std::fprintf(stderr, "cannot write %s\n", name.c_str());
        return 1;
      }
      for (uint32_t v = 0; v < decoder.vertex_count(); ++v)
        std::fprintf(out, "v %.9g %.9g %.9g\n", positions[v * 3], positions[v * 3 + 1], positions[v * 3 + 2]);
      for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        std::fprintf(out, "f %u %u %u\n", mesh.indices[t] + 1, mesh.indices[t + 1] + 1, mesh.indices[t + 2] + 1);
      std::fclose(out);
    }
  }
  return 0;
}
