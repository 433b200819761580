#pragma once
// A named experiment (experiments/NAME.toml): everything the runner needs to compose the
// long-jump OCP of the paper (sections "Optimal Control Problem Formulation" and "Dynamics
// Reconstruction") and solve it: subject, model variant, the phase sequence, the reference
// motion, objective weights, the constraints switched on, the RSP parameters, the initial
// guess and the solver options. Points, DOFs and phases are named, never indexed.
//
// Reading is strict (common/toml_reader.hpp): an unknown, missing or mistyped key, or an
// inconsistent setting, is an InputError naming the file, the dotted key and what was
// expected. `--set key=value` overrides are applied to the TOML document before it is read,
// so they are validated the same way. writeExperiment writes the resolved experiment
// (every default filled in), which reads back to an equal ExperimentSpec.
// File format: docs/experiments.md.
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/integrator_method.hpp"
#include "dynamics/phase_sequence.hpp"

namespace longjump {

class Model;

namespace experiments {

/// A closed interval [lower, upper]; lower <= upper is checked on reading.
struct Interval {
  double lower = 0;
  double upper = 0;
};

/// One [[phases]] entry. A touchdown is an instant: it has no intervals and no duration.
struct ExperimentPhase {
  std::string name;  ///< unique; default "<kind><k>" (flight1, touchdown1, contact1, ...)
  PhaseKind kind = PhaseKind::Flight;
  std::string point;  ///< the contact point of a touchdown or contact ("" in flight)
  /// Contact phases: 0 = a point contact; > 0 = a rolling forefoot of this radius on the
  /// point (ContactPoint; the touchdown before the contact rolls alike). Key roll_radius_m.
  double rollRadius_m = 0;
  int intervals = 6;  ///< shooting intervals (flight, contact), 1..200
  /// Duration bounds in s. When absent, the runner takes the reference's duration of this
  /// phase (from its contact events) times durationFactor.
  std::optional<Interval> duration_s;
  /// Relative to the reference's duration; unused (and not written) when duration_s is set.
  Interval durationFactor{0.6, 1.4};
};

/// Where the reference motion comes from (experiments/reference_motion.hpp loads it).
struct ReferenceSpec {
  /// A prepared motion CSV (docs/io.md "Motion CSV"), a C3D recording (ik runs first) or an
  /// OpenSim IK .mot/.sto (mapped by coordinateMap). Paths relative to the project root.
  std::string motion;
  std::string format = "auto";  ///< "auto" (by extension), "csv", "c3d", "mot"
  /// The time window the experiment covers (s, in the reference's time).
  double start_s = 0;
  double end_s = 0;
  /// Optional joint torques for the initial guess (a `longjump id` output); "" = none.
  std::string torques;
  /// Measured ground reaction per contact (contact<k>_grf.csv), compared with the model's
  /// after the solve, never used by the OCP. In the order of the contact phases.
  std::vector<std::string> measuredGrf;
  /// How contact events are found: "auto" (force plates in the motion's summary JSON when
  /// there, else kinematics), "plates", "kinematics".
  std::string events = "auto";
  /// Kinematic events: a point is in contact while its height is below this (m) and its
  /// speed below contactSpeed_m_s.
  double contactHeight_m = 0.04;
  double contactSpeed_m_s = 1.5;
  // --- C3D only: the `longjump ik` settings
  std::string staticTrial;       ///< "" = none
  double markerLowpass_hz = 15;  ///< 0 = none
  std::string markers;           ///< marker set file; "" = the subject's default
  // --- .mot only
  std::string coordinateMap;  ///< data/coordinate_maps/NAME.toml; "" = by the file's columns
  /// Where the reference is a stand-in, not a recording: what it is and where it comes from
  /// (summary.json "stand_in", every figure's title). "" = a recording, or a prepared motion
  /// whose summary JSON says so itself (docs/stand_ins.md).
  std::string standIn;
  /// A stand-in's summary JSON (`longjump stand-in`) whose characteristics the summary shows
  /// beside the reconstruction's; "" = the motion's own summary JSON where it has them.
  std::string standInSummary;
};

/// Objective weights (paper eq. objectiveLSQ): sum over nodes of
/// sum_dof ((q - q_ref) / scale_dof)^2 * trackingWeight / 2 + controlWeight * ||u||^2.
struct ObjectiveSpec {
  double trackingWeight = 1.0;
  /// The diagonal weight balancing metres and radians: a deviation of translationScale_m
  /// weighs as much as one of rotationScale_rad.
  double translationScale_m = 0.01;
  double rotationScale_rad = 0.0175;
  /// Per-DOF overrides of the scale (dof name -> rad or m); a DOF not listed uses the above.
  std::map<std::string, double> dofScale;
  double controlWeight = 1e-8;  ///< gamma_u, on u = dtau/dt in N m/s
};

struct ConstraintSpec {
  bool touchdownHeight = true;    ///< contact point at z = 0 at the end of a flight
  bool touchdownVelocity = true;  ///< its vertical velocity <= 0 there
  bool grfNonNegative = true;     ///< F_z >= 0 at every contact node
  bool liftoffZeroForce = true;   ///< F_z = 0 at the end of every contact
  /// The last phase ends at reference.end_s: the tracking term alone does not fix the total
  /// time (a motion that stops early tracks just as well), so free durations drift to a bound.
  bool endAtWindow = true;
  /// Points held above the ground (z >= 0) at every node of every phase in which they are
  /// not the contact point. Empty: every foot point, heel, RSP tip and hand of the model.
  std::vector<std::string> aboveGround;
  bool takeoffBehindBoard = false;  ///< take-off contact point x <= boardX_m
  double boardX_m = 0;
  /// Generous constant torque bounds for reconstructions (N m, symmetric), per node.
  double torqueLimit_Nm = 1500;
  /// Bounds on u = dtau/dt (N m/s, symmetric).
  double torqueRateLimit_Nm_per_s = 1e5;
  /// Speed bounds (symmetric) of rotational and translational coordinates. Not widened to the
  /// reference's: an IK reference's speeds are partly differentiated noise.
  double speedLimit_rad_per_s = 50;
  double speedLimit_m_per_s = 20;
  /// In a contact on the RSP, its deflection q - theta0 stays at or above this (rad): the
  /// ground pushes the blade's tip, so a blade in contact is compressed, not stretched. The
  /// contact force is bounded at the nodes only; without this a reconstruction can hide a
  /// bounce of the blade between two nodes at F_z = 0 (F_z -546 N between them in
  /// reconstruct-amputee-2d). The deflection, a slow state, shows such a bounce at a node.
  /// NaN (absent): no bound.
  double rspContactMinDeflection_rad = std::numeric_limits<double>::quiet_NaN();
  /// Friction coefficient mu of the friction pyramid |F_h| <= mu F_z at every contact node but
  /// a lift-off's last (where F_z = 0). NaN (absent): none, the contact point pinned.
  double frictionCoefficient = std::numeric_limits<double>::quiet_NaN();
  /// F_z >= 0 and the friction pyramid in contact, and the torque bounds (the constant ones
  /// and a synthesis' muscle limits), also at this many equally spaced points inside every
  /// shooting interval, with the state the interval's integration reaches there
  /// (ocp::PathConstraint::interiorPoints). At the nodes alone a bound active at two nodes
  /// can be crossed between them: F_z -53 N before a lift-off and a knee torque of 1507 N m
  /// against 1500 in reconstruct-amputee-2d.
  int interiorPoints = 0;
};

/// An OCP parameter of the dynamics: the RSP ankle's stiffness k (N m/rad), damping d
/// (N m s/rad) or rest angle theta0 (rad), paper eq. springDamper.
struct ParameterSpec {
  double value = 0;  ///< the fixed value, or the initial guess when estimated
  bool estimate = false;
  Interval bounds{0, 0};  ///< used when estimated
};

/// A bound on the distance between two points at the landing (the synthesis' landing posture).
struct LandingDistance {
  std::string a, b;
  double max_m = 0;
};

/// The motion synthesis (paper eq. objectiveOCP, section "Motion Synthesis"): the longest jump
/// the athlete's torque limits allow, from a committed reconstruction. docs/experiments.md,
/// "Synthesis".
struct SynthesisSpec {
  /// The reconstruction's results folder: the initial guess, the bounds (below) and the RSP's
  /// spring parameters (its estimate, fixed here). Relative to the project root.
  std::string from;
  /// The jumping distance p_d lies behind the x of each of these points at the landing (the
  /// rear heel: "heel_r", "heel_l"; with a BKA "heel_l").
  std::vector<std::string> distancePoints;
  /// These points touch the ground (z = 0) at the end of the last flight.
  std::vector<std::string> landingPoints;
  /// Bounds on the landing posture: |a - b| <= max_m at the last node.
  std::vector<LandingDistance> landingDistances;
  double distanceWeight = 1.0;  ///< weight of -p_d (per m)
  /// Weight of the integral of the head's squared absolute angle (per rad^2 s).
  double headWeight = 1.0;
  std::string headSegment = "head";
  /// Rotational coordinates stay within the reconstruction's range widened by this (rad);
  /// translations keep the model's bounds.
  double angleMargin_rad = 0.35;
  /// |qdot| <= this factor times the reconstruction's largest |qdot| of the coordinate, at
  /// least minSpeed (rad/s or m/s), at most constraints.speed_limit_*.
  double speedFactor = 1.5;
  double minSpeed = 3.0;
  /// Phase durations relative to the reconstruction's.
  Interval durationFactor{0.7, 1.3};
  /// |tau| <= this factor times the reconstruction's largest |tau| of the actuator (0: no such
  /// bound, the constant constraints.torque_limit_Nm only). The torque muscles fitted to a
  /// reconstruction absorb what it demanded, at every posture and speed; this keeps the
  /// synthesis' peaks to what the athlete was seen to produce.
  double torqueFactor = 0;
  /// The approach starts in flight, so nothing but bounds limits its speed: every
  /// coordinate's velocity at the first node stays within this (m/s or rad/s) of the
  /// reconstruction's (negative: no such bound, the speed bounds only).
  double initialSpeedMargin_m_per_s = -1;
  /// The base's translational velocities (the pelvis' x and z in 2d+) at every node within
  /// the range the reconstruction's nodes span, widened by this (m/s), instead of
  /// speed_factor times its largest magnitude (negative: speed_factor). A sprinter at the
  /// board runs at the speed the approach built up: with speed_factor's 1.2 a synthesis sped
  /// the pelvis from 10.0 to 11.9 m/s within the last two steps.
  double baseSpeedMargin_m_per_s = -1;
  /// The base's height (its vertical translation, pelvis_tz) at every node of a phase within
  /// the range the reconstruction's nodes of that phase span, widened by this (m) (negative:
  /// the model's range). A synthesis otherwise lands sitting (the pelvis at the ground, the
  /// legs straight ahead), and with one range for the whole motion it ran crouched.
  double baseHeightMargin_m = -1;
  /// The centre of mass' horizontal velocity at every node no more than the reconstruction's
  /// largest plus this (m/s) (negative: no such bound): the athlete's sprint capacity, which
  /// the torque muscles of a two-step window do not model. Without it, muscles fitted to a
  /// reconstruction accelerate the body in every contact (BENCHMARKS.md, "Synthesis trials").
  double comSpeedMargin_m_per_s = -1;
  /// The centre of mass' vertical velocity at the last lift-off at most this (m/s; negative:
  /// no such bound): holds the take-off to the vertical velocities real long jumpers reach
  /// where the muscles fitted to a stand-in's reconstruction would exceed them.
  double takeoffVerticalSpeedMax_m_per_s = -1;
  /// The rotational coordinates also within the model's anatomical ranges (DofInfo::lower,
  /// upper), whatever the reconstruction reached: a prediction holds the joints where a body
  /// can take them (the stand-in reconstruction with BKA straightens its residual knee to
  /// -60 deg in the blade's contacts).
  bool anatomicalRanges = false;
  /// The torque muscles' limits at every node (the subject's MuscleSet: defaults and its
  /// fitted file musclemodels/fitted/SUBJECT.toml where there is one).
  bool torqueLimits = true;
};

struct GuessSpec {
  /// "reference" (q and its spline derivatives, torques from reference.torques or zero), or a
  /// result folder (results/NAME, or any folder with an iterate.json).
  std::string from = "reference";
};

struct SolverSpec {
  /// "gauss-newton-bfgs" (Gauss-Newton, then a structured BFGS of the constraints' curvature
  /// near feasibility), "gauss-newton" (the least-squares blocks alone: constrained
  /// Gauss-Newton), "block-bfgs" (ocp::BlockUpdate) or "limited-memory" (Ipopt's L-BFGS);
  /// docs/ocp.md, "Constrained Gauss-Newton".
  std::string hessian = "gauss-newton-bfgs";
  int maxIterations = 500;
  double tolerance = 1e-6;
  double acceptableTolerance = 1e-4;
  double acceptableObjectiveChange = 0;  ///< relative; 0 = not asked
  int threads = 2;
  IntegratorMethod integrator = IntegratorMethod::Bdf;
  double relativeTolerance = 1e-8;
  std::string controls = "linear";  ///< "linear" or "constant" (piecewise)
  /// Ipopt's barrier parameter update (its mu_strategy): "monotone" (Fiacco-McCormick, mu
  /// lowered once a barrier problem is solved) or "adaptive" (mu from the complementarity at
  /// every iteration, Nocedal, Waechter & Waltz 2009).
  std::string barrier = "monotone";
  /// Restarts of the block BFGS on a feasible stall of the objective (ocp::SolverOptions::
  /// maxStallRestarts; -1: no limit).
  int stallRestarts = -1;
  bool stopAtStall = false;  ///< solver.stop_at_stall (ocp::SolverOptions::stopAtStall)
  /// [solver.ipopt]: Ipopt options by Ipopt's own names, passed as they are after the
  /// project's (so they win); Ipopt itself rejects an unknown name or a bad value.
  std::map<std::string, std::string> ipoptStrings;
  std::map<std::string, double> ipoptNumbers;
  std::map<std::string, int> ipoptIntegers;
  int checkpointEvery = 5;  ///< iterations between saved iterates
};

/// One `--set key=value`: a dotted key ("solver.max_iterations", "phases.3.intervals",
/// "reference.end_s") and its text.
struct Override {
  std::string key;
  std::string value;
};

struct ExperimentSpec {
  std::string name;  ///< the file's stem
  std::string description;
  std::string subject;                  ///< subjects/NAME.toml
  std::string variant;                  ///< "3d" or "2d+"
  std::string kind = "reconstruction";  ///< "reconstruction" or "synthesis"
  ReferenceSpec reference;
  std::vector<ExperimentPhase> phases;
  ObjectiveSpec objective;
  ConstraintSpec constraints;
  /// "rsp_stiffness", "rsp_damping", "rsp_rest_angle"; only for a model with an RSP. A
  /// parameter not listed keeps the subject's value, fixed.
  std::map<std::string, ParameterSpec> parameters;
  GuessSpec guess;
  SolverSpec solver;
  SynthesisSpec synthesis;  ///< kind = "synthesis" only
  /// The TOML file it was read from (the `source` given to parseExperiment; "" when built
  /// in code).
  std::filesystem::path source;
  /// The --set overrides applied when reading, in order (already in the fields above; kept
  /// so that checkAgainstModel and the results can say where a value came from). Not written
  /// by formatExperiment.
  std::vector<Override> overrides;
};

/// Splits "key=value" at the first '='; InputError("--set", text, ...) without '=' or with
/// an empty key. Keys are 1-based for [[phases]] ("phases.1.point" is the first phase), as
/// in every message of the reader. Value rules: docs/experiments.md "Overrides (--set)".
Override parseOverride(const std::string& text);

/// Reads and checks an experiment file, after applying the overrides (in order). Throws
/// InputError(file or "--set", dotted key, what was expected).
ExperimentSpec readExperiment(const std::filesystem::path& file,
                              const std::vector<Override>& overrides = {});
/// The same from text (tests); `source` names it in messages, `name` is the experiment's.
ExperimentSpec parseExperiment(const std::string& text, const std::string& source,
                               const std::string& name,
                               const std::vector<Override>& overrides = {});
/// Checks what needs the model: every point exists, every DOF named in objective.dofScale
/// exists, RSP parameters only for a model with an RSP. InputError(source, key, ...).
void checkAgainstModel(const ExperimentSpec& spec, const Model& model);

/// Where `key` got its value, for a message about it: the `--set` that set it (or a table
/// holding it), else the experiment file.
std::string sourceOf(const ExperimentSpec& spec, const std::string& key);

/// The resolved experiment as TOML (every default filled in); reads back equal.
std::string formatExperiment(const ExperimentSpec& spec);
void writeExperiment(const std::filesystem::path& file, const ExperimentSpec& spec);

/// experiments/*.toml under `dir`: name and description, sorted by name. A file that does
/// not read is listed with its error as the description.
struct ExperimentListing {
  std::string name;
  std::string description;
  bool valid = true;
};
std::vector<ExperimentListing> listExperiments(const std::filesystem::path& dir);

/// experiments/NAME.toml under the project root, or NAME itself if it is a path to a file;
/// InputError listing the known names (and the closest) otherwise.
std::filesystem::path findExperiment(const std::string& nameOrPath,
                                     const std::filesystem::path& projectRoot);

}  // namespace experiments
}  // namespace longjump
