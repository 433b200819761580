#include "dynamics/multibody_dynamics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "common/error.hpp"
#include "dynamics/newton_euler.hpp"
#include "model/model_description.hpp"
#include "model/workspace.hpp"

namespace longjump {

ContactPoint ContactPoint::of(const Model& model, const std::string& pointName,
                              double rollRadius_m) {
  ContactPoint c;
  c.name = pointName;
  c.point = model.pointIndex(pointName);
  c.segment = model.description().pointSegment[c.point];
  c.local = model.points()[c.point].position_m;
  // In 2d+ the base moves in the sagittal plane only, so the point's y is fixed already
  // and a y constraint would make G rank deficient.
  c.axes = model.variant() == Variant::ThreeD ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 2};
  if (!(rollRadius_m >= 0) || !std::isfinite(rollRadius_m))
    throw InputError(model.name(), pointName,
                     "a rolling contact's radius must be a finite number >= 0 (m)");
  if (rollRadius_m > 0) {
    const std::string why = whyItCannotRoll(model, pointName);
    if (!why.empty()) throw InputError(model.name(), pointName, why);
  }
  c.rollRadius_m = rollRadius_m;
  c.centre = c.local + Eigen::Vector3d(0, 0, rollRadius_m);
  return c;
}

std::string ContactPoint::whyItCannotRoll(const Model& model, const std::string& pointName) {
  const std::string& segment = model.points()[model.pointIndex(pointName)].segment;
  if (segment.rfind("foot_", 0) == 0) return "";
  return "a rolling contact needs a point on a foot (whose z axis is the sole's normal); " +
         pointName + " is on " + segment;
}

struct MultibodyDynamics::Scratch {
  Eigen::MatrixXd M;  // n x n, the tree dynamics' mass matrix
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd zero, r1;  // n
  Eigen::VectorXd r2;        // 3
  SimTK::Vector mobilityForce, udot, v, minvV;
  SimTK::Vector_<SimTK::SpatialVec> A_GB;
  SimTK::Matrix JS;
  SimTK::Matrix JF;  // a rolling contact's frame Jacobian (6 x n: angular, then linear)
  SimTK::Matrix Minv;
  Eigen::VectorXd force;
  Eigen::MatrixXd G;       // m x n
  Eigen::VectorXd bias;    // m: G-dot qdot
  Eigen::MatrixXd MinvGT;  // n x m
  Eigen::MatrixXd Minv_e;  // n x n
};

namespace {
// The contact's Schur complement G M^-1 G^T is at most 3 x 3: a fixed-capacity matrix keeps
// the hot path free of heap allocations.
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;

void toSimTK(const Eigen::Ref<const Eigen::VectorXd>& in, SimTK::Vector& out) {
  for (int i = 0; i < in.size(); ++i) out[i] = in[i];
}
void toEigen(const SimTK::Vector& in, Eigen::Ref<Eigen::VectorXd> out) {
  for (int i = 0; i < out.size(); ++i) out[i] = in[i];
}
// The contact's Schur complement of the KKT system (at most 3 x 3):
// (G M^-1 G^T) lambda = -(G qddot_free + Gdot qdot), then qddot = qddot_free + M^-1 G^T lambda.
void solveContactSchur(const std::string& contact, const Eigen::Ref<const Eigen::MatrixXd>& G,
                       const Eigen::Ref<const Eigen::MatrixXd>& MinvGT,
                       const Eigen::Ref<const Eigen::VectorXd>& bias,
                       Eigen::Ref<Eigen::VectorXd> qddot, Eigen::Ref<Eigen::VectorXd> lambda) {
  const int m = static_cast<int>(G.rows());
  SmallMatrix S(m, m);
  S.noalias() = G * MinvGT;
  Eigen::LDLT<SmallMatrix> ldlt(S);
  if (ldlt.info() != Eigen::Success)
    throw NumericalError("contact KKT system of " + contact + " is singular");
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  rhs.head(m) = -(G * qddot + bias);
  lambda = ldlt.solve(rhs.head(m));
  qddot.noalias() += MinvGT * lambda;
}

// d qddot / d f for the generalized forces at `dofs`: the columns of M^-1, projected onto the
// contact (G with m >= 0 rows) since lambda depends on f through -(G M^-1 G^T)^-1 G M^-1 f.
void forceColumns(const Eigen::MatrixXd& Minv, const Eigen::Ref<const Eigen::MatrixXd>& G,
                  const std::vector<int>& dofs, Eigen::Ref<Eigen::MatrixXd> dqddot,
                  Eigen::MatrixXd* dlambda) {
  const int nd = static_cast<int>(dofs.size());
  for (int k = 0; k < nd; ++k) dqddot.col(k) = Minv.col(dofs[k]);
  if (G.rows() == 0) {
    if (dlambda) dlambda->resize(0, nd);
    return;
  }
  Eigen::MatrixXd MinvGT = Minv * G.transpose();
  Eigen::MatrixXd S = G * MinvGT;
  Eigen::MatrixXd dl = -S.ldlt().solve(G * dqddot);
  dqddot.noalias() += MinvGT * dl;
  if (dlambda) *dlambda = dl;
}
}  // namespace

MultibodyDynamics::MultibodyDynamics(const Model& model)
    : ws_(model.createWorkspace()),
      ne_(std::make_unique<NewtonEulerResidual>(model)),
      passiveAnkle_(model.passiveAnkle()),
      nq_(model.nq()),
      nact_(model.numActuated()),
      headSegment_(model.segmentIndex("head")),
      s_(std::make_unique<Scratch>()) {
  s_->mobilityForce.resize(nq_);
  s_->udot.resize(nq_);
  s_->v.resize(nq_);
  s_->minvV.resize(nq_);
  s_->force.resize(nq_);
  s_->G.resize(3, nq_);
  s_->bias.resize(3);
  s_->MinvGT.resize(nq_, 3);
  s_->M.resize(nq_, nq_);
  s_->llt = Eigen::LLT<Eigen::MatrixXd>(nq_);
  s_->zero = Eigen::VectorXd::Zero(nq_);
  s_->r1.resize(nq_);
  s_->r2.resize(3);
  for (const auto& d : model.dofs()) translational_.push_back(d.kind == DofKind::Translational);
}

MultibodyDynamics::~MultibodyDynamics() = default;

const Model& MultibodyDynamics::model() const { return ws_->model(); }

void MultibodyDynamics::calcGeneralizedForce(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                             const Eigen::Ref<const Eigen::VectorXd>& tau,
                                             Eigen::Ref<Eigen::VectorXd> force) const {
  checkSize("tau", nact_, tau.size());
  force.setZero();
  const auto& act = model().actuatedDofs();
  for (int k = 0; k < nact_; ++k) force[act[k]] = tau[k];
  if (passiveAnkle_)
    force[passiveAnkle_->dof] +=
        passiveAnkle_->torque(q[passiveAnkle_->dof], qdot[passiveAnkle_->dof]);
}

void MultibodyDynamics::setPassiveAnkle(const PassiveSpringDamper& spring) {
  LONGJUMP_ASSERT(passiveAnkle_ && spring.dof == passiveAnkle_->dof,
                  "setPassiveAnkle: " + model().name() + " has no RSP ankle at that coordinate");
  passiveAnkle_ = spring;
}

void MultibodyDynamics::setState(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  ws_->setState(q, qdot);
}

void MultibodyDynamics::realizeDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  ws_->setState(q, qdot);
  ws_->system().realize(ws_->state(), SimTK::Stage::Dynamics);
}

void MultibodyDynamics::calcFlightAcceleration(const Eigen::Ref<const Eigen::VectorXd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                               const Eigen::Ref<const Eigen::VectorXd>& tau,
                                               Eigen::Ref<Eigen::VectorXd> qddot) {
  checkSize("qddot", nq_, qddot.size());
  realizeDynamics(q, qdot);
  calcGeneralizedForce(q, qdot, tau, s_->force);
  toSimTK(s_->force, s_->mobilityForce);
  // O(n) articulated-body solve of M udot = f_applied - N (gravity as body forces).
  ws_->matter().calcAccelerationIgnoringConstraints(ws_->state(), s_->mobilityForce,
                                                    ws_->gravity().getBodyForces(ws_->state()),
                                                    s_->udot, s_->A_GB);
  toEigen(s_->udot, qddot);
}

void MultibodyDynamics::contactRows(const ContactPoint& c, bool withBias) {
  const auto body = ws_->bodyIndex(c.segment);
  if (!c.rolls()) {
    const SimTK::Vec3 station(c.local.x(), c.local.y(), c.local.z());
    ws_->matter().calcStationJacobian(ws_->state(), body, station, s_->JS);
    for (int r = 0; r < c.size(); ++r)
      for (int j = 0; j < nq_; ++j) s_->G(r, j) = s_->JS(c.axes[r], j);
    if (!withBias) return;
    const SimTK::Vec3 b = ws_->matter().calcBiasForStationJacobian(ws_->state(), body, station);
    for (int r = 0; r < c.size(); ++r) s_->bias[r] = b[c.axes[r]];
    return;
  }
  // Rolling: P's material velocity v_C + R e_z x omega, where e_z x omega =
  // (-omega_y, omega_x, 0); the same combination of the frame's acceleration bias is
  // P's (d/dt of the constraint at fixed R and e_z: the contact's constraint stays linear
  // in the velocities, Featherstone 2008, sec. 8.2).
  const double R = c.rollRadius_m;
  const SimTK::Vec3 station(c.centre.x(), c.centre.y(), c.centre.z());
  ws_->matter().calcFrameJacobian(ws_->state(), body, station, s_->JF);
  auto rolled = [R](int axis, auto angular, auto linear) {
    if (axis == 0) return linear(0) - R * angular(1);
    if (axis == 1) return linear(1) + R * angular(0);
    return linear(2);
  };
  for (int r = 0; r < c.size(); ++r)
    for (int j = 0; j < nq_; ++j)
      s_->G(r, j) = rolled(
          c.axes[r], [&](int k) { return s_->JF(k, j); }, [&](int k) { return s_->JF(3 + k, j); });
  if (!withBias) return;
  const SimTK::SpatialVec b = ws_->matter().calcBiasForFrameJacobian(ws_->state(), body, station);
  for (int r = 0; r < c.size(); ++r)
    s_->bias[r] = rolled(
        c.axes[r], [&](int k) { return b[0][k]; }, [&](int k) { return b[1][k]; });
}

void MultibodyDynamics::contactGeometry(const ContactPoint& c) { contactRows(c, false); }

void MultibodyDynamics::contactJacobian(const ContactPoint& c) { contactRows(c, true); }

void MultibodyDynamics::minvGTranspose(int m) {
  for (int r = 0; r < m; ++r) {
    for (int j = 0; j < nq_; ++j) s_->v[j] = s_->G(r, j);
    ws_->matter().multiplyByMInv(ws_->state(), s_->v, s_->minvV);
    for (int j = 0; j < nq_; ++j) s_->MinvGT(j, r) = s_->minvV[j];
  }
}

void MultibodyDynamics::calcContactAcceleration(const ContactPoint& c,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                                const Eigen::Ref<const Eigen::VectorXd>& tau,
                                                Eigen::Ref<Eigen::VectorXd> qddot,
                                                Eigen::Ref<Eigen::VectorXd> lambda) {
  const int m = c.size();
  checkSize("lambda", m, lambda.size());
  calcFlightAcceleration(q, qdot, tau, qddot);  // unconstrained qddot_free
  contactJacobian(c);
  minvGTranspose(m);
  solveContactSchur(c.name, s_->G.topRows(m), s_->MinvGT.leftCols(m), s_->bias.head(m), qddot,
                    lambda);
}

void MultibodyDynamics::calcAcceleration(const ContactPoint* c,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                         const Eigen::Ref<const Eigen::VectorXd>& tau,
                                         Eigen::Ref<Eigen::VectorXd> qddot,
                                         Eigen::Ref<Eigen::VectorXd> lambda) {
  checkSize("q", nq_, q.size());
  checkSize("qdot", nq_, qdot.size());
  checkSize("qddot", nq_, qddot.size());
  const int m = c ? c->size() : 0;
  checkSize("lambda", m, lambda.size());
  calcGeneralizedForce(q, qdot, tau, s_->force);
  // r1 = N(q, qdot) + gravity - f and r2 = Gdot qdot: the residuals at qddot = 0, lambda = 0.
  auto r2 = s_->r2.head(m);
  ne_->evaluate(c, q, qdot, s_->zero, s_->force, lambda.setZero(), s_->r1, r2);
  ne_->massMatrix(q, s_->M);
  s_->llt.compute(s_->M);
  if (s_->llt.info() != Eigen::Success)
    throw NumericalError("mass matrix of " + model().name() + " is not positive definite");
  qddot = s_->llt.solve(-s_->r1);
  if (!c) return;
  auto G = s_->G.topRows(m);
  ne_->contactRows(*c, q, G);
  auto MinvGT = s_->MinvGT.leftCols(m);
  MinvGT = s_->llt.solve(G.transpose());
  solveContactSchur(c->name, G, MinvGT, r2, qddot, lambda);
}

void MultibodyDynamics::calcTorqueJacobian(const ContactPoint* c,
                                           const Eigen::Ref<const Eigen::VectorXd>& q,
                                           Eigen::Ref<Eigen::MatrixXd> dqddot,
                                           Eigen::MatrixXd* dlambda) {
  LONGJUMP_ASSERT(dqddot.rows() == nq_ && dqddot.cols() == nact_, "torque Jacobian size");
  calcForceJacobian(c, q, model().actuatedDofs(), dqddot, dlambda);
}

void MultibodyDynamics::calcForceJacobian(const ContactPoint* c,
                                          const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const std::vector<int>& dofs,
                                          Eigen::Ref<Eigen::MatrixXd> dqddot,
                                          Eigen::MatrixXd* dlambda) {
  const int nd = static_cast<int>(dofs.size());
  LONGJUMP_ASSERT(dqddot.rows() == nq_ && dqddot.cols() == nd, "force Jacobian size");
  ws_->setQ(q);
  // One O(n^2) M^-1 beats nd O(n) solves for nd close to n.
  ws_->matter().calcMInv(ws_->state(), s_->Minv);
  s_->Minv_e.resize(nq_, nq_);
  for (int i = 0; i < nq_; ++i)
    for (int j = 0; j < nq_; ++j) s_->Minv_e(i, j) = s_->Minv(i, j);
  const int m = c ? c->size() : 0;
  if (c) contactGeometry(*c);  // G needs only positions; the bias is not used here
  forceColumns(s_->Minv_e, s_->G.topRows(m), dofs, dqddot, dlambda);
}

void MultibodyDynamics::kktResidual(const ContactPoint* c,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                    const Eigen::Ref<const Eigen::VectorXd>& tau,
                                    const Eigen::VectorXd& qddot, const Eigen::VectorXd& lambda,
                                    Eigen::Ref<Eigen::VectorXd> r1,
                                    Eigen::Ref<Eigen::VectorXd> r2) {
  ws_->setState(q, qdot);
  calcGeneralizedForce(q, qdot, tau, s_->force);
  toSimTK(s_->force, s_->mobilityForce);
  toSimTK(qddot, s_->udot);
  // Recursive Newton-Euler: M qddot + N - f_applied (gravity passed as body forces).
  ws_->matter().calcResidualForceIgnoringConstraints(ws_->state(), s_->mobilityForce,
                                                     ws_->gravity().getBodyForces(ws_->state()),
                                                     s_->udot, s_->minvV);
  toEigen(s_->minvV, r1);
  if (!c) return;
  contactJacobian(*c);
  const int m = c->size();
  r1.noalias() -= s_->G.topRows(m).transpose() * lambda;
  r2.noalias() = s_->G.topRows(m) * qddot + s_->bias.head(m);
}

void MultibodyDynamics::calcInverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                            const Eigen::Ref<const Eigen::VectorXd>& qddot,
                                            const std::vector<ExternalLoad>& loads,
                                            Eigen::Ref<Eigen::VectorXd> generalizedForce) {
  checkSize("qddot", nq_, qddot.size());
  checkSize("generalized force", nq_, generalizedForce.size());
  ws_->setState(q, qdot);
  ws_->system().realize(ws_->state(), SimTK::Stage::Velocity);
  const Eigen::VectorXd noTorque = Eigen::VectorXd::Zero(nact_);
  calcGeneralizedForce(q, qdot, noTorque, s_->force);  // the RSP's passive torque only
  toSimTK(s_->force, s_->mobilityForce);
  toSimTK(qddot, s_->udot);
  const auto& matter = ws_->matter();
  SimTK::Vector_<SimTK::SpatialVec> bodyForces = ws_->gravity().getBodyForces(ws_->state());
  for (const ExternalLoad& load : loads) {
    LONGJUMP_ASSERT(load.segment >= 0 && load.segment < static_cast<int>(model().segments().size()),
                    "ExternalLoad segment index");
    const SimTK::MobilizedBody& body = matter.getMobilizedBody(ws_->bodyIndex(load.segment));
    const SimTK::Vec3 station = body.findStationAtGroundPoint(
        ws_->state(), SimTK::Vec3(load.point.x(), load.point.y(), load.point.z()));
    matter.addInStationForce(ws_->state(), body.getMobilizedBodyIndex(), station,
                             SimTK::Vec3(load.force.x(), load.force.y(), load.force.z()),
                             bodyForces);
    matter.addInBodyTorque(ws_->state(), body.getMobilizedBodyIndex(),
                           SimTK::Vec3(load.torque.x(), load.torque.y(), load.torque.z()),
                           bodyForces);
  }
  // Simbody's residual M udot + N - f_applied is the force still needed to make udot.
  matter.calcResidualForceIgnoringConstraints(ws_->state(), s_->mobilityForce, bodyForces, s_->udot,
                                              s_->minvV);
  toEigen(s_->minvV, generalizedForce);
}

void MultibodyDynamics::calcAccelerationJacobian(
    const ContactPoint* c, const Eigen::Ref<const Eigen::VectorXd>& q0,
    const Eigen::Ref<const Eigen::VectorXd>& qd0, const Eigen::Ref<const Eigen::VectorXd>& tau,
    Eigen::Ref<Eigen::VectorXd> qddot, Eigen::Ref<Eigen::MatrixXd> dq,
    Eigen::Ref<Eigen::MatrixXd> dqdot, Eigen::Ref<Eigen::MatrixXd> dtau, bool central) {
  const int n = nq_, m = c ? c->size() : 0;
  LONGJUMP_ASSERT(dq.rows() == n && dq.cols() == n && dqdot.rows() == n && dqdot.cols() == n,
                  "acceleration Jacobian size");
  // Base point: qddot, lambda, M^-1, G and the torque columns, from Simbody or from the tree
  // dynamics.
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(m);
  Eigen::MatrixXd G, MinvGT;
  Eigen::LDLT<Eigen::MatrixXd> S;
  const Eigen::MatrixXd& Minv = s_->Minv_e;
  if (jacobianResidual_ == JacobianResidual::Simbody) {
    if (c)
      calcContactAcceleration(*c, q0, qd0, tau, qddot, lambda);
    else
      calcFlightAcceleration(q0, qd0, tau, qddot);
    Eigen::MatrixXd dl;
    calcTorqueJacobian(c, q0, dtau, c ? &dl : nullptr);
    if (c) {
      contactJacobian(*c);  // at the base point (calcTorqueJacobian left q there)
      G = s_->G.topRows(m);
    }
  } else {
    // The tree dynamics' base point leaves M's Cholesky factor and G in the scratch.
    calcAcceleration(c, q0, qd0, tau, qddot, lambda);
    s_->Minv_e.setIdentity(n, n);
    s_->llt.solveInPlace(s_->Minv_e);
    forceColumns(s_->Minv_e, s_->G.topRows(m), model().actuatedDofs(), dtau, nullptr);
    if (c) G = s_->G.topRows(m);
  }
  if (c) {
    MinvGT = Minv * G.transpose();
    S.compute(G * MinvGT);
  }
  const Eigen::VectorXd qdd0 = qddot;
  // d qddot from the linearised KKT system: M dqdd - G^T dl = -r1, G dqdd = -r2.
  auto solve = [&](const Eigen::VectorXd& r1, const Eigen::VectorXd& r2, auto out) {
    Eigen::VectorXd minvR1 = Minv * r1;
    if (!c) {
      out = -minvR1;
      return;
    }
    Eigen::VectorXd dlam = S.solve(G * minvR1 - r2);
    out = -minvR1 + MinvGT * dlam;
  };
  const double rel = central ? std::cbrt(std::numeric_limits<double>::epsilon())
                             : std::sqrt(std::numeric_limits<double>::epsilon());
  Eigen::VectorXd q = q0, qd = qd0, r1p(n), r2p(m), r1m(n), r2m(m);
  auto residual = [&](Eigen::VectorXd& r1, Eigen::VectorXd& r2) {
    if (jacobianResidual_ == JacobianResidual::Simbody) {
      kktResidual(c, q, qd, tau, qdd0, lambda, r1, r2);
      return;
    }
    calcGeneralizedForce(q, qd, tau, s_->force);
    ne_->evaluate(c, q, qd, qdd0, s_->force, lambda, r1, r2);
  };
  // The residual at the base point vanishes up to round-off; forward differences use it.
  Eigen::VectorXd r10(n), r20(m);
  if (!central) residual(r10, r20);
  auto column = [&](Eigen::VectorXd& var, int j, auto out) {
    const double v = var[j], h = rel * std::max(1.0, std::abs(v));
    var[j] = v + h;
    residual(r1p, r2p);
    if (central) {
      var[j] = v - h;
      residual(r1m, r2m);
      solve((r1p - r1m) / (2 * h), (r2p - r2m) / (2 * h), out);
    } else {
      solve((r1p - r10) / h, (r2p - r20) / h, out);
    }
    var[j] = v;
  };
  // qdot columns first: q stays at the base point, so Simbody keeps its Position cache.
  for (int j = 0; j < n; ++j) {
    if (translational_[j])
      dqdot.col(j).setZero();
    else
      column(qd, j, dqdot.col(j));
  }
  for (int j = 0; j < n; ++j) {
    if (translational_[j])
      dq.col(j).setZero();
    else
      column(q, j, dq.col(j));
  }
}

void MultibodyDynamics::applyImpactMap(const ContactPoint& c,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qdotBefore,
                                       Eigen::Ref<Eigen::VectorXd> qdotAfter,
                                       Eigen::Ref<Eigen::VectorXd> impulse) {
  const int m = c.size();
  checkSize("impulse", m, impulse.size());
  ws_->setQ(q);
  contactGeometry(c);  // positions only: the impact map needs no bias
  minvGTranspose(m);
  const auto G = s_->G.topRows(m);
  const auto MinvGT = s_->MinvGT.leftCols(m);
  // G (v- + M^-1 G^T P) = 0  =>  (G M^-1 G^T) P = -G v-.
  Eigen::LDLT<SmallMatrix> ldlt(SmallMatrix(G * MinvGT));
  if (ldlt.info() != Eigen::Success)
    throw NumericalError("impact map of " + c.name + " is singular");
  impulse = ldlt.solve(-(G * qdotBefore));
  qdotAfter = qdotBefore + MinvGT * impulse;
}

Eigen::MatrixXd MultibodyDynamics::calcMassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q) {
  ws_->setQ(q);
  SimTK::Matrix M;
  ws_->matter().calcM(ws_->state(), M);
  Eigen::MatrixXd out(nq_, nq_);
  for (int i = 0; i < nq_; ++i)
    for (int j = 0; j < nq_; ++j) out(i, j) = M(i, j);
  return out;
}

Eigen::Vector3d MultibodyDynamics::pointPosition(int point) { return ws_->pointPosition(point); }
Eigen::Vector3d MultibodyDynamics::pointVelocity(int point) { return ws_->pointVelocity(point); }

Eigen::Vector3d MultibodyDynamics::contactPosition(const ContactPoint& c) {
  if (!c.rolls()) return ws_->stationPosition(c.segment, c.local);
  return ws_->stationPosition(c.segment, c.centre) - Eigen::Vector3d(0, 0, c.rollRadius_m);
}

Eigen::VectorXd MultibodyDynamics::calcContactPositionResidual(const ContactPoint& c,
                                                               const Eigen::Vector3d& anchor) {
  Eigen::Vector3d p = contactPosition(c) - anchor;
  Eigen::VectorXd out(c.size());
  for (int r = 0; r < c.size(); ++r) out[r] = p[c.axes[r]];
  return out;
}

Eigen::VectorXd MultibodyDynamics::calcContactVelocityResidual(const ContactPoint& c) {
  Eigen::Vector3d v = ws_->stationVelocity(c.segment, c.centre);
  if (c.rolls())
    v += c.rollRadius_m * Eigen::Vector3d::UnitZ().cross(ws_->segmentAngularVelocity(c.segment));
  Eigen::VectorXd out(c.size());
  for (int r = 0; r < c.size(); ++r) out[r] = v[c.axes[r]];
  return out;
}

namespace {
Eigen::Vector3d fromVec3(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
}  // namespace

Eigen::Vector3d MultibodyDynamics::centerOfMass() {
  return fromVec3(ws_->matter().calcSystemMassCenterLocationInGround(ws_->state()));
}
Eigen::Vector3d MultibodyDynamics::centerOfMassVelocity() {
  return fromVec3(ws_->matter().calcSystemMassCenterVelocityInGround(ws_->state()));
}
Eigen::Vector3d MultibodyDynamics::linearMomentum() {
  return fromVec3(ws_->matter().calcSystemCentralMomentum(ws_->state())[1]);
}
Eigen::Vector3d MultibodyDynamics::angularMomentumAboutCenterOfMass() {
  return fromVec3(ws_->matter().calcSystemCentralMomentum(ws_->state())[0]);
}
double MultibodyDynamics::calcKineticEnergy() {
  return ws_->matter().calcKineticEnergy(ws_->state());
}
double MultibodyDynamics::calcGravitationalPotentialEnergy() {
  return model().totalMass() * model().description().gravity_m_s2 * centerOfMass().z();
}
double MultibodyDynamics::calcSpringPotentialEnergy() {
  const auto& rsp = passiveAnkle_;
  if (!rsp) return 0;
  double dq = ws_->state().getQ()[rsp->dof] - rsp->restAngle_rad;
  return 0.5 * rsp->stiffness_Nm_per_rad * dq * dq;
}
double MultibodyDynamics::calcHeadAngle() {
  Eigen::Matrix3d R = ws_->segmentRotation(headSegment_);
  // The head's long axis (its frame's z) in world; forward tilt is rotation about +y,
  // which takes z toward +x.
  return std::atan2(R(0, 2), R(2, 2));
}

}  // namespace longjump
