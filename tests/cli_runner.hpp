// Test helper: runs the real grainscale binary and captures exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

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
  const std::string base = std::string(P_tmpdir) + "/gs_cli_" + std::to_string(::getpid()) + "_" +
                           std::to_string(counter++);
  const std::string cmd = env + (env.empty() ? "" : " ") + "'" + GRAINSCALE_CLI + "' " + args + " >" +
                          base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

}  // namespace grainscale::test
