#pragma once
// The long-jump phases as the OCP engine sees them (ocp::PhaseDynamics): states
// x = (q, qdot, tau), controls u = dtau/dt (paper, section "Optimal Control Problem
// Formulation"), f = (qdot, qddot(q, qdot, tau), u) in flight or single point contact.
// The dense state Jacobian is built once per call: dtau/dt = u is linear, the torque enters
// through the (constraint-projected) M^-1 analytically, and only the q and qdot columns of
// qddot are finite differences. Plus the touchdown impact map as an ocp::TransitionMap.
#include <optional>
#include <string>

#include "dynamics/multibody_dynamics.hpp"
#include "model/state_layout.hpp"
#include "ocp/dynamics.hpp"
#include "ocp/functions.hpp"

namespace longjump {

class LongJumpPhaseDynamics final : public ocp::PhaseDynamics {
 public:
  enum class Differences { Forward, Central };

  /// Flight if `contactPoint` is empty, else single contact of that named point. With
  /// `springParameters` (a model with an RSP only) the RSP ankle's stiffness k, damping d and
  /// rest angle theta0 (paper eq. springDamper) are the phase's three parameters, with exact
  /// columns in fp; otherwise the model's values are fixed and there are none. A
  /// `rollRadius_m` > 0 makes the contact a rolling forefoot on the point (ContactPoint).
  LongJumpPhaseDynamics(Model model, std::optional<std::string> contactPoint,
                        Differences differences = Differences::Forward,
                        bool springParameters = false, double rollRadius_m = 0);

  /// The names of the spring parameters, in order: k (N m/rad), d (N m s/rad), theta0 (rad).
  static std::vector<std::string> springParameterNames();
  /// `spring` with (k, d, theta0) = p[0], p[1], p[2], in springParameterNames()' order.
  static PassiveSpringDamper withSpringParameters(PassiveSpringDamper spring, ocp::VectorIn p);

  const Model& model() const { return model_; }
  const std::optional<ContactPoint>& contact() const { return contact_; }
  const StateLayout& layout() const { return layout_; }

  int numStates() const override { return layout_.nx(); }
  int numControls() const override { return layout_.nact(); }
  int numParameters() const override { return springParameters_ ? 3 : 0; }
  std::vector<std::string> parameterNames() const override;
  std::vector<std::string> stateNames() const override;
  std::vector<std::string> controlNames() const override;
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calcRhs(ocp::Workspace& ws, double t, ocp::VectorIn x, ocp::VectorIn u, ocp::VectorIn p,
               ocp::VectorOut xdot) const override;
  bool calcJacobian(ocp::Workspace& ws, double t, ocp::VectorIn x, ocp::VectorIn u, ocp::VectorIn p,
                    ocp::MatrixOut fx, ocp::MatrixOut fu, ocp::MatrixOut fp) const override;

  /// The contact force (world components along the contact axes) at x with the phase's
  /// parameters p; empty in flight.
  void calcContactForce(ocp::Workspace& ws, ocp::VectorIn x, ocp::VectorIn p,
                        ocp::VectorOut lambda) const;
  /// Its Jacobian (contact size x nx and x numParameters): d lambda / d tau analytic, the q
  /// and qdot columns by forward differences of the KKT solve, the spring parameters exact.
  void calcContactForceJacobian(ocp::Workspace& ws, ocp::VectorIn x, ocp::VectorIn p,
                                ocp::MatrixOut dx, ocp::MatrixOut dp) const;
  /// The per-thread evaluator behind a workspace created by this object.
  static MultibodyDynamics& dynamicsOf(ocp::Workspace& ws);

 private:
  Model model_;
  std::optional<ContactPoint> contact_;
  StateLayout layout_;
  Differences differences_;
  bool springParameters_ = false;
  /// Sets the evaluator's spring-damper from p (when the phase has the parameters).
  void applyParameters(MultibodyDynamics& dyn, ocp::VectorIn p) const;
  /// d qddot / d p (nq x 3) at x, from the passive coordinate's force column.
  void calcParameterJacobian(MultibodyDynamics& dyn, ocp::VectorIn x, ocp::VectorIn p,
                             Eigen::Ref<Eigen::MatrixXd> dqddot, Eigen::MatrixXd* dlambda) const;
};

/// Touchdown of a named point (or of a rolling forefoot on it, rollRadius_m > 0): q
/// unchanged, qdot through the inelastic impact map (paper eq. modelingDiscontinuity), tau
/// unchanged.
class TouchdownImpactMap final : public ocp::TransitionMap {
 public:
  TouchdownImpactMap(Model model, const std::string& point, double rollRadius_m = 0);
  int numStatesIn() const override { return layout_.nx(); }
  int numStatesOut() const override { return layout_.nx(); }
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calc(ocp::Workspace& ws, ocp::VectorIn xMinus, ocp::VectorIn p,
            ocp::VectorOut xPlus) const override;
  // The Jacobian is left to the engine's central differences (the map is smooth in q and
  // linear in qdot; called once per touchdown per iteration).

 private:
  Model model_;
  ContactPoint contact_;
  StateLayout layout_;
};

}  // namespace longjump
