// The fuzz entry points (entry_points.h).
#include "entry_points.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "codec/codec.h"
#include "codec/stream.h"
#include "common/error.h"
#include "container/container.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "io/io.h"
#include "layers/layers.h"
#include "stream_meshes.h"
#include "strata/strata_c.h"

namespace strata_fuzz {

using namespace strata;

namespace {

std::mutex cache_lock;

// Stream mesh `mesh` (one frame: only its connectivity is used), made once.
const MeshSequence& cached_mesh(uint32_t mesh) {
  static std::map<uint32_t, MeshSequence> meshes;
  std::lock_guard<std::mutex> guard(cache_lock);
  auto m = meshes.find(mesh);
  if (m == meshes.end()) m = meshes.emplace(mesh, stream_mesh(mesh, 1)).first;
  return m->second;
}

// Its decomposition into `layers` layers, computed once.
const Layers& cached_layers(uint32_t mesh, uint32_t layers) {
  const MeshSequence& s = cached_mesh(mesh);
  static std::map<std::pair<uint32_t, uint32_t>, Layers> cache;
  std::lock_guard<std::mutex> guard(cache_lock);
  auto it = cache.find({mesh, layers});
  if (it == cache.end()) {
    DecomposeOptions o;
    o.layer_count = int(layers);
    it = cache.emplace(std::make_pair(mesh, layers), decompose(s.indices.data(), s.indices.size(), s.vertex_count, o)).first;
  }
  return it->second;
}

}  // namespace

bool gltf(const uint8_t* data, size_t size) {
  return refused_or([&] {
    gltf::Document doc = gltf::parse_document(data, size, "", "fuzz.glb", /*external_files=*/false, kMaxMemory);
    std::vector<gltf::SequencePrimitive> seqs = gltf::extract_sequences(doc);
    for (const gltf::SequencePrimitive& p : seqs) require(p.sequence.vertex_count > 0 || p.sequence.positions.empty(), "empty");
  });
}

bool mesh_text(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  return refused_or([&] {
    io::MeshFrame f = (data[0] & 1) ? io::parse_off(text, "fuzz.off") : io::parse_obj(text, "fuzz.obj");
    for (uint32_t i : f.indices) require(i < f.vertex_count(), "index out of range after parsing");
  });
}

bool point_cache(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const bool mdd = (data[0] & 1) != 0;
  const double fps = std::array<double, 4>{io::kDefaultFps, 24, 1, 1e-30}[(data[0] >> 1) & 3];
  const std::vector<uint8_t> file(data + 1, data + size);
  return refused_or([&] {
    io::PointCache cache = mdd ? io::parse_mdd(file, "fuzz.mdd") : io::parse_pc2(file, "fuzz.pc2", fps);
    // What a parsed cache promises (io.h): one time per frame, V finite xyz per frame.
    const size_t frames = cache.times.size();
    if (frames == 0 || cache.point_count == 0 || cache.positions.size() != frames * cache.point_count * 3)
      throw std::logic_error("point cache: counts do not match the positions");
    for (float v : cache.positions)
      if (!std::isfinite(v)) throw std::logic_error("point cache: a non-finite position was accepted");
    // Its first frame as the base mesh, one triangle (no triangle when there are fewer than 3 points).
    io::MeshFrame base;
    base.positions.assign(cache.positions.begin(), cache.positions.begin() + size_t(cache.point_count) * 3);
    if (cache.point_count >= 3) base.indices = {0, 1, 2};
    const MeshSequence s = io::apply_point_cache(std::move(cache), base, "fuzz", "base");
    for (io::PointCacheFormat format : {io::PointCacheFormat::pc2, io::PointCacheFormat::mdd}) {
      std::vector<uint8_t> bytes;
      try {
        bytes = io::format_point_cache(s, format);
      } catch (const Error&) {
        continue;  // PC2 refuses frame times that are not evenly spaced
      }
      // What strata writes it reads: a refusal here is a finding, not a refusal of the input.
      io::PointCache back;
      try {
        back = format == io::PointCacheFormat::mdd ? io::parse_mdd(bytes, "back.mdd")
                                                   : io::parse_pc2(bytes, "back.pc2", io::kDefaultFps);
      } catch (const Error& e) {
        throw std::logic_error(std::string("point cache: a written cache does not read back: ") + e.what());
      }
      if (back.positions.size() != s.positions.size() ||
          std::memcmp(back.positions.data(), s.positions.data(), s.positions.size() * sizeof(float)) != 0)
        throw std::logic_error("point cache: written positions read back different");
    }
  });
}

bool stream(const uint8_t* data, size_t size) {
  if (size < 2) return false;
  const uint32_t mesh = data[0] % kStreamMeshCount;
  const uint8_t mode = data[1];
  return refused_or([&] {
    Stream s = parse_stream(data + 2, size - 2);
    require(s.header.vertex_count == cached_mesh(mesh).vertex_count, "stream is not for this mesh");
    const Layers& layers = cached_layers(mesh, s.header.layer_count);
    // Layer limit: 1..L from the mode byte (0 = all).
    const uint32_t L = s.header.layer_count;
    const uint32_t max_layer = (mode & 0x1f) == 0 ? L : 1 + (mode & 0x1f) % L;
    uint64_t vertices = 0;
    for (uint32_t l = 0; l < max_layer; ++l) vertices += s.header.layer_vertex_counts[l];
    require(vertices * s.header.frame_count <= kMaxVertexFrames, "over the harness's work budget");
    if (mode & 0x80) {
      std::vector<float> all = decode_sequence(s, layers, max_layer);
      require(all.size() == size_t(s.header.frame_count) * s.header.vertex_count * 3, "short decode");
      return;
    }
    std::vector<ChunkView> chunks;
    for (const auto& c : s.layer_chunks) chunks.push_back({c.data(), c.size()});
    SequenceDecoder decoder(s.header, chunks, layers, max_layer, kMaxMemory);
    std::vector<int32_t> grid(size_t(s.header.vertex_count) * 3);
    std::vector<float> positions(grid.size());
    uint32_t frame = 0, expected = 0;
    // Alternate the grid and float outputs (both public).
    while ((expected & 1) ? decoder.next(positions.data(), &frame) : decoder.next_grid(grid.data(), &frame)) {
      require(frame == expected, "frames out of display order");
      ++expected;
    }
    require(expected == s.header.frame_count, "decoder stopped early");
  });
}

bool container(const uint8_t* data, size_t size) {
  return refused_or([&] {
    gltf::Document doc = gltf::parse_document(data, size, "", "fuzz.glb", /*external_files=*/false, kMaxMemory);
    if (!container::is_compressed(doc)) return;
    container::DecodeOptions o;
    o.max_layer = uint32_t(size % 4);  // 0 (all layers) or 1..3
    o.normals = (size & 4) == 0;
    o.max_memory = kMaxMemory;
    for (const container::CompressedInfo& c : container::list_compressed(doc)) {
      uint64_t vertices = 0;
      for (uint32_t l = 0; l < c.header.layer_count && (o.max_layer == 0 || l < o.max_layer); ++l)
        vertices += c.header.layer_vertex_counts[l];
      require(vertices * c.header.frame_count <= kMaxVertexFrames, "over the harness's work budget");
    }
    gltf::Document out = container::decode_document(doc, o);
    gltf::extract_sequences(out);
    gltf::repack(out, container::write_options());
  });
}

bool c_api(const uint8_t* data, size_t size) {
  // External buffers: every URI gets the same small buffer, so .gltf inputs reach the decoder.
  static const uint8_t external[64] = {0};
  auto callback = [](void*, const char*, const uint8_t** bytes, size_t* n) -> int {
    *bytes = external;
    *n = sizeof(external);
    return 0;
  };
  char error[256];
  strata_file* file = strata_open_with_limit(data, size, callback, nullptr, kMaxMemory, error, sizeof(error));
  if (!file) return false;
  bool ok = true;
  for (size_t p = 0; p < strata_primitive_count(file); ++p) {
    strata_primitive_info info;
    if (strata_get_primitive_info(file, p, &info) != 0) {
      ok = false;
      continue;
    }
    const uint32_t max_layer = uint32_t(size % (info.layer_count + 1));  // 0 = all
    const uint32_t V = strata_vertex_count(file, p, max_layer);
    if (uint64_t(strata_vertex_count(file, p, 0)) * info.frame_count > kMaxVertexFrames) {
      ok = false;
      continue;
    }
    size_t count = 0;
    if (strata_decode_indices(file, p, max_layer, nullptr, 0, &count, error, sizeof(error)) == 0) {
      std::vector<uint32_t> indices(count);
      ok &= strata_decode_indices(file, p, max_layer, indices.data(), indices.size(), &count, error, sizeof(error)) == 0;
    } else {
      ok = false;
    }
    for (const char* name : {"NORMAL", "TEXCOORD_0", "COLOR_0"}) {
      size_t bytes = 0;
      int type = 0, components = 0;
      if (strata_decode_attribute(file, p, max_layer, name, nullptr, 0, &bytes, &type, &components, error, sizeof(error)) != 0)
        continue;
      std::vector<uint8_t> values(bytes);
      ok &= strata_decode_attribute(file, p, max_layer, name, values.data(), values.size(), &bytes, nullptr, nullptr, error,
                                    sizeof(error)) == 0;
    }
    std::vector<float> frame(size_t(V) * 3), normals(frame.size());
    strata_decoder* decoder = strata_decoder_create(file, p, max_layer, int(size & 1), 0, 0, error, sizeof(error));
    if (decoder) {
      uint32_t index = 0;
      int r;
      while ((r = strata_decoder_next(decoder, frame.data(), &index, error, sizeof(error))) == 1) {
      }
      ok &= r == 0;
      // Back into the middle: the seek restarts at that frame's segment.
      if (r == 0 && info.frame_count > 0)
        ok &= strata_decoder_seek(decoder, info.frame_count / 2, error, sizeof(error)) == 0 &&
              strata_decoder_next(decoder, frame.data(), &index, error, sizeof(error)) == 1;
      strata_decoder_destroy(decoder);
    } else {
      ok = false;
    }
    if (info.frame_count > 0)
      ok &= strata_decode_frame(file, p, info.frame_count - 1, max_layer, 0, frame.data(), error, sizeof(error)) == 0 &&
            strata_compute_normals(file, p, max_layer, frame.data(), normals.data(), error, sizeof(error)) == 0;
  }
  strata_close(file);
  return ok;
}

}  // namespace strata_fuzz
