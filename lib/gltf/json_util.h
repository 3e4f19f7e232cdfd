// Checked access to untrusted glTF JSON (internal to the gltf module).
//
// Every getter names the document and the JSON location in its error, so a bad file gets a
// message like "cow.glb: accessors[3].count: must be an integer >= 1".
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "codec/codec.h"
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

// A JSON value that must be an index into an array of `limit` elements; `where` names the value.
// Every index strata follows goes through this (or get_index / find_index below).
inline size_t index_value(const json& v, size_t limit, const std::string& where) {
  require(is_index(v), where + ": must be a non-negative integer");
  uint64_t i = v.get<uint64_t>();
  require(i < limit, where + ": index " + std::to_string(i) + " out of range (" + std::to_string(limit) +
                         " available)");
  return size_t(i);
}

// An index member that must refer into an array of `limit` elements.
inline size_t get_index(const json& object, const char* key, size_t limit, const std::string& where) {
  const json* v = member(object, key);
  require(v != nullptr, where + "." + key + ": missing");
  return index_value(*v, limit, where + "." + key);
}

// The index `v` holds when it is one below `limit`, else nothing: for references strata only looks
// through and leaves to the glTF validator (e.g. an animation channel whose node does not exist).
inline std::optional<size_t> find_index(const json* v, size_t limit) {
  if (!v || !is_index(*v) || v->get<uint64_t>() >= limit) return std::nullopt;
  return size_t(v->get<uint64_t>());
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

// Deepest nesting of arrays and objects a document may have (the glTF JSON, its extras and
// extensions included). Real files nest about 10 levels; the limit keeps every recursive walk of
// the parsed value (copy, comparison, dump) far from the stack's end.
constexpr size_t kMaxJsonDepth = 512;

// Parses untrusted JSON text. Refuses (Error naming `name`) invalid JSON, nesting deeper than
// kMaxJsonDepth, and a document whose parsed form does not fit the budget. Both are found by one
// pass over the text before parsing (nlohmann's parser is iterative, but its callback variant,
// which sees the depth, rescans the parent at the end of every object: quadratic in a long array
// of objects such as 10^6 morph targets). The size is an estimate: 48 bytes per array or object,
// 64 per object member, 16 per value, plus the strings' bytes.
inline json parse_json(const uint8_t* data, size_t size, const std::string& name, MemoryBudget& budget) {
  size_t depth = 0;
  uint64_t containers = 0, members = 0, separators = 0, string_bytes = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < size; ++i) {
    const uint8_t c = data[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      else
        ++string_bytes;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      ++containers;
      require(++depth <= kMaxJsonDepth, name + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                            " levels (strata's limit)");
    } else if (c == ']' || c == '}') {
      depth -= depth > 0;
    } else if (c == ':') {
      ++members;
    } else if (c == ',') {
      ++separators;
    }
  }
  budget.take(48 * containers + 64 * members + 16 * (separators + containers + 1) + string_bytes, "the parsed JSON");
  json value = json::parse(data, data + size, nullptr, false);
  require(!value.is_discarded(), name + ": invalid JSON");
  return value;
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
