// Checked access to untrusted glTF JSON (internal to the gltf module).
//
// Every getter names the document and the JSON location in its error, so a bad file gets a
// message like "cow.glb: accessors[3].count: must be an integer >= 1".
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"

namespace strata::gltf::detail {

using nlohmann::json;

// True for a non-negative integer (parsed JSON holds them as unsigned, built JSON as signed).
inline bool is_index(const json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<int64_t>() >= 0);
}

// The member `key` of object `object`, or nullptr when absent (or object is not an object).
inline const json* member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// Size of the top-level array `key` (0 when absent). Throws if present but not an array.
inline size_t array_size(const json& root, const char* key, const std::string& doc) {
  const json* a = member(root, key);
  if (!a) return 0;
  require(a->is_array(), doc + ": " + key + ": must be an array");
  return a->size();
}

// An unsigned integer member; `fallback` when absent (required members pass a negative fallback).
inline uint64_t get_uint(const json& object, const char* key, int64_t fallback, const std::string& where) {
  const json* v = member(object, key);
  if (!v) {
    require(fallback >= 0, where + "." + key + ": missing");
    return uint64_t(fallback);
  }
  require(is_index(*v), where + "." + key + ": must be a non-negative integer");
  return v->get<uint64_t>();
}

// An index member that must refer into an array of `limit` elements.
inline size_t get_index(const json& object, const char* key, size_t limit, const std::string& where) {
  uint64_t i = get_uint(object, key, -1, where);
  require(i < limit, where + "." + key + ": index " + std::to_string(i) + " out of range (" + std::to_string(limit) +
                         " available)");
  return size_t(i);
}

inline std::string at(const char* array, size_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

// Removes `name` from extensionsUsed and extensionsRequired (dropping the arrays when empty).
inline void remove_extension_declaration(json& root, const char* name) {
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    auto it = root.find(key);
    if (it == root.end() || !it->is_array()) continue;
    json kept = json::array();
    for (const json& e : *it)
      if (!(e.is_string() && e.get<std::string>() == name)) kept.push_back(e);
    if (kept.empty())
      root.erase(key);
    else
      *it = kept;
  }
}

// Removes extensions[name] from an object, and the extensions object if it becomes empty.
inline void remove_extension_object(json& object, const char* name) {
  auto it = object.find("extensions");
  if (it == object.end() || !it->is_object()) return;
  it->erase(name);
  if (it->empty()) object.erase("extensions");
}

inline bool has_extension_declared(const json& root, const char* list, const std::string& name) {
  const json* a = member(root, list);
  if (!a || !a->is_array()) return false;
  for (const json& e : *a)
    if (e.is_string() && e.get<std::string>() == name) return true;
  return false;
}

// JSON paths like "/accessors/*/bufferView" ("*" = every array element or object member).
inline std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  size_t start = path.empty() || path[0] != '/' ? 0 : 1;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (end > start) parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

// Calls visit(value) for every integer at the path (a leaf that is an array of integers counts
// each element), in document order. Json is json or const json.
template <class Json, class Visit>
void walk(Json& node, const std::vector<std::string>& parts, size_t depth, Visit&& visit) {
  if (depth == parts.size()) {
    if (node.is_number_integer()) {
      visit(node);
    } else if (node.is_array()) {
      for (Json& e : node)
        if (e.is_number_integer()) visit(e);
    }
    return;
  }
  const std::string& part = parts[depth];
  if (part == "*") {
    if (node.is_array() || node.is_object())
      for (Json& child : node) walk(child, parts, depth + 1, visit);
  } else if (node.is_object()) {
    auto it = node.find(part);
    if (it != node.end()) walk(*it, parts, depth + 1, visit);
  }
}

}  // namespace strata::gltf::detail
