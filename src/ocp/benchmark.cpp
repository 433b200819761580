#include "ocp/benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "common/error.hpp"

namespace longjump::ocp {

namespace {

/// 1/2 sum over the tracked states of ((x_i - ref_i)/scale_i)^2.
std::shared_ptr<const NodeFunction> poseTracking(const Eigen::VectorXd& ref,
                                                 const Eigen::VectorXd& scale,
                                                 const std::vector<int>& states) {
  const int n = static_cast<int>(states.size());
  return std::make_shared<LambdaNodeFunction>(
      n,
      [ref, scale, states, n](const NodePoint&, VectorIn x, VectorIn, VectorIn, VectorOut r) {
        for (int i = 0; i < n; ++i) r[i] = (x[states[i]] - ref[states[i]]) / scale[states[i]];
      },
      [scale, states, n](const NodePoint&, VectorIn, VectorIn, VectorIn, MatrixOut gx, MatrixOut,
                         MatrixOut) {
        for (int i = 0; i < n; ++i) gx(i, states[i]) = 1.0 / scale[states[i]];
      });
}

std::shared_ptr<const NodeFunction> controlTracking(const Eigen::VectorXd& scale) {
  const int n = static_cast<int>(scale.size());
  return std::make_shared<LambdaNodeFunction>(
      n,
      [scale, n](const NodePoint&, VectorIn, VectorIn u, VectorIn, VectorOut r) {
        for (int i = 0; i < n; ++i) r[i] = u[i] / scale[i];
      },
      [scale, n](const NodePoint&, VectorIn, VectorIn, VectorIn, MatrixOut, MatrixOut gu,
                 MatrixOut) {
        for (int i = 0; i < n; ++i) gu(i, i) = 1.0 / scale[i];
      });
}

}  // namespace

Problem shootingBenchmarkProblem(const ShootingBenchmarkSetup& s, int intervals) {
  if (intervals < 2) throw InputError("benchmark", "intervals", "must be at least 2");
  if (!s.flight || !s.contact)
    throw InputError("benchmark", "dynamics", "flight and contact needed");
  const int nx = s.flight->numStates(), nu = s.flight->numControls();
  if (s.x0.size() != nx || s.xScale.size() != nx || s.u0.size() != nu || s.uScale.size() != nu)
    throw InputError(
        "benchmark", "setup",
        "x0/xScale expected " + std::to_string(nx) + ", u0/uScale expected " + std::to_string(nu));
  Problem p;
  p.name = "shooting-benchmark";
  p.integrator = s.integrator;
  const int n[2] = {intervals / 2, intervals - intervals / 2};
  const char* names[2] = {"flight", "contact"};
  for (int i = 0; i < 2; ++i) {
    Phase ph;
    ph.name = names[i];
    ph.dynamics = i == 0 ? s.flight : s.contact;
    ph.numIntervals = n[i];
    const double h = n[i] * s.intervalDuration;
    ph.duration = {0.5 * h, 1.5 * h, h};
    ph.stateScale = s.xScale;
    ph.controlScale = s.uScale;
    for (int k : s.trackedStates)
      if (k < 0 || k >= nx) throw InputError("benchmark", "trackedStates", "index out of range");
    if (!s.trackedStates.empty()) {
      LeastSquaresTerm t;
      t.name = std::string("pose ") + names[i];
      t.residual = poseTracking(s.x0, s.xScale, s.trackedStates);
      ph.leastSquaresTerms.push_back(t);
    }
    LeastSquaresTerm c;
    c.name = std::string("controls ") + names[i];
    c.weight = s.controlWeight;
    c.residual = controlTracking(s.uScale);
    ph.leastSquaresTerms.push_back(c);
    p.phases.push_back(ph);
  }
  Transition tr;
  tr.name = "touchdown";
  tr.map = s.touchdown;
  p.transitions = {tr};
  p.objectiveScale = 1.0;
  return p;
}

Iterate shootingBenchmarkPoint(const Problem& problem, const ShootingBenchmarkSetup& s) {
  Iterate it;
  for (const Phase& ph : problem.phases) {
    PhaseIterate p;
    p.duration = ph.duration.scale;
    p.states.resize(s.x0.size(), ph.numIntervals + 1);
    for (int k = 0; k <= ph.numIntervals; ++k)
      for (int a = 0; a < s.x0.size(); ++a)
        p.states(a, k) = s.x0[a] + 0.01 * s.xScale[a] * std::sin(0.7 * k + 1.3 * a);
    p.controls = s.u0.replicate(1, numControlNodes(ph));
    it.phases.push_back(p);
  }
  it.parameters = Eigen::VectorXd(static_cast<int>(problem.parameters.size()));
  return it;
}

namespace {
double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
}  // namespace

Timing timeCalls(const std::function<void()>& f, int repeats) {
  f();
  std::vector<double> t, c;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuSeconds();
    f();
    c.push_back(cpuSeconds() - c0);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  Timing out;
  out.min = t.front();
  out.median = t[t.size() / 2];
  out.cpuMin = *std::min_element(c.begin(), c.end());
  out.repeats = static_cast<int>(t.size());
  return out;
}

}  // namespace longjump::ocp
