#include "experiments/phase_dynamics.hpp"

#include <algorithm>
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
                                             Differences differences, bool springParameters,
                                             double rollRadius_m)
    : model_(std::move(model)),
      layout_(model_),
      differences_(differences),
      springParameters_(springParameters) {
  if (point) contact_ = ContactPoint::of(model_, *point, rollRadius_m);
  if (springParameters_ && !model_.passiveAnkle())
    throw InputError(model_.name(), "parameters",
                     "the RSP's spring parameters need a model with a prosthesis");
}

std::vector<std::string> LongJumpPhaseDynamics::springParameterNames() {
  return {"rsp_stiffness", "rsp_damping", "rsp_rest_angle"};
}

std::vector<std::string> LongJumpPhaseDynamics::parameterNames() const {
  return springParameters_ ? springParameterNames() : std::vector<std::string>{};
}

PassiveSpringDamper LongJumpPhaseDynamics::withSpringParameters(PassiveSpringDamper spring,
                                                                ocp::VectorIn p) {
  spring.stiffness_Nm_per_rad = p[0];
  spring.damping_Nms_per_rad = p[1];
  spring.restAngle_rad = p[2];
  return spring;
}

void LongJumpPhaseDynamics::applyParameters(MultibodyDynamics& dyn, ocp::VectorIn p) const {
  if (!springParameters_) return;
  dyn.setPassiveAnkle(withSpringParameters(*model_.passiveAnkle(), p));
}

void LongJumpPhaseDynamics::calcParameterJacobian(MultibodyDynamics& dyn, ocp::VectorIn x,
                                                  ocp::VectorIn p,
                                                  Eigen::Ref<Eigen::MatrixXd> dqddot,
                                                  Eigen::MatrixXd* dlambda) const {
  const int a = model_.passiveAnkle()->dof;
  Eigen::MatrixXd column(layout_.nq(), 1);
  Eigen::MatrixXd dl;
  dyn.calcForceJacobian(contact_ ? &*contact_ : nullptr, layout_.q(x), {a}, column,
                        dlambda ? &dl : nullptr);
  // tau_F = -d qdot - k (q - theta0): d/dk = -(q - theta0), d/dd = -qdot, d/dtheta0 = k.
  const Eigen::Vector3d dtau(-(layout_.q(x)[a] - p[2]), -layout_.qdot(x)[a], p[0]);
  dqddot = column * dtau.transpose();
  if (dlambda) *dlambda = dl * dtau.transpose();
}

std::vector<std::string> LongJumpPhaseDynamics::stateNames() const { return layout_.names(); }

std::vector<std::string> LongJumpPhaseDynamics::controlNames() const {
  return layout_.controlNames();
}

std::unique_ptr<ocp::Workspace> LongJumpPhaseDynamics::createWorkspace() const {
  return std::make_unique<PhaseWorkspace>(model_);
}

MultibodyDynamics& LongJumpPhaseDynamics::dynamicsOf(ocp::Workspace& ws) {
  return phaseWorkspace(ws).dyn;
}

void LongJumpPhaseDynamics::calcRhs(ocp::Workspace& wsBase, double, ocp::VectorIn x,
                                    ocp::VectorIn u, ocp::VectorIn p, ocp::VectorOut xdot) const {
  auto& ws = phaseWorkspace(wsBase);
  applyParameters(ws.dyn, p);
  const StateLayout& L = layout_;
  const auto q = L.q(x), qd = L.qdot(x), tau = L.tau(x);
  auto lambda = ws.lambda.head(contact_ ? contact_->size() : 0);
  ws.dyn.calcAcceleration(contact_ ? &*contact_ : nullptr, q, qd, tau, ws.qdd, lambda);
  L.q(xdot) = qd;
  L.qdot(xdot) = ws.qdd;
  L.tau(xdot) = u;
}

void LongJumpPhaseDynamics::calcContactForce(ocp::Workspace& wsBase, ocp::VectorIn x,
                                             ocp::VectorIn p, ocp::VectorOut lambda) const {
  if (!contact_) return;
  auto& ws = phaseWorkspace(wsBase);
  applyParameters(ws.dyn, p);
  ws.dyn.calcAcceleration(&*contact_, layout_.q(x), layout_.qdot(x), layout_.tau(x), ws.qdd,
                          lambda);
}

void LongJumpPhaseDynamics::calcContactForceJacobian(ocp::Workspace& wsBase, ocp::VectorIn x,
                                                     ocp::VectorIn p, ocp::MatrixOut dx,
                                                     ocp::MatrixOut dp) const {
  if (!contact_) return;
  auto& ws = phaseWorkspace(wsBase);
  const StateLayout& L = layout_;
  const int m = contact_->size(), n = L.nq();
  applyParameters(ws.dyn, p);
  Eigen::VectorXd base(m), plus(m);
  ws.dyn.calcAcceleration(&*contact_, L.q(x), L.qdot(x), L.tau(x), ws.qdd, base);
  // q and qdot columns: forward differences, step relative to the coordinate's size.
  Eigen::VectorXd xp = x;
  for (int j = 0; j < 2 * n; ++j) {
    const double h = 1e-7 * std::max(1.0, std::abs(x[j]));
    xp[j] = x[j] + h;
    ws.dyn.calcAcceleration(&*contact_, L.q(xp), L.qdot(xp), L.tau(xp), ws.qdd, plus);
    dx.col(j) = (plus - base) / h;
    xp[j] = x[j];
  }
  Eigen::MatrixXd dqdd(n, L.nact()), dl;
  ws.dyn.calcTorqueJacobian(&*contact_, L.q(x), dqdd, &dl);
  dx.block(0, L.tauOffset(), m, L.nact()) = dl;
  if (springParameters_) {
    Eigen::MatrixXd dqddp(n, 3), dlp;
    calcParameterJacobian(ws.dyn, x, p, dqddp, &dlp);
    dp = dlp;
  }
}

bool LongJumpPhaseDynamics::calcJacobian(ocp::Workspace& wsBase, double, ocp::VectorIn x,
                                         ocp::VectorIn, ocp::VectorIn p, ocp::MatrixOut fx,
                                         ocp::MatrixOut fu, ocp::MatrixOut fp) const {
  auto& ws = phaseWorkspace(wsBase);
  applyParameters(ws.dyn, p);
  const StateLayout& L = layout_;
  const int n = L.nq(), na = L.nact();
  // Row blocks are d(qdot)/dt, d(qddot)/dt, d(tau)/dt; column blocks q, qdot, tau.
  // d qdot / d qdot = I, d tau/dt / d u = I: the linear parts.
  fx.block(L.qOffset(), L.qdotOffset(), n, n).setIdentity();
  fu.block(L.tauOffset(), 0, na, na).setIdentity();
  ws.dyn.calcAccelerationJacobian(
      contact_ ? &*contact_ : nullptr, L.q(x), L.qdot(x), L.tau(x), ws.qdd,
      fx.block(L.qdotOffset(), L.qOffset(), n, n), fx.block(L.qdotOffset(), L.qdotOffset(), n, n),
      fx.block(L.qdotOffset(), L.tauOffset(), n, na), differences_ == Differences::Central);
  if (springParameters_)
    calcParameterJacobian(ws.dyn, x, p, fp.block(L.qdotOffset(), 0, n, 3), nullptr);
  return true;
}

// --- touchdown ------------------------------------------------------------------------

namespace {
struct ImpactWorkspace final : ocp::Workspace {
  explicit ImpactWorkspace(const Model& m) : dyn(m) {}
  MultibodyDynamics dyn;
};
}  // namespace

TouchdownImpactMap::TouchdownImpactMap(Model model, const std::string& point, double rollRadius_m)
    : model_(std::move(model)),
      contact_(ContactPoint::of(model_, point, rollRadius_m)),
      layout_(model_) {}

std::unique_ptr<ocp::Workspace> TouchdownImpactMap::createWorkspace() const {
  return std::make_unique<ImpactWorkspace>(model_);
}

void TouchdownImpactMap::calc(ocp::Workspace& wsBase, ocp::VectorIn xMinus, ocp::VectorIn,
                              ocp::VectorOut xPlus) const {
  auto* ws = dynamic_cast<ImpactWorkspace*>(&wsBase);
  LONGJUMP_ASSERT(ws, "workspace was not created by TouchdownImpactMap");
  xPlus = xMinus;
  Eigen::VectorXd after(layout_.nq()), impulse(contact_.size());
  ws->dyn.applyImpactMap(contact_, layout_.q(xMinus), layout_.qdot(xMinus), after, impulse);
  layout_.qdot(xPlus) = after;
}

}  // namespace longjump
