#pragma once
// The same model assembled from Simbody's own machinery: Force::Gravity, the actuator
// torques as Force::DiscreteForces, the RSP ankle as Force::MobilityLinearSpring plus
// MobilityLinearDamper, and optionally the ground contact as Simbody constraints
// (Constraint::Ball in 3d; two Constraint::PointInPlane, normals x and z, in 2d+),
// evaluated by a plain realize(Stage::Acceleration). It shares no dynamics code with
// MultibodyDynamics: it is the independent reference its tests compare against and the
// baseline of its benchmark.
#include <Simbody.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "dynamics/multibody_dynamics.hpp"
#include "model/model.hpp"

namespace longjump {

class SimbodyReferenceSystem {
 public:
  /// Without `contact`: flight. With it: the point pinned where it is at `anchor`.
  SimbodyReferenceSystem(const Model& model, const ContactPoint* contact = nullptr,
                         const Eigen::Vector3d& anchor = Eigen::Vector3d::Zero());

  /// realize(Acceleration) at (q, qdot, tau); returns qddot and, with a contact, the
  /// force on the athlete at the point in world components along the contact's axes.
  void calcAcceleration(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qdot,
                        const Eigen::Ref<const Eigen::VectorXd>& tau,
                        Eigen::Ref<Eigen::VectorXd> qddot, Eigen::VectorXd* contactForce = nullptr);

  SimTK::MultibodySystem& system() { return system_; }
  SimTK::State& state() { return state_; }

 private:
  Model model_;
  std::optional<ContactPoint> contact_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::Force::Gravity gravity_;
  SimTK::Force::DiscreteForces actuators_;
  std::vector<SimTK::MobilizedBodyIndex> bodies_;
  std::optional<SimTK::Constraint::Ball> ball_;
  std::vector<SimTK::Constraint::PointInPlane> planes_;
  SimTK::State state_;
  SimTK::Vector mobilityForces_;
};

}  // namespace longjump
