#pragma once
// Runs the longjump executable as a user would and captures its exit status, stdout and
// stderr: the one CLI runner of the test suite.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace longjump::test {

/// The bytes of `file` ("" when it cannot be read): what a run left in a file.
inline std::string fileContents(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct CliResult {
  int status = -1;     ///< exit code; -1 when the process did not exit (a signal: a crash)
  std::string output;  ///< stdout (stderr too when merged)
  std::string error;   ///< stderr (empty when merged into `output`)
};

/// `args` are appended to the executable's path (a shell command line: quote as needed).
/// stderr is merged into `output` when `mergeStderr`, else captured in `error`. `prefix`
/// goes before the executable (e.g. "timeout -s INT 8 ").
inline CliResult runCli(const std::string& args, bool mergeStderr = false,
                        const std::string& prefix = "") {
  CliResult r;
  char errName[] = "/tmp/longjump_cli_stderr_XXXXXX";
  const int fd = mergeStderr ? -1 : mkstemp(errName);
  if (!mergeStderr && fd < 0) return r;
  if (fd >= 0) close(fd);
  const std::string cmd = prefix + std::string(LONGJUMP_CLI) + " " + args +
                          (mergeStderr ? std::string(" 2>&1") : " 2>" + std::string(errName));
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe) {
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
    const int status = pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  if (!mergeStderr) {
    r.error = fileContents(errName);
    std::remove(errName);
  }
  return r;
}

}  // namespace longjump::test
