#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "common/error.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "dynamics/simbody_reference.hpp"
#include "dynamics/simulator.hpp"
#include "model/workspace.hpp"
#include "support/models.hpp"

using namespace longjump;
using longjump::test::kAllModels;
using longjump::test::model;
using longjump::test::randomQ;
using longjump::test::randomVector;

namespace {
const double g = 9.81;

class EveryModel : public ::testing::TestWithParam<test::ModelCase> {
 protected:
  const Model& m() const { return model(GetParam().subject, GetParam().variant); }
  std::string contactPoint() const { return GetParam().subject == "amputee" ? "rsp_tip" : "toe_r"; }
};

/// d/dt of a quantity f(q, qdot) along the motion, by central differences in the
/// direction (qdot, qddot): exact chain rule up to O(h^2).
template <class F>
Eigen::Vector3d timeDerivative(MultibodyDynamics& dyn, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, F f) {
  const double h = 1e-6;
  dyn.setState(q + h * qd, qd + h * qdd);
  Eigen::Vector3d fp = f();
  dyn.setState(q - h * qd, qd - h * qdd);
  Eigen::Vector3d fm = f();
  return (fp - fm) / (2 * h);
}

}  // namespace

TEST_P(EveryModel, MassMatrixIsSymmetricPositiveDefinite) {
  MultibodyDynamics dyn(m());
  std::mt19937 rng(1);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::MatrixXd M = dyn.calcMassMatrix(randomQ(m(), rng));
    EXPECT_LT((M - M.transpose()).norm(), 1e-13 * M.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    // The translational block of the base is the total mass times the identity.
    for (int i = 0; i < m().nq(); ++i)
      if (m().dofs()[i].kind == DofKind::Translational) {
        EXPECT_NEAR(M(i, i), m().totalMass(), 1e-10 * m().totalMass());
      }
  }
}

TEST_P(EveryModel, FlightAccelerationMatchesSimbodysRealizeAcceleration) {
  MultibodyDynamics dyn(m());
  SimbodyReferenceSystem ref(m());
  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
    Eigen::VectorXd tau = randomVector(m().numActuated(), 50.0, rng);
    Eigen::VectorXd ours(m().nq()), theirs(m().nq());
    dyn.calcFlightAcceleration(q, qd, tau, ours);
    ref.calcAcceleration(q, qd, tau, theirs);
    EXPECT_LT((ours - theirs).norm(), 1e-9 * (1 + theirs.norm())) << "trial " << trial;
  }
}

TEST_P(EveryModel, ContactMatchesSimbodyConstraintsAndAnIndependentKkt) {
  MultibodyDynamics dyn(m());
  ContactPoint c = ContactPoint::of(m(), contactPoint());
  EXPECT_EQ(c.size(), GetParam().variant == Variant::ThreeD ? 3 : 2);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
    Eigen::VectorXd tau = randomVector(m().numActuated(), 50.0, rng);
    dyn.setState(q, qd);
    Eigen::Vector3d anchor = dyn.pointPosition(c.point);
    SimbodyReferenceSystem ref(m(), &c, anchor);
    Eigen::VectorXd ours(m().nq()), theirs(m().nq()), lambda(c.size()), force;
    dyn.calcContactAcceleration(c, q, qd, tau, ours, lambda);
    ref.calcAcceleration(q, qd, tau, theirs, &force);
    EXPECT_LT((ours - theirs).norm(), 1e-8 * (1 + theirs.norm())) << "trial " << trial;
    EXPECT_LT((lambda - force).norm(), 1e-8 * (1 + force.norm()))
        << lambda.transpose() << " vs " << force.transpose();

    // The paper's full KKT system (eq. modelingEoMContactLinear), assembled densely with
    // Eigen from M, N and G and solved at once: [M G^T; G 0][qddot; -lambda] = [-N + tau; gamma].
    const int n = m().nq(), k = c.size();
    Eigen::MatrixXd M = dyn.calcMassMatrix(q);
    Eigen::VectorXd zeroTau = Eigen::VectorXd::Zero(m().numActuated()), free(n), f(n);
    dyn.calcFlightAcceleration(q, qd, tau, free);
    dyn.calcGeneralizedForce(q, qd, tau, f);
    Eigen::VectorXd minusN = M * free - f;  // M qddot_free = f - N
    dyn.setState(q, qd);
    Eigen::MatrixXd Jfull = dyn.workspace().pointJacobian(c.point);
    Eigen::MatrixXd G(k, n);
    for (int r = 0; r < k; ++r) G.row(r) = Jfull.row(c.axes[r]);
    // gamma = -Gdot qdot, from the point's acceleration at qddot = 0 by a time derivative.
    Eigen::Vector3d bias = timeDerivative(dyn, q, qd, Eigen::VectorXd::Zero(n),
                                          [&] { return dyn.pointVelocity(c.point); });
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
    K.topLeftCorner(n, n) = M;
    K.topRightCorner(n, k) = G.transpose();
    K.bottomLeftCorner(k, n) = G;
    Eigen::VectorXd rhs(n + k);
    rhs.head(n) = minusN + f;
    for (int r = 0; r < k; ++r) rhs[n + r] = -bias[c.axes[r]];
    Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    EXPECT_LT((sol.head(n) - ours).norm(), 1e-5 * (1 + ours.norm()));
    EXPECT_LT((-sol.tail(k) - lambda).norm(), 1e-5 * (1 + lambda.norm()));
  }
}

TEST_P(EveryModel, CenterOfMassAcceleratesAtMinusGInFlightWhateverTheTorques) {
  MultibodyDynamics dyn(m());
  std::mt19937 rng(4);
  Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
  Eigen::VectorXd tau = randomVector(m().numActuated(), 100.0, rng), qdd(m().nq());
  dyn.calcFlightAcceleration(q, qd, tau, qdd);
  Eigen::Vector3d a = timeDerivative(dyn, q, qd, qdd, [&] { return dyn.centerOfMassVelocity(); });
  EXPECT_NEAR(a.x(), 0, 1e-6);
  EXPECT_NEAR(a.z(), -g, 1e-6);
  // Internal torques do not change the angular momentum about the CoM. In 2d+ the planar
  // base holds the body in the sagittal plane against the out-of-plane shoulder motion, so
  // only the in-plane components (x, z force; moment about y) are free.
  Eigen::Vector3d dL =
      timeDerivative(dyn, q, qd, qdd, [&] { return dyn.angularMomentumAboutCenterOfMass(); });
  if (GetParam().variant == Variant::ThreeD) {
    EXPECT_NEAR(a.y(), 0, 1e-6);
    EXPECT_LT(dL.norm(), 1e-5);
  } else {
    EXPECT_NEAR(dL.y(), 0, 1e-5);
  }
}

TEST_P(EveryModel, ContactPointDoesNotAccelerateAndForcesBalance) {
  MultibodyDynamics dyn(m());
  ContactPoint c = ContactPoint::of(m(), contactPoint());
  std::mt19937 rng(5);
  Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
  Eigen::VectorXd tau = randomVector(m().numActuated(), 100.0, rng), qdd(m().nq()),
                  lambda(c.size());
  dyn.calcContactAcceleration(c, q, qd, tau, qdd, lambda);
  Eigen::Vector3d ap = timeDerivative(dyn, q, qd, qdd, [&] { return dyn.pointVelocity(c.point); });
  for (int axis : c.axes) EXPECT_NEAR(ap[axis], 0, 1e-5) << "axis " << axis;
  // Newton for the whole body: GRF + m g = m a_com.
  Eigen::Vector3d acom =
      timeDerivative(dyn, q, qd, qdd, [&] { return dyn.centerOfMassVelocity(); });
  Eigen::Vector3d grf = Eigen::Vector3d::Zero();
  for (int r = 0; r < c.size(); ++r) grf[c.axes[r]] = lambda[r];
  const double mass = m().totalMass();
  Eigen::Vector3d residual = grf + mass * Eigen::Vector3d(0, 0, -g) - mass * acom;
  for (int axis : c.axes) EXPECT_NEAR(residual[axis], 0, 1e-4 * mass) << "axis " << axis;
}

TEST_P(EveryModel, TorqueJacobianMatchesFiniteDifferences) {
  MultibodyDynamics dyn(m());
  ContactPoint c = ContactPoint::of(m(), contactPoint());
  std::mt19937 rng(6);
  Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
  Eigen::VectorXd tau = randomVector(m().numActuated(), 50.0, rng);
  const ContactPoint* cases[] = {nullptr, &c};
  for (const ContactPoint* contact : cases) {
    Eigen::MatrixXd J(m().nq(), m().numActuated()), dl;
    dyn.calcTorqueJacobian(contact, q, J, &dl);
    Eigen::VectorXd qp(m().nq()), qm(m().nq()), lp(c.size()), lm(c.size());
    const double h = 1e-3;  // the map is linear in tau: any step is exact up to round-off
    for (int k = 0; k < m().numActuated(); ++k) {
      Eigen::VectorXd tp = tau, tm = tau;
      tp[k] += h;
      tm[k] -= h;
      if (contact) {
        dyn.calcContactAcceleration(*contact, q, qd, tp, qp, lp);
        dyn.calcContactAcceleration(*contact, q, qd, tm, qm, lm);
        EXPECT_LT(((lp - lm) / (2 * h) - dl.col(k)).norm(), 1e-7 * (1 + dl.col(k).norm()));
      } else {
        dyn.calcFlightAcceleration(q, qd, tp, qp);
        dyn.calcFlightAcceleration(q, qd, tm, qm);
      }
      EXPECT_LT(((qp - qm) / (2 * h) - J.col(k)).norm(), 1e-7 * (1 + J.col(k).norm()))
          << (contact ? "contact" : "flight") << " column " << k;
    }
  }
}

TEST_P(EveryModel, ImpactMapStopsThePointAndObeysMomentum) {
  MultibodyDynamics dyn(m());
  ContactPoint c = ContactPoint::of(m(), contactPoint());
  std::mt19937 rng(7);
  Eigen::VectorXd q = randomQ(m(), rng), before = randomVector(m().nq(), 0.2, rng);
  // A landing: the base moves forward and down fast.
  before[m().dofIndex("pelvis_tx")] = 9.0;
  before[m().dofIndex("pelvis_tz")] = -1.0;
  dyn.setState(q, before);
  const double keBefore = dyn.calcKineticEnergy();
  const Eigen::Vector3d pBefore = dyn.linearMomentum();
  const Eigen::Vector3d point = dyn.pointPosition(c.point);
  const Eigen::Vector3d pointVelocityBefore = dyn.pointVelocity(c.point);
  // Angular momentum about the contact point is unchanged by an impulse acting there.
  auto angularAboutPoint = [&] {
    return Eigen::Vector3d(dyn.angularMomentumAboutCenterOfMass() +
                           (dyn.centerOfMass() - point).cross(dyn.linearMomentum()));
  };
  const Eigen::Vector3d hBefore = angularAboutPoint();
  Eigen::VectorXd after(m().nq()), impulse(c.size());
  dyn.applyImpactMap(c, q, before, after, impulse);
  dyn.setState(q, after);
  Eigen::Vector3d v = dyn.pointVelocity(c.point);
  for (int axis : c.axes) EXPECT_NEAR(v[axis], 0, 1e-10);
  EXPECT_LE(dyn.calcKineticEnergy(), keBefore * (1 + 1e-12));
  EXPECT_LT(dyn.calcKineticEnergy(), keBefore);  // inelastic: energy is lost
  Eigen::Vector3d dp = dyn.linearMomentum() - pBefore;
  for (int r = 0; r < c.size(); ++r) EXPECT_NEAR(dp[c.axes[r]], impulse[r], 1e-9 * pBefore.norm());
  // Hand-derived: with v+ = v- + M^-1 G^T P and G v+ = 0, the energy change is exactly
  // half the impulse times the point's velocity before, KE+ - KE- = P . (G v-) / 2 < 0.
  double work = 0;
  for (int r = 0; r < c.size(); ++r) work += impulse[r] * pointVelocityBefore[c.axes[r]];
  EXPECT_NEAR(dyn.calcKineticEnergy() - keBefore, 0.5 * work, 1e-9 * keBefore);
  Eigen::Vector3d dh = angularAboutPoint() - hBefore;
  if (c.size() == 3) {
    EXPECT_LT(dh.norm(), 1e-9 * (1 + hBefore.norm()));
  } else {
    EXPECT_NEAR(dh.y(), 0, 1e-9 * (1 + hBefore.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::ValuesIn(kAllModels),
                         [](const auto& info) { return test::caseName(info.param); });

// --- conservation over a whole second of flight ------------------------------------------

class FlightConservation : public ::testing::TestWithParam<test::ModelCase> {};

TEST_P(FlightConservation, MomentaAndEnergyOverOneSecond) {
  Subject s = test::subject(GetParam().subject);
  if (s.prosthesis) s.prosthesis->damping_Nms_per_rad = 0;  // the damper off: energy conserved
  const Model m = Model::build(s, GetParam().variant);
  MultibodyDynamics dyn(m);
  std::mt19937 rng(8);
  Eigen::VectorXd q0 = m.referenceQ(), qd0 = randomVector(m.nq(), 0.5, rng);
  q0[m.dofIndex("pelvis_tz")] += 5.0;  // high enough never to matter
  qd0[m.dofIndex("pelvis_tx")] = 9.0;
  qd0[m.dofIndex("pelvis_tz")] = 3.0;
  SimulationOptions opt;
  opt.totalDuration_s = 1.0;
  opt.outputInterval_s = 0.05;
  opt.relativeTolerance = opt.absoluteTolerance = 1e-10;
  opt.method = IntegratorMethod::Adams;
  for (bool torques : {false, true}) {
    Eigen::VectorXd constant =
        torques ? randomVector(m.numActuated(), 5.0, rng) : Eigen::VectorXd::Zero(m.numActuated());
    SimulationResult r = simulatePhases(
        dyn, simulationPhases(parsePhaseSequence("flight", m)), q0, qd0,
        [&](double, Eigen::Ref<Eigen::VectorXd> tau) { tau = constant; }, opt);
    ASSERT_GT(r.samples.size(), 10u);
    ASSERT_NEAR(r.samples.back().t, 1.0, 1e-12);
    auto energy = [&](const SimulationSample& smp) {
      dyn.setState(smp.q, smp.qdot);
      return dyn.calcKineticEnergy() + dyn.calcGravitationalPotentialEnergy() +
             dyn.calcSpringPotentialEnergy();
    };
    const SimulationSample& first = r.samples.front();
    dyn.setState(first.q, first.qdot);
    const Eigen::Vector3d p0 = dyn.linearMomentum(), L0 = dyn.angularMomentumAboutCenterOfMass();
    const Eigen::Vector3d c0 = dyn.centerOfMass();
    const double E0 = energy(first);
    for (const auto& smp : r.samples) {
      dyn.setState(smp.q, smp.qdot);
      const double t = smp.t;
      Eigen::Vector3d p = dyn.linearMomentum();
      EXPECT_NEAR(p.x(), p0.x(), 1e-7 * p0.norm()) << "t = " << t;
      if (GetParam().variant == Variant::ThreeD) {  // 2d+: the planar base takes y forces
        EXPECT_NEAR(p.y(), p0.y(), 1e-7 * p0.norm()) << "t = " << t;
      }
      EXPECT_NEAR(p.z(), p0.z() - m.totalMass() * g * t, 1e-7 * p0.norm()) << "t = " << t;
      const Eigen::Vector3d dL = dyn.angularMomentumAboutCenterOfMass() - L0;
      if (GetParam().variant == Variant::ThreeD) {
        EXPECT_LT(dL.norm(), 1e-6 * (1 + L0.norm())) << "t = " << t;
      } else {
        EXPECT_NEAR(dL.y(), 0, 1e-6 * (1 + L0.norm())) << "t = " << t;
      }
      Eigen::Vector3d c = dyn.centerOfMass();
      EXPECT_NEAR(c.z(), c0.z() + p0.z() / m.totalMass() * t - 0.5 * g * t * t, 1e-7);
      if (!torques) {
        EXPECT_NEAR(energy(smp), E0, 1e-7 * std::abs(E0)) << "t = " << t;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, FlightConservation, ::testing::ValuesIn(kAllModels),
                         [](const auto& info) { return test::caseName(info.param); });

// --- the RSP spring -------------------------------------------------------------------

TEST(RspAnkle, PassiveTorqueEntersWithThePapersSign) {
  const Model& m = model("amputee", Variant::TwoDPlus);
  MultibodyDynamics dyn(m);
  const int rsp = m.dofIndex("rsp_ankle");
  const auto& s = *m.passiveAnkle();
  Eigen::VectorXd q = m.referenceQ(), qd = Eigen::VectorXd::Zero(m.nq());
  q[rsp] = 0.1;
  qd[rsp] = 2.0;
  Eigen::VectorXd f(m.nq());
  dyn.calcGeneralizedForce(q, qd, Eigen::VectorXd::Zero(m.numActuated()), f);
  EXPECT_DOUBLE_EQ(f[rsp], -s.damping_Nms_per_rad * 2.0 - s.stiffness_Nm_per_rad * 0.1);
  // A deflected blade with everything at rest springs back: qddot < 0 at the RSP ankle,
  // and the same force in Simbody's own spring and damper elements gives the same motion.
  qd.setZero();
  Eigen::VectorXd qdd(m.nq()), ref(m.nq());
  dyn.calcFlightAcceleration(q, qd, Eigen::VectorXd::Zero(m.numActuated()), qdd);
  SimbodyReferenceSystem(m).calcAcceleration(q, qd, Eigen::VectorXd::Zero(m.numActuated()), ref);
  EXPECT_LT(qdd[rsp], -100.0);
  EXPECT_LT((qdd - ref).norm(), 1e-9 * ref.norm());
}

// --- phase sequences ----------------------------------------------------------------------

TEST(Simulation, DropOntoTheToeTouchesDownOnTimeAndStops) {
  const Model& m = model("nonamputee", Variant::TwoDPlus);
  MultibodyDynamics dyn(m);
  const double h = 0.05;
  Eigen::VectorXd q0 = m.referenceQ(), qd0 = Eigen::VectorXd::Zero(m.nq());
  q0[m.dofIndex("pelvis_tz")] += h;
  SimulationOptions opt;
  opt.totalDuration_s = 0.15;
  auto r = simulatePhases(
      dyn, simulationPhases(parsePhaseSequence("flight,touchdown:toe_l,contact:toe_l", m)), q0, qd0,
      [](double, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); }, opt);
  ASSERT_EQ(r.phases.size(), 3u);
  EXPECT_EQ(r.phases[0].endReason, "touchdown of toe_l");
  EXPECT_NEAR(r.phases[0].tEnd, std::sqrt(2 * h / g), 1e-6);  // free fall
  const double v = g * std::sqrt(2 * h / g);
  // The impulse stops the toe: about the body's mass times its vertical speed, less because
  // the impact also rotates the body.
  EXPECT_GT(r.phases[1].impulse[1], 0.0);
  EXPECT_LT(r.phases[1].impulse[1], m.totalMass() * v);
  for (const auto& s : r.samples)
    if (s.phase == 2) {
      dyn.setState(s.q, s.qdot);
      Eigen::Vector3d pv = dyn.pointVelocity(m.pointIndex("toe_l"));
      EXPECT_NEAR(pv.x(), 0, 1e-6);
      EXPECT_NEAR(pv.z(), 0, 1e-6);
      EXPECT_NEAR(dyn.pointPosition(m.pointIndex("toe_l")).z(), 0, 1e-6);
    }
  EXPECT_GT(r.samples.back().grf.z(), 0);
}

// --- whole-body quantities ------------------------------------------------------------------

TEST(HeadAngle, IsTheSumOfTheSagittalAnglesAboveTheGround) {
  for (Variant v : {Variant::TwoDPlus, Variant::ThreeD}) {
    const Model& m = model("nonamputee", v);
    MultibodyDynamics dyn(m);
    Eigen::VectorXd q = m.referenceQ(), qd = Eigen::VectorXd::Zero(m.nq());
    dyn.setState(q, qd);
    EXPECT_NEAR(dyn.calcHeadAngle(), 0.0, 1e-14);
    // Pelvis pitch, lumbar, thoracic and neck flexion all rotate about +y: they add up.
    q[m.dofIndex("pelvis_pitch")] = 0.2;
    q[m.dofIndex("lumbar_flexion")] = 0.1;
    q[m.dofIndex("thoracic")] = -0.05;
    q[m.dofIndex("neck")] = 0.15;
    q[m.dofIndex("hip_r_flexion")] = 0.7;  // legs do not matter
    dyn.setState(q, qd);
    EXPECT_NEAR(dyn.calcHeadAngle(), 0.4, 1e-12) << toString(v);
  }
}

TEST(ContactInvariants, VanishAfterTouchdownAndMeasureTheDrift) {
  const Model& m = model("amputee", Variant::TwoDPlus);
  MultibodyDynamics dyn(m);
  ContactPoint c = ContactPoint::of(m, "rsp_tip");
  std::mt19937 rng(9);
  Eigen::VectorXd q = randomQ(m, rng), before = randomVector(m.nq(), 0.5, rng);
  Eigen::VectorXd after(m.nq()), impulse(c.size());
  dyn.applyImpactMap(c, q, before, after, impulse);
  dyn.setState(q, after);
  const Eigen::Vector3d anchor = dyn.pointPosition(c.point);
  EXPECT_LT(dyn.calcContactPositionResidual(c, anchor).norm(), 1e-15);
  EXPECT_LT(dyn.calcContactVelocityResidual(c).norm(), 1e-10);
  // Away from the anchor, g_pos is the displacement along the constrained axes.
  Eigen::VectorXd g = dyn.calcContactPositionResidual(c, anchor - Eigen::Vector3d(0.1, 0.7, -0.2));
  ASSERT_EQ(g.size(), 2);
  EXPECT_NEAR(g[0], 0.1, 1e-15);
  EXPECT_NEAR(g[1], -0.2, 1e-15);
}

// --- the rolling forefoot (ContactPoint with rollRadius_m > 0) ------------------------------

namespace {
class RollingForefoot : public EveryModel {
 protected:
  // Each model's intact forefoot: the amputee's left, the nonamputee's right.
  ContactPoint rolling(double R = 0.1) const {
    return ContactPoint::of(m(), GetParam().subject == "amputee" ? "toe_l" : "toe_r", R);
  }
};
}  // namespace

TEST_P(RollingForefoot, TheSphereRollsWithoutSlipAndTheForceActsAtItsLowestPoint) {
  MultibodyDynamics dyn(m());
  const ContactPoint c = rolling();
  std::mt19937 rng(11);
  Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
  Eigen::VectorXd tau = randomVector(m().numActuated(), 100.0, rng), qdd(m().nq()),
                  lambda(c.size());
  dyn.calcContactAcceleration(c, q, qd, tau, qdd, lambda);
  ModelWorkspace& ws = dyn.workspace();
  // Hand-derived rolling kinematics of a sphere on a plane: the centre's height does not
  // accelerate, and the lowest point's material velocity v_C + R e_z x omega stays zero.
  auto rollVelocity = [&] {
    return Eigen::Vector3d(
        ws.stationVelocity(c.segment, c.centre) +
        c.rollRadius_m * Eigen::Vector3d::UnitZ().cross(ws.segmentAngularVelocity(c.segment)));
  };
  const Eigen::Vector3d a = timeDerivative(dyn, q, qd, qdd, rollVelocity);
  for (int axis : c.axes) EXPECT_NEAR(a[axis], 0, 1e-5) << "axis " << axis;
  // The centre sits R above the point while the sole is level.
  dyn.setState(m().referenceQ(), Eigen::VectorXd::Zero(m().nq()));
  const Eigen::Vector3d level = dyn.contactPosition(c);
  EXPECT_LT((level - dyn.pointPosition(c.point)).norm(), 1e-12);
  // Newton and Euler for the whole body: the ground's force acts at P = C - R e_z, so the
  // rate of the angular momentum about the CoM is (P - com) x F (about y in 2d+).
  dyn.setState(q, qd);
  const Eigen::Vector3d P = dyn.contactPosition(c), com = dyn.centerOfMass();
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  for (int r = 0; r < c.size(); ++r) F[c.axes[r]] = lambda[r];
  const double mass = m().totalMass();
  const Eigen::Vector3d acom =
      timeDerivative(dyn, q, qd, qdd, [&] { return dyn.centerOfMassVelocity(); });
  const Eigen::Vector3d newton = F + mass * Eigen::Vector3d(0, 0, -g) - mass * acom;
  for (int axis : c.axes) EXPECT_NEAR(newton[axis], 0, 1e-4 * mass) << "axis " << axis;
  const Eigen::Vector3d dH =
      timeDerivative(dyn, q, qd, qdd, [&] { return dyn.angularMomentumAboutCenterOfMass(); });
  const Eigen::Vector3d euler = dH - (P - com).cross(F);
  // The same force at the point itself (no rolling) would leave R x F_x about y unexplained.
  ASSERT_GT(std::abs(c.rollRadius_m * F.x()), 1.0);
  if (GetParam().variant == Variant::ThreeD)
    EXPECT_LT(euler.norm(), 1e-4 * (1 + dH.norm()));
  else
    EXPECT_NEAR(euler.y(), 0, 1e-4 * (1 + std::abs(dH.y())));
}

TEST_P(RollingForefoot, ItsImpactMapStopsTheLowestPointAndLosesEnergy) {
  MultibodyDynamics dyn(m());
  const ContactPoint c = rolling();
  std::mt19937 rng(12);
  Eigen::VectorXd q = randomQ(m(), rng), before = randomVector(m().nq(), 0.2, rng);
  before[m().dofIndex("pelvis_tx")] = 9.0;
  before[m().dofIndex("pelvis_tz")] = -1.0;
  dyn.setState(q, before);
  const double keBefore = dyn.calcKineticEnergy();
  const Eigen::VectorXd slipBefore = dyn.calcContactVelocityResidual(c);
  Eigen::VectorXd after(m().nq()), impulse(c.size());
  dyn.applyImpactMap(c, q, before, after, impulse);
  dyn.setState(q, after);
  EXPECT_LT(dyn.calcContactVelocityResidual(c).norm(), 1e-10);
  // KE+ - KE- = P . (G v-) / 2, as for a point: G is the rolling contact's.
  EXPECT_NEAR(dyn.calcKineticEnergy() - keBefore, 0.5 * impulse.dot(slipBefore), 1e-9 * keBefore);
  EXPECT_LT(dyn.calcKineticEnergy(), keBefore);
}

TEST_P(RollingForefoot, ARadiusOfZeroIsThePointAndOthersAreRefused) {
  MultibodyDynamics dyn(m());
  const ContactPoint point = ContactPoint::of(m(), rolling().name), zero = rolling(0.0);
  EXPECT_FALSE(zero.rolls());
  std::mt19937 rng(13);
  Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng);
  Eigen::VectorXd tau = randomVector(m().numActuated(), 100.0, rng), a(m().nq()), b(m().nq()),
                  la(point.size()), lb(point.size());
  dyn.calcContactAcceleration(point, q, qd, tau, a, la);
  dyn.calcContactAcceleration(zero, q, qd, tau, b, lb);
  EXPECT_EQ(a, b);
  EXPECT_EQ(la, lb);
  EXPECT_THROW(rolling(-0.1), InputError);
  const std::string notAFoot = GetParam().subject == "amputee" ? "rsp_tip" : "hand_r";
  EXPECT_THROW(ContactPoint::of(m(), notAFoot, 0.1), InputError);
}

INSTANTIATE_TEST_SUITE_P(Models, RollingForefoot, ::testing::ValuesIn(kAllModels),
                         [](const auto& info) { return test::caseName(info.param); });
