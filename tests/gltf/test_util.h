// Helpers shared by the gltf tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "common/mesh_sequence.h"

namespace strata::test {

inline bool have_data(const std::string& file) {
  return std::filesystem::exists(std::string(STRATA_DATA_DIR) + "/" + file);
}
inline std::string data_path(const std::string& file) { return std::string(STRATA_DATA_DIR) + "/" + file; }

// A fresh directory under the build tree for one test's output files, named after the running
// test too, so tests that ctest runs in parallel never share one.
inline std::string scratch_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "none";
  std::string dir = std::string(STRATA_BINARY_DIR) + "/test-scratch/gltf/" + test + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs the Khronos validator; returns its exit status (0 = no errors, no warnings), -1 when node or
// the validator is not installed (callers skip). `options`: validate-gltf.mjs options
// ("--allow CODE", "--count CODE").
inline int run_validator(const std::string& file, std::string* output, const std::string& options = "") {
  std::string script = std::string(STRATA_SOURCE_DIR) + "/scripts/validate-gltf.mjs";
  if (!std::filesystem::exists(std::string(STRATA_SOURCE_DIR) + "/node_modules/gltf-validator")) return -1;
  // The log goes to the build tree, never beside the file (which may be in the source tree).
  const std::string log_dir = std::string(STRATA_BINARY_DIR) + "/validator-logs";
  std::filesystem::create_directories(log_dir);
  std::string log = log_dir + "/" + std::to_string(std::hash<std::string>{}(file)) + ".txt";
  std::string command = "node '" + script + "' " + options + " '" + file + "' > '" + log + "' 2>&1";
  int rc = std::system(command.c_str());
  if (output) {
    FILE* f = std::fopen(log.c_str(), "rb");
    output->clear();
    if (f) {
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) output->append(buf, n);
      std::fclose(f);
    }
  }
  return rc == -1 ? -1 : WEXITSTATUS(rc);
}

// A small animated sequence: a (n+1)x(n+1) grid of two triangles per cell, waving over `frames`.
inline MeshSequence wave_grid(uint32_t n, size_t frames) {
  MeshSequence s;
  s.name = "grid";
  s.vertex_count = (n + 1) * (n + 1);
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      s.indices.insert(s.indices.end(), {a, b, d, a, d, c});
    }
  for (size_t f = 0; f < frames; ++f) {
    for (uint32_t y = 0; y <= n; ++y)
      for (uint32_t x = 0; x <= n; ++x) {
        float fx = float(x) / float(n), fy = float(y) / float(n);
        s.positions.push_back(fx + 3.0f);
        s.positions.push_back(fy - 1.0f);
        s.positions.push_back(0.25f * float(std::sin(double(fx) * 6.0 + double(f) * 0.4)) * fy);
      }
    s.times.push_back(float(f) / 24.0f);
  }
  return s;
}

}  // namespace strata::test
