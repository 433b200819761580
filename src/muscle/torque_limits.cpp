#include "muscle/torque_limits.hpp"

#include <algorithm>
#include <limits>

#include "common/error.hpp"
#include "model/model.hpp"

namespace longjump::muscle {

TorqueLimits::TorqueLimits(const MuscleSet& set, const std::vector<std::string>& coordinates,
                           std::vector<int> qIndex)
    : qIndex_(std::move(qIndex)), names_(coordinates) {
  checkSize("TorqueLimits: q indices", static_cast<long>(coordinates.size()),
            static_cast<long>(qIndex_.size()));
  for (const auto& c : coordinates) {
    const auto [p, n] = set.musclesOf(c);
    pos_.push_back(set.muscles()[p]);
    neg_.push_back(set.muscles()[n]);
  }
}

namespace {
std::vector<std::string> actuatedNames(const Model& model) {
  std::vector<std::string> names;
  for (int i : model.actuatedDofs()) names.push_back(model.dofs()[i].name);
  return names;
}
}  // namespace

TorqueLimits::TorqueLimits(const MuscleSet& set, const Model& model)
    : TorqueLimits(set, actuatedNames(model), model.actuatedDofs()) {}

std::pair<double, double> TorqueLimits::bounds(int k, double q, double qdot) const {
  const MuscleTorque p = pos_[k].torque(q, qdot, 1.0);
  const MuscleTorque n = neg_[k].torque(q, qdot, 1.0);
  return {n.tau + p.passive, p.tau + n.passive};
}

std::vector<RestExcludedRange> TorqueLimits::restExcludedRanges(int k, double qLower, double qUpper,
                                                                int samples) const {
  LONGJUMP_ASSERT(k >= 0 && k < size() && samples >= 2 && qLower < qUpper,
                  "TorqueLimits::restExcludedRanges arguments");
  // sign > 0: tau_min > 0; sign < 0: tau_max < 0; 0: zero torque admissible.
  auto forced = [&](double q) {
    const auto [lo, hi] = bounds(k, q, 0.0);
    return lo > 0 ? 1 : (hi < 0 ? -1 : 0);
  };
  // The boundary between a and b (forced(a) != forced(b)), where one bound crosses zero.
  auto refine = [&](double a, double b) {
    const int fa = forced(a);
    while (b - a > 1e-9) {
      const double m = 0.5 * (a + b);
      (forced(m) == fa ? a : b) = m;
    }
    return 0.5 * (a + b);
  };
  std::vector<RestExcludedRange> out;
  double prevQ = qLower;
  int prev = forced(qLower);
  if (prev != 0) out.push_back({qLower, qUpper, prev, 0.0});
  for (int i = 1; i <= samples; ++i) {
    const double q = qLower + (qUpper - qLower) * i / samples;
    const int f = forced(q);
    if (f != prev) {
      const double edge = refine(prevQ, q);
      if (prev != 0) out.back().qTo = edge;
      if (f != 0) out.push_back({edge, qUpper, f, 0.0});
    }
    if (f != 0) {
      const auto [lo, hi] = bounds(k, q, 0.0);
      out.back().worstTorque = std::max(out.back().worstTorque, f > 0 ? lo : -hi);
    }
    prev = f;
    prevQ = q;
  }
  return out;
}

void TorqueLimits::calc(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qdot,
                        Eigen::Ref<Eigen::VectorXd> tauMin,
                        Eigen::Ref<Eigen::VectorXd> tauMax) const {
  const int n = size();
  LONGJUMP_ASSERT(tauMin.size() == n && tauMax.size() == n, "TorqueLimits::calc output sizes");
  for (int k = 0; k < n; ++k) {
    const int i = qIndex_[k];
    LONGJUMP_ASSERT(i < q.size() && i < qdot.size(), "TorqueLimits::calc: q too short");
    const auto [lo, hi] = bounds(k, q[i], qdot[i]);
    tauMin[k] = lo;
    tauMax[k] = hi;
  }
}

void TorqueLimits::calcDiff(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qdot,
                            Eigen::Ref<Eigen::VectorXd> tauMin, Eigen::Ref<Eigen::VectorXd> tauMax,
                            Eigen::Ref<Eigen::VectorXd> dMin_dq,
                            Eigen::Ref<Eigen::VectorXd> dMin_dqdot,
                            Eigen::Ref<Eigen::VectorXd> dMax_dq,
                            Eigen::Ref<Eigen::VectorXd> dMax_dqdot) const {
  const int n = size();
  LONGJUMP_ASSERT(tauMin.size() == n && tauMax.size() == n && dMin_dq.size() == n &&
                      dMin_dqdot.size() == n && dMax_dq.size() == n && dMax_dqdot.size() == n,
                  "TorqueLimits::calcDiff output sizes");
  for (int k = 0; k < n; ++k) {
    const int i = qIndex_[k];
    LONGJUMP_ASSERT(i < q.size() && i < qdot.size(), "TorqueLimits::calcDiff: q too short");
    const BoundsWithPartials b = boundsWithPartials(k, q[i], qdot[i]);
    tauMin[k] = b.tauMin;
    dMin_dq[k] = b.dMin_dq;
    dMin_dqdot[k] = b.dMin_dqdot;
    tauMax[k] = b.tauMax;
    dMax_dq[k] = b.dMax_dq;
    dMax_dqdot[k] = b.dMax_dqdot;
  }
}

TorqueLimits::BoundsWithPartials TorqueLimits::boundsWithPartials(int k, double q,
                                                                  double qdot) const {
  const MuscleTorque p = pos_[k].torque(q, qdot, 1.0);
  const MuscleTorque n = neg_[k].torque(q, qdot, 1.0);
  return {n.tau + p.passive, n.dtau_dq + p.dpassive_dq, n.dtau_dqdot + p.dpassive_dqdot,
          p.tau + n.passive, p.dtau_dq + n.dpassive_dq, p.dtau_dqdot + n.dpassive_dqdot};
}

TorqueBoundConstraint::TorqueBoundConstraint(TorqueLimits limits, int nq, int qOffset,
                                             int qdotOffset, int tauOffset)
    : limits_(std::move(limits)), nq_(nq) {
  qOff_ = qOffset < 0 ? 0 : qOffset;
  qdotOff_ = qdotOffset < 0 ? nq : qdotOffset;
  tauOff_ = tauOffset < 0 ? 2 * nq : tauOffset;
  nx_ = std::max({qOff_ + nq, qdotOff_ + nq, tauOff_ + limits_.size()});
  for (int i : limits_.qIndex())
    LONGJUMP_ASSERT(i >= 0 && i < nq, "TorqueBoundConstraint: q index out of range");
}

std::vector<std::pair<int, int>> TorqueBoundConstraint::jacobianStructure() const {
  std::vector<std::pair<int, int>> s;
  const int n = limits_.size();
  s.reserve(3 * 2 * n);
  for (int half = 0; half < 2; ++half)
    for (int k = 0; k < n; ++k) {
      const int row = half * n + k, i = limits_.qIndex()[k];
      s.emplace_back(row, qOff_ + i);
      s.emplace_back(row, qdotOff_ + i);
      s.emplace_back(row, tauOff_ + k);
    }
  return s;
}

void TorqueBoundConstraint::eval(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::VectorXd> g) const {
  const int n = limits_.size();
  checkSize("TorqueBoundConstraint: x", nx_, x.size());
  checkSize("TorqueBoundConstraint: g", 2 * n, g.size());
  for (int k = 0; k < n; ++k) {
    const int i = limits_.qIndex()[k];
    const auto [lo, hi] = limits_.bounds(k, x[qOff_ + i], x[qdotOff_ + i]);
    const double tau = x[tauOff_ + k];
    g[k] = tau - lo;
    g[n + k] = hi - tau;
  }
}

void TorqueBoundConstraint::evalWithJacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                             Eigen::Ref<Eigen::VectorXd> g,
                                             Eigen::Ref<Eigen::VectorXd> jac) const {
  const int n = limits_.size();
  checkSize("TorqueBoundConstraint: x", nx_, x.size());
  checkSize("TorqueBoundConstraint: g", 2 * n, g.size());
  checkSize("TorqueBoundConstraint: Jacobian values", 6 * n, jac.size());
  for (int k = 0; k < n; ++k) {
    const int i = limits_.qIndex()[k];
    const double q = x[qOff_ + i], qd = x[qdotOff_ + i], tau = x[tauOff_ + k];
    const auto b = limits_.boundsWithPartials(k, q, qd);
    // Lower row: tau - tau_min
    g[k] = tau - b.tauMin;
    jac[3 * k + 0] = -b.dMin_dq;
    jac[3 * k + 1] = -b.dMin_dqdot;
    jac[3 * k + 2] = 1.0;
    // Upper row: tau_max - tau
    const int r = 3 * (n + k);
    g[n + k] = b.tauMax - tau;
    jac[r + 0] = b.dMax_dq;
    jac[r + 1] = b.dMax_dqdot;
    jac[r + 2] = -1.0;
  }
}

void TorqueBoundConstraint::evalWithDenseJacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                  Eigen::Ref<Eigen::VectorXd> g,
                                                  Eigen::Ref<Eigen::MatrixXd> gx) const {
  const int n = limits_.size();
  checkSize("TorqueBoundConstraint: x", nx_, x.size());
  checkSize("TorqueBoundConstraint: g", 2 * n, g.size());
  checkSize("TorqueBoundConstraint: Jacobian rows", 2 * n, gx.rows());
  checkSize("TorqueBoundConstraint: Jacobian columns", nx_, gx.cols());
  for (int k = 0; k < n; ++k) {
    const int i = limits_.qIndex()[k];
    const double q = x[qOff_ + i], qd = x[qdotOff_ + i], tau = x[tauOff_ + k];
    const auto b = limits_.boundsWithPartials(k, q, qd);
    g[k] = tau - b.tauMin;
    gx(k, qOff_ + i) = -b.dMin_dq;
    gx(k, qdotOff_ + i) = -b.dMin_dqdot;
    gx(k, tauOff_ + k) = 1.0;
    g[n + k] = b.tauMax - tau;
    gx(n + k, qOff_ + i) = b.dMax_dq;
    gx(n + k, qdotOff_ + i) = b.dMax_dqdot;
    gx(n + k, tauOff_ + k) = -1.0;
  }
}

std::vector<std::string> TorqueBoundConstraint::outputNames() const {
  std::vector<std::string> names;
  for (const auto& c : limits_.coordinates()) names.push_back("tau_min:" + c);
  for (const auto& c : limits_.coordinates()) names.push_back("tau_max:" + c);
  return names;
}

Eigen::VectorXd TorqueBoundConstraint::typicalScale() const {
  const int n = limits_.size();
  Eigen::VectorXd s(2 * n);
  for (int k = 0; k < n; ++k)
    s[k] = s[n + k] = std::max(limits_.positiveMuscle(k).isometricTorque(),
                               limits_.negativeMuscle(k).isometricTorque());
  return s;
}

}  // namespace longjump::muscle
