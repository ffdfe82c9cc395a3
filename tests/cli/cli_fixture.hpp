// SPDX-License-Identifier: MIT
// Test fixture that runs the built `dynchan` executable (DYNCHAN_EXE, set by ctest for tests declared
// USES_CLI) in a fresh temporary directory, capturing exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace dynchan::testkit {

namespace fs = std::filesystem;



inline std::string env_or_empty(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : "";
}

/// Where the ETH/UCY data sets are: $DYNCHAN_DATA, else ../shared/datasets beside the source tree.
inline std::string dataset_dir() {
  const std::string env = env_or_empty("DYNCHAN_DATA");
  if (!env.empty()) return env;
  return (fs::path(env_or_empty("DYNCHAN_SOURCE_DIR")) / ".." / "shared" / "datasets").string();
}

inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

struct RunResult {
  int exit_code = -1;  ///< Exit status, or 128 + signal when killed.
  std::string out;
  std::string err;
};

/// A fresh temporary directory per test, removed afterwards.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    exe_ = env_or_empty("DYNCHAN_EXE");
    source_dir_ = env_or_empty("DYNCHAN_SOURCE_DIR");
    if (exe_.empty() || source_dir_.empty())
      GTEST_SKIP() << "DYNCHAN_EXE and DYNCHAN_SOURCE_DIR must be set (ctest sets them)";
    std::string templ = (fs::temp_directory_path() / "dynchan_cli_XXXXXX").string();
    ASSERT_NE(::mkdtemp(templ.data()), nullptr);
    dir_ = templ;
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  /// Runs `dynchan ARGS` (args already shell-quoted where needed) with stdin from `input`
  /// (empty: /dev/null), under a timeout so that a hang fails instead of blocking the suite.
  RunResult run(const std::string& args, const std::string& input = "") {
    const fs::path in = dir_ / "stdin.txt";
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    write_file(in, input);
    const std::string cmd = "timeout 60 " + shell_quote(exe_) + " " + args + " <" +
                            shell_quote(in.string()) + " >" + shell_quote(out.string()) + " 2>" +
                            shell_quote(err.string());
    const int status = std::system(cmd.c_str());
    RunResult r;
    if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    else if (status != -1 && WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
    r.out = read_file(out);
    r.err = read_file(err);
    fs::remove(in);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  /// Writes a scene file into the temporary directory and returns its quoted path.
  std::string scene_file(const std::string& name, const std::string& text) {
    write_file(dir_ / name, text);
    return shell_quote((dir_ / name).string());
  }

  fs::path example(const std::string& name) const { return fs::path(source_dir_) / "examples" / name; }

  std::string exe_;
  std::string source_dir_;
  fs::path dir_;
};

}  // namespace dynchan::testkit
