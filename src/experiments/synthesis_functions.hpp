#pragma once
// The node and point functions of the motion synthesis (paper eq. objectiveOCP, section
// "Motion Synthesis"): the jumping distance p_d as an OCP parameter held below the landing
// marks, the landing posture's point distances, and the head's absolute angle of the
// objective. Each has an analytic Jacobian and is listed in the finite-difference battery of
// tests/experiments/test_ocp_functions.cpp.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "experiments/ocp_functions.hpp"
#include "model/model.hpp"
#include "model/state_layout.hpp"
#include "ocp/functions.hpp"

namespace longjump {

/// x_point(q) - p_d for each named point: >= 0 at the landing node puts the jumping distance
/// p_d (global parameter `parameterIndex`) behind every landing mark, so maximising p_d
/// measures the jump at the rearmost of them (paper: "the rear heel"). x from the board's
/// front edge, which the take-off constraint puts at x = boardX (the mark is x - boardX).
class LandingMark final : public ocp::NodeFunction {
 public:
  LandingMark(const Model& model, std::vector<std::string> points, int parameterIndex,
              double boardX_m);
  int numOutputs() const override { return kinematics_.numOutputs(); }
  std::vector<std::string> outputNames() const override;
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  PointKinematics kinematics_;  // x of every point
  std::vector<std::string> points_;
  int parameterIndex_;
  double boardX_m_;
};

/// |a - b|^2 (m^2) for each pair of named points: squared so that it is smooth where the
/// points meet; a bound d_max becomes d_max^2.
class PointDistanceSquared final : public ocp::NodeFunction {
 public:
  PointDistanceSquared(const Model& model, std::vector<std::pair<std::string, std::string>> pairs);
  int numOutputs() const override { return static_cast<int>(pairs_.size()); }
  std::vector<std::string> outputNames() const override;
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  Model model_;
  StateLayout layout_;
  std::vector<std::pair<std::string, std::string>> pairs_;
  std::vector<std::pair<int, int>> index_;
};

/// The absolute (world) sagittal angle of a segment, times a weight: in the 2d+ model every
/// joint from the ground to the head turns about the y axis, so the head's angle to the
/// upright is the signed sum of those coordinates (linear in q). Used as a least-squares
/// residual for the paper's head-angle term. Throws InputError for a segment whose chain has
/// a rotation about another axis (3d), where no such sum exists.
class SagittalSegmentAngle final : public ocp::NodeFunction {
 public:
  SagittalSegmentAngle(const Model& model, const std::string& segment, double weight = 1.0);
  int numOutputs() const override { return 1; }
  std::vector<std::string> outputNames() const override { return {name_}; }
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;
  /// The coefficient of each coordinate (size nq; +-weight on the chain's y rotations).
  const Eigen::VectorXd& coefficients() const { return coefficients_; }

 private:
  StateLayout layout_;
  Eigen::VectorXd coefficients_;
  std::string name_;
};

/// The whole body's centre-of-mass velocity along one world axis (m/s; 0 = x, 2 = z): sum
/// m_i v_i / M over the segments' mass centres. In the synthesis its x bounds the athlete's
/// sprint capacity (the torque muscles of a two-step window do not model how fast he can
/// run) and its z at the take-off the vertical velocity real jumpers reach.
class CentreOfMassVelocity final : public ocp::NodeFunction {
 public:
  CentreOfMassVelocity(const Model& model, int axis);
  int numOutputs() const override { return 1; }
  std::vector<std::string> outputNames() const override {
    return {axis_ == 0 ? "com_vx" : axis_ == 1 ? "com_vy" : "com_vz"};
  }
  std::unique_ptr<ocp::Workspace> createWorkspace() const override;
  void calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
            ocp::VectorIn p, ocp::VectorOut out) const override;
  /// The qdot columns: the mass-weighted station Jacobians (qdot = u for every mobilizer);
  /// the q columns: forward differences of the velocity, as PointKinematics.
  bool calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x, ocp::VectorIn u,
                    ocp::VectorIn p, ocp::MatrixOut gx, ocp::MatrixOut gu,
                    ocp::MatrixOut gp) const override;

 private:
  double velocity(ModelWorkspace& ws) const;
  Model model_;
  StateLayout layout_;
  double totalMass_kg_;
  int axis_;
};

/// -p[parameterIndex] * 1: the Mayer term that maximises the jumping distance p_d.
std::shared_ptr<const ocp::PointFunction> makeNegatedParameter(int parameterIndex,
                                                               const std::string& name);

}  // namespace longjump
