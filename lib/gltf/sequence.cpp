// extract_sequences: mesh primitives with POSITION morph targets as MeshSequences.
//
// Frame times: a mesh sequence exported as glTF is played by a weights animation that shows one
// target at a time. When the first weights channel on a node using the mesh has keyframes that are
// all one-hot (every weight exactly 0 or 1, at most one 1), frame k's time is the first keyframe
// where target k-1 is 1 and frame 0's is the first keyframe with all weights 0. If any frame never
// shows, the times would decrease, or the animation is not one-hot (blends, or no animation at
// all), frames are spaced 1/30 s apart instead.
//
// Primitives in a mode other than 4 (triangles) are skipped: strata codes triangle meshes only,
// and points/lines/strips/fans keep playing from the untouched document.
#include <algorithm>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/json_util.h"
#include "gltf/sequence.h"
#include "gltf/sequence_internal.h"

namespace strata::gltf {

using detail::array_size;
using detail::get_index;
using detail::get_uint;
using detail::member;
using nlohmann::json;

namespace detail {

std::vector<float> default_frame_times(size_t frames) {
  std::vector<float> times(frames);
  for (size_t k = 0; k < frames; ++k) times[k] = float(k) / 30.0f;
  return times;
}

std::optional<std::vector<float>> animation_frame_times(const Document& doc, size_t mesh, size_t targets) {
  const json& root = doc.json;
  std::set<uint64_t> nodes;
  size_t node_count = array_size(root, "nodes", doc.name);
  for (size_t n = 0; n < node_count; ++n) {
    const json* m = member(root["nodes"][n], "mesh");
    if (m && detail::is_index(*m) && m->get<uint64_t>() == mesh) nodes.insert(n);
  }
  if (nodes.empty() || targets == 0) return std::nullopt;
  size_t animations = array_size(root, "animations", doc.name);
  for (size_t a = 0; a < animations; ++a) {
    const json& anim = root["animations"][a];
    const json* channels = member(anim, "channels");
    const json* samplers = member(anim, "samplers");
    if (!channels || !channels->is_array() || !samplers || !samplers->is_array()) continue;
    for (const json& channel : *channels) {
      const json* target = member(channel, "target");
      if (!target) continue;
      const json* path = member(*target, "path");
      const json* node = member(*target, "node");
      if (!path || !path->is_string() || path->get<std::string>() != "weights" || !node ||
          !detail::is_index(*node) || !nodes.count(node->get<uint64_t>()))
        continue;
      std::string where = doc.name + ": animations[" + std::to_string(a) + "]";
      const json& sampler = (*samplers)[get_index(channel, "sampler", samplers->size(), where + ".channel")];
      size_t accessors = array_size(root, "accessors", doc.name);
      std::vector<float> input = read_accessor_floats(doc, int(get_index(sampler, "input", accessors, where)));
      std::vector<float> output = read_accessor_floats(doc, int(get_index(sampler, "output", accessors, where)));
      const json* interpolation = member(sampler, "interpolation");
      bool cubic = interpolation && interpolation->is_string() && interpolation->get<std::string>() == "CUBICSPLINE";
      size_t per_key = targets * (cubic ? 3 : 1);
      if (output.size() != input.size() * per_key) return std::nullopt;
      std::vector<float> times(targets + 1, 0.0f);
      std::vector<bool> seen(targets + 1, false);
      for (size_t key = 0; key < input.size(); ++key) {
        const float* w = output.data() + key * per_key + (cubic ? targets : 0);
        size_t ones = 0, hot = 0;
        for (size_t t = 0; t < targets; ++t) {
          if (w[t] == 1.0f) {
            ++ones;
            hot = t + 1;
          } else if (w[t] != 0.0f) {
            return std::nullopt;
          }
        }
        if (ones > 1) return std::nullopt;
        if (!seen[hot]) {
          seen[hot] = true;
          times[hot] = input[key];
        }
      }
      for (size_t k = 0; k <= targets; ++k) {
        if (!seen[k]) return std::nullopt;
        if (k > 0 && times[k] < times[k - 1]) return std::nullopt;
      }
      return times;
    }
  }
  return std::nullopt;
}

}  // namespace detail

namespace {

// Required extensions strata knows do not change how positions and indices are read.
bool harmless_extension(const std::string& name) {
  static const char* kKnown[] = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_texture_basisu",
                                 "EXT_texture_webp",      "EXT_texture_avif",      "KHR_lights_punctual",
                                 "EXT_mesh_gpu_instancing", "KHR_materials_variants"};
  for (const char* k : kKnown)
    if (name == k) return true;
  return name.compare(0, 14, "KHR_materials_") == 0;
}

// Throws Error when the document requires an extension that changes how positions and indices
// are read and that strata does not understand.
void require_readable_geometry(const Document& doc) {
  const json* required = member(doc.json, "extensionsRequired");
  if (!required) return;
  require(required->is_array(), doc.name + ": extensionsRequired must be an array");
  for (const json& e : *required) {
    require(e.is_string(), doc.name + ": extensionsRequired holds a non-string");
    const std::string& name = e.get_ref<const std::string&>();
    require(harmless_extension(name),
            doc.name + ": requires extension " + name + ", which strata cannot decode (geometry would be wrong)");
  }
}

// The triangle list of a mode-4 primitive with `v` vertices: its indices, or 0,1,2,... without
// them; checked (a whole number of triangles, every index below v).
std::vector<uint32_t> triangle_indices(const Document& doc, const json& prim, size_t v, const std::string& pw) {
  std::vector<uint32_t> indices;
  if (member(prim, "indices")) {
    indices = read_indices(doc, int(get_index(prim, "indices", array_size(doc.json, "accessors", doc.name), pw)));
  } else {
    indices.resize(v);
    for (size_t i = 0; i < v; ++i) indices[i] = uint32_t(i);
  }
  require(indices.size() % 3 == 0, pw + ": index count " + std::to_string(indices.size()) + " is not a multiple of 3");
  for (size_t i = 0; i < indices.size(); ++i)
    require(indices[i] < v, pw + ": index " + std::to_string(indices[i]) + " at position " + std::to_string(i) +
                                " is out of range (vertex count " + std::to_string(v) + ")");
  return indices;
}

// A primitive extract_sequences makes a sequence of, with its declared size (nothing read yet).
struct SequenceCandidate {
  size_t mesh = 0, primitive = 0;
  int position = -1;  // the base POSITION accessor
  size_t vertices = 0, frames = 0;
};

std::vector<SequenceCandidate> sequence_candidates(const Document& doc) {
  const json& root = doc.json;
  require_readable_geometry(doc);
  std::vector<SequenceCandidate> out;
  size_t meshes = array_size(root, "meshes", doc.name);
  size_t accessors = array_size(root, "accessors", doc.name);
  for (size_t m = 0; m < meshes; ++m) {
    std::string mw = doc.name + ": meshes[" + std::to_string(m) + "]";
    const json* primitives = member(root["meshes"][m], "primitives");
    require(primitives && primitives->is_array(), mw + ".primitives: missing");
    for (size_t p = 0; p < primitives->size(); ++p) {
      const json& prim = (*primitives)[p];
      std::string pw = mw + ".primitives[" + std::to_string(p) + "]";
      const json* targets = member(prim, "targets");
      if (!targets) continue;
      require(targets->is_array(), pw + ".targets: must be an array");
      bool any_position = false;
      for (const json& t : *targets) any_position = any_position || member(t, "POSITION") != nullptr;
      if (!any_position) continue;
      if (get_uint(prim, "mode", 4, pw) != 4) continue;  // see the comment at the top of the file
      // Every member of a target is an accessor index (glTF's schema), checked here as the decoder
      // checks it: `strata encode` copies the targets into its output, which must decode.
      for (size_t t = 0; t < targets->size(); ++t) {
        const json& target = (*targets)[t];
        const std::string tw = pw + ".targets[" + std::to_string(t) + "]";
        require(target.is_object(), tw + ": must be an object");
        for (auto it = target.begin(); it != target.end(); ++it) detail::index_value(*it, accessors, tw + "." + it.key());
      }
      const json* attributes = member(prim, "attributes");
      require(attributes && attributes->is_object(), pw + ".attributes: missing");
      SequenceCandidate c;
      c.mesh = m;
      c.primitive = p;
      c.position = int(get_index(*attributes, "POSITION", accessors, pw + ".attributes"));
      AccessorInfo info = accessor_info(doc, c.position);
      require(info.components == 3, pw + ": POSITION is not VEC3");
      c.vertices = info.count;
      require(c.vertices <= 0xffffffffu, pw + ": too many vertices");
      c.frames = targets->size() + 1;
      require(c.frames <= (size_t(1) << 40) / (c.vertices * 12 + 1), pw + ": frame data too large");
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

MeshSequence first_triangle_mesh(const Document& doc) {
  require_readable_geometry(doc);
  const json& root = doc.json;
  const size_t meshes = array_size(root, "meshes", doc.name);
  const size_t accessors = array_size(root, "accessors", doc.name);
  for (size_t m = 0; m < meshes; ++m) {
    const std::string mw = doc.name + ": meshes[" + std::to_string(m) + "]";
    const json* primitives = member(root["meshes"][m], "primitives");
    require(primitives && primitives->is_array(), mw + ".primitives: missing");
    for (size_t p = 0; p < primitives->size(); ++p) {
      const json& prim = (*primitives)[p];
      const std::string pw = mw + ".primitives[" + std::to_string(p) + "]";
      const json* attributes = member(prim, "attributes");
      if (get_uint(prim, "mode", 4, pw) != 4 || !attributes || !member(*attributes, "POSITION")) continue;
      const int position = int(get_index(*attributes, "POSITION", accessors, pw + ".attributes"));
      require(accessor_info(doc, position).components == 3, pw + ": POSITION is not VEC3");
      MeshSequence s;
      s.positions = read_accessor_floats(doc, position);
      require(s.positions.size() / 3 <= 0xffffffffu, pw + ": too many vertices");
      s.vertex_count = uint32_t(s.positions.size() / 3);
      s.indices = triangle_indices(doc, prim, s.vertex_count, pw);
      s.times = {0.0f};
      if (const json* name = member(root["meshes"][m], "name"); name && name->is_string()) s.name = name->get<std::string>();
      validate(s, pw);
      return s;
    }
  }
  throw Error(doc.name + ": no triangle mesh (a primitive of mode 4 with POSITION)");
}

uint64_t sequence_frame_bytes(const Document& doc) {
  uint64_t total = 0;
  for (const SequenceCandidate& c : sequence_candidates(doc)) total += uint64_t(c.frames) * c.vertices * 12;  // < 2^40 each
  return total;
}

std::vector<SequencePrimitive> extract_sequences(const Document& doc, uint64_t max_memory) {
  const json& root = doc.json;
  const std::vector<SequenceCandidate> candidates = sequence_candidates(doc);
  // The frames of every sequence, from the declared counts, before any is materialised.
  MemoryBudget budget(max_memory);
  for (const SequenceCandidate& c : candidates)
    budget.take(uint64_t(c.frames) * c.vertices * 12, "frames of the animated primitives");
  size_t accessors = array_size(root, "accessors", doc.name);
  std::vector<SequencePrimitive> out;
  for (const SequenceCandidate& c : candidates) {
    const size_t m = c.mesh, p = c.primitive;
    const json& mesh = root["meshes"][m];
    const json& prim = mesh["primitives"][p];
    const json& targets = prim["targets"];
    std::string pw = doc.name + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
    std::string mesh_name = "mesh" + std::to_string(m);
    if (const json* name = member(mesh, "name"); name && name->is_string() && !name->get<std::string>().empty())
      mesh_name = name->get<std::string>();
    std::vector<float> base = read_accessor_floats(doc, c.position);
    const size_t v = c.vertices;

    SequencePrimitive sp;
    sp.mesh = int(m);
    sp.primitive = int(p);
    MeshSequence& s = sp.sequence;
    s.name = mesh["primitives"].size() > 1 ? mesh_name + "." + std::to_string(p) : mesh_name;
    s.vertex_count = uint32_t(v);
    const size_t frames = c.frames;
    s.positions.resize(frames * v * 3);
    std::copy(base.begin(), base.end(), s.positions.begin());
    for (size_t k = 1; k < frames; ++k) {
      float* frame = s.frame(k);
      std::copy(base.begin(), base.end(), frame);
      const json& target = targets[k - 1];
      if (!member(target, "POSITION")) continue;
      int delta_index = int(get_index(target, "POSITION", accessors, pw + ".targets[" + std::to_string(k - 1) + "]"));
      AccessorInfo dinfo = accessor_info(doc, delta_index);
      require(dinfo.components == 3 && dinfo.count == v,
              pw + ".targets[" + std::to_string(k - 1) + "].POSITION: must be VEC3 with the base's count " +
                  std::to_string(v));
      std::vector<float> delta = read_accessor_floats(doc, delta_index);
      for (size_t i = 0; i < v * 3; ++i) frame[i] = base[i] + delta[i];
    }
    s.indices = triangle_indices(doc, prim, v, pw);
    auto times = detail::animation_frame_times(doc, m, frames - 1);
    sp.times_from_animation = times.has_value();
    s.times = times ? *times : detail::default_frame_times(frames);
    validate(s, pw);
    out.push_back(std::move(sp));
  }
  return out;
}

}  // namespace strata::gltf
