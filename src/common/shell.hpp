#pragma once
// Running shell commands from the library: quoting words for /bin/sh, and capturing what a
// command prints (git for the code version, the figure scripts of an experiment).
#include <string>

namespace longjump {

/// Single-quotes a word for /bin/sh (an embedded ' becomes '\'').
std::string shellQuote(const std::string& s);

/// What `command` (run by /bin/sh) prints on stdout, trailing newlines removed; its exit
/// status (pclose's, -1 if it could not be started) in *status when given.
std::string commandOutput(const std::string& command, int* status = nullptr);

}  // namespace longjump
