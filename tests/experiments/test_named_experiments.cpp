// The named experiments of experiments/ and their committed results
// (experiments/results/NAME/, made by `longjump run NAME -o experiments/results/NAME`):
//  - a small experiment solved afresh agrees with its committed result;
//  - the reconstruction of a simulated push-off (references/simulated, known torques and GRF)
//    from its coordinates alone recovers the torques and the GRF;
//  - every committed solution is dynamically consistent by its own dense trajectory alone:
//    CoM acceleration = -g in flight and GRF/m - g in contact, F_z >= 0, torques within the
//    experiment's bounds;
//  - every committed synthesis keeps its fitted torque muscles' limits at the nodes, jumps
//    farther than its reconstruction and takes off as real long jumpers do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/paths.hpp"
#include "common/read_file.hpp"
#include "experiments/experiment.hpp"
#include "experiments/long_jump_ocp.hpp"
#include "experiments/reference_motion.hpp"
#include "experiments/runner.hpp"
#include "io/table.hpp"
#include "model/model.hpp"
#include "model/state_layout.hpp"
#include "model/subject.hpp"
#include "muscle/muscle_set.hpp"
#include "muscle/torque_limits.hpp"
#include "ocp/transcription.hpp"

using namespace longjump;
namespace fs = std::filesystem;

namespace {

fs::path root() { return defaultProjectRoot(); }
fs::path committed(const std::string& name) { return root() / "experiments" / "results" / name; }

nlohmann::json readJson(const fs::path& file) {
  return nlohmann::json::parse(readFileText(file, "results"));
}

experiments::RunResult runAfresh(const std::string& name, int threads = 2) {
  const experiments::ExperimentSpec spec =
      experiments::readExperiment(experiments::findExperiment(name, root()));
  experiments::RunOptions o;
  o.projectRoot = root();
  o.outputDir = fs::temp_directory_path() / "longjump_named_experiments" / name;
  o.threads = threads;
  o.figures = false;
  return experiments::runExperiment(spec, o);
}

TEST(CodeVersion, AScriptsVersionStandsForTheTreesState) {
  // scripts/make_stand_ins.sh names the version it checked clean at its start, so that its own
  // earlier outputs do not make the later ones "-dirty".
  ASSERT_EQ(unsetenv("LONGJUMP_CODE_VERSION"), 0);
  const std::string own = experiments::codeVersion(defaultProjectRoot());
  EXPECT_FALSE(own.empty());
  ASSERT_EQ(setenv("LONGJUMP_CODE_VERSION", "abc1234", 1), 0);
  EXPECT_EQ(experiments::codeVersion(defaultProjectRoot()), "abc1234");
  ASSERT_EQ(setenv("LONGJUMP_CODE_VERSION", "", 1), 0);
  EXPECT_EQ(experiments::codeVersion(defaultProjectRoot()), own);  // empty: the tree's own
  ASSERT_EQ(unsetenv("LONGJUMP_CODE_VERSION"), 0);
}

TEST(NamedExperiments, FlightSolvedAfreshAgreesWithItsCommittedResult) {
  ASSERT_TRUE(fs::exists(committed("flight") / "summary.json"))
      << "make it with: longjump run flight -o experiments/results/flight";
  const nlohmann::json before = readJson(committed("flight") / "summary.json");
  const experiments::RunResult r = runAfresh("flight");
  ASSERT_TRUE(r.published) << r.solve.statusText;
  EXPECT_NEAR(r.summary["objective"].get<double>(), before["objective"].get<double>(),
              1e-4 * std::max(1.0, before["objective"].get<double>()));
  EXPECT_NEAR(r.summary["rmse_rotation_rad"].get<double>(),
              before["rmse_rotation_rad"].get<double>(), 1e-4);
  // Node by node: the same solution to the solver's tolerance.
  const Table a = Table::readCsv(committed("flight") / "nodes.csv");
  const Table b = Table::readCsv(r.resultsDir / "nodes.csv");
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.names(), b.names());
  double worst = 0;
  for (int c = 0; c < a.cols(); ++c) {
    if (a.names()[c].find("_tau") != std::string::npos ||
        a.names()[c].find("_taudot") != std::string::npos)
      continue;  // torques and rates: compared through the motion they make
    worst = std::max(worst, (a.data().col(c) - b.data().col(c)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-3) << "largest difference of a coordinate, speed or time at a node";
}

TEST(NamedExperiments, PushOffRecoversTheSimulatedTorquesAndGrf) {
  const experiments::RunResult r = runAfresh("push-off");
  ASSERT_TRUE(r.published) << r.solve.statusText;
  const nlohmann::json& s = r.summary;
  EXPECT_LT(s["rmse_translation_m"].get<double>(), 1e-3);
  EXPECT_LT(s["rmse_rotation_rad"].get<double>(), 2e-3);
  const auto& c = s["contacts"][0];
  ASSERT_TRUE(c["measured"].is_object()) << c.dump(2);
  const auto& m = c["measured"];
  EXPECT_GT(m["r_vertical"].get<double>(), 0.95) << c.dump(2);
  EXPECT_LT(m["rmse_vertical_pct_bw"].get<double>(), 10.0) << c.dump(2);
  EXPECT_NEAR(c["peak_grf_N"].get<double>(), m["peak_grf_N"].get<double>(),
              0.1 * m["peak_grf_N"].get<double>());
  // The simulation's torques (references/simulated/push_off_torques.csv; zero elsewhere).
  const Table truth = Table::readCsv(root() / "references/simulated/push_off_torques.csv");
  const Table traj = Table::readCsv(r.resultsDir / "trajectory.csv");
  const Model model =
      Model::build(loadSubject(resolveSubjectFile("nonamputee", root())), Variant::TwoDPlus);
  for (const std::string& a : model.actuatorNames()) {
    const double expected =
        truth.hasColumn(a + "_tau") ? truth(0, truth.columnIndex(a + "_tau")) : 0.0;
    const Eigen::VectorXd tau = traj.column(a + "_tau");
    const double rms = std::sqrt((tau.array() - expected).square().mean());
    EXPECT_LT(rms, 15.0) << a << ": RMS error of the recovered torque (N m), true " << expected;
  }
}

// The RSP stiffness as an OCP parameter (exact fp): from the coordinates of a simulated blade
// stance (references/simulated/blade.csv, made with the subject's k = 3150 N m/rad) and a
// guess of 2500, the reconstruction finds k and the stance's GRF.
TEST(NamedExperiments, BladeRecoversTheRspStiffness) {
  const experiments::RunResult r = runAfresh("blade");
  ASSERT_TRUE(r.published) << r.solve.statusText;
  const nlohmann::json& s = r.summary;
  EXPECT_NEAR(s["rsp_k_Nm_per_rad"].get<double>(), 3150.0, 0.02 * 3150.0);
  const auto& c = s["contacts"][0];
  ASSERT_TRUE(c["measured"].is_object()) << c.dump(2);
  EXPECT_GT(c["measured"]["r_vertical"].get<double>(), 0.98) << c.dump(2);
  EXPECT_NEAR(c["peak_grf_N"].get<double>(), c["measured"]["peak_grf_N"].get<double>(),
              0.05 * c["measured"]["peak_grf_N"].get<double>());
  // The blade's compression (stump end to tip) at the peak load: a plausibility figure.
  EXPECT_GT(c["blade_compression_m"].get<double>(), 0.005);
  EXPECT_LT(c["blade_compression_m"].get<double>(), 0.1);
}

TEST(NamedExperiments, CommittedSolutionsAreDynamicallyConsistent) {
  const fs::path dir = root() / "experiments" / "results";
  ASSERT_TRUE(fs::is_directory(dir));
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!fs::exists(entry.path() / "trajectory.csv")) continue;
    const std::string name = entry.path().filename().string();
    const nlohmann::json s = readJson(entry.path() / "summary.json");
    const experiments::ExperimentSpec spec =
        experiments::readExperiment(entry.path() / "experiment.toml");
    const Table t = Table::readCsv(entry.path() / "trajectory.csv");
    const double mass = s["body_mass_kg"].get<double>(), g = 9.81;
    const Eigen::VectorXd time = t.column("t"), phase = t.column("phase");
    const Eigen::MatrixXd v = t.columns({"com_vx", "com_vz"}), f = t.columns({"grf_x", "grf_z"});
    double worstFlight = 0, worstContact = 0, minFz = 1e9;
    for (int k = 1; k + 1 < t.rows(); ++k) {
      // Three-point differences of the CoM velocity inside one phase, away from its ends. The
      // 1 ms grid also holds the node times, so the spacing is uneven: the weights below are
      // second-order on any spacing (a plain central difference there is first-order, an
      // error of (h2 - h1)/2 times the jerk, up to 1 m/s^2 after a sprint touchdown).
      if (phase[k - 1] != phase[k] || phase[k + 1] != phase[k]) continue;
      const double h1 = time[k] - time[k - 1], h2 = time[k + 1] - time[k];
      if (!(h1 > 1e-6) || !(h2 > 1e-6)) continue;
      const Eigen::Vector2d a =
          (h1 * h1 * v.row(k + 1) - h2 * h2 * v.row(k - 1) + (h2 * h2 - h1 * h1) * v.row(k))
              .transpose() /
          (h1 * h2 * (h1 + h2));
      const Eigen::Vector2d expected = f.row(k).transpose() / mass - Eigen::Vector2d(0, g);
      const double err = (a - expected).norm();
      const bool contact = f.row(k).norm() > 0;
      (contact ? worstContact : worstFlight) = std::max(contact ? worstContact : worstFlight, err);
      minFz = std::min(minFz, f(k, 1));
    }
    // 1 ms differences of a smooth motion: O(h^2) errors well below 0.05 m/s^2 (a missing
    // force of 4 N on 80 kg); contact accelerations change fast at touchdown and lift-off.
    EXPECT_LT(worstFlight, 0.05) << name << ": CoM acceleration against -g in flight (m/s^2)";
    EXPECT_LT(worstContact, 0.5) << name << ": CoM acceleration against GRF/m - g (m/s^2)";
    // F_z >= 0 holds at the nodes and at the experiment's interior points
    // (constraints.interior_points); between those the force may still dip a little:
    // reconstruct-amputee-2d with 3 interior points, -4.5 N (0.6 % of its weight), where the
    // nodes alone let it reach -53 N. Held to 1 % of the weight, 30 times less than the nodes
    // alone allow. Without interior points the bound is exact to 1e-6.
    const double fzTolerance = spec.constraints.interiorPoints > 0 ? 1e-2 : 1e-6;
    EXPECT_GE(minFz, -fzTolerance * mass * g) << name << ": F_z";
    double tauMax = 0;
    for (const std::string& c : t.names())
      if (c.size() > 4 && c.compare(c.size() - 4, 4, "_tau") == 0)
        tauMax = std::max(tauMax, t.column(c).cwiseAbs().maxCoeff());
    // The same for the torque states (quadratic between the nodes): the residual knee of
    // reconstruct-amputee-2d at its 1500 N m bound for 40 ms of the take-off reaches 1501.7 N m
    // between the interior points (0.11 %), 1507 N m with nodes alone. Held to 0.2 %.
    const double tauTolerance = spec.constraints.interiorPoints > 0 ? 2e-3 : 1e-6;
    EXPECT_LE(tauMax, spec.constraints.torqueLimit_Nm * (1 + tauTolerance)) << name;
    ++checked;
  }
  EXPECT_GE(checked, 2) << "committed results in " << dir.string();
}

// The paper's motion synthesis, checked from its committed nodes alone: the torques within the
// fitted muscles' limits at every node (issue 12: at most 1e-3 N m over), a jump longer than
// the reconstruction it starts from (as in the paper), and a take-off within the range real
// long jumpers reach: angle 15-25 deg, CoM velocity 8-10.1 m/s forward and 2.5-3.9 m/s up.
// The range spans the paper's recorded and synthesized jumps (16.4-20.3 deg; 9.85 and 9.99 m/s
// forward, 3.0-3.6 m/s up) and the world-class jump of Coh, Zvan & Kugovnik 2017 (24.1 deg,
// 8.10 / 3.90 m/s; docs/experiments.md, "[synthesis]").
TEST(NamedExperiments, CommittedSynthesesKeepTheirLimitsAndOutjumpTheirReconstructions) {
  int checked = 0;
  for (const char* name : {"synthesize-nonamputee", "synthesize-amputee"}) {
    const fs::path dir = committed(name);
    ASSERT_TRUE(fs::exists(dir / "summary.json")) << name << " is not committed";
    const nlohmann::json s = readJson(dir / "summary.json");
    EXPECT_TRUE(s.value("converged", false)) << name;
    const experiments::ExperimentSpec spec = experiments::readExperiment(dir / "experiment.toml");
    const Model model = Model::build(loadSubject(resolveSubjectFile(spec.subject, root())),
                                     parseVariant(spec.variant));
    const StateLayout L(model);
    const muscle::MuscleSet muscles = muscle::MuscleSet::forModel(model, root());
    const muscle::TorqueLimits limits(muscles, model);
    const Table nodes = Table::readCsv(dir / "nodes.csv");
    std::vector<std::string> tauColumns;
    for (const std::string& c : nodes.names())
      if (c.size() > 4 && c.compare(c.size() - 4, 4, "_tau") == 0) tauColumns.push_back(c);
    ASSERT_EQ(static_cast<int>(tauColumns.size()), L.nact()) << name;
    double worst = -1e9;
    Eigen::VectorXd q(L.nq()), qdot(L.nq()), lo(L.nact()), hi(L.nact()), tau(L.nact());
    for (int k = 0; k < nodes.rows(); ++k) {
      for (int d = 0; d < L.nq(); ++d) {
        q[d] = nodes.column(model.dofs()[d].name)[k];
        qdot[d] = nodes.column(model.dofs()[d].name + "_qdot")[k];
      }
      for (int a = 0; a < L.nact(); ++a) tau[a] = nodes.column(tauColumns[a])[k];
      limits.calc(q, qdot, lo, hi);
      worst = std::max({worst, (tau - hi).maxCoeff(), (lo - tau).maxCoeff()});
    }
    EXPECT_LE(worst, 1e-3) << name << ": torque beyond the fitted muscles' limits (N m)";
    const double reconstructed = s["synthesis"]["reconstruction"]["jump_distance_m"].get<double>();
    EXPECT_GT(s["jump_distance_m"].get<double>(), reconstructed) << name;
    const double angle = s["takeoff_angle_deg"].get<double>();
    const double vx = s["takeoff_com_velocity_mps"][0].get<double>();
    const double vz = s["takeoff_com_velocity_mps"][1].get<double>();
    EXPECT_GE(angle, 15.0) << name;
    EXPECT_LE(angle, 25.0) << name;
    EXPECT_GE(vx, 8.0) << name;
    EXPECT_LE(vx, 10.1) << name;
    EXPECT_GE(vz, 2.5) << name;
    EXPECT_LE(vz, 3.9 + 1e-3) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

}  // namespace

namespace {

// The whole composed NLP of a named experiment against central differences: every function
// the composition adds (tracking, control, GRF, touchdown, ground, end time) in place, with
// free durations, at the reference guess (two intervals per phase: one 60 ms interval of the
// simulated push-off's spinning free foot is too ill-conditioned for differences).
ocp::DerivativeCheckReport checkComposed(const std::string& name, const std::vector<int>& phases,
                                         int intervals) {
  std::vector<experiments::Override> set;
  for (int p : phases)
    set.push_back({"phases." + std::to_string(p) + ".intervals", std::to_string(intervals)});
  set.push_back({"solver.relative_tolerance", "1e-9"});
  const experiments::ExperimentSpec spec =
      experiments::readExperiment(experiments::findExperiment(name, root()), set);
  const Model model = Model::build(loadSubject(resolveSubjectFile(spec.subject, root())),
                                   parseVariant(spec.variant));
  auto ref = std::make_shared<const experiments::ReferenceMotion>(
      experiments::loadReferenceMotion(spec.reference, model, root(), fs::path()));
  const experiments::LongJumpOcp lj = experiments::composeLongJumpOcp(spec, model, ref);
  ocp::MultipleShooting nlp(lj.problem);
  const ocp::Iterate guess = experiments::guessFromReference(lj, *ref);
  ocp::DerivativeCheckOptions o;
  o.perturbation = 1e-5;
  // The tracking term's time columns are central differences of the reference splines in t
  // and agree to 3e-4 (scaled) here; a missing or wrong term is O(1).
  o.tolerance = 1e-3;
  return ocp::checkDerivatives(nlp, nlp.pack(guess), o);
}

TEST(NamedExperiments, ComposedNlpDerivativesMatchCentralDifferences) {
  const ocp::DerivativeCheckReport r = checkComposed("push-off", {1, 3, 4}, 2);
  EXPECT_TRUE(r.passed) << r.format();
}

}  // namespace
