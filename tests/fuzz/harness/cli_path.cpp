// The cli entry point (entry_points.h): what `strata decode`, `strata info` and `strata encode`
// do with a file (tools/strata/decode.cpp, info.cpp, encode.cpp), from memory: parse_document
// with external_files = false where the CLI calls read_document, repack + GLB framing in memory
// where it calls write_document. The memory caps are held to their word here, inside the harness:
// a PeakMemoryWatch (allocation_limit.h) aborts the run as soon as the bytes live at once exceed
// the cap given to the library plus kMemoryMargin. Built only into fuzz_cli and test_fuzz, which
// replace operator new with the counting one.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "../allocation_limit.h"
#include "common/error.h"
#include "container/container.h"
#include "entry_points.h"
#include "glb.h"
#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/sequence.h"

namespace strata_fuzz {

using namespace strata;
using nlohmann::json;

namespace {

// The cap the CLI path gets (decode's --max-memory). Smaller than the other entry points' so the
// watch fires long before libFuzzer's -rss_limit_mb and runs stay fast.
constexpr uint64_t kCliMaxMemory = uint64_t(32) << 20;
// What the harness allows above a cap: the JSON tree of a <= 64 KB input, copies of its
// buffers, Draco's and meshopt's scratch. Fixed, so a cap that holds only per primitive or per
// buffer (issue 18: 1000 meshopt fallback buffers, a primitive repeated 200 times) is a finding.
constexpr uint64_t kMemoryMargin = uint64_t(32) << 20;
// The encoder's cap (ContainerOptions::max_memory, the CLI's `encode --max-memory`): the watch
// around encode_document below holds it.
constexpr uint64_t kEncodeMaxMemory = kCliMaxMemory;
// Work budget of the encode path (vertex-frames, as kMaxVertexFrames for the decoders, but
// encoding costs far more per vertex-frame): larger inputs are not encoded. Each primitive counts
// at least kEncodePrimitiveCost (its decomposition, Draco coding and KG decode cost that much
// even when tiny: 489 copies of one small primitive took over 20 s under the sanitizers).
constexpr uint64_t kMaxEncodeVertexFrames = uint64_t(1) << 18;
constexpr uint64_t kEncodePrimitiveCost = 2048;

uint64_t watch_limit(uint64_t cap) { return cap == 0 ? 0 : cap + kMemoryMargin; }

// Thrown where the CLI would succeed but give a wrong or unreadable answer: a finding.
struct WrongAnswer : std::logic_error {
  using std::logic_error::logic_error;
};

gltf::Document parse(const std::vector<uint8_t>& bytes, const char* name) {
  return gltf::parse_document(bytes.data(), bytes.size(), "", name, /*external_files=*/false);
}

// What write_document puts in a .glb, without the file (external images are not read here).
std::vector<uint8_t> glb_bytes(const gltf::Document& document, const gltf::WriteOptions& options) {
  const gltf::Document packed = gltf::repack(document, options);
  GltfParts parts;
  parts.glb = true;
  parts.json = packed.json.dump();
  if (!packed.buffers.empty()) parts.bin = packed.buffers[0];
  return join_gltf(parts);
}

// `strata decode IN -o OUT.glb` (defaults: all layers, normals) or, for odd-sized inputs,
// `strata info IN` (read_sequences, which decodes without normals, and list_compressed),
// at the harness's cap instead of the default 1 GiB, as the CLI runs them: the document read
// under the cap and moved into the decode. `doc` gets the input parsed again, as `strata encode`
// reads it, for the encode path.
void decode_or_info(const uint8_t* data, size_t size, gltf::Document& doc, bool& parsed) {
  const bool info = (size & 1) != 0;
  container::DecodeOptions o;
  o.normals = !info;
  o.max_memory = kCliMaxMemory;
  gltf::Document decoded;
  {
    PeakMemoryWatch watch(watch_limit(kCliMaxMemory), info ? "strata info (parse, decode, sequences)"
                                                            : "strata decode --max-memory (parse, decode)");
    gltf::Document input = gltf::parse_document(data, size, "", "fuzz.glb", /*external_files=*/false, kCliMaxMemory);
    parsed = true;
    if (info) {
      container::read_sequences(input, kCliMaxMemory);
      container::list_compressed(input);
    } else {
      decoded = container::decode_document(std::move(input), o);
    }
  }
  doc = gltf::parse_document(data, size, "", "fuzz.glb", /*external_files=*/false, kCliMaxMemory);
  if (!info) glb_bytes(decoded, {});
}

// Vertex-frames the encoder would code: per primitive, its POSITION count x (1 + morph targets),
// at least kEncodePrimitiveCost. A POSITION the reader would refuse counts only that (the
// encoder's refusal is part of what is fuzzed).
uint64_t encode_work(const gltf::Document& doc) {
  const json* meshes = doc.json.contains("meshes") ? &doc.json["meshes"] : nullptr;
  if (!meshes || !meshes->is_array()) return 0;
  uint64_t total = 0;
  for (const json& mesh : *meshes) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (const json& prim : mesh["primitives"]) {
      if (!prim.is_object() || !prim.contains("attributes") || !prim["attributes"].is_object()) continue;
      uint64_t work = 0;
      const json& position = prim["attributes"].value("POSITION", json());
      const size_t targets = prim.contains("targets") && prim["targets"].is_array() ? prim["targets"].size() : 0;
      if (position.is_number_unsigned() && position.get<uint64_t>() <= uint64_t(INT32_MAX)) {
        try {
          work = uint64_t(gltf::accessor_info(doc, position.get<int>()).count) * (1 + targets);
        } catch (const Error&) {
        }
      }
      total += std::max(work, kEncodePrimitiveCost);
    }
  }
  return total;
}

// The cheap end of every setting the CLI offers (8 bits, no error search, one thread), the
// frame order, RDO and layer count varied by the input size.
container::ContainerOptions cheap_encode_options(size_t size) {
  container::ContainerOptions o;
  o.max_memory = kEncodeMaxMemory;
  o.codec.bits = 8;
  o.codec.group_size = 1u << ((size >> 1) & 3);
  o.codec.rdo_lambda = (size & 8) ? 0.075 : 0;
  o.layers.layer_count = 1 + int((size >> 4) % 3);
  return o;
}

// `strata encode IN -o OUT.glb`, then `strata decode OUT.glb`: strata's own output must read back
// with every compressed primitive's vertices and frames (a refusal there is a finding too).
void encode_and_decode_again(const gltf::Document& doc, size_t size) {
  require(encode_work(doc) <= kMaxEncodeVertexFrames, "over the harness's encode work budget");
  container::EncodeResult r;
  {
    PeakMemoryWatch watch(watch_limit(kEncodeMaxMemory), "strata encode");
    r = container::encode_document(doc, cheap_encode_options(size));
  }
  if (r.primitives.empty()) return;  // the CLI stops here: nothing to compress
  const std::vector<uint8_t> file = glb_bytes(r.document, container::write_options());
  try {
    container::DecodeOptions o;
    o.max_memory = kCliMaxMemory;
    gltf::Document decoded;
    {
      PeakMemoryWatch watch(watch_limit(kCliMaxMemory), "strata decode of strata encode's output");
      decoded = container::decode_document(parse(file, "encoded.glb"), o);
    }
    const std::vector<gltf::SequencePrimitive> sequences = gltf::extract_sequences(decoded);
    for (const container::PrimitiveReport& p : r.primitives) {
      bool found = false;
      for (const gltf::SequencePrimitive& s : sequences)
        found |= s.mesh == p.mesh && s.primitive == p.primitive && s.sequence.vertex_count == p.vertices &&
                 s.sequence.frame_count() == p.frames;
      if (!found)
        throw WrongAnswer("mesh " + std::to_string(p.mesh) + " primitive " + std::to_string(p.primitive) +
                          " does not decode to its " + std::to_string(p.vertices) + " vertices x " +
                          std::to_string(p.frames) + " frames");
    }
    glb_bytes(decoded, {});
  } catch (const Error& e) {
    throw WrongAnswer(std::string("strata encode's output is refused by decode: ") + e.what());
  }
}

}  // namespace

bool cli(const uint8_t* data, size_t size) {
  gltf::Document doc;
  bool parsed = false;
  const bool read = refused_or([&] { decode_or_info(data, size, doc, parsed); });
  if (!parsed) return false;
  if (container::is_compressed(doc)) return read;  // `strata encode` refuses compressed input
  return refused_or([&] { encode_and_decode_again(doc, size); }) && read;
}

}  // namespace strata_fuzz
