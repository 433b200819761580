#pragma once
// The paper's long-jump OCP composed from an experiment (sections "Optimal Control Problem
// Formulation" and "Dynamics Reconstruction"): the experiment's phase sequence becomes OCP
// phases (flight, single contact) joined by touchdown impact maps (eq.
// modelingDiscontinuity) or continuity at lift-off; the constraints switched on in the file
// become path constraints at named nodes; the tracking objective (eq. objectiveLSQ) and the
// control regularisation become least-squares terms; the RSP's spring parameters are OCP
// parameters entering the dynamics with exact derivatives. Phase durations are free around
// the reference's contact events.
#include <memory>
#include <string>
#include <vector>

#include "experiments/experiment.hpp"
#include "experiments/phase_dynamics.hpp"
#include "experiments/reference_motion.hpp"
#include "model/model.hpp"
#include "ocp/iterate.hpp"
#include "ocp/problem.hpp"

namespace longjump::experiments {

/// One OCP phase (a flight or a contact) and where it sits in the experiment and reference.
struct ComposedPhase {
  std::string name;  ///< the experiment's phase name
  PhaseKind kind = PhaseKind::Flight;
  std::string point;        ///< contact point ("" in flight)
  double rollRadius_m = 0;  ///< > 0: a rolling forefoot on the point (its touchdown too)
  int specIndex = 0;        ///< index into ExperimentSpec::phases
  double refStart_s = 0;    ///< the reference's phase boundaries (events)
  double refEnd_s = 0;
  int contactIndex = -1;  ///< index into ReferenceMotion::contacts (contact phases)
  /// The touchdown into this phase ("" when continuity: lift-off, or the first phase).
  std::string touchdownPoint;
  std::shared_ptr<const LongJumpPhaseDynamics> dynamics;
};

struct LongJumpOcp {
  ocp::Problem problem;
  std::vector<ComposedPhase> phases;
  /// Tracking weight per DOF (sqrt(tracking weight) / scale; the residual's factor).
  Eigen::VectorXd trackingWeights;
  /// Nodes of each phase that the tracking term covers (every node once: a phase's first node
  /// is its predecessor's last).
  std::vector<std::vector<int>> trackedNodes;
  /// Index of the RSP spring parameters (k, d, theta0) in problem.parameters (-1: none).
  int springParameterOffset = -1;
  /// The parameters' initial values (the experiment's values, else the subject's).
  Eigen::VectorXd parameterGuess;

  /// The model's RSP spring (it must have one) with the OCP's spring parameters taken from
  /// `parameters` (a guess's or a solution's) where they are estimated.
  PassiveSpringDamper rspSpring(const Model& model, const Eigen::VectorXd& parameters) const;
};

/// The name of the path constraint that holds the torque states' bounds between the nodes.
inline constexpr const char* kTorqueBoundsBetweenNodes = "torque_bounds_between_nodes";

/// The torque states within the phase's state bounds (scaled as the states) at
/// `interiorPoints` points inside every interval (constraints.interior_points; at the nodes
/// the state bounds hold them already).
ocp::PathConstraint torqueBoundsBetweenNodes(const StateLayout& layout, const ocp::Phase& phase,
                                             int interiorPoints);

/// Composes the OCP. Throws InputError(spec.source, key, ...) where the experiment and the
/// reference disagree (fewer contact events than contact phases, a contact phase whose foot
/// is not the reference's, a window that does not hold the phases).
LongJumpOcp composeLongJumpOcp(const ExperimentSpec& spec, const Model& model,
                               const std::shared_ptr<const ReferenceMotion>& reference);

/// The initial guess from the reference: q and its spline derivative at the node times, tau
/// from the reference's torques (or zero), u = dtau/dt from their differences, the
/// reference's phase durations (clamped into the bounds) and the parameters' values.
ocp::Iterate guessFromReference(const LongJumpOcp& ocp, const ReferenceMotion& reference);

}  // namespace longjump::experiments
