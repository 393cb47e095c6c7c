#pragma once
// Running the built CLI from a test: FRUGAL_CLI when set (e.g. to run a test against another build),
// else FRUGAL_BINARY_DIR/frugal. No test binary depends on it, but `make test` builds it: a test that
// needs it fails (REQUIRE_CLI) when it is missing rather than passing by skipping.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace frugal::testing {

inline std::filesystem::path frugal_binary() {
  if (const char* env = std::getenv("FRUGAL_CLI")) return std::filesystem::absolute(env);
  return std::filesystem::path(FRUGAL_BINARY_DIR) / "frugal";
}

struct CliResult {
  std::string out, err;
  int code = -1;  // the exit code; -1 when killed by a signal
};

// Runs `frugal ARGS` through the shell, under `timeout` when timeout_s > 0 (a run that never ends
// then fails with code 124 instead of hanging the suite), in the working directory cwd when given.
inline CliResult run_frugal(const std::string& args, int timeout_s = 0, const std::filesystem::path& cwd = {}) {
  static int calls = 0;
  const std::filesystem::path err_file = std::filesystem::temp_directory_path() /
                                         ("frugal_cli_err_" + std::to_string(::getpid()) + "_" + std::to_string(calls++));
  const std::string cmd = (cwd.empty() ? "" : "cd '" + cwd.string() + "' && ") +
                          (timeout_s > 0 ? "timeout " + std::to_string(timeout_s) + " " : "") + "'" +
                          frugal_binary().string() + "' " + args + " 2>'" + err_file.string() + "'";
  CliResult r;
  std::FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return r;
  char buf[4096];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) r.out.append(buf, got);
  const int status = ::pclose(f);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(err_file);
  return r;
}

}  // namespace frugal::testing

#define REQUIRE_CLI()                                              \
  ASSERT_TRUE(std::filesystem::exists(frugal::testing::frugal_binary())) \
      << frugal::testing::frugal_binary() << " not built (make build first)"
