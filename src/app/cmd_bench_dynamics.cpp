// `longjump bench dynamics [--json]`: the phase right-hand sides (flight, single contact) of
// both athletes in both variants against a bare Simbody realize(Stage::Acceleration) of the
// same model (SimbodyReferenceSystem: Simbody's own gravity, forces and constraints), and
// the contact's acceleration Jacobian by differences of the project's Newton-Euler residual
// against Simbody's residual (JacobianResidual),
// measured in the same run. Inputs cycle through precomputed random states so that no
// cache survives from one call to the next, as in an integrator.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "app/cli_util.hpp"
#include "app/commands.hpp"
#include "common/paths.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "dynamics/simbody_reference.hpp"

namespace longjump::app {

namespace {

/// Median over `repeats` batches of the time per call, each batch at least `minSeconds`.
template <class F>
double microsecondsPerCall(F&& call, double minSeconds, int repeats = 5) {
  using clock = std::chrono::steady_clock;
  std::vector<double> perCall;
  long batch = 16;
  for (int r = 0; r < repeats; ++r) {
    while (true) {
      auto t0 = clock::now();
      for (long i = 0; i < batch; ++i) call(i);
      double s = std::chrono::duration<double>(clock::now() - t0).count();
      if (s >= minSeconds) {
        perCall.push_back(1e6 * s / batch);
        break;
      }
      batch *= 2;
    }
  }
  std::sort(perCall.begin(), perCall.end());
  return perCall[perCall.size() / 2];
}

struct States {
  std::vector<Eigen::VectorXd> q, qd, tau;
};

States randomStates(const Model& m, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  States s;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd q = m.referenceQ(), qd(m.nq()), tau(m.numActuated());
    for (int i = 0; i < m.nq(); ++i) {
      const DofInfo& d = m.dofs()[i];
      if (d.kind == DofKind::Rotational)
        q[i] = 0.5 * (d.lower + d.upper) + 0.2 * (d.upper - d.lower) * std::tanh(n01(rng));
      qd[i] = n01(rng);
    }
    for (int i = 0; i < tau.size(); ++i) tau[i] = 50 * n01(rng);
    s.q.push_back(q);
    s.qd.push_back(qd);
    s.tau.push_back(tau);
  }
  return s;
}

}  // namespace

void addBenchDynamicsCommand(CLI::App& bench, const GlobalOptions& global) {
  struct Options {
    bool json = false;
    double minSeconds_s = 0.2;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "dynamics", "flight and contact right-hand sides against bare Simbody realize(Acceleration)");
  cmd->add_flag("--json", o->json, "print one JSON object");
  cmd->add_option("--seconds", o->minSeconds_s, "minimum seconds per timing batch")
      ->check(realRange(1e-3, 60.0))
      ->capture_default_str();
  cmd->callback([o, &global]() {
    nlohmann::json out;
    out["unit"] = "microseconds per call (median of 5 batches)";
    if (!o->json)
      std::printf("%-16s %12s %12s %12s %14s %12s %12s %12s %12s %12s %12s %8s\n", "model",
                  "simbody_acc", "flight", "flight/simb", "simbody_cstr", "contact", "contact/simb",
                  "tree_flight", "tree_contact", "jac_simb", "jac_ne", "ne/simb");
    for (const char* subject : {"nonamputee", "amputee"}) {
      Subject s = loadSubject(resolveSubjectFile(subject, global.root));
      for (Variant v : {Variant::TwoDPlus, Variant::ThreeD}) {
        Model m = Model::build(s, v);
        const int count = 64;
        States st = randomStates(m, count, 11);
        MultibodyDynamics dyn(m);
        ContactPoint c = ContactPoint::of(m, s.hasAmputation() ? "rsp_tip" : "toe_r");
        SimbodyReferenceSystem refFlight(m);
        SimbodyReferenceSystem refContact(m, &c, Eigen::Vector3d::Zero());
        Eigen::VectorXd qdd(m.nq()), lambda(c.size()), force;
        const double bare = microsecondsPerCall(
            [&](long i) {
              refFlight.calcAcceleration(st.q[i % count], st.qd[i % count], st.tau[i % count], qdd);
            },
            o->minSeconds_s);
        const double flight = microsecondsPerCall(
            [&](long i) {
              dyn.calcFlightAcceleration(st.q[i % count], st.qd[i % count], st.tau[i % count], qdd);
            },
            o->minSeconds_s);
        const double bareContact = microsecondsPerCall(
            [&](long i) {
              refContact.calcAcceleration(st.q[i % count], st.qd[i % count], st.tau[i % count], qdd,
                                          &force);
            },
            o->minSeconds_s);
        const double contact = microsecondsPerCall(
            [&](long i) {
              dyn.calcContactAcceleration(c, st.q[i % count], st.qd[i % count], st.tau[i % count],
                                          qdd, lambda);
            },
            o->minSeconds_s);
        // The same right-hand sides by the project's own tree dynamics (the phases' path).
        Eigen::VectorXd noLambda(0);
        const double treeFlight = microsecondsPerCall(
            [&](long i) {
              dyn.calcAcceleration(nullptr, st.q[i % count], st.qd[i % count], st.tau[i % count],
                                   qdd, noLambda);
            },
            o->minSeconds_s);
        const double treeContact = microsecondsPerCall(
            [&](long i) {
              dyn.calcAcceleration(&c, st.q[i % count], st.qd[i % count], st.tau[i % count], qdd,
                                   lambda);
            },
            o->minSeconds_s);
        // The contact's acceleration Jacobian (q, qdot, tau columns: once per integrator
        // step of the sensitivities), by differences of either KKT residual.
        Eigen::MatrixXd dq(m.nq(), m.nq()), dqd(m.nq(), m.nq()), dtau(m.nq(), m.numActuated());
        auto jacobianTime = [&](JacobianResidual r) {
          MultibodyDynamics d(m);
          d.setJacobianResidual(r);
          return microsecondsPerCall(
              [&](long i) {
                d.calcAccelerationJacobian(&c, st.q[i % count], st.qd[i % count], st.tau[i % count],
                                           qdd, dq, dqd, dtau);
              },
              o->minSeconds_s);
        };
        const double jacSimbody = jacobianTime(JacobianResidual::Simbody);
        const double jacNewtonEuler = jacobianTime(JacobianResidual::NewtonEuler);
        const std::string name = m.name();
        out["models"][name] = {{"dofs", m.nq()},
                               {"tree_flight_rhs_us", treeFlight},
                               {"tree_contact_rhs_us", treeContact},
                               {"contact_jacobian_simbody_residual_us", jacSimbody},
                               {"contact_jacobian_newton_euler_residual_us", jacNewtonEuler},
                               {"simbody_realize_acceleration_us", bare},
                               {"flight_rhs_us", flight},
                               {"flight_over_simbody", flight / bare},
                               {"simbody_constrained_realize_acceleration_us", bareContact},
                               {"contact_rhs_us", contact},
                               {"contact_over_simbody_constrained", contact / bareContact},
                               {"contact_point", c.name}};
        if (!o->json)
          std::printf(
              "%-16s %12.2f %12.2f %12.2f %14.2f %12.2f %12.2f %12.2f %12.2f %12.1f %12.1f %8.2f\n",
              name.c_str(), bare, flight, flight / bare, bareContact, contact,
              contact / bareContact, treeFlight, treeContact, jacSimbody, jacNewtonEuler,
              jacNewtonEuler / jacSimbody);
      }
    }
    if (o->json) std::cout << out.dump(2) << "\n";
  });
}

}  // namespace longjump::app
