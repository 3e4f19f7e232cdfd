// strata info, run as a user would: the CLI binary from the build tree.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "gltf/gltf.h"
#include "test_util.h"

namespace strata::gltf {
namespace {

using nlohmann::json;

std::string cli() { return std::string(STRATA_BINARY_DIR) + "/bin/strata"; }

// Runs a command, returns its stdout and sets *status to its exit status.
std::string run(const std::string& command, int* status) {
  std::string out;
  FILE* p = popen((command + " 2>/dev/null").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int rc = pclose(p);
  *status = WEXITSTATUS(rc);
  return out;
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

TEST(InfoCli, ReportsCountsAndBytes) {
  if (!std::filesystem::exists(cli())) GTEST_SKIP() << "CLI not built";
  MeshSequence s = test::wave_grid(4, 6);
  std::string dir = test::scratch_dir("info");
  write_document(make_sequence_document(s), dir + "/grid.glb");
  int status = -1;
  std::vector<json> lines = json_lines(run(cli() + " info --json '" + dir + "/grid.glb'", &status));
  EXPECT_EQ(status, 0);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["meshes"], 1);
  EXPECT_EQ(lines[0]["sequences"], 1);
  EXPECT_EQ(lines[0]["bytes"], std::filesystem::file_size(dir + "/grid.glb"));
  EXPECT_EQ(lines[1]["vertices"], 25);
  EXPECT_EQ(lines[1]["triangles"], 32);
  EXPECT_EQ(lines[1]["frames"], 6);
  EXPECT_FLOAT_EQ(lines[1]["duration"].get<float>(), 5.0f / 24.0f);
  EXPECT_EQ(lines[1]["bytes"]["base"], 25 * 12);
  EXPECT_EQ(lines[1]["bytes"]["targets"], 5 * 25 * 12);
  EXPECT_EQ(lines[1]["bytes"]["indices"], 32 * 3 * 2);

  run(cli() + " info '" + dir + "/grid.glb'", &status);
  EXPECT_EQ(status, 0);
  run(cli() + " info '" + dir + "/missing.glb'", &status);
  EXPECT_NE(status, 0);
}

// A compressed file: the bytes reported are those in the file. A Draco primitive's base
// attributes are inside its Draco bytes, and EXT_meshopt_compression's fallback buffer holds no data
// (it declares the decoded size).
TEST(InfoCli, CompressedFileReportsTheBytesItHolds) {
  if (!std::filesystem::exists(cli())) GTEST_SKIP() << "CLI not built";
  MeshSequence s = test::wave_grid(6, 240);  // enough keyframe times for meshopt to pay
  std::string dir = test::scratch_dir("info-compressed");
  write_document(make_sequence_document(s), dir + "/grid.glb");
  int status = -1;
  run(cli() + " encode '" + dir + "/grid.glb' -o '" + dir + "/enc.glb'", &status);
  ASSERT_EQ(status, 0);
  std::vector<json> lines = json_lines(run(cli() + " info --json '" + dir + "/enc.glb'", &status));
  EXPECT_EQ(status, 0);
  ASSERT_EQ(lines.size(), 2u);
  uint64_t held = 0;
  bool fallback = false;
  for (const json& b : lines[0]["buffers"]) {
    if (b.value("fallback", false))
      fallback = true;
    else
      held += b["bytes"].get<uint64_t>();
  }
  EXPECT_TRUE(fallback);  // the weights animation's input is meshopt-coded
  EXPECT_LE(held, lines[0]["bytes"].get<uint64_t>());
  const json& bytes = lines[1]["bytes"];
  EXPECT_GT(bytes["draco"].get<uint64_t>(), 0u);
  EXPECT_FALSE(bytes.contains("base"));
  EXPECT_GT(bytes["stream"].get<uint64_t>(), 0u);
  const std::string text = run(cli() + " info '" + dir + "/enc.glb'", &status);
  EXPECT_NE(text.find("fallback (no data in the file"), std::string::npos) << text;
  EXPECT_EQ(text.find("key frames every 0"), std::string::npos) << text;
}

TEST(InfoCli, Chicken) {
  if (!std::filesystem::exists(cli())) GTEST_SKIP() << "CLI not built";
  if (!test::have_data("chicken.glb")) GTEST_SKIP() << "no chicken.glb";
  int status = -1;
  std::vector<json> lines = json_lines(run(cli() + " info --json '" + test::data_path("chicken.glb") + "'", &status));
  EXPECT_EQ(status, 0);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1]["vertices"], 3030);
  EXPECT_EQ(lines[1]["triangles"], 5664);
  EXPECT_EQ(lines[1]["frames"], 400);
}

}  // namespace
}  // namespace strata::gltf
