#pragma once
// An iterate of the multiple-shooting NLP in problem terms (durations, node states, node
// controls, parameters) plus optional NLP multipliers. Initial guesses, results and
// checkpoints are all Iterates, so any saved iterate can be loaded as a warm start.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ocp/problem.hpp"

namespace longjump::ocp {

struct PhaseIterate {
  double duration = 0.0;
  Eigen::MatrixXd states;    ///< nx x (N+1), one column per node
  Eigen::MatrixXd controls;  ///< nu x numControlNodes(phase)
};

struct Iterate {
  std::vector<PhaseIterate> phases;
  Eigen::VectorXd parameters;
  /// Optional NLP multipliers (empty when unknown): constraints, lower and upper bounds, in the
  /// NLP's own ordering (valid only for the same problem structure).
  Eigen::VectorXd constraintMultipliers;
  Eigen::VectorXd lowerBoundMultipliers;
  Eigen::VectorXd upperBoundMultipliers;
  /// Ipopt's barrier parameter at this iterate (0: unknown); a warm start continues from it.
  double barrier = 0.0;
};

/// Absolute node times of a phase (size N+1).
Eigen::VectorXd nodeTimes(const Problem& problem, const Iterate& iterate, int phase);

/// Checks an iterate's dimensions against a problem (InputError "expected N, got M").
void checkIterate(const Problem& problem, const Iterate& iterate);

/// JSON form {"format": "longjump-ocp-iterate", "version": 1, "problem": name,
/// "phases": [{"name", "duration", "times", "state_names", "control_names", "states" (one
/// array per node), "controls"}], "parameters": {name: value}, "multipliers": {...}, "info":
/// extra}.
nlohmann::json toJson(const Problem& problem, const Iterate& iterate,
                      const nlohmann::json& info = nlohmann::json::object());
/// Reads an iterate for `problem`. Phases, states and controls are matched by name; a phase
/// with a different number of nodes is interpolated linearly in relative time (multipliers are
/// then dropped). Throws InputError naming what does not match.
Iterate fromJson(const Problem& problem, const nlohmann::json& json,
                 const std::string& source = "iterate");
/// Atomic write (temporary file, then rename) so that a killed run leaves a readable file.
void saveIterate(const std::filesystem::path& path, const Problem& problem, const Iterate& iterate,
                 const nlohmann::json& info = nlohmann::json::object());
Iterate loadIterate(const std::filesystem::path& path, const Problem& problem);

/// A sampled trajectory of one phase, with times relative to the phase start.
struct PhaseTrajectory {
  Eigen::VectorXd times;     ///< increasing, size K
  Eigen::MatrixXd states;    ///< nx x K
  Eigen::MatrixXd controls;  ///< nu x K (may have 0 columns: controls then 0)
};

/// Initial guess from given trajectories, linearly interpolated at the node times (held
/// constant outside the samples). durations[i] and parameters as given.
Iterate guessFromTrajectories(const Problem& problem, const std::vector<PhaseTrajectory>& phases,
                              const std::vector<double>& durations,
                              const Eigen::VectorXd& parameters);

/// Constant guess: every node of phase i gets states[i] and controls[i].
Iterate constantGuess(const Problem& problem, const std::vector<Eigen::VectorXd>& states,
                      const std::vector<Eigen::VectorXd>& controls,
                      const std::vector<double>& durations, const Eigen::VectorXd& parameters);

/// Linear interpolation between two states per phase (controls constant).
Iterate linearGuess(const Problem& problem, const std::vector<Eigen::VectorXd>& initialStates,
                    const std::vector<Eigen::VectorXd>& finalStates,
                    const std::vector<Eigen::VectorXd>& controls,
                    const std::vector<double>& durations, const Eigen::VectorXd& parameters);

}  // namespace longjump::ocp
