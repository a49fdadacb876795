// Runs the clearbag binary as a user would (CLEARBAG_CLI is its path), for the CLI tests.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/test_util.hpp"

namespace clearbag::testing {

struct CliRun {
  int code = -1;    ///< exit status (-1: did not exit normally)
  std::string out;  ///< stdout (and stderr when merged)
  std::string err;  ///< stderr, unless merged into out
};

/// A fresh folder under the system's temp dir, unique per test process.
inline std::filesystem::path cli_temp_dir(const std::string& name) {
  return clearbag::test::temp_dir("cli_" + name);
}

/// `clearbag <args>`; stderr kept apart unless `merge_stderr`.
inline CliRun run_cli(const std::string& args, bool merge_stderr = false) {
  static const std::filesystem::path err_file = cli_temp_dir("stderr") / "err.txt";
  const std::string cmd = std::string(CLEARBAG_CLI) + " " + args +
                          (merge_stderr ? std::string(" 2>&1") : " 2>" + err_file.string());
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (!merge_stderr) {
    std::ifstream e(err_file);
    std::stringstream ss;
    ss << e.rdbuf();
    r.err = ss.str();
  }
  return r;
}

}  // namespace clearbag::testing
