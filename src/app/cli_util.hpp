#pragma once
// Small helpers several subcommands share: quoting for the shell, running the figure
// scripts, and the FIRST:LAST time-window option.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace longjump::app {

/// Single-quotes a word for /bin/sh.
std::string shellQuote(const std::string& s);

/// Runs scripts/<script> with Debian's /usr/bin/python3 (numpy and matplotlib from apt) when
/// both exist, its output on stderr (discarded when `quiet`); the script comes from the
/// source tree the binary was built from, else from `root`. Returns "" and sets *drawn on
/// success, else a note for the user saying why no figure was drawn.
std::string runPlot(const std::filesystem::path& root, const std::string& script,
                    const std::vector<std::string>& args, bool* drawn, bool quiet = false);

/// "FIRST:LAST" in seconds with LAST > FIRST; throws InputError naming `option`.
std::pair<double, double> parseTimeWindow(const std::string& text, const std::string& option);

}  // namespace longjump::app
