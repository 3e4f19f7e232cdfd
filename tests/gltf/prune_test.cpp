// prune_unused_accessors / remove_unreferenced_accessors: what the output stopped using goes,
// what the input already left unreferenced stays, and every reference path is renumbered.
#include <gtest/gtest.h>

#include "gltf/prune.h"

namespace strata::gltf {
namespace {

using nlohmann::json;

// Accessors named by their "name" so a renumbering mistake shows which one moved where.
json accessor(const std::string& name) { return {{"name", name}, {"componentType", 5126}, {"count", 1}, {"type", "VEC3"}}; }

Document input_document() {
  Document doc;
  doc.name = "prune";
  doc.json = json::parse(R"({
    "accessors": [],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 2, "targets": [{"POSITION": 3, "NORMAL": 4}]}]}],
    "animations": [{"samplers": [{"input": 5, "output": 6}], "channels": []}],
    "skins": [{"joints": [0], "inverseBindMatrices": 7}],
    "nodes": [{"mesh": 0, "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 8}}}}]
  })");
  for (const char* n : {"unused-by-input", "position", "indices", "target-position", "target-normal", "times",
                        "weights", "inverse-bind", "instance-translation"})
    doc.json["accessors"].push_back(accessor(n));
  return doc;
}

std::vector<std::string> names(const Document& doc) {
  std::vector<std::string> out;
  for (const json& a : doc.json["accessors"]) out.push_back(a["name"]);
  return out;
}

TEST(Prune, RemovesWhatTheOutputStoppedUsingAndRenumbers) {
  const Document input = input_document();
  Document output = input;
  output.json["meshes"][0]["primitives"][0]["targets"][0].erase("NORMAL");  // dropped by the encoder
  output.json["accessors"].push_back(accessor("appended-unused"));
  output.json["accessors"].push_back(accessor("appended-used"));
  output.json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = 10;

  EXPECT_EQ(prune_unused_accessors(output, input.json), 3u);  // target-normal, target-position, appended-unused
  EXPECT_EQ(names(output), (std::vector<std::string>{"unused-by-input", "position", "indices", "times", "weights",
                                                     "inverse-bind", "instance-translation", "appended-used"}));
  const json& prim = output.json["meshes"][0]["primitives"][0];
  auto name_at = [&](const json& ref) { return output.json["accessors"][ref.get<size_t>()]["name"].get<std::string>(); };
  EXPECT_EQ(name_at(prim["attributes"]["POSITION"]), "position");
  EXPECT_EQ(name_at(prim["indices"]), "indices");
  EXPECT_EQ(name_at(prim["targets"][0]["POSITION"]), "appended-used");
  EXPECT_EQ(name_at(output.json["animations"][0]["samplers"][0]["input"]), "times");
  EXPECT_EQ(name_at(output.json["animations"][0]["samplers"][0]["output"]), "weights");
  EXPECT_EQ(name_at(output.json["skins"][0]["inverseBindMatrices"]), "inverse-bind");
  EXPECT_EQ(name_at(output.json["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"]),
            "instance-translation");
  EXPECT_EQ(output.json["skins"][0]["joints"][0], 0);  // a node index, not an accessor
}

TEST(Prune, NothingToRemoveLeavesTheDocumentAsItWas) {
  const Document input = input_document();
  Document output = input;
  EXPECT_EQ(prune_unused_accessors(output, input.json), 0u);
  EXPECT_EQ(output.json, input.json);
}

TEST(Prune, OutOfRangeReferencesAreLeftForTheReaderToReport) {
  Document doc = input_document();
  doc.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 99;
  doc.json["accessors"].push_back(accessor("appended-unused"));
  EXPECT_EQ(remove_unreferenced_accessors(doc, std::vector<bool>(doc.json["accessors"].size(), true)), 2u);
  EXPECT_EQ(doc.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"], 99);
  EXPECT_EQ(doc.json["accessors"].size(), 8u);
}

TEST(Prune, LastAccessorGoneRemovesTheArray) {
  Document doc;
  doc.json = {{"accessors", json::array({accessor("a")})}};
  EXPECT_EQ(remove_unreferenced_accessors(doc, {true}), 1u);
  EXPECT_FALSE(doc.json.contains("accessors"));
}

}  // namespace
}  // namespace strata::gltf
