// The fixture of the tests that run the strata CLI as a user runs it (skips when it is not built):
// one scratch directory per test, run(args) with the exit code, stdout and stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace strata::test {

const std::string kStrata = STRATA_BINARY_DIR "/bin/strata";

struct Result {
  int code = -1;
  std::string out, err;
};

class ContainerCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kStrata)) GTEST_SKIP() << kStrata << " not built";
    dir_ = std::string(STRATA_BINARY_DIR) + "/test-scratch/container-cli/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  std::string path(const std::string& n) const { return dir_ + "/" + n; }
  // strata ARGS (after `prefix`, e.g. "timeout 20 "), its output captured.
  Result run(const std::string& args, const std::string& prefix = "") const { return run_shell(prefix + kStrata + " " + args); }
  Result run_shell(const std::string& command) const {
    Result r;
    int status = std::system((command + " >" + path("out.txt") + " 2>" + path("err.txt")).c_str());
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(path("out.txt"));
    r.err = slurp(path("err.txt"));
    return r;
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // Leftover temporaries (".NAME.strata-tmp-XXXXXX", or the old "NAME.strata-tmp") in the folder.
  size_t temporaries() const {
    size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir_))
      n += entry.path().filename().string().find("strata-tmp") != std::string::npos;
    return n;
  }
  std::string dir_;
};

}  // namespace strata::test
