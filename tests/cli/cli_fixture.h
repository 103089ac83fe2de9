// Shared helpers of the CLI tests: a scratch directory per test and a runner of the rsp-remesh
// binary that captures its exit status, stdout and stderr.
#pragma once
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rsp::testing {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Single-quotes a string for /bin/sh.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct CliRun {
  int status = -1;
  std::string out, err;
};

class CliScratchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rsp-cli-XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string at(const std::string& name) const { return (std::filesystem::path(dir) / name).string(); }

  // Runs rsp-remesh with `args` (already quoted) in the scratch directory.
  CliRun rsp(const std::string& args) {
    const std::string cmd = "cd " + quote(dir) + " && " + quote(RSP_REMESH_BINARY) + " " + args + " >" +
                            quote(at(".stdout")) + " 2>" + quote(at(".stderr"));
    const int rc = std::system(cmd.c_str());
    CliRun r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.out = slurp(at(".stdout"));
    r.err = slurp(at(".stderr"));
    return r;
  }

  std::string dir;
};

}  // namespace rsp::testing
