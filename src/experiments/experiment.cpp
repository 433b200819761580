#include "experiments/experiment.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <system_error>

#include "common/error.hpp"
#include "common/read_file.hpp"
#include "common/strings.hpp"
#include "common/toml_reader.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "model/model.hpp"

namespace fs = std::filesystem;

namespace longjump {
namespace experiments {

namespace {

const std::vector<std::string> kParameterNames = {"rsp_stiffness", "rsp_damping", "rsp_rest_angle"};
const Interval kDefaultDurationFactor = ExperimentPhase{}.durationFactor;
const int kDefaultIntervals = ExperimentPhase{}.intervals;

std::string formatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string inQuotes(const std::string& s) { return "\"" + s + "\""; }

// ---------------------------------------------------------------- keys and messages

// TomlTable names array-of-table elements "phases[0]"; users count phases from 1 and write
// them "phases.1" in --set, so every message says "phases.1" too.
std::string userKey(const std::string& field) {
  const std::string head = "phases[";
  if (field.rfind(head, 0) != 0) return field;
  const size_t close = field.find(']', head.size());
  if (close == std::string::npos) return field;
  const std::string digits = field.substr(head.size(), close - head.size());
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return field;
  return "phases." + std::to_string(std::stoul(digits) + 1) + field.substr(close + 1);
}

std::string overrideText(const Override& o) { return "--set " + o.key + "=" + o.value; }

// The --set that gave `key` (or a table holding it) its value, or created `key` (a table on
// the way to the key it set: "refrence" for refrence.end_s=2); "" if the file did.
std::string overrideSourceOf(const std::vector<Override>& overrides, const std::string& key,
                             const std::map<std::string, std::string>& created = {}) {
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
    if (key == it->key || key.rfind(it->key + ".", 0) == 0) return overrideText(*it);
  if (auto it = created.find(key); it != created.end()) return it->second;
  return "";
}

}  // namespace

std::string sourceOf(const ExperimentSpec& spec, const std::string& key) {
  std::string s = overrideSourceOf(spec.overrides, key);
  return s.empty() ? spec.source.string() : s;
}

namespace {

// The reader's message without its "source: field: " prefix.
std::string bareMessage(const InputError& e) {
  std::string prefix;
  if (!e.source().empty()) prefix += e.source() + ": ";
  if (!e.field().empty()) prefix += e.field() + ": ";
  const std::string what = e.what();
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

// ---------------------------------------------------------------- typed reading

struct Range {
  double lo, hi;
  bool loOpen, hiOpen;
  const char* text;  // "a duration in s, > 0 and <= 10"
  bool contains(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  }
};
const Range kDuration{0, 10, true, false, "a duration in s, > 0 and <= 10"};
const Range kFactor{0, kMaxInputMagnitude, true, false, "a factor > 0"};
const Range kWeight{0, kMaxInputMagnitude, false, false, "a weight >= 0"};
const Range kScaleM{0, kMaxInputMagnitude, true, false, "a scale in m, > 0"};
const Range kScaleRad{0, kMaxInputMagnitude, true, false, "a scale in rad, > 0"};
const Range kDofScale{0, kMaxInputMagnitude, true, false, "a scale (rad or m), > 0"};
const Range kTolerance{0, 1, true, true, "a tolerance in (0, 1)"};
const Range kAcceptableTolerance{0, 1e3, true, false, "a tolerance in (0, 1000]"};
const Range kObjectiveChange{0, 1, false, false, "a relative change in [0, 1] (0: not asked)"};
const Range kContactHeight{0, 0.5, true, false, "a height in m, > 0 and <= 0.5"};
const Range kContactSpeed{0, 20, true, false, "a speed in m/s, > 0 and <= 20"};
const Range kLowpass{0, 500, false, false, "a cutoff in Hz from 0 (none) to 500"};
const Range kTorqueLimit{0, kMaxInputMagnitude, true, false, "a torque in N m, > 0"};
const Range kTorqueRateLimit{0, kMaxInputMagnitude, true, false, "a torque rate in N m/s, > 0"};
const Range kSpeedLimit{0, 1e4, true, false, "a speed in rad/s or m/s, > 0 and at most 1e4"};
const Range kAny{-kMaxInputMagnitude, kMaxInputMagnitude, false, false, "a number"};
// The subject file's ranges for the prosthesis (model/subject.cpp).
const Range kDistance{0, 10, true, false, "a distance in m, > 0 and <= 10"};
const Range kSpeedMargin{0, kMaxInputMagnitude, false, false,
                         "a speed margin in m/s or rad/s, >= 0"};
const Range kMargin{0, 3.2, false, false, "an angle in rad from 0 to 3.2"};
const Range kHeightMargin{0, 10, false, false, "a height margin in m from 0 to 10"};
const Range kStiffness{1, 1e6, false, false, "a stiffness in N m/rad from 1 to 1e6"};
const Range kDamping{0, 1e4, false, false, "a damping in N m s/rad from 0 to 1e4"};
const Range kRestAngle{-1, 1, false, false, "an angle in rad from -1 to 1"};

double readNumber(const TomlTable& t, const std::string& key, const Range& r) {
  const double v = t.number(key);
  if (!r.contains(v)) t.fail(key, std::string("expected ") + r.text + ", got " + formatNumber(v));
  return v;
}

double numberOr(const TomlTable& t, const std::string& key, const Range& r, double fallback) {
  return t.has(key) ? readNumber(t, key, r) : fallback;
}

int readInt(const TomlTable& t, const std::string& key, int lo, int hi) {
  const double v = t.number(key);
  if (v != std::floor(v) || v < lo || v > hi)
    t.fail(key, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                    ", got " + formatNumber(v));
  return static_cast<int>(v);
}

int intOr(const TomlTable& t, const std::string& key, int lo, int hi, int fallback) {
  return t.has(key) ? readInt(t, key, lo, hi) : fallback;
}

std::string stringOr(const TomlTable& t, const std::string& key, const std::string& fallback) {
  return t.optionalString(key).value_or(fallback);
}

std::string nonEmptyString(const TomlTable& t, const std::string& key) {
  std::string s = t.string(key);
  if (s.empty()) t.fail(key, "expected a non-empty string");
  return s;
}

std::string choiceOr(const TomlTable& t, const std::string& key,
                     const std::vector<std::string>& allowed, const std::string& fallback) {
  return t.has(key) ? t.choice(key, allowed) : fallback;
}

bool booleanOr(const TomlTable& t, const std::string& key, bool fallback) {
  return t.optionalBoolean(key).value_or(fallback);
}

Interval readInterval(const TomlTable& t, const std::string& key, const Range& r) {
  const std::vector<double> v = t.numbers(key);
  if (v.size() != 2)
    t.fail(key, "expected [lower, upper] (2 numbers), got " + std::to_string(v.size()));
  for (double x : v)
    if (!r.contains(x))
      t.fail(key,
             std::string("expected [lower, upper], each ") + r.text + ", got " + formatNumber(x));
  if (v[0] > v[1])
    t.fail(key,
           "expected lower <= upper, got [" + formatNumber(v[0]) + ", " + formatNumber(v[1]) + "]");
  return {v[0], v[1]};
}

// ---------------------------------------------------------------- sections

ReferenceSpec readReference(const TomlTable& t) {
  ReferenceSpec r;
  r.motion = nonEmptyString(t, "motion");
  r.format = choiceOr(t, "format", {"auto", "csv", "c3d", "mot"}, r.format);
  r.start_s = readNumber(t, "start_s", kAny);
  r.end_s = readNumber(t, "end_s", kAny);
  if (!(r.end_s > r.start_s))
    t.fail("end_s", "expected a time after start_s = " + formatNumber(r.start_s) + " s, got " +
                        formatNumber(r.end_s));
  r.torques = stringOr(t, "torques", r.torques);
  if (t.has("measured_grf")) r.measuredGrf = t.strings("measured_grf");
  r.events = choiceOr(t, "events", {"auto", "plates", "recording", "kinematics"}, r.events);
  r.contactHeight_m = numberOr(t, "contact_height_m", kContactHeight, r.contactHeight_m);
  r.contactSpeed_m_s = numberOr(t, "contact_speed_m_s", kContactSpeed, r.contactSpeed_m_s);
  r.staticTrial = stringOr(t, "static_trial", r.staticTrial);
  r.markerLowpass_hz = numberOr(t, "marker_lowpass_hz", kLowpass, r.markerLowpass_hz);
  r.markers = stringOr(t, "markers", r.markers);
  r.coordinateMap = stringOr(t, "coordinate_map", r.coordinateMap);
  r.standIn = stringOr(t, "stand_in", r.standIn);
  r.standInSummary = stringOr(t, "stand_in_summary", r.standInSummary);

  // Settings of one source named for another are a mistake, not something to ignore.
  std::string format = r.format;
  if (format == "auto") {
    std::string ext = fs::path(r.motion).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    format = ext == ".csv"                    ? "csv"
             : ext == ".c3d"                  ? "c3d"
             : ext == ".mot" || ext == ".sto" ? "mot"
                                              : "";
  }
  if (!format.empty()) {
    const std::string what = "the reference is a " + format + " file (" + r.motion + ")";
    if (format != "c3d" && !r.staticTrial.empty())
      t.fail("static_trial", "only for a C3D reference; " + what);
    if (format != "c3d" && !r.markers.empty())
      t.fail("markers", "only for a C3D reference; " + what);
    if (format != "mot" && !r.coordinateMap.empty())
      t.fail("coordinate_map", "only for an OpenSim .mot/.sto reference; " + what);
  }
  t.rejectUnknownKeys();
  return r;
}

struct PhaseDefaults {
  int intervals = kDefaultIntervals;
  Interval durationFactor = kDefaultDurationFactor;
};

PhaseDefaults readPhaseDefaults(const TomlTable& t) {
  PhaseDefaults d;
  d.intervals = intOr(t, "intervals", 1, 200, d.intervals);
  if (t.has("duration_factor")) d.durationFactor = readInterval(t, "duration_factor", kFactor);
  t.rejectUnknownKeys();
  return d;
}

bool isNameCharacter(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}

ExperimentPhase readPhase(const TomlTable& t, const PhaseDefaults& defaults,
                          std::map<PhaseKind, int>& counts) {
  ExperimentPhase p;
  const std::string kind = t.choice("kind", {"flight", "touchdown", "contact"});
  p.kind = kind == "flight"      ? PhaseKind::Flight
           : kind == "touchdown" ? PhaseKind::Touchdown
                                 : PhaseKind::Contact;
  const int k = ++counts[p.kind];
  if (t.has("name")) {
    p.name = t.string("name");
    if (p.name.empty() || !std::all_of(p.name.begin(), p.name.end(), isNameCharacter))
      t.fail("name", "expected a name of letters, digits, '_' and '-', got " + inQuotes(p.name));
  } else {
    p.name = kind + std::to_string(k);
  }
  if (p.kind == PhaseKind::Flight) {
    if (t.has("point"))
      t.fail("point", "a flight phase has no contact point (only touchdown and contact do)");
  } else {
    if (!t.has("point"))
      t.fail("point", "missing (required): the contact point of a " + kind + " phase");
    p.point = nonEmptyString(t, "point");
  }
  if (t.has("roll_radius_m")) {
    if (p.kind != PhaseKind::Contact)
      t.fail("roll_radius_m",
             p.kind == PhaseKind::Touchdown
                 ? "give roll_radius_m on the contact phase: the touchdown before it rolls alike"
                 : "a flight phase has no contact to roll");
    p.rollRadius_m =
        t.numberInRange("roll_radius_m", 0, 0.5, "a radius in [0, 0.5] m (0: a point contact)");
  }
  if (p.kind == PhaseKind::Touchdown) {
    // An instant: nothing to discretise, no duration. Its fields keep their C++ defaults.
    for (const char* key : {"intervals", "duration_s", "duration_factor"})
      if (t.has(key)) t.fail(key, "a touchdown is an instant: it takes no " + std::string(key));
  } else {
    p.intervals = intOr(t, "intervals", 1, 200, defaults.intervals);
    if (t.has("duration_s")) {
      if (t.has("duration_factor"))
        t.fail("duration_factor",
               "give duration_s (absolute bounds) or duration_factor (relative to the "
               "reference), not both");
      p.duration_s = readInterval(t, "duration_s", kDuration);
    } else {
      p.durationFactor = t.has("duration_factor") ? readInterval(t, "duration_factor", kFactor)
                                                  : defaults.durationFactor;
    }
  }
  t.rejectUnknownKeys();
  return p;
}

std::vector<ExperimentPhase> readPhases(const TomlTable& root, const PhaseDefaults& defaults) {
  std::vector<TomlTable> tables = root.tables("phases");
  if (tables.empty()) root.fail("phases", "expected at least one [[phases]] entry");
  std::vector<ExperimentPhase> phases;
  std::map<PhaseKind, int> counts;
  for (size_t i = 0; i < tables.size(); ++i) {
    ExperimentPhase p = readPhase(tables[i], defaults, counts);
    for (size_t j = 0; j < phases.size(); ++j)
      if (phases[j].name == p.name)
        tables[i].fail("name", "duplicate phase name " + inQuotes(p.name) + " (phase " +
                                   std::to_string(j + 1) + " has it" +
                                   (tables[i].has("name") ? "" : "; this is the default name") +
                                   ")");
    phases.push_back(std::move(p));
  }
  std::vector<PhaseSpec> sequence;
  for (const auto& p : phases) sequence.push_back({p.kind, p.point});
  checkPhaseSequence(sequence, root.source(), "phases");
  return phases;
}

ObjectiveSpec readObjective(const TomlTable& t) {
  ObjectiveSpec o;
  o.trackingWeight = numberOr(t, "tracking_weight", kWeight, o.trackingWeight);
  o.translationScale_m = numberOr(t, "translation_scale_m", kScaleM, o.translationScale_m);
  o.rotationScale_rad = numberOr(t, "rotation_scale_rad", kScaleRad, o.rotationScale_rad);
  o.controlWeight = numberOr(t, "control_weight", kWeight, o.controlWeight);
  if (auto scales = t.optionalTable("dof_scale")) {
    // DOF names are checked against the model in checkAgainstModel.
    for (const auto& dof : scales->keys()) o.dofScale[dof] = readNumber(*scales, dof, kDofScale);
    scales->rejectUnknownKeys();
  }
  t.rejectUnknownKeys();
  return o;
}

ConstraintSpec readConstraints(const TomlTable& t) {
  ConstraintSpec c;
  c.touchdownHeight = booleanOr(t, "touchdown_height", c.touchdownHeight);
  c.touchdownVelocity = booleanOr(t, "touchdown_velocity", c.touchdownVelocity);
  c.grfNonNegative = booleanOr(t, "grf_nonnegative", c.grfNonNegative);
  c.liftoffZeroForce = booleanOr(t, "liftoff_zero_force", c.liftoffZeroForce);
  c.endAtWindow = booleanOr(t, "end_at_window", c.endAtWindow);
  if (t.has("above_ground")) c.aboveGround = t.strings("above_ground");
  c.takeoffBehindBoard = booleanOr(t, "takeoff_behind_board", c.takeoffBehindBoard);
  c.boardX_m = numberOr(t, "board_x_m", kAny, c.boardX_m);
  c.torqueLimit_Nm = numberOr(t, "torque_limit_Nm", kTorqueLimit, c.torqueLimit_Nm);
  c.torqueRateLimit_Nm_per_s =
      numberOr(t, "torque_rate_limit_Nm_per_s", kTorqueRateLimit, c.torqueRateLimit_Nm_per_s);
  c.speedLimit_rad_per_s =
      numberOr(t, "speed_limit_rad_per_s", kSpeedLimit, c.speedLimit_rad_per_s);
  c.speedLimit_m_per_s = numberOr(t, "speed_limit_m_per_s", kSpeedLimit, c.speedLimit_m_per_s);
  if (t.has("friction_coefficient"))
    c.frictionCoefficient = readNumber(t, "friction_coefficient", kFactor);
  if (t.has("rsp_contact_min_deflection_rad"))
    c.rspContactMinDeflection_rad = readNumber(t, "rsp_contact_min_deflection_rad", kRestAngle);
  c.interiorPoints = intOr(t, "interior_points", 0, 9, c.interiorPoints);
  t.rejectUnknownKeys();
  return c;
}

const Range& parameterRange(const std::string& name) {
  return name == "rsp_stiffness" ? kStiffness : name == "rsp_damping" ? kDamping : kRestAngle;
}

ParameterSpec readParameter(const TomlTable& t, const std::string& name) {
  const Range& range = parameterRange(name);
  ParameterSpec p;
  p.value = readNumber(t, "value", range);
  p.estimate = booleanOr(t, "estimate", p.estimate);
  if (t.has("bounds"))
    p.bounds = readInterval(t, "bounds", range);
  else if (p.estimate)
    t.fail("bounds", "missing (required when estimate = true)");
  if (p.estimate && (p.value < p.bounds.lower || p.value > p.bounds.upper))
    t.fail("value", "the initial guess " + formatNumber(p.value) + " is outside bounds [" +
                        formatNumber(p.bounds.lower) + ", " + formatNumber(p.bounds.upper) + "]");
  t.rejectUnknownKeys();
  return p;
}

std::map<std::string, ParameterSpec> readParameters(const TomlTable& t) {
  std::map<std::string, ParameterSpec> out;
  for (const auto& name : t.keys()) {
    if (std::find(kParameterNames.begin(), kParameterNames.end(), name) == kParameterNames.end()) {
      const std::string suggestion = closestMatch(name, kParameterNames);
      t.fail(name, "unknown parameter (" +
                       (suggestion.empty() ? std::string()
                                           : "did you mean " + inQuotes(suggestion) + "? ") +
                       "expected one of " + join(kParameterNames) + ")");
    }
    out[name] = readParameter(t.table(name), name);
  }
  t.rejectUnknownKeys();
  return out;
}

GuessSpec readGuess(const TomlTable& t) {
  GuessSpec g;
  if (t.has("from")) g.from = nonEmptyString(t, "from");
  t.rejectUnknownKeys();
  return g;
}

SynthesisSpec readSynthesis(const TomlTable& t) {
  SynthesisSpec y;
  y.from = nonEmptyString(t, "from");
  y.distancePoints = t.strings("distance_points");
  if (y.distancePoints.empty())
    t.fail("distance_points", "expected at least one point (the landing marks, e.g. \"heel_l\")");
  y.landingPoints = t.strings("landing_points");
  if (y.landingPoints.empty())
    t.fail("landing_points", "expected at least one point (the points that land, e.g. heels)");
  for (const TomlTable& d : t.tables("landing_distance")) {
    LandingDistance l;
    l.a = nonEmptyString(d, "a");
    l.b = nonEmptyString(d, "b");
    l.max_m = readNumber(d, "max_m", kDistance);
    if (l.a == l.b) d.fail("b", "expected a point other than a (" + inQuotes(l.a) + ")");
    d.rejectUnknownKeys();
    y.landingDistances.push_back(l);
  }
  y.distanceWeight = numberOr(t, "distance_weight", kFactor, y.distanceWeight);
  y.headWeight = numberOr(t, "head_weight", kWeight, y.headWeight);
  if (t.has("head_segment")) y.headSegment = nonEmptyString(t, "head_segment");
  y.angleMargin_rad = numberOr(t, "angle_margin_rad", kMargin, y.angleMargin_rad);
  y.speedFactor = numberOr(t, "speed_factor", kFactor, y.speedFactor);
  y.minSpeed = numberOr(t, "min_speed", kSpeedLimit, y.minSpeed);
  if (t.has("duration_factor")) y.durationFactor = readInterval(t, "duration_factor", kFactor);
  y.torqueLimits = booleanOr(t, "torque_limits", y.torqueLimits);
  y.torqueFactor = numberOr(t, "torque_factor", kWeight, y.torqueFactor);
  if (t.has("initial_speed_margin_m_per_s"))
    y.initialSpeedMargin_m_per_s = readNumber(t, "initial_speed_margin_m_per_s", kSpeedMargin);
  if (t.has("base_speed_margin_m_per_s"))
    y.baseSpeedMargin_m_per_s = readNumber(t, "base_speed_margin_m_per_s", kSpeedMargin);
  if (t.has("base_height_margin_m"))
    y.baseHeightMargin_m = readNumber(t, "base_height_margin_m", kHeightMargin);
  if (t.has("com_speed_margin_m_per_s"))
    y.comSpeedMargin_m_per_s = readNumber(t, "com_speed_margin_m_per_s", kSpeedMargin);
  y.anatomicalRanges = booleanOr(t, "anatomical_ranges", y.anatomicalRanges);
  if (t.has("takeoff_vertical_speed_max_m_per_s"))
    y.takeoffVerticalSpeedMax_m_per_s =
        readNumber(t, "takeoff_vertical_speed_max_m_per_s", kSpeedMargin);
  t.rejectUnknownKeys();
  return y;
}

SolverSpec readSolver(const TomlTable& t) {
  SolverSpec s;
  s.hessian =
      choiceOr(t, "hessian", {"gauss-newton", "gauss-newton-bfgs", "block-bfgs", "limited-memory"},
               s.hessian);
  s.maxIterations = intOr(t, "max_iterations", 1, 100000, s.maxIterations);
  s.tolerance = numberOr(t, "tolerance", kTolerance, s.tolerance);
  s.acceptableTolerance =
      numberOr(t, "acceptable_tolerance", kAcceptableTolerance, s.acceptableTolerance);
  s.acceptableObjectiveChange =
      numberOr(t, "acceptable_objective_change", kObjectiveChange, s.acceptableObjectiveChange);
  if (s.acceptableTolerance < s.tolerance)
    t.fail(t.has("acceptable_tolerance") ? "acceptable_tolerance" : "tolerance",
           "expected acceptable_tolerance (" + formatNumber(s.acceptableTolerance) +
               ") >= tolerance (" + formatNumber(s.tolerance) + ")");
  s.threads = intOr(t, "threads", 1, 256, s.threads);
  s.integrator = choiceOr(t, "integrator", {"bdf", "adams"}, "bdf") == "bdf"
                     ? IntegratorMethod::Bdf
                     : IntegratorMethod::Adams;
  s.relativeTolerance = numberOr(t, "relative_tolerance", kTolerance, s.relativeTolerance);
  s.controls = choiceOr(t, "controls", {"linear", "constant"}, s.controls);
  s.barrier = choiceOr(t, "barrier", {"monotone", "adaptive"}, s.barrier);
  s.stallRestarts = intOr(t, "stall_restarts", -1, 100000, s.stallRestarts);
  s.stopAtStall = booleanOr(t, "stop_at_stall", s.stopAtStall);
  // The stop follows the objective-stall restarts of the block BFGS: without a limit on them,
  // or with another Hessian, it could never come.
  if (s.stopAtStall && s.hessian != "block-bfgs")
    t.fail(
        "stop_at_stall",
        "needs hessian = \"block-bfgs\" (its stall is what it ends at), got \"" + s.hessian + "\"");
  if (s.stopAtStall && s.stallRestarts < 0)
    t.fail("stop_at_stall",
           "needs stall_restarts >= 0 (it ends the solve at the stall after the last restart)");
  if (const auto ipopt = t.optionalTable("ipopt"))
    for (const std::string& key : ipopt->keys()) {
      const std::string type = ipopt->typeOf(key);
      if (type == "string")
        s.ipoptStrings[key] = ipopt->string(key);
      else if (type == "integer")
        s.ipoptIntegers[key] =
            readInt(*ipopt, key, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
      else if (type == "float")
        s.ipoptNumbers[key] = ipopt->number(key);
      else
        ipopt->fail(
            key,
            "expected an Ipopt option's value (a string, an integer or a number), got " + type);
    }
  s.checkpointEvery = intOr(t, "checkpoint_every", 1, 100000, s.checkpointEvery);
  t.rejectUnknownKeys();
  return s;
}

ExperimentSpec readSpec(const TomlTable& t, const std::string& name) {
  ExperimentSpec spec;
  spec.name = name;
  spec.description = t.string("description");
  spec.subject = nonEmptyString(t, "subject");
  spec.variant = t.choice("variant", {"3d", "2d+"});
  if (t.has("kind")) {
    spec.kind = t.choice("kind", {"reconstruction", "synthesis"});
  }
  spec.reference = readReference(t.table("reference"));
  PhaseDefaults defaults;
  if (auto d = t.optionalTable("phase_defaults")) defaults = readPhaseDefaults(*d);
  spec.phases = readPhases(t, defaults);
  if (auto o = t.optionalTable("objective")) spec.objective = readObjective(*o);
  if (auto c = t.optionalTable("constraints")) spec.constraints = readConstraints(*c);
  if (auto p = t.optionalTable("parameters")) spec.parameters = readParameters(*p);
  if (auto g = t.optionalTable("guess")) spec.guess = readGuess(*g);
  if (auto s = t.optionalTable("solver")) spec.solver = readSolver(*s);
  if (spec.kind == "synthesis") {
    spec.synthesis = readSynthesis(t.table("synthesis"));
  } else if (t.has("synthesis")) {
    t.fail("synthesis", "only for kind = \"synthesis\" (this experiment is a " + spec.kind + ")");
  }
  t.rejectUnknownKeys();
  return spec;
}

// ---------------------------------------------------------------- --set

std::string trimmed(const std::string& s);

std::optional<int64_t> parseInteger(const std::string& text) {
  const std::string s = trimmed(text);
  const size_t start = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (s.size() == start || s.find_first_not_of("0123456789", start) != std::string::npos)
    return std::nullopt;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), nullptr, 10);
  if (errno == ERANGE) return std::nullopt;
  return static_cast<int64_t>(v);
}

// Decimal notation only: "inf", "nan" and hexadecimal stay text.
std::optional<double> parseFloat(const std::string& text) {
  const std::string s = trimmed(text);
  if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos ||
      s.find_first_of("0123456789") == std::string::npos)
    return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

std::string trimmed(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// A value for a key the document does not have: integer, else number, else boolean, else
// a [...] array, else the text as a string.
toml::array parseArray(const std::string& text);

void insertInferred(toml::array& into, const std::string& text) {
  if (auto i = parseInteger(text))
    into.push_back(*i);
  else if (auto f = parseFloat(text))
    into.push_back(*f);
  else if (trimmed(text) == "true" || trimmed(text) == "false")
    into.push_back(trimmed(text) == "true");
  else if (text.size() >= 2 && text.front() == '[' && text.back() == ']')
    into.push_back(parseArray(text));
  else if (text.size() >= 2 && text.front() == '"' && text.back() == '"')
    into.push_back(text.substr(1, text.size() - 2));
  else
    into.push_back(text);
}

// "[0.5, 1.5]", "[\"a.csv\", \"b.csv\"]" as TOML; else comma-separated items, each typed as
// insertInferred types a value ("[a.csv, b.csv]" without quotes).
toml::array parseArray(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (toml::array* a = t["v"].as_array()) return std::move(*a);
  } catch (const toml::parse_error&) {
  }
  toml::array out;
  const std::string inner = trimmed(text.substr(1, text.size() - 2));
  if (inner.empty()) return out;
  std::stringstream items(inner);
  std::string item;
  while (std::getline(items, item, ',')) insertInferred(out, trimmed(item));
  return out;
}

bool isArrayText(const std::string& text) {
  const std::string t = trimmed(text);
  return t.size() >= 2 && t.front() == '[' && t.back() == ']';
}

// The node `text` becomes in place of `existing` (same type; a number for a number).
toml::array replacementFor(const toml::node& existing, const std::string& text,
                           const std::function<void(const std::string&)>& fail) {
  toml::array out;  // one element: the new node
  const std::string got = ", got " + inQuotes(text);
  switch (existing.type()) {
    case toml::node_type::integer:
    case toml::node_type::floating_point:
      // The reader, not the file's spelling, decides whether a number must be a count.
      if (auto i = parseInteger(text); i && existing.is_integer())
        out.push_back(*i);
      else if (auto f = parseFloat(text))
        out.push_back(*f);
      else
        fail("expected a number (as in the file)" + got);
      break;
    case toml::node_type::boolean:
      if (trimmed(text) != "true" && trimmed(text) != "false")
        fail("expected true or false (as in the file)" + got);
      out.push_back(trimmed(text) == "true");
      break;
    case toml::node_type::string:
      out.push_back(text);
      break;
    case toml::node_type::array:
      if (!isArrayText(text))
        fail("expected an array in brackets, e.g. [0.5, 1.5] (as in the file)" + got);
      out.push_back(parseArray(trimmed(text)));
      break;
    case toml::node_type::table: {
      std::vector<std::string> keys;
      for (const auto& [k, v] : *existing.as_table()) keys.emplace_back(k.str());
      fail("is a table: set one of its keys (" + join(keys) + ")");
      break;
    }
    default:
      fail(std::string("cannot set ") + tomlTypeName(existing));
  }
  return out;
}

std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::stringstream ss(key);
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (!key.empty() && key.back() == '.') parts.emplace_back();
  return parts;
}

// Applies `o` to the document; the tables it had to create are added to `created` (path ->
// the --set text).
void applyOverride(toml::table& root, const Override& o,
                   std::map<std::string, std::string>& created) {
  const std::string source = overrideText(o);
  auto fail = [&](const std::string& field, const std::string& message) {
    throw InputError(source, field, message);
  };
  const std::vector<std::string> parts = splitKey(o.key);
  for (const auto& p : parts)
    if (p.empty()) fail(o.key, "expected a dotted key (solver.max_iterations), with no empty part");

  toml::node* container = &root;
  std::string path;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    const std::string here = path.empty() ? part : path + "." + part;
    toml::node* child = nullptr;
    if (toml::table* t = container->as_table()) {
      child = t->get(part);
      if (!child) {
        // A key the file leaves out: insert it (missing tables on the way too), so that an
        // unknown key fails in the strict reader with its suggestion.
        if (last) {
          toml::array value;
          insertInferred(value, o.value);
          t->insert_or_assign(part, std::move(*value.get(0)));
          return;
        }
        child = &t->insert_or_assign(part, toml::table{}).first->second;
        created.emplace(here, source);
      }
    } else if (toml::array* a = container->as_array()) {
      const auto number = parseInteger(part);
      const std::string count = std::to_string(a->size());
      if (!number || *number < 1 || *number > static_cast<int64_t>(a->size()))
        fail(here, path + " has " + count + (path == "phases" ? " phases" : " elements") +
                       ": expected a number from 1 to " + count + ", got " + inQuotes(part));
      child = a->get(static_cast<size_t>(*number - 1));
    } else {
      fail(here, path + " is " + tomlTypeName(*container) + ", not a table");
    }
    if (last) {
      auto report = [&](const std::string& message) { fail(here, message); };
      toml::array value = replacementFor(*child, o.value, report);
      if (toml::table* t = container->as_table())
        t->insert_or_assign(part, std::move(*value.get(0)));
      else
        container->as_array()->replace(container->as_array()->cbegin() + (*parseInteger(part) - 1),
                                       std::move(*value.get(0)));
      return;
    }
    if (child->is_array() && !parts[i + 1].empty() && !parseInteger(parts[i + 1]) &&
        child->as_array()->is_array_of_tables())
      fail(here + "." + parts[i + 1],
           here + " is an array of " + std::to_string(child->as_array()->size()) +
               " tables: give the element's number, e.g. " + here + ".1." + parts[i + 1]);
    container = child;
    path = here;
  }
}

// ---------------------------------------------------------------- writing

toml::array intervalArray(const Interval& i) { return toml::array{i.lower, i.upper}; }

toml::array stringArray(const std::vector<std::string>& v) {
  toml::array a;
  for (const auto& s : v) a.push_back(s);
  return a;
}

toml::table experimentTable(const ExperimentSpec& spec) {
  const ReferenceSpec& r = spec.reference;
  toml::table reference{{"motion", r.motion},
                        {"format", r.format},
                        {"start_s", r.start_s},
                        {"end_s", r.end_s},
                        {"torques", r.torques},
                        {"measured_grf", stringArray(r.measuredGrf)},
                        {"events", r.events},
                        {"contact_height_m", r.contactHeight_m},
                        {"contact_speed_m_s", r.contactSpeed_m_s},
                        {"static_trial", r.staticTrial},
                        {"marker_lowpass_hz", r.markerLowpass_hz},
                        {"markers", r.markers},
                        {"coordinate_map", r.coordinateMap},
                        {"stand_in", r.standIn},
                        {"stand_in_summary", r.standInSummary}};
  toml::array phases;
  for (const auto& p : spec.phases) {
    toml::table t{{"kind", toString(p.kind)}, {"name", p.name}};
    if (!p.point.empty()) t.insert("point", p.point);
    if (p.rollRadius_m > 0) t.insert("roll_radius_m", p.rollRadius_m);
    if (p.kind != PhaseKind::Touchdown) {
      t.insert("intervals", static_cast<int64_t>(p.intervals));
      if (p.duration_s)
        t.insert("duration_s", intervalArray(*p.duration_s));
      else
        t.insert("duration_factor", intervalArray(p.durationFactor));
    }
    phases.push_back(std::move(t));
  }
  const ObjectiveSpec& o = spec.objective;
  toml::table dofScale;
  for (const auto& [dof, scale] : o.dofScale) dofScale.insert(dof, scale);
  toml::table objective{{"tracking_weight", o.trackingWeight},
                        {"translation_scale_m", o.translationScale_m},
                        {"rotation_scale_rad", o.rotationScale_rad},
                        {"control_weight", o.controlWeight},
                        {"dof_scale", std::move(dofScale)}};
  const ConstraintSpec& c = spec.constraints;
  toml::table constraints{{"touchdown_height", c.touchdownHeight},
                          {"touchdown_velocity", c.touchdownVelocity},
                          {"grf_nonnegative", c.grfNonNegative},
                          {"liftoff_zero_force", c.liftoffZeroForce},
                          {"end_at_window", c.endAtWindow},
                          {"above_ground", stringArray(c.aboveGround)},
                          {"takeoff_behind_board", c.takeoffBehindBoard},
                          {"board_x_m", c.boardX_m},
                          {"torque_limit_Nm", c.torqueLimit_Nm},
                          {"torque_rate_limit_Nm_per_s", c.torqueRateLimit_Nm_per_s},
                          {"speed_limit_rad_per_s", c.speedLimit_rad_per_s},
                          {"speed_limit_m_per_s", c.speedLimit_m_per_s},
                          {"interior_points", c.interiorPoints}};
  if (!std::isnan(c.frictionCoefficient))
    constraints.insert("friction_coefficient", c.frictionCoefficient);
  if (!std::isnan(c.rspContactMinDeflection_rad))
    constraints.insert("rsp_contact_min_deflection_rad", c.rspContactMinDeflection_rad);
  toml::table parameters;
  for (const auto& [name, p] : spec.parameters) {
    toml::table t{{"value", p.value}, {"estimate", p.estimate}};
    // Unused bounds of a fixed parameter stay unwritten (the reader's default).
    if (p.estimate || p.bounds.lower != 0 || p.bounds.upper != 0)
      t.insert("bounds", intervalArray(p.bounds));
    parameters.insert(name, std::move(t));
  }
  const SolverSpec& s = spec.solver;
  toml::table solver{{"hessian", s.hessian},
                     {"max_iterations", static_cast<int64_t>(s.maxIterations)},
                     {"tolerance", s.tolerance},
                     {"acceptable_tolerance", s.acceptableTolerance},
                     {"acceptable_objective_change", s.acceptableObjectiveChange},
                     {"threads", static_cast<int64_t>(s.threads)},
                     {"integrator", s.integrator == IntegratorMethod::Bdf ? "bdf" : "adams"},
                     {"relative_tolerance", s.relativeTolerance},
                     {"controls", s.controls},
                     {"barrier", s.barrier},
                     {"stall_restarts", static_cast<int64_t>(s.stallRestarts)},
                     {"checkpoint_every", static_cast<int64_t>(s.checkpointEvery)}};
  // Only when set: the resolved files of the other experiments stay as committed.
  if (s.stopAtStall) solver.insert("stop_at_stall", true);
  if (!s.ipoptStrings.empty() || !s.ipoptNumbers.empty() || !s.ipoptIntegers.empty()) {
    toml::table ipopt;
    for (const auto& [k, v] : s.ipoptStrings) ipopt.insert(k, v);
    for (const auto& [k, v] : s.ipoptNumbers) ipopt.insert(k, v);
    for (const auto& [k, v] : s.ipoptIntegers) ipopt.insert(k, static_cast<int64_t>(v));
    solver.insert("ipopt", std::move(ipopt));
  }
  toml::table root{{"description", spec.description},
                   {"subject", spec.subject},
                   {"variant", spec.variant},
                   {"kind", spec.kind},
                   {"reference", std::move(reference)},
                   {"phases", std::move(phases)},
                   {"objective", std::move(objective)},
                   {"constraints", std::move(constraints)},
                   {"guess", toml::table{{"from", spec.guess.from}}},
                   {"solver", std::move(solver)}};
  if (!parameters.empty()) root.insert("parameters", std::move(parameters));
  if (spec.kind == "synthesis") {
    const SynthesisSpec& y = spec.synthesis;
    toml::array distances;
    for (const LandingDistance& d : y.landingDistances)
      distances.push_back(toml::table{{"a", d.a}, {"b", d.b}, {"max_m", d.max_m}});
    root.insert(
        "synthesis",
        toml::table{{"from", y.from},
                    {"distance_points", stringArray(y.distancePoints)},
                    {"landing_points", stringArray(y.landingPoints)},
                    {"landing_distance", std::move(distances)},
                    {"distance_weight", y.distanceWeight},
                    {"head_weight", y.headWeight},
                    {"head_segment", y.headSegment},
                    {"angle_margin_rad", y.angleMargin_rad},
                    {"speed_factor", y.speedFactor},
                    {"min_speed", y.minSpeed},
                    {"duration_factor", intervalArray(y.durationFactor)},
                    {"torque_limits", y.torqueLimits},
                    {"torque_factor", y.torqueFactor},
                    {"initial_speed_margin_m_per_s", y.initialSpeedMargin_m_per_s},
                    {"base_speed_margin_m_per_s", y.baseSpeedMargin_m_per_s},
                    {"base_height_margin_m", y.baseHeightMargin_m},
                    {"com_speed_margin_m_per_s", y.comSpeedMargin_m_per_s},
                    {"takeoff_vertical_speed_max_m_per_s", y.takeoffVerticalSpeedMax_m_per_s},
                    {"anatomical_ranges", y.anatomicalRanges}});
  }
  return root;
}

std::vector<std::string> experimentComments(const ExperimentSpec& spec) {
  return {"Experiment " + (spec.name.empty() ? std::string("(unnamed)") : spec.name) +
          ", resolved: every default written out (docs/experiments.md)."};
}

}  // namespace

// ---------------------------------------------------------------- public

Override parseOverride(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError("--set", text, "expected key=value (e.g. solver.max_iterations=200)");
  Override o{trimmed(text.substr(0, eq)), text.substr(eq + 1)};
  if (o.key.empty()) throw InputError("--set", text, "expected key=value with a key before '='");
  return o;
}

ExperimentSpec parseExperiment(const std::string& text, const std::string& source,
                               const std::string& name, const std::vector<Override>& overrides) {
  // Syntax errors with the file's line and column come from the first parse.
  TomlTable table = TomlTable::parseString(text, source);
  std::map<std::string, std::string> created;
  if (!overrides.empty()) {
    toml::table document = toml::parse(text, source);
    for (const auto& o : overrides) applyOverride(document, o, created);
    table = TomlTable::parseString(formatToml(document), source);
  }
  try {
    ExperimentSpec spec = readSpec(table, name);
    spec.source = source;
    spec.overrides = overrides;
    return spec;
  } catch (const InputError& e) {
    const std::string field = userKey(e.field());
    const std::string fromSet = overrideSourceOf(overrides, field, created);
    throw InputError(fromSet.empty() ? e.source() : fromSet, field, bareMessage(e));
  }
}

ExperimentSpec readExperiment(const fs::path& file, const std::vector<Override>& overrides) {
  ExperimentSpec spec = parseExperiment(readFileText(file, "an experiment file (TOML)"),
                                        file.string(), file.stem().string(), overrides);
  spec.source = file;
  return spec;
}

void checkAgainstModel(const ExperimentSpec& spec, const Model& model) {
  auto fail = [&](const std::string& key, const std::string& message) {
    throw InputError(sourceOf(spec, key), key, message);
  };
  std::vector<std::string> points;
  for (const auto& p : model.points()) points.push_back(p.name);
  auto checkPoint = [&](const std::string& key, const std::string& point) {
    if (model.hasPoint(point)) return;
    const std::string suggestion = closestMatch(point, points);
    fail(key, "unknown point " + inQuotes(point) + " of model " + model.name() +
                  (suggestion.empty() ? "" : " (did you mean " + inQuotes(suggestion) + "?)") +
                  "; its points: " + join(points));
  };

  const std::string variant = toString(model.variant());
  if (spec.variant != variant)
    fail("variant",
         "the experiment asks for " + inQuotes(spec.variant) + " but the model is " + model.name());
  const std::string subject = fs::path(spec.subject).stem().string();
  if (subject != model.subject().name)
    fail("subject", "the experiment names subject " + inQuotes(spec.subject) +
                        " but the model is " + model.name());
  for (size_t i = 0; i < spec.phases.size(); ++i) {
    const ExperimentPhase& p = spec.phases[i];
    if (p.point.empty()) continue;
    checkPoint("phases." + std::to_string(i + 1) + ".point", p.point);
    if (p.rollRadius_m <= 0) continue;
    const std::string key = "phases." + std::to_string(i + 1) + ".roll_radius_m";
    const std::string why = ContactPoint::whyItCannotRoll(model, p.point);
    if (!why.empty()) fail(key, why);
    // The composer's start-in-contact constraints hold a point at rest, not a rolling sphere.
    if (i == 0 || spec.phases[i - 1].kind != PhaseKind::Touchdown)
      fail(key,
           "a rolling contact must follow a touchdown (a sequence that starts in a rolling "
           "contact is not supported)");
  }
  for (const auto& point : spec.constraints.aboveGround)
    checkPoint("constraints.above_ground", point);
  if (spec.kind == "synthesis") {
    const SynthesisSpec& y = spec.synthesis;
    for (const auto& point : y.distancePoints) checkPoint("synthesis.distance_points", point);
    for (const auto& point : y.landingPoints) checkPoint("synthesis.landing_points", point);
    for (const auto& d : y.landingDistances) {
      checkPoint("synthesis.landing_distance.a", d.a);
      checkPoint("synthesis.landing_distance.b", d.b);
    }
    bool known = false;
    for (const SegmentInfo& seg : model.segments()) known |= seg.name == y.headSegment;
    if (!known)
      fail("synthesis.head_segment",
           "unknown segment " + inQuotes(y.headSegment) + " of model " + model.name());
  }

  std::vector<std::string> dofs;
  for (const auto& d : model.dofs()) dofs.push_back(d.name);
  for (const auto& [dof, scale] : spec.objective.dofScale) {
    if (std::find(dofs.begin(), dofs.end(), dof) != dofs.end()) continue;
    const std::string suggestion = closestMatch(dof, dofs);
    fail("objective.dof_scale." + dof,
         "unknown DOF of model " + model.name() +
             (suggestion.empty() ? "" : " (did you mean " + inQuotes(suggestion) + "?)") +
             "; its DOFs: " + join(dofs));
  }
  if (!model.passiveAnkle() && !std::isnan(spec.constraints.rspContactMinDeflection_rad))
    fail("constraints.rsp_contact_min_deflection_rad",
         "model " + model.name() + " has no running-specific prosthesis (RSP)");
  if (!model.passiveAnkle())
    for (const auto& [name, parameter] : spec.parameters)
      fail("parameters." + name, "model " + model.name() +
                                     " has no running-specific prosthesis (RSP): its parameters "
                                     "apply only to a subject with one");
}

std::string formatExperiment(const ExperimentSpec& spec) {
  return formatToml(experimentTable(spec), experimentComments(spec));
}

void writeExperiment(const fs::path& file, const ExperimentSpec& spec) {
  writeTomlFile(file, experimentTable(spec), experimentComments(spec));
}

std::vector<ExperimentListing> listExperiments(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "not a directory");
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".toml") files.push_back(it->path());
  if (ec) throw InputError(dir.string(), "", "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<ExperimentListing> out;
  for (const auto& file : files) {
    ExperimentListing l;
    l.name = file.stem().string();
    try {
      l.description = readExperiment(file).description;
    } catch (const std::exception& e) {  // a broken file is listed, never fatal
      l.description = e.what();
      l.valid = false;
    }
    out.push_back(std::move(l));
  }
  return out;
}

fs::path findExperiment(const std::string& nameOrPath, const fs::path& projectRoot) {
  const fs::path folder = projectRoot / "experiments";
  std::error_code ec;
  const bool plainName =
      nameOrPath.find('/') == std::string::npos && fs::path(nameOrPath).extension() != ".toml";
  if (plainName && !nameOrPath.empty()) {
    const fs::path candidate = folder / (nameOrPath + ".toml");
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  if (!nameOrPath.empty() && fs::is_regular_file(nameOrPath, ec)) return nameOrPath;
  if (!nameOrPath.empty() && !plainName && fs::exists(nameOrPath, ec))
    throw InputError(nameOrPath, "", "not a regular file (expected an experiment .toml file)");

  std::vector<std::string> known;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".toml") known.push_back(it->path().stem().string());
  std::sort(known.begin(), known.end());
  const std::string suggestion = closestMatch(fs::path(nameOrPath).stem().string(), known);
  throw InputError(nameOrPath, "",
                   std::string(plainName ? "unknown experiment" : "no such experiment file") +
                       (suggestion.empty() ? "" : " (did you mean " + inQuotes(suggestion) + "?)") +
                       "; known experiments in " + folder.string() + ": " +
                       (known.empty() ? "none" : join(known)) + "; or give a path to a .toml file");
}

}  // namespace experiments
}  // namespace longjump
