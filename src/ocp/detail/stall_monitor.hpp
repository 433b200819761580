#pragma once
// What the solver does when the block BFGS stalls (docs/ocp.md, "Block BFGS on the
// reconstructions" and "The synthesis' stall"): it watches Ipopt's iterations and says when to
// restart the blocks from the scaled identity, or to end the solve at a stall.

#include <vector>

#include "ocp/block_update.hpp"
#include "ocp/nlp.hpp"

namespace longjump::ocp::detail {

enum class StallAction {
  None,
  /// kObjectiveWindow feasible iterations changed the objective by less than kObjectiveStall
  /// of itself: restart the blocks (a fresh model from such a point found more).
  RestartOnObjectiveStall,
  /// Full short steps that do not halve the dual infeasibility at one barrier parameter: the
  /// quadratic model is what is wrong; restart the blocks.
  RestartOnShortSteps,
  /// A feasible stall of the objective with the restarts spent, and stopAtStall asked for:
  /// every iterate of the window within the constraint tolerance itself (a restart allows 100
  /// times it).
  Stop,
};

class StallMonitor {
 public:
  static constexpr int kObjectiveWindow = 10;
  static constexpr double kObjectiveStall = 1e-5;

  /// tolerance and constraintTolerance: the solver's; maxRestarts: restarts on an objective
  /// stall (negative: no limit).
  StallMonitor(BlockUpdate mode, double tolerance, double constraintTolerance, int maxRestarts,
               bool stopAtStall);

  /// One more iteration; learning: whether the blocks have learnt anything (for
  /// GaussNewtonBfgs, whether its structured updates run).
  StallAction observe(const IterationInfo& info, bool learning);

  int window() const { return window_; }
  int objectiveRestarts() const { return objectiveRestarts_; }

 private:
  BlockUpdate mode_;
  double tolerance_, constraintTolerance_;
  int maxRestarts_;
  bool stopAtStall_;
  int window_;
  int lastReset_ = 0;
  int objectiveRestarts_ = 0;
  std::vector<IterationInfo> history_;
};

}  // namespace longjump::ocp::detail
