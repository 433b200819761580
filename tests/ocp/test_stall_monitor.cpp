// The block BFGS's stall rules (ocp/detail/stall_monitor.hpp) on made-up iteration sequences:
// when they restart the blocks, when they end the solve, and when they leave it alone.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ocp/detail/stall_monitor.hpp"

namespace longjump::ocp::detail {
namespace {

constexpr double kTol = 1e-8, kConstraintTol = 1e-8;

// A feasible iteration of a synthesis near its optimum: the objective at -1000 + change, full
// steps of 1e-2 (not short), inf_du 0.2, mu 1e-11.
IterationInfo creeping(int iteration, double objective) {
  IterationInfo i;
  i.iteration = iteration;
  i.objective = objective;
  i.primalInfeasibility = 1e-9;
  i.dualInfeasibility = 0.2;
  i.mu = 1e-11;
  i.stepNorm = 1e-2;
  i.alphaPrimal = 1.0;
  return i;
}

// The actions of a monitor over iterations 0..n-1, the objective from objectiveAt(k).
template <class F>
std::vector<StallAction> run(StallMonitor& m, int n, F objectiveAt) {
  std::vector<StallAction> a;
  for (int k = 0; k < n; ++k) a.push_back(m.observe(creeping(k, objectiveAt(k)), true));
  return a;
}

int first(const std::vector<StallAction>& a, StallAction what, int from = 0) {
  for (int k = from; k < static_cast<int>(a.size()); ++k)
    if (a[k] == what) return k;
  return -1;
}

// 1e-7 of the objective per iteration: 1e-6 over a window of 10, below kObjectiveStall (1e-5).
double stalled(int k) { return -1000.0 - 1e-4 * k; }

// The same with iteration k's info changed by modify(k, info) after creeping(k, stalled(k)).
template <class F>
std::vector<StallAction> runModified(StallMonitor& m, int n, F modify) {
  std::vector<StallAction> a;
  for (int k = 0; k < n; ++k) {
    IterationInfo i = creeping(k, stalled(k));
    modify(k, i);
    a.push_back(m.observe(i, true));
  }
  return a;
}

TEST(StallMonitor, RestartsOnAFeasibleStallAtMostMaxRestartsTimesThenStopsIfAsked) {
  StallMonitor m(BlockUpdate::Bfgs, kTol, kConstraintTol, 1, true);
  const auto a = run(m, 40, stalled);
  // The first full window (iterations 0..10) restarts; the next one (11..20 after the restart
  // at 10) ends the solve.
  EXPECT_EQ(first(a, StallAction::RestartOnObjectiveStall), StallMonitor::kObjectiveWindow);
  EXPECT_EQ(first(a, StallAction::RestartOnObjectiveStall, StallMonitor::kObjectiveWindow + 1), -1);
  EXPECT_EQ(first(a, StallAction::Stop), 2 * StallMonitor::kObjectiveWindow);
  EXPECT_EQ(m.objectiveRestarts(), 1);
}

TEST(StallMonitor, WithoutStopAtStallTheSpentRestartsLeaveTheSolveToIpopt) {
  StallMonitor m(BlockUpdate::Bfgs, kTol, kConstraintTol, 1, false);
  const auto a = run(m, 60, stalled);
  EXPECT_EQ(first(a, StallAction::Stop), -1);
  EXPECT_EQ(first(a, StallAction::RestartOnObjectiveStall, StallMonitor::kObjectiveWindow + 1), -1);
  // No limit: a restart every window.
  StallMonitor unlimited(BlockUpdate::Bfgs, kTol, kConstraintTol, -1, true);
  const auto b = run(unlimited, 60, stalled);
  EXPECT_EQ(first(b, StallAction::Stop), -1);
  EXPECT_EQ(unlimited.objectiveRestarts(), 5);
}

TEST(StallMonitor, AnObjectiveThatStillMovesOrAnInfeasibleIterateIsNoStall) {
  // 2e-6 of the objective per iteration: 2e-5 over a window.
  StallMonitor moving(BlockUpdate::Bfgs, kTol, kConstraintTol, 0, true);
  const auto a = run(moving, 40, [](int k) { return -1000.0 - 2e-3 * k; });
  EXPECT_EQ(first(a, StallAction::Stop), -1);
  // One iterate of the window infeasible (inf_pr above 100 x the constraint tolerance).
  StallMonitor infeasible(BlockUpdate::Bfgs, kTol, kConstraintTol, 0, true);
  const auto b = runModified(infeasible, 40, [](int k, IterationInfo& i) {
    if (k % 9 == 0) i.primalInfeasibility = 1e-5;
  });
  EXPECT_EQ(first(b, StallAction::Stop), -1);
  // Feasible enough to restart (inf_pr within 100 x the constraint tolerance), not to end.
  StallMonitor nearlyFeasible(BlockUpdate::Bfgs, kTol, kConstraintTol, 1, true);
  const auto d =
      runModified(nearlyFeasible, 40, [](int, IterationInfo& i) { i.primalInfeasibility = 3e-7; });
  EXPECT_EQ(first(d, StallAction::RestartOnObjectiveStall), StallMonitor::kObjectiveWindow);
  EXPECT_EQ(first(d, StallAction::Stop), -1);
  // Converged (inf_du below 100 x the tolerance): Ipopt's to end, not a stall.
  StallMonitor converged(BlockUpdate::Bfgs, kTol, kConstraintTol, 0, true);
  const auto c =
      runModified(converged, 40, [](int, IterationInfo& i) { i.dualInfeasibility = 1e-7; });
  EXPECT_EQ(first(c, StallAction::Stop), -1);
  // Gauss-Newton and its structured BFGS have no objective stall rule.
  StallMonitor gn(BlockUpdate::GaussNewtonBfgs, kTol, kConstraintTol, 0, true);
  EXPECT_EQ(first(run(gn, 40, stalled), StallAction::Stop), -1);
}

TEST(StallMonitor, ShortFullStepsThatDoNotHalveTheDualInfeasibilityRestart) {
  // The objective moves (0.1 an iteration: no objective stall); steps of 1e-5 at alpha 1.
  auto shortSteps = [](int k, IterationInfo& i) {
    i.objective = -1000.0 - 0.1 * k;
    i.stepNorm = 1e-5;
  };
  StallMonitor m(BlockUpdate::Bfgs, kTol, kConstraintTol, 0, true);
  const auto a = runModified(m, 25, shortSteps);
  EXPECT_EQ(first(a, StallAction::RestartOnShortSteps), StallMonitor::kObjectiveWindow);
  EXPECT_EQ(first(a, StallAction::RestartOnShortSteps, StallMonitor::kObjectiveWindow + 1),
            2 * StallMonitor::kObjectiveWindow);
  // A change of mu inside the window, or a halved inf_du, is progress.
  StallMonitor mu(BlockUpdate::Bfgs, kTol, kConstraintTol, 0, true);
  const auto b = runModified(mu, 25, [&](int k, IterationInfo& i) {
    shortSteps(k, i);
    i.mu = k % 2 ? 1e-11 : 1e-10;
  });
  EXPECT_EQ(first(b, StallAction::RestartOnShortSteps), -1);
  StallMonitor falling(BlockUpdate::Bfgs, kTol, kConstraintTol, 0, true);
  const auto c = runModified(falling, 25, [&](int k, IterationInfo& i) {
    shortSteps(k, i);
    i.dualInfeasibility = 0.2 * std::pow(0.9, k);  // halves within 10 iterations
  });
  EXPECT_EQ(first(c, StallAction::RestartOnShortSteps), -1);
}

}  // namespace
}  // namespace longjump::ocp::detail
