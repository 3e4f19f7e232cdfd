// stream_tool: encodes and decodes strata streams for the cross-build determinism test
// (tests/determinism) and runs the corrupt-stream loop of the fuzz test (tests/fuzz).
//
// The same source is compiled several times, with different compilers and flags, into build trees
// of its own (tests/determinism/subbuilds.cmake); the tests then compare the bytes the builds
// write. It uses only the codec's modules (common, mesh, layers, entropy, codec, synth). The copy in
// the main build also links the gltf module, only to dump a .glb into the raw .seq format below,
// which every build can read.
//
//   stream_tool encode INPUT OUTDIR CONFIG...         writes OUTDIR/CONFIG.stream and checks, in
//                                                     process, that it decodes within d/2
//   stream_tool decode INPUT INDIR OUTDIR CONFIG...   reads INDIR/CONFIG.stream, writes
//                                                     OUTDIR/CONFIG.f32 (all frames and layers)
//   stream_tool fuzz INPUT CONFIG STREAM [--cases N] [--first K] [--seed S] [--timeout-ms T]
//                    [--write FILE]                   corrupts STREAM N ways and decodes each
//   stream_tool dump-glb IN.glb OUT.seq               (main build only) first sequence of IN.glb
//   stream_tool configs                               prints the configurations of "matrix"
//
// INPUT: synth:closed_surface, synth:cloth, synth:components or FILE.seq; a suffix @N keeps the
// first N frames. CONFIG: ORDER-PREDICTOR-kK-QUANT-LN, with ORDER lopc | lbpc | hierG (group
// size G), PREDICTOR linear | patch | auto, K the key-frame interval (0 = none), QUANT q (plain
// rounding) | rdo, N the layer count (0 = automatic); e.g. lbpc-auto-k8-rdo-L0. The word
// "matrix" stands for the standard set of configurations (matrix_configs()).
//
// .seq: "STSQ", u32 vertex count V, u32 index count I, u32 frame count F, I u32 indices, F*V*3
// f32 positions, all little-endian (this tool only runs on little-endian hosts).
//
// Exit status: 0 success, 1 a check failed or a fuzz case ended in something other than a clean
// strata::Error, 2 bad usage or input, 3 a fuzz decode exceeded its time limit.
#include <signal.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/quantizer.h"
#include "common/error.h"
#include "layers/layers.h"
#include "synth/synth.h"

#ifdef STRATA_STREAM_TOOL_GLTF
#include "gltf/gltf.h"
#endif

using namespace strata;

namespace {

// ---------------------------------------------------------------------------------------------
// Files

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  require(bool(in), "cannot open " + path);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes;
}

void write_file(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), std::streamsize(size));
  require(bool(out), "cannot write " + path);
}

uint32_t get_u32(const std::vector<uint8_t>& b, size_t pos) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(b[pos + size_t(i)]) << (8 * i);
  return v;
}

void set_u32(std::vector<uint8_t>& b, size_t pos, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[pos + size_t(i)] = uint8_t(v >> (8 * i));
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

MeshSequence read_seq(const std::string& path) {
  const std::vector<uint8_t> b = read_file(path);
  require(b.size() >= 16 && std::memcmp(b.data(), "STSQ", 4) == 0, path + ": not a .seq file");
  MeshSequence s;
  s.name = path;
  s.vertex_count = get_u32(b, 4);
  const uint64_t index_count = get_u32(b, 8), frames = get_u32(b, 12);
  // Both factors < 2^32: compare before multiplying by 3 * 4 so that nothing can wrap.
  require(frames * s.vertex_count <= b.size() / 12, path + ": size does not match its header");
  const uint64_t floats = frames * s.vertex_count * 3;
  require(16 + 4 * (index_count + floats) == b.size(), path + ": size does not match its header");
  s.indices.resize(size_t(index_count));
  s.positions.resize(size_t(floats));
  std::memcpy(s.indices.data(), b.data() + 16, size_t(index_count) * 4);
  std::memcpy(s.positions.data(), b.data() + 16 + size_t(index_count) * 4, size_t(floats) * 4);
  for (uint64_t f = 0; f < frames; ++f) s.times.push_back(float(double(f) / 30));
  validate(s, path);
  return s;
}

void write_seq(const MeshSequence& s, const std::string& path) {
  std::vector<uint8_t> out = {'S', 'T', 'S', 'Q'};
  put_u32(out, s.vertex_count);
  put_u32(out, uint32_t(s.indices.size()));
  put_u32(out, uint32_t(s.frame_count()));
  for (uint32_t i : s.indices) put_u32(out, i);
  const size_t at = out.size();
  out.resize(at + s.positions.size() * 4);
  std::memcpy(out.data() + at, s.positions.data(), s.positions.size() * 4);
  write_file(path, out.data(), out.size());
}

// ---------------------------------------------------------------------------------------------
// Inputs and configurations

MeshSequence load_input(const std::string& spec) {
  std::string name = spec;
  size_t keep = 0;
  const size_t at = spec.rfind('@');
  if (at != std::string::npos) {
    name = spec.substr(0, at);
    keep = size_t(std::stoul(spec.substr(at + 1)));
    require(keep > 0, "@N needs N >= 1");
  }
  // Small, fixed synthetic sequences: big enough for several layers and every frame order.
  MeshSequence s;
  if (name == "synth:closed_surface") {
    s = synth::closed_surface(3, 24);
  } else if (name == "synth:cloth") {
    s = synth::cloth_sheet(16, 21);
  } else if (name == "synth:components") {
    s = synth::components(2, 19, true);
  } else {
    require(name.rfind("synth:", 0) != 0, "unknown synthetic input " + name);
    s = read_seq(name);
  }
  if (keep && keep < s.frame_count()) {
    s.positions.resize(keep * size_t(s.vertex_count) * 3);
    s.times.resize(keep);
  }
  return s;
}

struct Config {
  EncodeOptions encode;
  int layer_count = 0;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  size_t begin = 0;
  for (;;) {
    const size_t end = s.find(sep, begin);
    parts.push_back(s.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}

Config parse_config(const std::string& name) {
  const std::vector<std::string> p = split(name, '-');
  const std::string bad = "bad configuration '" + name + "' (want ORDER-PREDICTOR-kK-q|rdo-LN)";
  require(p.size() == 5, bad);
  Config c;
  EncodeOptions& o = c.encode;
  o.bits = 12;
  if (p[0] == "lopc") {
    o.group_size = 1;
  } else if (p[0] == "lbpc") {
    o.group_size = 2;
  } else {
    require(p[0].rfind("hier", 0) == 0 && p[0].size() > 4, bad);
    o.group_size = uint32_t(std::stoul(p[0].substr(4)));
  }
  if (p[1] == "linear") {
    o.predictor = PredictorMode::linear;
  } else if (p[1] == "patch") {
    o.predictor = PredictorMode::patch;
  } else {
    require(p[1] == "auto", bad);
    o.predictor = PredictorMode::adaptive;
  }
  require(p[2].size() > 1 && p[2][0] == 'k', bad);
  o.keyframe_interval = uint32_t(std::stoul(p[2].substr(1)));
  require(p[3] == "q" || p[3] == "rdo", bad);
  o.rdo_lambda = p[3] == "rdo" ? 0.1 : 0;
  require(p[4].size() > 1 && p[4][0] == 'L', bad);
  c.layer_count = std::stoi(p[4].substr(1));
  return c;
}

// Every frame order x {auto, patch} x key frames off/on x RDO off/on, plus linear-only and
// single-layer cases.
std::vector<std::string> matrix_configs() {
  std::vector<std::string> out;
  for (const char* order : {"lopc", "lbpc", "hier8"})
    for (const char* predictor : {"auto", "patch"})
      for (const char* key : {"k0", "k7"})
        for (const char* quant : {"q", "rdo"}) out.push_back(std::string(order) + "-" + predictor + "-" + key + "-" + quant + "-L0");
  out.push_back("lopc-linear-k0-q-L1");
  out.push_back("hier4-linear-k5-rdo-L3");
  return out;
}

std::vector<std::string> expand(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  for (const std::string& n : names) {
    if (n == "matrix") {
      for (const std::string& m : matrix_configs()) out.push_back(m);
    } else {
      out.push_back(n);
    }
  }
  return out;
}

Layers layers_for(const MeshSequence& s, const Config& c) {
  DecomposeOptions d;
  d.layer_count = c.layer_count;
  return decompose(s.indices.data(), s.indices.size(), s.vertex_count, d);
}

uint64_t fnv1a(const std::vector<uint8_t>& bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint8_t b : bytes) h = (h ^ b) * 0x100000001b3ull;
  return h;
}

// ---------------------------------------------------------------------------------------------
// encode / decode

int cmd_encode(const std::string& input, const std::string& dir, const std::vector<std::string>& configs) {
  const MeshSequence s = load_input(input);
  int failures = 0;
  std::map<int, Layers> layers;  // by layer count option
  for (const std::string& name : expand(configs)) {
    const Config c = parse_config(name);
    if (!layers.count(c.layer_count)) layers.emplace(c.layer_count, layers_for(s, c));
    const Layers& l = layers.at(c.layer_count);
    const Stream stream = encode_sequence(s, l, c.encode);
    const std::vector<uint8_t> bytes = serialize(stream);
    write_file(dir + "/" + name + ".stream", bytes.data(), bytes.size());
    // The round trip in this build: every coordinate within d/2 of the original (plus the float
    // rounding of the output), and the header states that bound.
    const Stream parsed = parse_stream(bytes.data(), bytes.size());
    const std::vector<float> decoded = decode_sequence(parsed, l, parsed.header.layer_count);
    const double d = 2 * parsed.header.error_bound;
    double worst = 0;
    bool ok = decoded.size() == s.positions.size();
    for (size_t i = 0; ok && i < decoded.size(); ++i) {
      const double e = std::fabs(double(decoded[i]) - double(s.positions[i]));
      // The float rounding of the output is relative to the output: an original 0 may decode
      // to float(step), which is not exactly step.
      const double magnitude = std::fmax(std::fabs(double(s.positions[i])), std::fabs(double(decoded[i])));
      const double bound = d * 0.5 * (1 + 1e-9) + magnitude * 1.2e-7;
      worst = std::fmax(worst, e / (d * 0.5));
      if (!(e <= bound)) {
        std::fprintf(stderr, "%s %s: coordinate %zu off by %.9g, bound %.9g\n", input.c_str(), name.c_str(), i, e, bound);
        ok = false;
      }
    }
    if (!ok) ++failures;
    std::printf("%s %s: %zu bytes, %u layers, fnv1a %016llx, max error %.4f * d/2%s\n", input.c_str(), name.c_str(),
                bytes.size(), parsed.header.layer_count, static_cast<unsigned long long>(fnv1a(bytes)), worst,
                ok ? "" : " FAILED");
  }
  return failures ? 1 : 0;
}

int cmd_decode(const std::string& input, const std::string& in_dir, const std::string& out_dir,
               const std::vector<std::string>& configs) {
  const MeshSequence s = load_input(input);
  std::map<int, Layers> layers;
  for (const std::string& name : expand(configs)) {
    const Config c = parse_config(name);
    if (!layers.count(c.layer_count)) layers.emplace(c.layer_count, layers_for(s, c));
    const std::vector<uint8_t> bytes = read_file(in_dir + "/" + name + ".stream");
    const Stream stream = parse_stream(bytes.data(), bytes.size());
    const std::vector<float> decoded = decode_sequence(stream, layers.at(c.layer_count), stream.header.layer_count);
    write_file(out_dir + "/" + name + ".f32", decoded.data(), decoded.size() * sizeof(float));
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// fuzz

// splitmix64: a fixed generator, so that a case number names the same mutation everywhere.
struct Rng {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  size_t below(size_t n) { return n ? size_t(next() % n) : 0; }
};

struct Mutation {
  std::vector<uint8_t> bytes;
  // Decode like a streaming client: header, then chunk views cut to the bytes that are there
  // (parse_stream would refuse any truncated stream before the decoder sees it).
  bool streaming = false;
  size_t drop_from_chunk = 0;  // streaming: chunk whose view is cut short (0: none)
  uint32_t layer_pick = 0;     // max_layer = 1 + layer_pick % L
  int api = 0;                 // 0 next(), 1 next_grid(), 2 decode_sequence()
  std::string what;
};

uint32_t extreme_u32(Rng& rng, uint32_t original) {
  const uint32_t values[] = {0, 1, 2, 3, 7, 1024, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFEu, 0xFFFFFFFFu,
                             original + 1, original - 1, original * 2, original / 2};
  const size_t n = sizeof(values) / sizeof(values[0]);
  const size_t k = rng.below(n + 1);
  return k < n ? values[k] : uint32_t(rng.next());
}

double extreme_f64(Rng& rng, double original) {
  const double values[] = {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           0.0, -0.0, -1.0, -original, std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::min(), 1e-300, 1e300, std::numeric_limits<double>::max(),
                           original * 1048576, original / 1048576, original * (1 + 1e-15), 1e-6, 1.0};
  return values[rng.below(sizeof(values) / sizeof(values[0]))];
}

// Overwrites one header field (layout: spec/bitstream.md section 3) with an extreme value.
void mutate_header_field(std::vector<uint8_t>& b, uint32_t layer_count, Rng& rng, std::string& what) {
  const size_t fields = 9 + 2 * size_t(layer_count);
  const size_t f = rng.below(fields);
  if (f < 4) {  // version, layer count, predictor, flags
    const size_t pos = 4 + f;
    const uint8_t values[] = {0, 1, 2, 3, 31, 32, 33, 128, 255, uint8_t(b[pos] + 1), uint8_t(b[pos] - 1)};
    b[pos] = values[rng.below(sizeof(values))];
    what += " u8@" + std::to_string(pos) + "=" + std::to_string(b[pos]);
  } else if (f == 8) {
    double step;
    std::memcpy(&step, b.data() + 24, 8);
    step = extreme_f64(rng, step);
    std::memcpy(b.data() + 24, &step, 8);
    what += " step=" + std::to_string(step);
  } else {
    // vertex, frame, group, key-frame counts at 8..20; then the layer and chunk tables at 32.
    const size_t pos = f < 8 ? 8 + 4 * (f - 4) : 32 + 4 * (f - 9);
    const uint32_t v = extreme_u32(rng, get_u32(b, pos));
    set_u32(b, pos, v);
    what += " u32@" + std::to_string(pos) + "=" + std::to_string(v);
  }
}

void flip_bits(std::vector<uint8_t>& b, size_t from, Rng& rng, std::string& what) {
  if (from >= b.size()) return;
  const size_t n = 1 + rng.below(4);
  for (size_t i = 0; i < n; ++i) {
    const size_t pos = from + rng.below(b.size() - from);
    const int bit = int(rng.below(8));
    b[pos] = uint8_t(b[pos] ^ (1u << bit));
    what += " flip@" + std::to_string(pos) + "." + std::to_string(bit);
  }
}

Mutation mutate(const std::vector<uint8_t>& original, size_t header_size, uint32_t layer_count,
                const std::vector<uint64_t>& chunk_sizes, uint64_t seed, uint64_t index) {
  Rng rng{seed * 0x2545F4914F6CDD1Dull + index};
  Mutation m;
  m.bytes = original;
  m.layer_pick = uint32_t(rng.next());
  m.api = int(rng.below(4) % 3);
  m.streaming = rng.below(2) == 0;
  std::vector<uint8_t>& b = m.bytes;
  const size_t size = b.size();
  switch (index % 11) {
    case 0:
      m.what = "bits";
      flip_bits(b, 0, rng, m.what);
      break;
    case 1:
      m.what = "chunk bits";
      flip_bits(b, header_size, rng, m.what);
      break;
    case 2: {
      m.what = "chunk bytes";
      const size_t n = 1 + rng.below(8);
      for (size_t i = 0; i < n && size > header_size; ++i) {
        const size_t pos = header_size + rng.below(size - header_size);
        b[pos] = uint8_t(rng.next());
        m.what += " @" + std::to_string(pos);
      }
      break;
    }
    case 3: {
      const size_t keep = rng.below(size);
      b.resize(keep);
      m.streaming = true;
      m.what = "truncated to " + std::to_string(keep);
      break;
    }
    case 4:
      m.what = "header";
      mutate_header_field(b, layer_count, rng, m.what);
      if (rng.below(3) == 0) mutate_header_field(b, layer_count, rng, m.what);
      break;
    case 5: {
      // A chunk's segment table (its first u32s when there are key frames), or the chunk table.
      const size_t l = rng.below(layer_count);
      size_t pos = header_size;
      for (size_t i = 0; i < l; ++i) pos += size_t(chunk_sizes[i]);
      if (rng.below(2) == 0 && chunk_sizes[l] >= 4) {
        pos += 4 * rng.below(size_t(chunk_sizes[l] / 4) < 4 ? size_t(chunk_sizes[l] / 4) : 4);
        m.what = "segment table";
      } else {
        pos = 32 + 4 * (size_t(layer_count) + l);
        m.what = "chunk table";
      }
      const uint32_t v = extreme_u32(rng, get_u32(b, pos));
      set_u32(b, pos, v);
      m.what += " u32@" + std::to_string(pos) + "=" + std::to_string(v);
      if (rng.below(2)) {
        m.streaming = true;
        m.drop_from_chunk = 1 + rng.below(layer_count);
      }
      break;
    }
    case 6: {
      const size_t pos = header_size + rng.below(size - header_size);
      const size_t n = 1 + rng.below(64);
      const int fill = int(rng.below(3));
      for (size_t i = pos; i < pos + n && i < size; ++i) b[i] = fill == 0 ? 0 : fill == 1 ? 0xFF : uint8_t(rng.next());
      m.what = "burst @" + std::to_string(pos) + " x" + std::to_string(n) + " fill " + std::to_string(fill);
      break;
    }
    case 8: {
      // A header that passes every check but does not describe the chunks: another frame order,
      // predictor, frame count or step. Decoding must run (or stop) on garbage safely.
      m.what = "plausible header";
      const uint32_t frames = get_u32(b, 12);
      for (size_t n = 1 + rng.below(2), i = 0; i < n; ++i) {
        const size_t field = rng.below(5);
        if (field == 0) {
          b[6] = uint8_t(rng.below(3));
          m.what += " predictor=" + std::to_string(b[6]);
        } else if (field == 1) {
          const uint32_t g = rng.below(2) ? uint32_t(1) << rng.below(11) : uint32_t(1 + rng.below(1024));
          set_u32(b, 16, g);
          m.what += " group=" + std::to_string(g);
        } else if (field == 2) {
          const uint32_t k = uint32_t(rng.below(size_t(frames) + 2));
          set_u32(b, 20, k);
          m.what += " keyframe=" + std::to_string(k);
        } else if (field == 3) {
          // ... up to the most the plausibility bound lets these bytes claim.
          uint64_t bytes = 0;
          for (uint64_t c : chunk_sizes) bytes += c;
          const uint32_t at_bound = uint32_t(std::min<uint64_t>(0xFFFFFFFFu, 8192 * (bytes + 16) / get_u32(b, 8)));
          const uint32_t choices[] = {1, 2, frames - 1, frames + 1, frames + 7, frames * 2, frames * 16};
          const uint32_t f = std::max<uint32_t>(1, rng.below(2) ? at_bound : choices[rng.below(7)]);
          set_u32(b, 12, f);
          m.what += " frames=" + std::to_string(f);
        } else {
          double step;
          std::memcpy(&step, b.data() + 24, 8);
          const double scales[] = {1e-300, 1e-30, 0.5, 2, 1e30, 1e300};
          step *= scales[rng.below(6)];
          if (!(step > 0 && std::isfinite(step))) step = std::numeric_limits<double>::max();
          std::memcpy(b.data() + 24, &step, 8);
          m.what += " step=" + std::to_string(step);
        }
      }
      if (rng.below(2)) flip_bits(b, header_size, rng, m.what);
      break;
    }
    case 9: {
      // Well-formed layout, wrong content: one layer chunk replaced by a copy of another (the
      // chunk table adjusted), so every segment table and rANS decoder starts on foreign bytes.
      const size_t to = rng.below(layer_count), from = rng.below(layer_count);
      std::vector<std::vector<uint8_t>> chunks;
      size_t pos = header_size;
      for (uint64_t c : chunk_sizes) {
        chunks.emplace_back(original.begin() + std::ptrdiff_t(pos), original.begin() + std::ptrdiff_t(pos + size_t(c)));
        pos += size_t(c);
      }
      chunks[to] = chunks[from];
      b.resize(header_size);
      set_u32(b, 32 + 4 * (size_t(layer_count) + to), uint32_t(chunks[to].size()));
      for (const auto& c : chunks) b.insert(b.end(), c.begin(), c.end());
      m.what = "chunk " + std::to_string(to + 1) + " := chunk " + std::to_string(from + 1);
      break;
    }
    case 10: {
      // Key frames and group size moved to other valid values, chunks untouched: the segment
      // tables are then read at the wrong granularity.
      const uint32_t frames = get_u32(b, 12);
      const uint32_t k = uint32_t(1 + rng.below(size_t(frames)));
      set_u32(b, 20, k);
      m.what = "keyframe=" + std::to_string(k);
      if (rng.below(2)) {
        const uint32_t g = uint32_t(1) << rng.below(6);
        set_u32(b, 16, g);
        m.what += " group=" + std::to_string(g);
      }
      break;
    }
    default: {
      m.what = "combined";
      if (rng.below(2)) mutate_header_field(b, layer_count, rng, m.what);
      const size_t pos = header_size + rng.below(size - header_size);
      if (rng.below(2)) {
        b.insert(b.begin() + std::ptrdiff_t(pos), uint8_t(rng.next()));
        m.what += " insert@" + std::to_string(pos);
      } else {
        b.erase(b.begin() + std::ptrdiff_t(pos));
        m.what += " erase@" + std::to_string(pos);
      }
      flip_bits(b, header_size, rng, m.what);
      m.streaming = true;
      break;
    }
  }
  return m;
}

enum Outcome { kDecoded, kCleanError, kUnclean };

// Decodes a (possibly corrupt) stream the way a client would. Only strata::Error is a clean end.
Outcome decode_untrusted(const Mutation& m, const Layers& layers, std::string& message) {
  try {
    const std::vector<uint8_t>& b = m.bytes;
    StreamHeader header;
    std::vector<ChunkView> chunks;
    Stream whole;
    if (m.streaming) {
      size_t pos = 0;
      std::vector<uint64_t> sizes;
      header = parse_header(b.data(), b.size(), &pos, &sizes);
      for (size_t l = 0; l < sizes.size(); ++l) {
        size_t n = size_t(std::min<uint64_t>(sizes[l], b.size() - pos));
        if (m.drop_from_chunk == l + 1) n /= 2;
        chunks.push_back({b.data() + pos, n});
        pos += n;
      }
    } else {
      whole = parse_stream(b.data(), b.size());
      header = whole.header;
      for (const auto& c : whole.layer_chunks) chunks.push_back({c.data(), c.size()});
    }
    const uint32_t max_layer = 1 + m.layer_pick % header.layer_count;
    const size_t frame_size = size_t(header.vertex_count) * 3;
    if (m.api == 2) {
      Stream copy;
      copy.header = header;
      for (const ChunkView& c : chunks) copy.layer_chunks.emplace_back(c.data, c.data + c.size);
      const std::vector<float> all = decode_sequence(copy, layers, max_layer);
      if (all.size() != frame_size * header.frame_count) {
        message = "decode_sequence returned " + std::to_string(all.size()) + " floats";
        return kUnclean;
      }
      return kDecoded;
    }
    SequenceDecoder decoder(header, chunks, layers, max_layer);
    std::vector<float> positions(m.api == 1 ? 0 : frame_size);
    std::vector<int32_t> grid(m.api == 1 ? frame_size : 0);
    uint32_t frame = 0, frames = 0;
    for (;;) {
      const bool more = m.api == 1 ? decoder.next_grid(grid.data(), &frame) : decoder.next(positions.data(), &frame);
      if (!more) break;
      if (frame != frames) {
        message = "frames out of order: got " + std::to_string(frame) + ", expected " + std::to_string(frames);
        return kUnclean;
      }
      ++frames;
    }
    if (frames != header.frame_count) {
      message = "decoded " + std::to_string(frames) + " frames of " + std::to_string(header.frame_count);
      return kUnclean;
    }
    return kDecoded;
  } catch (const Error& e) {
    message = e.what();
    return kCleanError;
  } catch (const std::exception& e) {
    message = std::string("non-strata exception: ") + e.what();
    return kUnclean;
  }
}

// The case being decoded, for the time-limit handler (which may only write and exit).
char g_case[512];
size_t g_case_size = 0;

// Sanitizer builds: name the case before the sanitizer's report ends the process.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));
extern "C" void on_sanitizer_death() {
  const char prefix[] = "stream_tool fuzz: sanitizer report in ";
  ssize_t ignored = write(2, prefix, sizeof(prefix) - 1);
  ignored = write(2, g_case, g_case_size);
  (void)ignored;
}

extern "C" void on_time_limit(int) {
  const char prefix[] = "stream_tool fuzz: TIME LIMIT exceeded in ";
  ssize_t ignored = write(2, prefix, sizeof(prefix) - 1);
  ignored = write(2, g_case, g_case_size);
  (void)ignored;
  _exit(3);
}

void set_timer(long ms) {
  itimerval t{};
  t.it_value.tv_sec = ms / 1000;
  t.it_value.tv_usec = (ms % 1000) * 1000;
  setitimer(ITIMER_REAL, &t, nullptr);
}

// Replaces digits by '#', so that messages differing only in a frame number count as one.
std::string message_class(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c >= '0' && c <= '9') {
      if (out.empty() || out.back() != '#') out += '#';
    } else {
      out += c;
    }
  }
  return out;
}

int cmd_fuzz(const std::string& input, const std::string& config, const std::string& stream_path,
             const std::map<std::string, std::string>& opt) {
  auto number = [&](const char* key, uint64_t fallback) {
    auto it = opt.find(key);
    return it == opt.end() ? fallback : uint64_t(std::stoull(it->second));
  };
  const uint64_t cases = number("--cases", 1000), first = number("--first", 0), seed = number("--seed", 1);
  const long timeout_ms = long(number("--timeout-ms", 10000));
  const MeshSequence s = load_input(input);
  const Layers layers = layers_for(s, parse_config(config));
  const std::vector<uint8_t> original = read_file(stream_path);
  size_t header_size = 0;
  std::vector<uint64_t> chunk_sizes;
  const StreamHeader h = parse_header(original.data(), original.size(), &header_size, &chunk_sizes);
  require(header_size < original.size(), "stream has no chunk bytes");
  signal(SIGALRM, on_time_limit);
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(on_sanitizer_death);

  uint64_t counts[3] = {0, 0, 0};
  std::map<std::string, uint64_t> messages;
  for (uint64_t i = first; i < first + cases; ++i) {
    const Mutation m = mutate(original, header_size, h.layer_count, chunk_sizes, seed, i);
    if (opt.count("--write")) write_file(opt.at("--write"), m.bytes.data(), m.bytes.size());
    const std::string label = stream_path + " case " + std::to_string(i) + " (seed " + std::to_string(seed) + "): " + m.what +
                              (m.streaming ? ", streaming" : "") +
                              (m.api == 1 ? ", next_grid" : m.api == 2 ? ", decode_sequence" : "") + "\n";
    g_case_size = std::min(label.size(), sizeof(g_case));
    std::memcpy(g_case, label.data(), g_case_size);
    std::string message;
    set_timer(timeout_ms);
    const Outcome outcome = decode_untrusted(m, layers, message);
    set_timer(0);
    ++counts[outcome];
    if (outcome == kUnclean) {
      std::fprintf(stderr, "UNCLEAN %s  -> %s\n", label.c_str(), message.c_str());
    } else if (outcome == kCleanError) {
      ++messages[message_class(message)];
    }
  }
  std::printf("%s: %llu cases, %llu decoded, %llu clean errors, %llu unclean\n", stream_path.c_str(),
              static_cast<unsigned long long>(cases), static_cast<unsigned long long>(counts[kDecoded]),
              static_cast<unsigned long long>(counts[kCleanError]), static_cast<unsigned long long>(counts[kUnclean]));
  for (const auto& [text, count] : messages) std::printf("  %6llu  %s\n", static_cast<unsigned long long>(count), text.c_str());
  return counts[kUnclean] ? 1 : 0;
}

#ifdef STRATA_STREAM_TOOL_GLTF
int cmd_dump_glb(const std::string& in, const std::string& out) {
  const std::vector<gltf::SequencePrimitive> seqs = gltf::extract_sequences(gltf::read_document(in));
  require(!seqs.empty(), in + " holds no morph-animated triangle primitive");
  write_seq(seqs[0].sequence, out);
  return 0;
}
#endif

int usage() {
  std::fprintf(stderr,
               "usage: stream_tool configs\n"
               "       stream_tool encode INPUT OUTDIR CONFIG...\n"
               "       stream_tool decode INPUT INDIR OUTDIR CONFIG...\n"
               "       stream_tool fuzz INPUT CONFIG STREAM [--cases N] [--first K] [--seed S] [--timeout-ms T] [--write FILE]\n"
               "       stream_tool dump-glb IN.glb OUT.seq   (main build only)\n"
               "see tools/stream_tool/stream_tool.cpp\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return usage();
  const std::string cmd = args[0];
  try {
    if (cmd == "configs" && args.size() == 1) {
      for (const std::string& c : matrix_configs()) std::printf("%s\n", c.c_str());
      return 0;
    }
    if (cmd == "encode" && args.size() >= 4) return cmd_encode(args[1], args[2], {args.begin() + 3, args.end()});
    if (cmd == "decode" && args.size() >= 5) return cmd_decode(args[1], args[2], args[3], {args.begin() + 4, args.end()});
    if (cmd == "fuzz" && args.size() >= 4 && args.size() % 2 == 0) {
      std::map<std::string, std::string> opt;
      for (size_t i = 4; i + 1 < args.size(); i += 2) opt[args[i]] = args[i + 1];
      return cmd_fuzz(args[1], args[2], args[3], opt);
    }
#ifdef STRATA_STREAM_TOOL_GLTF
    if (cmd == "dump-glb" && args.size() == 3) return cmd_dump_glb(args[1], args[2]);
#else
    (void)&write_seq;
#endif
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stream_tool %s: %s\n", cmd.c_str(), e.what());
    return 2;
  }
  return usage();
}
