#pragma once
// Small helpers several subcommands share: quoting for the shell, running the figure
// scripts, the FIRST:LAST time-window option, the solver options declared once, the
// documented ranges of numeric options and output folders and files.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ocp/solver.hpp"

namespace longjump::app {

/// Runs scripts/<script> with Debian's /usr/bin/python3 (numpy and matplotlib from apt) when
/// both exist, its output on stderr (discarded when `quiet`); the script comes from the
/// source tree the binary was built from, else from `root`. Returns "" and sets *drawn on
/// success, else a note for the user saying why no figure was drawn.
std::string runPlot(const std::filesystem::path& root, const std::string& script,
                    const std::vector<std::string>& args, bool* drawn, bool quiet = false);

/// "FIRST:LAST" in seconds with LAST > FIRST; throws InputError naming `option`.
std::pair<double, double> parseTimeWindow(const std::string& text, const std::string& option);

/// The largest --threads accepted: 4 x the hardware's threads (at least 4), so that a typo
/// cannot start thousands of threads.
int maxThreads();

/// The names of the Hessian options and sensitivity methods on the command line, for
/// CLI::CheckedTransformer (a wrong name gets CLI11's message listing the choices).
const std::map<std::string, ocp::HessianApproximation>& hessianNames();
const std::map<std::string, ocp::SensitivityMethod>& sensitivityNames();
/// The name of `value` in `names` (the inverse of the map).
template <class T>
std::string nameOf(const std::map<std::string, T>& names, T value) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "?";
}

/// A range check for a real-valued option, closed [lo, hi] or, with `openBelow`, (lo, hi];
/// its message and help text print the bounds with %g (CLI::Range prints 1e-12 as
/// 0.000000).
CLI::Validator realRange(double lo, double hi, bool openBelow = false);
/// (0, hi]: a step, a tolerance or an interval that must be positive.
inline CLI::Validator positiveUpTo(double hi) { return realRange(0.0, hi, true); }

/// Adds an option naming one of `names` (a wrong name gets CLI11's message listing the
/// choices); the parsed value lands in `target`, whose current value is shown as default.
template <class T>
CLI::Option* addNamedOption(CLI::App& cmd, const std::string& flag, T& target,
                            const std::map<std::string, T>& names, const std::string& help) {
  std::vector<std::string> keys;
  for (const auto& [name, value] : names) keys.push_back(name);
  return cmd
      .add_option_function<std::string>(
          flag, [&target, &names](const std::string& s) { target = names.at(s); }, help)
      ->check(CLI::IsMember(keys))
      ->default_str(nameOf(names, target));
}

/// The solver options of the commands that solve an NLP, declared once.
struct SolverCliOptions {
  int threads = 1;
  ocp::HessianApproximation hessian = ocp::HessianApproximation::BlockBfgs;
  ocp::SensitivityMethod sensitivity = ocp::SensitivityMethod::Staggered;
  int maxIterations = 500;
  double tolerance = 1e-8;
  std::optional<double> rtol;  ///< CVODES tolerance; unset: the problem's own
};
enum SolverOption : unsigned {
  kThreads = 1u << 0,        ///< --threads N
  kHessian = 1u << 1,        ///< --hessian block-bfgs|limited-memory
  kSensitivity = 1u << 2,    ///< --sensitivity staggered|simultaneous
  kMaxIterations = 1u << 3,  ///< --max-iter N
  kTolerance = 1u << 4,      ///< --tol T
  kRtol = 1u << 5,           ///< --rtol T
};
/// Adds the options named in `which` (SolverOption bits) to `cmd`, each with its range
/// checked by CLI11 before the command runs; the values land in the returned struct, which
/// starts as `defaults`.
std::shared_ptr<SolverCliOptions> addSolverOptions(CLI::App& cmd, unsigned which,
                                                   const SolverCliOptions& defaults = {});

/// Refuses, before any work, an output folder that cannot be one: `dir` or its nearest
/// existing ancestor is a file. Creates nothing.
void checkOutputFolder(const std::filesystem::path& dir, const std::string& option);

/// Refuses, before any work, an output file that cannot be written: its folder does not
/// exist or it is a folder itself (writeFileAtomically would refuse it only at the end).
void checkOutputFile(const std::filesystem::path& file, const std::string& option);

/// Writes `j` (indented, one line at the end) to `file` through writeFileAtomically.
void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& j);

/// Creates the folder `dir` for outputs; a path that cannot be a folder is an
/// InputError naming `option`.
void createOutputFolder(const std::filesystem::path& dir, const std::string& option);

}  // namespace longjump::app
