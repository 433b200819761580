#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "common/error.hpp"
#include "model/anthropometry.hpp"
#include "model/workspace.hpp"
#include "support/models.hpp"

using namespace longjump;
using longjump::test::kAllModels;
using longjump::test::model;

namespace {
bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
std::vector<std::string> dofNames(const Model& m) {
  std::vector<std::string> out;
  for (const auto& d : m.dofs()) out.push_back(d.name);
  return out;
}
const SegmentInfo& segment(const Model& m, const std::string& name) {
  return m.segments()[m.segmentIndex(name)];
}
}  // namespace

TEST(Model, DegreesOfFreedomMatchThePaper) {
  EXPECT_EQ(model("nonamputee", Variant::ThreeD).nq(), 31);
  EXPECT_EQ(model("amputee", Variant::ThreeD).nq(), 30);
  EXPECT_EQ(model("nonamputee", Variant::TwoDPlus).nq(), 20);
  EXPECT_EQ(model("amputee", Variant::TwoDPlus).nq(), 20);
  // Actuated: every internal joint coordinate except the RSP ankle (docs/coordinates.md).
  EXPECT_EQ(model("nonamputee", Variant::ThreeD).numActuated(), 25);
  EXPECT_EQ(model("amputee", Variant::ThreeD).numActuated(), 23);
  EXPECT_EQ(model("nonamputee", Variant::TwoDPlus).numActuated(), 17);
  EXPECT_EQ(model("amputee", Variant::TwoDPlus).numActuated(), 16);
}

TEST(Model, SixteenSegmentsAndTheProsthesis) {
  const Model& na = model("nonamputee", Variant::ThreeD);
  EXPECT_EQ(na.segments().size(), 16u);
  for (const char* s : {"head", "upper_trunk", "mid_trunk", "lower_trunk", "upper_arm_r",
                        "forearm_l", "hand_r", "thigh_l", "shank_r", "foot_l"})
    EXPECT_NO_THROW(na.segmentIndex(s)) << s;
  const Model& a = model("amputee", Variant::ThreeD);
  // The right foot goes, the RSP's three segments come: 18 bodies.
  EXPECT_EQ(a.segments().size(), 18u);
  EXPECT_THROW(a.segmentIndex("foot_r"), InputError);
  for (const char* s : {"rsp_upper", "rsp_middle", "rsp_lower"}) EXPECT_NO_THROW(a.segmentIndex(s));
}

TEST(Model, NamesFollowTheConventions) {
  const auto na3 = dofNames(model("nonamputee", Variant::ThreeD));
  for (const char* d : {"pelvis_tx",
                        "pelvis_ty",
                        "pelvis_tz",
                        "pelvis_pitch",
                        "pelvis_yaw",
                        "pelvis_roll",
                        "lumbar_flexion",
                        "lumbar_bending",
                        "lumbar_rotation",
                        "thoracic",
                        "neck",
                        "hip_r_flexion",
                        "hip_l_adduction",
                        "hip_r_rotation",
                        "knee_l",
                        "ankle_r_flexion",
                        "ankle_l_inversion",
                        "shoulder_r_flexion",
                        "shoulder_l_adduction",
                        "shoulder_r_rotation",
                        "elbow_l"})
    EXPECT_TRUE(has(na3, d)) << d;
  const auto a2 = dofNames(model("amputee", Variant::TwoDPlus));
  EXPECT_TRUE(has(a2, "rsp_ankle"));
  EXPECT_FALSE(has(a2, "ankle_r_flexion"));
  EXPECT_TRUE(has(a2, "ankle_l_flexion"));
  EXPECT_TRUE(has(a2, "shoulder_l_rotation"));  // 2d+ keeps three shoulder axes
  EXPECT_FALSE(has(a2, "hip_r_adduction"));
  const Model& a3 = model("amputee", Variant::ThreeD);
  for (const char* p : {"rsp_tip", "toe_l", "heel_l", "hallux_l", "hand_r", "hand_l", "head"})
    EXPECT_TRUE(a3.hasPoint(p)) << p;
  EXPECT_FALSE(a3.hasPoint("toe_r"));
  EXPECT_FALSE(a3.hasPoint("hallux_r"));
  const Model& na = model("nonamputee", Variant::TwoDPlus);
  for (const char* p :
       {"toe_r", "heel_r", "hallux_r", "toe_l", "heel_l", "hallux_l", "hand_r", "hand_l", "head"})
    EXPECT_TRUE(na.hasPoint(p)) << p;
  // The hallux is the foot's distal end: ahead of the ball on the sole, one foot length from
  // the heel.
  ModelWorkspace ws(na);
  ws.setQ(na.referenceQ());
  const Eigen::Vector3d hallux = ws.pointPosition(na.pointIndex("hallux_r")),
                        ball = ws.pointPosition(na.pointIndex("toe_r")),
                        heel = ws.pointPosition(na.pointIndex("heel_r"));
  EXPECT_GT(hallux.x(), ball.x() + 0.02);
  EXPECT_NEAR(hallux.z(), ball.z(), 1e-12);
  EXPECT_NEAR(hallux.x() - heel.x(), na.segments()[na.segmentIndex("foot_r")].length_m, 1e-12);
}

TEST(Model, TheRspAnkleIsPassiveAndCarriesTheSubjectsSpring) {
  for (Variant v : {Variant::ThreeD, Variant::TwoDPlus}) {
    const Model& a = model("amputee", v);
    int rsp = a.dofIndex("rsp_ankle");
    EXPECT_FALSE(a.dofs()[rsp].actuated);
    EXPECT_TRUE(a.dofs()[rsp].passiveSpring);
    EXPECT_FALSE(has(a.actuatorNames(), "rsp_ankle"));
    ASSERT_TRUE(a.passiveAnkle().has_value());
    EXPECT_EQ(a.passiveAnkle()->dof, rsp);
    EXPECT_DOUBLE_EQ(a.passiveAnkle()->stiffness_Nm_per_rad, 3150.0);
    // tau_F = -d qdot - k (q - theta0), eq. springDamper.
    const auto& s = *a.passiveAnkle();
    EXPECT_DOUBLE_EQ(s.torque(0.1, 0.0), -315.0);
    EXPECT_DOUBLE_EQ(s.torque(0.0, 2.0), -2.0 * s.damping_Nms_per_rad);
  }
  EXPECT_FALSE(model("nonamputee", Variant::ThreeD).passiveAnkle().has_value());
}

TEST(Model, TotalMassEqualsTheSubjectsMass) {
  for (const auto& c : kAllModels) {
    const Model& m = model(c.subject, c.variant);
    EXPECT_NEAR(m.totalMass(), m.subject().mass_kg, 1e-12 * m.subject().mass_kg) << m.name();
  }
}

TEST(Model, SegmentsAreDeLevaFractionsOfTheSubject) {
  Anthropometry deLeva = Anthropometry::load(defaultProjectRoot());
  const Model& m = model("nonamputee", Variant::ThreeD);
  const double H = 1.83, mass = 84.1, Href = 1.741;
  // de Leva's male fractions sum to exactly 100 %: thigh 14.16 %, length 422.2 mm of 1741 mm.
  EXPECT_NEAR(deLeva.totalMassFraction(Sex::Male), 1.0, 1e-12);
  EXPECT_NEAR(segment(m, "thigh_r").mass_kg, 0.1416 * mass, 1e-9);
  EXPECT_NEAR(segment(m, "thigh_l").length_m, 0.4222 * H / Href, 1e-12);
  EXPECT_NEAR(segment(m, "shank_r").mass_kg, 0.0433 * mass, 1e-9);
  EXPECT_NEAR(segment(m, "upper_arm_l").mass_kg, 0.0271 * mass, 1e-9);
  EXPECT_NEAR(segment(m, "upper_trunk").mass_kg, 0.1596 * mass, 1e-9);
  EXPECT_NEAR(segment(m, "foot_r").length_m, 0.2581 * H / Href, 1e-12);
  // Thigh CoM 40.95 % from the hip; pitch inertia from the transverse radius 32.9 %.
  const auto& thigh = segment(m, "thigh_r");
  EXPECT_NEAR(thigh.com_m.z(), -0.4095 * thigh.length_m, 1e-12);
  EXPECT_NEAR(thigh.inertia_kgm2.y(), thigh.mass_kg * std::pow(0.329 * thigh.length_m, 2), 1e-12);
  // The amputee's stump keeps its share of the shank; the RSP has the file's masses.
  const Model& a = model("amputee", Variant::ThreeD);
  const auto& p = *a.subject().prosthesis;
  EXPECT_NEAR(segment(a, "shank_r").mass_kg, p.residualMassFraction * segment(a, "shank_l").mass_kg,
              1e-12);
  EXPECT_DOUBLE_EQ(segment(a, "rsp_lower").mass_kg, p.lower.mass_kg);
  EXPECT_DOUBLE_EQ(segment(a, "shank_r").length_m, p.residualLength_m);
  // Both legs of the amputee scale by the same intact-body mass: thigh ratio to de Leva.
  EXPECT_NEAR(segment(a, "thigh_r").mass_kg / segment(a, "head").mass_kg, 14.16 / 6.94, 1e-12);
}

TEST(Model, StandingHeightWithinTwoPercent) {
  for (const auto& c : kAllModels) {
    const Model& m = model(c.subject, c.variant);
    EXPECT_NEAR(m.standingHeight(), m.subject().height_m, 0.02 * m.subject().height_m) << m.name();
  }
}

TEST(Model, ReferencePostureStandsOnTheSoles) {
  for (const auto& c : kAllModels) {
    const Model& m = model(c.subject, c.variant);
    ModelWorkspace ws(m);
    ws.setQ(m.referenceQ());
    for (const char* p : {"toe_l", "heel_l"})
      EXPECT_NEAR(ws.pointPosition(m.pointIndex(p)).z(), 0, 1e-12);
    const char* right = m.subject().hasAmputation() ? "rsp_tip" : "toe_r";
    EXPECT_NEAR(ws.pointPosition(m.pointIndex(right)).z(), 0, 1e-3) << m.name();
    EXPECT_GT(ws.pointPosition(m.pointIndex("toe_l")).x(),
              ws.pointPosition(m.pointIndex("heel_l")).x());
    // Right side is -y.
    EXPECT_LT(ws.pointPosition(m.pointIndex("hand_r")).y(), 0);
    EXPECT_GT(ws.pointPosition(m.pointIndex("hand_l")).y(), 0);
  }
}

TEST(Model, PositiveAnglesMeanTheSameAnatomicalMotionOnBothSides) {
  const Model& m = model("nonamputee", Variant::ThreeD);
  ModelWorkspace ws(m);
  const int knee_r = m.segmentIndex("shank_r"), knee_l = m.segmentIndex("shank_l");
  auto kneeAt = [&](const std::string& dof, double angle, int seg) {
    Eigen::VectorXd q = m.referenceQ();
    q[m.dofIndex(dof)] = angle;
    ws.setQ(q);
    return ws.segmentOrigin(seg);
  };
  const Eigen::Vector3d r0 = kneeAt("hip_r_flexion", 0, knee_r);
  // Hip flexion moves the knee forward (+x) on both sides.
  EXPECT_GT(kneeAt("hip_r_flexion", 0.5, knee_r).x(), r0.x() + 0.1);
  EXPECT_GT(kneeAt("hip_l_flexion", 0.5, knee_l).x(), r0.x() + 0.1);
  // Adduction moves each knee toward the midline (right knee to +y, left to -y).
  EXPECT_GT(kneeAt("hip_r_adduction", 0.3, knee_r).y(), kneeAt("hip_r_adduction", 0, knee_r).y());
  EXPECT_LT(kneeAt("hip_l_adduction", 0.3, knee_l).y(), kneeAt("hip_l_adduction", 0, knee_l).y());
  // Knee flexion moves the heel backward; ankle dorsiflexion lifts the toes.
  auto pointAt = [&](const std::string& dof, double angle, const std::string& point) {
    Eigen::VectorXd q = m.referenceQ();
    q[m.dofIndex(dof)] = angle;
    ws.setQ(q);
    return ws.pointPosition(m.pointIndex(point));
  };
  EXPECT_LT(pointAt("knee_l", 0.5, "heel_l").x(), pointAt("knee_l", 0, "heel_l").x() - 0.1);
  EXPECT_GT(pointAt("ankle_r_flexion", 0.3, "toe_r").z(), 0.02);
  EXPECT_GT(pointAt("ankle_l_flexion", 0.3, "toe_l").z(), 0.02);
  // Internal hip rotation turns the toes toward the midline.
  EXPECT_GT(pointAt("hip_r_rotation", 0.3, "toe_r").y(), pointAt("hip_r_rotation", 0, "toe_r").y());
  EXPECT_LT(pointAt("hip_l_rotation", 0.3, "toe_l").y(), pointAt("hip_l_rotation", 0, "toe_l").y());
  // Shoulder flexion brings the hand forward, elbow flexion too; pelvis pitch tilts forward.
  EXPECT_GT(pointAt("shoulder_l_flexion", 0.5, "hand_l").x(), 0.2);
  EXPECT_GT(pointAt("elbow_r", 0.5, "hand_r").x(), 0.05);
  EXPECT_GT(pointAt("pelvis_pitch", 0.2, "head").x(), 0.1);
  EXPECT_GT(pointAt("lumbar_flexion", 0.2, "head").x(), 0.1);
  // Shoulder adduction is negative abduction: abducting lifts the right hand to -y.
  EXPECT_LT(pointAt("shoulder_r_adduction", -0.5, "hand_r").y(),
            pointAt("shoulder_r_adduction", 0, "hand_r").y() - 0.1);
}

TEST(Model, PitchMeansTheSameIn2dPlusAnd3d) {
  for (const char* dof : {"pelvis_pitch", "hip_r_flexion", "knee_r", "ankle_l_flexion"}) {
    Eigen::Vector3d heads[2];
    int k = 0;
    for (Variant v : {Variant::ThreeD, Variant::TwoDPlus}) {
      const Model& m = model("nonamputee", v);
      ModelWorkspace ws(m);
      Eigen::VectorXd q = m.referenceQ();
      q[m.dofIndex(dof)] = 0.3;
      ws.setQ(q);
      heads[k++] =
          ws.pointPosition(m.pointIndex(std::string(dof) == "knee_r" ? "heel_r" : "toe_l"));
    }
    EXPECT_NEAR((heads[0] - heads[1]).norm(), 0, 1e-12) << dof;
  }
}

TEST(Model, StationJacobianMatchesCentralDifferences) {
  std::mt19937 rng(7);
  for (const auto& c : kAllModels) {
    const Model& m = model(c.subject, c.variant);
    ModelWorkspace ws(m);
    Eigen::VectorXd q = test::randomQ(m, rng);
    for (const auto& p : m.points()) {
      ws.setQ(q);
      Eigen::MatrixXd J = ws.pointJacobian(m.pointIndex(p.name));
      ASSERT_EQ(J.cols(), m.nq());
      const double h = 1e-6;
      for (int j = 0; j < m.nq(); ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        ws.setQ(qp);
        Eigen::Vector3d fp = ws.pointPosition(m.pointIndex(p.name));
        ws.setQ(qm);
        Eigen::Vector3d fm = ws.pointPosition(m.pointIndex(p.name));
        // Central differences: truncation ~h^2, round-off ~eps/h: 1e-8 is safe.
        EXPECT_NEAR((J.col(j) - (fp - fm) / (2 * h)).norm(), 0, 1e-8)
            << m.name() << " " << p.name << " d/d" << m.dofs()[j].name;
      }
    }
  }
}

TEST(Model, UnknownNamesGetSuggestions) {
  const Model& m = model("nonamputee", Variant::TwoDPlus);
  try {
    m.dofIndex("knee_rr");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean \"knee_r\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(m.pointIndex("rsp_tip"), InputError);
  EXPECT_THROW(parseVariant("2d"), InputError);
  EXPECT_EQ(parseVariant("2d+"), Variant::TwoDPlus);
}

TEST(Model, ABlockedProsthesisLengthIsReported) {
  Subject s = test::subject("amputee");
  s.prosthesis->tip_m.z() -= 0.1;  // a blade 10 cm too long
  try {
    Model::build(s, Variant::ThreeD);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prosthesis.tip_m"), std::string::npos) << e.what();
  }
}
