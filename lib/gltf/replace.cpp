// replace_sequences: new positions (and, if needed, indices and weights animation) for existing
// primitives, with everything else in the document left as it was.
//
// New data is appended as new accessors. An old accessor referenced only by the slot being
// replaced takes over the new content in place, so accessor numbers (skins, animations, other
// extensions) stay as they were; a shared one keeps its content and the slot points to the new
// accessor. Accessors left unreferenced are then removed, and write_document's repack drops their
// bufferViews. Accessor references are found through prune.h's accessor_reference_paths(); an
// unknown extension that points at a replaced accessor would not be seen (none is known to).
#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "gltf/accessor.h"
#include "gltf/json_util.h"
#include "gltf/prune.h"
#include "gltf/sequence.h"
#include "gltf/sequence_internal.h"

namespace strata::gltf {

using detail::array_size;
using detail::get_index;
using detail::member;
using nlohmann::json;

namespace {

// Removes the candidate accessors that nothing references any more, renumbering the rest.
void remove_orphans(Document& doc, const std::set<size_t>& candidates) {
  std::vector<bool> removable(array_size(doc.json, "accessors", doc.name), false);
  for (size_t i : candidates)
    if (i < removable.size()) removable[i] = true;
  remove_unreferenced_accessors(doc, removable);
}

struct Retarget {
  Document& doc;
  const std::vector<size_t>& references;
  std::set<size_t>& orphans;

  // Makes `slot` (an accessor reference) show accessor `fresh`; see the comment at the top.
  void operator()(json& slot, int fresh) {
    if (detail::is_index(slot) && slot.get<size_t>() < references.size() && references[slot.get<size_t>()] == 1) {
      size_t old = slot.get<size_t>();
      doc.json["accessors"][old] = doc.json["accessors"][size_t(fresh)];
      orphans.insert(size_t(fresh));
    } else {
      if (detail::is_index(slot)) orphans.insert(slot.get<size_t>());
      slot = fresh;
    }
  }
};

std::vector<size_t> nodes_using(const json& root, size_t mesh) {
  std::vector<size_t> out;
  if (!root.contains("nodes")) return out;
  for (size_t n = 0; n < root["nodes"].size(); ++n) {
    const json* m = member(root["nodes"][n], "mesh");
    if (m && detail::is_index(*m) && m->get<uint64_t>() == mesh) out.push_back(n);
  }
  return out;
}

// Points every weights channel on a node using `mesh` at a new one-hot STEP sampler; adds an
// animation when there is none but a node shows the mesh.
void rewrite_weights_animation(Document& doc, size_t mesh, const std::vector<float>& times, Retarget& retarget) {
  std::vector<size_t> nodes = nodes_using(doc.json, mesh);
  if (nodes.empty()) return;
  bool found = false;
  if (doc.json.contains("animations")) {
    for (json& anim : doc.json["animations"]) {
      if (!anim.contains("channels") || !anim.contains("samplers")) continue;
      for (json& channel : anim["channels"]) {
        const json* target = member(channel, "target");
        const json* node = target ? member(*target, "node") : nullptr;
        const json* path = target ? member(*target, "path") : nullptr;
        if (!node || !path || *path != "weights" || !detail::is_index(*node) ||
            std::find(nodes.begin(), nodes.end(), node->get<size_t>()) == nodes.end())
          continue;
        found = true;
        json& sampler = anim["samplers"][get_index(channel, "sampler", anim["samplers"].size(), doc.name)];
        if (times.size() < 2) continue;  // no targets left: nothing to animate
        auto [input, output] = detail::add_one_hot_animation(doc, times);
        retarget(sampler["input"], input);
        retarget(sampler["output"], output);
        sampler["interpolation"] = "STEP";
      }
    }
  }
  if (!found && times.size() >= 2) {
    auto [input, output] = detail::add_one_hot_animation(doc, times);
    json sampler = {{"input", input}, {"output", output}, {"interpolation", "STEP"}};
    json channel = {{"sampler", 0}, {"target", {{"node", nodes[0]}, {"path", "weights"}}}};
    json animation = {{"samplers", json::array({sampler})}, {"channels", json::array({channel})}};
    if (!doc.json.contains("animations")) doc.json["animations"] = json::array();
    doc.json["animations"].push_back(animation);
  }
}

}  // namespace

void replace_sequences(Document& doc, const std::vector<SequencePrimitive>& sequences) {
  std::set<size_t> orphans;
  std::set<size_t> touched_meshes;
  std::vector<size_t> references = accessor_reference_counts(doc.json);
  Retarget retarget{doc, references, orphans};
  for (const SequencePrimitive& sp : sequences) {
    size_t meshes = array_size(doc.json, "meshes", doc.name);
    std::string pw = doc.name + ": meshes[" + std::to_string(sp.mesh) + "].primitives[" + std::to_string(sp.primitive) + "]";
    require(sp.mesh >= 0 && size_t(sp.mesh) < meshes, pw + ": no such mesh");
    json& mesh = doc.json["meshes"][size_t(sp.mesh)];
    require(mesh.contains("primitives") && sp.primitive >= 0 && size_t(sp.primitive) < mesh["primitives"].size(),
            pw + ": no such primitive");
    const MeshSequence& s = sp.sequence;
    validate(s, pw);
    require(!s.indices.empty(), pw + ": the sequence has no triangles");
    size_t accessors = array_size(doc.json, "accessors", doc.name);
    json& prim = mesh["primitives"][size_t(sp.primitive)];
    size_t old_position = get_index(prim["attributes"], "POSITION", accessors, pw + ".attributes");
    require(accessor_info(doc, int(old_position)).count == s.vertex_count,
            pw + ": the sequence has " + std::to_string(s.vertex_count) +
                " vertices but the primitive's other attributes have " +
                std::to_string(accessor_info(doc, int(old_position)).count));

    size_t old_targets = prim.contains("targets") ? prim["targets"].size() : 0;
    std::vector<float> old_times = detail::animation_frame_times(doc, size_t(sp.mesh), old_targets)
                                       .value_or(detail::default_frame_times(old_targets + 1));

    std::vector<uint32_t> old_indices;
    if (prim.contains("indices")) {
      old_indices = read_indices(doc, int(get_index(prim, "indices", accessors, pw)));
    } else {
      old_indices.resize(s.vertex_count);
      for (uint32_t i = 0; i < s.vertex_count; ++i) old_indices[i] = i;
    }
    if (old_indices != s.indices) {
      int fresh = add_index_accessor(doc, s.indices.data(), s.indices.size());
      if (prim.contains("indices"))
        retarget(prim["indices"], fresh);
      else
        prim["indices"] = fresh;
    }

    std::vector<int> positions = detail::add_position_accessors(doc, s);
    retarget(prim["attributes"]["POSITION"], positions[0]);
    size_t targets = positions.size() - 1;
    if (old_targets == targets) {
      for (size_t k = 0; k < targets; ++k) {
        json& t = prim["targets"][k];
        if (t.contains("POSITION"))
          retarget(t["POSITION"], positions[k + 1]);
        else
          t["POSITION"] = positions[k + 1];
      }
    } else {
      // The frame count changed: other target attributes (normals) no longer match any frame.
      for (size_t k = 0; k < old_targets; ++k)
        for (auto& [key, value] : prim["targets"][k].items())
          if (detail::is_index(value)) orphans.insert(value.get<size_t>());
      json list = json::array(), names = json::array();
      for (size_t k = 1; k <= targets; ++k) {
        list.push_back({{"POSITION", positions[k]}});
        names.push_back("frame_" + std::to_string(k));
      }
      if (targets > 0)
        prim["targets"] = list;
      else
        prim.erase("targets");
      if (mesh.contains("weights")) mesh["weights"] = std::vector<float>(targets, 0.0f);
      if (targets > 0 && !mesh.contains("weights")) mesh["weights"] = std::vector<float>(targets, 0.0f);
      if (targets == 0) mesh.erase("weights");
      if (mesh.contains("extras") && mesh["extras"].is_object() && mesh["extras"].contains("targetNames")) {
        if (targets > 0)
          mesh["extras"]["targetNames"] = names;
        else
          mesh["extras"].erase("targetNames");
      }
    }
    if (targets != old_targets || s.times != old_times)
      rewrite_weights_animation(doc, size_t(sp.mesh), s.times, retarget);
    touched_meshes.insert(size_t(sp.mesh));
  }
  // glTF: every primitive of a mesh has the same number of morph targets.
  for (size_t m : touched_meshes) {
    const json& mesh = doc.json["meshes"][m];
    size_t expected = SIZE_MAX;
    for (const json& prim : mesh["primitives"]) {
      size_t t = prim.contains("targets") ? prim["targets"].size() : 0;
      if (expected == SIZE_MAX) expected = t;
      require(t == expected, doc.name + ": meshes[" + std::to_string(m) +
                                 "]: primitives would have different morph target counts; replace them all together");
    }
  }
  remove_orphans(doc, orphans);
}

}  // namespace strata::gltf
