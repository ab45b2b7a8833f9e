#pragma once
// Runs the artvs program of this build as a user would (a shell command line), for the CLI tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace artvs::test {

struct CliRun {
  int code = -1;
  std::string output;  // stdout and stderr together
};

// `cwd`: the folder to run in (empty: this one); `timeout_s` bounds the run (timeout(1) ends it: code 124).
inline CliRun runArtvs(const std::string& args, const std::string& cwd = "", int timeout_s = 120) {
  const std::string cmd = (cwd.empty() ? "" : "cd '" + cwd + "' && ") + "timeout " + std::to_string(timeout_s) + " " +
                          std::string(ARTVS_BINARY_DIR) + "/bin/artvs " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace artvs::test
