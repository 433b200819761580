#pragma once
// A per-thread workspace: its own Simbody MultibodySystem and State built from an
// immutable Model (a System shared between threads races in its caches). Kinematic queries
// of segments and points; the dynamics layer adds mass matrix, contact and impact.
// Every mobilizer of our models has qdot = u, so a station Jacobian dp/du is also dp/dq.
#include <Simbody.h>

#include <Eigen/Core>
#include <vector>

#include "model/model.hpp"

#ifdef NDEBUG
#error "Debian's Simbody 3.7 breaks under -DNDEBUG: never compile Simbody code with it"
#endif

namespace longjump {

/// Adds the model's bodies and mobilizers to a matter subsystem (in segment order) and
/// returns their indices. For systems that need more than a ModelWorkspace has, e.g. a
/// reference system with Simbody constraints.
std::vector<SimTK::MobilizedBodyIndex> addModelBodies(const Model& model,
                                                      SimTK::SimbodyMatterSubsystem& matter);
/// Checks, after realizeTopology(), that Simbody's q order is the model's and qdot = u.
void checkCoordinateOrder(const Model& model, const SimTK::SimbodyMatterSubsystem& matter,
                          const std::vector<SimTK::MobilizedBodyIndex>& bodies,
                          const SimTK::State& state);

class ModelWorkspace {
 public:
  explicit ModelWorkspace(const Model& model);
  ModelWorkspace(const ModelWorkspace&) = delete;
  ModelWorkspace& operator=(const ModelWorkspace&) = delete;

  const Model& model() const { return model_; }

  /// Sets q and realizes Position. Size checked against nq.
  void setQ(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Sets q and qdot and realizes Velocity. Writes only what changed (updQ() invalidates
  /// the Position stage even for equal values).
  void setState(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qdot);
  Eigen::VectorXd q() const;
  Eigen::VectorXd qdot() const;

  /// World position/velocity of a named point (index from Model::pointIndex).
  Eigen::Vector3d pointPosition(int point) const;
  Eigen::Vector3d pointVelocity(int point) const;
  /// World position of a station fixed in a segment (segment-frame coordinates).
  Eigen::Vector3d stationPosition(int segment, const Eigen::Vector3d& local) const;
  Eigen::Vector3d stationVelocity(int segment, const Eigen::Vector3d& local) const;
  /// 3 x nq Jacobian of the station's world position with respect to q (= dp/du).
  Eigen::MatrixXd stationJacobian(int segment, const Eigen::Vector3d& local) const;
  Eigen::MatrixXd pointJacobian(int point) const;
  /// Segment frame in world: rotation R_GB (columns = segment axes) and origin.
  Eigen::Matrix3d segmentRotation(int segment) const;
  /// The segment's angular velocity in ground (rad/s; needs velocities).
  Eigen::Vector3d segmentAngularVelocity(int segment) const;
  Eigen::Vector3d segmentOrigin(int segment) const;

  // Direct access for the dynamics layer.
  SimTK::MultibodySystem& system() { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }
  SimTK::State& state() { return state_; }
  const SimTK::State& state() const { return state_; }
  const SimTK::MobilizedBody& mobilizedBody(int segment) const;
  const SimTK::Force::Gravity& gravity() const { return gravity_; }
  SimTK::MobilizedBodyIndex bodyIndex(int segment) const { return bodies_.at(segment); }

 private:
  const Model model_;  // shares the immutable description
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::Force::Gravity gravity_;
  std::vector<SimTK::MobilizedBodyIndex> bodies_;  // per segment
  SimTK::State state_;
};

}  // namespace longjump
