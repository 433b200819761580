// The finite-difference battery of src/experiments: every node function, phase dynamics and
// transition map of the long-jump OCP is in one list (kFunctions) and its Jacobian is
// compared with central differences at random plausible states of both athletes' 2d+ and 3d
// models. A new term gets its line here the day it lands.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "common/paths.hpp"
#include "common/spline.hpp"
#include "experiments/ocp_functions.hpp"
#include "experiments/phase_dynamics.hpp"
#include "experiments/synthesis_functions.hpp"
#include "experiments/torque_bounds.hpp"
#include "muscle/torque_limits.hpp"
#include "support/models.hpp"

using namespace longjump;

namespace {

/// A function of (t, x, u, p) with an optional analytic Jacobian, seen uniformly.
struct Differentiable {
  int outputs = 0, np = 0;
  std::function<void(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                     const Eigen::VectorXd& p, Eigen::VectorXd& out)>
      calc;
  std::function<bool(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                     const Eigen::VectorXd& p, Eigen::MatrixXd& gx, Eigen::MatrixXd& gu,
                     Eigen::MatrixXd& gp)>
      jacobian;
  Eigen::VectorXd parameters;  ///< the point p to check at
};

Differentiable fromNodeFunction(std::shared_ptr<const ocp::NodeFunction> f, Eigen::VectorXd p) {
  auto ws = std::shared_ptr<ocp::Workspace>(f->createWorkspace());
  Differentiable d;
  d.outputs = f->numOutputs();
  d.np = static_cast<int>(p.size());
  d.parameters = p;
  d.calc = [f, ws](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                   const Eigen::VectorXd& pp, Eigen::VectorXd& out) {
    out.resize(f->numOutputs());
    f->calc(*ws, {0, 0, t}, x, u, pp, out);
  };
  d.jacobian = [f, ws](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                       const Eigen::VectorXd& pp, Eigen::MatrixXd& gx, Eigen::MatrixXd& gu,
                       Eigen::MatrixXd& gp) {
    return f->calcJacobian(*ws, {0, 0, t}, x, u, pp, gx, gu, gp);
  };
  return d;
}

Differentiable fromDynamics(std::shared_ptr<const LongJumpPhaseDynamics> f, Eigen::VectorXd p) {
  auto ws = std::shared_ptr<ocp::Workspace>(f->createWorkspace());
  Differentiable d;
  d.outputs = f->numStates();
  d.np = f->numParameters();
  d.parameters = p;
  d.calc = [f, ws](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                   const Eigen::VectorXd& pp, Eigen::VectorXd& out) {
    out.resize(f->numStates());
    f->calcRhs(*ws, t, x, u, pp, out);
  };
  d.jacobian = [f, ws](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                       const Eigen::VectorXd& pp, Eigen::MatrixXd& gx, Eigen::MatrixXd& gu,
                       Eigen::MatrixXd& gp) {
    return f->calcJacobian(*ws, t, x, u, pp, gx, gu, gp);
  };
  return d;
}

/// The touchdown map x+ = c(x-): no analytic Jacobian (the engine differentiates it); checked
/// here for what it promises: q and tau unchanged, the point at rest afterwards.
struct Case {
  std::string name;
  std::string subject;
  Variant variant;
  std::function<Differentiable(const Model&, std::mt19937&)> make;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::shared_ptr<const CubicSplineSet> randomReference(const Model& m, std::mt19937& rng) {
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(11, 0.0, 1.0);
  Eigen::MatrixXd y(11, m.nq());
  for (int k = 0; k < 11; ++k) y.row(k) = test::randomQ(m, rng).transpose();
  return std::make_shared<const CubicSplineSet>(t, y);
}

Eigen::VectorXd springParameters(const Model& m) {
  const PassiveSpringDamper& s = *m.passiveAnkle();
  return Eigen::Vector3d(s.stiffness_Nm_per_rad * 1.1, 5.0, s.restAngle_rad + 0.05);
}

std::string contactPointOf(const Model& m) { return m.passiveAnkle() ? "rsp_tip" : "toe_r"; }
/// The intact forefoot that a rolling contact can sit on (the amputee's left, else right).
std::string forefootOf(const Model& m) { return m.passiveAnkle() ? "toe_l" : "toe_r"; }
const double kRoll = 0.1;  // a rolling forefoot's radius (m)

const std::vector<Case>& cases() {
  static const std::vector<Case> list = [] {
    std::vector<Case> out;
    for (const auto& [subject, variant] :
         std::vector<std::pair<std::string, Variant>>{{"nonamputee", Variant::TwoDPlus},
                                                      {"amputee", Variant::TwoDPlus},
                                                      {"amputee", Variant::ThreeD}}) {
      const std::string tag = subject + (variant == Variant::ThreeD ? "_3d" : "_2dplus");
      out.push_back(
          {"TrackingResidual_" + tag, subject, variant, [](const Model& m, std::mt19937& rng) {
             Eigen::VectorXd w = Eigen::VectorXd::Random(m.nq()).cwiseAbs() * 50;
             return fromNodeFunction(
                 std::make_shared<TrackingResidual>(m, randomReference(m, rng), w),
                 Eigen::VectorXd());
           }});
      out.push_back({"ControlResidual_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       return fromNodeFunction(std::make_shared<ControlResidual>(StateLayout(m)),
                                               Eigen::VectorXd());
                     }});
      out.push_back({"TorqueStates_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       return fromNodeFunction(std::make_shared<TorqueStates>(StateLayout(m)),
                                               Eigen::VectorXd());
                     }});
      out.push_back({"PointKinematics_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       std::vector<PointComponent> c;
                       for (const PointInfo& p : m.points())
                         for (int axis = 0; axis < 3; ++axis)
                           for (bool v : {false, true}) c.push_back({p.name, v, axis});
                       return fromNodeFunction(std::make_shared<PointKinematics>(m, c),
                                               Eigen::VectorXd());
                     }});
      out.push_back(
          {"VerticalContactForce_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
             auto dyn = std::make_shared<const LongJumpPhaseDynamics>(m, contactPointOf(m));
             return fromNodeFunction(
                 std::make_shared<VerticalContactForce>(dyn, std::vector<int>{}),
                 Eigen::VectorXd());
           }});
      out.push_back(
          {"FrictionCone_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
             auto dyn = std::make_shared<const LongJumpPhaseDynamics>(m, contactPointOf(m));
             return fromNodeFunction(std::make_shared<FrictionCone>(dyn, std::vector<int>{}, 0.8),
                                     Eigen::VectorXd());
           }});
      out.push_back({"FlightDynamics_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       return fromDynamics(
                           std::make_shared<const LongJumpPhaseDynamics>(m, std::nullopt),
                           Eigen::VectorXd());
                     }});
      out.push_back({"ContactDynamics_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       return fromDynamics(
                           std::make_shared<const LongJumpPhaseDynamics>(m, contactPointOf(m)),
                           Eigen::VectorXd());
                     }});
      // The rolling forefoot (ContactPoint::rollRadius_m): its dynamics, its vertical force
      // and the kinematics its touchdown and the board constrain (positions, v_z).
      out.push_back(
          {"RollingContactDynamics_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
             return fromDynamics(
                 std::make_shared<const LongJumpPhaseDynamics>(
                     m, forefootOf(m), LongJumpPhaseDynamics::Differences::Forward, false, kRoll),
                 Eigen::VectorXd());
           }});
      out.push_back({"RollingVerticalContactForce_" + tag, subject, variant,
                     [](const Model& m, std::mt19937&) {
                       auto dyn = std::make_shared<const LongJumpPhaseDynamics>(
                           m, forefootOf(m), LongJumpPhaseDynamics::Differences::Forward, false,
                           kRoll);
                       return fromNodeFunction(
                           std::make_shared<VerticalContactForce>(dyn, std::vector<int>{}),
                           Eigen::VectorXd());
                     }});
      out.push_back(
          {"RollingPointKinematics_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
             std::vector<PointComponent> c;
             for (int axis = 0; axis < 3; ++axis) c.push_back({forefootOf(m), false, axis, kRoll});
             c.push_back({forefootOf(m), true, 2, kRoll});
             return fromNodeFunction(std::make_shared<PointKinematics>(m, c), Eigen::VectorXd());
           }});
      out.push_back({"TorqueBounds_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       const StateLayout L(m);
                       ocp::PathConstraint b = makeTorqueBoundPath(muscle::TorqueBoundConstraint(
                           muscle::TorqueLimits(
                               muscle::MuscleSet::forModel(m, defaultProjectRoot(), false), m),
                           L));
                       return fromNodeFunction(b.function, Eigen::VectorXd());
                     }});
      // The synthesis (paper eq. objectiveOCP): landing marks minus p_d (p = [k, d, theta0,
      // p_d] as in a synthesis with the spring fixed elsewhere: p_d at index 1 here), the
      // landing posture's squared distances and, in 2d+, the head's absolute angle.
      out.push_back({"LandingMark_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
                       std::vector<std::string> marks;
                       for (const PointInfo& p : m.points())
                         if (p.name.rfind("heel", 0) == 0 || p.name == "rsp_heel")
                           marks.push_back(p.name);
                       return fromNodeFunction(std::make_shared<LandingMark>(m, marks, 1, 0.2),
                                               Eigen::Vector2d(0.3, 7.5));
                     }});
      out.push_back(
          {"PointDistanceSquared_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
             std::vector<std::pair<std::string, std::string>> pairs = {
                 {"hand_r", "hand_l"}, {"hand_r", "heel_l"}, {"head", "hand_l"}};
             return fromNodeFunction(std::make_shared<PointDistanceSquared>(m, pairs),
                                     Eigen::VectorXd());
           }});
      for (int axis : {0, 2})
        out.push_back({"CentreOfMassVelocity" + std::string(axis == 0 ? "X_" : "Z_") + tag, subject,
                       variant, [axis](const Model& m, std::mt19937&) {
                         return fromNodeFunction(std::make_shared<CentreOfMassVelocity>(m, axis),
                                                 Eigen::VectorXd());
                       }});
      if (variant == Variant::TwoDPlus)
        out.push_back(
            {"SagittalSegmentAngle_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
               return fromNodeFunction(std::make_shared<SagittalSegmentAngle>(m, "head", 0.7),
                                       Eigen::VectorXd());
             }});
      if (subject == "amputee") {
        // The RSP's spring parameters as OCP parameters: exact fp columns.
        out.push_back(
            {"FlightDynamicsSpring_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
               return fromDynamics(
                   std::make_shared<const LongJumpPhaseDynamics>(
                       m, std::nullopt, LongJumpPhaseDynamics::Differences::Forward, true),
                   springParameters(m));
             }});
        out.push_back(
            {"ContactDynamicsSpring_" + tag, subject, variant, [](const Model& m, std::mt19937&) {
               return fromDynamics(
                   std::make_shared<const LongJumpPhaseDynamics>(
                       m, "rsp_tip", LongJumpPhaseDynamics::Differences::Forward, true),
                   springParameters(m));
             }});
        out.push_back({"VerticalContactForceSpring_" + tag, subject, variant,
                       [](const Model& m, std::mt19937&) {
                         auto dyn = std::make_shared<const LongJumpPhaseDynamics>(
                             m, "rsp_tip", LongJumpPhaseDynamics::Differences::Forward, true);
                         return fromNodeFunction(
                             std::make_shared<VerticalContactForce>(dyn, std::vector<int>{0, 1, 2}),
                             springParameters(m));
                       }});
      }
    }
    return out;
  }();
  return list;
}

class ExperimentFunctions : public ::testing::TestWithParam<Case> {};

TEST_P(ExperimentFunctions, JacobianMatchesCentralDifferences) {
  const Case& c = GetParam();
  const Model& m = test::model(c.subject, c.variant);
  const StateLayout L(m);
  std::mt19937 rng(17);
  Differentiable f = c.make(m, rng);
  const int nx = L.nx(), nu = L.nact(), np = f.np;
  for (int trial = 0; trial < 2; ++trial) {
    Eigen::VectorXd x(nx);
    x << test::randomQ(m, rng), test::randomVector(L.nq(), 2.0, rng),
        test::randomVector(L.nact(), 50.0, rng);
    const Eigen::VectorXd u = test::randomVector(nu, 500.0, rng);
    const Eigen::VectorXd p = f.parameters;
    const double t = 0.37;
    Eigen::MatrixXd gx = Eigen::MatrixXd::Zero(f.outputs, nx),
                    gu = Eigen::MatrixXd::Zero(f.outputs, nu),
                    gp = Eigen::MatrixXd::Zero(f.outputs, np);
    ASSERT_TRUE(f.jacobian(t, x, u, p, gx, gu, gp)) << c.name << " has no analytic Jacobian";
    Eigen::VectorXd plus, minus;
    // Steps relative to each variable's typical size; errors relative to the column's largest
    // entry. The dynamics' q and qdot columns are forward differences of the KKT residual
    // (phase_dynamics.hpp) and err by up to 5e-4 of it on the 3d model; a wrong term is O(1).
    auto check = [&](const char* part, int n, const Eigen::MatrixXd& analytic, auto perturb,
                     double typical) {
      for (int j = 0; j < n; ++j) {
        const double h = 1e-6 * typical;
        f.calc(t, perturb(j, h, 0), perturb(j, h, 1), perturb(j, h, 2), plus);
        f.calc(t, perturb(j, -h, 0), perturb(j, -h, 1), perturb(j, -h, 2), minus);
        const Eigen::VectorXd fd = (plus - minus) / (2 * h);
        const double scale =
            std::max({1.0, fd.cwiseAbs().maxCoeff(), analytic.col(j).cwiseAbs().maxCoeff()});
        const double err = (fd - analytic.col(j)).cwiseAbs().maxCoeff() / scale;
        EXPECT_LT(err, 1e-3) << c.name << ": d/d" << part << "[" << j << "]: analytic "
                             << analytic.col(j).transpose() << "\n fd " << fd.transpose();
      }
    };
    auto perturbX = [&](int j, double h, int which) -> Eigen::VectorXd {
      if (which == 0) {
        Eigen::VectorXd y = x;
        y[j] += h;
        return y;
      }
      return which == 1 ? u : p;
    };
    auto perturbU = [&](int j, double h, int which) -> Eigen::VectorXd {
      if (which == 1) {
        Eigen::VectorXd y = u;
        y[j] += h;
        return y;
      }
      return which == 0 ? x : p;
    };
    auto perturbP = [&](int j, double h, int which) -> Eigen::VectorXd {
      if (which == 2) {
        Eigen::VectorXd y = p;
        y[j] += h;
        return y;
      }
      return which == 0 ? x : u;
    };
    check("x", nx, gx, perturbX, 1.0);
    check("u", nu, gu, perturbU, 100.0);
    for (int j = 0; j < np; ++j) {
      const double typical = std::max(1.0, std::abs(p[j]));
      Eigen::MatrixXd col = gp.col(j);
      check(
          "p", 1, col, [&](int, double h, int which) { return perturbP(j, h, which); }, typical);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Battery, ExperimentFunctions, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// The transition map has no analytic Jacobian (the engine's central differences serve it);
// what it must do: keep q and tau, stop the contact point, conserve what an impulse at the
// point cannot change (the body's angular momentum about the contact point).
TEST(TouchdownImpactMapContract, KeepsQAndTauAndStopsThePoint) {
  for (const auto& [subject, variant] : std::vector<std::pair<std::string, Variant>>{
           {"nonamputee", Variant::TwoDPlus}, {"amputee", Variant::ThreeD}}) {
    const Model& m = test::model(subject, variant);
    const StateLayout L(m);
    const std::string point = contactPointOf(m);
    TouchdownImpactMap map(m, point);
    auto ws = map.createWorkspace();
    std::mt19937 rng(3);
    Eigen::VectorXd x(L.nx()), xp(L.nx());
    x << test::randomQ(m, rng), test::randomVector(L.nq(), 2.0, rng),
        test::randomVector(L.nact(), 50.0, rng);
    map.calc(*ws, x, Eigen::VectorXd(), xp);
    EXPECT_EQ(L.q(xp), L.q(x));
    EXPECT_EQ(L.tau(xp), L.tau(x));
    MultibodyDynamics d(m);
    d.setState(L.q(xp), L.qdot(xp));
    const ContactPoint cp = ContactPoint::of(m, point);
    EXPECT_LT(d.calcContactVelocityResidual(cp).norm(), 1e-9) << subject;
    // A rolling forefoot's map stops its lowest point, which the point itself is not.
    TouchdownImpactMap rolling(m, forefootOf(m), kRoll);
    rolling.calc(*ws, x, Eigen::VectorXd(), xp);
    EXPECT_EQ(L.q(xp), L.q(x));
    d.setState(L.q(xp), L.qdot(xp));
    EXPECT_LT(d.calcContactVelocityResidual(ContactPoint::of(m, forefootOf(m), kRoll)).norm(), 1e-9)
        << subject;
    EXPECT_GT(d.calcContactVelocityResidual(ContactPoint::of(m, forefootOf(m))).norm(), 1e-3)
        << subject;
  }
}

}  // namespace
