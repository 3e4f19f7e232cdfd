// EXT_meshopt_compression output (document.h, "compression request"): the writer codes requested
// bufferViews into the binary chunk and moves the views into a fallback buffer without data, uses
// a filter only where it gives the bytes back exactly, leaves a view plain when coding does not
// pay, and the reader gives back the very bytes the document had.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/gltf.h"
#include "gltf/stored.h"
#include "test_util.h"

namespace strata {
namespace {

using nlohmann::json;

// A document with one float accessor (count x components) and a compression request on its view.
gltf::Document requested(const std::vector<float>& values, const std::string& type, const json& request) {
  gltf::Document doc;
  doc.json = {{"asset", {{"version", "2.0"}}}, {"accessors", json::array()}};
  const size_t components = type == "VEC3" ? 3 : type == "VEC4" ? 4 : 1;
  const int a = gltf::add_float_accessor(doc, values.data(), values.size() / components, type, false, 0);
  doc.json["bufferViews"][doc.json["accessors"][a]["bufferView"].get<size_t>()]["extensions"]["EXT_meshopt_compression"] =
      request;
  // Referenced, so that the repack keeps it: an animation sampler's output.
  std::vector<float> times(values.size() / components);
  for (size_t i = 0; i < times.size(); ++i) times[i] = float(i);
  doc.json["nodes"] = json::array({json::object()});
  const int input = gltf::add_float_accessor(doc, times.data(), times.size(), "SCALAR", true, 0);
  const json target = {{"node", 0}, {"path", components == 4 ? "rotation" : "translation"}};
  json animation;
  animation["channels"] = json::array({{{"sampler", 0}, {"target", target}}});
  animation["samplers"] = json::array({{{"input", input}, {"output", a}}});
  doc.json["animations"] = json::array({animation});
  return doc;
}

std::vector<float> smooth(size_t n) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = float(std::sin(double(i) * 0.01));
  return v;
}

TEST(MeshoptWrite, RequestedViewIsCodedIntoAFallbackBufferAndReadsBackExactly) {
  const std::vector<float> values = smooth(3000);
  const std::string file = test::scratch_dir("coded") + "/out.glb";
  gltf::write_document(requested(values, "VEC3", {{"byteStride", 12}}), file);
  const json stored = gltf::read_stored_json(file);
  ASSERT_EQ(stored["buffers"].size(), 2u);
  EXPECT_FALSE(stored["buffers"][1].contains("uri"));
  EXPECT_EQ(stored["buffers"][1]["extensions"]["EXT_meshopt_compression"]["fallback"], true);
  const json& view = stored["bufferViews"][stored["accessors"][0]["bufferView"].get<size_t>()];
  EXPECT_EQ(view["buffer"], 1);
  const json& ext = view["extensions"]["EXT_meshopt_compression"];
  EXPECT_EQ(ext["buffer"], 0);
  EXPECT_EQ(ext["mode"], "ATTRIBUTES");
  EXPECT_EQ(ext["count"], 1000);
  EXPECT_LT(ext["byteLength"].get<size_t>(), values.size() * 4);
  for (const char* list : {"extensionsUsed", "extensionsRequired"})
    EXPECT_EQ(stored[list], json::array({"EXT_meshopt_compression"})) << list;
  const gltf::Document back = gltf::read_document(file);
  EXPECT_EQ(gltf::read_accessor_floats(back, 0), values);
  std::string log;
  if (test::run_validator(file, &log) == -1) GTEST_SKIP() << "glTF-Validator not installed";
  EXPECT_NE(log.find("errors 0"), std::string::npos) << log;
}

// Floats that the EXPONENTIAL filter cannot give back exactly (24 significant bits in a vector
// with a much larger component): coded without the filter, still exact.
TEST(MeshoptWrite, FilterThatWouldChangeTheDataIsNotUsed) {
  std::vector<float> values = smooth(3000);
  for (size_t i = 0; i < values.size(); i += 3) values[i] = 1000.0f + float(i);
  values[1] = 1.0f + std::ldexp(1.0f, -23);
  const std::string file = test::scratch_dir("unfiltered") + "/out.glb";
  gltf::write_document(requested(values, "VEC3", {{"byteStride", 12}, {"filter", "EXPONENTIAL"}}), file);
  const json stored = gltf::read_stored_json(file);
  const json& ext = stored["bufferViews"][stored["accessors"][0]["bufferView"].get<size_t>()]["extensions"]["EXT_meshopt_compression"];
  EXPECT_FALSE(ext.contains("filter"));
  EXPECT_EQ(gltf::read_accessor_floats(gltf::read_document(file), 0), values);
}

// Random bytes do not get smaller: the view is written as it is, the extension not declared.
TEST(MeshoptWrite, ViewThatCodingWouldNotShrinkStaysPlain) {
  std::vector<float> values(64);
  uint32_t x = 12345;
  for (float& v : values) {
    x = x * 1664525u + 1013904223u;
    v = float(x) / 4294967296.0f - 0.5f;
  }
  const std::string file = test::scratch_dir("plain") + "/out.glb";
  gltf::write_document(requested(values, "VEC4", {{"byteStride", 16}}), file);
  const json stored = gltf::read_stored_json(file);
  EXPECT_EQ(stored["buffers"].size(), 1u);
  EXPECT_FALSE(stored.contains("extensionsRequired"));
  EXPECT_FALSE(stored["bufferViews"][stored["accessors"][0]["bufferView"].get<size_t>()].contains("extensions"));
  EXPECT_EQ(gltf::read_accessor_floats(gltf::read_document(file), 0), values);
}

}  // namespace
}  // namespace strata
