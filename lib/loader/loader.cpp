// The public loader (lib/include/strata/strata.h) over the container and codec modules: every
// strata::Error and std::exception is caught at the API boundary and returned as a Status.
#include <algorithm>
#include <cstring>
#include <mutex>
#include <new>

#include "common/error.h"
#include "container/container.h"
#include "container/internal.h"
#include "gltf/accessor.h"
#include "gltf/internal.h"
#include "gltf/json_util.h"
#include "gltf/sequence_internal.h"
#include "strata/strata.h"

namespace strata {

using nlohmann::json;

namespace {

ErrorCode code_of(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::corrupt: return ErrorCode::corrupt;
    case ErrorKind::unsupported: return ErrorCode::unsupported;
    case ErrorKind::memory_limit: return ErrorCode::memory_limit;
    case ErrorKind::invalid_argument: return ErrorCode::invalid_argument;
    case ErrorKind::io: return ErrorCode::io;
  }
  return ErrorCode::corrupt;
}

Status invalid(std::string message) { return Status::failure(std::move(message), ErrorCode::invalid_argument); }

// Any other exception comes from reading the file (nlohmann::json's, std::length_error on a size
// no check caught): corrupt data.
template <class F>
Status guarded(F&& body) {
  try {
    body();
    return {};
  } catch (const std::bad_alloc&) {
    return Status::failure("out of memory", ErrorCode::memory_limit);
  } catch (const Error& e) {
    return Status::failure(e.what(), code_of(e.kind()));
  } catch (const std::exception& e) {
    return Status::failure(e.what(), ErrorCode::corrupt);
  }
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= bytes[i + 2];
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

}  // namespace

struct File::Impl {
  // One compressed primitive. Open reads what the JSON and the stream header say (info, where the
  // data is); the rest is built on its first use (Impl::use), under `build`, and never changed
  // after that, so threads read it freely.
  struct Prim {
    PrimitiveInfo info;
    std::string where;  // "meshes[m].primitives[p]", for messages
    container::detail::ParsedExtension ext;
    StreamHeader header;
    std::vector<ChunkView> chunks;  // into doc.buffers
    int indices_accessor = -1;
    std::vector<std::pair<std::string, int>> attribute_accessors;  // static attributes (not POSITION)
    // Stored morph targets by name (NORMAL, TANGENT): one accessor per target, -1 where absent.
    std::map<std::string, std::vector<int>> stored_targets;

    std::mutex build;
    bool built = false;
    std::vector<uint32_t> indices;  // glTF vertex numbering
    container::detail::Weld weld;   // glTF vertices -> the stream's points
    Layers layers;                  // of the points
    std::vector<Attribute> attributes;
    std::vector<float> frame0;  // all layers, per glTF vertex
    std::vector<uint32_t> layer_vertex_counts;  // glTF vertices per layer
  };
  // decode_frame's streamed decoder of one primitive, kept between calls so that frames k, k+1,
  // ... cost one frame each: O(V * group size) memory per primitive.
  struct Cursor {
    std::mutex mutex;
    std::unique_ptr<SequenceDecoder> decoder;
    uint32_t max_layer = 0;
    uint32_t next_frame = 0;  // the frame decoder->next() gives next (display order)
    std::vector<float> frame;
  };
  gltf::Document doc;
  std::vector<std::unique_ptr<Prim>> prims;  // a const Impl still builds them (the pointees are not const)
  mutable std::vector<std::unique_ptr<Cursor>> cursors;  // one per primitive
  uint64_t max_memory = OpenOptions{}.max_memory;

  // Primitive `index` (< prims.size()), built if this is its first use. Throws Error when its
  // data is inconsistent (then every use throws it again).
  const Prim& use(size_t index) const;
};

struct FrameDecoder::State {
  std::shared_ptr<const File::Impl> file;  // keeps the chunks alive
  const File::Impl::Prim* prim = nullptr;
  std::unique_ptr<SequenceDecoder> decoder;
  std::vector<uint32_t> kept;   // empty: all vertices
  std::vector<float> frame;     // points * 3 (next)
  std::vector<int32_t> grid;    // points * 3 (next_grid)
  bool deltas = false;
  uint32_t first = 0, last = 0;
  uint32_t vertex_count = 0;
  Status failed;  // the first error: a decoder that failed is not continued

  // Decodes the next frame of the range with decode(frame index) -> false after the last one
  // (which fills `frame` or `grid`), then write() writes it out.
  template <class Decode, class Write>
  Status step(uint32_t* frame_index, bool* done, Decode decode, Write write);
};

namespace {

// Only-JSON documents with external buffers: the document with them replaced by data: URIs from
// the loader, so the gltf reader needs no file system. Empty (the input is read as it is) for a GLB
// or a document without external buffers.
std::vector<uint8_t> inline_buffers(const uint8_t* data, size_t size, const BufferLoader& loader, uint64_t max_memory) {
  if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) return {};
  MemoryBudget budget(max_memory);
  json root = gltf::detail::parse_json(data, size, "input", budget);  // depth-limited: dump() recurses
  if (!root.is_object() || !root.contains("buffers") || !root["buffers"].is_array()) return {};
  bool changed = false;
  for (json& b : root["buffers"]) {
    if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string()) continue;
    std::string uri = b["uri"].get<std::string>();
    if (uri.compare(0, 5, "data:") == 0) continue;
    // The same rule as for files beside a document (no scheme, no absolute path, no "..", no NUL),
    // before the application's loader ever sees the name.
    const std::string name = gltf::detail::relative_uri_path(uri, "external buffer");
    std::vector<uint8_t> bytes;
    require(loader && loader(name, &bytes), "external buffer '" + uri + "' is not available", ErrorKind::io);
    budget.take(bytes.size() / 3 * 4 + 4, "external buffers");
    b["uri"] = "data:application/octet-stream;base64," + base64(bytes);
    changed = true;
  }
  if (!changed) return {};
  std::string text = root.dump();
  return std::vector<uint8_t>(text.begin(), text.end());
}

// Reads the document and lists its compressed primitives: what the JSON and each stream header
// say, checked, without building any primitive (Impl::use does that).
void open_document(const uint8_t* data, size_t size, const BufferLoader& loader, File::Impl& impl) {
  const std::vector<uint8_t> inlined = inline_buffers(data, size, loader, impl.max_memory);
  if (!inlined.empty()) {
    data = inlined.data();
    size = inlined.size();
  }
  impl.doc = gltf::parse_document(data, size, "", "input", /*external_files=*/false, impl.max_memory);
  gltf::Document& doc = impl.doc;
  // What the open and the builds keep beyond the input: decoded buffers (Draco, meshopt), then per
  // primitive its frame 0, connectivity and decomposition (from the declared counts: a build
  // never needs more than this check allowed).
  uint64_t held = 0;
  for (const auto& b : doc.buffers) held += b.size();
  held = held > size ? held - size : 0;
  auto take = [&](uint64_t amount, const char* what) {
    if (held + amount > impl.max_memory) refuse_memory(held + amount, impl.max_memory, what);
    held += amount;
  };
  take(0, "decoded buffers");
  require(container::is_compressed(doc), "the file does not use STRATA_morph_compression", ErrorKind::unsupported);
  for (const char* key : {"extensionsRequired"})
    if (doc.json.contains(key))
      for (const json& e : doc.json[key]) {
        std::string n = e.is_string() ? e.get<std::string>() : std::string();
        require(n == container::kExtensionName || n == "KHR_mesh_quantization" || n.compare(0, 13, "KHR_materials") == 0 ||
                    n == "KHR_texture_transform" || n == "KHR_texture_basisu" || n == "EXT_texture_webp",
                "the file requires extension " + n + ", which this loader does not support", ErrorKind::unsupported);
      }
  for (const container::CompressedInfo& c : container::list_compressed(doc)) {
    auto owned = std::make_unique<File::Impl::Prim>();
    File::Impl::Prim& p = *owned;
    const json& prim = doc.json["meshes"][size_t(c.mesh)]["primitives"][size_t(c.primitive)];
    p.where = "meshes[" + std::to_string(c.mesh) + "].primitives[" + std::to_string(c.primitive) + "]";
    const std::string& where = p.where;
    p.ext = container::detail::parse_extension(doc, prim["extensions"][container::kExtensionName], where);
    p.header = p.ext.header;
    p.chunks = p.ext.chunks;
    const size_t accessors = gltf::detail::array_size(doc.json, "accessors", doc.name);
    const json* attributes = gltf::detail::member(prim, "attributes");
    require(attributes && attributes->is_object(), where + ": has no attributes");
    const size_t position = gltf::detail::get_index(*attributes, "POSITION", accessors, where + ".attributes");
    const size_t V = gltf::accessor_info(doc, int(position)).count;
    require(V <= UINT32_MAX, where + ": too many vertices");
    require(!prim.contains("mode") || (prim["mode"].is_number_integer() && prim["mode"].get<int64_t>() == 4),
            where + ": must be a triangle list (mode 4)", ErrorKind::unsupported);
    require(prim.contains("indices"), where + ": has no indices");
    p.indices_accessor = int(gltf::detail::get_index(prim, "indices", accessors, where));
    const size_t index_count = gltf::accessor_info(doc, p.indices_accessor).count;
    require(index_count % 3 == 0, where + ": index count is not a multiple of 3");
    require(prim.contains("targets") && prim["targets"].is_array() && prim["targets"].size() + 1 == p.header.frame_count,
            where + ": the number of morph targets does not match the stream's frames");
    // Decomposition: a few tens of bytes per vertex and index; frame 0, the seam groups, the weld.
    take(uint64_t(V) * (64 + 12 + 8) + uint64_t(index_count) * 48, "connectivity and decomposition");
    for (auto it = attributes->begin(); it != attributes->end(); ++it) {
      if (it.key() == "POSITION") continue;
      const int index = int(gltf::detail::index_value(*it, accessors, where + ".attributes." + it.key()));
      gltf::AccessorInfo ai = gltf::accessor_info(doc, index);
      require(ai.count == V && ai.components <= 4, where + ".attributes." + it.key() + ": not a per-vertex attribute");
      p.attribute_accessors.emplace_back(it.key(), index);
    }
    for (const char* name : {"NORMAL", "TANGENT"}) {
      std::vector<int> per_target;
      bool any = false;
      for (size_t t = 0; t < prim["targets"].size(); ++t) {
        const json* slot = prim["targets"][t].is_object() ? gltf::detail::member(prim["targets"][t], name) : nullptr;
        const std::string tw = where + ".targets[" + std::to_string(t) + "]." + name;
        const int acc = slot ? int(gltf::detail::index_value(*slot, accessors, tw)) : -1;
        if (acc >= 0) {
          gltf::AccessorInfo ai = gltf::accessor_info(doc, acc);
          require(ai.count == V && ai.components == 3, tw + ": not a VEC3 per vertex");
          require(p.ext.stored_normals || std::string(name) != "NORMAL",
                  tw + ": a stored NORMAL target, but the extension does not say \"normals\": \"stored\"");
          any = true;
        }
        per_target.push_back(acc);
      }
      if (any) p.stored_targets[name] = per_target;
    }
    PrimitiveInfo& info = p.info;
    info.tangent_targets = p.stored_targets.count("TANGENT") > 0;
    if (p.ext.stored_normals)
      info.normals = p.stored_targets.count("NORMAL") ? "stored" : "";
    else if (attributes->contains("NORMAL"))
      info.normals = "regenerated";
    info.mesh = c.mesh;
    info.primitive = c.primitive;
    const json& mesh = doc.json["meshes"][size_t(c.mesh)];
    if (mesh.contains("name") && mesh["name"].is_string()) info.name = mesh["name"].get<std::string>();
    info.vertex_count = uint32_t(V);
    info.triangle_count = uint32_t(index_count / 3);
    info.frame_count = p.header.frame_count;
    info.layer_count = p.header.layer_count;
    info.layer_bytes = c.layer_bytes;
    info.step = p.header.step;
    info.error_bound = p.header.error_bound;
    auto times = gltf::detail::animation_frame_times(doc, size_t(c.mesh), p.header.frame_count - 1);
    info.times = times ? *times : gltf::detail::default_frame_times(p.header.frame_count);
    impl.prims.push_back(std::move(owned));
    impl.cursors.push_back(std::make_unique<File::Impl::Cursor>());
  }
}

// The rest of a listed primitive: connectivity, weld, decomposition, static attributes, frame 0.
void build_primitive(const gltf::Document& doc, uint64_t max_memory, File::Impl::Prim& p) {
  const std::string& where = p.where;
  p.attributes.clear();  // every other field is assigned below
  p.weld = container::detail::primitive_weld(p.ext, p.info.vertex_count, where);
  const uint32_t V = p.weld.vertex_count;  // glTF vertices (the stream codes p.weld.point_count points)
  p.indices = gltf::read_indices(doc, p.indices_accessor);
  for (uint32_t i : p.indices) require(i < V, where + ": index out of range");
  DecomposeOptions d;
  d.layer_count = int(p.header.layer_count);
  const std::vector<uint32_t> point_triangles = container::detail::point_indices(p.weld, p.indices);
  p.layers = decompose(point_triangles.data(), point_triangles.size(), p.weld.point_count, d);
  check_layers_match(p.header, p.layers);
  for (const auto& [name, index] : p.attribute_accessors) {
    const gltf::AccessorInfo ai = gltf::accessor_info(doc, index);
    Attribute a;
    a.name = name;
    a.component_type = ai.component_type;
    a.components = ai.components;
    a.normalized = ai.normalized;
    a.data = container::detail::accessor_bytes(doc, index);
    p.attributes.push_back(std::move(a));
  }
  // glTF vertices per layer (a point's copies are in its layer).
  p.layer_vertex_counts.assign(p.header.layer_count, 0);
  for (uint32_t v = 0; v < V; ++v) ++p.layer_vertex_counts[p.layers.layer_of_vertex[p.weld.point_of_vertex[v]] - 1];
  // Frame 0 (deltas and normals' seam groups).
  SequenceDecoder decoder(p.header, p.chunks, p.layers, p.header.layer_count, max_memory);
  std::vector<float> points(size_t(p.header.vertex_count) * 3);
  uint32_t index = 0;
  require(decoder.next(points.data(), &index) && index == 0, "the stream does not start with frame 0");
  p.frame0 = container::detail::gather_positions(points, p.weld.point_count, 1, p.weld.point_of_vertex);
}

}  // namespace

const File::Impl::Prim& File::Impl::use(size_t index) const {
  Prim& p = *prims[index];
  std::lock_guard<std::mutex> lock(p.build);
  if (!p.built) {
    build_primitive(doc, max_memory, p);  // a failure leaves built false: the next use tries again, failing the same way
    p.built = true;
  }
  return p;
}

namespace {

// The glTF vertices of layers 1..max_layer (those of their points); empty for all layers.
std::vector<uint32_t> kept_vertices(const File::Impl::Prim& p, uint32_t max_layer) {
  std::vector<uint32_t> kept;
  if (max_layer >= p.header.layer_count) return kept;
  for (uint32_t v = 0; v < p.weld.vertex_count; ++v)
    if (p.layers.layer_of_vertex[p.weld.point_of_vertex[v]] <= max_layer) kept.push_back(v);
  return kept;
}

// The LOD triangles of layers 1..max_layer (< L) over the kept vertices: each point drawn as its
// first glTF vertex, renumbered to its place in `kept`.
std::vector<uint32_t> lod_triangles(const File::Impl::Prim& p, uint32_t max_layer, const std::vector<uint32_t>& kept) {
  std::vector<uint32_t> renumber(p.weld.vertex_count, 0);
  for (size_t i = 0; i < kept.size(); ++i) renumber[kept[i]] = uint32_t(i);
  std::vector<uint32_t> tri = p.layers.lod_indices[max_layer - 1];
  for (uint32_t& i : tri) i = renumber[p.weld.vertex_of_point[i]];
  return tri;
}

uint32_t clamp_layer(const File::Impl::Prim& p, uint32_t max_layer) {
  return max_layer == 0 || max_layer > p.header.layer_count ? p.header.layer_count : max_layer;
}

// The kept glTF vertices of a decoded frame (all `vertex_count` when `kept` is empty) to the
// caller's buffer: vertex i at out + i * stride bytes (0: tightly packed), coordinate k of glTF
// vertex v as value(v, k).
template <class T, class Value>
void write_vertices(const std::vector<uint32_t>& kept, uint32_t vertex_count, size_t stride, void* out, Value value) {
  const size_t n = kept.empty() ? vertex_count : kept.size();
  if (stride == 0) stride = 3 * sizeof(T);
  uint8_t* bytes = static_cast<uint8_t*>(out);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = kept.empty() ? uint32_t(i) : kept[i];
    const T xyz[3] = {value(v, 0), value(v, 1), value(v, 2)};
    std::memcpy(bytes + i * stride, xyz, sizeof xyz);
  }
}

// One decoded frame (all points) to the caller's buffer: each kept glTF vertex its point's
// position, as positions or as deltas to frame 0.
void write_frame(const File::Impl::Prim& p, const std::vector<uint32_t>& kept, bool deltas, const std::vector<float>& frame,
                 float* out, size_t stride = 0) {
  const float* base = p.frame0.data();
  write_vertices<float>(kept, p.weld.vertex_count, stride, out, [&](uint32_t v, size_t k) {
    const float position = frame[size_t(p.weld.point_of_vertex[v]) * 3 + k];
    return deltas ? container::detail::target_delta(base[size_t(v) * 3 + k], position) : position;
  });
}

}  // namespace

File::File() = default;
File::~File() = default;
File::File(File&&) noexcept = default;
File& File::operator=(File&&) noexcept = default;

Status File::open(const uint8_t* data, size_t size, const BufferLoader& loader, File* out, const OpenOptions& options) {
  if (!out) return invalid("no output File given");
  return guarded([&] {
    require(data != nullptr || size == 0, "no data");
    auto impl = std::make_shared<Impl>();
    impl->max_memory = options.max_memory;
    open_document(data, size, loader, *impl);
    out->impl_ = std::move(impl);
  });
}

Status File::open(const uint8_t* data, size_t size, const std::map<std::string, std::vector<uint8_t>>& buffers,
                  File* out, const OpenOptions& options) {
  BufferLoader loader = [&buffers](const std::string& uri, std::vector<uint8_t>* bytes) {
    auto it = buffers.find(uri);
    if (it == buffers.end()) return false;
    *bytes = it->second;
    return true;
  };
  return open(data, size, loader, out, options);
}

size_t File::primitive_count() const { return impl_ ? impl_->prims.size() : 0; }

const PrimitiveInfo& File::primitive(size_t index) const {
  static const PrimitiveInfo empty{};
  if (!impl_ || index >= impl_->prims.size()) return empty;
  return impl_->prims[index]->info;
}

Status File::decode_static(size_t index, uint32_t max_layer, StaticMesh* out) const {
  if (!impl_ || index >= impl_->prims.size() || !out) return invalid("no such primitive");
  return guarded([&] {
    const Impl::Prim& p = impl_->use(index);
    uint32_t l = clamp_layer(p, max_layer);
    StaticMesh m;
    m.original_vertex = kept_vertices(p, l);
    if (m.original_vertex.empty()) {
      m.vertex_count = p.weld.vertex_count;
      m.indices = p.indices;
      m.attributes = p.attributes;
    } else {
      m.vertex_count = uint32_t(m.original_vertex.size());
      m.indices = lod_triangles(p, l, m.original_vertex);
      for (const Attribute& a : p.attributes) {
        Attribute s = a;
        size_t element = a.data.size() / p.weld.vertex_count;
        s.data.resize(m.original_vertex.size() * element);
        for (size_t i = 0; i < m.original_vertex.size(); ++i)
          std::memcpy(s.data.data() + i * element, a.data.data() + size_t(m.original_vertex[i]) * element, element);
        m.attributes.push_back(std::move(s));
      }
    }
    *out = std::move(m);
  });
}

Status File::layer_vertex_counts(size_t index, std::vector<uint32_t>* out) const {
  if (!impl_ || index >= impl_->prims.size() || !out) return invalid("no such primitive");
  return guarded([&] { *out = impl_->use(index).layer_vertex_counts; });
}

Status File::decode_indices(size_t index, uint32_t max_layer, uint32_t* out, size_t capacity, size_t* count) const {
  if (!impl_ || index >= impl_->prims.size() || !count) return invalid("no such primitive");
  return guarded([&] {
    const Impl::Prim& p = impl_->use(index);
    const uint32_t l = clamp_layer(p, max_layer);
    const std::vector<uint32_t> lod = l < p.header.layer_count ? lod_triangles(p, l, kept_vertices(p, l)) : std::vector<uint32_t>();
    const std::vector<uint32_t>& indices = l < p.header.layer_count ? lod : p.indices;
    *count = indices.size();
    if (out) std::copy_n(indices.begin(), std::min(capacity, indices.size()), out);
  });
}

Status File::decode_attribute(size_t index, uint32_t max_layer, const std::string& name, void* out, size_t capacity,
                              size_t* bytes, Attribute* layout) const {
  if (!impl_ || index >= impl_->prims.size() || !bytes) return invalid("no such primitive");
  return guarded([&] {
    const Impl::Prim& p = impl_->use(index);
    auto a = std::find_if(p.attributes.begin(), p.attributes.end(), [&](const Attribute& x) { return x.name == name; });
    require(a != p.attributes.end(), "no static attribute " + name, ErrorKind::invalid_argument);
    if (layout) {
      layout->name = a->name;
      layout->component_type = a->component_type;
      layout->components = a->components;
      layout->normalized = a->normalized;
      layout->data.clear();
    }
    const std::vector<uint32_t> kept = kept_vertices(p, clamp_layer(p, max_layer));
    const size_t element = p.weld.vertex_count ? a->data.size() / p.weld.vertex_count : 0;
    *bytes = kept.empty() ? a->data.size() : kept.size() * element;
    if (!out) return;
    uint8_t* to = static_cast<uint8_t*>(out);
    if (kept.empty()) std::copy_n(a->data.begin(), std::min(capacity, a->data.size()), to);
    for (size_t i = 0; i < kept.size() && (i + 1) * element <= capacity; ++i)
      std::memcpy(to + i * element, a->data.data() + size_t(kept[i]) * element, element);
  });
}

Status File::decode_frame(size_t index, uint32_t frame, uint32_t max_layer, bool deltas, float* out) const {
  if (!out) return invalid("no output buffer");
  if (!impl_ || index >= impl_->prims.size()) return invalid("no such primitive");
  const Impl::Prim& p = *impl_->prims[index];
  if (frame >= p.header.frame_count) return invalid("frame " + std::to_string(frame) + " is out of range");
  Impl::Cursor& c = *impl_->cursors[index];
  std::unique_lock<std::mutex> lock(c.mutex, std::try_to_lock);
  if (!lock.owns_lock()) {
    // Another thread is using the kept decoder: decode this frame with a decoder of its own.
    FrameDecoder d;
    Status s = d.open(*this, index, max_layer, deltas, frame, frame + 1);
    if (!s) return s;
    uint32_t f = 0;
    bool done = false;
    s = d.next(out, &f, &done);
    if (s && done) return invalid("frame " + std::to_string(frame) + " is out of range");
    return s;
  }
  Status status = guarded([&] {
    impl_->use(index);  // p, built
    uint32_t l = clamp_layer(p, max_layer);
    if (!c.decoder || c.max_layer != l) {
      c.decoder.reset();
      c.frame.resize(size_t(p.header.vertex_count) * 3);
      c.decoder = std::make_unique<SequenceDecoder>(p.header, p.chunks, p.layers, l, impl_->max_memory);
      c.max_layer = l;
      c.next_frame = 0;
    }
    if (c.next_frame != frame) c.decoder->seek(frame);  // not the continuation of the last call
    uint32_t f = 0;
    require(c.decoder->next(c.frame.data(), &f) && f == frame, "the stream did not give frame " + std::to_string(frame));
    c.next_frame = f + 1;
    write_frame(p, kept_vertices(p, l), deltas, c.frame, out);
  });
  if (!status) c.decoder.reset();  // a failed decoder is not continued
  return status;
}

Status File::compute_normals(size_t index, uint32_t max_layer, const float* positions, float* normals) const {
  if (!impl_ || index >= impl_->prims.size() || !positions || !normals) return invalid("no such primitive");
  return guarded([&] {
    const Impl::Prim& p = impl_->use(index);
    uint32_t l = clamp_layer(p, max_layer);
    std::vector<uint32_t> kept = kept_vertices(p, l);
    if (kept.empty()) {
      std::vector<uint32_t> groups = container::position_groups(p.frame0.data(), p.weld.vertex_count);
      container::vertex_normals(positions, p.weld.vertex_count, p.indices.data(), p.indices.size(), groups, normals);
      return;
    }
    std::vector<float> base = container::detail::gather_positions(p.frame0, p.weld.vertex_count, 1, kept);
    std::vector<uint32_t> tri = lod_triangles(p, l, kept);
    std::vector<uint32_t> groups = container::position_groups(base.data(), uint32_t(kept.size()));
    container::vertex_normals(positions, uint32_t(kept.size()), tri.data(), tri.size(), groups, normals);
  });
}

Status File::decode_target(size_t index, uint32_t frame, uint32_t max_layer, const std::string& name, float* out) const {
  if (!impl_ || index >= impl_->prims.size() || !out) return Status::failure("no such primitive", ErrorCode::invalid_argument);
  const Impl::Prim& p = *impl_->prims[index];
  if (frame >= p.header.frame_count)
    return Status::failure("frame " + std::to_string(frame) + " is out of range", ErrorCode::invalid_argument);
  return guarded([&] {
    impl_->use(index);  // p, built
    const uint32_t l = clamp_layer(p, max_layer);
    const std::vector<uint32_t> kept = kept_vertices(p, l);
    const size_t count = kept.empty() ? p.weld.vertex_count : kept.size();
    auto stored = p.stored_targets.find(name);
    const bool regenerated = name == "NORMAL" && p.info.normals == "regenerated";
    require(stored != p.stored_targets.end() || regenerated, "the primitive has no " + name + " morph targets");
    if (frame == 0) {
      std::fill(out, out + count * 3, 0.0f);
      return;
    }
    if (!regenerated) {
      const int acc = stored->second[frame - 1];
      if (acc < 0) {  // this target has none: zeros
        std::fill(out, out + count * 3, 0.0f);
        return;
      }
      const std::vector<float> all = gltf::read_accessor_floats(impl_->doc, acc);
      if (kept.empty()) std::copy(all.begin(), all.end(), out);
      for (size_t i = 0; i < kept.size(); ++i) std::memcpy(out + i * 3, &all[size_t(kept[i]) * 3], 3 * sizeof(float));
      return;
    }
    // Frames 0 and `frame` of the kept vertices (a coarse layer never depends on finer ones, so
    // frame 0 of all layers has them), over the triangles strata decode uses for them.
    std::vector<float> frames =
        kept.empty() ? p.frame0 : container::detail::gather_positions(p.frame0, p.weld.vertex_count, 1, kept);
    frames.resize(2 * count * 3);
    const Status s = decode_frame(index, frame, l, false, frames.data() + count * 3);
    require(s.ok, s.message);
    const std::vector<uint32_t> tri = kept.empty() ? p.indices : lod_triangles(p, l, kept);
    const std::vector<float> target = container::regenerated_normal_targets(frames.data(), uint32_t(count), 2, tri);
    std::copy(target.begin(), target.end(), out);
  });
}

FrameDecoder::FrameDecoder() = default;
FrameDecoder::~FrameDecoder() = default;
FrameDecoder::FrameDecoder(FrameDecoder&&) noexcept = default;
FrameDecoder& FrameDecoder::operator=(FrameDecoder&&) noexcept = default;

Status FrameDecoder::open(const File& file, size_t index, uint32_t max_layer, bool deltas, uint32_t first, uint32_t last) {
  state_.reset();
  if (!file.impl_ || index >= file.impl_->prims.size()) return invalid("no such primitive");
  return guarded([&] {
    auto s = std::make_unique<State>();
    s->file = file.impl_;
    s->prim = &file.impl_->use(index);
    const File::Impl::Prim& p = *s->prim;
    uint32_t l = clamp_layer(p, max_layer);
    s->kept = kept_vertices(p, l);
    s->vertex_count = s->kept.empty() ? p.weld.vertex_count : uint32_t(s->kept.size());
    s->deltas = deltas;
    s->first = first;
    s->last = last == 0 ? p.header.frame_count : std::min(last, p.header.frame_count);
    s->frame.resize(size_t(p.header.vertex_count) * 3);
    s->decoder = std::make_unique<SequenceDecoder>(p.header, p.chunks, p.layers, l, file.impl_->max_memory);
    if (s->first > 0 && s->first < s->last) s->decoder->seek(s->first);
    state_ = std::move(s);
  });
}

uint32_t FrameDecoder::vertex_count() const { return state_ ? state_->vertex_count : 0; }

template <class Decode, class Write>
Status FrameDecoder::State::step(uint32_t* frame_index, bool* done, Decode decode, Write write) {
  if (!failed) return failed;
  failed = guarded([&] {
    *done = false;
    uint32_t f = 0;
    // Frames come out in display order from `first` on (open and seek go there).
    if (first >= last || !decode(&f) || f >= last) {
      *done = true;
      return;
    }
    if (frame_index) *frame_index = f;
    write();
  });
  return failed;
}

Status FrameDecoder::seek(uint32_t frame) {
  if (!state_) return invalid("decoder not open");
  State& s = *state_;
  if (!s.failed) return s.failed;
  if (frame < s.first || frame >= s.last)
    return invalid("seek to frame " + std::to_string(frame) + ", outside the decoder's frames [" + std::to_string(s.first) +
                   ", " + std::to_string(s.last) + ")");
  s.failed = guarded([&] { s.decoder->seek(frame); });
  return s.failed;
}

Status FrameDecoder::next(float* out, uint32_t* frame, bool* done, size_t stride) {
  if (!state_ || !out || !done) return invalid("decoder not open");
  if (stride != 0 && stride < 3 * sizeof(float)) return invalid("stride below 12 bytes");
  State& s = *state_;
  return s.step(frame, done, [&](uint32_t* f) { return s.decoder->next(s.frame.data(), f); },
                [&] { write_frame(*s.prim, s.kept, s.deltas, s.frame, out, stride); });
}

Status FrameDecoder::next_grid(int32_t* out, uint32_t* frame, bool* done, size_t stride) {
  if (!state_ || !out || !done) return invalid("decoder not open");
  if (stride != 0 && stride < 3 * sizeof(int32_t)) return invalid("stride below 12 bytes");
  State& s = *state_;
  if (s.deltas) return invalid("grid output is for positions, not deltas");
  s.grid.resize(s.frame.size());
  return s.step(frame, done, [&](uint32_t* f) { return s.decoder->next_grid(s.grid.data(), f); }, [&] {
    const container::detail::Weld& weld = s.prim->weld;
    write_vertices<int32_t>(s.kept, weld.vertex_count, stride, out,
                            [&](uint32_t v, size_t k) { return s.grid[size_t(weld.point_of_vertex[v]) * 3 + k]; });
  });
}

}  // namespace strata
