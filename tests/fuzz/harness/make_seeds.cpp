// make_seeds OUTDIR: the valid starting inputs of every harness, made from lib/synth at small
// sizes (scripts/fuzz-seeds.py adds the samples/, gltfpack's meshopt variants, truncations and bit
// flips). Writes OUTDIR/<harness>/<name>:
//   stream/     [mesh byte][mode byte] + a serialized stream of that stream mesh (stream_meshes.h)
//   gltf/       plain .glb and .gltf (embedded buffer) morph-target sequences, compressed .glb
//   container/  STRATA_morph_compression .glb / .gltf, several frame orders and layer counts
//   c_api/      the same compressed files
//   mesh_text/  [0] + OBJ text, [1] + OFF text
//   point_cache/ [0] + PC2 file, [1] + MDD file (also one with Blender's extra rest frame)
// Deterministic: the same bytes on every run and machine.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"
#include "layers/layers.h"
#include "stream_meshes.h"
#include "synth/synth.h"

using namespace strata;
namespace fs = std::filesystem;

namespace {

void write_bytes(const fs::path& path, const std::vector<uint8_t>& prefix, const std::vector<uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(prefix.data()), std::streamsize(prefix.size()));
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<uint8_t> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

struct Config {
  const char* name;
  uint32_t group_size;
  uint32_t keyframes;
  PredictorMode predictor;
  int layers;  // 0: automatic
  double rdo;
};

const Config kConfigs[] = {
    {"lopc-auto", 1, 0, PredictorMode::adaptive, 0, 0.1},
    {"lbpc-linear-k3", 2, 3, PredictorMode::linear, 3, 0},
    {"hier4-patch", 4, 0, PredictorMode::patch, 2, 0.1},
    {"lopc-L1", 1, 0, PredictorMode::adaptive, 1, 0},
};

std::string off_text(const MeshSequence& s) {
  std::string t = "OFF\n" + std::to_string(s.vertex_count) + " " + std::to_string(s.triangle_count()) + " 0\n";
  char line[96];
  for (uint32_t v = 0; v < s.vertex_count; ++v) {
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g\n", s.positions[v * 3], s.positions[v * 3 + 1], s.positions[v * 3 + 2]);
    t += line;
  }
  for (size_t i = 0; i < s.indices.size(); i += 3)
    t += "3 " + std::to_string(s.indices[i]) + " " + std::to_string(s.indices[i + 1]) + " " + std::to_string(s.indices[i + 2]) + "\n";
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds OUTDIR\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    // Streams of the harness's own meshes.
    for (uint32_t m = 0; m < strata_fuzz::kStreamMeshCount; ++m) {
      const MeshSequence s = strata_fuzz::stream_mesh(m, 9);
      for (const Config& c : kConfigs) {
        DecomposeOptions d;
        d.layer_count = c.layers;
        const Layers layers = decompose(s.indices.data(), s.indices.size(), s.vertex_count, d);
        EncodeOptions o;
        o.bits = 8;
        o.group_size = c.group_size;
        o.keyframe_interval = c.keyframes;
        o.predictor = c.predictor;
        o.rdo_lambda = c.rdo;
        const std::vector<uint8_t> bytes = serialize(encode_sequence(s, layers, o));
        const std::string name = "mesh" + std::to_string(m) + "-" + c.name;
        write_bytes(out / "stream" / (name + "-all"), {uint8_t(m), 0x00}, bytes);
        write_bytes(out / "stream" / (name + "-whole-l1"), {uint8_t(m), 0x81}, bytes);
        write_bytes(out / "stream" / (name + "-l2"), {uint8_t(m), 0x02}, bytes);
      }
    }
    // glTF sequences: plain and compressed.
    struct Seq {
      const char* name;
      MeshSequence s;
    };
    const Seq seqs[] = {
        {"sphere", synth::closed_surface(1, 5)},
        {"cloth", synth::cloth_sheet(4, 4)},
        {"components", synth::components(0, 3, true)},
        {"seam", synth::uv_seam_cylinder(6, 3, 4)},
    };
    const fs::path tmp = out / "tmp";
    fs::create_directories(tmp);
    fs::create_directories(out / "gltf");
    for (const Seq& q : seqs) {
      const gltf::Document plain = gltf::make_sequence_document(q.s);
      gltf::write_document(plain, (out / "gltf" / (std::string(q.name) + ".glb")).string());
      gltf::WriteOptions embed;
      embed.embed_buffers = true;
      gltf::write_document(plain, (out / "gltf" / (std::string(q.name) + ".gltf")).string(), embed);
      int variant = 0;
      for (const Config& c : kConfigs) {
        container::ContainerOptions o;
        o.codec.bits = 8;
        o.codec.group_size = c.group_size;
        o.codec.keyframe_interval = c.keyframes;
        o.codec.predictor = c.predictor;
        o.codec.rdo_lambda = c.rdo;
        o.layers.layer_count = c.layers;
        const container::EncodeResult r = container::encode_document(plain, o);
        const std::string name = std::string(q.name) + "-" + c.name + ((variant++ % 2) ? ".gltf" : ".glb");
        gltf::WriteOptions w = container::write_options();
        w.embed_buffers = true;
        gltf::write_document(r.document, (tmp / name).string(), w);
        const std::vector<uint8_t> bytes = read_bytes(tmp / name);
        for (const char* h : {"container", "c_api", "gltf"}) write_bytes(out / h / name, {}, bytes);
      }
      // OBJ / OFF of the first frame.
      const std::string obj = io::format_obj(q.s, 0);
      write_bytes(out / "mesh_text" / (std::string(q.name) + ".obj"), {0}, std::vector<uint8_t>(obj.begin(), obj.end()));
      const std::string off = off_text(q.s);
      write_bytes(out / "mesh_text" / (std::string(q.name) + ".off"), {1}, std::vector<uint8_t>(off.begin(), off.end()));
      // The whole sequence as point caches.
      write_bytes(out / "point_cache" / (std::string(q.name) + ".pc2"), {0}, io::format_point_cache(q.s, io::PointCacheFormat::pc2));
      std::vector<uint8_t> mdd = io::format_point_cache(q.s, io::PointCacheFormat::mdd);
      write_bytes(out / "point_cache" / (std::string(q.name) + ".mdd"), {1}, mdd);
      // Blender's exporter: a copy of frame 0 before it (the rest frame, which readers skip).
      const auto frame0 = mdd.begin() + std::ptrdiff_t(8 + 4 * q.s.frame_count());
      const std::vector<uint8_t> rest(frame0, frame0 + std::ptrdiff_t(size_t(q.s.vertex_count) * 12));
      mdd.insert(frame0, rest.begin(), rest.end());
      write_bytes(out / "point_cache" / (std::string(q.name) + "-rest.mdd"), {1}, mdd);
    }
    fs::remove_all(tmp);
  } catch (const std::exception& e) {
    std::cerr << "make_seeds: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
