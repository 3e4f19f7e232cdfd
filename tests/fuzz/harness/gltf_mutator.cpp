// Structure-aware mutations for the harnesses that read glTF (gltf, container, c_api, cli): libFuzzer's
// LLVMFuzzerCustomMutator. Byte mutations of well-formed seeds almost only break the JSON syntax,
// so the bugs of issue 18 (an index out of range, 10^5 levels of nesting, a primitive repeated
// 1000 times, a URI leaving the folder, 1000 meshopt fallback buffers) were never reached. This
// parses the input (GLB or .gltf), edits the JSON as a tree and writes it back with the GLB
// framing intact; part of the time it falls back to libFuzzer's own byte mutations (of the whole
// input, of the JSON chunk or of the BIN chunk), so everything the byte fuzzer found stays reachable.
// Deterministic for a given seed; outputs never exceed max_size.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "glb.h"

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace strata_fuzz {
namespace {

using nlohmann::json;
using Rng = std::mt19937_64;

// Deeper inputs get byte mutations only: nlohmann's dump (like its copy) recurses once per level.
constexpr int kMaxParsedDepth = 400;
// Stands in the tree for the deep nesting, which is spliced into the text after dump().
constexpr const char* kNestingMark = "strata-fuzz-nesting";

template <class T>
const T& pick(Rng& rng, const std::vector<T>& v) {
  return v[rng() % v.size()];
}

// Bracket depth of JSON text (brackets inside strings do not count).
int json_depth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// A value of the tree and the key it sits under (for array elements: the array's key).
struct Value {
  json* value;
  std::string key;
};

void collect(json& j, const std::string& key, std::vector<Value>& out) {
  out.push_back({&j, key});
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) collect(it.value(), it.key(), out);
  else if (j.is_array())
    for (json& element : j) collect(element, key, out);
}

bool is_count_key(const std::string& key) {
  return key == "count" || key == "byteLength" || key == "byteOffset" || key == "byteStride";
}

// The top-level array an integer under `key` indexes (glTF 2.0 property names; attribute and
// morph target names such as POSITION or _BATCHID index accessors). Empty: not an index.
std::string indexed_array(const std::string& key) {
  static const std::map<std::string, std::string> kIndexKeys = {
      {"mesh", "meshes"},         {"node", "nodes"},          {"children", "nodes"},   {"nodes", "nodes"},
      {"joints", "nodes"},        {"skeleton", "nodes"},      {"scene", "scenes"},     {"bufferView", "bufferViews"},
      {"buffer", "buffers"},      {"indices", "accessors"},   {"input", "accessors"},  {"output", "accessors"},
      {"inverseBindMatrices", "accessors"},                   {"material", "materials"}, {"source", "images"},
      {"sampler", "samplers"},    {"index", "textures"},      {"skin", "skins"},       {"camera", "cameras"}};
  auto it = kIndexKeys.find(key);
  if (it != kIndexKeys.end()) return it->second;
  if (!key.empty() && (key[0] == '_' || (key[0] >= 'A' && key[0] <= 'Z'))) return "accessors";
  return "";
}

std::vector<Value*> select(std::vector<Value>& values, bool (*keep)(const Value&)) {
  std::vector<Value*> out;
  for (Value& v : values)
    if (keep(v)) out.push_back(&v);
  return out;
}

// An index set to the edge of what it indexes or far beyond: -1, n - 1, n, n + 1, 2^31 - 1, 2^32,
// 2^40, 2^63 - 1, 2^64 - 1 (n: the size of the array it indexes).
bool mutate_index(json& root, std::vector<Value>& values, Rng& rng) {
  const std::vector<Value*> indices = select(values, [](const Value& v) {
    return v.value->is_number_integer() && !indexed_array(v.key).empty();
  });
  if (indices.empty()) return false;
  const Value& v = *pick(rng, indices);
  const json& array = root.value(indexed_array(v.key), json::array());
  const uint64_t n = array.is_array() ? uint64_t(array.size()) : v.value->get<uint64_t>() + 1;
  const std::vector<json> choices = {-1, n - 1, n, n + 1, int64_t(INT32_MAX), int64_t(1) << 32, int64_t(1) << 40,
                                     std::numeric_limits<int64_t>::max(), std::numeric_limits<uint64_t>::max()};
  *v.value = pick(rng, choices);
  return true;
}

// A count, length, offset or stride set to 0, to a small or a stride-edge value, next to what it
// was, a multiple of it, or to a 32/64-bit edge.
bool mutate_count(std::vector<Value>& values, Rng& rng, size_t input_size) {
  const std::vector<Value*> counts =
      select(values, [](const Value& v) { return v.value->is_number_integer() && is_count_key(v.key); });
  if (counts.empty()) return false;
  const Value& v = *pick(rng, counts);
  const uint64_t was = v.value->get<uint64_t>();  // wrapping arithmetic: no signed overflow
  const std::vector<json> choices = {0, 1, 3, 4, 252, 256, was - 1, was + 1, was * 2, was * 1024,
                                     uint64_t(64 * input_size), int64_t(INT32_MAX), int64_t(UINT32_MAX),
                                     int64_t(1) << 32, int64_t(1) << 40, std::numeric_limits<uint64_t>::max()};
  *v.value = pick(rng, choices);
  return true;
}

// One element of an array of objects (a primitive, mesh, morph target, node, ...) appended 1 to
// 10^4 more times: work and memory that grow with the element count, not with the bytes.
bool repeat_element(std::vector<Value>& values, Rng& rng, size_t& budget) {
  std::vector<Value*> arrays =
      select(values, [](const Value& v) { return v.value->is_array() && !v.value->empty() && v.value->front().is_object(); });
  const std::vector<Value*> preferred = select(values, [](const Value& v) {
    static const std::vector<std::string> kKeys = {"primitives", "meshes", "targets", "nodes", "accessors", "buffers"};
    return v.value->is_array() && !v.value->empty() && v.value->front().is_object() &&
           std::find(kKeys.begin(), kKeys.end(), v.key) != kKeys.end();
  });
  if (!preferred.empty() && rng() % 3 != 0) arrays = preferred;
  if (arrays.empty()) return false;
  json& array = *pick(rng, arrays)->value;
  const json element = array[rng() % array.size()];
  const size_t each = element.dump(-1, ' ', false, json::error_handler_t::replace).size() + 1;
  const size_t times = std::min<size_t>(pick(rng, std::vector<size_t>{1, 7, 100, 1000, 10000}), budget / each);
  if (times == 0) return false;
  for (size_t i = 0; i < times; ++i) array.push_back(element);
  budget -= times * each;
  return true;
}

// "extras" of some object becomes a value nested up to 10^5 levels deep (arrays, objects or
// both): the text goes into `nesting`, spliced in after dump().
bool add_nesting(std::vector<Value>& values, Rng& rng, size_t& budget, std::string& nesting) {
  if (!nesting.empty()) return false;
  const std::vector<Value*> objects = select(values, [](const Value& v) { return v.value->is_object(); });
  static const std::vector<std::pair<std::string, std::string>> kLevels = {{"[", "]"}, {"{\"a\":", "}"}, {"[{\"e\":", "}]"}};
  const auto& level = pick(rng, kLevels);
  const size_t each = level.first.size() + level.second.size();
  const size_t depth = std::min<size_t>(pick(rng, std::vector<size_t>{64, 1000, 10000, 100000}), budget / each);
  if (depth < 2) return false;
  json& object = *pick(rng, objects)->value;
  object["extras"] = kNestingMark;
  std::string open, close;
  for (size_t i = 0; i < depth; ++i) open += level.first, close += level.second;
  nesting = open + "0" + close;
  budget -= depth * each;
  return true;
}

// A buffer or image URI that leaves the folder, names a system file, hides ".." behind %-escapes
// or a NUL, uses a scheme, or is a malformed data: URI.
bool mutate_uri(json& root, Rng& rng) {
  static const std::vector<std::string> kUris = {
      "../x.bin", "../../../../etc/passwd", "/etc/passwd", "%2e%2e/x.bin", "%2E%2E%2Fx.bin", "..%2fx.bin",
      "a/../../x.bin", "..\\x.bin", "C:\\x.bin", "//host/share/x.bin", "file:///etc/passwd",
      "http://example.com/x.bin", "x.bin%00.png", "%00", "", ".", "data:", "data:,",
      "data:application/octet-stream;base64,", "data:application/octet-stream;base64,AAAA",
      "data:application/octet-stream;base64,AAA", "data:application/octet-stream;base64,!!!!",
      "data:application/octet-stream,AAAA", "data:image/png;base64,iVBORw0KGgo=", "data:;base64,AA==AA==",
      "data:application/octet-stream;base64"};
  const char* array = rng() % 2 ? "buffers" : "images";
  json& list = root[array];
  if (!list.is_array()) list = json::array();
  if (list.empty()) list.push_back(json::object());
  json& entry = list[rng() % list.size()];
  if (!entry.is_object()) entry = json::object();
  entry["uri"] = pick(rng, kUris);
  return true;
}

// Buffers without data of their own (EXT_meshopt_compression fallbacks), each up to the reader's
// per-buffer bound (64 x the input's bytes), 1 to 1000 of them; when the input has a compressed
// bufferView, a copy of it decodes into each new buffer. Together they claim far more than a cap.
bool add_meshopt_fallbacks(json& root, Rng& rng, size_t& budget, size_t input_size) {
  const uint64_t length = pick(rng, std::vector<uint64_t>{64 * uint64_t(input_size), 64 * uint64_t(input_size) + 65536,
                                                          uint64_t(1) << 20, uint64_t(1) << 24});
  const json fallback = {{"byteLength", length}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}};
  json& buffers = root["buffers"];
  if (!buffers.is_array()) buffers = json::array();
  json& views = root["bufferViews"];
  if (!views.is_array()) views = json::array();
  std::vector<json> compressed;
  for (const json& v : views)
    if (v.is_object() && v.contains("extensions") && v["extensions"].is_object() &&
        v["extensions"].contains("EXT_meshopt_compression"))
      compressed.push_back(v);
  const json view = compressed.empty() ? json() : pick(rng, compressed);
  const size_t each = fallback.dump().size() + 1 + (view.is_null() ? 0 : view.dump(-1, ' ', false, json::error_handler_t::replace).size() + 1);
  const size_t times = std::min<size_t>(pick(rng, std::vector<size_t>{1, 10, 100, 1000}), budget / each);
  if (times == 0) return false;
  for (size_t i = 0; i < times; ++i) {
    buffers.push_back(fallback);
    if (view.is_null()) continue;
    json copy = view;
    copy["buffer"] = buffers.size() - 1;
    views.push_back(copy);
  }
  json& used = root["extensionsUsed"];
  if (!used.is_array()) used = json::array();
  if (std::find(used.begin(), used.end(), "EXT_meshopt_compression") == used.end()) used.push_back("EXT_meshopt_compression");
  budget -= times * each;
  return true;
}

// 1 to 3 tree mutations of the JSON; false when it is not a JSON object (or too deep to edit).
bool mutate_json(std::string& text, size_t max_json, size_t input_size, Rng& rng) {
  if (json_depth(text) > kMaxParsedDepth) return false;
  json root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!root.is_object()) return false;
  size_t budget = max_json > text.size() ? max_json - text.size() : 0;
  std::string nesting;
  bool changed = false;
  for (int round = 0, rounds = 1 + int(rng() % 3); round < rounds; ++round) {
    std::vector<Value> values;  // pointers into root: collected again after every change
    collect(root, "", values);
    switch (rng() % 6) {
      case 0: changed |= mutate_index(root, values, rng); break;
      case 1: changed |= mutate_count(values, rng, input_size); break;
      case 2: changed |= repeat_element(values, rng, budget); break;
      case 3: changed |= add_nesting(values, rng, budget, nesting); break;
      case 4: changed |= mutate_uri(root, rng); break;
      default: changed |= add_meshopt_fallbacks(root, rng, budget, input_size); break;
    }
  }
  if (!changed) return false;
  std::string out = root.dump(-1, ' ', false, json::error_handler_t::replace);
  if (!nesting.empty()) {
    const std::string mark = std::string("\"") + kNestingMark + "\"";
    const size_t at = out.find(mark);
    if (at != std::string::npos) out.replace(at, mark.size(), nesting);
  }
  text = std::move(out);
  return true;
}

// libFuzzer's byte mutations of one part (the JSON or the BIN chunk), within `max_part` bytes.
template <class Bytes>
void mutate_bytes(Bytes& part, size_t max_part) {
  if (max_part == 0) return;
  const size_t size = std::min(part.size(), max_part);
  part.resize(max_part);
  part.resize(LLVMFuzzerMutate(reinterpret_cast<uint8_t*>(&part[0]), size, max_part));
}

size_t mutate_gltf(uint8_t* data, size_t size, size_t max_size, unsigned seed) {
  Rng rng(seed);
  const unsigned roll = unsigned(rng() % 100);
  GltfParts parts;
  if (roll < 20 || !split_gltf(data, size, parts)) return LLVMFuzzerMutate(data, size, max_size);
  const size_t framing = parts.glb ? 28 + 3 + 3 : 0;  // GLB header, chunk headers, padding
  const size_t other = framing + (parts.glb ? parts.bin.size() : 0);
  if (other >= max_size) return LLVMFuzzerMutate(data, size, max_size);
  const size_t max_json = max_size - other;
  if (roll < 35) {
    mutate_bytes(parts.json, max_json);
  } else if (roll < 40 && !parts.bin.empty() && framing + parts.json.size() < max_size) {
    mutate_bytes(parts.bin, max_size - framing - parts.json.size());
  } else if (!mutate_json(parts.json, max_json, size, rng)) {
    return LLVMFuzzerMutate(data, size, max_size);
  }
  const std::vector<uint8_t> out = join_gltf(parts);
  if (out.empty() || out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

}  // namespace
}  // namespace strata_fuzz

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  return strata_fuzz::mutate_gltf(data, size, max_size, seed);
}
