#pragma once
// `longjump run NAME`: an experiment end to end. Loads the subject's model and the reference,
// composes the OCP (long_jump_ocp.hpp), solves it with progress and checkpoints, and writes
// the results folder (docs/experiments.md, "Results folder"): summary.json, nodes.csv,
// trajectory.csv, measured_grf.csv, experiment.toml (resolved), iterate.json, solver.log and
// the figures.
//
// Nothing half-written is ever left in the results folder: the run works in a staging folder
// beside it (`.NAME.partial`, which also holds the checkpoint a `--resume` continues from)
// and replaces the results folder only when every file is written and the solve converged.
// A run that fails or does not converge leaves the earlier results as they were.
#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "experiments/experiment.hpp"
#include "ocp/solver.hpp"

namespace longjump::experiments {

struct RunOptions {
  std::filesystem::path projectRoot;
  /// The results folder; empty: projectRoot/results/NAME.
  std::filesystem::path outputDir;
  std::optional<int> threads;  ///< overrides solver.threads
  /// Continue from the staging folder's checkpoint (or the results folder's iterate.json).
  bool resume = false;
  /// Progress (one line per iteration) and messages; the solver log gets the same lines.
  std::ostream* progress = nullptr;
  const std::atomic<bool>* interrupt = nullptr;
  bool figures = true;  ///< run scripts/plot_experiment.py on the results
};

struct RunResult {
  ocp::SolveResult solve;
  std::filesystem::path resultsDir;  ///< where the results are (staging folder if failed)
  bool published = false;            ///< the results folder was replaced
  nlohmann::json summary;
};

/// Throws InputError for a bad experiment or reference, NumericalError if the solution cannot
/// be sampled; a solve that does not converge returns normally (published false).
RunResult runExperiment(const ExperimentSpec& spec, const RunOptions& options);

/// `git describe --always --dirty` of the project root, else the build's version; the
/// environment's LONGJUMP_CODE_VERSION where a script set it (after checking the tree clean).
std::string codeVersion(const std::filesystem::path& projectRoot);

}  // namespace longjump::experiments
