#include "ocp/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/error.hpp"
#include "ocp/detail/evaluator.hpp"
#include "ocp/detail/hessian.hpp"
#include "ocp/detail/layout.hpp"
#include "ocp/detail/stall_monitor.hpp"
#include "ocp/nlp.hpp"

namespace longjump::ocp {

SolverOptions SolverOptions::quiet() {
  SolverOptions o;
  o.progress = nullptr;
  return o;
}

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct Solver::Impl {
  Impl(Problem p, SolverOptions o) : options(std::move(o)), nlp(std::move(p), options.evaluation) {
    if (options.maxIterations < 0)
      throw InputError("solver options", "maxIterations", "must be >= 0");
    if (!(options.tolerance > 0)) throw InputError("solver options", "tolerance", "must be > 0");
    if (options.limitedMemoryHistory < 1)
      throw InputError("solver options", "limitedMemoryHistory", "must be >= 1");
  }
  SolverOptions options;
  MultipleShooting nlp;
};

namespace {

// The multiple-shooting NLP for the one Ipopt adapter (nlp.hpp): caches the last value and
// derivative evaluations (Ipopt asks for f, g, grad f and the Jacobian at the same point
// separately), assembles the block Hessian, prints progress and writes checkpoints.
class OcpNlp final : public Nlp {
 public:
  OcpNlp(const SolverOptions& options, MultipleShooting& nlp, const Eigen::VectorXd& z0,
         const Iterate& guess)
      : stall_(options.blockUpdate, options.tolerance, options.constraintTolerance,
               options.maxStallRestarts, options.stopAtStall),
        opt_(options),
        nlp_(nlp),
        L_(nlp.layout()),
        z0_(z0),
        guess_(guess) {
    if (opt_.hessian == HessianApproximation::BlockBfgs)
      hess_ = std::make_unique<detail::BlockHessian>(L_, opt_.gaussNewton, opt_.blockUpdate);
  }

  int numVariables() const override { return L_.n; }
  int numConstraints() const override { return L_.m; }
  int numJacobianNonZeros() const override { return L_.nnz; }
  int numHessianNonZeros() const override { return hess_ ? hess_->nnz() : 0; }

  void getBounds(double* xl, double* xu, double* gl, double* gu) const override {
    Eigen::Map<Eigen::VectorXd>(xl, L_.n) = L_.zl;
    Eigen::Map<Eigen::VectorXd>(xu, L_.n) = L_.zu;
    Eigen::Map<Eigen::VectorXd>(gl, L_.m) = L_.gl;
    Eigen::Map<Eigen::VectorXd>(gu, L_.m) = L_.gu;
  }

  bool getScaling(double& objective, double* x, double* g) const override {
    objective = 1.0 / L_.problem.objectiveScale;
    Eigen::Map<Eigen::VectorXd>(x, L_.n) = L_.zs.cwiseInverse();
    Eigen::Map<Eigen::VectorXd>(g, L_.m) = L_.gs.cwiseInverse();
    return true;
  }

  void getStart(double* x) const override { Eigen::Map<Eigen::VectorXd>(x, L_.n) = z0_; }

  bool getStartMultipliers(double* zL, double* zU, double* lambda) const override {
    if (guess_.lowerBoundMultipliers.size() != L_.n ||
        guess_.upperBoundMultipliers.size() != L_.n || guess_.constraintMultipliers.size() != L_.m)
      return false;
    Eigen::Map<Eigen::VectorXd>(zL, L_.n) = guess_.lowerBoundMultipliers;
    Eigen::Map<Eigen::VectorXd>(zU, L_.n) = guess_.upperBoundMultipliers;
    Eigen::Map<Eigen::VectorXd>(lambda, L_.m) = guess_.constraintMultipliers;
    return true;
  }

  bool calcObjective(const double* x, double& f) override {
    if (!values(x)) return false;
    f = f_;
    return true;
  }
  bool calcConstraints(const double* x, double* g) override {
    if (!values(x)) return false;
    Eigen::Map<Eigen::VectorXd>(g, L_.m) = g_;
    return true;
  }
  bool calcGradient(const double* x, double* gradient) override {
    if (!derivatives(x)) return false;
    Eigen::Map<Eigen::VectorXd>(gradient, L_.n) = grad_;
    return true;
  }
  void getJacobianStructure(int* rows, int* cols) const override {
    std::copy(L_.jacRows.begin(), L_.jacRows.end(), rows);
    std::copy(L_.jacCols.begin(), L_.jacCols.end(), cols);
  }
  bool calcJacobian(const double* x, double* values) override {
    if (!derivatives(x)) return false;
    Eigen::Map<Eigen::VectorXd>(values, L_.nnz) = jac_;
    return true;
  }
  void getHessianStructure(int* rows, int* cols) const override {
    std::copy(hess_->rows().begin(), hess_->rows().end(), rows);
    std::copy(hess_->cols().begin(), hess_->cols().end(), cols);
  }
  bool calcHessian(const double* x, double objFactor, const double* lambda,
                   double* values) override {
    if (!hess_ || !derivatives(x)) return false;
    const auto t0 = std::chrono::steady_clock::now();
    const detail::Evaluator& ev = nlp_.evaluator();
    hess_->update(derivZ_, objFactor, lambda, jac_, ev.gradParts, ev.lsqJac);
    hess_->values(objFactor, ev.lsqJac, values);
    hessianSeconds += since(t0);
    return true;
  }

  bool onIteration(const IterationInfo& info) override {
    iterations = info.iteration;
    last = info;
    if (opt_.progress) printProgress(*opt_.progress, info);
    if (actOnStall(info)) {
      stopReason = SolveStatus::SolvedAtStall;
      return false;
    }
    if (hess_ && opt_.blockUpdate == BlockUpdate::GaussNewtonBfgs && !hess_->learning() &&
        !info.restoration && info.primalInfeasibility < 100 * opt_.constraintTolerance) {
      hess_->setLearning(true);
      if (opt_.progress)
        *opt_.progress << "     structured BFGS of the constraint curvature from here (inf_pr "
                       << info.primalInfeasibility << ")\n";
    }
    if (!opt_.checkpointFile.empty() && haveDerivs_ &&
        info.iteration % std::max(1, opt_.checkpointEvery) == 0 && !writeCheckpoint(info) &&
        opt_.checkpointFailureStops) {
      stopReason = SolveStatus::Failed;
      return false;
    }
    if (opt_.onIteration && !opt_.onIteration(info)) {
      stopReason = SolveStatus::Interrupted;
      return false;
    }
    if (opt_.interrupt && opt_.interrupt->load()) {
      stopReason = SolveStatus::Interrupted;
      return false;
    }
    if (opt_.maxSeconds > 0 && info.seconds > opt_.maxSeconds) {
      stopReason = SolveStatus::MaxTime;
      return false;
    }
    return true;
  }

  // Results.
  int iterations = 0;
  IterationInfo last;
  SolveStatus stopReason = SolveStatus::Failed;
  double hessianSeconds = 0;
  std::string lastEvaluationError;
  std::string checkpointError;
  bool haveDerivs_ = false;
  Eigen::VectorXd derivZ_;

 private:
  void printProgress(std::ostream& os, const IterationInfo& info) {
    char buf[200];
    if (info.iteration == 0 || linesPrinted_ % 25 == 0) {
      os << " iter   objective      inf_pr   inf_du  lg(mu)  ||d||    alpha_du alpha_pr ls"
            "   time[s]  s/iter  lg(rg)\n";
    }
    std::snprintf(buf, sizeof buf,
                  "%4d%s %14.7e  %7.1e  %7.1e  %5.1f  %7.1e  %7.1e  %7.1e %2d %9.2f %7.3f %5.1f\n",
                  info.iteration, info.restoration ? "r" : " ", info.objective,
                  info.primalInfeasibility, info.dualInfeasibility,
                  info.mu > 0 ? std::log10(info.mu) : -99.0, info.stepNorm, info.alphaDual,
                  info.alphaPrimal, info.lineSearchTrials, info.seconds,
                  info.seconds - lastProgressSeconds_,
                  info.regularization > 0 ? std::log10(info.regularization) : -99.0);
    lastProgressSeconds_ = info.seconds;
    os << buf << std::flush;
    ++linesPrinted_;
  }

  double lastProgressSeconds_ = 0;
  detail::StallMonitor stall_;

  /// Restarts the blocks where the StallMonitor says so; true where it ends the solve.
  bool actOnStall(const IterationInfo& info) {
    if (!hess_) return false;
    const detail::StallAction action = stall_.observe(info, hess_->learning());
    if (action == detail::StallAction::None) return false;
    std::ostream* os = opt_.progress;
    const auto objectiveStall = [&] {
      *os << stall_.window() << " feasible iterations changed the objective by less than "
          << detail::StallMonitor::kObjectiveStall << " of itself";
    };
    if (action == detail::StallAction::Stop) {
      if (os) {
        *os << "     stopped at a stall: ";
        objectiveStall();
        *os << ", after " << stall_.objectiveRestarts() << " restart(s) of the block BFGS\n";
      }
      return true;
    }
    hess_->reset();
    if (!os) return false;
    if (action == detail::StallAction::RestartOnObjectiveStall) {
      *os << "     block BFGS reset: ";
      objectiveStall();
      *os << " (dual infeasibility " << info.dualInfeasibility << ")\n";
    } else {
      const bool structured = opt_.blockUpdate == BlockUpdate::GaussNewtonBfgs;
      *os << "     block " << (structured ? "curvature" : "BFGS") << " reset: " << stall_.window()
          << (structured ? " iterations" : " short full steps")
          << " without halving the dual infeasibility " << info.dualInfeasibility << "\n";
    }
    return false;
  }

 public:
  const detail::BlockHessian* blockHessian() const { return hess_.get(); }

 private:
  bool writeCheckpoint(const IterationInfo& info) {
    try {
      // Primal values and the barrier parameter (Ipopt 3.11 gives no multipliers in TNLP
      // form during the solve; the final iterate written by solve() has them).
      Iterate cp = nlp_.unpack(derivZ_);
      cp.barrier = info.mu;
      saveIterate(opt_.checkpointFile, L_.problem, cp,
                  {{"iteration", info.iteration},
                   {"objective", info.objective},
                   {"status", "in progress"}});
      return true;
    } catch (const std::exception& e) {
      checkpointError = std::string("checkpoint not written: ") + e.what();
      if (opt_.progress) *opt_.progress << "warning: " << checkpointError << "\n";
      return false;
    }
  }

  bool same(const Eigen::VectorXd& a, const double* x) const {
    return a.size() == L_.n && std::equal(x, x + L_.n, a.data());
  }
  bool values(const double* x) {
    if (haveValues_ && same(valueZ_, x)) return valuesOk_;
    if (haveDerivs_ && derivsOk_ && same(derivZ_, x)) {
      valueZ_ = derivZ_;
      f_ = derivF_;
      g_ = derivG_;
      valuesOk_ = std::isfinite(f_) && g_.allFinite();
      return valuesOk_;
    }
    valueZ_ = Eigen::Map<const Eigen::VectorXd>(x, L_.n);
    haveValues_ = true;
    try {
      nlp_.calcValues(valueZ_, f_, g_);
      valuesOk_ = std::isfinite(f_) && g_.allFinite();
    } catch (const NumericalError& e) {
      lastEvaluationError = e.what();
      valuesOk_ = false;
    }
    return valuesOk_;
  }
  bool derivatives(const double* x) {
    if (haveDerivs_ && same(derivZ_, x)) return derivsOk_;
    derivZ_ = Eigen::Map<const Eigen::VectorXd>(x, L_.n);
    haveDerivs_ = true;
    try {
      nlp_.calcDerivatives(derivZ_, derivF_, derivG_, grad_, jac_);
      derivsOk_ = grad_.allFinite() && jac_.allFinite();
    } catch (const NumericalError& e) {
      lastEvaluationError = e.what();
      derivsOk_ = false;
    }
    return derivsOk_;
  }

  const SolverOptions& opt_;
  MultipleShooting& nlp_;
  const detail::Layout& L_;
  Eigen::VectorXd z0_;
  const Iterate& guess_;
  std::unique_ptr<detail::BlockHessian> hess_;
  int linesPrinted_ = 0;
  bool haveValues_ = false, valuesOk_ = false, derivsOk_ = false;
  Eigen::VectorXd valueZ_, g_, grad_, jac_, derivG_;
  double f_ = 0, derivF_ = 0;
};

/// Ipopt's options for a solve: ours, then the warm start, then the user's (which win).
IpoptOptions ipoptOptions(const SolverOptions& o, const Iterate& guess, bool warm) {
  IpoptOptions io;
  io.integers["print_level"] = o.ipoptPrintLevel;
  io.strings["sb"] = "yes";
  io.numbers["tol"] = o.tolerance;
  io.numbers["acceptable_tol"] = o.acceptableTolerance;
  io.numbers["acceptable_obj_change_tol"] = o.acceptableObjectiveChange;
  io.numbers["constr_viol_tol"] = o.constraintTolerance;
  io.integers["max_iter"] = o.maxIterations;
  io.strings["nlp_scaling_method"] = "user-scaling";
  if (o.hessian == HessianApproximation::LimitedMemory) {
    io.strings["hessian_approximation"] = "limited-memory";
    io.integers["limited_memory_max_history"] = o.limitedMemoryHistory;
  } else {
    io.strings["hessian_approximation"] = "exact";
  }
  if (warm) {
    // Continue from the saved multipliers and barrier parameter instead of re-centring.
    io.strings["warm_start_init_point"] = "yes";
    io.numbers["mu_init"] = guess.barrier > 0 ? guess.barrier : 1e-6;
    io.numbers["warm_start_bound_push"] = 1e-9;
    io.numbers["warm_start_slack_bound_push"] = 1e-9;
    io.numbers["warm_start_mult_bound_push"] = 1e-9;
  } else if (guess.barrier > 0) {
    io.numbers["mu_init"] = guess.barrier;
  }
  for (const auto& [k, v] : o.ipoptStringOptions) io.strings[k] = v;
  for (const auto& [k, v] : o.ipoptNumericOptions) io.numbers[k] = v;
  for (const auto& [k, v] : o.ipoptIntegerOptions) io.integers[k] = v;
  io.origins = o.ipoptOptionOrigins;
  return io;
}

}  // namespace

Solver::Solver(Problem problem, SolverOptions options)
    : impl_(std::make_unique<Impl>(std::move(problem), std::move(options))) {}
Solver::~Solver() = default;
MultipleShooting& Solver::nlp() { return impl_->nlp; }
const Problem& Solver::problem() const { return impl_->nlp.problem(); }
const SolverOptions& Solver::options() const { return impl_->options; }

SolveResult Solver::solve(const Iterate& guess) {
  const SolverOptions& o = impl_->options;
  MultipleShooting& nlp = impl_->nlp;
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::VectorXd z0 = nlp.pack(guess);
  nlp.resetStats();

  const bool warm = guess.constraintMultipliers.size() == nlp.numConstraints() &&
                    guess.lowerBoundMultipliers.size() == nlp.numVariables() &&
                    guess.upperBoundMultipliers.size() == nlp.numVariables();
  const IpoptOptions io = ipoptOptions(o, guess, warm);
  OcpNlp ocpNlp(o, nlp, z0, guess);
  if (o.progress)
    *o.progress << "ocp: solving '" << nlp.problem().name << "' (" << nlp.numVariables()
                << " variables, " << nlp.numConstraints() << " constraints, "
                << nlp.jacobianRows().size() << " Jacobian nonzeros, "
                << (o.hessian == HessianApproximation::LimitedMemory ? "limited-memory"
                    : o.blockUpdate == BlockUpdate::None             ? "Gauss-Newton"
                    : o.blockUpdate == BlockUpdate::GaussNewtonBfgs
                        ? "Gauss-Newton + structured BFGS"
                        : "block BFGS")
                << " Hessian, " << o.evaluation.threads << " thread(s))\n";
  if (o.progress) {
    // Where the start is infeasible: the largest violations (scaled as Ipopt's inf_pr), so
    // that a guess that misses a constraint by far says which one.
    const detail::Layout& L = nlp.layout();
    Eigen::VectorXd g(L.m);
    if (L.m > 0 && ocpNlp.calcConstraints(z0.data(), g.data())) {
      std::vector<std::pair<double, int>> v;
      for (int i = 0; i < L.m; ++i) {
        const double e = std::max({L.gl[i] - g[i], g[i] - L.gu[i], 0.0}) / L.gs[i];
        if (e > 0) v.emplace_back(e, i);
      }
      const size_t k = std::min<size_t>(v.size(), 5);
      std::partial_sort(v.begin(), v.begin() + k, v.end(), std::greater<>());
      if (k > 0) {
        *o.progress << "  largest violations at the start:";
        for (size_t j = 0; j < k; ++j)
          *o.progress << (j ? "; " : " ") << L.constraintName(v[j].second) << " " << v[j].first;
        *o.progress << "\n";
      }
    }
  }
  const NlpResult out = solveWithIpopt(ocpNlp, io);

  SolveResult r;
  r.iterations = ocpNlp.iterations;
  r.status = out.kind == SolveStatus::Interrupted ? ocpNlp.stopReason : out.kind;
  r.statusText = out.status;
  Eigen::VectorXd zf = z0;
  if (out.finalized) {
    zf = out.x;
    r.iterate = nlp.unpack(zf);
    r.iterate.constraintMultipliers = out.constraintMultipliers;
    r.iterate.lowerBoundMultipliers = out.lowerBoundMultipliers;
    r.iterate.upperBoundMultipliers = out.upperBoundMultipliers;
    r.iterate.barrier = ocpNlp.last.mu;
  } else {
    if (ocpNlp.haveDerivs_) zf = ocpNlp.derivZ_;
    r.iterate = nlp.unpack(zf);
  }
  if (!ocpNlp.lastEvaluationError.empty() && r.status == SolveStatus::EvaluationError)
    r.statusText += ": " + ocpNlp.lastEvaluationError;
  if (!ocpNlp.checkpointError.empty() && r.status == SolveStatus::Failed)
    r.statusText += ": " + ocpNlp.checkpointError;
  // Ipopt says User_Requested_Stop; what stopped it is the engine's stall rule.
  if (r.status == SolveStatus::SolvedAtStall)
    r.statusText = "Solved_At_Stall (User_Requested_Stop)";
  r.dualInfeasibility = ocpNlp.last.dualInfeasibility;
  r.evaluation = nlp.stats();
  try {
    double f;
    Eigen::VectorXd g;
    nlp.calcValues(zf, f, g);
    r.objective = f;
    const detail::Layout& L = nlp.layout();
    double viol = 0;
    for (int i = 0; i < L.m; ++i) viol = std::max({viol, L.gl[i] - g[i], g[i] - L.gu[i]});
    for (int j = 0; j < L.n; ++j) viol = std::max({viol, L.zl[j] - zf[j], zf[j] - L.zu[j]});
    r.primalInfeasibility = viol;
    r.breakdown = nlp.objectiveBreakdown(zf);
  } catch (const NumericalError& e) {
    r.objective = std::nan("");
    r.primalInfeasibility = std::nan("");
    if (r.statusText.find(e.what()) == std::string::npos)
      r.statusText += std::string(": ") + e.what();
  }
  r.timing.total = since(t0);
  r.timing.integration = r.evaluation.integrationSeconds;
  r.timing.sensitivities = r.evaluation.sensitivitySeconds;
  r.timing.hessian = ocpNlp.hessianSeconds;
  r.timing.ipopt = std::max(
      0.0, r.timing.total - r.timing.integration - r.timing.sensitivities - r.timing.hessian);
  if (!o.checkpointFile.empty()) {
    try {
      saveIterate(o.checkpointFile, nlp.problem(), r.iterate, summaryJson(r));
      r.iterateSaved = true;
    } catch (const std::exception& e) {
      if (o.progress) *o.progress << "warning: final iterate not written: " << e.what() << "\n";
    }
  }
  if (o.progress) {
    if (r.iterate.constraintMultipliers.size() == nlp.numConstraints()) {
      // The largest multipliers (times the row scale gs): a degenerate constraint shows here
      // first (docs/ocp.md, "Block BFGS on the reconstructions").
      const detail::Layout& L = nlp.layout();
      std::vector<int> order(L.m);
      for (int i = 0; i < L.m; ++i) order[i] = i;
      auto mag = [&](int i) { return std::abs(r.iterate.constraintMultipliers[i] * L.gs[i]); };
      const int k = std::min(L.m, 5);
      std::partial_sort(order.begin(), order.begin() + k, order.end(),
                        [&](int a, int b) { return mag(a) > mag(b); });
      *o.progress << "  largest multipliers x row scale:";
      for (int j = 0; j < k; ++j)
        *o.progress << (j ? "; " : " ") << L.constraintName(order[j]) << " " << mag(order[j]);
      *o.progress << "\n";
    }
    if (const detail::BlockHessian* h = ocpNlp.blockHessian())
      *o.progress << "  block updates: " << h->updates << " updated, " << h->damped << " damped, "
                  << h->skipped << " skipped, " << h->resets << " resets\n";
    *o.progress << formatSummary(r);
  }
  return r;
}

std::string formatSummary(const SolveResult& r) {
  std::ostringstream s;
  char buf[256];
  std::snprintf(buf, sizeof buf, "ocp: status %s (%s), %d iterations, objective %.10g\n",
                toString(r.status), r.statusText.c_str(), r.iterations, r.objective);
  s << buf;
  for (const ObjectiveTermValue& t : r.breakdown) {
    std::snprintf(buf, sizeof buf, "  %-14s %-24s weight %-10.4g value %-14.8g contribution %.8g\n",
                  t.kind.c_str(), t.name.c_str(), t.weight, t.value, t.contribution());
    s << buf;
  }
  std::snprintf(buf, sizeof buf,
                "  max constraint violation %.2e, dual infeasibility %.2e\n"
                "  time %.3f s: integration %.3f s, sensitivities %.3f s, Hessian %.3f s, Ipopt "
                "%.3f s (%.0f %%)\n"
                "  evaluations: %ld values, %ld with derivatives (%ld failed), %ld integrator "
                "steps\n",
                r.primalInfeasibility, r.dualInfeasibility, r.timing.total, r.timing.integration,
                r.timing.sensitivities, r.timing.hessian, r.timing.ipopt,
                r.timing.total > 0 ? 100.0 * r.timing.ipopt / r.timing.total : 0.0,
                r.evaluation.valueEvaluations, r.evaluation.derivativeEvaluations,
                r.evaluation.failedEvaluations, r.evaluation.integratorSteps);
  s << buf;
  return s.str();
}

nlohmann::json summaryJson(const SolveResult& r) {
  nlohmann::json j;
  j["status"] = toString(r.status);
  j["ipopt_status"] = r.statusText;
  j["success"] = r.success();
  j["objective"] = r.objective;
  j["iterations"] = r.iterations;
  j["max_constraint_violation"] = r.primalInfeasibility;
  j["dual_infeasibility"] = r.dualInfeasibility;
  nlohmann::json terms = nlohmann::json::array();
  for (const ObjectiveTermValue& t : r.breakdown)
    terms.push_back({{"name", t.name},
                     {"kind", t.kind},
                     {"weight", t.weight},
                     {"value", t.value},
                     {"contribution", t.contribution()}});
  j["objective_terms"] = terms;
  j["timing_s"] = {{"total", r.timing.total},
                   {"integration", r.timing.integration},
                   {"sensitivities", r.timing.sensitivities},
                   {"hessian", r.timing.hessian},
                   {"ipopt", r.timing.ipopt}};
  j["evaluations"] = {{"values", r.evaluation.valueEvaluations},
                      {"derivatives", r.evaluation.derivativeEvaluations},
                      {"failed", r.evaluation.failedEvaluations},
                      {"integrator_steps", r.evaluation.integratorSteps},
                      {"rhs_calls", r.evaluation.rhsCalls},
                      {"function_thread_seconds", r.evaluation.functionSeconds},
                      {"jacobians", r.evaluation.jacobianCalls}};
  return j;
}

}  // namespace longjump::ocp
