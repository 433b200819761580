#pragma once
// The reference motion of a reconstruction experiment (paper, "Dynamics Reconstruction":
// the measured coordinates the OCP tracks), loaded from any of the three sources an
// experiment file may name (ReferenceSpec):
//  - a prepared motion CSV (docs/io.md "Motion CSV"; its `.json` summary beside it, as
//    `longjump ik` writes it, supplies the force-plate contacts);
//  - a C3D recording: `longjump ik` runs first with the file's settings, and its summary is
//    kept (ReferenceMotion::summary) for the results folder;
//  - an OpenSim IK .mot/.sto of a gait2392- or Rajagopal-style model, mapped to our DOFs
//    by a coordinate map data file (data/coordinate_maps/NAME.toml).
// Sources, map format and event rules: docs/reference_motions.md.
// Contact events come from the force plates where the summary has them, else from the foot
// kinematics (a point low and slow). Measured GRF tables are loaded for the comparison after
// the solve; the OCP never sees them.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/spline.hpp"
#include "experiments/experiment.hpp"
#include "io/table.hpp"

namespace longjump {

class Model;

namespace experiments {

/// One ground contact of the reference: which point touched and when.
struct ContactEvent {
  std::string point;  ///< the model point in contact ("toe_r", "heel_l", "rsp_tip", ...)
  std::string side;   ///< "right" / "left"
  double start_s = 0;
  double end_s = 0;
  std::string source;  ///< "force plate 2", "kinematics (toe_r below 0.04 m)"
};

struct ReferenceMotion {
  std::string source;  ///< the file read (for messages and the summary)
  /// Frames (rows) of the model's coordinates in model DOF order, over at least the
  /// experiment's window (all frames of the file are kept).
  Eigen::VectorXd time;
  Eigen::MatrixXd q;  ///< frames x nq
  /// Not-a-knot cubic splines of q (for node values and their derivatives).
  CubicSplineSet spline;
  /// Joint torques for the initial guess (frames x nact, actuator order) when
  /// reference.torques is given; its own time base.
  Eigen::VectorXd torqueTime;
  Eigen::MatrixXd torques;
  /// Contacts that overlap the window, in time order.
  std::vector<ContactEvent> contacts;
  /// reference.measuredGrf, loaded: `time`, `force_x/y/z`, `cop_x/y/z`, ... per contact.
  std::vector<Table> measuredGrf;
  /// The ik summary (C3D source) or the prepared motion's summary JSON; null if none.
  nlohmann::json summary;
  /// What was assumed or mapped (e.g. "pelvis_ty has no counterpart: held at 0").
  std::vector<std::string> notes;
};

/// Loads the reference named in `spec` for `model`. Relative paths are resolved against
/// `projectRoot`. A C3D source runs ik and writes its outputs into `workDir` (the results
/// folder being made). Throws InputError naming the file and what is wrong (a missing DOF,
/// a window outside the recording, no contact found for the events asked, ...).
ReferenceMotion loadReferenceMotion(const ReferenceSpec& spec, const Model& model,
                                    const std::filesystem::path& projectRoot,
                                    const std::filesystem::path& workDir);

/// Contacts found from the kinematics: each of `points` is in contact while its height is
/// below spec.contactHeight_m and its speed below spec.contactSpeed_m_s (runs shorter than
/// 20 ms are dropped; a side's first metatarsal head and heel merge into one contact).
std::vector<ContactEvent> detectContacts(const Model& model, const Eigen::VectorXd& time,
                                         const Eigen::MatrixXd& q, const ReferenceSpec& spec,
                                         const std::vector<std::string>& points);

/// "right" / "left" for a model point: its name's _r/_l suffix, else its segment's, else (the
/// RSP's segments) the prosthesis' side from the subject; "" when none says.
std::string sideOfPoint(const Model& model, const std::string& point);

/// A coordinate map from an OpenSim model's coordinates to ours: for each of our DOFs the
/// source coordinate, a sign, an offset (rad or m, added after the sign) and whether the
/// source is in degrees (the .mot's inDegrees decides when absent).
struct CoordinateMapEntry {
  std::string dof;     ///< ours
  std::string source;  ///< the .mot column; "" = held at `offset`
  double sign = 1;
  double offset = 0;
  /// Whether the source column is in degrees (rotational DOFs only); absent: the storage
  /// header's inDegrees.
  std::optional<bool> inDegrees;
  /// Why the entry is what it is, when it is approximate or held (copied into
  /// ReferenceMotion::notes); "" = exact.
  std::string note;
};
struct CoordinateMap {
  std::string name;  ///< "gait2392", "rajagopal2016"
  std::string description;
  std::vector<CoordinateMapEntry> entries;
};
/// Reads a map file (docs/reference_motions.md, "Coordinate maps"), strictly: unknown,
/// missing or mistyped keys, a DOF listed twice or a sign other than +1/-1 are InputError.
CoordinateMap readCoordinateMap(const std::filesystem::path& file);

/// The map a .mot/.sto is read with: `spec.coordinateMap` (a name in
/// data/coordinate_maps/ or a path relative to `projectRoot`), else the map of
/// data/coordinate_maps/ with the most source columns of which the file has all
/// (InputError listing the maps and what each lacks when none fits).
std::filesystem::path findCoordinateMap(const std::string& nameOrPath,
                                        const std::vector<std::string>& columns,
                                        const std::filesystem::path& projectRoot,
                                        const std::string& motionFile);

/// The contact point of a foot reported by a force plate ("right"/"left", or
/// "foot_r"/"foot_l"): toe_<s>, or rsp_tip on the prosthesis' side.
std::string contactPointOfFoot(const Model& model, const std::string& foot);

}  // namespace experiments
}  // namespace longjump
