#pragma once
// Solves a Problem with Ipopt on its multiple-shooting NLP (transcription.hpp).
//
//   ocp::Solver solver(problem, options);
//   ocp::SolveResult r = solver.solve(guess);   // never throws for a failed solve
//   r.status, r.iterate (last iterate, also on failure), r.breakdown (per-term objective)
//
// Progress: one line per iteration on options.progress (default std::cerr; nullptr: silent),
// then a summary. A failed, interrupted or non-converged solve returns its last iterate with a
// clear status; options.checkpointFile is rewritten at every iteration so that a killed run
// can be resumed (loadIterate + solve).
#include <atomic>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ocp/block_update.hpp"
#include "ocp/iterate.hpp"
#include "ocp/nlp.hpp"
#include "ocp/problem.hpp"
#include "ocp/transcription.hpp"

namespace longjump::ocp {

enum class HessianApproximation {
  /// Ipopt's limited-memory quasi-Newton (L-BFGS) on the whole NLP.
  LimitedMemory,
  /// Partitioned (per-interval block) damped BFGS updates of the Lagrangian, MUSCOD-II style,
  /// plus Gauss-Newton blocks for least-squares terms; passed to Ipopt through eval_h.
  BlockBfgs,
};

struct SolverOptions {
  HessianApproximation hessian = HessianApproximation::BlockBfgs;
  bool gaussNewton = true;  ///< Gauss-Newton blocks for least-squares terms (BlockBfgs only)
  BlockUpdate blockUpdate = BlockUpdate::Bfgs;
  int maxIterations = 1000;
  double tolerance = 1e-6;  ///< Ipopt tol (scaled NLP)
  double acceptableTolerance = 1e-4;
  /// Ipopt's acceptable_obj_change_tol: the acceptable level also asks the objective's
  /// relative change to stay below this (1e20: not asked). With acceptableTolerance loose,
  /// it ends a solve that has reached its noise floor (docs/ocp.md, "The noise floor").
  double acceptableObjectiveChange = 1e20;
  double constraintTolerance = 1e-6;  ///< Ipopt constr_viol_tol (unscaled)
  int limitedMemoryHistory = 20;      ///< docs/pitfalls.md: 20 cut iterations 304 -> 171
  double maxSeconds = 0;              ///< 0: no limit
  /// How often the block BFGS may restart on a feasible stall of the objective (negative: no
  /// limit); once spent, Ipopt's acceptable test ends the solve at the next stall.
  int maxStallRestarts = -1;
  /// Once the restarts are spent, end the solve at the next such stall (SolvedAtStall) instead
  /// of waiting for Ipopt's acceptable test: near a synthesis' optimum the block BFGS creeps by
  /// 1e-7 of the objective per iteration, and inf_du spikes keep resetting Ipopt's counter
  /// (docs/ocp.md, "The synthesis' stall").
  bool stopAtStall = false;
  EvaluationOptions evaluation;         ///< threads, sensitivity method
  std::ostream* progress = &std::cerr;  ///< one line per iteration; nullptr: silent
  int ipoptPrintLevel = 0;              ///< Ipopt's own output (stdout), 0: none
  /// Extra Ipopt options by name, validated by Ipopt (an unknown name is an InputError).
  std::map<std::string, std::string> ipoptStringOptions;
  std::map<std::string, double> ipoptNumericOptions;
  std::map<std::string, int> ipoptIntegerOptions;
  /// Where each extra option came from, for Ipopt's rejection (IpoptOptions::origins).
  std::map<std::string, std::pair<std::string, std::string>> ipoptOptionOrigins;
  /// Rewritten (atomically) with the current iterate every checkpointEvery iterations when
  /// not empty, and with the final iterate at the end.
  std::filesystem::path checkpointFile;
  int checkpointEvery = 1;
  /// A checkpoint that cannot be written stops the solve (status Failed, the reason in
  /// statusText) instead of only warning: for runs that promise a resumable checkpoint.
  bool checkpointFailureStops = false;
  /// Called at every iteration; return false to stop (status Interrupted).
  std::function<bool(const IterationInfo&)> onIteration;
  /// Polled at every iteration (e.g. set from a SIGINT handler); true stops the solve.
  const std::atomic<bool>* interrupt = nullptr;

  /// Options with progress output switched off (tests).
  static SolverOptions quiet();
};

struct TimingBreakdown {
  double total = 0;
  double integration = 0;    ///< value-only integrations (line search)
  double sensitivities = 0;  ///< integrations with sensitivities (Jacobians)
  double hessian = 0;        ///< block BFGS / Gauss-Newton assembly
  double ipopt = 0;          ///< the rest: Ipopt's own linear algebra and logic
};

struct SolveResult {
  SolveStatus status = SolveStatus::Failed;
  /// Ipopt's words ("Solve_Succeeded", "Restoration_Failed", ...; nlp.hpp), plus the last
  /// evaluation error for an EvaluationError.
  std::string statusText;
  bool success() const { return isConverged(status); }
  Iterate iterate;  ///< the last iterate (also on failure)
  /// The final iterate was written to SolverOptions::checkpointFile (false when none was
  /// asked for or the write failed; the failure is also a warning on the progress stream).
  bool iterateSaved = false;
  double objective = 0;
  std::vector<ObjectiveTermValue> breakdown;
  int iterations = 0;
  double primalInfeasibility = 0;  ///< max |constraint violation| (unscaled)
  double dualInfeasibility = 0;
  TimingBreakdown timing;
  EvaluationStats evaluation;
};

class Solver {
 public:
  /// Validates the problem and options (InputError) and builds the NLP.
  explicit Solver(Problem problem, SolverOptions options = {});
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Runs Ipopt from the guess (multipliers used as a warm start when present).
  SolveResult solve(const Iterate& guess);

  MultipleShooting& nlp();
  const Problem& problem() const;
  const SolverOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Human-readable summary of a result (status, iterations, objective breakdown, timing).
std::string formatSummary(const SolveResult& result);
/// JSON summary (no trajectories): status, objective, breakdown, iterations, timing.
nlohmann::json summaryJson(const SolveResult& result);

}  // namespace longjump::ocp
