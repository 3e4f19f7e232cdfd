// `strata layers` end to end, when the CLI has been built (STRATA_BINARY_DIR/bin/strata) and the
// real data is present; skipped otherwise. The JSON must match decompose() exactly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "layers/layers.h"

namespace strata::test {
namespace {

std::string run_command(const std::string& command, int& status) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) {
    status = -1;
    return out;
  }
  char buffer[65536];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) out.append(buffer, n);
  status = pclose(p);
  return out;
}

TEST(LayersCli, JsonMatchesLibraryAndLodFileIsWritten) {
  const std::string cli = std::string(STRATA_BINARY_DIR) + "/bin/strata";
  const std::string input = std::string(STRATA_DATA_DIR) + "/cow.glb";
  if (!std::filesystem::exists(cli) || !std::filesystem::exists(input)) GTEST_SKIP() << "CLI or cow.glb not available";
  int status = 0;
  std::string out = run_command(cli + " layers " + input + " --layers 6 --json", status);
  ASSERT_EQ(status, 0) << out;
  nlohmann::json j = nlohmann::json::parse(out.substr(0, out.find('\n')));
  ASSERT_EQ(j["layer_count"], 6);
  std::vector<uint32_t> flat;
  for (auto& t : j["lod_triangles"][5]) flat.push_back(t);
  const uint32_t vertex_count = j["vertex_count"];
  DecomposeOptions options;
  options.layer_count = 6;
  Layers layers = decompose(flat.data(), flat.size(), vertex_count, options);
  EXPECT_EQ(j["layer_of_vertex"].get<std::vector<uint8_t>>(), layers.layer_of_vertex);
  for (int l = 1; l <= 6; ++l) EXPECT_EQ(j["lod_triangles"][l - 1].get<std::vector<uint32_t>>(), layers.lod_indices[l - 1]);
  std::vector<size_t> lod_vertices = j["lod_vertices"];
  EXPECT_EQ(lod_vertices.back(), vertex_count);

  const std::string lod = (std::filesystem::temp_directory_path() / "strata_layers_cli_test_lod3.glb").string();
  out = run_command(cli + " layers " + input + " --layers 6 --lod 3 -o " + lod + " 2>&1", status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find(std::to_string(lod_vertices[2]) + " vertices"), std::string::npos) << out;
  EXPECT_GT(std::filesystem::file_size(lod), 1000u);
  std::filesystem::remove(lod);

  out = run_command(cli + " layers " + input + " --layers zero 2>&1", status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--layers"), std::string::npos) << out;
}

}  // namespace
}  // namespace strata::test
