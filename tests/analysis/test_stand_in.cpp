// The stand-in long jumps (analysis/stand_in.hpp, docs/stand_ins.md) against the physics they
// are built to keep, and against the committed files: the CoM is ballistic in flight and
// moved by the designed ground force in contact, the contact point stays where it touched
// down, the last flight keeps its angular momentum, a prosthesis' spring balances the force,
// and the committed references/longjump-* files are what the spec makes today.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "analysis/stand_in.hpp"
#include "common/paths.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "io/c3d.hpp"
#include "io/markerset.hpp"
#include "io/table.hpp"
#include "model/workspace.hpp"
#include "support/errors.hpp"
#include "support/models.hpp"

using namespace longjump;
using longjump::test::errorOf;
using longjump::test::model;
namespace fs = std::filesystem;

namespace {

struct Built {
  analysis::StandInSpec spec;
  analysis::StandInMotion motion;
};

fs::path specFile(const std::string& athlete) {
  return defaultProjectRoot() / "references" / ("longjump-" + athlete) / "stand_in.toml";
}

const Built& built(const std::string& athlete, Variant v) {
  static std::map<std::pair<std::string, int>, Built> cache;
  auto key = std::make_pair(athlete, static_cast<int>(v));
  auto it = cache.find(key);
  if (it == cache.end()) {
    Built b;
    b.spec = analysis::loadStandInSpec(specFile(athlete));
    b.motion = analysis::makeStandIn(b.spec, model(athlete, v), defaultProjectRoot());
    it = cache.emplace(key, std::move(b)).first;
  }
  return it->second;
}

int contactAt(const analysis::StandInMotion& m, double t) {
  for (size_t c = 0; c < m.contacts.size(); ++c)
    if (t > m.contacts[c].start_s + 1e-9 && t < m.contacts[c].end_s - 1e-9)
      return static_cast<int>(c);
  return -1;
}

const std::vector<std::pair<std::string, Variant>> kAll = {{"nonamputee", Variant::TwoDPlus},
                                                           {"nonamputee", Variant::ThreeD},
                                                           {"amputee", Variant::TwoDPlus},
                                                           {"amputee", Variant::ThreeD}};

}  // namespace

// The CoM of the frames (from q, not from the design) accelerates with gravity alone in
// flight and with (designed force)/m - g in contact: second differences of the model's CoM
// against the design.
TEST(StandIn, CenterOfMassFollowsGravityAndTheDesignedForce) {
  for (const auto& [athlete, v] : kAll) {
    const Model& m = model(athlete, v);
    const analysis::StandInMotion& s = built(athlete, v).motion;
    MultibodyDynamics md(m);
    std::vector<Eigen::Vector3d> com;
    for (Eigen::Index k = 0; k < s.time.size(); ++k) {
      md.setState(s.q.row(k).transpose(), Eigen::VectorXd::Zero(m.nq()));
      com.push_back(md.centerOfMass());
    }
    const double h = s.time[1] - s.time[0];
    double worstFlight = 0, worstContact = 0;
    for (Eigen::Index k = 1; k + 1 < s.time.size(); ++k) {
      const Eigen::Vector3d a = (com[k + 1] - 2 * com[k] + com[k - 1]) / (h * h);
      const int c = contactAt(s, s.time[k]);
      const bool nearEvent = contactAt(s, s.time[k - 1]) != c || contactAt(s, s.time[k + 1]) != c;
      if (nearEvent) continue;
      const Eigen::Vector3d expected =
          s.grf.row(k).transpose() / m.totalMass() - Eigen::Vector3d(0, 0, 9.81);
      // 2d+: the sagittal components; the model's CoM has a small lateral part from the arms.
      const double e = std::max(std::abs(a.x() - expected.x()), std::abs(a.z() - expected.z()));
      (c < 0 ? worstFlight : worstContact) = std::max(c < 0 ? worstFlight : worstContact, e);
    }
    // Second differences of a smooth path at 4 ms: O(h^2 a'''') ~ 0.1 m/s^2 in contact.
    EXPECT_LT(worstFlight, 0.05) << athlete << " " << toString(v);
    EXPECT_LT(worstContact, 1.0) << athlete << " " << toString(v);
  }
}

TEST(StandIn, ContactPointStaysWhereItTouchedDown) {
  for (const auto& [athlete, v] : kAll) {
    const Model& m = model(athlete, v);
    const analysis::StandInMotion& s = built(athlete, v).motion;
    ModelWorkspace ws(m);
    double worst = 0;
    int frames = 0;
    for (Eigen::Index k = 0; k < s.time.size(); ++k) {
      const int c = contactAt(s, s.time[k]);
      if (c < 0) continue;
      ws.setQ(s.q.row(k).transpose());
      const Eigen::Vector3d p = ws.pointPosition(m.pointIndex(s.contacts[c].point));
      // 2d+ holds x and z (the lateral offset of a foot is the model's, not constrained).
      for (int a : v == Variant::ThreeD ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 2})
        worst = std::max(worst, std::abs(p[a] - s.contacts[c].anchor[a]));
      ++frames;
    }
    EXPECT_GT(frames, 60);
    EXPECT_LT(worst, 1e-7) << athlete << " " << toString(v);
    EXPECT_NEAR(s.contacts.back().anchor.x(), built(athlete, v).spec.takeoffPointX_m, 1e-9);
  }
}

// Gravity has no moment about the CoM: in the last flight the sagittal angular momentum
// about it (central differences of the frames) stays the spec's.
TEST(StandIn, LastFlightKeepsItsAngularMomentum) {
  for (const auto& [athlete, v] : kAll) {
    const Model& m = model(athlete, v);
    const Built& b = built(athlete, v);
    const analysis::StandInMotion& s = b.motion;
    MultibodyDynamics md(m);
    const double h = s.time[1] - s.time[0];
    const double lo = s.contacts.back().end_s;
    double worst = 0;
    for (Eigen::Index k = 1; k + 1 < s.time.size(); ++k) {
      if (s.time[k - 1] < lo + 1e-9) continue;
      const Eigen::VectorXd qd = (s.q.row(k + 1) - s.q.row(k - 1)).transpose() / (2 * h);
      md.setState(s.q.row(k).transpose(), qd);
      const double e =
          std::abs(md.angularMomentumAboutCenterOfMass().y() - b.spec.flightAngularMomentum);
      worst = std::max(worst, e);
    }
    // kg m^2/s; the body's pitch inertia is about 15 kg m^2, so 0.3 is 0.02 rad/s.
    EXPECT_LT(worst, 0.3) << athlete << " " << toString(v);
  }
}

// On the prosthesis the blade's angle balances the designed force: k (q - theta0) = J^T F.
TEST(StandIn, ProsthesisSpringBalancesTheDesignedForce) {
  const Model& m = model("amputee", Variant::TwoDPlus);
  const analysis::StandInMotion& s = built("amputee", Variant::TwoDPlus).motion;
  ModelWorkspace ws(m);
  const int rsp = m.dofIndex("rsp_ankle");
  const PassiveSpringDamper& spring = *m.passiveAnkle();
  double worst = 0, largest = 0;
  for (Eigen::Index k = 0; k < s.time.size(); ++k) {
    const int c = contactAt(s, s.time[k]);
    if (c < 0 || s.contacts[c].point != "rsp_tip") continue;
    ws.setQ(s.q.row(k).transpose());
    const double Q =
        ws.pointJacobian(m.pointIndex("rsp_tip")).col(rsp).dot(s.grf.row(k).transpose());
    const double springTorque = spring.stiffness_Nm_per_rad * (s.q(k, rsp) - spring.restAngle_rad);
    worst = std::max(worst, std::abs(springTorque - Q));
    largest = std::max(largest, std::abs(Q));
  }
  EXPECT_GT(largest, 100.0);  // N m: the blade is loaded
  EXPECT_LT(worst, 1e-6);
}

// The legs of the stand-in with BKA stay within the model's anatomical ranges in every frame
// (DofInfo lower/upper). Its first version folded the residual knee backwards on the blade (-1.1
// rad in the take-off; docs/stand_ins.md, "On a blade"), and the IK of its C3D could not follow.
// The stand-in without BKA is not held to this yet: its intact take-off knee reaches -0.24 rad
// and its ankle 0.69 rad of dorsiflexion (references/longjump-nonamputee/README.md); the arms'
// key poses of both overshoot the shoulder's range in the last flight (docs/stand_ins.md).
TEST(StandIn, TheAmputeesLegsStayWithinTheAnatomicalRanges) {
  for (Variant v : {Variant::TwoDPlus, Variant::ThreeD}) {
    const Model& m = model("amputee", v);
    const analysis::StandInMotion& s = built("amputee", v).motion;
    for (int d = 0; d < m.nq(); ++d) {
      const DofInfo& info = m.dofs()[d];
      const bool leg = info.name.rfind("hip_", 0) == 0 || info.name.rfind("knee_", 0) == 0 ||
                       info.name.rfind("ankle_", 0) == 0 || info.name.rfind("rsp_", 0) == 0;
      if (!leg) continue;
      EXPECT_GE(s.q.col(d).minCoeff(), info.lower - 1e-9) << info.name << " " << toString(v);
      EXPECT_LE(s.q.col(d).maxCoeff(), info.upper + 1e-9) << info.name << " " << toString(v);
    }
    // On the flexed branch in the take-off: the knee bends while the blade is loaded.
    const int knee = m.dofIndex("knee_r");
    double deepest = -1;
    for (Eigen::Index k = 0; k < s.time.size(); ++k)
      if (contactAt(s, s.time[k]) == 2) deepest = std::max(deepest, s.q(k, knee));
    EXPECT_GT(deepest, 0.5) << toString(v);
  }
}

TEST(StandIn, TheNonamputeesStanceLegsStayOnTheirBranchAndTheirKneesInRange) {
  // The first stand-in straightened the take-off knee to -0.24 rad (range from -0.1) by a
  // branch switch of the least change: 0.66 rad in one 4 ms frame (165 rad/s).
  for (Variant v : {Variant::TwoDPlus, Variant::ThreeD}) {
    const Model& m = model("nonamputee", v);
    const analysis::StandInMotion& s = built("nonamputee", v).motion;
    for (const char* name : {"hip_r_flexion", "knee_r", "hip_l_flexion", "knee_l"}) {
      const int d = m.dofIndex(name);
      const DofInfo& info = m.dofs()[d];
      EXPECT_GE(s.q.col(d).minCoeff(), info.lower - 1e-9) << name << " " << toString(v);
      EXPECT_LE(s.q.col(d).maxCoeff(), info.upper + 1e-9) << name << " " << toString(v);
    }
    double fastest = 0;
    for (Eigen::Index k = 1; k < s.time.size(); ++k) {
      const int c = contactAt(s, s.time[k]);
      if (c < 0 || contactAt(s, s.time[k - 1]) != c) continue;
      const std::string side = s.contacts[c].side == "right" ? "_r" : "_l";
      for (const std::string& n : {"hip" + side + "_flexion", "knee" + side}) {
        const int d = m.dofIndex(n);
        fastest =
            std::max(fastest, std::abs(s.q(k, d) - s.q(k - 1, d)) / (s.time[k] - s.time[k - 1]));
      }
    }
    EXPECT_LT(fastest, 50.0) << "rad/s, " << toString(v);
  }
}

TEST(StandIn, MeetsThePapersTakeoffAngles) {
  // Paper, "Numerical Results": 16.38 deg (without BKA) and 20.25 deg (with BKA).
  for (const auto& [athlete, v] : kAll) {
    const double angle =
        built(athlete, v).motion.characteristics["takeoff_angle_deg"].get<double>();
    EXPECT_NEAR(angle, athlete == "amputee" ? 20.25 : 16.38, 0.05) << athlete;
    const double d =
        built(athlete, v).motion.characteristics["jump_distance_parabolic_m"].get<double>();
    EXPECT_NEAR(d, athlete == "amputee" ? 8.29 : 7.58, 0.2) << athlete;  // paper: 8.29, 7.58 m
  }
}

TEST(StandIn, ALegThatCannotReachSaysWhereAndWhatToChange) {
  analysis::StandInSpec spec = analysis::loadStandInSpec(specFile("nonamputee"));
  spec.takeoffVz = 6.0;  // lifts the CoM farther than the stance leg reaches
  const std::string e = errorOf([&] {
    analysis::makeStandIn(spec, model("nonamputee", Variant::TwoDPlus), defaultProjectRoot());
  });
  EXPECT_NE(e.find("contact 3"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot reach"), std::string::npos) << e;
}

// The committed stand-ins are what their specs make with today's code (scripts/
// make_stand_ins.sh): coordinates to 1e-9 (the CSV's 17 digits), the C3D's markers to its
// float precision.
TEST(StandIn, RebuildsTheCommittedFiles) {
  for (const auto& [athlete, v] : kAll) {
    const Model& m = model(athlete, v);
    const analysis::StandInMotion& s = built(athlete, v).motion;
    const fs::path dir = defaultProjectRoot() / "references" / ("longjump-" + athlete);
    const Table t =
        Table::readCsv(dir / (v == Variant::ThreeD ? "longjump_3d.csv" : "longjump_2dplus.csv"));
    ASSERT_EQ(t.rows(), s.time.size()) << athlete;
    double worst = 0;
    for (const DofInfo& d : m.dofs())
      worst =
          std::max(worst, (t.column(d.name) - s.q.col(m.dofIndex(d.name))).cwiseAbs().maxCoeff());
    EXPECT_LT(worst, 1e-9) << athlete << " " << toString(v);
    if (v != Variant::ThreeD) continue;
    const analysis::StandInSpec& spec = built(athlete, v).spec;
    const MarkerSet set = loadMarkerSet(resolveMarkerSetFile(spec.markerSet, defaultProjectRoot()))
                              .scaledTo(m.subject().height_m);
    const c3d::WriteData w = analysis::standInMarkers(spec, s, m, set);
    const c3d::File f = c3d::File::read(dir / "longjump.c3d");
    ASSERT_EQ(f.pointLabels.size(), w.pointLabels.size());
    double worstMarker = 0;
    for (size_t i = 0; i < w.pointLabels.size(); ++i) {
      const Eigen::MatrixXd x = f.trajectory(w.pointLabels[i]);
      worstMarker =
          std::max(worstMarker, (x - w.points.middleCols(3 * i, 3)).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worstMarker, 1e-6) << athlete;  // m; floats of mm
  }
}
