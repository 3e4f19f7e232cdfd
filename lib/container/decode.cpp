// decode_document: a compressed document (Draco already decoded by the gltf reader) back into
// standard glTF: POSITION = frame 0 of the stream, one float POSITION delta target per further
// frame, NORMAL targets regenerated from the decoded positions unless the file stores them
// ("normals": "stored": its NORMAL and TANGENT targets are ordinary accessors and stay).
//
// With max_layer < L the primitive becomes the coarser mesh of layers 1..max_layer: its LOD
// connectivity over the vertices of those layers, renumbered in their original order, with
// every per-vertex accessor (attributes and targets) cut down to them.
#include <algorithm>

#include "common/error.h"
#include "container/container.h"
#include "container/internal.h"
#include "gltf/json_util.h"
#include "gltf/accessor.h"
#include "gltf/prune.h"

namespace strata::container {

using detail::json;

namespace {

// Cuts a per-vertex accessor down to the kept vertices (in place, new bufferView). Elements
// are padded to 4 bytes (glTF's alignment of vertex attributes, e.g. int8 VEC3 normal targets).
void subset_accessor(gltf::Document& doc, int index, const std::vector<uint32_t>& kept) {
  gltf::AccessorInfo info = gltf::accessor_info(doc, index);
  std::vector<uint8_t> bytes = detail::accessor_bytes(doc, index);
  const size_t element = detail::component_size(info.component_type) * size_t(info.components);
  const size_t stride = (element + 3) / 4 * 4;
  std::vector<uint8_t> out(kept.size() * stride, 0);
  for (size_t i = 0; i < kept.size(); ++i)
    std::copy(bytes.begin() + std::ptrdiff_t(size_t(kept[i]) * element),
              bytes.begin() + std::ptrdiff_t(size_t(kept[i] + 1) * element), out.begin() + std::ptrdiff_t(i * stride));
  detail::set_raw_data(doc, index, out, kept.size(), 34962);
  json& a = doc.json["accessors"][size_t(index)];
  if (stride != element) doc.json["bufferViews"][a["bufferView"].get<size_t>()]["byteStride"] = stride;
  if (info.component_type == 5126 && (a.contains("min") || a.contains("max")))
    detail::float_min_max(reinterpret_cast<const float*>(out.data()), kept.size(), info.components, &a["min"], &a["max"]);
  else if (a.contains("min") || a.contains("max")) {
    // Optional for these attributes; dropped rather than recomputed in stored integer units.
    a.erase("min");
    a.erase("max");
  }
}

// Rewrites exact min/max of a float accessor that declares them (Draco-quantized attributes no
// longer match the encoder's input values).
void refresh_min_max(gltf::Document& doc, int index) {
  json& a = doc.json["accessors"][size_t(index)];
  if (a.value("componentType", 0) != 5126 || !(a.contains("min") || a.contains("max"))) return;
  gltf::AccessorInfo info = gltf::accessor_info(doc, index);
  std::vector<float> f = gltf::read_accessor_floats(doc, index);
  detail::float_min_max(f.data(), info.count, info.components, &a["min"], &a["max"]);
}

// Bytes of the buffers a document holds.
uint64_t buffer_bytes(const gltf::Document& doc) {
  uint64_t b = 0;
  for (const auto& buffer : doc.buffers) b += buffer.size();
  return b;
}

// The memory one primitive's decode takes, from its header's counts before anything is
// allocated: `kept` stays in the document (the POSITION and NORMAL targets written into it);
// `working` is needed meanwhile (all decoded frames, again when cut down to fewer layers, and the
// targets once more for the growth of the buffer they are appended to).
struct PrimitiveMemory {
  uint64_t kept = 0, working = 0;
};

uint32_t layers_to_decode(const StreamHeader& h, const DecodeOptions& options) {
  return options.max_layer == 0 ? h.layer_count : std::min(options.max_layer, h.layer_count);
}

// Whether the decode writes regenerated NORMAL targets for the primitive (spec: "Normals and
// tangents"): it has a NORMAL attribute and its extension does not say "normals": "stored".
bool regenerates_normals(const json& prim, const DecodeOptions& options) {
  const json* attributes = gltf::detail::member(prim, "attributes");
  if (!options.normals || !attributes || !gltf::detail::member(*attributes, "NORMAL")) return false;
  const json* extensions = gltf::detail::member(prim, "extensions");
  const json* ext = extensions ? gltf::detail::member(*extensions, kExtensionName) : nullptr;
  return !(ext && detail::stores_normals(*ext));
}

// `vertex_count`: the glTF vertices (the POSITION count), which differ from the stream's points
// (the header's count) only when the primitive has a weld map.
PrimitiveMemory primitive_memory(const StreamHeader& h, uint64_t vertex_count, const json& prim, const DecodeOptions& options) {
  const uint32_t max_layer = layers_to_decode(h, options);
  const bool welded = vertex_count != h.vertex_count;
  uint64_t kept_vertices = 0;
  for (uint32_t l = 0; l < max_layer; ++l) kept_vertices += h.layer_vertex_counts[l];
  if (welded) kept_vertices = vertex_count;  // the glTF vertices of those points: at most all
  const uint64_t point_bytes = uint64_t(h.frame_count) * h.vertex_count * 3 * sizeof(float);
  const uint64_t kept_bytes = uint64_t(h.frame_count) * kept_vertices * 3 * sizeof(float);
  const bool normals = regenerates_normals(prim, options);
  PrimitiveMemory memory;
  memory.kept = kept_bytes * (normals ? 2 : 1);
  memory.working = point_bytes + (max_layer < h.layer_count || welded ? kept_bytes : 0) + memory.kept;
  return memory;
}

// `decoder_memory`: the cap left for the stream decoder's own working memory.
// Gives the primitive its own copy of every accessor it shares with anything else (another
// primitive, a target, a sampler): decoding rewrites them in place, and a file may legally let
// two primitives share their POSITION or targets.
void own_primitive_accessors(gltf::Document& doc, std::vector<size_t>& refs, json& prim, const std::string& where) {
  auto own_members = [&](json& object, const std::string& at) {
    for (auto it = object.begin(); it != object.end(); ++it) *it = detail::own_accessor(doc, refs, *it, at + "." + it.key());
  };
  if (prim.contains("attributes") && prim["attributes"].is_object()) own_members(prim["attributes"], where + ".attributes");
  if (prim.contains("indices")) prim["indices"] = detail::own_accessor(doc, refs, prim["indices"], where + ".indices");
  if (prim.contains("targets") && prim["targets"].is_array())
    for (size_t t = 0; t < prim["targets"].size(); ++t)
      if (prim["targets"][t].is_object()) own_members(prim["targets"][t], where + ".targets[" + std::to_string(t) + "]");
}

void decode_primitive(gltf::Document& doc, std::vector<size_t>& refs, size_t m, size_t p, const DecodeOptions& options,
                      uint64_t decoder_memory) {
  json& prim = doc.json["meshes"][m]["primitives"][p];
  std::string where = doc.name + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
  own_primitive_accessors(doc, refs, prim, where);
  std::string ew = where + ".extensions." + kExtensionName;
  detail::ParsedExtension ext = detail::parse_extension(doc, prim["extensions"][kExtensionName], ew);
  const StreamHeader& h = ext.header;
  const size_t F = h.frame_count;
  const size_t accessors = gltf::detail::array_size(doc.json, "accessors", doc.name);

  const auto [position, position_count] = detail::position_accessor(doc, prim, where);
  // glTF vertex v shows the stream's point weld.point_of_vertex[v] (spec: "Welded vertices").
  const detail::Weld weld = detail::primitive_weld(ext, position_count, ew);
  const uint32_t V = weld.vertex_count;  // glTF vertices
  const uint32_t W = weld.point_count;   // stream points
  require(prim.contains("targets") && prim["targets"].is_array() && prim["targets"].size() + 1 == F,
          where + ": " + std::to_string(prim.contains("targets") ? prim["targets"].size() : 0) +
              " morph targets, the stream has " + std::to_string(F) + " frames (one target per frame after the first)");
  require(!prim.contains("mode") || (prim["mode"].is_number_integer() && prim["mode"].get<int64_t>() == 4),
          where + ": must be a triangle list (mode 4)");
  require(prim.contains("indices"), where + ": has no indices (Draco decoding should have given them)");
  if (!ext.stored_normals)
    for (const json& t : prim["targets"])
      require(!t.is_object() || !t.contains("NORMAL"),
              where + ": a morph target has NORMAL, but the extension does not say \"normals\": \"stored\"");
  const int index_accessor = int(gltf::detail::get_index(prim, "indices", accessors, where));
  std::vector<uint32_t> indices = gltf::read_indices(doc, index_accessor);
  require(indices.size() % 3 == 0, where + ": index count is not a multiple of 3");
  for (uint32_t i : indices) require(i < V, where + ": index " + std::to_string(i) + " out of range");

  DecomposeOptions dopt;
  dopt.layer_count = int(h.layer_count);
  const std::vector<uint32_t> point_triangles = detail::point_indices(weld, indices);
  Layers layers = decompose(point_triangles.data(), point_triangles.size(), W, dopt);
  try {
    check_layers_match(h, layers);
  } catch (const Error& e) {
    throw Error(ew + ": " + e.what());
  }
  const uint32_t max_layer = layers_to_decode(h, options);

  // All frames, streamed one at a time into the frame-major array the targets are cut from.
  std::vector<float> frames(F * size_t(W) * 3);
  {
    SequenceDecoder decoder(h, ext.chunks, layers, max_layer, decoder_memory);
    std::vector<float> frame(size_t(W) * 3);
    uint32_t index = 0;
    size_t decoded = 0;
    try {
      while (decoder.next(frame.data(), &index)) {
        require(index < F, "frame index out of range");
        std::copy(frame.begin(), frame.end(), frames.begin() + std::ptrdiff_t(size_t(index) * W * 3));
        ++decoded;
      }
    } catch (const Error& e) {
      throw Error(ew + ": " + e.what());
    }
    require(decoded == F, ew + ": decoded " + std::to_string(decoded) + " of " + std::to_string(F) + " frames");
  }

  // The vertices and triangles that remain: the glTF vertices of the decoded points, and the LOD
  // triangles with each point drawn as its first glTF vertex.
  std::vector<uint32_t> kept;  // new vertex -> old vertex
  std::vector<uint32_t> tri = indices;
  uint32_t KV = V;
  if (max_layer < h.layer_count) {
    std::vector<uint32_t> renumber(V, 0xffffffffu);
    for (uint32_t v = 0; v < V; ++v)
      if (layers.layer_of_vertex[weld.point_of_vertex[v]] <= max_layer) {
        renumber[v] = uint32_t(kept.size());
        kept.push_back(v);
      }
    tri = layers.lod_indices[max_layer - 1];
    for (uint32_t& i : tri) i = renumber[weld.vertex_of_point[i]];
    KV = uint32_t(kept.size());
    require(!tri.empty(), ew + ": layer " + std::to_string(max_layer) + " has no triangles");
    const int acc = index_accessor;
    json& ia = doc.json["accessors"][size_t(acc)];
    ia.erase("min");
    ia.erase("max");
    int type = KV < 255 ? 5121 : KV < 65535 ? 5123 : 5125;
    std::vector<uint8_t> bytes(tri.size() * detail::component_size(type));
    for (size_t i = 0; i < tri.size(); ++i)
      for (size_t b = 0; b < detail::component_size(type); ++b) bytes[i * detail::component_size(type) + b] = uint8_t(tri[i] >> (8 * b));
    ia["componentType"] = type;
    detail::set_raw_data(doc, acc, bytes, tri.size(), 34963);
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
      if (it.key() != "POSITION")
        subset_accessor(doc, int(gltf::detail::index_value(*it, accessors, where + ".attributes." + it.key())), kept);
    for (json& t : prim["targets"])
      for (auto it = t.begin(); it != t.end(); ++it)
        if (it.key() != "POSITION")
          subset_accessor(doc, int(gltf::detail::index_value(*it, accessors, where + ".targets." + it.key())), kept);
  }
  if (!kept.empty() || !weld.identity()) {
    std::vector<uint32_t> point_of_output(KV);
    for (uint32_t i = 0; i < KV; ++i) point_of_output[i] = weld.point_of_vertex[kept.empty() ? i : kept[i]];
    frames = detail::gather_positions(frames, W, F, point_of_output);
  }
  const size_t per_frame = size_t(KV) * 3;

  detail::set_float_data(doc, position, frames.data(), KV, 3, true, 34962);
  std::vector<float> delta(per_frame);
  for (size_t k = 1; k < F; ++k) {
    json& t = prim["targets"][k - 1];
    const std::string tw = where + ".targets[" + std::to_string(k - 1) + "]";
    require(t.is_object(), tw + ": must be an object");
    const int ti = int(gltf::detail::get_index(t, "POSITION", accessors, tw));
    require(gltf::accessor_info(doc, ti).count == V, tw + ".POSITION: count differs from the vertex count");
    for (size_t i = 0; i < per_frame; ++i) delta[i] = detail::target_delta(frames[i], frames[k * per_frame + i]);
    detail::set_float_data(doc, ti, delta.data(), KV, 3, true, 34962);
  }

  // Regenerated NORMAL targets: the change of the regenerated normal from frame 0, added to the
  // primitive's own NORMAL (so frame 0 shows exactly the authored normals).
  if (regenerates_normals(prim, options)) {
    const std::vector<float> targets = regenerated_normal_targets(frames.data(), KV, F, tri);
    for (size_t k = 1; k < F; ++k)
      prim["targets"][k - 1]["NORMAL"] =
          gltf::add_float_accessor(doc, targets.data() + (k - 1) * per_frame, KV, "VEC3", false, 34962);
  }
  prim["extensions"].erase(kExtensionName);
  if (prim["extensions"].empty()) prim.erase("extensions");
}

}  // namespace

gltf::Document decode_document(gltf::Document doc, const DecodeOptions& options) {
  MemoryBudget budget(options.max_memory);
  budget.take(buffer_bytes(doc), "the input document");
  if (!is_compressed(doc)) return doc;
  const std::vector<size_t> input_references = gltf::accessor_reference_counts(doc.json);  // for the pruning
  // The cap is the file's: every primitive's need, from its header, is taken before any is
  // decoded (list_compressed also refuses streams that share bytes, so no stream is decoded twice).
  const std::vector<CompressedInfo> compressed = list_compressed(doc);
  uint64_t working = 0;
  for (const CompressedInfo& c : compressed) {
    const json& prim = doc.json["meshes"][size_t(c.mesh)]["primitives"][size_t(c.primitive)];
    const PrimitiveMemory memory = primitive_memory(c.header, c.vertex_count, prim, options);
    budget.take(memory.kept, "decoded frames and their morph targets");
    working = std::max(working, memory.working);
  }
  budget.take(working, "decoded frames and their morph targets");
  std::vector<size_t> refs = input_references;
  for (const CompressedInfo& c : compressed)
    decode_primitive(doc, refs, size_t(c.mesh), size_t(c.primitive), options, budget.left());
  // Draco-decoded attributes (of every primitive, static ones too) are quantized values now:
  // their declared bounds must follow.
  const size_t accessors = gltf::detail::array_size(doc.json, "accessors", doc.name);
  if (doc.json.contains("meshes") && doc.json["meshes"].is_array())
    for (const json& mesh : doc.json["meshes"]) {
      if (!mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (const json& prim : mesh["primitives"])
        if (prim.contains("attributes") && prim["attributes"].is_object())
          for (const json& a : prim["attributes"])
            if (auto index = gltf::detail::find_index(&a, accessors)) refresh_min_max(doc, int(*index));
    }
  gltf::detail::remove_extension_declaration(doc.json, kExtensionName);
  gltf::prune_unused_accessors(doc, input_references);
  return doc;
}

std::vector<gltf::SequencePrimitive> read_sequences(const gltf::Document& document, uint64_t max_memory) {
  // One cap for the whole read: the caller's document, the decoded copy, the frames extracted.
  MemoryBudget budget(max_memory);
  budget.take(buffer_bytes(document), "the input document");
  if (!is_compressed(document)) return gltf::extract_sequences(document, budget.left());
  DecodeOptions o;
  o.normals = false;
  o.max_memory = budget.left();
  const gltf::Document decoded = decode_document(document, o);
  budget.take(buffer_bytes(decoded), "the decoded document");
  return gltf::extract_sequences(decoded, budget.left());
}

}  // namespace strata::container
