// The runner end to end on a motion whose answer is known: `simulate`'s dynamics (flight,
// touchdown of the right forefoot, contact until lift-off, flight, with constant right knee
// and ankle torques that push off: a 1 kN peak in 30 ms) gives a
// dynamically consistent reference with known torques and ground reaction force. The
// reconstruction sees only its coordinates (and its contact times, as plates would give
// them) and must recover torques and GRF; the simulated GRF plays the force plate.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/paths.hpp"
#include "dynamics/simulator.hpp"
#include "experiments/experiment.hpp"
#include "experiments/runner.hpp"
#include "io/table.hpp"
#include "model/workspace.hpp"
#include "support/models.hpp"

using namespace longjump;
namespace fs = std::filesystem;

namespace {

struct SimulatedReference {
  fs::path dir;
  SimulationResult sim;
  Eigen::VectorXd torques;  ///< the constant actuator torques of the simulation
};

/// Writes sim.csv (time + coordinates), sim.json (the contact, as ik's summary lists plates)
/// and contact1_grf.csv (the simulated GRF) into a fresh folder.
SimulatedReference writeSimulatedReference(const Model& m, const std::string& name) {
  SimulatedReference out;
  out.dir = fs::temp_directory_path() / ("longjump_reconstruction_" + name);
  fs::remove_all(out.dir);
  fs::create_directories(out.dir);
  MultibodyDynamics dyn(m);
  auto phases =
      simulationPhases(parsePhaseSequence("flight,touchdown:toe_r,contact:toe_r,flight", m));
  phases[0].maxDuration = 0.2;  // ends at the touchdown
  phases[2].maxDuration = 0.06;
  phases[3].maxDuration = 0.05;
  Eigen::VectorXd q0 = m.referenceQ(), qd0 = Eigen::VectorXd::Zero(m.nq());
  {
    ModelWorkspace ws(m);
    ws.setQ(q0);
    double lowest = 1e9;
    for (size_t p = 0; p < m.points().size(); ++p)
      lowest = std::min(lowest, ws.pointPosition(static_cast<int>(p)).z());
    q0[m.dofIndex("pelvis_tz")] += 0.03 - lowest;
    // A forward lean puts the forefoot first on the ground.
    q0[m.dofIndex("pelvis_pitch")] = -0.1;
  }
  qd0[m.dofIndex("pelvis_tx")] = 3.0;
  SimulationOptions o;
  o.totalDuration_s = 1.0;
  out.torques = Eigen::VectorXd::Zero(m.numActuated());
  const auto act = m.actuatorNames();
  for (int k = 0; k < m.numActuated(); ++k) {
    if (act[k] == "knee_r") out.torques[k] = -100;          // extension
    if (act[k] == "ankle_r_flexion") out.torques[k] = -60;  // plantar flexion
  }
  const Eigen::VectorXd tau0 = out.torques;
  out.sim = simulatePhases(
      dyn, phases, q0, qd0, [tau0](double, Eigen::Ref<Eigen::VectorXd> tau) { tau = tau0; }, o);
  std::vector<std::string> names = {"time"};
  for (const DofInfo& d : m.dofs()) names.push_back(d.name);
  Table motion(names);
  Table grf({"time", "force_x", "force_y", "force_z"});
  double last = -1;
  for (const SimulationSample& s : out.sim.samples) {
    if (s.t <= last) continue;  // the touchdown's instant is sampled before and after it
    last = s.t;
    Eigen::RowVectorXd row(names.size());
    row << s.t, s.q.transpose();
    motion.appendRow(row);
    if (s.phase == 2) grf.appendRow(Eigen::RowVector4d(s.t, s.grf.x(), s.grf.y(), s.grf.z()));
  }
  motion.writeCsv(out.dir / "sim.csv");
  grf.writeCsv(out.dir / "contact1_grf.csv");
  const PhaseRecord& contact = out.sim.phases[2];
  nlohmann::json summary = {
      {"contacts",
       {{{"start_s", contact.tStart}, {"end_s", contact.tEnd}, {"foot", "right"}, {"plate", 1}}}}};
  std::ofstream(out.dir / "sim.json") << summary.dump(2);
  return out;
}

TEST(Reconstruction, RecoversTheTorquesAndGroundReactionOfASimulatedMotion) {
  const Model& m = test::model("nonamputee", Variant::TwoDPlus);
  const SimulatedReference ref = writeSimulatedReference(m, "contact");
  const double tEnd = ref.sim.samples.back().t;
  const std::string toml = R"(
description = "reconstruction of a simulated forefoot contact"
subject = "nonamputee"
variant = "2d+"
[reference]
motion = ")" + (ref.dir / "sim.csv").string() +
                           R"("
start_s = 0.0
end_s = )" + std::to_string(tEnd) +
                           R"(
measured_grf = [")" + (ref.dir / "contact1_grf.csv").string() +
                           R"("]
events = "plates"
[phase_defaults]
intervals = 4
duration_factor = [0.8, 1.2]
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
above_ground = ["hand_r", "hand_l"]   # both soles start level: only the hands are checked
[solver]
max_iterations = 300
threads = 1
)";
  experiments::ExperimentSpec spec =
      experiments::parseExperiment(toml, "simulated.toml", "simulated-contact");
  experiments::RunOptions o;
  o.projectRoot = defaultProjectRoot();
  o.outputDir = ref.dir / "results";
  o.figures = false;
  const experiments::RunResult r = experiments::runExperiment(spec, o);
  ASSERT_TRUE(r.solve.success()) << r.solve.statusText;
  ASSERT_TRUE(r.published);
  const nlohmann::json& s = r.summary;
  // The coordinates are the simulation's: the reconstruction follows them to the
  // integrator's accuracy, not the paper's centimetre.
  EXPECT_LT(s["rmse_translation_m"].get<double>(), 2e-3);
  EXPECT_LT(s["rmse_rotation_rad"].get<double>(), 5e-3);
  const auto& c = s["contacts"][0];
  const auto& meas = c["measured"];
  EXPECT_GT(meas["r_vertical"].get<double>(), 0.95) << c.dump(2);
  EXPECT_LT(meas["rmse_vertical_pct_bw"].get<double>(), 10.0) << c.dump(2);
  EXPECT_NEAR(c["peak_grf_N"].get<double>(), meas["peak_grf_N"].get<double>(),
              0.1 * meas["peak_grf_N"].get<double>());
  // The torques: the simulation's constants, recovered from the coordinates alone.
  const Table traj = Table::readCsv(r.resultsDir / "trajectory.csv");
  const auto act = m.actuatorNames();
  for (int k = 0; k < m.numActuated(); ++k) {
    const Eigen::VectorXd tau = traj.column(act[k] + "_tau");
    const double rms = std::sqrt((tau.array() - ref.torques[k]).square().mean());
    EXPECT_LT(rms, 15.0) << act[k] << ": RMS error of the recovered torque (N m), true "
                         << ref.torques[k];
  }
}

}  // namespace
