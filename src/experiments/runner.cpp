#include "experiments/runner.hpp"

#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>
#include <streambuf>
#include <system_error>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/paths.hpp"
#include "common/read_file.hpp"
#include "common/shell.hpp"
#include "common/strings.hpp"
#include "experiments/long_jump_ocp.hpp"
#include "experiments/reference_motion.hpp"
#include "experiments/solution.hpp"
#include "experiments/synthesis.hpp"
#include "model/model.hpp"
#include "model/subject.hpp"
#include "ocp/iterate.hpp"

#ifndef LONGJUMP_VERSION
#define LONGJUMP_VERSION "unknown"
#endif

namespace longjump::experiments {

namespace fs = std::filesystem;

namespace {

/// Writes to two stream buffers: the user's progress stream and the solver log.
class TeeBuf final : public std::streambuf {
 public:
  TeeBuf(std::streambuf* a, std::streambuf* b) : a_(a), b_(b) {}

 protected:
  int overflow(int c) override {
    if (c == EOF) return !EOF;
    if (a_) a_->sputc(static_cast<char>(c));
    if (b_) b_->sputc(static_cast<char>(c));
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (a_) a_->sputn(s, n);
    if (b_) b_->sputn(s, n);
    return n;
  }
  int sync() override {
    if (a_) a_->pubsync();
    if (b_) b_->pubsync();
    return 0;
  }

 private:
  std::streambuf *a_, *b_;
};

ocp::SolverOptions solverOptions(const ExperimentSpec& spec, const RunOptions& o,
                                 std::ostream* progress) {
  ocp::SolverOptions s;
  const std::string& h = spec.solver.hessian;
  s.hessian = h == "limited-memory" ? ocp::HessianApproximation::LimitedMemory
                                    : ocp::HessianApproximation::BlockBfgs;
  s.blockUpdate = h == "gauss-newton"        ? ocp::BlockUpdate::None
                  : h == "gauss-newton-bfgs" ? ocp::BlockUpdate::GaussNewtonBfgs
                                             : ocp::BlockUpdate::Bfgs;
  s.maxIterations = spec.solver.maxIterations;
  s.tolerance = spec.solver.tolerance;
  s.acceptableTolerance = spec.solver.acceptableTolerance;
  // 0 in the file: not asked (Ipopt's default, 1e20).
  s.acceptableObjectiveChange =
      spec.solver.acceptableObjectiveChange > 0 ? spec.solver.acceptableObjectiveChange : 1e20;
  s.ipoptStringOptions["mu_strategy"] = spec.solver.barrier;
  s.ipoptOptionOrigins["mu_strategy"] = {sourceOf(spec, "solver.barrier"), "solver.barrier"};
  s.maxStallRestarts = spec.solver.stallRestarts;
  s.stopAtStall = spec.solver.stopAtStall;
  for (const auto& [k, v] : spec.solver.ipoptStrings) s.ipoptStringOptions[k] = v;
  s.ipoptNumericOptions = spec.solver.ipoptNumbers;
  s.ipoptIntegerOptions = spec.solver.ipoptIntegers;
  // Ipopt's rejection of a pass-through option names the file or --set and the key as written.
  auto origin = [&](const std::string& k) {
    const std::string key = "solver.ipopt." + k;
    s.ipoptOptionOrigins[k] = {sourceOf(spec, key), key};
  };
  for (const auto& kv : spec.solver.ipoptStrings) origin(kv.first);
  for (const auto& kv : spec.solver.ipoptNumbers) origin(kv.first);
  for (const auto& kv : spec.solver.ipoptIntegers) origin(kv.first);
  s.evaluation.threads = o.threads.value_or(spec.solver.threads);
  s.progress = progress;
  s.interrupt = o.interrupt;
  s.checkpointEvery = spec.solver.checkpointEvery;
  s.checkpointFailureStops = true;
  return s;
}

/// Replaces `target` by `staging` (rename the old one aside first, then remove it).
void publish(const fs::path& staging, const fs::path& target) {
  std::error_code ec;
  const fs::path old = target.parent_path() / ("." + target.filename().string() + ".old");
  fs::remove_all(old, ec);
  const bool earlier = fs::exists(target);
  if (earlier) {
    fs::rename(target, old, ec);
    if (ec)
      throw InputError(target.string(), "",
                       "cannot move the earlier results aside: " + ec.message());
  }
  fs::rename(staging, target, ec);
  if (ec) {
    std::error_code ignored;
    if (earlier) fs::rename(old, target, ignored);  // put the earlier results back
    throw InputError(target.string(), "", "cannot publish the results: " + ec.message());
  }
  fs::remove_all(old, ec);
}

void runFigures(const fs::path& root, const fs::path& dir, std::ostream* log) {
  const fs::path script = root / "scripts" / "plot_experiment.py";
  if (!fs::exists(script) || !fs::exists("/usr/bin/python3")) {
    if (log) *log << "figures: skipped (" << script.string() << " or /usr/bin/python3 missing)\n";
    return;
  }
  int status = -1;
  const std::string output = commandOutput(
      "/usr/bin/python3 " + shellQuote(script.string()) + " " + shellQuote(dir.string()) + " 2>&1",
      &status);
  if (log) {
    if (status != 0) *log << "warning: the figures were not made (" << script.string() << "):\n";
    *log << output << "\n";
  }
}

}  // namespace

std::string codeVersion(const fs::path& root) {
  // A script that writes several generated inputs in a row names the version it checked clean
  // at its start (scripts/make_stand_ins.sh): its own earlier outputs would otherwise make every
  // later one "-dirty".
  if (const char* v = std::getenv("LONGJUMP_CODE_VERSION"); v != nullptr && *v != '\0') return v;
  const std::string git = "git -C " + shellQuote(root.string()) + " ";
  const std::string described = commandOutput(git + "describe --always --tags 2>/dev/null");
  if (described.empty()) return std::string("longjump ") + LONGJUMP_VERSION;
  // Dirty means changed code or inputs: results being rewritten (results/,
  // experiments/results/) do not count, or no committed result could name a clean version;
  // nor does prose (docs/, *.md), which cannot change a result.
  const std::string changed =
      commandOutput(git +
                    "status --porcelain --untracked-files=no -- . ':(exclude)experiments/results' "
                    "':(exclude)results' ':(exclude)docs' ':(exclude)*.md' 2>/dev/null");
  return changed.empty() ? described : described + "-dirty";
}

RunResult runExperiment(const ExperimentSpec& spec, const RunOptions& o) {
  const fs::path results =
      o.outputDir.empty() ? o.projectRoot / "results" / spec.name : o.outputDir;
  const fs::path staging = results.parent_path() / ("." + results.filename().string() + ".partial");
  std::error_code ec;
  fs::create_directories(results.parent_path(), ec);
  const fs::path checkpoint = staging / "checkpoint.json";
  std::optional<fs::path> resumeFrom;
  if (o.resume) {
    if (fs::exists(checkpoint))
      resumeFrom = checkpoint;
    else if (fs::exists(results / "iterate.json"))
      resumeFrom = results / "iterate.json";
    else
      throw InputError("--resume", spec.name,
                       "nothing to resume: neither " + checkpoint.string() + " nor " +
                           (results / "iterate.json").string() + " exists");
  } else {
    fs::remove_all(staging, ec);
  }
  fs::create_directories(staging, ec);
  if (ec) throw InputError(staging.string(), "", "cannot create the folder: " + ec.message());
  // Bad input found after this point (a missing reconstruction folder, an option Ipopt
  // rejects) stops the run before any iterate exists: the staging folder made for it goes
  // too. A resumed run's folder, and one that holds a checkpoint, stay.
  struct StagingGuard {
    const fs::path& dir;
    bool keep;
    ~StagingGuard() {
      std::error_code e;
      if (!keep && std::uncaught_exceptions() > 0 && !fs::exists(dir / "checkpoint.json", e))
        fs::remove_all(dir, e);
    }
  } stagingGuard{staging, o.resume};

  // The code that composes and solves: taken now, not after a solve of many minutes during
  // which the checkout may move on.
  const std::string version = codeVersion(o.projectRoot);
  std::ofstream logFile(staging / "solver.log", o.resume ? std::ios::app : std::ios::trunc);
  TeeBuf tee(o.progress ? o.progress->rdbuf() : nullptr, logFile.rdbuf());
  std::ostream out(&tee);

  // A synthesis starts from its reconstruction: the blade's spring as it estimated it.
  const bool synthesis = spec.kind == "synthesis";
  std::optional<ReconstructionStart> start;
  if (synthesis) start = loadReconstructionStart(spec, o.projectRoot);
  Subject subject = loadSubject(resolveSubjectFile(spec.subject, o.projectRoot));
  if (start) applyReconstructedSpring(*start, subject);
  const Model model = Model::build(subject, parseVariant(spec.variant));
  checkAgainstModel(spec, model);
  out << "experiment " << spec.name << ": " << spec.description << "\n  model " << model.name()
      << ", reference " << spec.reference.motion << " (" << formatNumber(spec.reference.start_s)
      << "-" << formatNumber(spec.reference.end_s) << " s)\n";
  auto reference = std::make_shared<const ReferenceMotion>(
      loadReferenceMotion(spec.reference, model, o.projectRoot, staging));
  for (const std::string& n : reference->notes) out << "  note: " << n << "\n";
  LongJumpOcp composed = composeLongJumpOcp(spec, model, reference);
  std::optional<ocp::Iterate> reconstruction;
  if (synthesis) {
    addSynthesisTerms(spec, model, o.projectRoot, composed);
    reconstruction = synthesisGuess(spec, model, composed, *start);
    // From the reconstruction, also when resuming: the same bounds as the first leg.
    applyReconstructionBounds(spec, model, *reconstruction, composed);
    out << "  synthesis from " << start->folder.string();
    if (model.passiveAnkle())
      out << " (RSP k = " << formatNumber(model.passiveAnkle()->stiffness_Nm_per_rad)
          << " N m/rad, as reconstructed)";
    out << "\n";
  }
  writeExperiment(staging / "experiment.toml", spec);

  ocp::Iterate guess;
  if (resumeFrom) {
    guess = ocp::loadIterate(*resumeFrom, composed.problem);
    out << "  resuming from " << resumeFrom->string() << "\n";
  } else if (reconstruction && spec.guess.from == "reference") {
    guess = *reconstruction;
    out << "  initial guess from the reconstruction's iterate\n";
  } else if (spec.guess.from != "reference") {
    fs::path dir = spec.guess.from;
    if (dir.is_relative()) dir = o.projectRoot / dir;
    guess = ocp::loadIterate(dir / "iterate.json", composed.problem);
    out << "  initial guess from " << (dir / "iterate.json").string() << "\n";
  } else {
    guess = guessFromReference(composed, *reference);
    out << "  initial guess from the reference"
        << (reference->torques.size() ? " and its inverse-dynamics torques" : "") << "\n";
  }
  for (size_t i = 0; i < composed.phases.size(); ++i) {
    const ComposedPhase& c = composed.phases[i];
    const ocp::Phase& ph = composed.problem.phases[i];
    out << "  phase " << i + 1 << " " << c.name << " (" << PhaseSpec{c.kind, c.point}.label()
        << (c.touchdownPoint.empty() ? "" : ", after a touchdown") << "): " << ph.numIntervals
        << " intervals, reference " << formatNumber(c.refStart_s) << "-" << formatNumber(c.refEnd_s)
        << " s, duration " << formatNumber(ph.duration.lower) << "-"
        << formatNumber(ph.duration.upper) << " s\n";
  }

  ocp::SolverOptions so = solverOptions(spec, o, &out);
  so.checkpointFile = checkpoint;
  ocp::Solver solver(composed.problem, so);
  RunResult r;
  r.solve = solver.solve(guess);

  // The results, from the last iterate (also when it did not converge: they show where it
  // stopped, in the staging folder).
  const ocp::Iterate& sol = r.solve.iterate;
  const auto samples = sampleSolution(composed, sol, 1e-3);
  nlohmann::json summary = summarizeSolution(composed, sol, samples, *reference, spec);
  summary["experiment_name"] = spec.name;
  summary["description"] = spec.description;
  summary["subject"] = spec.subject;
  summary["variant"] = spec.variant;
  summary["status"] = r.solve.statusText;
  summary["converged"] = r.solve.success();
  summary["iterations"] = r.solve.iterations;
  summary["seconds"] = r.solve.timing.total;
  summary["objective"] = r.solve.objective;
  summary["solver"] = ocp::summaryJson(r.solve);
  summary["objective_terms"] = summary["solver"]["objective_terms"];
  {
    // The split of an iteration: the constraint and objective functions' share is their
    // thread-seconds spread over the threads, against the whole solve's wall time.
    const ocp::TimingBreakdown& tb = r.solve.timing;
    const int threads = so.evaluation.threads;
    summary["timing"] = {
        {"total_s", tb.total},
        {"sensitivities_s", tb.sensitivities},
        {"integration_s", tb.integration},
        {"hessian_s", tb.hessian},
        {"ipopt_s", tb.ipopt},
        {"threads", threads},
        {"seconds_per_iteration", r.solve.iterations > 0 ? tb.total / r.solve.iterations : 0.0},
        {"functions_share",
         tb.total > 0 ? r.solve.evaluation.functionSeconds / threads / tb.total : 0.0}};
  }
  summary["code_version"] = version;
  // The command that made these results, with the overrides and folder it was given.
  std::string command = "longjump run " + spec.name;
  for (const Override& ov : spec.overrides) command += " --set " + ov.key + "=" + ov.value;
  if (!o.outputDir.empty()) {
    std::error_code relEc;
    const fs::path rel = fs::relative(o.outputDir, o.projectRoot, relEc);
    command += " -o " + (relEc || rel.empty() || *rel.begin() == ".." ? o.outputDir : rel).string();
  }
  // A resumed solve says so, and from which iterate: its iterations are only the last leg's.
  if (resumeFrom) command += " --resume";
  summary["command"] = command;
  summary["resumed_from"] = resumeFrom ? nlohmann::json(resumeFrom->string()) : nlohmann::json();
  summary["reference"] = {{"motion", spec.reference.motion},
                          {"start_s", spec.reference.start_s},
                          {"end_s", spec.reference.end_s}};
  // A stand-in says so (docs/stand_ins.md): the experiment's own note, else the prepared
  // motion's summary JSON (`longjump stand-in` writes it there).
  summary["stand_in"] = nullptr;
  if (!spec.reference.standIn.empty()) {
    summary["stand_in"] = spec.reference.standIn;
  } else if (reference->summary.is_object() && reference->summary.contains("stand_in") &&
             reference->summary["stand_in"].is_object()) {
    const nlohmann::json& si = reference->summary["stand_in"];
    summary["stand_in"] = "not a recording: " + si.value("description", std::string("a stand-in")) +
                          " (" + si.value("spec", std::string("")) + ", made by `" +
                          si.value("command", std::string("")) + "`)";
  }
  // A stand-in's own take-off angle and parabolic distance, and the paper's, beside the
  // reconstruction's (issue: "the summaries show both side by side with the paper's").
  {
    nlohmann::json si;
    if (!spec.reference.standInSummary.empty()) {
      const fs::path f = fs::path(spec.reference.standInSummary).is_absolute()
                             ? fs::path(spec.reference.standInSummary)
                             : o.projectRoot / spec.reference.standInSummary;
      si = nlohmann::json::parse(readFileText(f, "a stand-in summary JSON"), nullptr, false);
      if (si.is_discarded())
        throw InputError(f.string(), "reference.stand_in_summary", "expected a JSON file");
    } else if (reference->summary.is_object() && reference->summary.contains("characteristics")) {
      si = reference->summary;
    }
    if (si.is_object() && si.contains("characteristics")) {
      nlohmann::json cmp;
      for (const char* k : {"takeoff_angle_deg", "jump_distance_parabolic_m"}) {
        nlohmann::json row = {
            {"reconstruction", summary.value(k, nlohmann::json())},
            {"stand_in", si["characteristics"].value(k, nlohmann::json())},
            {"paper",
             si.contains("paper") ? si["paper"].value(k, nlohmann::json()) : nlohmann::json()}};
        if (row["reconstruction"].is_number() && row["stand_in"].is_number())
          row["difference"] = row["reconstruction"].get<double>() - row["stand_in"].get<double>();
        cmp[k] = row;
      }
      if (si.contains("paper")) cmp["paper_source"] = si["paper"].value("source", std::string());
      summary["stand_in_comparison"] = cmp;
    }
  }
  if (synthesis) {
    summary["synthesis"] =
        synthesisSummary(spec, model, composed, sol, samples, *start, o.projectRoot);
    // The jump is measured at the landing marks (paper: the rear heel), not at a touchdown.
    summary["jump_distance_m"] = summary["synthesis"]["landing_mark_m"];
    summary["stand_in_comparison"] = nullptr;
  }
  summary["notes"] = reference->notes;
  summary["experiment"] = formatExperiment(spec);
  r.summary = summary;

  trajectoryTable(composed, sol, samples, *reference).writeCsv(staging / "trajectory.csv");
  nodesTable(composed, sol, *reference).writeCsv(staging / "nodes.csv");
  if (!reference->measuredGrf.empty())
    measuredGrfTable(*reference).writeCsv(staging / "measured_grf.csv");
  ocp::saveIterate(staging / "iterate.json", composed.problem, sol, ocp::summaryJson(r.solve));
  writeFileAtomically(staging / "summary.json", summary.dump(2) + "\n");
  if (o.figures) runFigures(o.projectRoot, staging, &out);
  out.flush();
  logFile.close();

  if (!r.solve.success()) {
    r.resultsDir = staging;
    return r;
  }
  fs::remove(staging / "checkpoint.json", ec);
  publish(staging, results);
  r.resultsDir = results;
  r.published = true;
  return r;
}

}  // namespace longjump::experiments
