// `longjump run NAME [--threads N] [--set key=value ...] [--resume] [-o DIR]`: a named
// experiment end to end (experiments/runner.hpp); `longjump list`: the experiments there are.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "app/cli_util.hpp"
#include "app/commands.hpp"
#include "common/error.hpp"
#include "experiments/experiment.hpp"
#include "experiments/runner.hpp"

namespace longjump::app {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> gInterrupted{false};
extern "C" void onRunSigint(int) { gInterrupted = true; }

struct RunArgs {
  std::string name;
  std::optional<int> threads;
  std::vector<std::string> sets;
  bool resume = false;
  std::string output;
  bool quiet = false;
  bool noFigures = false;
};

double num(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

void printSummary(const experiments::RunResult& r) {
  const nlohmann::json& s = r.summary;
  std::printf("%s: %s\n", s["experiment_name"].get<std::string>().c_str(),
              s["description"].get<std::string>().c_str());
  std::printf("  status        %s, %d iterations, %.1f s\n", s["status"].get<std::string>().c_str(),
              s["iterations"].get<int>(), num(s, "seconds"));
  std::printf("  objective     %.6g\n", num(s, "objective"));
  if (s.contains("timing")) {
    const auto& t = s["timing"];
    std::printf(
        "  time split    %.2f s/iteration: sensitivities %.0f %%, integration %.0f %%, "
        "Ipopt %.0f %%; constraint and objective functions %.1f %%\n",
        num(t, "seconds_per_iteration"), 100 * num(t, "sensitivities_s") / num(t, "total_s"),
        100 * num(t, "integration_s") / num(t, "total_s"),
        100 * num(t, "ipopt_s") / num(t, "total_s"), 100 * num(t, "functions_share"));
  }
  if (s["stand_in"].is_string())
    std::printf("  reference     %s\n", s["stand_in"].get<std::string>().c_str());
  const bool synthesis = s.contains("synthesis") && s["synthesis"].is_object();
  if (synthesis) {
    // A synthesis tracks nothing: its distance and the muscles' limits instead of an RMSE.
    const auto& y = s["synthesis"];
    std::printf("  jump distance %.3f m (p_d, behind %s; parabolic %.3f m); reconstructed %.3f m\n",
                num(y, "jump_distance_pd_m"), y.value("landing_mark_point", "?").c_str(),
                num(s, "jump_distance_parabolic_m"),
                y.contains("reconstruction") ? num(y["reconstruction"], "jump_distance_m") : NAN);
    if (y["max_muscle_limit_violation_Nm"].is_number())
      std::printf(
          "  muscle limits exceeded by at most %.2g N m at the nodes, %.3g N m between them (%s)\n",
          num(y, "max_muscle_limit_violation_Nm"),
          num(y, "max_muscle_limit_violation_between_nodes_Nm"), y.value("muscles", "?").c_str());
  } else {
    std::printf("  RMSE          %.2f cm, %.4f rad (%.2f deg) against the reference\n",
                100 * num(s, "rmse_translation_m"), num(s, "rmse_rotation_rad"),
                num(s, "rmse_rotation_rad") * 180 / M_PI);
    if (s["jump_distance_m"].is_number())
      std::printf("  jump distance %.3f m (heel at the landing; parabolic %.3f m)\n",
                  num(s, "jump_distance_m"), num(s, "jump_distance_parabolic_m"));
  }
  for (const auto& c : s["contacts"]) {
    std::printf("  contact %-8s %-8s %5.1f ms, peak %6.0f N, vertical impulse %6.1f N s",
                c["phase"].get<std::string>().c_str(), c["point"].get<std::string>().c_str(),
                1000 * num(c, "contact_time_s"), num(c, "peak_grf_N"),
                num(c, "vertical_impulse_Ns"));
    if (c["measured"].is_object()) {
      const auto& m = c["measured"];
      std::printf(
          "\n     plates           %5.1f ms, peak %6.0f N, vertical impulse %6.1f N s; "
          "r_z %.2f, r_x %.2f, RMSE_z %.1f %%BW",
          1000 * num(m, "contact_time_s"), num(m, "peak_grf_N"), num(m, "vertical_impulse_Ns"),
          num(m, "r_vertical"), num(m, "r_horizontal"), num(m, "rmse_vertical_pct_bw"));
    }
    if (c.contains("roll_radius_m")) {
      std::printf("\n     rolling forefoot R = %.3f m: the contact travelled %.1f cm",
                  num(c, "roll_radius_m"), 100 * num(c, "contact_travel_m"));
      if (c["measured"].is_object() && c["measured"].contains("cop_travel_m"))
        std::printf(" (the plate's centre of pressure %.1f cm)",
                    100 * num(c["measured"], "cop_travel_m"));
    }
    std::printf("\n");
  }
  if (s["takeoff_angle_deg"].is_number())
    std::printf("  last lift-off CoM velocity (%.2f, %.2f) m/s, angle %.1f deg\n",
                s["takeoff_com_velocity_mps"][0].get<double>(),
                s["takeoff_com_velocity_mps"][1].get<double>(), num(s, "takeoff_angle_deg"));
  if (synthesis && s["synthesis"].contains("reconstruction")) {
    const auto& rec = s["synthesis"]["reconstruction"];
    if (rec["takeoff_angle_deg"].is_number() && rec["takeoff_com_velocity_mps"].is_array())
      std::printf("  reconstructed (%.2f, %.2f) m/s, angle %.1f deg, %.3f m (%s)\n",
                  rec["takeoff_com_velocity_mps"][0].get<double>(),
                  rec["takeoff_com_velocity_mps"][1].get<double>(), num(rec, "takeoff_angle_deg"),
                  num(rec, "jump_distance_m"), s["synthesis"].value("from", "?").c_str());
  }
  if (s["rsp_k_Nm_per_rad"].is_number())
    std::printf("  RSP stiffness %.0f N m/rad (%s)\n", num(s, "rsp_k_Nm_per_rad"),
                s.value("rsp_k_estimated", false) ? "estimated" : "fixed");
  std::printf("  results       %s%s\n", r.resultsDir.string().c_str(),
              r.published ? "" : " (not published: the solve did not converge)");
  std::string figures;
  for (const char* f :
       {"stick.png", "com.png", "grf.png", "stance_joints.png", "reconstruction.png"})
    if (fs::exists(r.resultsDir / f)) figures += std::string(figures.empty() ? "" : ", ") + f;
  if (!figures.empty())
    std::printf("  figures       %s (in the results folder)\n", figures.c_str());
}

void runRun(const RunArgs& a, const GlobalOptions& g) {
  std::vector<experiments::Override> overrides;
  for (const std::string& s : a.sets) overrides.push_back(experiments::parseOverride(s));
  const fs::path file = experiments::findExperiment(a.name, g.root);
  const experiments::ExperimentSpec spec = experiments::readExperiment(file, overrides);
  experiments::RunOptions o;
  o.projectRoot = g.root;
  if (!a.output.empty()) o.outputDir = fs::absolute(a.output);
  o.threads = a.threads;
  o.resume = a.resume;
  o.progress = a.quiet ? nullptr : &std::cerr;
  o.interrupt = &gInterrupted;
  o.figures = !a.noFigures;
  gInterrupted = false;
  auto previous = std::signal(SIGINT, onRunSigint);
  experiments::RunResult r;
  try {
    r = experiments::runExperiment(spec, o);
  } catch (...) {
    std::signal(SIGINT, previous);
    throw;
  }
  std::signal(SIGINT, previous);
  printSummary(r);
  if (!r.published)
    throw NumericalError(spec.name + ": the solver ended with " + r.solve.statusText +
                         "; the last iterate and its results are in " + r.resultsDir.string() +
                         " (continue with --resume); earlier results were left as they were");
}

void runList(const GlobalOptions& g) {
  const auto list = experiments::listExperiments(g.root / "experiments");
  if (list.empty()) std::printf("no experiments in %s\n", (g.root / "experiments").c_str());
  for (const auto& e : list)
    std::printf("%-28s %s%s\n", e.name.c_str(), e.valid ? "" : "(does not read) ",
                e.description.c_str());
}

}  // namespace

void addRunCommands(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "run a named experiment (experiments/NAME.toml): compose the OCP, solve, write "
      "results/NAME/");
  cmd->add_option("name", args->name, "experiment name (see `longjump list`) or file")->required();
  cmd->add_option("--threads", args->threads,
                  "threads for the NLP evaluations (overrides the "
                  "file's solver.threads)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--set", args->sets,
                  "override a key of the file, e.g. --set solver.max_iterations=300 "
                  "--set phases.3.intervals=8 (repeatable)");
  cmd->add_flag("--resume", args->resume,
                "continue from the last saved iterate of an interrupted or unconverged run");
  cmd->add_option("-o,--output", args->output, "results folder (default results/NAME)");
  cmd->add_flag("--quiet", args->quiet, "no per-iteration progress on stderr");
  cmd->add_flag("--no-figures", args->noFigures, "do not run scripts/plot_experiment.py");
  cmd->callback([args, &global] { runRun(*args, global); });

  CLI::App* list = app.add_subcommand("list", "list the named experiments with a line each");
  list->callback([&global] { runList(global); });
}

}  // namespace longjump::app
