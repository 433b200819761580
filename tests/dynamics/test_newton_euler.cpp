// The project's recursive Newton-Euler residual against Simbody: its r1 against Simbody's
// inverse dynamics (with the contact force as an external load), both residuals at the
// contact dynamics' own solution, and the acceleration Jacobians that differentiate it against
// the ones that differentiate Simbody's residual, on every model.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "dynamics/multibody_dynamics.hpp"
#include "dynamics/newton_euler.hpp"
#include "model/workspace.hpp"
#include "support/models.hpp"

using namespace longjump;
using longjump::test::kAllModels;
using longjump::test::model;
using longjump::test::randomQ;
using longjump::test::randomVector;

namespace {
class NewtonEuler : public ::testing::TestWithParam<test::ModelCase> {
 protected:
  const Model& m() const { return model(GetParam().subject, GetParam().variant); }
  /// A point contact of the prosthesis (with BKA) or the forefoot, and a rolling forefoot.
  std::vector<ContactPoint> contacts() const {
    const std::string foot = GetParam().subject == "amputee" ? "hallux_l" : "toe_r";
    std::vector<ContactPoint> c{ContactPoint::of(m(), foot), ContactPoint::of(m(), foot, 0.05)};
    if (GetParam().subject == "amputee") c.push_back(ContactPoint::of(m(), "rsp_tip"));
    return c;
  }
  /// nullptr (flight), then each of contacts(), kept alive by the fixture.
  std::vector<const ContactPoint*> flightAndContacts() {
    contacts_ = contacts();
    std::vector<const ContactPoint*> cases{nullptr};
    for (const ContactPoint& c : contacts_) cases.push_back(&c);
    return cases;
  }
  std::vector<ContactPoint> contacts_;
  Eigen::Vector3d world(MultibodyDynamics& dyn, int segment, const Eigen::Vector3d& local) {
    const SimTK::Vec3 p = dyn.workspace().mobilizedBody(segment).findStationLocationInGround(
        dyn.workspace().state(), SimTK::Vec3(local.x(), local.y(), local.z()));
    return Eigen::Vector3d(p[0], p[1], p[2]);
  }
};
}  // namespace

TEST_P(NewtonEuler, EqualsSimbodysInverseDynamicsInFlight) {
  MultibodyDynamics dyn(m());
  NewtonEulerResidual ne(m());
  std::mt19937 rng(21);
  const int n = m().nq();
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(n, 3.0, rng),
                          qdd = randomVector(n, 30.0, rng);
    Eigen::VectorXd passive(n), expected(n), r1(n), r2(0);
    dyn.calcGeneralizedForce(q, qd, Eigen::VectorXd::Zero(m().numActuated()), passive);
    dyn.calcInverseDynamics(q, qd, qdd, {}, expected);  // M qdd + N - f_RSP
    ne.evaluate(nullptr, q, qd, qdd, passive, Eigen::VectorXd(), r1, r2);
    EXPECT_LT((r1 - expected).lpNorm<Eigen::Infinity>(),
              1e-9 * (1 + expected.lpNorm<Eigen::Infinity>()))
        << "trial " << trial << ": " << (r1 - expected).transpose();
  }
}

// G^T lambda as the load the contact puts on its segment: a force at the point, or for a
// rolling forefoot at the sphere's centre with the couple R (lambda_y, -lambda_x, 0).
TEST_P(NewtonEuler, EqualsSimbodysInverseDynamicsWithTheContactForceAsALoad) {
  MultibodyDynamics dyn(m());
  NewtonEulerResidual ne(m());
  std::mt19937 rng(22);
  const int n = m().nq();
  for (const ContactPoint& c : contacts()) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(n, 3.0, rng),
                          qdd = randomVector(n, 30.0, rng),
                          lambda = randomVector(c.size(), 900, rng);
    dyn.setState(q, qd);
    ExternalLoad load;
    load.segment = c.segment;
    load.point = world(dyn, c.segment, c.rolls() ? c.centre : c.local);
    for (int r = 0; r < c.size(); ++r) load.force[c.axes[r]] = lambda[r];
    if (c.rolls())
      load.torque = c.rollRadius_m * Eigen::Vector3d(load.force.y(), -load.force.x(), 0);
    Eigen::VectorXd passive(n), expected(n), r1(n), r2(c.size());
    dyn.calcGeneralizedForce(q, qd, Eigen::VectorXd::Zero(m().numActuated()), passive);
    dyn.calcInverseDynamics(q, qd, qdd, {load}, expected);
    ne.evaluate(&c, q, qd, qdd, passive, lambda, r1, r2);
    EXPECT_LT((r1 - expected).lpNorm<Eigen::Infinity>(),
              1e-9 * (1 + expected.lpNorm<Eigen::Infinity>()))
        << c.name << (c.rolls() ? " (rolling)" : "") << ": " << (r1 - expected).transpose();
  }
}

// At the contact dynamics' solution (qddot, lambda) both rows vanish: the equations of motion
// with the ground reaction, and the contact point's (or rolling sphere's) acceleration along
// the constrained axes. A wrong sign of lambda or a wrong bias leaves them of order 1e2-1e3.
TEST_P(NewtonEuler, VanishesAtTheSolutionOfTheContactDynamics) {
  MultibodyDynamics dyn(m());
  NewtonEulerResidual ne(m());
  std::mt19937 rng(23);
  const int n = m().nq(), na = m().numActuated();
  for (const ContactPoint& c : contacts()) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(n, 3.0, rng),
                          tau = randomVector(na, 80.0, rng);
    Eigen::VectorXd qdd(n), lambda(c.size()), f(n), r1(n), r2(c.size());
    dyn.calcContactAcceleration(c, q, qd, tau, qdd, lambda);
    dyn.calcGeneralizedForce(q, qd, tau, f);
    ne.evaluate(&c, q, qd, qdd, f, lambda, r1, r2);
    const double scale = 1 + lambda.norm() + tau.lpNorm<Eigen::Infinity>();
    EXPECT_LT(r1.lpNorm<Eigen::Infinity>(), 1e-9 * scale) << c.name << ": " << r1.transpose();
    EXPECT_LT(r2.lpNorm<Eigen::Infinity>(), 1e-9 * (1 + qdd.lpNorm<Eigen::Infinity>()))
        << c.name << (c.rolls() ? " (rolling)" : "") << ": " << r2.transpose();
  }
}

// The acceleration Jacobians from both residuals (and base points), by central differences
// (about 1e-10 of error each), agree as closely as differences can show.
TEST_P(NewtonEuler, GivesTheAccelerationJacobianOfSimbodysResidual) {
  std::mt19937 rng(24);
  const int n = m().nq(), na = m().numActuated();
  for (const ContactPoint* c : flightAndContacts()) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(n, 3.0, rng),
                          tau = randomVector(na, 80.0, rng);
    Eigen::VectorXd qdd(n);
    Eigen::MatrixXd dq[2], dqd[2], dtau[2];
    for (int engine = 0; engine < 2; ++engine) {
      MultibodyDynamics dyn(m());
      dyn.setJacobianResidual(engine == 0 ? JacobianResidual::NewtonEuler
                                          : JacobianResidual::Simbody);
      dq[engine].resize(n, n);
      dqd[engine].resize(n, n);
      dtau[engine].resize(n, na);
      dyn.calcAccelerationJacobian(c, q, qd, tau, qdd, dq[engine], dqd[engine], dtau[engine], true);
    }
    const std::string what = c ? c->name + (c->rolls() ? " (rolling)" : "") : "flight";
    EXPECT_LT((dq[0] - dq[1]).lpNorm<Eigen::Infinity>(),
              1e-6 * (1 + dq[1].lpNorm<Eigen::Infinity>()))
        << what;
    EXPECT_LT((dqd[0] - dqd[1]).lpNorm<Eigen::Infinity>(),
              1e-6 * (1 + dqd[1].lpNorm<Eigen::Infinity>()))
        << what;
    // Analytic in both: M^-1 S, projected onto the contact.
    EXPECT_LT((dtau[0] - dtau[1]).lpNorm<Eigen::Infinity>(),
              1e-10 * dtau[1].lpNorm<Eigen::Infinity>())
        << what;
    EXPECT_GT(dq[1].lpNorm<Eigen::Infinity>(), 1.0) << what;  // not a trivial Jacobian
  }
}

INSTANTIATE_TEST_SUITE_P(Models, NewtonEuler, ::testing::ValuesIn(kAllModels),
                         [](const auto& info) { return test::caseName(info.param); });

// The tree dynamics' forward dynamics (its own M(q), Cholesky, Schur complement) against
// Simbody's articulated-body solve and its contact KKT system.
TEST_P(NewtonEuler, GivesSimbodysAccelerationsAndContactForces) {
  MultibodyDynamics dyn(m());
  std::mt19937 rng(25);
  const int n = m().nq(), na = m().numActuated();
  for (const ContactPoint* c : flightAndContacts()) {
    const Eigen::VectorXd q = randomQ(m(), rng), qd = randomVector(n, 3.0, rng),
                          tau = randomVector(na, 80.0, rng);
    const int k = c ? c->size() : 0;
    Eigen::VectorXd qdd(n), lambda(k), qddSimbody(n), lambdaSimbody(k);
    dyn.calcAcceleration(c, q, qd, tau, qdd, lambda);
    if (c)
      dyn.calcContactAcceleration(*c, q, qd, tau, qddSimbody, lambdaSimbody);
    else
      dyn.calcFlightAcceleration(q, qd, tau, qddSimbody);
    const std::string what = c ? c->name + (c->rolls() ? " (rolling)" : "") : "flight";
    EXPECT_LT((qdd - qddSimbody).lpNorm<Eigen::Infinity>(),
              1e-9 * (1 + qddSimbody.lpNorm<Eigen::Infinity>()))
        << what;
    if (c) {
      EXPECT_LT((lambda - lambdaSimbody).lpNorm<Eigen::Infinity>(),
                1e-9 * (1 + lambdaSimbody.lpNorm<Eigen::Infinity>()))
          << what;
    }
  }
}

// Its mass matrix is Simbody's.
TEST_P(NewtonEuler, GivesSimbodysMassMatrix) {
  MultibodyDynamics dyn(m());
  NewtonEulerResidual ne(m());
  std::mt19937 rng(26);
  const Eigen::VectorXd q = randomQ(m(), rng);
  Eigen::MatrixXd M(m().nq(), m().nq());
  ne.massMatrix(q, M);
  const Eigen::MatrixXd expected = dyn.calcMassMatrix(q);
  EXPECT_LT((M - expected).lpNorm<Eigen::Infinity>(), 1e-10 * expected.lpNorm<Eigen::Infinity>());
}
