// `longjump simulate`: integrates a phase sequence (flight, touchdown impact maps,
// single-point contacts) with given torques and writes the trajectory as CSV: the tool to
// look at the dynamics by eye (scripts/plot_stick_figure.py draws it).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli_util.hpp"
#include "app/commands.hpp"
#include "common/error.hpp"
#include "common/paths.hpp"
#include "common/strings.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "dynamics/simulator.hpp"
#include "io/motion_columns_discovery.hpp"
#include "io/table.hpp"
#include "io/trajectory_table.hpp"
#include "model/workspace.hpp"

namespace longjump::app {

namespace {

struct Options {
  std::string subject;
  std::string variant = "2d+";
  std::string phases = "flight";
  std::string duration = "1.0";
  std::string torques = "zero";
  std::string initial;
  std::string output = "simulation.csv";
  double height_m = 0.05;
  double speed_m_s = 0.0;
  double outputInterval_s = 1e-3;
  std::shared_ptr<SolverCliOptions> solver;  // --rtol
  std::string method = "bdf";
  bool json = false;
};

/// A long jump lasts seconds: 100 s and 200000 kept samples (about 0.3 GB for the 3d model's
/// trajectory table) bound a simulation so that a typo cannot fill the memory.
constexpr double kMaxDuration_s = 100.0;
constexpr double kMaxSamples = 2e5;

/// The total of "T" or "T0,T1,...", checked: positive, at most kMaxDuration_s and at most
/// kMaxSamples samples at `outputInterval_s`.
void checkTotalDuration(double total_s, double outputInterval_s) {
  if (!(total_s > 0))
    throw InputError("", "--duration", "the simulation must last longer than 0 s");
  if (total_s > kMaxDuration_s)
    throw InputError("", "--duration",
                     "at most " + formatNumber(kMaxDuration_s) + " s in total, got " +
                         formatNumber(total_s) + " s");
  if (total_s / outputInterval_s > kMaxSamples)
    throw InputError("", "--duration",
                     formatNumber(total_s) + " s sampled every " + formatNumber(outputInterval_s) +
                         " s keeps more than " + formatNumber(kMaxSamples) +
                         " samples in memory: raise --output-interval or shorten the simulation");
}

/// Per-phase maximal durations from "T" (the whole simulation) or "T0,T1,..." (one per phase;
/// touchdown phases take 0).
void applyDurations(const std::string& text, std::vector<SimulationPhase>& phases,
                    SimulationOptions& opt) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    auto v = parseNumber(item);
    if (!v || !(*v >= 0) || !std::isfinite(*v))
      throw InputError("", "--duration", "expected non-negative seconds, got \"" + item + "\"");
    values.push_back(*v);
  }
  if (values.size() == 1) {
    opt.totalDuration_s = values[0];
    checkTotalDuration(opt.totalDuration_s, opt.outputInterval_s);
    return;
  }
  if (values.size() != phases.size())
    throw InputError("", "--duration",
                     "expected one total duration or one per phase (" +
                         std::to_string(phases.size()) + "), got " + std::to_string(values.size()));
  double total = 0;
  for (size_t i = 0; i < phases.size(); ++i) {
    phases[i].maxDuration = values[i];
    total += values[i];
  }
  opt.totalDuration_s = total;
  checkTotalDuration(opt.totalDuration_s, opt.outputInterval_s);
}

/// Torques from a CSV with a time column ("t" or "time") and one "<actuator>_tau" column
/// per actuator (missing actuators are zero), linearly interpolated, held outside the range.
TorqueFunction torquesFrom(const std::string& spec, const Model& model) {
  const int nact = model.numActuated();
  if (spec == "zero") return [](double, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); };
  Table table = Table::readCsv(spec);
  table.checkFinite();
  if (table.rows() == 0)
    throw InputError(spec, "", "no data rows: the file has a header line only");
  const auto timeName = motion_columns::findTime(table);
  if (!timeName)
    throw InputError(spec, motion_columns::kTime,
                     "no time column: expected \"time\" (or \"t\") in seconds");
  table.checkIncreasing(*timeName);
  Eigen::VectorXd time = table.column(*timeName);
  Eigen::MatrixXd values = Eigen::MatrixXd::Zero(table.rows(), nact);
  int found = 0;
  const auto names = model.actuatorNames();
  for (int k = 0; k < nact; ++k) {
    const std::string col = motion_columns::tau(names[k]);
    if (table.hasColumn(col)) {
      values.col(k) = table.column(col);
      ++found;
    }
  }
  if (found == 0)
    throw InputError(spec, "",
                     "no torque column found: expected columns named <actuator>_tau, "
                     "e.g. " +
                         motion_columns::tau(names[0]));
  return [time, values](double t, Eigen::Ref<Eigen::VectorXd> tau) {
    const long n = time.size();
    if (t <= time[0]) {
      tau = values.row(0).transpose();
      return;
    }
    if (t >= time[n - 1]) {
      tau = values.row(n - 1).transpose();
      return;
    }
    long i = std::upper_bound(time.data(), time.data() + n, t) - time.data() - 1;
    double w = (t - time[i]) / (time[i + 1] - time[i]);
    tau = ((1 - w) * values.row(i) + w * values.row(i + 1)).transpose();
  };
}

/// Initial state: the last row of a CSV with q by DOF name and optional <dof>_qdot columns
/// (for instance an earlier simulation's output), or the reference posture lifted so that the
/// lowest point is `height_m` above the ground, moving forward at `speed_m_s`.
void initialState(const Options& o, const Model& model, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  q = model.referenceQ();
  qd = Eigen::VectorXd::Zero(model.nq());
  if (!o.initial.empty()) {
    Table t = Table::readCsv(o.initial);
    t.checkFinite();
    if (t.rows() == 0) throw InputError(o.initial, "", "no rows");
    std::vector<std::string> missing;
    for (int i = 0; i < model.nq(); ++i) {
      const std::string& name = model.dofs()[i].name;
      if (!t.hasColumn(name)) {
        missing.push_back(name);
        continue;
      }
      q[i] = t(t.rows() - 1, t.columnIndex(name));
      if (t.hasColumn(motion_columns::qdot(name)))
        qd[i] = t(t.rows() - 1, t.columnIndex(motion_columns::qdot(name)));
    }
    if (!missing.empty())
      throw InputError(o.initial, "",
                       "missing coordinate columns for " + model.name() + ": " + join(missing));
    return;
  }
  ModelWorkspace ws(model);
  ws.setQ(q);
  double lowest = 1e9;
  for (size_t p = 0; p < model.points().size(); ++p)
    lowest = std::min(lowest, ws.pointPosition(static_cast<int>(p)).z());
  q[model.dofIndex("pelvis_tz")] += o.height_m - lowest;
  qd[model.dofIndex("pelvis_tx")] = o.speed_m_s;
}

/// The trajectory, plus world positions of every segment origin (joint centre) and named
/// point so that plots need no kinematics of their own (io/trajectory_table.hpp).
Table trajectoryTable(const Model& model, const SimulationResult& r) {
  std::vector<TrajectoryRow> rows;
  rows.reserve(r.samples.size());
  for (const auto& s : r.samples)
    rows.push_back({s.t, s.phase, s.q, s.qdot, s.tau, s.com, s.com_velocity, s.grf});
  std::vector<std::string> labels;
  for (const auto& p : r.phases) labels.push_back(p.phase.label());
  return makeTrajectoryTable(model, rows, labels, "longjump simulate: " + model.name());
}

void printSimulation(const Model& model, const Options& o, const SimulationResult& r) {
  const auto& last = r.samples.back();
  std::printf("simulated %s: %zu samples -> %s\n", model.name().c_str(), r.samples.size(),
              o.output.c_str());
  for (const auto& p : r.phases) {
    std::printf("  %-20s %8.4f s .. %8.4f s  (%s)", p.phase.label().c_str(), p.tStart, p.tEnd,
                p.endReason.c_str());
    if (p.impulse.size() > 0) {
      std::printf("  impulse");
      for (int i = 0; i < p.impulse.size(); ++i) std::printf(" %.3f", p.impulse[i]);
      std::printf(" N s");
    }
    std::printf("\n");
  }
  std::printf("  final CoM (%.4f, %.4f, %.4f) m, velocity (%.4f, %.4f, %.4f) m/s\n", last.com.x(),
              last.com.y(), last.com.z(), last.com_velocity.x(), last.com_velocity.y(),
              last.com_velocity.z());
}

nlohmann::json summaryJson(const Model& model, const Options& o, const SimulationResult& r) {
  nlohmann::json j;
  j["model"] = model.name();
  j["output"] = o.output;
  j["samples"] = r.samples.size();
  for (const auto& p : r.phases) {
    nlohmann::json ph = {{"phase", p.phase.label()},
                         {"t_start_s", p.tStart},
                         {"t_end_s", p.tEnd},
                         {"end", p.endReason}};
    if (p.impulse.size() > 0) {
      std::vector<double> imp(p.impulse.data(), p.impulse.data() + p.impulse.size());
      ph["impulse_Ns"] = imp;
    }
    j["phases"].push_back(ph);
  }
  const auto& last = r.samples.back();
  j["final_com_m"] = {last.com.x(), last.com.y(), last.com.z()};
  j["final_com_velocity_m_s"] = {last.com_velocity.x(), last.com_velocity.y(),
                                 last.com_velocity.z()};
  return j;
}

void runSimulate(const Options& o, const GlobalOptions& global) {
  checkOutputFile(o.output, "--output");
  Subject subject = loadSubject(resolveSubjectFile(o.subject, global.root));
  Model model = Model::build(subject, parseVariant(o.variant));
  std::vector<SimulationPhase> phases = simulationPhases(parsePhaseSequence(o.phases, model));
  SimulationOptions opt;
  opt.outputInterval_s = o.outputInterval_s;
  applyDurations(o.duration, phases, opt);
  opt.relativeTolerance = opt.absoluteTolerance = o.solver->rtol.value();
  opt.method = o.method == "adams" ? IntegratorMethod::Adams : IntegratorMethod::Bdf;
  Eigen::VectorXd q0, qd0;
  initialState(o, model, q0, qd0);
  const TorqueFunction torques = torquesFrom(o.torques, model);
  MultibodyDynamics dyn(model);
  SimulationResult r = simulatePhases(dyn, phases, q0, qd0, torques, opt);
  if (r.samples.empty()) throw NumericalError("simulate: the integration kept no sample");
  trajectoryTable(model, r).writeCsv(o.output);
  if (o.json) {
    std::cout << summaryJson(model, o, r).dump(2) << "\n";
    return;
  }
  printSimulation(model, o, r);
}

}  // namespace

void addSimulateCommand(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "integrate a phase sequence with given torques and write the trajectory (CSV)");
  cmd->add_option("--subject", o->subject, "subject name or file")->required();
  cmd->add_option("--variant", o->variant, "3d or 2d+")
      ->check(CLI::IsMember({"3d", "2d+"}))
      ->capture_default_str();
  cmd->add_option("--phases", o->phases,
                  "comma-separated phases: flight, touchdown:POINT, contact:POINT; a flight "
                  "followed by a touchdown ends when the point reaches the ground, a contact when "
                  "the vertical force vanishes")
      ->capture_default_str();
  cmd->add_option("--duration", o->duration,
                  "seconds: one total, or one maximum per phase (T0,T1,...); in total more than 0 "
                  "and at most 100 s and 200000 samples of --output-interval")
      ->capture_default_str();
  cmd->add_option(
         "--torques", o->torques,
         "zero, or a CSV with t (or time) and <actuator>_tau columns (linear interpolation)")
      ->capture_default_str();
  cmd->add_option("--initial", o->initial,
                  "CSV whose last row gives q (by DOF name) and <dof>_qdot; default: the reference "
                  "posture --height above the ground moving at --speed");
  cmd->add_option("--height", o->height_m, "default initial state: lowest point above ground (m)")
      ->check(realRange(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--speed", o->speed_m_s, "default initial state: forward speed (m/s)")
      ->check(realRange(-20.0, 20.0))
      ->capture_default_str();
  cmd->add_option("--output-interval", o->outputInterval_s, "sampling of the CSV (s)")
      ->check(realRange(1e-6, 1.0))
      ->capture_default_str();
  SolverCliOptions defaults;
  defaults.rtol = 1e-8;
  o->solver = addSolverOptions(*cmd, kRtol, defaults);
  cmd->add_option("--method", o->method, "bdf (robust) or adams (cheaper in smooth flight)")
      ->check(CLI::IsMember({"bdf", "adams"}))
      ->capture_default_str();
  cmd->add_option("-o,--output", o->output, "output CSV")->capture_default_str();
  cmd->add_flag("--json", o->json, "print the summary as one JSON object");
  cmd->callback([o, &global]() { runSimulate(*o, global); });
}

}  // namespace longjump::app
