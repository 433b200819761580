#include "ocp/detail/stall_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace longjump::ocp::detail {

StallMonitor::StallMonitor(BlockUpdate mode, double tolerance, double constraintTolerance,
                           int maxRestarts, bool stopAtStall)
    : mode_(mode),
      tolerance_(tolerance),
      constraintTolerance_(constraintTolerance),
      maxRestarts_(maxRestarts),
      stopAtStall_(stopAtStall),
      // Gauss-Newton with structured BFGS restarts sooner and at any step length: its blocks
      // hold only the learnt part, and Gauss-Newton alone is what makes the fast progress.
      window_(mode == BlockUpdate::GaussNewtonBfgs ? 5 : kObjectiveWindow) {}

StallAction StallMonitor::observe(const IterationInfo& info, bool learning) {
  const bool structured = mode_ == BlockUpdate::GaussNewtonBfgs;
  constexpr double kMinDecrease = 0.5, kShortStep = 1e-3;
  history_.push_back(info);
  if (info.iteration - lastReset_ < window_ || history_.size() < window_ + 1u)
    return StallAction::None;
  const IterationInfo& then = history_[history_.size() - 1 - window_];
  // A feasible stall of the objective (block BFGS alone, e.g. a synthesis' distance): window_
  // feasible iterations that changed the objective by less than kObjectiveStall of itself (at
  // any mu: the adaptive barrier moves it at every iteration). Ipopt's acceptable test would
  // end the solve there (with a longer window), but a fresh model from such a point found more.
  bool objectiveStall = mode_ == BlockUpdate::Bfgs &&
                        std::abs(info.objective - then.objective) <=
                            kObjectiveStall * std::max(1.0, std::abs(info.objective)) &&
                        info.dualInfeasibility > 100 * tolerance_;
  for (size_t k = history_.size() - window_; objectiveStall && k < history_.size(); ++k)
    objectiveStall =
        !history_[k].restoration && history_[k].primalInfeasibility <= 100 * constraintTolerance_;
  const bool restartsLeft = maxRestarts_ < 0 || objectiveRestarts_ < maxRestarts_;
  // The end of a solve, unlike a restart, asks the window to be as feasible as a converged
  // point: inf_pr within the constraint tolerance itself.
  bool feasible = objectiveStall;
  for (size_t k = history_.size() - window_; feasible && k < history_.size(); ++k)
    feasible = history_[k].primalInfeasibility <= constraintTolerance_;
  if (feasible && !restartsLeft && stopAtStall_) return StallAction::Stop;
  if (objectiveStall && restartsLeft) {
    lastReset_ = info.iteration;
    ++objectiveRestarts_;
    return StallAction::RestartOnObjectiveStall;
  }
  // Block BFGS can lock itself into a too stiff approximation on the reconstructions: full
  // steps (alpha_pr 1) that are too short to lower the dual infeasibility, at one barrier
  // parameter, for hundreds of iterations. After window_ such iterations (steps below
  // kShortStep) in which inf_du fell by less than kMinDecrease, restart (at most once per
  // window_ iterations).
  if (!(info.dualInfeasibility > 100 * tolerance_) ||
      info.dualInfeasibility < kMinDecrease * then.dualInfeasibility)
    return StallAction::None;
  for (size_t k = history_.size() - window_; k < history_.size(); ++k)
    if (history_[k].restoration || history_[k].mu != info.mu ||
        (!structured && (history_[k].alphaPrimal < 1.0 || !(history_[k].stepNorm < kShortStep))))
      return StallAction::None;
  lastReset_ = info.iteration;
  // Nothing learnt, nothing to forget.
  if (mode_ == BlockUpdate::None || (structured && !learning)) return StallAction::None;
  return StallAction::RestartOnShortSteps;
}

}  // namespace longjump::ocp::detail
