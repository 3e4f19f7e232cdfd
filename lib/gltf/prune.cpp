// Accessor pruning (prune.h). References are found by JSON path, as write.cpp's repack finds
// bufferView references, so the two steps see a document the same way.
#include "gltf/prune.h"

#include "gltf/json_util.h"

namespace strata::gltf {

using nlohmann::json;

const std::vector<std::string>& accessor_reference_paths() {
  static const std::vector<std::string> paths = {
      "/meshes/*/primitives/*/attributes/*",
      "/meshes/*/primitives/*/indices",
      "/meshes/*/primitives/*/targets/*/*",
      "/animations/*/samplers/*/input",
      "/animations/*/samplers/*/output",
      "/skins/*/inverseBindMatrices",
      "/nodes/*/extensions/EXT_mesh_gpu_instancing/attributes/*",
  };
  return paths;
}

namespace {

size_t accessor_count(const json& root) {
  const json* a = detail::member(root, "accessors");
  return a && a->is_array() ? a->size() : 0;
}

// Calls visit(value) for every accessor reference in range (< the accessor count); references
// out of range are left for the reader's checks to report.
template <class Json, class Visit>
void for_each_reference(Json& root, Visit&& visit) {
  const size_t n = accessor_count(root);
  for (const std::string& p : accessor_reference_paths())
    detail::walk(root, detail::split_path(p), 0, [&](Json& v) {
      if (detail::is_index(v) && v.template get<uint64_t>() < n) visit(v);
    });
}

}  // namespace

std::vector<size_t> accessor_reference_counts(const json& root) {
  std::vector<size_t> counts(accessor_count(root), 0);
  for_each_reference(root, [&](const json& v) { ++counts[v.get<size_t>()]; });
  return counts;
}

size_t remove_unreferenced_accessors(Document& doc, const std::vector<bool>& removable) {
  const std::vector<size_t> references = accessor_reference_counts(doc.json);
  const size_t n = references.size();
  std::vector<int64_t> renumber(n, -1);
  int64_t kept = 0;
  for (size_t i = 0; i < n; ++i)
    if (references[i] > 0 || i >= removable.size() || !removable[i]) renumber[i] = kept++;
  if (size_t(kept) == n) return 0;
  for_each_reference(doc.json, [&](json& v) { v = renumber[v.get<size_t>()]; });
  json accessors = json::array();
  for (size_t i = 0; i < n; ++i)
    if (renumber[i] >= 0) accessors.push_back(std::move(doc.json["accessors"][i]));
  if (accessors.empty())
    doc.json.erase("accessors");
  else
    doc.json["accessors"] = std::move(accessors);
  return n - size_t(kept);
}

size_t prune_unused_accessors(Document& output, const json& input) {
  return prune_unused_accessors(output, accessor_reference_counts(input));
}

size_t prune_unused_accessors(Document& output, const std::vector<size_t>& input_references) {
  std::vector<bool> removable(accessor_count(output.json), true);
  for (size_t i = 0; i < input_references.size() && i < removable.size(); ++i) removable[i] = input_references[i] > 0;
  return remove_unreferenced_accessors(output, removable);
}

}  // namespace strata::gltf
