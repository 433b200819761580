#pragma once
// The long-jump OCP's node functions (ocp::NodeFunction) other than the torque limits: the
// tracking residual of the dynamics reconstruction (paper eq. objectiveLSQ), the vertical
// contact force (F_z >= 0 in contact, F_z = 0 at lift-off) and point kinematics (touchdown
// height and vertical velocity, points above the ground, the take-off point behind the
// board). Every one has a Jacobian (analytic where the dependence is, forward differences of
// cheap kinematics or of the contact solve where not) and is listed in the finite-difference
// battery of tests/experiments/test_ocp_functions.cpp.
#include <memory>
#include <string>
#include <vector>

#include "experiments/phase_dynamics.hpp"
#include "model/model.hpp"
#include "model/state_layout.hpp"
#include "model/workspace.hpp"
#include "ocp/functions.hpp"

namespace longjump {

class CubicSplineSet;

/// r(t, x) = w .* (q - q_ref(t)): the weighted deviation of every coordinate from the
/// reference splines (w = sqrt(tracking weight) / scale per DOF, balancing m and rad).
class TrackingResidual final : public ocp::NodeFunction {
 public:
  TrackingResidual(const Model& model, std::shared_ptr<const CubicSplineSet> reference,
                   Eigen::VectorXd weights);
  int numOutputs() const override { return layout_.nq(); }
  std::vector<std::string> outputNames() const override { return names_; }
  bool dependsOnTime() const override { return true; }
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  StateLayout layout_;
  std::shared_ptr<const CubicSplineSet> reference_;
  Eigen::VectorXd weights_;
  std::vector<std::string> names_;
};

/// tau itself (the joint torque states), for their bounds between the nodes
/// (constraints.interior_points): at the nodes the state bounds hold them.
class TorqueStates final : public ocp::NodeFunction {
 public:
  explicit TorqueStates(const StateLayout& layout);
  int numOutputs() const override { return layout_.nact(); }
  std::vector<std::string> outputNames() const override { return names_; }
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  StateLayout layout_;
  std::vector<std::string> names_;
};

/// u itself (the controls dtau/dt), as the residual of the regularisation gamma_u ||u||^2.
class ControlResidual final : public ocp::NodeFunction {
 public:
  explicit ControlResidual(const StateLayout& layout);
  int numOutputs() const override { return layout_.nact(); }
  std::vector<std::string> outputNames() const override { return layout_.controlNames(); }
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  StateLayout layout_;
};

/// The entries of the global parameter vector p a phase or function uses, in its order
/// (Phase::parameterMap).
Eigen::VectorXd selectParameters(const std::vector<int>& map, ocp::VectorIn p);

/// Fixed linear combinations W lambda of a contact phase's contact force lambda (N, one entry
/// per contact axis), with the contact solve's Jacobian: the base of the force constraints
/// below. `parameterMap` maps the phase dynamics' parameters into the global vector p.
class ContactForceCombination : public ocp::NodeFunction {
 public:
  int numOutputs() const override { return static_cast<int>(weights_.rows()); }
  std::vector<std::string> outputNames() const override { return names_; }
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 protected:
  ContactForceCombination(std::shared_ptr<const LongJumpPhaseDynamics> contact,
                          std::vector<int> parameterMap);
  /// The contact's axes (0 = x, 1 = y, 2 = z), in lambda's order.
  const std::vector<int>& axes() const;
  void setCombinations(Eigen::MatrixXd weights, std::vector<std::string> names);

 private:
  std::shared_ptr<const LongJumpPhaseDynamics> contact_;
  std::vector<int> parameterMap_;
  Eigen::MatrixXd weights_;  // rows: outputs, columns: contact axes
  std::vector<std::string> names_;
};

/// The vertical ground reaction force F_z (N) of a contact phase's point.
class VerticalContactForce final : public ContactForceCombination {
 public:
  VerticalContactForce(std::shared_ptr<const LongJumpPhaseDynamics> contact,
                       std::vector<int> parameterMap);
};

/// The contact force's friction pyramid: mu F_z - F_h >= 0 and mu F_z + F_h >= 0 for each
/// horizontal axis h of the contact (x in 2d+, x and y in 3d). A contact on one pinned point
/// otherwise takes any horizontal force the joint torques can push with.
class FrictionCone final : public ContactForceCombination {
 public:
  FrictionCone(std::shared_ptr<const LongJumpPhaseDynamics> contact, std::vector<int> parameterMap,
               double mu);
};

/// The model workspace of a kinematic node function (one per thread, made by its
/// createWorkspace): point positions, velocities and Jacobians without dynamics.
struct KinematicsWorkspace final : ocp::Workspace {
  explicit KinematicsWorkspace(const Model& m) : ws(m) {}
  ModelWorkspace ws;
};
/// The ModelWorkspace of a KinematicsWorkspace (asserts that it is one).
ModelWorkspace& kinematicsWorkspace(ocp::Workspace& ws);

/// World position or velocity components of named points: each output is one (point,
/// quantity, axis), e.g. ("toe_r", position, z) for a height.
struct PointComponent {
  std::string point;
  bool velocity = false;
  int axis = 2;  ///< 0 = x, 1 = y, 2 = z
  /// > 0: not the point but the lowest point of the rolling forefoot of this radius on it
  /// (ContactPoint): position C - R e_z with C = point + R z_segment; of its velocities only
  /// the vertical one (v_C,z), which is all a touchdown asks.
  double rollRadius_m = 0;
  std::string name() const;  ///< "toe_r_z", "toe_r_vz", "toe_r_rolling_z"
};

class PointKinematics final : public ocp::NodeFunction {
 public:
  PointKinematics(const Model& model, std::vector<PointComponent> components);
  int numOutputs() const override { return static_cast<int>(components_.size()); }
  std::vector<std::string> outputNames() const override;
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  /// Positions: the point Jacobian rows (q); velocities: the same rows in the qdot columns
  /// and forward differences of J(q) qdot in the q columns.
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  Model model_;
  StateLayout layout_;
  std::vector<PointComponent> components_;
  std::vector<int> segment_;
  std::vector<Eigen::Vector3d> station_;  // the point, or the rolling sphere's centre
};

}  // namespace longjump
