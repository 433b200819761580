#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "experiments/experiment.hpp"
#include "support/errors.hpp"
#include "support/models.hpp"

using namespace longjump;
using namespace longjump::experiments;
namespace fs = std::filesystem;

namespace {

// Every key set, none to its default.
const char* kFull = R"(
description = "Amputee take-off, last contact"
subject = "amputee"
variant = "2d+"
kind = "reconstruction"

[reference]
motion = "references/sprint-ja1/sprint_2dplus.csv"
format = "csv"
start_s = 0.25
end_s = 1.5
torques = "references/sprint-ja1/sprint_2dplus_id.csv"
measured_grf = ["references/sprint-ja1/contact1_grf.csv", "references/sprint-ja1/contact2_grf.csv"]
events = "plates"
contact_height_m = 0.05
contact_speed_m_s = 1.2
marker_lowpass_hz = 10
coordinate_map = ""

[phase_defaults]
intervals = 8
duration_factor = [0.5, 1.5]

[[phases]]
kind = "flight"
name = "approach"
intervals = 4

[[phases]]
kind = "touchdown"
point = "rsp_tip"

[[phases]]
kind = "contact"
point = "rsp_tip"
duration_s = [0.1, 0.2]

[[phases]]
kind = "flight"
duration_factor = [0.8, 1.2]

[objective]
tracking_weight = 2.0
translation_scale_m = 0.02
rotation_scale_rad = 0.03
control_weight = 1e-6

[objective.dof_scale]
knee_l = 0.05
pelvis_tx = 0.005

[constraints]
touchdown_height = false
touchdown_velocity = false
grf_nonnegative = false
liftoff_zero_force = false
above_ground = ["heel_l", "rsp_tip"]
takeoff_behind_board = true
board_x_m = 12.5
torque_limit_Nm = 900
torque_rate_limit_Nm_per_s = 5e4

[parameters.rsp_stiffness]
value = 3000
estimate = true
bounds = [1000, 6000]

[parameters.rsp_rest_angle]
value = 0.1

[guess]
from = "results/previous"

[solver]
hessian = "limited-memory"
max_iterations = 300
tolerance = 1e-5
acceptable_tolerance = 1e-3
threads = 4
integrator = "adams"
relative_tolerance = 1e-7
controls = "constant"
checkpoint_every = 10
barrier = "adaptive"
stall_restarts = 2

[solver.ipopt]
perturb_always_cd = "yes"
mu_init = 0.01
acceptable_iter = 5
)";

const char* kMinimal = R"(
description = "minimal"
subject = "nonamputee"
variant = "3d"

[reference]
motion = "references/sprint-ja1/sprint_3d.csv"
start_s = 0.1
end_s = 0.9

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
)";

ExperimentSpec parse(const std::string& text, const std::vector<Override>& overrides = {}) {
  return parseExperiment(text, "exp.toml", "exp", overrides);
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos == std::string::npos) return s;
  return s.replace(pos, from.size(), to);
}

// The message of the InputError, checked to hold every fragment.
void expectError(const std::string& message, std::initializer_list<const char*> fragments) {
  for (const char* f : fragments)
    EXPECT_NE(message.find(f), std::string::npos)
        << "message \"" << message << "\" lacks \"" << f << "\"";
}
void expectParseError(const std::string& text, std::initializer_list<const char*> fragments,
                      const std::vector<std::string>& sets = {}) {
  std::vector<Override> overrides;
  for (const auto& s : sets) overrides.push_back(parseOverride(s));
  expectError(test::errorOf([&] { parse(text, overrides); }), fragments);
}

void expectSameInterval(const Interval& a, const Interval& b, const std::string& what) {
  EXPECT_EQ(a.lower, b.lower) << what;
  EXPECT_EQ(a.upper, b.upper) << what;
}

// Field by field (source and overrides excepted: where a spec came from, not what it is).
void expectSameSpec(const ExperimentSpec& a, const ExperimentSpec& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.subject, b.subject);
  EXPECT_EQ(a.variant, b.variant);
  EXPECT_EQ(a.kind, b.kind);
  const ReferenceSpec &ra = a.reference, &rb = b.reference;
  EXPECT_EQ(ra.motion, rb.motion);
  EXPECT_EQ(ra.format, rb.format);
  EXPECT_EQ(ra.start_s, rb.start_s);
  EXPECT_EQ(ra.end_s, rb.end_s);
  EXPECT_EQ(ra.torques, rb.torques);
  EXPECT_EQ(ra.measuredGrf, rb.measuredGrf);
  EXPECT_EQ(ra.events, rb.events);
  EXPECT_EQ(ra.contactHeight_m, rb.contactHeight_m);
  EXPECT_EQ(ra.contactSpeed_m_s, rb.contactSpeed_m_s);
  EXPECT_EQ(ra.staticTrial, rb.staticTrial);
  EXPECT_EQ(ra.markerLowpass_hz, rb.markerLowpass_hz);
  EXPECT_EQ(ra.markers, rb.markers);
  EXPECT_EQ(ra.coordinateMap, rb.coordinateMap);
  EXPECT_EQ(ra.standIn, rb.standIn);
  EXPECT_EQ(ra.standInSummary, rb.standInSummary);
  ASSERT_EQ(a.phases.size(), b.phases.size());
  for (size_t i = 0; i < a.phases.size(); ++i) {
    const ExperimentPhase &pa = a.phases[i], &pb = b.phases[i];
    const std::string what = "phase " + std::to_string(i + 1);
    EXPECT_EQ(pa.name, pb.name) << what;
    EXPECT_EQ(pa.kind, pb.kind) << what;
    EXPECT_EQ(pa.point, pb.point) << what;
    EXPECT_EQ(pa.intervals, pb.intervals) << what;
    ASSERT_EQ(pa.duration_s.has_value(), pb.duration_s.has_value()) << what;
    if (pa.duration_s) expectSameInterval(*pa.duration_s, *pb.duration_s, what);
    expectSameInterval(pa.durationFactor, pb.durationFactor, what);
  }
  EXPECT_EQ(a.objective.trackingWeight, b.objective.trackingWeight);
  EXPECT_EQ(a.objective.translationScale_m, b.objective.translationScale_m);
  EXPECT_EQ(a.objective.rotationScale_rad, b.objective.rotationScale_rad);
  EXPECT_EQ(a.objective.dofScale, b.objective.dofScale);
  EXPECT_EQ(a.objective.controlWeight, b.objective.controlWeight);
  const ConstraintSpec &ca = a.constraints, &cb = b.constraints;
  EXPECT_EQ(ca.touchdownHeight, cb.touchdownHeight);
  EXPECT_EQ(ca.touchdownVelocity, cb.touchdownVelocity);
  EXPECT_EQ(ca.grfNonNegative, cb.grfNonNegative);
  EXPECT_EQ(ca.liftoffZeroForce, cb.liftoffZeroForce);
  EXPECT_EQ(ca.endAtWindow, cb.endAtWindow);
  EXPECT_EQ(ca.speedLimit_rad_per_s, cb.speedLimit_rad_per_s);
  EXPECT_EQ(ca.speedLimit_m_per_s, cb.speedLimit_m_per_s);
  EXPECT_EQ(ca.aboveGround, cb.aboveGround);
  EXPECT_EQ(ca.takeoffBehindBoard, cb.takeoffBehindBoard);
  EXPECT_EQ(ca.boardX_m, cb.boardX_m);
  EXPECT_EQ(ca.torqueLimit_Nm, cb.torqueLimit_Nm);
  EXPECT_EQ(ca.torqueRateLimit_Nm_per_s, cb.torqueRateLimit_Nm_per_s);
  ASSERT_EQ(a.parameters.size(), b.parameters.size());
  for (const auto& [name, pa] : a.parameters) {
    ASSERT_EQ(b.parameters.count(name), 1u) << name;
    const ParameterSpec& pb = b.parameters.at(name);
    EXPECT_EQ(pa.value, pb.value) << name;
    EXPECT_EQ(pa.estimate, pb.estimate) << name;
    expectSameInterval(pa.bounds, pb.bounds, name);
  }
  EXPECT_EQ(a.guess.from, b.guess.from);
  const SolverSpec &sa = a.solver, &sb = b.solver;
  EXPECT_EQ(sa.hessian, sb.hessian);
  EXPECT_EQ(sa.maxIterations, sb.maxIterations);
  EXPECT_EQ(sa.tolerance, sb.tolerance);
  EXPECT_EQ(sa.acceptableTolerance, sb.acceptableTolerance);
  EXPECT_EQ(sa.acceptableObjectiveChange, sb.acceptableObjectiveChange);
  EXPECT_EQ(sa.threads, sb.threads);
  EXPECT_EQ(sa.integrator, sb.integrator);
  EXPECT_EQ(sa.relativeTolerance, sb.relativeTolerance);
  EXPECT_EQ(sa.controls, sb.controls);
  EXPECT_EQ(sa.barrier, sb.barrier);
  EXPECT_EQ(sa.stallRestarts, sb.stallRestarts);
  EXPECT_EQ(sa.stopAtStall, sb.stopAtStall);
  EXPECT_EQ(sa.ipoptStrings, sb.ipoptStrings);
  EXPECT_EQ(sa.ipoptNumbers, sb.ipoptNumbers);
  EXPECT_EQ(sa.ipoptIntegers, sb.ipoptIntegers);
  EXPECT_EQ(sa.checkpointEvery, sb.checkpointEvery);
}

// A fresh directory under the build's temporary folder, removed with the fixture.
class ExperimentFileDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("longjump_expfile_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "experiments");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const fs::path& relative, const std::string& text) {
    std::ofstream(dir_ / relative) << text;
  }
  fs::path dir_;
};

}  // namespace

// ------------------------------------------------------------------ reading

TEST(ExperimentFile, FullFileReadsEveryFieldAsWritten) {
  ExperimentSpec s = parse(kFull);
  EXPECT_EQ(s.name, "exp");
  EXPECT_EQ(s.source, fs::path("exp.toml"));
  EXPECT_EQ(s.description, "Amputee take-off, last contact");
  EXPECT_EQ(s.subject, "amputee");
  EXPECT_EQ(s.variant, "2d+");
  EXPECT_EQ(s.kind, "reconstruction");

  EXPECT_EQ(s.reference.motion, "references/sprint-ja1/sprint_2dplus.csv");
  EXPECT_EQ(s.reference.format, "csv");
  EXPECT_DOUBLE_EQ(s.reference.start_s, 0.25);
  EXPECT_DOUBLE_EQ(s.reference.end_s, 1.5);
  EXPECT_EQ(s.reference.torques, "references/sprint-ja1/sprint_2dplus_id.csv");
  EXPECT_EQ(s.reference.measuredGrf,
            (std::vector<std::string>{"references/sprint-ja1/contact1_grf.csv",
                                      "references/sprint-ja1/contact2_grf.csv"}));
  EXPECT_EQ(s.reference.events, "plates");
  EXPECT_DOUBLE_EQ(s.reference.contactHeight_m, 0.05);
  EXPECT_DOUBLE_EQ(s.reference.contactSpeed_m_s, 1.2);
  EXPECT_DOUBLE_EQ(s.reference.markerLowpass_hz, 10);

  ASSERT_EQ(s.phases.size(), 4u);
  EXPECT_EQ(s.phases[0].name, "approach");
  EXPECT_EQ(s.phases[0].kind, PhaseKind::Flight);
  EXPECT_EQ(s.phases[0].point, "");
  EXPECT_EQ(s.phases[0].intervals, 4);
  EXPECT_FALSE(s.phases[0].duration_s.has_value());
  EXPECT_DOUBLE_EQ(s.phases[0].durationFactor.lower, 0.5);  // from [phase_defaults]
  EXPECT_DOUBLE_EQ(s.phases[0].durationFactor.upper, 1.5);
  EXPECT_EQ(s.phases[1].name, "touchdown1");
  EXPECT_EQ(s.phases[1].kind, PhaseKind::Touchdown);
  EXPECT_EQ(s.phases[1].point, "rsp_tip");
  EXPECT_EQ(s.phases[2].name, "contact1");
  EXPECT_EQ(s.phases[2].kind, PhaseKind::Contact);
  EXPECT_EQ(s.phases[2].intervals, 8);  // from [phase_defaults]
  ASSERT_TRUE(s.phases[2].duration_s.has_value());
  EXPECT_DOUBLE_EQ(s.phases[2].duration_s->lower, 0.1);
  EXPECT_DOUBLE_EQ(s.phases[2].duration_s->upper, 0.2);
  EXPECT_EQ(s.phases[3].name, "flight2");  // the second flight
  EXPECT_DOUBLE_EQ(s.phases[3].durationFactor.lower, 0.8);
  EXPECT_DOUBLE_EQ(s.phases[3].durationFactor.upper, 1.2);

  EXPECT_DOUBLE_EQ(s.objective.trackingWeight, 2.0);
  EXPECT_DOUBLE_EQ(s.objective.translationScale_m, 0.02);
  EXPECT_DOUBLE_EQ(s.objective.rotationScale_rad, 0.03);
  EXPECT_DOUBLE_EQ(s.objective.controlWeight, 1e-6);
  EXPECT_EQ(s.objective.dofScale,
            (std::map<std::string, double>{{"knee_l", 0.05}, {"pelvis_tx", 0.005}}));

  EXPECT_FALSE(s.constraints.touchdownHeight);
  EXPECT_FALSE(s.constraints.touchdownVelocity);
  EXPECT_FALSE(s.constraints.grfNonNegative);
  EXPECT_FALSE(s.constraints.liftoffZeroForce);
  EXPECT_EQ(s.constraints.aboveGround, (std::vector<std::string>{"heel_l", "rsp_tip"}));
  EXPECT_TRUE(s.constraints.takeoffBehindBoard);
  EXPECT_DOUBLE_EQ(s.constraints.boardX_m, 12.5);
  EXPECT_DOUBLE_EQ(s.constraints.torqueLimit_Nm, 900);
  EXPECT_DOUBLE_EQ(s.constraints.torqueRateLimit_Nm_per_s, 5e4);

  ASSERT_EQ(s.parameters.size(), 2u);
  const ParameterSpec& k = s.parameters.at("rsp_stiffness");
  EXPECT_DOUBLE_EQ(k.value, 3000);
  EXPECT_TRUE(k.estimate);
  EXPECT_DOUBLE_EQ(k.bounds.lower, 1000);
  EXPECT_DOUBLE_EQ(k.bounds.upper, 6000);
  EXPECT_DOUBLE_EQ(s.parameters.at("rsp_rest_angle").value, 0.1);
  EXPECT_FALSE(s.parameters.at("rsp_rest_angle").estimate);

  EXPECT_EQ(s.guess.from, "results/previous");
  EXPECT_EQ(s.solver.hessian, "limited-memory");
  EXPECT_EQ(s.solver.maxIterations, 300);
  EXPECT_DOUBLE_EQ(s.solver.tolerance, 1e-5);
  EXPECT_DOUBLE_EQ(s.solver.acceptableTolerance, 1e-3);
  EXPECT_EQ(s.solver.threads, 4);
  EXPECT_EQ(s.solver.integrator, IntegratorMethod::Adams);
  EXPECT_DOUBLE_EQ(s.solver.relativeTolerance, 1e-7);
  EXPECT_EQ(s.solver.controls, "constant");
  EXPECT_EQ(s.solver.checkpointEvery, 10);
  EXPECT_EQ(s.solver.barrier, "adaptive");
  EXPECT_EQ(s.solver.stallRestarts, 2);
  EXPECT_FALSE(s.solver.stopAtStall);
  // Ipopt's own options by type: TOML strings, numbers and integers.
  EXPECT_EQ(s.solver.ipoptStrings,
            (std::map<std::string, std::string>{{"perturb_always_cd", "yes"}}));
  EXPECT_EQ(s.solver.ipoptNumbers, (std::map<std::string, double>{{"mu_init", 0.01}}));
  EXPECT_EQ(s.solver.ipoptIntegers, (std::map<std::string, int>{{"acceptable_iter", 5}}));
}

TEST(ExperimentFile, DefaultsAreFilledIn) {
  ExperimentSpec s = parse(kMinimal);
  EXPECT_EQ(s.kind, "reconstruction");
  EXPECT_EQ(s.reference.format, "auto");
  EXPECT_EQ(s.reference.events, "auto");
  EXPECT_EQ(s.reference.torques, "");
  EXPECT_TRUE(s.reference.measuredGrf.empty());
  EXPECT_DOUBLE_EQ(s.reference.contactHeight_m, 0.04);
  EXPECT_DOUBLE_EQ(s.reference.contactSpeed_m_s, 1.5);
  EXPECT_DOUBLE_EQ(s.reference.markerLowpass_hz, 15);
  ASSERT_EQ(s.phases.size(), 4u);
  EXPECT_EQ(s.phases[0].name, "flight1");
  EXPECT_EQ(s.phases[1].name, "touchdown1");
  EXPECT_EQ(s.phases[2].name, "contact1");
  EXPECT_EQ(s.phases[3].name, "flight2");
  for (int i : {0, 2, 3}) {
    EXPECT_EQ(s.phases[i].intervals, 6);
    EXPECT_FALSE(s.phases[i].duration_s.has_value());
    EXPECT_DOUBLE_EQ(s.phases[i].durationFactor.lower, 0.6);
    EXPECT_DOUBLE_EQ(s.phases[i].durationFactor.upper, 1.4);
  }
  EXPECT_DOUBLE_EQ(s.objective.trackingWeight, 1.0);
  EXPECT_DOUBLE_EQ(s.objective.translationScale_m, 0.01);
  EXPECT_DOUBLE_EQ(s.objective.rotationScale_rad, 0.0175);
  EXPECT_DOUBLE_EQ(s.objective.controlWeight, 1e-8);
  EXPECT_TRUE(s.objective.dofScale.empty());
  EXPECT_TRUE(s.constraints.touchdownHeight);
  EXPECT_TRUE(s.constraints.grfNonNegative);
  EXPECT_FALSE(s.constraints.takeoffBehindBoard);
  EXPECT_TRUE(s.constraints.aboveGround.empty());
  EXPECT_DOUBLE_EQ(s.constraints.torqueLimit_Nm, 1500);
  EXPECT_TRUE(s.parameters.empty());
  EXPECT_EQ(s.guess.from, "reference");
  EXPECT_EQ(s.solver.hessian, "gauss-newton-bfgs");
  EXPECT_EQ(s.solver.maxIterations, 500);
  EXPECT_EQ(s.solver.threads, 2);
  EXPECT_EQ(s.solver.integrator, IntegratorMethod::Bdf);
  EXPECT_EQ(s.solver.controls, "linear");
  EXPECT_EQ(s.solver.checkpointEvery, 5);
}

// ------------------------------------------------------------------ bad input

TEST(ExperimentFile, SyntaxErrorNamesFileAndLine) {
  expectParseError("description = \"x\nsubject = 1\n", {"exp.toml", "line 1"});
}

TEST(ExperimentFile, UnknownKeysAreNamedWithSuggestion) {
  expectParseError(
      std::string(kMinimal) + "\n[solver]\nmax_iteration = 10\n",
      {"exp.toml", "solver.max_iteration", "unknown key", "did you mean \"max_iterations\""});
  expectParseError(replaced(kMinimal, "description", "descripton = \"x\"\ndescription"),
                   {"exp.toml", "descripton", "did you mean \"description\""});
  expectParseError(replaced(kMinimal, "kind = \"touchdown\"", "kind = \"touchdown\"\npont = 1"),
                   {"exp.toml", "phases.2.pont", "unknown key", "did you mean \"point\""});
  expectParseError(std::string(kMinimal) + "\n[parameters.rsp_stifness]\nvalue = 1\n",
                   {"exp.toml", "parameters.rsp_stifness", "unknown parameter",
                    "did you mean \"rsp_stiffness\""});
}

TEST(ExperimentFile, MissingRequiredKeysAreNamed) {
  expectParseError(replaced(kMinimal, "subject = \"nonamputee\"", ""),
                   {"exp.toml", "subject", "missing (required)"});
  expectParseError(replaced(kMinimal, "end_s = 0.9", ""),
                   {"exp.toml", "reference.end_s", "missing (required)"});
  expectParseError(replaced(kMinimal, "motion = \"references/sprint-ja1/sprint_3d.csv\"", ""),
                   {"exp.toml", "reference.motion", "missing (required)"});
  expectParseError(
      replaced(kMinimal, "kind = \"contact\"\npoint = \"toe_r\"", "kind = \"contact\""),
      {"exp.toml", "phases.3.point", "missing (required)"});
  expectParseError(R"(description = "x"
subject = "nonamputee"
variant = "3d"
[reference]
motion = "a.csv"
start_s = 0
end_s = 1
)",
                   {"exp.toml", "phases", "missing (required)"});
  expectParseError(
      std::string(kMinimal) + "\n[parameters.rsp_damping]\nvalue = 10\nestimate = true\n",
      {"exp.toml", "parameters.rsp_damping.bounds", "required when estimate = true"});
}

TEST(ExperimentFile, WrongTypesAreNamed) {
  expectParseError(replaced(kMinimal, "end_s = 0.9", "end_s = \"0.9\""),
                   {"exp.toml", "reference.end_s", "expected a number, got a string"});
  expectParseError(std::string(kMinimal) + "\n[constraints]\ngrf_nonnegative = 1\n",
                   {"exp.toml", "constraints.grf_nonnegative", "expected true or false"});
  expectParseError(std::string(kMinimal) + "\n[solver]\nthreads = 2.5\n",
                   {"exp.toml", "solver.threads", "expected an integer from 1 to 256", "2.5"});
  expectParseError(std::string(kMinimal) + "\n[solver.ipopt]\nmu_init = [0.1]\n",
                   {"exp.toml", "solver.ipopt.mu_init", "an Ipopt option's value", "array"});
  expectParseError(std::string(kMinimal) + "\n[solver]\nbarrier = \"fast\"\n",
                   {"exp.toml", "solver.barrier", "\"monotone\", \"adaptive\""});
  expectParseError(std::string(kMinimal) + "\n[constraints]\nabove_ground = \"toe_r\"\n",
                   {"exp.toml", "constraints.above_ground", "expected an array of strings"});
  expectParseError(replaced(kMinimal, "variant = \"3d\"", "variant = \"2d\""),
                   {"exp.toml", "variant", "expected one of \"3d\", \"2d+\"", "got \"2d\""});
}

TEST(ExperimentFile, ValuesOutOfRangeAreRejected) {
  const std::string flight = "kind = \"flight\"\n";
  auto inFirstPhase = [&](const std::string& line) {
    return replaced(kMinimal, flight, flight + line + "\n");
  };
  expectParseError(inFirstPhase("intervals = 0"),
                   {"exp.toml", "phases.1.intervals", "from 1 to 200", "got 0"});
  expectParseError(inFirstPhase("intervals = 201"), {"phases.1.intervals", "got 201"});
  expectParseError(inFirstPhase("duration_s = [0.1, 11]"),
                   {"phases.1.duration_s", "> 0 and <= 10", "got 11"});
  expectParseError(inFirstPhase("duration_s = [0, 0.2]"), {"phases.1.duration_s", "got 0"});
  expectParseError(inFirstPhase("duration_factor = [-0.5, 1]"),
                   {"phases.1.duration_factor", "a factor > 0", "got -0.5"});
  expectParseError(inFirstPhase("duration_factor = [0.5]"),
                   {"phases.1.duration_factor", "[lower, upper]", "got 1"});
  const std::string m(kMinimal);
  expectParseError(m + "[solver]\ntolerance = 1\n",
                   {"exp.toml", "solver.tolerance", "(0, 1)", "got 1"});
  expectParseError(m + "[solver]\nrelative_tolerance = 0\n", {"solver.relative_tolerance"});
  expectParseError(m + "[solver]\nthreads = 257\n", {"solver.threads", "1 to 256"});
  expectParseError(m + "[solver]\nmax_iterations = 0\n",
                   {"solver.max_iterations", "1 to 100000", "got 0"});
  expectParseError(m + "[solver]\ntolerance = 1e-3\nacceptable_tolerance = 1e-4\n",
                   {"solver.acceptable_tolerance", ">= tolerance"});
  expectParseError(m + "[objective]\ntracking_weight = -1\n",
                   {"objective.tracking_weight", "a weight >= 0", "got -1"});
  expectParseError(m + "[objective]\nrotation_scale_rad = 0\n",
                   {"objective.rotation_scale_rad", "> 0"});
  expectParseError(m + "[objective.dof_scale]\nknee_r = -0.1\n",
                   {"objective.dof_scale.knee_r", "> 0"});
  expectParseError(m + "[constraints]\ntorque_limit_Nm = 0\n", {"constraints.torque_limit_Nm"});
  expectParseError(m + "[parameters.rsp_stiffness]\nvalue = 0.5\n",
                   {"parameters.rsp_stiffness.value", "from 1 to 1e6", "got 0.5"});
}

TEST(ExperimentFile, CrossingBoundsAreRejected) {
  const std::string flight = "kind = \"flight\"\n";
  expectParseError(replaced(kMinimal, flight, flight + "duration_s = [0.3, 0.2]\n"),
                   {"exp.toml", "phases.1.duration_s", "lower <= upper", "[0.3, 0.2]"});
  expectParseError(replaced(kMinimal, flight, flight + "duration_factor = [1.5, 0.5]\n"),
                   {"phases.1.duration_factor", "lower <= upper"});
  const std::string m(kMinimal);
  expectParseError(m + "[phase_defaults]\nduration_factor = [2, 1]\n",
                   {"phase_defaults.duration_factor", "lower <= upper"});
  expectParseError(m + "[parameters.rsp_stiffness]\nvalue = 3000\nestimate = true\n"
                       "bounds = [5000, 2000]\n",
                   {"parameters.rsp_stiffness.bounds", "lower <= upper"});
  expectParseError(m + "[parameters.rsp_stiffness]\nvalue = 8000\nestimate = true\n"
                       "bounds = [2000, 5000]\n",
                   {"parameters.rsp_stiffness.value", "outside bounds [2000, 5000]"});
  // A fixed parameter's value is not held to bounds it does not use.
  EXPECT_NO_THROW(parse(m + "[parameters.rsp_stiffness]\nvalue = 8000\nbounds = [2000, 5000]\n"));
  expectParseError(replaced(kMinimal, "end_s = 0.9", "end_s = 0.1"),
                   {"exp.toml", "reference.end_s", "after start_s = 0.1"});
}

// solver.stop_at_stall ends a solve at the stall after the block BFGS's last restart: with
// another Hessian or unlimited restarts it could never come, and the file says so.
TEST(ExperimentFile, AStopAtAStallNeedsTheBlockBfgsAndALimitOnItsRestarts) {
  const std::string m(kMinimal);
  expectParseError(m + "[solver]\nhessian = \"gauss-newton-bfgs\"\nstall_restarts = 1\n"
                       "stop_at_stall = true\n",
                   {"solver.stop_at_stall", "block-bfgs", "gauss-newton-bfgs"});
  expectParseError(m + "[solver]\nhessian = \"block-bfgs\"\nstop_at_stall = true\n",
                   {"solver.stop_at_stall", "stall_restarts >= 0"});
  const ExperimentSpec a =
      parse(m + "[solver]\nhessian = \"block-bfgs\"\nstall_restarts = 0\nstop_at_stall = true\n");
  EXPECT_TRUE(a.solver.stopAtStall);
  // Written out only when set, and read back.
  const std::string formatted = formatExperiment(a);
  EXPECT_NE(formatted.find("stop_at_stall = true"), std::string::npos) << formatted;
  EXPECT_EQ(formatExperiment(parse(m)).find("stop_at_stall"), std::string::npos);
  expectSameSpec(a, parseExperiment(formatted, "formatted.toml", a.name));
}

TEST(ExperimentFile, InconsistentPhasesAreRejected) {
  // checkPhaseSequence: a touchdown must be followed by a contact of its point.
  expectParseError(replaced(kMinimal, "kind = \"contact\"\npoint = \"toe_r\"",
                            "kind = \"contact\"\npoint = \"toe_l\""),
                   {"exp.toml", "phases", "touchdown:toe_r must be followed by contact:toe_r"});
  expectParseError(
      replaced(kMinimal, "kind = \"touchdown\"\npoint = \"toe_r\"", "kind = \"touchdown\""),
      {"exp.toml", "phases.2.point", "missing (required)"});
  expectParseError(
      replaced(kMinimal, "kind = \"flight\"\n", "kind = \"flight\"\npoint = \"toe_r\"\n"),
      {"exp.toml", "phases.1.point", "a flight phase has no contact point"});
  expectParseError(replaced(kMinimal, "point = \"toe_r\"\n", "point = \"toe_r\"\nintervals = 3\n"),
                   {"exp.toml", "phases.2.intervals", "a touchdown is an instant"});
  expectParseError(
      replaced(kMinimal, "point = \"toe_r\"\n", "point = \"toe_r\"\nduration_s = [0.1, 0.2]\n"),
      {"phases.2.duration_s", "a touchdown is an instant"});
  expectParseError(
      replaced(kMinimal, "kind = \"flight\"\n", "kind = \"flight\"\nname = \"flight2\"\n"),
      {"exp.toml", "phases.4.name", "duplicate phase name \"flight2\"", "phase 1", "default name"});
  expectParseError(replaced(kMinimal, "kind = \"flight\"\n",
                            "kind = \"flight\"\nduration_s = [0.1, 0.2]\n"
                            "duration_factor = [0.5, 1]\n"),
                   {"phases.1.duration_factor", "not both"});
  expectParseError(replaced(kMinimal, "kind = \"flight\"\n", "kind = \"jump\"\n"),
                   {"phases.1.kind", "expected one of \"flight\", \"touchdown\", \"contact\""});
}

TEST(ExperimentFile, InconsistentReferenceAndKindAreRejected) {
  const std::string m(kMinimal);
  expectParseError(
      replaced(m, "start_s", "events = \"plate\"\nstart_s"),
      {"exp.toml", "reference.events", "\"auto\", \"plates\", \"recording\", \"kinematics\""});
  expectParseError(replaced(m, "start_s", "format = \"trc\"\nstart_s"),
                   {"reference.format", "\"auto\", \"csv\", \"c3d\", \"mot\""});
  expectParseError(replaced(m, "start_s", "static_trial = \"static.c3d\"\nstart_s"),
                   {"reference.static_trial", "only for a C3D reference"});
  expectParseError(replaced(m, "start_s", "coordinate_map = \"gait2392\"\nstart_s"),
                   {"reference.coordinate_map", "only for an OpenSim"});
  expectParseError(replaced(m, "variant = \"3d\"", "variant = \"3d\"\nkind = \"synthesis\""),
                   {"exp.toml", "synthesis", "missing (required)"});
  expectParseError(replaced(m, "variant = \"3d\"", "variant = \"3d\"\nkind = \"prediction\""),
                   {"exp.toml", "kind", "reconstruction", "synthesis"});
}

// ------------------------------------------------------------------ the model

TEST(ExperimentFile, ModelChecksNamePointsDofsAndTheRsp) {
  const Model& amputee = test::model("amputee", Variant::TwoDPlus);
  const Model& nonamputee = test::model("nonamputee", Variant::TwoDPlus);
  const ExperimentSpec full = parse(kFull);
  EXPECT_NO_THROW(checkAgainstModel(full, amputee));

  // The RSP parameters need a model with one.
  ExperimentSpec s = full;
  s.subject = "nonamputee";
  for (auto& p : s.phases)
    if (!p.point.empty()) p.point = "toe_r";
  s.constraints.aboveGround = {"heel_l"};
  expectError(test::errorOf([&] { checkAgainstModel(s, nonamputee); }),
              {"exp.toml", "parameters.rsp_", "no running-specific prosthesis"});
  s.parameters.clear();
  EXPECT_NO_THROW(checkAgainstModel(s, nonamputee));

  ExperimentSpec badPoint = s;
  badPoint.phases[1].point = badPoint.phases[2].point = "toe_rr";
  expectError(test::errorOf([&] { checkAgainstModel(badPoint, nonamputee); }),
              {"exp.toml", "phases.2.point", "unknown point \"toe_rr\"", "did you mean \"toe_r\""});
  ExperimentSpec badGround = s;
  badGround.constraints.aboveGround = {"rsp_tip"};
  expectError(test::errorOf([&] { checkAgainstModel(badGround, nonamputee); }),
              {"constraints.above_ground", "unknown point \"rsp_tip\""});
  ExperimentSpec badDof = s;
  badDof.objective.dofScale["kne_l"] = 0.1;
  expectError(test::errorOf([&] { checkAgainstModel(badDof, nonamputee); }),
              {"exp.toml", "objective.dof_scale.kne_l", "unknown DOF", "did you mean \"knee_l\""});
  expectError(
      test::errorOf([&] { checkAgainstModel(s, test::model("nonamputee", Variant::ThreeD)); }),
      {"variant", "\"2d+\"", "nonamputee/3d"});
  expectError(test::errorOf([&] { checkAgainstModel(full, nonamputee); }),
              {"subject", "\"amputee\""});
}

TEST(ExperimentFile, ARollingForefootIsAFootContactAfterATouchdown) {
  const std::string contact = "kind = \"contact\"\npoint = \"toe_r\"";
  const ExperimentSpec rolling =
      parse(replaced(kMinimal, contact, contact + "\nroll_radius_m = 0.1"));
  EXPECT_DOUBLE_EQ(rolling.phases[2].rollRadius_m, 0.1);
  EXPECT_DOUBLE_EQ(parse(kMinimal).phases[2].rollRadius_m, 0.0);
  const Model& m = test::model("nonamputee", Variant::ThreeD);
  EXPECT_NO_THROW(checkAgainstModel(rolling, m));
  // The resolved file keeps it (and a point contact writes none).
  EXPECT_DOUBLE_EQ(parse(formatExperiment(rolling)).phases[2].rollRadius_m, 0.1);
  EXPECT_EQ(formatExperiment(parse(kMinimal)).find("roll_radius_m"), std::string::npos);
  // --set reaches it like any phase key.
  EXPECT_DOUBLE_EQ(
      parse(kMinimal, {parseOverride("phases.3.roll_radius_m=0.15")}).phases[2].rollRadius_m, 0.15);

  expectParseError(replaced(kMinimal, contact, contact + "\nroll_radius_m = -0.1"),
                   {"exp.toml", "phases.3.roll_radius_m", "[0, 0.5] m"});
  expectParseError(
      replaced(kMinimal, "point = \"toe_r\"\n", "point = \"toe_r\"\nroll_radius_m = 0.1\n"),
      {"phases.2.roll_radius_m", "give roll_radius_m on the contact phase"});
  expectParseError(
      replaced(kMinimal, "kind = \"flight\"\n", "kind = \"flight\"\nroll_radius_m = 0.1\n"),
      {"phases.1.roll_radius_m", "a flight phase has no contact to roll"});
  // Only a foot rolls; a sequence cannot start in a rolling contact.
  ExperimentSpec hand = rolling;
  hand.phases[1].point = hand.phases[2].point = "hand_r";
  expectError(test::errorOf([&] { checkAgainstModel(hand, m); }),
              {"exp.toml", "phases.3.roll_radius_m", "a point on a foot", "hand_r"});
  ExperimentSpec first = rolling;
  first.phases.erase(first.phases.begin(), first.phases.begin() + 2);
  expectError(test::errorOf([&] { checkAgainstModel(first, m); }),
              {"phases.1.roll_radius_m", "must follow a touchdown"});
}

TEST(ExperimentFile, ModelCheckNamesTheSetThatGaveThePoint) {
  ExperimentSpec s = parse(
      kMinimal, {parseOverride("phases.2.point=toe_x"), parseOverride("phases.3.point=toe_x")});
  expectError(
      test::errorOf([&] { checkAgainstModel(s, test::model("nonamputee", Variant::ThreeD)); }),
      {"--set phases.2.point=toe_x", "phases.2.point", "unknown point \"toe_x\""});
}

// ------------------------------------------------------------------ --set

TEST(ExperimentFile, ParseOverrideSplitsAtTheFirstEquals) {
  Override o = parseOverride("reference.motion=a=b.csv");
  EXPECT_EQ(o.key, "reference.motion");
  EXPECT_EQ(o.value, "a=b.csv");
  expectError(test::errorOf([] { parseOverride("solver.threads"); }),
              {"--set", "solver.threads", "expected key=value"});
  expectError(test::errorOf([] { parseOverride("=3"); }), {"--set", "=3", "a key before '='"});
}

TEST(ExperimentFile, OverridesSetNumbersStringsAndBooleans) {
  const std::string m =
      std::string(kMinimal) + "[solver]\nmax_iterations = 100\ntolerance = 1e-6\n";
  ExperimentSpec s =
      parse(m, {parseOverride("solver.max_iterations=42"), parseOverride("solver.tolerance=1e-7"),
                parseOverride("reference.end_s=1"),  // an integer text for a float
                parseOverride("subject=amputee"), parseOverride("phases.3.point=toe_l"),
                parseOverride("phases.2.point=toe_l")});
  EXPECT_EQ(s.solver.maxIterations, 42);
  EXPECT_DOUBLE_EQ(s.solver.tolerance, 1e-7);
  EXPECT_DOUBLE_EQ(s.reference.end_s, 1.0);
  EXPECT_EQ(s.subject, "amputee");
  EXPECT_EQ(s.phases[1].point, "toe_l");
  EXPECT_EQ(s.phases[2].point, "toe_l");
  EXPECT_EQ(s.overrides.size(), 6u);
  // Later overrides win.
  EXPECT_EQ(parse(m, {parseOverride("solver.threads=3"), parseOverride("solver.threads=5")})
                .solver.threads,
            5);
}

TEST(ExperimentFile, OverridesInsertKeysTheFileLeavesOut) {
  ExperimentSpec s = parse(
      kMinimal,
      {parseOverride("phases.1.intervals=9"), parseOverride("solver.integrator=adams"),
       parseOverride("constraints.takeoff_behind_board=true"),
       parseOverride("objective.dof_scale.knee_r=0.02"), parseOverride("phases.3.name=takeoff")});
  EXPECT_EQ(s.phases[0].intervals, 9);
  EXPECT_EQ(s.solver.integrator, IntegratorMethod::Adams);
  EXPECT_TRUE(s.constraints.takeoffBehindBoard);
  EXPECT_DOUBLE_EQ(s.objective.dofScale.at("knee_r"), 0.02);
  EXPECT_EQ(s.phases[2].name, "takeoff");
}

TEST(ExperimentFile, OverrideErrorsNameTheSet) {
  const std::string m = std::string(kMinimal) + "[solver]\nmax_iterations = 100\n";
  // Existing integer: the text must be a number.
  expectParseError(
      m,
      {"--set solver.max_iterations=abc", "solver.max_iterations", "expected a number", "\"abc\""},
      {"solver.max_iterations=abc"});
  // Inserted, then refused by the reader with the --set as its source.
  expectParseError(m, {"--set solver.threads=abc", "solver.threads", "expected a number"},
                   {"solver.threads=abc"});
  expectParseError(m, {"--set solver.threads=0", "solver.threads", "1 to 256"},
                   {"solver.threads=0"});
  expectParseError(m, {"--set phases.1.intervals=6.5", "phases.1.intervals", "integer"},
                   {"phases.1.intervals=6.5"});
  expectParseError(m, {"--set solver.hessian=bfgs", "solver.hessian", "\"block-bfgs\""},
                   {"solver.hessian=bfgs"});
  // A boolean stays a boolean.
  expectParseError(m + "[constraints]\ngrf_nonnegative = true\n",
                   {"--set constraints.grf_nonnegative=yes", "expected true or false"},
                   {"constraints.grf_nonnegative=yes"});
  // Setting a table.
  expectParseError(m, {"--set solver=1", "solver", "is a table", "max_iterations"}, {"solver=1"});
  expectParseError(m, {"--set solver..threads=1", "no empty part"}, {"solver..threads=1"});
  expectParseError(m, {"--set description.x=1", "description is a string, not a table"},
                   {"description.x=1"});
  // Blanks around a number are not part of it.
  EXPECT_EQ(parse(m, {parseOverride("solver.max_iterations= 42 ")}).solver.maxIterations, 42);
}

TEST(ExperimentFile, UnknownKeyViaSetFailsWithSuggestion) {
  expectParseError(kMinimal,
                   {"--set solver.max_iteration=10", "solver.max_iteration", "unknown key",
                    "did you mean \"max_iterations\""},
                   {"solver.max_iteration=10"});
  expectParseError(
      kMinimal, {"--set refrence.end_s=2", "refrence", "unknown key", "did you mean \"reference\""},
      {"refrence.end_s=2"});
}

TEST(ExperimentFile, OverrideOfAMissingPhaseSaysHowManyThereAre) {
  expectParseError(
      kMinimal, {"--set phases.99.intervals=3", "phases.99", "phases has 4 phases", "from 1 to 4"},
      {"phases.99.intervals=3"});
  expectParseError(kMinimal, {"--set phases.0.intervals=3", "from 1 to 4"},
                   {"phases.0.intervals=3"});
  expectParseError(kMinimal,
                   {"--set phases.intervals=3", "give the element's number", "phases.1.intervals"},
                   {"phases.intervals=3"});
}

TEST(ExperimentFile, OverridesSetArraysInBrackets) {
  const std::string m = replaced(kMinimal, "kind = \"flight\"\n",
                                 "kind = \"flight\"\nduration_factor = [0.6, 1.4]\n");
  ExperimentSpec s = parse(m, {parseOverride("phases.1.duration_factor=[0.5, 1.5]"),
                               parseOverride("phases.4.duration_s=[0.2,0.3]"),
                               parseOverride("reference.measured_grf=[a.csv, b.csv]"),
                               parseOverride("constraints.above_ground=[\"heel_r\"]")});
  EXPECT_DOUBLE_EQ(s.phases[0].durationFactor.lower, 0.5);
  EXPECT_DOUBLE_EQ(s.phases[0].durationFactor.upper, 1.5);
  ASSERT_TRUE(s.phases[3].duration_s.has_value());
  EXPECT_DOUBLE_EQ(s.phases[3].duration_s->lower, 0.2);
  EXPECT_DOUBLE_EQ(s.phases[3].duration_s->upper, 0.3);
  EXPECT_EQ(s.reference.measuredGrf, (std::vector<std::string>{"a.csv", "b.csv"}));
  EXPECT_EQ(s.constraints.aboveGround, (std::vector<std::string>{"heel_r"}));
  // One element by its number.
  EXPECT_DOUBLE_EQ(
      parse(m, {parseOverride("phases.1.duration_factor.2=1.25")}).phases[0].durationFactor.upper,
      1.25);
  // An existing array takes only an array; a bad one is refused by the reader, naming --set.
  expectParseError(m, {"--set phases.1.duration_factor=0.5", "expected an array in brackets"},
                   {"phases.1.duration_factor=0.5"});
  expectParseError(m, {"--set phases.1.duration_factor=[1.5, 0.5]", "lower <= upper"},
                   {"phases.1.duration_factor=[1.5, 0.5]"});
}

// ------------------------------------------------------------------ writing

TEST(ExperimentFile, FormatReadsBackEqual) {
  for (const char* text : {kFull, kMinimal}) {
    const ExperimentSpec a = parse(text);
    const std::string formatted = formatExperiment(a);
    const ExperimentSpec b = parseExperiment(formatted, "formatted.toml", a.name);
    expectSameSpec(a, b);
    EXPECT_EQ(formatExperiment(b), formatted);
  }
  // Every default is written out.
  const std::string minimal = formatExperiment(parse(kMinimal));
  for (const char* key :
       {"kind = \"reconstruction\"", "contact_height_m = ", "duration_factor = ", "intervals = 6",
        "checkpoint_every = 5", "torque_rate_limit_Nm_per_s = 100000", "above_ground = []",
        "integrator = \"bdf\""})
    EXPECT_NE(minimal.find(key), std::string::npos) << key << " not in\n" << minimal;
}

TEST_F(ExperimentFileDir, WriteReadsBackEqual) {
  const ExperimentSpec a = parse(kFull, {parseOverride("solver.threads=3")});
  writeExperiment(dir_ / "experiments" / "exp.toml", a);
  const ExperimentSpec b = readExperiment(dir_ / "experiments" / "exp.toml");
  expectSameSpec(a, b);
  EXPECT_EQ(b.solver.threads, 3);
  EXPECT_EQ(b.source, dir_ / "experiments" / "exp.toml");
  EXPECT_TRUE(b.overrides.empty());
}

// ------------------------------------------------------------------ listing and finding

TEST_F(ExperimentFileDir, ListingSortsByNameAndKeepsBrokenFiles) {
  write("experiments/zeta.toml", kMinimal);
  write("experiments/alpha.toml", kFull);
  write("experiments/broken.toml", replaced(kMinimal, "end_s = 0.9", "end_s = 0.05"));
  write("experiments/README.md", "not an experiment");
  const std::vector<ExperimentListing> list = listExperiments(dir_ / "experiments");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].name, "alpha");
  EXPECT_EQ(list[0].description, "Amputee take-off, last contact");
  EXPECT_TRUE(list[0].valid);
  EXPECT_EQ(list[1].name, "broken");
  EXPECT_FALSE(list[1].valid);
  expectError(list[1].description, {"broken.toml", "reference.end_s", "after start_s"});
  EXPECT_EQ(list[2].name, "zeta");
  EXPECT_EQ(list[2].description, "minimal");
  EXPECT_TRUE(list[2].valid);
  expectError(test::errorOf([&] { listExperiments(dir_ / "nothing"); }), {"not a directory"});
}

TEST_F(ExperimentFileDir, FindByNameOrPathAndSuggestOtherwise) {
  write("experiments/takeoff.toml", kMinimal);
  write("experiments/landing.toml", kMinimal);
  write("elsewhere.toml", kMinimal);
  EXPECT_EQ(findExperiment("takeoff", dir_), dir_ / "experiments" / "takeoff.toml");
  EXPECT_EQ(findExperiment((dir_ / "elsewhere.toml").string(), dir_), dir_ / "elsewhere.toml");
  expectError(test::errorOf([&] { findExperiment("takeof", dir_); }),
              {"takeof", "unknown experiment", "did you mean \"takeoff\"", "landing, takeoff"});
  expectError(test::errorOf([&] { findExperiment((dir_ / "nope.toml").string(), dir_); }),
              {"nope.toml", "no such experiment file", "landing, takeoff"});
  expectError(test::errorOf([&] { findExperiment((dir_ / "experiments").string(), dir_); }),
              {"not a regular file"});
}

// ------------------------------------------------------------------ the documentation

TEST(ExperimentFile, DocumentedExampleReadsAndFitsItsModel) {
  std::ifstream in(defaultProjectRoot() / "docs" / "experiments.md");
  const std::string doc(std::istreambuf_iterator<char>(in), {});
  const size_t section = doc.find("## Experiment file format");
  ASSERT_NE(section, std::string::npos);
  const size_t begin = doc.find("```toml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const size_t end = doc.find("```\n", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const ExperimentSpec s =
      parseExperiment(doc.substr(begin + 8, end - begin - 8), "docs/experiments.md", "example");
  EXPECT_EQ(s.subject, "sprinter-ja1");
  ASSERT_EQ(s.phases.size(), 4u);
  EXPECT_EQ(s.phases[2].intervals, 12);
  EXPECT_EQ(s.phases[3].intervals, 8);
  for (const auto& ref : {s.reference.motion, s.reference.torques, s.reference.measuredGrf[0]})
    EXPECT_TRUE(fs::is_regular_file(defaultProjectRoot() / ref)) << ref;
  const Model model = Model::build(test::subject("sprinter-ja1"), Variant::TwoDPlus);
  EXPECT_NO_THROW(checkAgainstModel(s, model));
}
