// Inverse dynamics against the forward dynamics it inverts (flight, and single contact with
// the contact force as an external load), and the external-load mapping against statics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "dynamics/multibody_dynamics.hpp"
#include "support/models.hpp"

using namespace longjump;
using longjump::test::kAllModels;
using longjump::test::model;
using longjump::test::randomQ;
using longjump::test::randomVector;

namespace {
class InverseDynamics : public ::testing::TestWithParam<test::ModelCase> {
 protected:
  const Model& m() const { return model(GetParam().subject, GetParam().variant); }
  std::string contactPoint() const { return GetParam().subject == "amputee" ? "rsp_tip" : "toe_r"; }
  /// The torques at the actuated coordinates; everything else must be zero.
  void expectActuatorTorques(const Eigen::VectorXd& f, const Eigen::VectorXd& tau,
                             double scale) const {
    std::vector<bool> actuated(m().nq(), false);
    const auto& act = m().actuatedDofs();
    for (size_t k = 0; k < act.size(); ++k) {
      actuated[act[k]] = true;
      EXPECT_NEAR(f[act[k]], tau[k], 1e-8 * scale) << m().dofs()[act[k]].name;
    }
    for (int i = 0; i < m().nq(); ++i)
      if (!actuated[i]) {
        EXPECT_NEAR(f[i], 0.0, 1e-8 * scale) << m().dofs()[i].name << " (not actuated)";
      }
  }
};
}  // namespace

TEST_P(InverseDynamics, RecoversTheTorquesOfAFlightMotion) {
  MultibodyDynamics dyn(m());
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 2.0, rng),
                          tau = randomVector(m().numActuated(), 80.0, rng);
    Eigen::VectorXd qdd(m().nq()), f(m().nq());
    dyn.calcFlightAcceleration(q, qd, tau, qdd);
    dyn.calcInverseDynamics(q, qd, qdd, {}, f);
    // The RSP ankle's passive torque is part of the model: its entry stays zero.
    expectActuatorTorques(f, tau, 1 + tau.lpNorm<Eigen::Infinity>());
  }
}

// The ground reaction of the contact KKT system, applied as a measured load at the contact
// point, must give back the torques and leave no residual at the floating base.
TEST_P(InverseDynamics, RecoversTheTorquesOfAContactMotionFromItsGroundReaction) {
  MultibodyDynamics dyn(m());
  const ContactPoint c = ContactPoint::of(m(), contactPoint());
  std::mt19937 rng(12);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 2.0, rng),
                          tau = randomVector(m().numActuated(), 80.0, rng);
    Eigen::VectorXd qdd(m().nq()), lambda(c.size()), f(m().nq());
    dyn.calcContactAcceleration(c, q, qd, tau, qdd, lambda);
    dyn.setState(q, qd);
    ExternalLoad grf;
    grf.segment = c.segment;
    grf.point = dyn.pointPosition(c.point);
    for (int r = 0; r < c.size(); ++r) grf.force[c.axes[r]] = lambda[r];
    dyn.calcInverseDynamics(q, qd, qdd, {grf}, f);
    expectActuatorTorques(f, tau, 1 + tau.lpNorm<Eigen::Infinity>() + lambda.norm());
    // Without the load the base carries the whole ground reaction: the residual's
    // translational part equals -lambda in the base's translation directions.
    Eigen::VectorXd fNoLoad(m().nq());
    dyn.calcInverseDynamics(q, qd, qdd, {}, fNoLoad);
    EXPECT_GT((fNoLoad - f).norm(), 0.5 * lambda.norm());
  }
}

// A free couple T on a segment acts like two opposite forces F, -F at points P and P + d
// with T = -d x F, wherever P is.
TEST_P(InverseDynamics, AFreeCoupleEqualsAForcePairOnTheSameSegment) {
  MultibodyDynamics dyn(m());
  std::mt19937 rng(13);
  const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(m().nq(), 1.0, rng),
                        qdd = randomVector(m().nq(), 5.0, rng);
  const int segment = m().segmentIndex("shank_l");
  const Eigen::Vector3d F = 100 * Eigen::Vector3d::Random(), d = 0.3 * Eigen::Vector3d::Random(),
                        P = Eigen::Vector3d(0.2, 0.1, 0.5);
  ExternalLoad couple{segment, Eigen::Vector3d(-1, 2, 3), Eigen::Vector3d::Zero(), -d.cross(F)};
  ExternalLoad plus{segment, P, F, Eigen::Vector3d::Zero()};
  ExternalLoad minus{segment, P + d, -F, Eigen::Vector3d::Zero()};
  Eigen::VectorXd fCouple(m().nq()), fPair(m().nq()), fNone(m().nq());
  dyn.calcInverseDynamics(q, qd, qdd, {couple}, fCouple);
  dyn.calcInverseDynamics(q, qd, qdd, {plus, minus}, fPair);
  dyn.calcInverseDynamics(q, qd, qdd, {}, fNone);
  EXPECT_LT((fCouple - fPair).norm(), 1e-9 * (1 + fNone.norm()));
  EXPECT_GT((fCouple - fNone).norm(), 1.0);  // the couple does load the chain
}

INSTANTIATE_TEST_SUITE_P(Models, InverseDynamics, ::testing::ValuesIn(kAllModels),
                         [](const auto& info) { return test::caseName(info.param); });
