// Helpers of the tests that drive the extra builds of tools/stream_tool (tests/determinism,
// tests/fuzz): run a command, read a file, locate the builds and the data.
#pragma once

#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace strata_test {

struct RunResult {
  int status = -1;  // exit status, or 128 + signal
  std::string output;  // stdout and stderr
};

inline RunResult run(const std::string& command) {
  RunResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), p)) > 0) r.output.append(buffer, n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
  return r;
}

inline std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline std::string build_path(const std::string& name) { return std::string(STRATA_BINARY_DIR) + "/" + name; }

// Empties (or creates) a directory; returns its path.
inline std::string fresh_dir(const std::string& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline bool exists(const std::string& path) { return std::filesystem::exists(path); }

inline std::string data_file(const std::string& name) { return std::string(STRATA_DATA_DIR) + "/" + name; }

// The main build's stream_tool, which can dump a .glb sequence into the raw .seq format.
inline std::string main_tool() { return std::string(STRATA_BINARY_DIR) + "/bin/stream_tool"; }

// Dumps DATA/name.glb to dir/name.seq with the main build's tool; returns the .seq path.
inline std::string dump_glb(const std::string& name, const std::string& dir, std::string* error) {
  const std::string seq = dir + "/" + name + ".seq";
  const RunResult r = run(main_tool() + " dump-glb " + data_file(name + ".glb") + " " + seq);
  if (r.status != 0) *error = r.output;
  return seq;
}

}  // namespace strata_test
