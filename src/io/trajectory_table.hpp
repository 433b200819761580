#pragma once
// The trajectory table of a motion: the file `longjump simulate` writes and the
// trajectory.csv of an experiment's results (docs/io.md, "Trajectory CSV"): time, phase,
// the state columns (model/state_layout.hpp), CoM position and velocity, the ground reaction
// force, every joint centre (segment origin) and named point in world coordinates, so that
// plots need no kinematics of their own; the segment tree, the points and the phase legend
// in the sidecar's comments.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/table.hpp"
#include "model/model.hpp"

namespace longjump {

struct TrajectoryRow {
  double t = 0;
  int phase = 0;
  Eigen::VectorXd q, qdot, tau;
  Eigen::Vector3d com = Eigen::Vector3d::Zero(), comVelocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d grf = Eigen::Vector3d::Zero();  ///< on the athlete, world (0 in flight)
};

/// `phaseLabels[k]` names phase k ("flight", "contact:toe_r"); `producer` opens the comments
/// ("longjump simulate: nonamputee/2d+").
Table makeTrajectoryTable(const Model& model, const std::vector<TrajectoryRow>& rows,
                          const std::vector<std::string>& phaseLabels, const std::string& producer);

}  // namespace longjump
