#pragma once
// Benchmark machinery for `longjump bench ocp`, independent of any model: a problem of the
// long jump's shape (a flight phase then a contact phase, each with half the intervals, free
// durations, an optional touchdown map, least-squares tracking of a pose and of the controls)
// built from any PhaseDynamics, and timers. The app supplies the biomechanical dynamics.
#include <functional>
#include <memory>
#include <vector>

#include "ocp/iterate.hpp"
#include "ocp/problem.hpp"

namespace longjump::ocp {

struct ShootingBenchmarkSetup {
  std::shared_ptr<const PhaseDynamics> flight;
  std::shared_ptr<const PhaseDynamics> contact;
  std::shared_ptr<const TransitionMap> touchdown;  ///< null: continuity
  Eigen::VectorXd x0;                              ///< every node starts here (+ a wobble)
  Eigen::VectorXd u0;                              ///< controls at every node
  Eigen::VectorXd xScale, uScale;
  double intervalDuration = 0.02;
  IntegratorOptions integrator;
  /// These states are tracked towards x0 (least squares, residual (x - x0)/scale, weight 1),
  /// the controls towards 0 with `controlWeight`.
  std::vector<int> trackedStates;
  double controlWeight = 1e-6;
};

/// intervals >= 2: flight gets intervals/2, contact the rest.
Problem shootingBenchmarkProblem(const ShootingBenchmarkSetup& setup, int intervals);
/// A deterministic evaluation point: x0 with a small per-node wobble scaled by xScale, u0.
Iterate shootingBenchmarkPoint(const Problem& problem, const ShootingBenchmarkSetup& setup);

struct Timing {
  double min = 0, median = 0;  ///< wall-clock seconds per call
  double cpuMin = 0;           ///< process CPU seconds per call (robust on a shared machine
                               ///< for single-threaded runs)
  int repeats = 0;
};
/// Runs f `repeats` times (after one warm-up call) and returns seconds per call.
Timing timeCalls(const std::function<void()>& f, int repeats);

}  // namespace longjump::ocp
