#pragma once
// Runs the longjump executable as a user would and captures its output and exit status.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace longjump::test {

struct CliResult {
  int status = -1;     ///< exit code
  std::string output;  ///< stdout (stderr too when merged)
};

/// `args` are appended to the executable's path; stderr is merged into the output when
/// `mergeStderr`, else discarded.
inline CliResult runCli(const std::string& args, bool mergeStderr = false) {
  std::string cmd =
      std::string(LONGJUMP_CLI) + " " + args + (mergeStderr ? " 2>&1" : " 2>/dev/null");
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace longjump::test
