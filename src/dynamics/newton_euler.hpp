#pragma once
// The residual of the equations of motion by the recursive Newton-Euler algorithm on the
// model's tree, without Simbody's state cache (Featherstone 2008, "Rigid Body Dynamics
// Algorithms", sec. 5.3, in world coordinates about each body's origin):
//   r1 = M(q) qddot + N(q, qdot) - f - G(q)^T lambda      (n)
//   r2 = G(q) qddot + Gdot(q, qdot) qdot                 (m: the contact's acceleration)
// the two rows of the contact KKT system (paper eq. modelingEoMContactLinear) that the
// finite-difference acceleration Jacobian differentiates (MultibodyDynamics::
// calcAccelerationJacobian). Simbody's own residual (realize, calcResidualForce..., the
// station Jacobian and its bias) spends most of its time in its cache and stage machinery:
// with this pass (and the tree dynamics' base point, MultibodyDynamics::calcAcceleration) a
// contact's acceleration Jacobian takes about a tenth of the time (`longjump bench dynamics`,
// BENCHMARKS.md "The tree dynamics").
//
// Every mobilizer of the model (src/model/workspace.cpp) is a chain of elementary joints
// about or along the axes of its frame F: Pin (rz), Universal (rx, ry), Gimbal (rx, ry, rz),
// Planar (tx, ty, rz), Bushing (tx, ty, tz, rx, ry, rz), each rotation about the axis of the
// frame the previous ones turned, translations before rotations, u = qdot (Simbody's
// conventions for these mobilizers). Tests compare it with Simbody's inverse dynamics.
#include <Eigen/Core>
#include <vector>

#include "model/model.hpp"

namespace longjump {

struct ContactPoint;

class NewtonEulerResidual {
 public:
  explicit NewtonEulerResidual(const Model& model);

  /// r1 and r2 above at (q, qdot, qddot) with the generalized applied force f (nq: the
  /// actuator torques and the passive RSP ankle; gravity is added here) and, with a
  /// contact, its force lambda along its axes (for a rolling forefoot: at the sphere's
  /// centre, with the couple its rows imply). Without a contact r2 is left alone. Positions
  /// are recomputed only when q differs from the last call's.
  void evaluate(const ContactPoint* contact, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qdot,
                const Eigen::Ref<const Eigen::VectorXd>& qddot,
                const Eigen::Ref<const Eigen::VectorXd>& appliedForce,
                const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> r1,
                Eigen::Ref<Eigen::VectorXd> r2);

  /// The joint-space mass matrix M(q) (nq x nq), as sum over bodies of J^T diag(m, I) J
  /// with each body's Jacobian of its centre of mass and angular velocity.
  void massMatrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> M);
  /// The contact's rows G (m x nq) of the KKT system: the point's (rolling: the centre's
  /// plus R e_z x the angular) velocity Jacobian along its axes.
  void contactRows(const ContactPoint& contact, const Eigen::Ref<const Eigen::VectorXd>& q,
                   Eigen::Ref<Eigen::MatrixXd> G);

 private:
  struct ElementaryJoint {
    bool prismatic = false;
    int axis = 0;  ///< x, y or z of the frame it moves in
    int dof = -1;  ///< index into q
  };
  struct Body {
    int parent = -1;  ///< segment index, -1: ground
    Eigen::Matrix3d R_F = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p_parent = Eigen::Vector3d::Zero();
    std::vector<ElementaryJoint> joints;
    double mass = 0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< in the body frame
    Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  ///< principal, about the com
  };
  /// Per body, the kinematics in world coordinates (origin quantities) and the wrench.
  struct BodyState {
    Eigen::Matrix3d R;  ///< body frame to world
    Eigen::Vector3d o, d, comOffset;
    Eigen::Matrix3d inertiaWorld;  ///< about the com
    Eigen::Vector3d omega, v, alpha, a;
    Eigen::Vector3d f, n;  ///< force, moment about o, that the parent exerts
  };

  void positions(const Eigen::Ref<const Eigen::VectorXd>& q);
  void ensurePositions(const Eigen::Ref<const Eigen::VectorXd>& q) {
    if (!positionsValid_ || q != qCached_) positions(q);
  }
  /// Column k of the velocity Jacobian of a point at world position x: angular and linear.
  void jacobianColumn(int dof, const Eigen::Vector3d& x, Eigen::Vector3d& angular,
                      Eigen::Vector3d& linear) const;

  std::vector<Body> bodies_;
  std::vector<Eigen::Vector3d> axes_;  ///< world axis per dof (positions)
  std::vector<int> dofBody_;           ///< the body whose joint each dof belongs to
  std::vector<bool> dofPrismatic_;
  std::vector<std::vector<int>> path_;  ///< per body, the dofs from the root down to it
  std::vector<BodyState> st_;
  Eigen::VectorXd qCached_;
  bool positionsValid_ = false;
  Eigen::Vector3d gravity_;
};

}  // namespace longjump
