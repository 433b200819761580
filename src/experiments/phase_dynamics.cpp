#include "experiments/phase_dynamics.hpp"

#include <cmath>
#include <limits>

#include "common/error.hpp"

namespace longjump {

namespace {
struct PhaseWorkspace final : ocp::Workspace {
  explicit PhaseWorkspace(const Model& m)
      : dyn(m),
        qdd(m.nq()),
        qddPlus(m.nq()),
        qddMinus(m.nq()),
        lambda(3),
        dqdd_dtau(m.nq(), m.numActuated()) {}
  MultibodyDynamics dyn;
  Eigen::VectorXd qdd, qddPlus, qddMinus, lambda;
  Eigen::MatrixXd dqdd_dtau;
};

PhaseWorkspace& phaseWorkspace(ocp::Workspace& ws) {
  auto* p = dynamic_cast<PhaseWorkspace*>(&ws);
  LONGJUMP_ASSERT(p, "workspace was not created by LongJumpPhaseDynamics");
  return *p;
}
}  // namespace

LongJumpPhaseDynamics::LongJumpPhaseDynamics(Model model, std::optional<std::string> point,
                                             Differences differences)
    : model_(std::move(model)), differences_(differences) {
  layout_.nq = model_.nq();
  layout_.nact = model_.numActuated();
  if (point) contact_ = ContactPoint::of(model_, *point);
}

std::vector<std::string> LongJumpPhaseDynamics::stateNames() const {
  std::vector<std::string> names;
  for (const auto& d : model_.dofs()) names.push_back(d.name);
  for (const auto& d : model_.dofs()) names.push_back(d.name + "_qdot");
  for (const auto& a : model_.actuatorNames()) names.push_back(a + "_tau");
  return names;
}

std::vector<std::string> LongJumpPhaseDynamics::controlNames() const {
  std::vector<std::string> names;
  for (const auto& a : model_.actuatorNames()) names.push_back(a + "_taudot");
  return names;
}

std::unique_ptr<ocp::Workspace> LongJumpPhaseDynamics::createWorkspace() const {
  return std::make_unique<PhaseWorkspace>(model_);
}

MultibodyDynamics& LongJumpPhaseDynamics::dynamicsOf(ocp::Workspace& ws) {
  return phaseWorkspace(ws).dyn;
}

void LongJumpPhaseDynamics::calcRhs(ocp::Workspace& wsBase, double, ocp::VectorIn x,
                                    ocp::VectorIn u, ocp::VectorIn, ocp::VectorOut xdot) const {
  auto& ws = phaseWorkspace(wsBase);
  const int n = layout_.nq, na = layout_.nact;
  auto q = x.segment(0, n), qd = x.segment(n, n), tau = x.segment(2 * n, na);
  if (contact_) {
    auto lambda = ws.lambda.head(contact_->size());
    ws.dyn.calcContactAcceleration(*contact_, q, qd, tau, ws.qdd, lambda);
  } else {
    ws.dyn.calcFlightAcceleration(q, qd, tau, ws.qdd);
  }
  xdot.segment(0, n) = qd;
  xdot.segment(n, n) = ws.qdd;
  xdot.segment(2 * n, na) = u;
}

void LongJumpPhaseDynamics::calcContactForce(ocp::Workspace& wsBase, ocp::VectorIn x,
                                             ocp::VectorOut lambda) const {
  if (!contact_) return;
  auto& ws = phaseWorkspace(wsBase);
  const int n = layout_.nq;
  ws.dyn.calcContactAcceleration(*contact_, x.segment(0, n), x.segment(n, n),
                                 x.segment(2 * n, layout_.nact), ws.qdd, lambda);
}

bool LongJumpPhaseDynamics::calcJacobian(ocp::Workspace& wsBase, double, ocp::VectorIn x,
                                         ocp::VectorIn, ocp::VectorIn, ocp::MatrixOut fx,
                                         ocp::MatrixOut fu, ocp::MatrixOut) const {
  auto& ws = phaseWorkspace(wsBase);
  const int n = layout_.nq, na = layout_.nact;
  // d qdot / d qdot = I, d tau/dt / d u = I: the linear parts.
  fx.block(0, n, n, n).setIdentity();
  fu.block(2 * n, 0, na, na).setIdentity();
  ws.dyn.calcAccelerationJacobian(contact_ ? &*contact_ : nullptr, x.segment(0, n), x.segment(n, n),
                                  x.segment(2 * n, na), ws.qdd, fx.block(n, 0, n, n),
                                  fx.block(n, n, n, n), fx.block(n, 2 * n, n, na),
                                  differences_ == Differences::Central);
  return true;
}

// --- touchdown ------------------------------------------------------------------------

namespace {
struct ImpactWorkspace final : ocp::Workspace {
  explicit ImpactWorkspace(const Model& m) : dyn(m) {}
  MultibodyDynamics dyn;
};
}  // namespace

TouchdownImpactMap::TouchdownImpactMap(Model model, const std::string& point)
    : model_(std::move(model)), contact_(ContactPoint::of(model_, point)) {
  layout_.nq = model_.nq();
  layout_.nact = model_.numActuated();
}

std::unique_ptr<ocp::Workspace> TouchdownImpactMap::createWorkspace() const {
  return std::make_unique<ImpactWorkspace>(model_);
}

void TouchdownImpactMap::calc(ocp::Workspace& wsBase, ocp::VectorIn xMinus, ocp::VectorIn,
                              ocp::VectorOut xPlus) const {
  auto* ws = dynamic_cast<ImpactWorkspace*>(&wsBase);
  LONGJUMP_ASSERT(ws, "workspace was not created by TouchdownImpactMap");
  const int n = layout_.nq;
  xPlus = xMinus;
  Eigen::VectorXd after(n), impulse(contact_.size());
  ws->dyn.applyImpactMap(contact_, xMinus.segment(0, n), xMinus.segment(n, n), after, impulse);
  xPlus.segment(n, n) = after;
}

}  // namespace longjump
