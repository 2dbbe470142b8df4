// Test helper: runs the real grainscale binary and captures exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "temp_dir.hpp"

namespace grainscale::test {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `GRAINSCALE_CLI <args>` through the shell (args are passed verbatim; quote them).
inline CliRun run_cli(const std::string& args, const std::string& env = "") {
  static int counter = 0;
  const std::string base =
      std::string(P_tmpdir) + "/gs_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string cmd = env + (env.empty() ? "" : " ") + "'" + GRAINSCALE_CLI + "' " + args + " >" + base +
                          ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

/// `s` in single quotes for the shell.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Runs `prefix GRAINSCALE_CLI args` in `cwd` (default: `dir`) with the user materials database
/// isolated in `dir` (XDG_DATA_HOME = dir/xdg, GRAINSCALE_DB unset); `args` is already
/// shell-quoted. stdout and stderr go through files in `dir`.
inline CliRun run_cli_in(const TempDir& dir, const std::string& args, const std::string& cwd = "",
                         const std::string& prefix = "") {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const std::string cmd = "cd " + shell_quote(cwd.empty() ? dir.path().string() : cwd) +
                          " && env -u GRAINSCALE_DB XDG_DATA_HOME=" + shell_quote(dir.file("xdg")) + " " + prefix +
                          " " + shell_quote(GRAINSCALE_CLI) + " " + args + " >" + shell_quote(out) + " 2>" +
                          shell_quote(err);
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace grainscale::test
