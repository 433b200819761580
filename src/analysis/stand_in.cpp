#include "analysis/stand_in.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "common/error.hpp"
#include "common/read_file.hpp"
#include "common/spline.hpp"
#include "common/toml_reader.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "experiments/reference_motion.hpp"
#include "io/markerset.hpp"
#include "io/table.hpp"
#include "model/model_description.hpp"
#include "model/subject.hpp"
#include "model/workspace.hpp"

namespace longjump::analysis {

namespace fs = std::filesystem;

namespace {

// The stand-in's phases, in time order.
const std::vector<std::string> kPhases = {"flight1", "contact1", "flight2", "contact2",
                                          "flight3", "contact3", "flight4"};
constexpr int kContacts = 3;

/// A root of f near x0 by the secant method (second point x0 + h), kept >= lower: the pelvis
/// pitch that keeps an angular momentum, the knee flexion that clears a foot. Stops at
/// |f| <= tol, after 30 steps, or where f is flat.
template <class F>
double secant(F&& f, double x0, double tol, double h = 1e-4,
              double lower = -std::numeric_limits<double>::infinity()) {
  double x1 = x0 + h, f0 = f(x0), f1 = f(x1);
  for (int it = 0; it < 30 && std::abs(f1) > tol; ++it) {
    if (f1 == f0) break;
    const double x2 = std::max(lower, x1 - f1 * (x1 - x0) / (f1 - f0));
    x0 = x1;
    f0 = f1;
    x1 = x2;
    f1 = f(x1);
  }
  return x1;
}

int phaseIndex(const std::string& phase) {
  return static_cast<int>(std::find(kPhases.begin(), kPhases.end(), phase) - kPhases.begin());
}

/// A key's or an adjustment's `[...deg]` table: coordinate name -> value in rad.
std::vector<std::pair<std::string, double>> readDegrees(const TomlTable& entry, double limit) {
  std::vector<std::pair<std::string, double>> out;
  const TomlTable deg = entry.table("deg");
  for (const std::string& name : deg.keys())
    out.emplace_back(name, deg.numberInRange(name, -limit, limit, "degrees") * M_PI / 180);
  deg.rejectUnknownKeys();
  return out;
}

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

std::vector<double> fixedNumbers(const TomlTable& t, const std::string& key, size_t n, double lo,
                                 double hi, const std::string& what) {
  std::vector<double> v = t.numbers(key);
  if (v.size() != n) t.fail(key, "expected " + std::to_string(n) + " numbers (" + what + ")");
  for (double x : v)
    if (!(x >= lo && x <= hi))
      t.fail(key, "expected each within [" + formatNumber(lo) + ", " + formatNumber(hi) + "] (" +
                      what + ")");
  return v;
}

}  // namespace

StandInSpec loadStandInSpec(const fs::path& file) {
  TomlTable t = TomlTable::read(file);
  StandInSpec s;
  s.file = file.string();
  s.description = t.string("description");
  s.subject = t.string("subject");

  const TomlTable a = t.table("approach");
  s.approach2d = a.string("motion_2dplus");
  s.approach3d = a.string("motion_3d");
  for (double c : fixedNumbers(a, "contacts", kContacts, 1, 100, "the sprint's contacts, 1-based"))
    s.approachContacts.push_back(static_cast<int>(c));
  s.startFlight_s =
      a.numberInRange("start_flight_s", 0.02, 0.3, "seconds of flight before contact 1");
  a.rejectUnknownKeys();

  const TomlTable tm = t.table("timing");
  s.contact_s = fixedNumbers(tm, "contact_s", kContacts, 0.05, 0.4, "contact times, s");
  s.flight_s = fixedNumbers(tm, "flight_s", kContacts - 1, 0.03, 0.4, "flight times, s");
  s.contactPoints = tm.strings("contact_points");
  if (s.contactPoints.size() != kContacts) tm.fail("contact_points", "expected 3 point names");
  tm.rejectUnknownKeys();

  const TomlTable c = t.table("com");
  const std::vector<double> v = fixedNumbers(c, "touchdown_velocity_mps", 3, -15, 15, "vx, vy, vz");
  s.touchdownVelocity = Eigen::Vector3d(v[0], v[1], v[2]);
  s.liftoffVx = fixedNumbers(c, "liftoff_vx_mps", kContacts, 3, 13, "m/s");
  s.takeoffVz = c.numberInRange("takeoff_vz_mps", 0, 6, "m/s");
  {
    const std::vector<double> m = fixedNumbers(c, "match_angular_momentum", kContacts, 0, 1,
                                               "per contact 1 (choose the skew) or 0");
    for (double x : m) s.matchAngularMomentum.push_back(x > 0.5);
  }
  s.verticalForceSkew = fixedNumbers(c, "vertical_force_skew", kContacts, -0.5, 0.5,
                                     "a2 / a1 of each contact's vertical force, > 0: peak early");
  s.horizontalForce_bw = fixedNumbers(c, "horizontal_force_bw", kContacts, 0, 3,
                                      "braking-propulsion amplitude per contact, body weights");
  c.rejectUnknownKeys();

  s.flightAngularMomentum =
      t.numberInRange("flight_angular_momentum_kgm2_s", -200, 200,
                      "kg m^2/s, the last flight's about the CoM (+: forward)");
  s.takeoffPointX_m = t.numberInRange("takeoff_point_x_m", -1, 0, "m behind the board's edge");
  s.blend_s = t.numberInRange("blend_s", 0.005, 0.3, "s");
  s.landingPoints = t.strings("landing_points");
  if (s.landingPoints.empty()) t.fail("landing_points", "expected at least one point");

  for (const TomlTable& k : t.tables("key")) {
    StandInKey key;
    key.phase = k.choice("phase", kPhases);
    key.t_s = k.numberInRange("t_s", 0, 2, "s after the start of the phase");
    key.values = readDegrees(k, 270);
    k.rejectUnknownKeys();
    s.keys.push_back(key);
  }

  for (const TomlTable& k : t.has("adjust") ? t.tables("adjust") : std::vector<TomlTable>{}) {
    StandInAdjustment a;
    a.phase = k.choice("phase", kPhases);
    a.t_s = k.numberInRange("t_s", 0, 2, "s after the start of the phase");
    a.halfWidth_s = k.numberInRange("half_width_s", 0.005, 0.5, "s");
    a.values = readDegrees(k, 90);
    k.rejectUnknownKeys();
    s.adjustments.push_back(a);
  }

  const TomlTable paper = t.table("paper");
  s.paperTakeoffAngle_deg = paper.numberInRange("takeoff_angle_deg", 0, 60, "deg");
  s.paperJumpDistance_m = paper.numberInRange("jump_distance_parabolic_m", 1, 12, "m");
  s.paperSource = paper.string("source");
  paper.rejectUnknownKeys();

  const TomlTable m = t.table("capture");
  s.rate_hz = m.numberInRange("rate_hz", 50, 1000, "Hz");
  s.markerSet = m.string("marker_set");
  s.markerNoise_m = m.numberInRange("marker_noise_m", 0, 0.02, "m");
  s.seed = static_cast<unsigned>(m.numberInRange("seed", 0, 4294967295.0, "an unsigned integer"));
  m.rejectUnknownKeys();
  t.rejectUnknownKeys();
  return s;
}

namespace {

/// The sprint's IK re-timed onto the stand-in's phases, blended into the key poses.
class JointTemplate {
 public:
  JointTemplate(const StandInSpec& spec, const Model& model, const fs::path& root,
                const std::vector<double>& phaseStart)
      : model_(model), phaseStart_(phaseStart) {
    const std::string rel = model.variant() == Variant::ThreeD ? spec.approach3d : spec.approach2d;
    const fs::path file = rel.empty() || fs::path(rel).is_absolute() ? fs::path(rel) : root / rel;
    const Table t = Table::readCsv(file);
    t.checkHasRows(10);
    // The sprint's contacts from its summary (the force plates).
    const fs::path summaryFile = fs::path(file).replace_extension(".json");
    const nlohmann::json j =
        nlohmann::json::parse(readFileText(summaryFile, "a motion summary JSON"));
    const nlohmann::json& cs = j.at("contacts");
    std::vector<std::pair<double, double>> contacts;
    for (int k : spec.approachContacts) {
      if (k < 1 || k > static_cast<int>(cs.size()))
        throw InputError(spec.file, "approach.contacts",
                         "the sprint " + file.string() + " has " + std::to_string(cs.size()) +
                             " contacts, not " + std::to_string(k));
      contacts.emplace_back(cs[k - 1].at("start_s").get<double>(),
                            cs[k - 1].at("end_s").get<double>());
    }
    // Piecewise-linear map of stand-in time to sprint time, phase by phase (knots at the
    // phase boundaries; the first flight and the last keep the sprint's pace).
    std::vector<double> from = {phaseStart[0], phaseStart[1]},
                        to = {contacts[0].first - (phaseStart[1] - phaseStart[0]),
                              contacts[0].first};
    for (int c = 0; c < kContacts; ++c) {
      from.push_back(phaseStart[2 * c + 2]);
      to.push_back(contacts[c].second);
      if (c + 1 < kContacts) {
        from.push_back(phaseStart[2 * c + 3]);
        to.push_back(contacts[c + 1].first);
      }
    }
    warpFrom_ = Eigen::Map<Eigen::VectorXd>(from.data(), from.size());
    warpTo_ = Eigen::Map<Eigen::VectorXd>(to.data(), to.size());
    const Eigen::VectorXd time = t.column("time");
    sprintStart_ = time[0];
    sprintEnd_ = time[time.size() - 1];
    if (to.front() < sprintStart_)
      throw InputError(
          spec.file, "approach.start_flight_s",
          "reaches before the sprint's first frame (" + formatNumber(sprintStart_) + " s)");
    std::vector<std::string> names;
    for (const DofInfo& d : model.dofs())
      if (t.hasColumn(d.name) && d.kind == DofKind::Rotational) {
        names.push_back(d.name);
        baseDofs_.push_back(model.dofIndex(d.name));
      }
    base_ = CubicSplineSet(time, t.columns(names));

    // Keys per coordinate, in time order.
    for (const StandInKey& k : spec.keys) {
      const int p = phaseIndex(k.phase);
      const double at = phaseStart[p] + k.t_s;
      for (const auto& [name, value] : k.values) {
        const int d = modelDofOrThrow(spec, name);
        if (d < 0) continue;  // a 3d-only coordinate in a 2d+ model
        keys_[d].emplace_back(at, value);
      }
    }
    for (auto& [d, ks] : keys_) {
      std::sort(ks.begin(), ks.end());
      std::vector<double> tt, yy;
      for (const auto& [at, value] : ks) {
        if (!tt.empty() && at - tt.back() < 1e-6)
          throw InputError(spec.file, "key",
                           "two keys of " + model.dofs()[d].name + " at the same time");
        tt.push_back(at);
        yy.push_back(value);
      }
      if (tt.size() == 1) {  // one key: held
        tt.push_back(tt[0] + 1);
        yy.push_back(yy[0]);
      }
      SplineOptions o;
      o.start = o.end = SplineEnd::Clamped;  // flat at the first and last key
      o.start_slope = o.end_slope = Eigen::VectorXd::Zero(1);
      keySplines_[d] = CubicSpline(tt, yy, o);
    }
    blend_s_ = spec.blend_s;
    for (const StandInAdjustment& a : spec.adjustments) {
      const int p = phaseIndex(a.phase);
      for (const auto& [name, value] : a.values) {
        const int d = modelDofOrThrow(spec, name);
        if (d >= 0) bumps_.push_back({d, phaseStart[p] + a.t_s, a.halfWidth_s, value});
      }
    }
  }

  /// Template coordinates at t (the pelvis translations and a prosthesis' ankle left at 0).
  Eigen::VectorXd operator()(double t) const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model_.nq());
    const double s = std::clamp(interpolateLinearExtended(t), sprintStart_, sprintEnd_);
    const Eigen::VectorXd b = base_.value(s);
    for (size_t i = 0; i < baseDofs_.size(); ++i) q[baseDofs_[i]] = b[static_cast<Eigen::Index>(i)];
    // Adjustments: cos^2 bumps added to the sprint's angles before the keys take over.
    for (const Bump& b : bumps_) {
      const double x = (t - b.centre) / b.halfWidth;
      if (std::abs(x) < 1) q[b.dof] += b.value * std::pow(std::cos(M_PI * x / 2), 2);
    }
    for (const auto& [d, spline] : keySplines_) {
      const double first = spline.startTime(), last = keys_.at(d).back().first;
      const double w = smoothstep((t - (first - blend_s_)) / blend_s_);
      const double k = spline.value(std::clamp(t, first, last));
      q[d] = (1 - w) * q[d] + w * k;
    }
    return q;
  }

 private:
  int modelDofOrThrow(const StandInSpec& spec, const std::string& name) const {
    for (const DofInfo& d : model_.dofs())
      if (d.name == name) return model_.dofIndex(name);
    // 3d-only coordinates in a 2d+ model are skipped (one spec serves both variants).
    static const std::set<std::string> only3d = {
        "pelvis_yaw",        "pelvis_roll",       "lumbar_bending",  "lumbar_rotation",
        "hip_r_adduction",   "hip_l_adduction",   "hip_r_rotation",  "hip_l_rotation",
        "ankle_r_inversion", "ankle_l_inversion", "knee_r_rotation", "knee_l_rotation"};
    if (only3d.count(name)) return -1;
    throw InputError(spec.file, "key.deg." + name,
                     "model " + model_.name() + " has no coordinate \"" + name + "\"");
  }
  /// Linear in each piece; before the first knot at the sprint's pace; after the take-off
  /// the sprint's clock slows smoothly to a stop (tau (1 - exp(-dt / tau)), tau = 80 ms):
  /// the angles no key sets come to rest without a kink, within the recorded frames.
  double interpolateLinearExtended(double t) const {
    const Eigen::Index n = warpFrom_.size();
    if (t <= warpFrom_[0]) return warpTo_[0] + (t - warpFrom_[0]);
    constexpr double tau = 0.08;
    if (t >= warpFrom_[n - 1])
      return warpTo_[n - 1] + tau * (1 - std::exp(-(t - warpFrom_[n - 1]) / tau));
    return interpolateLinear(warpFrom_, warpTo_, t);
  }

  const Model& model_;
  std::vector<double> phaseStart_;
  Eigen::VectorXd warpFrom_, warpTo_;
  double sprintStart_ = 0, sprintEnd_ = 0, blend_s_ = 0.05;
  std::vector<int> baseDofs_;
  CubicSplineSet base_;
  std::map<int, std::vector<std::pair<double, double>>> keys_;
  std::map<int, CubicSpline> keySplines_;
  struct Bump {
    int dof;
    double centre, halfWidth, value;
  };
  std::vector<Bump> bumps_;
};

/// One axis of a contact's designed CoM motion: a(s) = c + a1 sin(pi s) + a2 sin(2 pi s), with
/// s = (t - t0) / T; a1 sets the velocity change, a2 the displacement (both integrals exact).
struct AxisDesign {
  double p0 = 0, v0 = 0, c = 0, a1 = 0, a2 = 0, T = 1;
  static AxisDesign make(double p0, double v0, double p1, double v1, double c, double T) {
    AxisDesign d{p0, v0, c, 0, 0, T};
    d.a1 = ((v1 - v0) / T - c) * M_PI / 2;
    d.a2 = 2 * M_PI * ((p1 - p0) / (T * T) - v0 / T - d.a1 / M_PI - c / 2);
    return d;
  }
  double acc(double t) const {
    const double s = t / T;
    return c + a1 * std::sin(M_PI * s) + a2 * std::sin(2 * M_PI * s);
  }
  double vel(double t) const {
    const double s = t / T;
    return v0 + c * t + a1 * T / M_PI * (1 - std::cos(M_PI * s)) +
           a2 * T / (2 * M_PI) * (1 - std::cos(2 * M_PI * s));
  }
  double pos(double t) const {
    const double s = t / T;
    return p0 + v0 * t + c * t * t / 2 + a1 * T / M_PI * (t - T / M_PI * std::sin(M_PI * s)) +
           a2 * T / (2 * M_PI) * (t - T / (2 * M_PI) * std::sin(2 * M_PI * s));
  }
};

/// Puts the model on the designed CoM (and the contact point on its anchor).
class Placement {
 public:
  explicit Placement(const Model& model) : model_(model), md_(model) {
    for (const char* n : {"pelvis_tx", "pelvis_ty", "pelvis_tz"})
      translations_.push_back(hasDof(n) ? model.dofIndex(n) : -1);
    if (const auto& rsp = model.passiveAnkle()) {
      rspDof_ = model.dofIndex("rsp_ankle");
      spring_ = *rsp;
    }
  }
  bool hasDof(const std::string& n) const {
    for (const DofInfo& d : model_.dofs())
      if (d.name == n) return true;
    return false;
  }
  /// Axes the model moves in: x, z (2d+) or x, y, z.
  std::vector<int> axes() const {
    return translations_[1] >= 0 ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 2};
  }
  Eigen::Vector3d com(const Eigen::VectorXd& q) {
    md_.setState(q, Eigen::VectorXd::Zero(model_.nq()));
    return md_.centerOfMass();
  }
  Eigen::Vector3d point(const Eigen::VectorXd& q, int p) {
    md_.setState(q, Eigen::VectorXd::Zero(model_.nq()));
    return md_.pointPosition(p);
  }
  /// Flight: the CoM is affine in the pelvis translation, one step is exact.
  void placeCom(Eigen::VectorXd& q, const Eigen::Vector3d& target) {
    for (int pass = 0; pass < 2; ++pass) {
      const Eigen::Vector3d e = target - com(q);
      for (int a : axes()) q[translations_[a]] += e[a];
    }
  }
  /// Contact: pelvis translation and the stance leg's coordinates (the minimal change from
  /// the template where the leg has more than it needs) so that the CoM is on
  /// `target` and point p on `anchor`; a prosthesis' ankle in quasi-static balance with `grf`.
  /// Returns false if Newton does not converge.
  bool placeContact(Eigen::VectorXd& q, const Eigen::Vector3d& target, int p,
                    const Eigen::Vector3d& anchor, const std::vector<int>& legDofs,
                    const Eigen::Vector3d& grf, bool onProsthesis,
                    const std::vector<int>& floorPoints = {}) {
    // The stance foot's other points stay on or above the ground: where the least change
    // would put one below, it is held at z = 0 (one more equation).
    const Eigen::VectorXd q0 = q;
    if (!solveStanceLeg(q, target, p, anchor, legDofs, grf, onProsthesis, -1)) return false;
    int lowest = -1;
    double zmin = -1e-9;
    for (int f : floorPoints) {
      const double z = point(q, f).z();
      if (z < zmin) {
        zmin = z;
        lowest = f;
      }
    }
    if (lowest < 0) return true;
    q = q0;
    return solveStanceLeg(q, target, p, anchor, legDofs, grf, onProsthesis, lowest);
  }
  /// The least change; on a prosthesis, on the flexed branch of the reach. A blade's tip lies
  /// ahead of the shank's line, so its leg is longest at a flexed knee (about 0.2 rad), and near
  /// full reach the least change from the template's straight knee folds either way: in the
  /// first stand-in it folded backwards, -1.1 rad in the take-off, beyond the knee's
  /// anatomical range (DofInfo::lower, -0.1 rad). A blade's ankle follows its spring, so the
  /// reach has no spare unknown and the branch is the start's: Newton starts from well inside
  /// the flexed one in every frame, so that a contact never switches. An intact leg keeps the
  /// least change (its ankle shares the reach; docs/stand_ins.md).
  bool solveStanceLeg(Eigen::VectorXd& q, const Eigen::Vector3d& target, int p,
                      const Eigen::Vector3d& anchor, const std::vector<int>& legDofs,
                      const Eigen::Vector3d& grf, bool onProsthesis, int floorPoint) {
    if (!onProsthesis) return solveIntactLeg(q, target, p, anchor, legDofs, grf, floorPoint);
    const int knee = legDofs[1];
    const double lower = model_.dofs()[knee].lower;
    q[knee] = std::max(q[knee], lower) + 0.8;
    return solveContact(q, target, p, anchor, legDofs, grf, onProsthesis, floorPoint) &&
           q[knee] >= lower - 1e-9;
  }
  /// An intact leg: the least change, with its knee or ankle held at its anatomical limit
  /// (DofInfo lower/upper) where the least change would pass it (the first nonamputee stand-in:
  /// take-off knee -0.24 rad, first contact's ankle 0.61 rad, beyond -0.1 and 0.6; its branch
  /// switch is makeStandIn's, below). The leg has one spare unknown (its ankle shares the reach),
  /// so one coordinate can be held and the reach stays exact; where the held solve fails (a
  /// foot point held on the floor takes the spare unknown) the least change is kept.
  bool solveIntactLeg(Eigen::VectorXd& q, const Eigen::Vector3d& target, int p,
                      const Eigen::Vector3d& anchor, const std::vector<int>& legDofs,
                      const Eigen::Vector3d& grf, int floorPoint) {
    const Eigen::VectorXd q0 = q;
    if (!solveContact(q, target, p, anchor, legDofs, grf, false, floorPoint)) return false;
    // The coordinate farthest beyond its range (knee or ankle: the hip stays free).
    int held = -1;
    double bound = 0, worst = 1e-9;
    for (std::size_t i = 1; i < legDofs.size(); ++i) {
      const int d = legDofs[i];
      const DofInfo& info = model_.dofs()[d];
      if (info.name.find("adduction") != std::string::npos) continue;
      const double over = std::max(info.lower - q[d], q[d] - info.upper);
      if (over > worst) {
        worst = over;
        held = d;
        bound = q[d] < info.lower ? info.lower : info.upper;
      }
    }
    if (held < 0) return true;
    const Eigen::VectorXd free = q;
    q = q0;
    q[held] = bound;
    std::vector<int> rest;
    for (int d : legDofs)
      if (d != held) rest.push_back(d);
    if (solveContact(q, target, p, anchor, rest, grf, false, floorPoint)) return true;
    q = free;
    return true;
  }
  bool solveContact(Eigen::VectorXd& q, const Eigen::Vector3d& target, int p,
                    const Eigen::Vector3d& anchor, const std::vector<int>& legDofs,
                    const Eigen::Vector3d& grf, bool onProsthesis, int floorPoint) {
    const std::vector<int> ax = axes();
    std::vector<int> unknowns;
    for (int a : ax) unknowns.push_back(translations_[a]);
    for (int d : legDofs) unknowns.push_back(d);
    const int n = static_cast<int>(unknowns.size());
    const int m = 2 * static_cast<int>(ax.size()) + (floorPoint >= 0 ? 1 : 0);
    if (n < m) return false;  // a held coordinate and a held foot point leave too few unknowns
    auto residual = [&](Eigen::VectorXd& qq) {
      if (onProsthesis) springBalance(qq, p, grf);
      md_.setState(qq, Eigen::VectorXd::Zero(model_.nq()));
      const Eigen::Vector3d c = md_.centerOfMass(), x = md_.pointPosition(p);
      Eigen::VectorXd r(m);
      int i = 0;
      for (int a : ax) r[i++] = c[a] - target[a];
      for (int a : ax) r[i++] = x[a] - anchor[a];
      if (floorPoint >= 0) r[i++] = md_.pointPosition(floorPoint).z();
      return r;
    };
    for (int it = 0; it < 40; ++it) {
      Eigen::VectorXd r = residual(q);
      if (r.cwiseAbs().maxCoeff() < 1e-10) return true;
      Eigen::MatrixXd J(m, n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd qp = q;
        const double h = 1e-7;
        qp[unknowns[j]] += h;
        J.col(j) = (residual(qp) - r) / h;
      }
      // Minimal-norm Newton step (more unknowns than equations where the ankle helps): the
      // leg moves as little as it must from the template.
      const Eigen::VectorXd step = -J.transpose() * (J * J.transpose()).fullPivLu().solve(r);
      if (!step.allFinite()) break;
      const double scale = std::min(1.0, 0.3 / std::max(1e-12, step.cwiseAbs().maxCoeff()));
      for (int j = 0; j < n; ++j) q[unknowns[j]] += scale * step[j];
    }
    const Eigen::VectorXd r = residual(q);
    lastResidual_ = r.cwiseAbs().maxCoeff();
    return lastResidual_ < 1e-8;
  }
  double lastResidual_ = 0;
  /// The blade angle whose spring torque balances the ground force at the tip: k (q - theta0)
  /// = J_q^T F (paper eq. springDamper, quasi-static, without damping). Fixed point: J
  /// changes little with q.
  void springBalance(Eigen::VectorXd& q, int tip, const Eigen::Vector3d& grf) {
    for (int it = 0; it < 50; ++it) {
      md_.setState(q, Eigen::VectorXd::Zero(model_.nq()));
      const Eigen::MatrixXd J = md_.workspace().pointJacobian(tip);  // 3 x nq
      const double Q = J.col(rspDof_).dot(grf);
      const double next = spring_.restAngle_rad + Q / spring_.stiffness_Nm_per_rad;
      const double change = std::abs(next - q[rspDof_]);
      q[rspDof_] = next;
      if (change < 1e-13) break;
    }
  }
  int rspDof() const { return rspDof_; }
  double restAngle() const { return rspDof_ >= 0 ? spring_.restAngle_rad : 0; }
  MultibodyDynamics& dynamics() { return md_; }

 private:
  const Model& model_;
  MultibodyDynamics md_;
  std::vector<int> translations_;
  int rspDof_ = -1;
  PassiveSpringDamper spring_;
};

/// The stance leg's coordinates the placement solves (hip flexion, knee; hip adduction in 3d).
std::vector<int> legDofs(const Model& model, const std::string& side, const Placement& pl) {
  const std::string s = side == "right" ? "_r" : "_l";
  std::vector<int> out = {model.dofIndex("hip" + s + "_flexion"), model.dofIndex("knee" + s)};
  if (pl.hasDof("hip" + s + "_adduction")) out.push_back(model.dofIndex("hip" + s + "_adduction"));
  // An intact foot's ankle shares the reach (a prosthesis' ankle follows its spring).
  if (pl.hasDof("ankle" + s + "_flexion")) out.push_back(model.dofIndex("ankle" + s + "_flexion"));
  return out;
}

}  // namespace

StandInMotion makeStandIn(const StandInSpec& spec, const Model& model, const fs::path& root) {
  const double g = model.description().gravity_m_s2;
  const double mass = model.totalMass();
  for (const std::string& p : spec.contactPoints)
    if (!model.hasPoint(p))
      throw InputError(spec.file, "timing.contact_points",
                       "model " + model.name() + " has no point \"" + p + "\"");
  for (const std::string& p : spec.landingPoints)
    if (!model.hasPoint(p))
      throw InputError(spec.file, "landing_points",
                       "model " + model.name() + " has no point \"" + p + "\"");

  // Phase starts up to the take-off's lift-off (the last flight's end comes from the landing).
  std::vector<double> start = {0, spec.startFlight_s};
  for (int c = 0; c < kContacts; ++c) {
    start.push_back(start.back() + spec.contact_s[c]);
    if (c + 1 < kContacts) start.push_back(start.back() + spec.flight_s[c]);
  }
  // start: f1, c1, f2, c2, f3, c3, f4 starts (7 entries)
  const JointTemplate joints(spec, model, root, start);
  Placement pl(model);
  const std::vector<int> ax = pl.axes();
  const Eigen::Vector3d gvec(0, 0, -g);
  // In the last flight the angular momentum about the CoM is constant (gravity has no moment
  // about it): the pelvis pitch is moved by dpitch(t) so that the template keeps the spec's
  // value. The momentum about the CoM does not depend on the translation, so this needs no
  // CoM design. The approach's short flights keep the sprint's own pitch (it was a real
  // flight). dpitch starts within the take-off contact as a quadratic ramp whose rate at the
  // lift-off is the flight's, so that the pitch has no kink there.
  const double dt = 1e-3;  // internal grid
  const int pitch = model.dofIndex("pelvis_pitch");
  // The sagittal angular momentum about the CoM over one step of the internal grid (at the
  // step's midpoint: second order).
  auto momentumAbout = [&](const Eigen::VectorXd& qa, const Eigen::VectorXd& qb) {
    MultibodyDynamics& md = pl.dynamics();
    md.setState((qa + qb) / 2, (qb - qa) / dt);
    return md.angularMomentumAboutCenterOfMass().y();
  };
  const int kLo = static_cast<int>(std::lround(start[6] / dt));
  const int horizon = kLo + static_cast<int>(2.0 / dt);
  std::vector<double> dpitchAt(horizon + 1, 0.0);
  double templateMomentum = 0;
  {
    {
      const Eigen::VectorXd a = joints(kLo * dt), b = joints((kLo + 1) * dt);
      templateMomentum = momentumAbout(a, b);
    }
    const double H = spec.flightAngularMomentum;
    auto flight = [&](double d0) {
      double d = d0;
      Eigen::VectorXd q = joints(kLo * dt);
      q[pitch] += d0;
      dpitchAt[kLo] = d0;
      for (int k = kLo; k < horizon; ++k) {
        Eigen::VectorXd qn = joints((k + 1) * dt);
        const double base = qn[pitch];
        auto residual = [&](double x) {
          qn[pitch] = base + x;
          return momentumAbout(q, qn) - H;
        };
        d = secant(residual, d, 1e-10 * (1 + std::abs(H)));
        qn[pitch] = base + d;
        dpitchAt[k + 1] = d;
        q = qn;
      }
    };
    flight(0);
    const double rate = (dpitchAt[kLo + 1] - dpitchAt[kLo]) / dt;
    const int ramp = static_cast<int>(std::lround(spec.contact_s.back() / 2 / dt));
    for (int k = kLo - ramp; k < kLo; ++k) {
      const double s = (k - (kLo - ramp)) * dt;
      dpitchAt[k] = rate * s * s / (2 * ramp * dt);
    }
    flight(rate * ramp * dt / 2);
  }
  auto tmpl = [&](double t) {
    Eigen::VectorXd q = joints(t);
    const double x = std::clamp(t / dt, 0.0, static_cast<double>(dpitchAt.size() - 1));
    const size_t i = std::min(static_cast<size_t>(x), dpitchAt.size() - 2);
    q[pitch] += dpitchAt[i] + (x - i) * (dpitchAt[i + 1] - dpitchAt[i]);
    return q;
  };

  // Offsets CoM - contact point of the template at touchdown and lift-off of each contact.
  auto offset = [&](double t, int c) {
    const Eigen::VectorXd q = tmpl(t);
    return Eigen::Vector3d(pl.com(q) - pl.point(q, model.pointIndex(spec.contactPoints[c])));
  };
  StandInMotion out;
  std::vector<std::array<AxisDesign, 3>> design(kContacts);
  Eigen::Vector3d comTd = offset(start[1], 0);  // anchor 1 at the origin
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  Eigen::Vector3d vTd = spec.touchdownVelocity;
  if (ax.size() == 2) vTd.y() = 0;
  std::vector<Eigen::Vector3d> comAtTd, velAtTd, comAtLo, velAtLo;
  for (int c = 0; c < kContacts; ++c) {
    const double t0 = start[2 * c + 1], T = spec.contact_s[c];
    // Horizontally (and laterally) the CoM goes where the lift-off pose puts it; vertically
    // the force's shape (skew r = a2 / a1) decides, and the stance leg reaches: with
    // kappa = (1 + r / 2) / 2, dz = A + kappa T vz_lo, A = vz_td T (1 - kappa) + (kappa - 1/2) g
    // T^2.
    Eigen::Vector3d comLo = anchor + offset(t0 + T, c);
    // Horizontally the braking-then-propulsion term a2 = -b g sets the displacement:
    // dx = vx_td T + T^2 (a1 / pi + a2 / (2 pi)), a1 = (vx_lo - vx_td) pi / (2 T).
    {
      const double a1 = (spec.liftoffVx[c] - vTd.x()) / T * M_PI / 2;
      const double a2 = -spec.horizontalForce_bw[c] * g;
      comLo.x() = comTd.x() + vTd.x() * T + T * T * (a1 / M_PI + a2 / (2 * M_PI));
    }
    // One vertical skew r -> the lift-off CoM and speed, the next anchor and the three axes.
    Eigen::Vector3d vLo, nextAnchor;
    std::array<AxisDesign, 3> axes;
    auto designWith = [&](double r) {
      Eigen::Vector3d lo = comLo;
      const double kappa = (1 + r / 2) / 2;
      const double A = vTd.z() * T * (1 - kappa) + (kappa - 0.5) * g * T * T;
      vLo = Eigen::Vector3d(spec.liftoffVx[c], 0, spec.takeoffVz);
      nextAnchor.setZero();
      if (c + 1 < kContacts) {
        // The vertical lift-off speed that lands the next contact point on the ground.
        const double Tf = spec.flight_s[c];
        const Eigen::Vector3d off = offset(start[2 * c + 3], c + 1);
        vLo.z() = (off.z() - comTd.z() - A + g * Tf * Tf / 2) / (kappa * T + Tf);
        lo.z() = comTd.z() + A + kappa * T * vLo.z();
        const Eigen::Vector3d comNext = lo + vLo * Tf + gvec * Tf * Tf / 2;
        nextAnchor = comNext - off;
        nextAnchor.z() = 0;
      } else {
        lo.z() = comTd.z() + A + kappa * T * vLo.z();
      }
      for (int ax3 = 0; ax3 < 3; ++ax3)
        axes[ax3] = AxisDesign::make(comTd[ax3], vTd[ax3], lo[ax3], vLo[ax3], gvec[ax3], T);
      return lo;
    };
    // The angular impulse of the designed force about the CoM over the contact (dH/dt =
    // (anchor - CoM) x F; gravity has no moment about the CoM).
    auto angularImpulse = [&]() {
      double J = 0;
      const int n = 200;
      for (int k = 0; k < n; ++k) {
        const double tt = (k + 0.5) * T / n;
        Eigen::Vector3d pos, force;
        for (int ax3 = 0; ax3 < 3; ++ax3) {
          pos[ax3] = axes[ax3].pos(tt);
          force[ax3] = mass * (axes[ax3].acc(tt) - gvec[ax3]);
        }
        J += (anchor - pos).cross(force).y() * T / n;
      }
      return J;
    };
    double skew = spec.verticalForceSkew[c];
    double templateChange = 0, designChange = 0;
    {
      const Eigen::VectorXd a0 = tmpl(t0), a1 = tmpl(t0 + dt), b0 = tmpl(t0 + T - dt),
                            b1 = tmpl(t0 + T);
      templateChange = momentumAbout(a0, a1) - momentumAbout(b0, b1);
      templateChange = -templateChange;
    }
    if (spec.matchAngularMomentum[c]) {
      // The skew whose force turns the body as much as the template turns over the contact
      // (bisection; the nearer end of [-0.5, 0.5] where none does), so that the contact's
      // poses and force agree in angular momentum as they do in linear momentum.
      auto f = [&](double r) {
        designWith(r);
        return angularImpulse() - templateChange;
      };
      double lo = -0.5, hi = 0.5, flo = f(lo), fhi = f(hi);
      if (flo * fhi > 0) {
        skew = std::abs(flo) < std::abs(fhi) ? lo : hi;
      } else {
        for (int it = 0; it < 50; ++it) {
          const double mid = (lo + hi) / 2, fm = f(mid);
          ((fm < 0) == (flo < 0) ? lo : hi) = mid;
          if ((fm < 0) == (flo < 0)) flo = fm;
        }
        skew = (lo + hi) / 2;
      }
    }
    comLo = designWith(skew);
    designChange = angularImpulse();
    StandInContact sc;
    sc.point = spec.contactPoints[c];
    sc.side = experiments::sideOfPoint(model, sc.point);
    sc.start_s = t0;
    sc.end_s = t0 + T;
    sc.anchor = anchor;
    sc.verticalForceSkew = skew;
    sc.templateAngularMomentumChange = templateChange;
    sc.designAngularImpulse = designChange;
    for (int a = 0; a < 3; ++a) {
      design[c][a] = axes[a];
      sc.force(a, 0) = mass * design[c][a].a1;
      sc.force(a, 1) = mass * design[c][a].a2;
    }
    // The vertical force a1 sin + a2 sin(2.) = sin (a1 + 2 a2 cos) pushes throughout iff
    // a1 >= 2 |a2|: the skew's range [-0.5, 0.5] (loadStandInSpec) guarantees it.
    sc.verticalImpulse_Ns = sc.force(2, 0) * 2 * T / M_PI;
    double peak = 0;
    for (int k = 0; k <= 200; ++k) {
      const double s = k / 200.0;
      peak = std::max(
          peak, sc.force(2, 0) * std::sin(M_PI * s) + sc.force(2, 1) * std::sin(2 * M_PI * s));
    }
    sc.peakVerticalForce_N = peak;
    out.contacts.push_back(sc);
    comAtTd.push_back(comTd);
    velAtTd.push_back(vTd);
    comAtLo.push_back(comLo);
    velAtLo.push_back(vLo);
    if (c + 1 < kContacts) {
      const double Tf = spec.flight_s[c];
      comTd = comLo + vLo * Tf + gvec * Tf * Tf / 2;
      vTd = vLo + gvec * Tf;
      anchor = nextAnchor;
    }
  }

  // The last flight: ballistic until the first landing point reaches the ground after the apex.
  const double tLo = start[6];
  const Eigen::Vector3d p0 = comAtLo.back(), v0 = velAtLo.back();
  auto flightCom = [&](double t) {
    return Eigen::Vector3d(p0 + v0 * (t - tLo) + gvec * (t - tLo) * (t - tLo) / 2);
  };
  auto lowestLanding = [&](double t) {
    Eigen::VectorXd q = tmpl(t);
    pl.placeCom(q, flightCom(t));
    double z = 1e9;
    for (const std::string& p : spec.landingPoints)
      z = std::min(z, pl.point(q, model.pointIndex(p)).z());
    return z;
  };
  const double apex = tLo + std::max(0.0, v0.z() / g);
  double tEnd = -1;
  for (double t = apex; t < tLo + 2.0; t += 1e-3)
    if (lowestLanding(t) <= 0) {
      double lo = t - 1e-3, hi = t;  // bisection to 1e-7 s
      while (hi - lo > 1e-7) {
        const double mid = (lo + hi) / 2;
        (lowestLanding(mid) <= 0 ? hi : lo) = mid;
      }
      tEnd = hi;
      break;
    }
  if (tEnd < 0)
    throw InputError(spec.file, "landing_points",
                     "no landing point reaches the ground within 2 s of the take-off");
  // The first flight: ballistic backwards from the first touchdown.
  const Eigen::Vector3d c1 = comAtTd.front(), v1 = velAtTd.front();
  const double tTd1 = start[1];

  // The designed CoM at any time.
  auto comAt = [&](double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& f,
                   int& contact) {
    contact = -1;
    f.setZero();
    if (t < tTd1) {
      const double dt = t - tTd1;
      p = c1 + v1 * dt + gvec * dt * dt / 2;
      v = v1 + gvec * dt;
      return;
    }
    for (int c = 0; c < kContacts; ++c) {
      const double t0 = start[2 * c + 1], t1 = t0 + spec.contact_s[c];
      if (t >= t0 && t <= t1) {
        contact = c;
        for (int a = 0; a < 3; ++a) {
          p[a] = design[c][a].pos(t - t0);
          v[a] = design[c][a].vel(t - t0);
          f[a] = mass * (design[c][a].acc(t - t0) - gvec[a]);
        }
        return;
      }
      const double next = c + 1 < kContacts ? start[2 * c + 3] : 1e9;
      if (t > t1 && t < next) {
        const double dt = t - t1;
        p = comAtLo[c] + velAtLo[c] * dt + gvec * dt * dt / 2;
        v = velAtLo[c] + gvec * dt;
        return;
      }
    }
  };

  // Horizontal shift: the take-off point at the spec's distance behind the board.
  const double shift = spec.takeoffPointX_m - out.contacts.back().anchor.x();
  // Every `every`-th step of the internal grid is written.
  const int every = static_cast<int>(std::lround(1.0 / (spec.rate_hz * dt)));
  if (std::abs(every * spec.rate_hz * dt - 1) > 1e-9)
    throw InputError(spec.file, "capture.rate_hz",
                     "expected a divisor of 1000 Hz (250, 200, 125, ...)");
  // The template's landing (tEnd) is where the pre-pass's poses land; the placed poses (with
  // the carried leg changes and the pitch that keeps the momentum) land within a few ms of it:
  // the pass below runs on to 0.15 s past it and stops at the first step whose lowest landing
  // point is on or below the ground.
  int steps = static_cast<int>(std::floor((tEnd + 0.15) / dt + 1e-9));
  Eigen::VectorXd warm = tmpl(0);
  // The ground points of a side: the foot's ball, heel and hallux, or the prosthesis' tip.
  auto footPoints = [&](const std::string& side) {
    const std::string sx = side == "right" ? "_r" : "_l";
    std::vector<int> pts;
    for (const char* n : {"toe", "heel", "hallux"})
      if (model.hasPoint(n + sx)) pts.push_back(model.pointIndex(n + sx));
    if (model.subject().prosthesis && toString(model.subject().prosthesis->side) == side)
      pts.push_back(model.pointIndex("rsp_tip"));
    return pts;
  };
  // The contact of the last placed step (`warm`), -1 in flight.
  int warmContact = -1;
  // The template at t placed on the designed CoM (and the contact point on its anchor).
  auto placeOnly = [&](Eigen::VectorXd& q, double t, int c, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& f) {
    if (c < 0) {
      pl.placeCom(q, p);
      return;
    }
    const StandInContact& sc = out.contacts[c];
    std::vector<int> floor;
    for (int fp : footPoints(sc.side))
      if (fp != model.pointIndex(sc.point)) floor.push_back(fp);
    const std::vector<int> leg = legDofs(model, sc.side, pl);
    const Eigen::VectorXd start = q;
    bool placed = pl.placeContact(q, p, model.pointIndex(sc.point), sc.anchor, leg, f,
                                  sc.point == "rsp_tip", floor);
    // The least change from the template can switch branch within a stance where the leg nears
    // full reach: the first nonamputee stand-in's take-off knee went 0.42 -> -0.24 rad within
    // 1 ms (hip 0.08 -> -0.30), 500 rad/s. A stance leg that would move faster than
    // kMaxStanceLegStep per step is placed again from the last step's leg, so that it follows
    // its branch (the template's least change resumes where the branches meet again).
    constexpr double kMaxStanceLegStep = 0.1;  // rad per 1 ms step: 100 rad/s
    auto legStep = [&](const Eigen::VectorXd& qq) {
      double m = 0;
      for (int d : leg) m = std::max(m, std::abs(qq[d] - warm[d]));
      return m;
    };
    if (placed && warmContact == c && legStep(q) > kMaxStanceLegStep) {
      Eigen::VectorXd again = start;
      for (int d : leg) again[d] = warm[d];
      if (pl.placeContact(again, p, model.pointIndex(sc.point), sc.anchor, leg, f,
                          sc.point == "rsp_tip", floor) &&
          legStep(again) < legStep(q))
        q = again;
    }
    if (!placed)
      throw InputError(spec.file, "key",
                       "contact " + std::to_string(c + 1) + " at t = " + formatNumber(t) +
                           " s: the stance leg cannot reach the contact point from the "
                           "designed CoM (left " +
                           formatNumber(pl.lastResidual_) + " m; knee " +
                           formatNumber(q[leg[1]] * 180 / M_PI) +
                           " deg); change the key poses or the phase times");
  };
  auto place = [&](double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& f,
                   const Eigen::VectorXd& extra) {
    Eigen::VectorXd q = tmpl(t) + extra;
    for (const char* n : {"pelvis_tx", "pelvis_ty", "pelvis_tz"})
      if (pl.hasDof(n)) q[model.dofIndex(n)] = warm[model.dofIndex(n)];
    int c = -1;
    comAt(t, p, v, f, c);
    if (pl.rspDof() >= 0) q[pl.rspDof()] = pl.restAngle();
    placeOnly(q, t, c, p, f);
    // A foot off the ground keeps 1 cm of clearance: where the template would put it lower
    // (the design's CoM is not the sprint's), its knee flexes by as much as that needs.
    constexpr double clearance = 0.01;
    // Not in the last flight, whose angular momentum the pitch keeps (the keys keep its
    // feet clear; tests/analysis/test_stand_in.cpp checks).
    const bool landing = t > start[6];
    for (const std::string side : {"right", "left"}) {
      if (landing || (c >= 0 && out.contacts[c].side == side)) continue;
      const std::vector<int> pts = footPoints(side);
      const int knee = model.dofIndex(side == "right" ? "knee_r" : "knee_l");
      auto gap = [&](double dk) {
        Eigen::VectorXd qq = q;
        qq[knee] += dk;
        placeOnly(qq, t, c, p, f);
        double z = 1e9;
        for (int fp : pts) z = std::min(z, pl.point(qq, fp).z());
        return z - clearance;
      };
      if (gap(0) >= 0) continue;
      q[knee] += secant(gap, 0.0, 1e-9, 0.05, 0.0);
      placeOnly(q, t, c, p, f);
    }
    warm = q;
    warmContact = c;
    return q;
  };
  const int frames = steps / every + 1;
  Eigen::VectorXd landingPose;
  out.time.resize(frames);
  out.q.resize(frames, model.nq());
  out.com.resize(frames, 3);
  out.comVelocity.resize(frames, 3);
  out.grf.resize(frames, 3);
  // Where the stance leg had to leave the template to reach (the design's lift-off CoM is not
  // the template's), the change fades out over the next 120 ms of flight instead of jumping
  // back at the lift-off.
  constexpr double fade_s = 0.12;
  Eigen::VectorXd carried = Eigen::VectorXd::Zero(model.nq()), qPrev;
  double carriedFrom = -1, tPrev = 0, delta = 0;
  int cPrev = -1;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    Eigen::Vector3d p, v, f;
    int c = -1;
    comAt(t, p, v, f, c);
    if (c < 0 && cPrev >= 0) {
      carried.setZero();
      const Eigen::VectorXd base = tmpl(tPrev);
      for (int d : legDofs(model, out.contacts[cPrev].side, pl)) carried[d] = qPrev[d] - base[d];
      carriedFrom = tPrev;
    }
    Eigen::VectorXd extra = Eigen::VectorXd::Zero(model.nq());
    if (c < 0 && carriedFrom >= 0) extra = carried * (1 - smoothstep((t - carriedFrom) / fade_s));
    Eigen::VectorXd q;
    if (c < 0 && t > tLo + 1e-9 && qPrev.size()) {
      // The last flight keeps the spec's angular momentum about the CoM with the poses as
      // placed (a pitch offset on top of the pre-pass's, by secant).
      auto residual = [&](double x) {
        Eigen::VectorXd e = extra;
        e[pitch] += x;
        q = place(t, p, v, f, e);
        return momentumAbout(qPrev, q) - spec.flightAngularMomentum;
      };
      delta = secant(residual, delta, 1e-10);
      extra[pitch] += delta;
    }
    q = place(t, p, v, f, extra);
    bool landed = false;
    if (c < 0 && t > start[6] + std::max(0.0, velAtLo.back().z() / g)) {
      double zmin = 1e9;
      for (const std::string& lp : spec.landingPoints)
        zmin = std::min(zmin, pl.point(q, model.pointIndex(lp)).z());
      landed = zmin <= 0;
    }
    if (landed) {
      steps = k;
      tEnd = t;
      landingPose = q;
    }
    if (k % every == 0) {
      const int r = k / every;
      out.time[r] = t;
      out.q.row(r) = q.transpose();
      out.q(r, model.dofIndex("pelvis_tx")) += shift;
      out.com.row(r) = (p + Eigen::Vector3d(shift, 0, 0)).transpose();
      out.comVelocity.row(r) = v.transpose();
      out.grf.row(r) = f.transpose();
    }
    qPrev = q;
    tPrev = t;
    cPrev = c;
    if (landed) break;
  }
  if (landingPose.size() == 0)
    throw InputError(spec.file, "landing_points",
                     "the placed motion does not land within 0.15 s of the template's landing");
  {
    const int kept = steps / every + 1;
    out.time.conservativeResize(kept);
    out.q.conservativeResize(kept, Eigen::NoChange);
    out.com.conservativeResize(kept, Eigen::NoChange);
    out.comVelocity.conservativeResize(kept, Eigen::NoChange);
    out.grf.conservativeResize(kept, Eigen::NoChange);
  }
  for (StandInContact& sc : out.contacts) sc.anchor.x() += shift;
  out.phaseTimes = start;
  out.phaseTimes.push_back(tEnd);

  // Characteristics (docs/stand_ins.md).
  nlohmann::json ch;
  auto vec = [](const Eigen::Vector3d& v, double dx = 0) {
    return nlohmann::json::array({v.x() + dx, v.y(), v.z()});
  };
  ch["contact_times_s"] = spec.contact_s;
  std::vector<double> flights = {spec.startFlight_s};
  for (double f : spec.flight_s) flights.push_back(f);
  flights.push_back(tEnd - tLo);
  ch["flight_times_s"] = flights;
  ch["flight_times_note"] =
      "the first is the window's part of the flight before contact 1; the last ends at the landing";
  nlohmann::json cs = nlohmann::json::array();
  for (int c = 0; c < kContacts; ++c) {
    const StandInContact& sc = out.contacts[c];
    nlohmann::json e;
    e["point"] = sc.point;
    e["side"] = sc.side;
    e["start_s"] = sc.start_s;
    e["end_s"] = sc.end_s;
    e["anchor_m"] = vec(sc.anchor);
    e["com_touchdown_m"] = vec(comAtTd[c], shift);
    e["com_velocity_touchdown_mps"] = vec(velAtTd[c]);
    e["com_liftoff_m"] = vec(comAtLo[c], shift);
    e["com_velocity_liftoff_mps"] = vec(velAtLo[c]);
    e["design_peak_vertical_grf_N"] = sc.peakVerticalForce_N;
    e["design_peak_vertical_grf_bw"] = sc.peakVerticalForce_N / (mass * g);
    e["design_vertical_impulse_Ns"] = sc.verticalImpulse_Ns;
    e["design_vertical_force_skew"] = sc.verticalForceSkew;
    e["template_angular_momentum_change_kgm2_s"] = sc.templateAngularMomentumChange;
    e["design_angular_impulse_kgm2_s"] = sc.designAngularImpulse;
    double zmin = 1e9;
    for (Eigen::Index k = 0; k < out.time.size(); ++k)
      if (out.time[k] >= sc.start_s && out.time[k] <= sc.end_s)
        zmin = std::min(zmin, out.com(k, 2));
    e["com_lowest_m"] = zmin;
    if (c > 0) e["step_length_m"] = sc.anchor.x() - out.contacts[c - 1].anchor.x();
    cs.push_back(e);
  }
  ch["contacts"] = cs;
  const double takeoffAngle = std::atan2(v0.z(), v0.x()) * 180 / M_PI;
  ch["takeoff_angle_deg"] = takeoffAngle;
  ch["takeoff_com_velocity_mps"] = {v0.x(), v0.z()};
  const Eigen::Vector3d landing = flightCom(tEnd);
  ch["landing_com_m"] = vec(landing, shift);
  ch["landing_s"] = tEnd;
  // After Willwacher et al. (2017) and Hay's split (take-off, flight, landing distance): the
  // CoM ahead of the board at lift-off, its parabolic flight down to its height at the
  // landing (exact here: the last flight is that parabola) and the landing point ahead of the
  // CoM then: the first landing point's x at the landing.
  double landingX = -1e9;
  {
    const Eigen::VectorXd& q = landingPose;
    double zmin = 1e9;
    for (const std::string& p : spec.landingPoints) {
      const Eigen::Vector3d x = pl.point(q, model.pointIndex(p));
      if (x.z() < zmin) {
        zmin = x.z();
        landingX = x.x();
        ch["landing_point"] = p;
      }
    }
  }
  ch["takeoff_distance_m"] = p0.x() + shift;
  ch["flight_distance_m"] = landing.x() - p0.x();
  ch["landing_distance_m"] = landingX - landing.x();
  ch["jump_distance_parabolic_m"] = landingX + shift;
  ch["board_x_m"] = 0.0;
  ch["flight_angular_momentum_kgm2_s"] = spec.flightAngularMomentum;
  ch["template_takeoff_angular_momentum_kgm2_s"] = templateMomentum;
  out.characteristics = ch;
  return out;
}

namespace {
/// Standard normal deviates from mt19937 by Box-Muller: mt19937 is specified exactly by the
/// standard, std::normal_distribution is not (its output differs between libraries).
class Gaussian {
 public:
  explicit Gaussian(unsigned seed) : rng_(seed) {}
  double operator()() {
    if (has_) {
      has_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(rng_()) + 1.0) / 4294967297.0;
    const double u2 = static_cast<double>(rng_()) / 4294967296.0;
    const double r = std::sqrt(-2 * std::log(u1));
    spare_ = r * std::sin(2 * M_PI * u2);
    has_ = true;
    return r * std::cos(2 * M_PI * u2);
  }

 private:
  std::mt19937 rng_;
  bool has_ = false;
  double spare_ = 0;
};
}  // namespace

c3d::WriteData standInMarkers(const StandInSpec& spec, const StandInMotion& motion,
                              const Model& model, const MarkerSet& set) {
  c3d::WriteData w;
  w.pointRate_hz = spec.rate_hz;
  w.pointUnits = "mm";
  std::vector<std::pair<int, Eigen::Vector3d>> on;
  for (const MarkerSetEntry& m : set.markers) {
    bool has = false;
    for (const SegmentInfo& s : model.segments()) has = has || s.name == m.segment;
    if (!has) continue;
    w.pointLabels.push_back(m.labels.front());
    on.emplace_back(model.segmentIndex(m.segment), m.position_m);
  }
  const int frames = static_cast<int>(motion.time.size());
  w.points.resize(frames, 3 * static_cast<Eigen::Index>(on.size()));
  ModelWorkspace ws(model);
  Gaussian noise(spec.seed);
  for (int k = 0; k < frames; ++k) {
    ws.setQ(motion.q.row(k).transpose());
    for (size_t i = 0; i < on.size(); ++i) {
      const Eigen::Vector3d x = ws.stationPosition(on[i].first, on[i].second);
      for (int a = 0; a < 3; ++a)
        w.points(k, 3 * static_cast<Eigen::Index>(i) + a) = x[a] + spec.markerNoise_m * noise();
    }
  }
  for (const StandInContact& c : motion.contacts) {
    const std::string ctx = c.side == "right" ? "Right" : "Left";
    w.events.push_back({"Foot Strike", ctx, "stand-in design", c.start_s});
    w.events.push_back({"Foot Off", ctx, "stand-in design", c.end_s});
  }
  return w;
}

}  // namespace longjump::analysis
