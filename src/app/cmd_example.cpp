// `longjump example NAME [--intervals N] [--threads N] [--hessian H] [--json]`: solves one of
// the OCP engine's textbook problems and compares the optimum with the known one.
// `longjump example --list` names them.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "common/error.hpp"
#include "ocp/examples.hpp"
#include "ocp/solver.hpp"

namespace longjump::app {

namespace {

std::atomic<bool> gInterrupted{false};
extern "C" void onSigint(int) { gInterrupted = true; }

struct ExampleArgs {
  std::string name;
  bool list = false;
  int intervals = 0;
  int threads = 1;
  std::string hessian = "block-bfgs";
  std::string sensitivity = "staggered";
  int maxIterations = 500;
  double tolerance = 1e-8;
  bool json = false;
  bool quiet = false;
  bool checkDerivatives = false;
  std::string save;
  std::string warmStart;
  double rtol = 0;
  double maxStep = -1;
  int sensErrorTest = -1;
  double fdStep = 1e-5;
};

ocp::HessianApproximation parseHessian(const std::string& s) {
  if (s == "block-bfgs") return ocp::HessianApproximation::BlockBfgs;
  if (s == "limited-memory") return ocp::HessianApproximation::LimitedMemory;
  throw InputError("--hessian", "", "expected block-bfgs or limited-memory, got '" + s + "'");
}

ocp::SensitivityMethod parseSensitivity(const std::string& s) {
  if (s == "simultaneous") return ocp::SensitivityMethod::Simultaneous;
  if (s == "staggered") return ocp::SensitivityMethod::Staggered;
  throw InputError("--sensitivity", "", "expected simultaneous or staggered, got '" + s + "'");
}

void runList(const ExampleArgs& a) {
  nlohmann::json list = nlohmann::json::array();
  for (const std::string& n : ocp::exampleNames()) {
    ocp::Example ex = ocp::makeExample(n);
    list.push_back({{"name", n},
                    {"description", ex.description},
                    {"known_optimum", ex.knownOptimum},
                    {"optimum_source", ex.optimumSource}});
  }
  if (a.json) {
    std::cout << nlohmann::json{{"examples", list}}.dump(2) << "\n";
    return;
  }
  for (const auto& e : list)
    std::printf("%-22s %s\n%-22s known optimum %.10g (%s)\n", e["name"].get<std::string>().c_str(),
                e["description"].get<std::string>().c_str(), "", e["known_optimum"].get<double>(),
                e["optimum_source"].get<std::string>().c_str());
}

void runExample(const ExampleArgs& a) {
  if (a.list) return runList(a);
  if (a.name.empty()) throw InputError("example", "NAME", "give an example name or --list");
  if (a.threads < 1) throw InputError("--threads", "", "must be at least 1");
  ocp::Example ex = ocp::makeExample(a.name, a.intervals);
  if (a.rtol > 0) {
    ex.problem.integrator.relativeTolerance = a.rtol;
    ex.problem.integrator.absoluteTolerance = a.rtol;
  }
  if (a.maxStep >= 0) ex.problem.integrator.maxStepFraction = a.maxStep;
  if (a.sensErrorTest >= 0) ex.problem.integrator.sensitivitiesInErrorTest = a.sensErrorTest == 1;
  ocp::SolverOptions opt;
  opt.hessian = parseHessian(a.hessian);
  opt.evaluation.threads = a.threads;
  opt.evaluation.sensitivityMethod = parseSensitivity(a.sensitivity);
  opt.maxIterations = a.maxIterations;
  opt.tolerance = a.tolerance;
  opt.progress = a.quiet ? nullptr : &std::cerr;
  opt.interrupt = &gInterrupted;
  if (!a.save.empty()) opt.checkpointFile = a.save;
  ocp::Iterate guess = ex.guess;
  if (!a.warmStart.empty()) guess = ocp::loadIterate(a.warmStart, ex.problem);

  ocp::Solver solver(ex.problem, opt);
  nlohmann::json check;
  if (a.checkDerivatives) {
    ocp::MultipleShooting& nlp = solver.nlp();
    ocp::DerivativeCheckReport rep =
        ocp::checkDerivatives(nlp, nlp.pack(guess), {a.fdStep, 1e-6, 10});
    if (!a.json) std::cout << rep.format();
    check = {{"max_jacobian_error", rep.maxJacobianError},
             {"max_gradient_error", rep.maxGradientError},
             {"entries", rep.numChecked},
             {"passed", rep.passed}};
    for (const auto& e : rep.worst)
      check["worst"].push_back({{"row", e.rowName},
                                {"column", e.colName},
                                {"analytic", e.analytic},
                                {"finite_difference", e.finiteDifference},
                                {"error", e.error}});
  }
  gInterrupted = false;
  auto previous = std::signal(SIGINT, onSigint);
  ocp::SolveResult r = solver.solve(guess);
  std::signal(SIGINT, previous);

  const double absErr = std::abs(r.objective - ex.knownOptimum);
  nlohmann::json j = ocp::summaryJson(r);
  j["name"] = ex.name;
  j["description"] = ex.description;
  j["known_optimum"] = ex.knownOptimum;
  j["optimum_source"] = ex.optimumSource;
  j["discrete_optimum"] =
      std::isnan(ex.discreteOptimum) ? nlohmann::json(nullptr) : nlohmann::json(ex.discreteOptimum);
  j["abs_error"] = absErr;
  j["relative_error"] = absErr / std::max(1.0, std::abs(ex.knownOptimum));
  j["seconds"] = r.timing.total;
  j["intervals"] = ex.problem.phases[0].numIntervals;
  j["threads"] = a.threads;
  j["hessian"] = a.hessian;
  j["sensitivity_method"] = a.sensitivity;
  if (ex.error) j[ex.errorName] = ex.error(r.iterate);
  if (!check.is_null()) j["derivative_check"] = check;
  if (!a.save.empty()) j["saved_iterate"] = a.save;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: %s\n", ex.name.c_str(), ex.description.c_str());
    std::printf("  status        %s (%s)\n", ocp::toString(r.status), r.statusText.c_str());
    std::printf("  objective     %.12g\n", r.objective);
    std::printf("  known optimum %.12g (%s)\n", ex.knownOptimum, ex.optimumSource.c_str());
    std::printf("  error         %.3e (relative %.3e)\n", absErr,
                j["relative_error"].get<double>());
    if (ex.error) std::printf("  %-13s %.3e\n", ex.errorName.c_str(), ex.error(r.iterate));
    std::printf("  iterations    %d, %.3f s (%d thread(s), %s Hessian)\n", r.iterations,
                r.timing.total, a.threads, a.hessian.c_str());
    if (!a.save.empty()) std::printf("  last iterate  %s\n", a.save.c_str());
  }
  if (!r.success()) throw CLI::RuntimeError(1);
}

}  // namespace

void addExampleCommand(CLI::App& app, const GlobalOptions& /*global*/) {
  auto args = std::make_shared<ExampleArgs>();
  CLI::App* cmd = app.add_subcommand(
      "example", "solve a textbook optimal control problem with a known optimum (OCP engine)");
  cmd->add_option("name", args->name, "example name (see --list)");
  cmd->add_flag("--list", args->list, "list the examples");
  cmd->add_option("--intervals", args->intervals,
                  "shooting intervals per phase (default: the "
                  "example's own)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "threads for the shooting intervals")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--hessian", args->hessian, "block-bfgs (default) or limited-memory");
  cmd->add_option("--sensitivity", args->sensitivity,
                  "CVODES sensitivity method: staggered (default) or simultaneous");
  cmd->add_option("--max-iter", args->maxIterations, "Ipopt iteration limit");
  cmd->add_option("--tol", args->tolerance, "Ipopt tolerance (scaled NLP)");
  cmd->add_flag("--json", args->json, "print one JSON object on stdout");
  cmd->add_flag("--quiet", args->quiet, "no per-iteration progress on stderr");
  cmd->add_flag("--check-derivatives", args->checkDerivatives,
                "compare the NLP Jacobian and gradient at the initial guess with central "
                "finite differences first");
  cmd->add_option("--save", args->save,
                  "write the current iterate to this JSON file at every iteration and at the end");
  cmd->add_option("--warm-start", args->warmStart, "start from a saved iterate");
  cmd->add_option("--fd-step", args->fdStep,
                  "derivative check: central-difference step relative to the typical values");
  cmd->add_option("--rtol", args->rtol,
                  "CVODES relative (and, times the typical values, absolute) tolerance");
  cmd->add_option("--max-step", args->maxStep,
                  "CVODES maximum step as a fraction of a shooting interval (0: none)");
  cmd->add_option("--sensitivity-error-test", args->sensErrorTest,
                  "1: include the sensitivities in CVODES' error test, 0: leave them out");
  cmd->callback([args] { runExample(*args); });
}

}  // namespace longjump::app
