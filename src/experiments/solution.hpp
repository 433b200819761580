#pragma once
// What a solved long-jump OCP is, in the domain's terms: its densely sampled trajectory
// (each shooting interval integrated again from its node state with the solution's
// controls) and the figures of the summary (paper eq. rmse; jump distance after Willwacher
// et al. 2017; take-off angle; contact times, peaks and impulses; the comparison with the
// force plates where they were measured).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/long_jump_ocp.hpp"
#include "io/table.hpp"
#include "ocp/iterate.hpp"

namespace longjump::experiments {

struct SolutionSample {
  double t = 0;
  int phase = 0;  ///< OCP phase index
  Eigen::VectorXd x, u;
  Eigen::Vector3d grf = Eigen::Vector3d::Zero();  ///< on the athlete, world; 0 in flight
  Eigen::Vector3d com = Eigen::Vector3d::Zero(), comVelocity = Eigen::Vector3d::Zero();
};

/// Samples at every `interval_s` and at every node (the nodes' own states at the nodes).
/// Throws NumericalError if an interval cannot be integrated.
std::vector<SolutionSample> sampleSolution(const LongJumpOcp& ocp, const ocp::Iterate& solution,
                                           double interval_s = 1e-3);

/// trajectory.csv: the columns of `longjump simulate` (t, phase, states, com, grf, joint
/// centres, points) plus the controls `<dof>_taudot`, the reference `ref_<dof>` and, with an
/// RSP, its passive torque `rsp_torque`.
Table trajectoryTable(const LongJumpOcp& ocp, const ocp::Iterate& solution,
                      const std::vector<SolutionSample>& samples, const ReferenceMotion& reference);
/// nodes.csv: one row per shooting node: phase, node, t, states, controls, ref_<dof>, grf.
Table nodesTable(const LongJumpOcp& ocp, const ocp::Iterate& solution,
                 const ReferenceMotion& reference);
/// measured_grf.csv: t, contact (1-based), force_x/y/z of every measured contact.
Table measuredGrfTable(const ReferenceMotion& reference);

/// The summary's physics (docs/experiments.md, "summary.json"): RMSE, phases, contacts with
/// their peaks, impulses and plate comparison, CoM velocities, jump distances, take-off
/// angle, RSP stiffness and blade compression, torque-limit violation.
nlohmann::json summarizeSolution(const LongJumpOcp& ocp, const ocp::Iterate& solution,
                                 const std::vector<SolutionSample>& samples,
                                 const ReferenceMotion& reference, const ExperimentSpec& spec);

/// RMSE over the tracked shooting nodes (paper eq. rmse), split into translations (m) and
/// rotations (rad).
struct TrackingError {
  double translation_m = 0;
  double rotation_rad = 0;
};
TrackingError calcTrackingError(const LongJumpOcp& ocp, const ocp::Iterate& solution,
                                const ReferenceMotion& reference);

/// Agreement of a model force with a measured one over the measured samples (model
/// interpolated linearly at the measured times, zero outside its own samples: the contact):
/// Pearson r and RMSE.
struct SignalAgreement {
  double r = 0;
  double rmse = 0;
};
SignalAgreement compareSignals(const Eigen::VectorXd& modelTime, const Eigen::VectorXd& model,
                               const Eigen::VectorXd& measuredTime,
                               const Eigen::VectorXd& measured);

}  // namespace longjump::experiments
