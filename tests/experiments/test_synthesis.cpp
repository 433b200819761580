// The motion synthesis (paper eq. objectiveOCP): its experiment section, the head angle
// against the model's own segment rotation, the guess and bounds taken from a committed
// reconstruction, and the whole composed synthesis NLP against central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.hpp"
#include "common/paths.hpp"
#include "common/read_file.hpp"
#include "experiments/experiment.hpp"
#include "experiments/long_jump_ocp.hpp"
#include "experiments/ocp_functions.hpp"
#include "experiments/reference_motion.hpp"
#include "experiments/synthesis.hpp"
#include "experiments/synthesis_functions.hpp"
#include "model/subject.hpp"
#include "model/workspace.hpp"
#include "ocp/transcription.hpp"
#include "support/errors.hpp"
#include "support/models.hpp"

using namespace longjump;
using namespace longjump::experiments;
namespace fs = std::filesystem;

namespace {

fs::path root() { return defaultProjectRoot(); }

// A synthesis from the committed push-off reconstruction (experiments/results/push-off):
// small enough for a derivative check of the whole NLP.
const char* kSynthesis = R"(
description = "synthesis from the push-off"
subject = "nonamputee"
variant = "2d+"
kind = "synthesis"

[reference]
motion = "references/simulated/push_off.csv"
start_s = 0.0
end_s = 0.095
events = "kinematics"

[phase_defaults]
intervals = 2

[[phases]]
kind = "flight"
[[phases]]
kind = "touchdown"
point = "toe_r"
[[phases]]
kind = "contact"
point = "toe_r"
[[phases]]
kind = "flight"

[constraints]
speed_limit_rad_per_s = 800
above_ground = ["hand_r", "hand_l"]
interior_points = 1
takeoff_behind_board = true
board_x_m = 0.1

[synthesis]
from = "experiments/results/push-off"
distance_points = ["heel_r", "heel_l"]
landing_points = ["heel_r", "heel_l"]
head_weight = 2.0
angle_margin_rad = 0.2
duration_factor = [0.8, 1.2]
torque_factor = 1.1
initial_speed_margin_m_per_s = 0.5
base_speed_margin_m_per_s = 0.3
base_height_margin_m = 0.05
com_speed_margin_m_per_s = 0.4
takeoff_vertical_speed_max_m_per_s = 3.9
anatomical_ranges = true
[[synthesis.landing_distance]]
a = "heel_r"
b = "heel_l"
max_m = 0.3
[[synthesis.landing_distance]]
a = "hand_r"
b = "heel_r"
max_m = 0.9

[solver]
relative_tolerance = 1e-9
)";

ExperimentSpec parse(const std::string& text) {
  return parseExperiment(text, "synth.toml", "synth");
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? s : s.replace(pos, from.size(), to);
}

void expectParseError(const std::string& text, std::initializer_list<const char*> fragments) {
  const std::string message = test::errorOf([&] { parse(text); });
  for (const char* f : fragments) EXPECT_NE(message.find(f), std::string::npos) << message;
}

TEST(SynthesisFile, ReadsEveryFieldAndWritesItBack) {
  const ExperimentSpec s = parse(kSynthesis);
  EXPECT_EQ(s.kind, "synthesis");
  const SynthesisSpec& y = s.synthesis;
  EXPECT_EQ(y.from, "experiments/results/push-off");
  EXPECT_EQ(y.distancePoints, (std::vector<std::string>{"heel_r", "heel_l"}));
  ASSERT_EQ(y.landingDistances.size(), 2u);
  EXPECT_EQ(y.landingDistances[1].a, "hand_r");
  EXPECT_DOUBLE_EQ(y.landingDistances[1].max_m, 0.9);
  EXPECT_DOUBLE_EQ(y.headWeight, 2.0);
  EXPECT_DOUBLE_EQ(y.angleMargin_rad, 0.2);
  EXPECT_DOUBLE_EQ(y.durationFactor.upper, 1.2);
  EXPECT_DOUBLE_EQ(y.torqueFactor, 1.1);
  EXPECT_DOUBLE_EQ(y.initialSpeedMargin_m_per_s, 0.5);
  EXPECT_DOUBLE_EQ(y.baseSpeedMargin_m_per_s, 0.3);
  EXPECT_DOUBLE_EQ(y.baseHeightMargin_m, 0.05);
  EXPECT_DOUBLE_EQ(y.comSpeedMargin_m_per_s, 0.4);
  EXPECT_DOUBLE_EQ(y.takeoffVerticalSpeedMax_m_per_s, 3.9);
  EXPECT_TRUE(y.anatomicalRanges);
  const ExperimentSpec back = parse(formatExperiment(s));
  EXPECT_EQ(formatExperiment(back), formatExperiment(s));
  EXPECT_EQ(back.synthesis.landingDistances.size(), 2u);
  EXPECT_DOUBLE_EQ(back.synthesis.speedFactor, y.speedFactor);
}

TEST(SynthesisFile, BadSectionsAreNamed) {
  expectParseError(replaced(kSynthesis, "[synthesis]", "[synthesi]"),
                   {"synth.toml", "synthesis", "missing (required)"});
  expectParseError(replaced(kSynthesis, "head_weight = 2.0", "head_wieght = 2.0"),
                   {"synth.toml", "synthesis.head_wieght", "unknown key"});
  expectParseError(
      replaced(kSynthesis, "distance_points = [\"heel_r\", \"heel_l\"]", "distance_points = []"),
      {"synthesis.distance_points", "at least one point"});
  expectParseError(replaced(kSynthesis, "b = \"heel_l\"", "b = \"heel_r\""),
                   {"synthesis.landing_distance", "b", "other than a"});
  expectParseError(replaced(kSynthesis, "max_m = 0.3", "max_m = -1"),
                   {"synthesis.landing_distance", "max_m", "distance in m"});
  expectParseError(
      replaced(kSynthesis, "base_height_margin_m = 0.05", "base_height_margin_m = -0.1"),
      {"synthesis.base_height_margin_m", "height margin in m"});
  expectParseError(
      replaced(kSynthesis, "base_speed_margin_m_per_s = 0.3", "base_speed_margin_m_per_s = -1"),
      {"synthesis.base_speed_margin_m_per_s", "speed margin"});
  expectParseError(replaced(kSynthesis, "kind = \"synthesis\"", "kind = \"reconstruction\""),
                   {"synthesis", "only for kind = \"synthesis\""});
  expectParseError(replaced(kSynthesis, "kind = \"synthesis\"", "kind = \"synthesys\""),
                   {"kind", "synthesis"});
  // Points are checked against the model.
  const ExperimentSpec s = parse(replaced(kSynthesis, "landing_points = [\"heel_r\", \"heel_l\"]",
                                          "landing_points = [\"heel_r\", \"rsp_heel\"]"));
  const std::string message =
      test::errorOf([&] { checkAgainstModel(s, test::model("nonamputee", Variant::TwoDPlus)); });
  EXPECT_NE(message.find("synthesis.landing_points"), std::string::npos) << message;
  EXPECT_NE(message.find("rsp_heel"), std::string::npos) << message;
}

// The head term's angle is the head segment's world pitch: against Simbody's rotation of the
// segment at random postures (R = Ry(theta): theta = atan2(R_02, R_22)).
TEST(SagittalSegmentAngle, IsTheSegmentsWorldPitch) {
  for (const char* subject : {"nonamputee", "amputee"}) {
    const Model& m = test::model(subject, Variant::TwoDPlus);
    const StateLayout L(m);
    const SagittalSegmentAngle head(m, "head");
    ModelWorkspace ws(m);
    std::mt19937 rng(5);
    ocp::Workspace none;
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x = Eigen::VectorXd::Zero(L.nx());
      L.q(x) = test::randomQ(m, rng);
      ws.setQ(L.q(x));
      const Eigen::Matrix3d R = ws.segmentRotation(m.segmentIndex("head"));
      Eigen::VectorXd out(1);
      head.calc(none, {}, x, Eigen::VectorXd(), Eigen::VectorXd(), out);
      const double expected = std::atan2(R(0, 2), R(2, 2));
      EXPECT_NEAR(std::remainder(out[0] - expected, 2 * M_PI), 0.0, 1e-12) << subject;
      EXPECT_NEAR(R(1, 1), 1.0, 1e-12) << "the head stays in the sagittal plane";
    }
  }
  // In 3d the sum does not exist: a clear error instead of a wrong angle.
  const std::string message = test::errorOf(
      [] { SagittalSegmentAngle(test::model("nonamputee", Variant::ThreeD), "head"); });
  EXPECT_NE(message.find("turns about y"), std::string::npos) << message;
}

// The centre of mass' horizontal velocity against Simbody's own system mass centre.
TEST(CentreOfMassVelocity, IsSimbodysSystemMassCentreVelocity) {
  for (const char* subject : {"nonamputee", "amputee"})
    for (const Variant variant : {Variant::TwoDPlus, Variant::ThreeD}) {
      const Model& m = test::model(subject, variant);
      const StateLayout L(m);
      ModelWorkspace ws(m);
      std::mt19937 rng(9);
      for (int trial = 0; trial < 6; ++trial) {
        const int axis = trial % 3;
        const CentreOfMassVelocity com(m, axis);
        const std::unique_ptr<ocp::Workspace> fws = com.createWorkspace();
        Eigen::VectorXd x = Eigen::VectorXd::Zero(L.nx());
        L.q(x) = test::randomQ(m, rng);
        L.qdot(x) = test::randomVector(L.nq(), 3.0, rng);
        ws.setState(L.q(x), L.qdot(x));
        ws.system().realize(ws.state(), SimTK::Stage::Velocity);
        const double expected = ws.matter().calcSystemMassCenterVelocityInGround(ws.state())[axis];
        Eigen::VectorXd out(1);
        com.calc(*fws, {}, x, Eigen::VectorXd(), Eigen::VectorXd(), out);
        EXPECT_NEAR(out[0], expected, 1e-12 * std::max(1.0, std::abs(expected))) << subject;
      }
    }
}

struct ComposedSynthesis {
  ExperimentSpec spec;
  std::unique_ptr<Model> model;
  LongJumpOcp ocp;
  ocp::Iterate guess;
};

ComposedSynthesis composeSynthesis(const std::string& text) {
  ComposedSynthesis c;
  c.spec = parse(text);
  const ReconstructionStart start = loadReconstructionStart(c.spec, root());
  Subject subject = loadSubject(resolveSubjectFile(c.spec.subject, root()));
  applyReconstructedSpring(start, subject);
  c.model = std::make_unique<Model>(Model::build(subject, parseVariant(c.spec.variant)));
  checkAgainstModel(c.spec, *c.model);
  auto ref = std::make_shared<const ReferenceMotion>(
      loadReferenceMotion(c.spec.reference, *c.model, root(), fs::path()));
  c.ocp = composeLongJumpOcp(c.spec, *c.model, ref);
  addSynthesisTerms(c.spec, *c.model, root(), c.ocp);
  c.guess = synthesisGuess(c.spec, *c.model, c.ocp, start);
  applyReconstructionBounds(c.spec, *c.model, c.guess, c.ocp);
  return c;
}

// What the synthesis takes from its reconstruction: the guess (its states), p_d from its
// landing marks, and bounds that hold the guess with the file's margins.
TEST(Synthesis, GuessAndBoundsComeFromTheReconstruction) {
  const ComposedSynthesis c = composeSynthesis(kSynthesis);
  const ocp::Problem& P = c.ocp.problem;
  ASSERT_EQ(P.parameters.size(), 1u);
  EXPECT_EQ(P.parameters[0].name, "jump_distance_m");
  EXPECT_EQ(P.mayerTerms.size(), 1u);
  const StateLayout L(*c.model);
  ModelWorkspace ws(*c.model);
  const Eigen::MatrixXd& X = c.guess.phases.back().states;
  const Eigen::VectorXd xEnd = X.col(X.cols() - 1);
  ws.setQ(L.q(xEnd));
  const double mark = std::min(ws.pointPosition(c.model->pointIndex("heel_r")).x(),
                               ws.pointPosition(c.model->pointIndex("heel_l")).x()) -
                      0.1;
  EXPECT_NEAR(c.guess.parameters[0], std::clamp(mark, 0.0, 15.0), 1e-12);
  Eigen::VectorXd tauMax = Eigen::VectorXd::Zero(L.nact());
  for (const ocp::PhaseIterate& g : c.guess.phases)
    for (int k = 0; k < g.states.cols(); ++k) {
      const Eigen::VectorXd x = g.states.col(k);
      tauMax = tauMax.cwiseMax(L.tau(x).cwiseAbs());
    }
  // The approach's speed: every velocity within 0.5 of the reconstruction's at the first node,
  // the angles bounded as on every node.
  {
    const ocp::Bounds& b = P.phases[0].initialStateBounds;
    ASSERT_EQ(b.lower.size(), L.nx());
    const Eigen::VectorXd x0 = c.guess.phases[0].states.col(0);
    for (const char* dof : {"pelvis_tx", "pelvis_tz", "pelvis_pitch", "hip_r_flexion"}) {
      const int d = c.model->dofIndex(dof);
      EXPECT_NEAR(L.qdot(b.upper)[d], L.qdot(x0)[d] + 0.5, 1e-12) << dof;
      EXPECT_NEAR(L.qdot(b.lower)[d], L.qdot(x0)[d] - 0.5, 1e-12) << dof;
    }
    const int hip = c.model->dofIndex("hip_r_flexion");
    EXPECT_EQ(L.q(b.upper)[hip], L.q(P.phases[0].stateBounds.upper)[hip]) << "angles as anywhere";
  }
  // The base's translational velocities within the reconstruction's range +- 0.3 m/s at
  // every node (base_speed_margin_m_per_s), the rotations' within speed_factor times theirs.
  // The base's height within the range of the same phase +- 0.05 m (base_height_margin_m),
  // its x free.
  for (const char* dof : {"pelvis_tx", "pelvis_tz"}) {
    const int d = c.model->dofIndex(dof);
    double lo = 1e9, hi = -1e9, zAll = -1e9;
    for (const ocp::PhaseIterate& g : c.guess.phases)
      for (int k = 0; k < g.states.cols(); ++k) {
        lo = std::min(lo, L.qdot(g.states.col(k))[d]);
        hi = std::max(hi, L.qdot(g.states.col(k))[d]);
        zAll = std::max(zAll, L.q(g.states.col(k))[d]);
      }
    for (size_t i = 0; i < P.phases.size(); ++i) {
      const ocp::Phase& ph = P.phases[i];
      EXPECT_NEAR(L.qdot(ph.stateBounds.lower)[d], lo - 0.3, 1e-12) << dof;
      EXPECT_NEAR(L.qdot(ph.stateBounds.upper)[d], hi + 0.3, 1e-12) << dof;
      const Eigen::MatrixXd& X = c.guess.phases[i].states;
      const double zlo = X.row(d).minCoeff(), zhi = X.row(d).maxCoeff();
      if (std::string(dof) == "pelvis_tz") {
        EXPECT_NEAR(L.q(ph.stateBounds.lower)[d], zlo - 0.05, 1e-12) << ph.name;
        EXPECT_NEAR(L.q(ph.stateBounds.upper)[d], zhi + 0.05, 1e-12) << ph.name;
      } else {
        EXPECT_GT(L.q(ph.stateBounds.upper)[d], zAll + 0.05 + 1e-3) << "x not from the margin";
      }
    }
  }
  double comSpeedMax = -1e9;
  {
    ModelWorkspace w(*c.model);
    for (const ocp::PhaseIterate& g : c.guess.phases)
      for (int k = 0; k < g.states.cols(); ++k) {
        w.setState(L.q(g.states.col(k)), L.qdot(g.states.col(k)));
        w.system().realize(w.state(), SimTK::Stage::Velocity);
        comSpeedMax =
            std::max(comSpeedMax, w.matter().calcSystemMassCenterVelocityInGround(w.state())[0]);
      }
  }
  for (size_t i = 0; i < P.phases.size(); ++i) {
    const ocp::Phase& ph = P.phases[i];
    const ocp::PhaseIterate& g = c.guess.phases[i];
    // Torques within 1.1 times the reconstruction's peak per actuator (torque_factor).
    for (int a = 0; a < L.nact(); ++a) {
      EXPECT_NEAR(L.tau(ph.stateBounds.upper)[a], std::min(1.1 * tauMax[a], 1500.0), 1e-9);
      EXPECT_NEAR(L.tau(ph.stateBounds.lower)[a], -std::min(1.1 * tauMax[a], 1500.0), 1e-9);
    }
    EXPECT_NEAR(ph.duration.lower, 0.8 * g.duration, 1e-12);
    EXPECT_NEAR(ph.duration.upper, 1.2 * g.duration, 1e-12);
    // Rotations within the reconstruction's range +- 0.2 rad (angle_margin_rad), cut to the
    // model's anatomical range (anatomical_ranges).
    for (int d = 0; d < L.nq(); ++d) {
      const DofInfo& dof = c.model->dofs()[d];
      if (dof.kind != DofKind::Rotational) continue;
      double lo = 1e9, hi = -1e9;
      for (const ocp::PhaseIterate& gg : c.guess.phases)
        for (int k = 0; k < gg.states.cols(); ++k) {
          lo = std::min(lo, gg.states(d, k));
          hi = std::max(hi, gg.states(d, k));
        }
      EXPECT_NEAR(ph.stateBounds.lower[d], std::max(lo - 0.2, dof.lower), 1e-12) << dof.name;
      EXPECT_NEAR(ph.stateBounds.upper[d], std::min(hi + 0.2, dof.upper), 1e-12) << dof.name;
    }
    // Every phase carries the torque muscles' limits and the head term; only the last the
    // landing.
    int torque = 0, landing = 0;
    for (const auto& pc : ph.pathConstraints) {
      torque += pc.name == "torque_bounds";
      if (pc.name == "torque_bounds") {
        EXPECT_EQ(pc.interiorPoints, 1) << "the muscles' limits between the nodes too";
      }
      if (pc.name == kTorqueBoundsBetweenNodes) {
        // The constant torque bounds between the nodes follow the phase's (torque_factor).
        EXPECT_FALSE(pc.atNodes);
        EXPECT_EQ(pc.interiorPoints, 1);
        EXPECT_EQ(pc.lower, L.tau(ph.stateBounds.lower));
        EXPECT_EQ(pc.upper, L.tau(ph.stateBounds.upper));
        ++torque;
      }
      landing += pc.name == "landing" || pc.name == "landing_marks" || pc.name == "landing_posture";
    }
    EXPECT_EQ(torque, 2) << ph.name;
    // The centre of mass no faster than the reconstruction's fastest + 0.4 m/s: at every
    // node of a contact, in the flights (where it is constant) at the first node only.
    int comSpeed = 0;
    const bool flight = c.ocp.phases[i].kind == PhaseKind::Flight;
    for (const auto& pc : ph.pathConstraints)
      if (pc.name == "com_speed") {
        ++comSpeed;
        EXPECT_EQ(pc.nodes, flight ? std::vector<int>{0} : std::vector<int>{}) << ph.name;
        EXPECT_NEAR(pc.upper[0], comSpeedMax + 0.4, 1e-12);
      }
    EXPECT_EQ(comSpeed, !flight || i == 0 ? 1 : 0) << ph.name;
    // The CoM's vertical velocity at the lift-off of the take-off contact (the last contact).
    int vertical = 0;
    for (const auto& pc : ph.pathConstraints)
      if (pc.name == "takeoff_vertical_speed") {
        ++vertical;
        EXPECT_EQ(pc.nodes, std::vector<int>{-1});
        EXPECT_DOUBLE_EQ(pc.upper[0], 3.9);
      }
    EXPECT_EQ(vertical, c.ocp.phases[i].kind == PhaseKind::Contact ? 1 : 0) << ph.name;
    EXPECT_EQ(landing, i + 1 == P.phases.size() ? 3 : 0) << ph.name;
  }
}

// Every function of the synthesis in place (p_d's Mayer term and marks, landing, posture,
// head, torque limits) against central differences of the whole NLP at the guess.
TEST(Synthesis, ComposedNlpDerivativesMatchCentralDifferences) {
  const ComposedSynthesis c = composeSynthesis(kSynthesis);
  ocp::MultipleShooting nlp(c.ocp.problem);
  ocp::DerivativeCheckOptions o;
  o.perturbation = 1e-5;
  o.tolerance = 1e-3;
  const ocp::DerivativeCheckReport r = ocp::checkDerivatives(nlp, nlp.pack(c.guess), o);
  EXPECT_TRUE(r.passed) << r.format();
}

}  // namespace

namespace {

// The summary names the torque muscles' file relative to the project root (the same in
// every clone) and says whether it is a fitted one; at the guess, which the fit contains,
// the limits hold at every node.
TEST(Synthesis, SummaryNamesTheMusclesFileRelativeToTheRoot) {
  const ComposedSynthesis c = composeSynthesis(kSynthesis);
  const ReconstructionStart start = loadReconstructionStart(c.spec, root());
  const nlohmann::json s = synthesisSummary(c.spec, *c.model, c.ocp, c.guess, {}, start, root());
  EXPECT_EQ(s["muscles"], "musclemodels/fitted/" + c.spec.subject + ".toml");
  EXPECT_EQ(s["muscles_fitted"].get<bool>(),
            fs::exists(root() / "musclemodels" / "fitted" / (c.spec.subject + ".toml")));
  EXPECT_NEAR(s["jump_distance_pd_m"].get<double>(), c.guess.parameters[0], 1e-12);
}

// synthesize-amputee starts from its committed reconstruction with every ground constraint
// held. The blade's landing point rsp_heel (its pin) is held above the ground in the last
// flight only: the two rigid segments take it below the ground in the blade's contacts (8.8 cm
// at the take-off's peak) and at their touchdowns (1.9 cm), and the first synthesis, which
// held it everywhere, started that far from feasible and diverged.
TEST(Synthesis, TheAmputeeStartsWithEveryPointAboveTheGround) {
  const ComposedSynthesis c = composeSynthesis(
      readFileText(root() / "experiments" / "synthesize-amputee.toml", "a TOML file"));
  const ocp::Problem& P = c.ocp.problem;
  for (size_t i = 0; i < P.phases.size(); ++i) {
    bool heelHeld = false;
    for (const ocp::PathConstraint& pc : P.phases[i].pathConstraints)
      if (pc.name.rfind("above_ground", 0) == 0)
        for (const std::string& o : pc.function->outputNames()) heelHeld |= o == "rsp_heel_z";
    EXPECT_EQ(heelHeld, i + 1 == P.phases.size()) << c.ocp.phases[i].name;
  }
  ocp::MultipleShooting nlp(P);
  double f = 0;
  Eigen::VectorXd g;
  nlp.calcValues(nlp.pack(c.guess), f, g);
  int checked = 0;
  for (int r = 0; r < nlp.numConstraints(); ++r) {
    const std::string name = nlp.constraintName(r);
    if (name.find("'above_ground") == std::string::npos) continue;
    EXPECT_GE(g[r], nlp.constraintLower()[r] - 1e-6) << name;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// constraints.rsp_contact_min_deflection_rad: the blade's lower bound in its contacts only.
TEST(RspContactDeflection, BoundsTheBladeInItsContactsOnly) {
  const ExperimentSpec spec = readExperiment(
      findExperiment("blade", root()), {{"constraints.rsp_contact_min_deflection_rad", "-0.02"}});
  const Model model = Model::build(loadSubject(resolveSubjectFile(spec.subject, root())),
                                   parseVariant(spec.variant));
  checkAgainstModel(spec, model);
  auto ref = std::make_shared<const ReferenceMotion>(
      loadReferenceMotion(spec.reference, model, root(), fs::path()));
  const LongJumpOcp lj = composeLongJumpOcp(spec, model, ref);
  const StateLayout L(model);
  const int dof = model.passiveAnkle()->dof;
  const double theta0 = model.passiveAnkle()->restAngle_rad;
  int contacts = 0;
  for (size_t i = 0; i < lj.phases.size(); ++i) {
    const double lo = L.q(lj.problem.phases[i].stateBounds.lower)[dof];
    if (lj.phases[i].kind == PhaseKind::Contact) {
      EXPECT_DOUBLE_EQ(lo, theta0 - 0.02) << lj.phases[i].name;
      ++contacts;
    } else {
      EXPECT_LT(lo, theta0 - 0.1) << lj.phases[i].name << ": flight keeps the model's range";
    }
  }
  EXPECT_EQ(contacts, 1);
  // Written back by the resolved file; refused for an athlete without a prosthesis.
  EXPECT_NE(formatExperiment(spec).find("rsp_contact_min_deflection_rad = -0.02"),
            std::string::npos);
  const ExperimentSpec other =
      readExperiment(findExperiment("push-off", root()),
                     {{"constraints.rsp_contact_min_deflection_rad", "-0.02"}});
  const std::string message = test::errorOf(
      [&] { checkAgainstModel(other, test::model("nonamputee", Variant::TwoDPlus)); });
  EXPECT_NE(message.find("constraints.rsp_contact_min_deflection_rad"), std::string::npos)
      << message;
}

}  // namespace

namespace {

// constraints.friction_coefficient: the pyramid's rows are mu F_z -+ F_x of the contact force
// the vertical-force constraint sees, on every contact node but the lift-off's last.
TEST(FrictionCone, RowsAreTheContactForcesPyramid) {
  const Model& m = test::model("nonamputee", Variant::TwoDPlus);
  const StateLayout L(m);
  auto dyn = std::make_shared<const LongJumpPhaseDynamics>(m, "toe_r");
  const FrictionCone cone(dyn, {}, 0.7);
  const VerticalContactForce fz(dyn, {});
  auto ws = cone.createWorkspace();
  auto wz = fz.createWorkspace();
  std::mt19937 rng(3);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd x(L.nx());
    x << test::randomQ(m, rng), test::randomVector(L.nq(), 2.0, rng),
        test::randomVector(L.nact(), 50.0, rng);
    Eigen::VectorXd g(cone.numOutputs()), z(1), lambda(dyn->contact()->size());
    cone.calc(*ws, {}, x, Eigen::VectorXd(), Eigen::VectorXd(), g);
    fz.calc(*wz, {}, x, Eigen::VectorXd(), Eigen::VectorXd(), z);
    dyn->calcContactForce(*wz, x, Eigen::VectorXd(), lambda);
    ASSERT_EQ(g.size(), 2);
    EXPECT_NEAR((g[0] + g[1]) / (2 * 0.7), z[0], 1e-9 * std::max(1.0, std::abs(z[0])));
    int xRow = 0;
    while (dyn->contact()->axes[xRow] != 0) ++xRow;
    EXPECT_NEAR((g[1] - g[0]) / 2, lambda[xRow], 1e-9 * std::max(1.0, std::abs(lambda[xRow])));
  }
  const ExperimentSpec spec = readExperiment(findExperiment("push-off", root()),
                                             {{"constraints.friction_coefficient", "0.7"}});
  auto ref = std::make_shared<const ReferenceMotion>(
      loadReferenceMotion(spec.reference, m, root(), fs::path()));
  const LongJumpOcp lj = composeLongJumpOcp(spec, m, ref);
  for (size_t i = 0; i < lj.phases.size(); ++i) {
    int cones = 0;
    for (const auto& pc : lj.problem.phases[i].pathConstraints)
      if (pc.name == "friction_cone") {
        ++cones;
        const int N = lj.problem.phases[i].numIntervals;
        EXPECT_EQ(pc.nodes.size(), static_cast<size_t>(N)) << "every node but the lift-off's";
      }
    EXPECT_EQ(cones, lj.phases[i].kind == PhaseKind::Contact ? 1 : 0) << lj.phases[i].name;
  }
}

}  // namespace
