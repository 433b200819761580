#pragma once
// Test problems for the OCP engine that exercise every feature with derivatives: nonlinear,
// time-dependent dynamics with parameters (analytic Jacobian, Jacobian-vector products only, or
// nothing: finite differences), a dimension-changing transition map with a parameter, path
// constraints, Lagrange and least-squares terms depending on t and p, point constraints and
// Mayer terms across phases, free durations, piecewise-linear controls and a non-uniform grid.
#include <cmath>
#include <memory>

#include "ocp/functions.hpp"
#include "ocp/iterate.hpp"
#include "ocp/problem.hpp"

namespace longjump::ocp::testing {

enum class JacobianKind { Analytic, DirectionalOnly, None };

/// x = (a, b, c), u = (u0, u1), p = (k):
///   a' = b + 0.3 sin(a) u0
///   b' = -k sin(a) - 0.1 b + u1 + 0.2 cos(t)
///   c' = a b - 0.5 c + u0 u1
class SinkDynamics final : public PhaseDynamics {
 public:
  explicit SinkDynamics(JacobianKind kind) : kind_(kind) {}
  int numStates() const override { return 3; }
  int numControls() const override { return 2; }
  int numParameters() const override { return 1; }
  bool isTimeDependent() const override { return true; }
  std::unique_ptr<Workspace> createWorkspace() const override {
    return std::make_unique<Workspace>();
  }
  void calcRhs(Workspace&, double t, VectorIn x, VectorIn u, VectorIn p,
               VectorOut xd) const override {
    xd[0] = x[1] + 0.3 * std::sin(x[0]) * u[0];
    xd[1] = -p[0] * std::sin(x[0]) - 0.1 * x[1] + u[1] + 0.2 * std::cos(t);
    xd[2] = x[0] * x[1] - 0.5 * x[2] + u[0] * u[1];
  }
  void jacobian(VectorIn x, VectorIn u, VectorIn p, Eigen::MatrixXd& fx, Eigen::MatrixXd& fu,
                Eigen::MatrixXd& fp) const {
    fx = Eigen::MatrixXd::Zero(3, 3);
    fu = Eigen::MatrixXd::Zero(3, 2);
    fp = Eigen::MatrixXd::Zero(3, 1);
    fx(0, 0) = 0.3 * std::cos(x[0]) * u[0];
    fx(0, 1) = 1;
    fu(0, 0) = 0.3 * std::sin(x[0]);
    fx(1, 0) = -p[0] * std::cos(x[0]);
    fx(1, 1) = -0.1;
    fu(1, 1) = 1;
    fp(1, 0) = -std::sin(x[0]);
    fx(2, 0) = x[1];
    fx(2, 1) = x[0];
    fx(2, 2) = -0.5;
    fu(2, 0) = u[1];
    fu(2, 1) = u[0];
  }
  bool calcJacobian(Workspace&, double, VectorIn x, VectorIn u, VectorIn p, MatrixOut fx,
                    MatrixOut fu, MatrixOut fp) const override {
    if (kind_ != JacobianKind::Analytic) return false;
    Eigen::MatrixXd a, b, c;
    jacobian(x, u, p, a, b, c);
    fx = a;
    fu = b;
    fp = c;
    return true;
  }
  bool calcDirectionalDerivative(Workspace&, double, VectorIn x, VectorIn u, VectorIn p,
                                 VectorIn dx, VectorIn du, VectorIn dp,
                                 VectorOut out) const override {
    if (kind_ != JacobianKind::DirectionalOnly) return false;
    Eigen::MatrixXd a, b, c;
    jacobian(x, u, p, a, b, c);
    out = a * dx + b * du + c * dp;
    return true;
  }

 private:
  JacobianKind kind_;
};

inline Eigen::VectorXd v(std::initializer_list<double> l) {
  Eigen::VectorXd out(static_cast<int>(l.size()));
  int i = 0;
  for (double x : l) out[i++] = x;
  return out;
}

/// Two phases (3 and 2 states), parameters (k, e, fixed q).
inline Problem kitchenSink(JacobianKind kind,
                           ControlType controls0 = ControlType::PiecewiseConstant) {
  Problem p;
  p.name = "kitchen-sink";
  p.initialTime = 0.3;
  p.parameters = {{"k", 0.5, 3.0, 1.0}, {"e", 0.1, 0.9, 0.5}, {"q", 2.0, 2.0, 1.0}};
  Phase a;
  a.name = "first";
  a.dynamics = std::make_shared<SinkDynamics>(kind);
  a.numIntervals = 4;
  a.controlType = controls0;
  a.duration = {0.2, 2.0, 0.5};
  a.stateScale = v({1, 2, 1});
  a.controlScale = v({1, 0.5});
  a.parameterMap = {0};
  PathConstraint pc;
  pc.name = "timed";
  pc.function = std::make_shared<LambdaNodeFunction>(
      2,
      [](const NodePoint& at, VectorIn x, VectorIn u, VectorIn p, VectorOut g) {
        g[0] = x[0] * x[1] + std::sin(at.t) * u[0] + p[0] * p[2];
        g[1] = x[2] * x[2] - u[1] * at.t;
      },
      LambdaNodeFunction::Jacobian{}, std::vector<std::string>{"g0", "g1"}, true);
  pc.lower = v({-10, -10});
  pc.upper = v({10, 10});
  a.pathConstraints.push_back(pc);
  LeastSquaresTerm lsq;
  lsq.name = "track";
  lsq.weight = 0.7;
  lsq.residual = std::make_shared<LambdaNodeFunction>(
      2,
      [](const NodePoint& at, VectorIn x, VectorIn u, VectorIn p, VectorOut r) {
        r[0] = x[0] - std::cos(at.t);
        r[1] = 0.5 * u[1] + p[1] * x[2];
      },
      [](const NodePoint& at, VectorIn x, VectorIn, VectorIn p, MatrixOut gx, MatrixOut gu,
         MatrixOut gp) {
        (void)at;
        gx(0, 0) = 1;
        gx(1, 2) = p[1];
        gu(1, 1) = 0.5;
        gp(1, 1) = x[2];
      },
      std::vector<std::string>{}, true);
  a.leastSquaresTerms.push_back(lsq);
  a.lagrangeTerms.push_back({"energy", 0.3,
                             std::make_shared<LambdaNodeFunction>(
                                 1, [](const NodePoint&, VectorIn x, VectorIn u, VectorIn,
                                       VectorOut o) { o[0] = u.squaredNorm() + x[1] * x[1]; })});

  auto second = std::make_shared<LambdaDynamics>(
      2, 1, 0,
      [](double t, VectorIn x, VectorIn u, VectorIn, VectorOut xd) {
        xd[0] = x[1] * std::cos(0.5 * t);
        xd[1] = -x[0] + u[0] - 0.2 * x[1] * x[1];
      },
      [](double t, VectorIn x, VectorIn, VectorIn, MatrixOut fx, MatrixOut fu, MatrixOut) {
        fx(0, 1) = std::cos(0.5 * t);
        fx(1, 0) = -1;
        fx(1, 1) = -0.4 * x[1];
        fu(1, 0) = 1;
      },
      std::vector<std::string>{"y", "w"}, std::vector<std::string>{"f"}, true);
  Phase b;
  b.name = "second";
  b.dynamics = second;
  b.numIntervals = 3;
  b.controlType = ControlType::PiecewiseLinear;
  b.nodePositions = {0.0, 0.2, 0.55, 1.0};
  b.duration = {0.2, 2.0, 0.5};
  b.lagrangeTerms.push_back(
      {"timed", 1.0,
       std::make_shared<LambdaNodeFunction>(
           1,
           [](const NodePoint& at, VectorIn x, VectorIn u, VectorIn p, VectorOut o) {
             o[0] = u[0] * u[0] * (1 + 0.1 * at.t) + p[0] * x[0] * x[1];
           },
           LambdaNodeFunction::Jacobian{}, std::vector<std::string>{"L"}, true)});
  p.phases = {a, b};
  Transition tr;
  tr.name = "impact";
  tr.map = std::make_shared<LambdaTransition>(3, 2, 1, [](VectorIn xm, VectorIn p, VectorOut xp) {
    xp[0] = xm[0] + p[0] * xm[2];
    xp[1] = xm[1] * (1 - 0.5 * p[0]);
  });
  tr.parameterMap = {1};
  p.transitions = {tr};
  PointConstraint link;
  link.name = "link";
  link.nodes = {{0, 2}, {1, -1}};
  link.function = std::make_shared<LambdaPointFunction>(
      1,
      [](const PointArgs& a, VectorOut r) {
        r[0] = a.x[0][0] * a.x[1][1] + a.t[1] - a.t[0] + a.u[1][0] * a.p[0];
      },
      [](const PointArgs& a, PointJacobian& j) {
        j.x[0](0, 0) = a.x[1][1];
        j.x[1](0, 1) = a.x[0][0];
        j.t[0][0] = -1;
        j.t[1][0] = 1;
        j.u[1](0, 0) = a.p[0];
        j.p(0, 0) = a.u[1][0];
      },
      std::vector<std::string>{}, true);
  link.upper = v({kInf});
  link.lower = v({-5});
  p.pointConstraints.push_back(link);
  PointConstraint fdLink = link;
  fdLink.name = "link-fd";
  fdLink.function = std::make_shared<LambdaPointFunction>(
      1,
      [](const PointArgs& a, VectorOut r) {
        r[0] = std::sin(a.x[0][1]) * a.t[0] + a.u[0][1] * a.x[1][0];
      },
      LambdaPointFunction::Jacobian{}, std::vector<std::string>{}, true);
  fdLink.nodes = {{0, -1}, {1, 1}};
  p.pointConstraints.push_back(fdLink);
  MayerTerm m;
  m.name = "params";
  m.weight = 2.0;
  m.function = std::make_shared<LambdaPointFunction>(
      1, [](const PointArgs& a, VectorOut o) { o[0] = a.p[0] * a.p[0] + a.p[1] * a.p[2]; });
  p.mayerTerms.push_back(m);
  MayerTerm m2;
  m2.name = "end";
  m2.nodes = {{1, -1}};
  m2.function = std::make_shared<LambdaPointFunction>(
      1, [](const PointArgs& a, VectorOut o) { o[0] = a.x[0][0] * a.x[0][0] * a.t[0]; },
      LambdaPointFunction::Jacobian{}, std::vector<std::string>{}, true);
  p.mayerTerms.push_back(m2);
  return p;
}

/// A point with non-trivial values everywhere.
inline Iterate kitchenSinkPoint(const Problem& p) {
  Iterate it;
  int seed = 1;
  auto next = [&] {
    seed = (seed * 1103515245 + 12345) & 0x7fffffff;
    return (seed % 2000) / 1000.0 - 1.0;
  };
  for (size_t i = 0; i < p.phases.size(); ++i) {
    PhaseIterate ph;
    ph.duration = 0.7 + 0.1 * static_cast<double>(i);
    const int nx = p.phases[i].dynamics->numStates(), nu = p.phases[i].dynamics->numControls();
    ph.states.resize(nx, p.phases[i].numIntervals + 1);
    ph.controls.resize(nu, numControlNodes(p.phases[i]));
    for (int k = 0; k < ph.states.size(); ++k) ph.states.data()[k] = 0.8 * next();
    for (int k = 0; k < ph.controls.size(); ++k) ph.controls.data()[k] = next();
    it.phases.push_back(ph);
  }
  it.parameters = v({1.3, 0.4, 2.0});
  return it;
}

}  // namespace longjump::ocp::testing
