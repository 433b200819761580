#include "ocp/solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/error.hpp"
#include "ocp/detail/evaluator.hpp"
#include "ocp/detail/hessian.hpp"
#include "ocp/detail/layout.hpp"

namespace longjump::ocp {

using Ipopt::Index;
using Ipopt::Number;

SolverOptions SolverOptions::quiet() {
  SolverOptions o;
  o.progress = nullptr;
  return o;
}

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::Solved:
      return "solved";
    case SolveStatus::SolvedToAcceptableLevel:
      return "solved-to-acceptable-level";
    case SolveStatus::MaxIterations:
      return "max-iterations";
    case SolveStatus::MaxTime:
      return "max-time";
    case SolveStatus::Infeasible:
      return "infeasible";
    case SolveStatus::Interrupted:
      return "interrupted";
    case SolveStatus::StepFailure:
      return "step-failure";
    case SolveStatus::EvaluationError:
      return "evaluation-error";
    case SolveStatus::Failed:
      return "failed";
  }
  return "failed";
}

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const char* ipoptStatusName(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS:
      return "SUCCESS";
    case Ipopt::MAXITER_EXCEEDED:
      return "MAXITER_EXCEEDED";
    case Ipopt::CPUTIME_EXCEEDED:
      return "CPUTIME_EXCEEDED";
    case Ipopt::STOP_AT_TINY_STEP:
      return "STOP_AT_TINY_STEP";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "STOP_AT_ACCEPTABLE_POINT";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "LOCAL_INFEASIBILITY";
    case Ipopt::USER_REQUESTED_STOP:
      return "USER_REQUESTED_STOP";
    case Ipopt::FEASIBLE_POINT_FOUND:
      return "FEASIBLE_POINT_FOUND";
    case Ipopt::DIVERGING_ITERATES:
      return "DIVERGING_ITERATES";
    case Ipopt::RESTORATION_FAILURE:
      return "RESTORATION_FAILURE";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "ERROR_IN_STEP_COMPUTATION";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "INVALID_NUMBER_DETECTED";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "TOO_FEW_DEGREES_OF_FREEDOM";
    case Ipopt::INVALID_OPTION:
      return "INVALID_OPTION";
    case Ipopt::OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case Ipopt::INTERNAL_ERROR:
      return "INTERNAL_ERROR";
    default:
      return "UNASSIGNED";
  }
}

SolveStatus mapStatus(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS:
      return SolveStatus::Solved;
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return SolveStatus::SolvedToAcceptableLevel;
    case Ipopt::MAXITER_EXCEEDED:
      return SolveStatus::MaxIterations;
    case Ipopt::CPUTIME_EXCEEDED:
      return SolveStatus::MaxTime;
    case Ipopt::LOCAL_INFEASIBILITY:
      return SolveStatus::Infeasible;
    case Ipopt::USER_REQUESTED_STOP:
      return SolveStatus::Interrupted;
    case Ipopt::STOP_AT_TINY_STEP:
    case Ipopt::RESTORATION_FAILURE:
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return SolveStatus::StepFailure;
    case Ipopt::INVALID_NUMBER_DETECTED:
      return SolveStatus::EvaluationError;
    default:
      return SolveStatus::Failed;
  }
}

constexpr double kIpoptInf = 1e20;
double toIpopt(double v) { return std::isinf(v) ? (v > 0 ? kIpoptInf : -kIpoptInf) : v; }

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

class OcpTnlp : public Ipopt::TNLP {
 public:
  OcpTnlp(const SolverOptions& options, MultipleShooting& nlp, const Eigen::VectorXd& z0,
          const Iterate& guess)
      : opt_(options), nlp_(nlp), L_(nlp.layout()), z0_(z0), guess_(guess) {
    if (opt_.hessian == HessianApproximation::BlockBfgs)
      hess_ = std::make_unique<detail::BlockHessian>(L_, opt_.gaussNewton);
    start_ = std::chrono::steady_clock::now();
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = L_.n;
    m = L_.m;
    nnz_jac_g = L_.nnz;
    nnz_h_lag = hess_ ? hess_->nnz() : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = toIpopt(L_.zl[j]);
      x_u[j] = toIpopt(L_.zu[j]);
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = toIpopt(L_.gl[i]);
      g_u[i] = toIpopt(L_.gu[i]);
    }
    return true;
  }

  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling,
                              bool& use_g_scaling, Index m, Number* g_scaling) override {
    obj_scaling = 1.0 / L_.problem.objectiveScale;
    use_x_scaling = true;
    use_g_scaling = true;
    for (Index j = 0; j < n; ++j) x_scaling[j] = 1.0 / L_.zs[j];
    for (Index i = 0; i < m; ++i) g_scaling[i] = 1.0 / L_.gs[i];
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x)
      for (Index j = 0; j < n; ++j) x[j] = z0_[j];
    if (init_z) {
      if (guess_.lowerBoundMultipliers.size() != n || guess_.upperBoundMultipliers.size() != n)
        return false;
      for (Index j = 0; j < n; ++j) {
        z_L[j] = guess_.lowerBoundMultipliers[j];
        z_U[j] = guess_.upperBoundMultipliers[j];
      }
    }
    if (init_lambda) {
      if (guess_.constraintMultipliers.size() != m) return false;
      for (Index i = 0; i < m; ++i) lambda[i] = guess_.constraintMultipliers[i];
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    if (!values(n, x)) return false;
    obj_value = f_;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    if (!values(n, x)) return false;
    for (Index i = 0; i < m; ++i) g[i] = g_[i];
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    if (!derivatives(n, x)) return false;
    for (Index j = 0; j < n; ++j) grad_f[j] = grad_[j];
    return true;
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (Index e = 0; e < nele_jac; ++e) {
        iRow[e] = L_.jacRows[e];
        jCol[e] = L_.jacCols[e];
      }
      return true;
    }
    if (!derivatives(n, x)) return false;
    for (Index e = 0; e < nele_jac; ++e) values[e] = jac_[e];
    return true;
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index nele_hess, Index* iRow, Index* jCol, Number* values) override {
    if (!hess_) return false;
    if (values == nullptr) {
      for (Index e = 0; e < nele_hess; ++e) {
        iRow[e] = hess_->rows()[e];
        jCol[e] = hess_->cols()[e];
      }
      return true;
    }
    if (!derivatives(n, x)) return false;
    const auto t0 = std::chrono::steady_clock::now();
    const detail::Evaluator& ev = nlp_.evaluator();
    hess_->update(derivZ_, obj_factor, lambda, jac_, ev.gradParts);
    hess_->values(obj_factor, ev.lsqJac, values);
    hessianSeconds += since(t0);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    finalized = true;
    finalStatus = status;
    finalZ = Eigen::Map<const Eigen::VectorXd>(x, n);
    finalZL = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    finalZU = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    finalLambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    finalObjective = obj_value;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value, Number inf_pr,
                             Number inf_du, Number mu, Number d_norm, Number, Number alpha_du,
                             Number alpha_pr, Index ls_trials, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    IterationInfo info;
    info.iteration = iter;
    info.objective = obj_value;
    info.primalInfeasibility = inf_pr;
    info.dualInfeasibility = inf_du;
    info.mu = mu;
    info.stepNorm = d_norm;
    info.alphaPrimal = alpha_pr;
    info.alphaDual = alpha_du;
    info.lineSearchTrials = ls_trials;
    info.restoration = mode == Ipopt::RestorationPhaseMode;
    info.seconds = since(start_);
    iterations = iter;
    last = info;
    if (opt_.progress) {
      std::ostream& os = *opt_.progress;
      char buf[200];
      if (iter == 0 || linesPrinted % 25 == 0) {
        os << " iter   objective      inf_pr   inf_du  lg(mu)  ||d||    alpha_du alpha_pr ls"
              "   time[s]\n";
      }
      std::snprintf(buf, sizeof buf,
                    "%4d%s %14.7e  %7.1e  %7.1e  %5.1f  %7.1e  %7.1e  %7.1e %2d %9.2f\n",
                    static_cast<int>(iter), info.restoration ? "r" : " ", obj_value, inf_pr, inf_du,
                    mu > 0 ? std::log10(mu) : -99.0, d_norm, alpha_du, alpha_pr,
                    static_cast<int>(ls_trials), info.seconds);
      os << buf << std::flush;
      ++linesPrinted;
    }
    if (!opt_.checkpointFile.empty() && haveDerivs_) {
      try {
        // Primal values and the barrier parameter (Ipopt 3.11 gives no multipliers in TNLP
        // form during the solve; the final iterate written by solve() has them).
        Iterate cp = nlp_.unpack(derivZ_);
        cp.barrier = mu;
        saveIterate(opt_.checkpointFile, L_.problem, cp,
                    {{"iteration", iter}, {"objective", obj_value}, {"status", "in progress"}});
      } catch (const std::exception& e) {
        if (opt_.progress)
          *opt_.progress << "warning: checkpoint not written: " << e.what() << "\n";
      }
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
  bool finalized = false;
  Ipopt::SolverReturn finalStatus = Ipopt::UNASSIGNED;
  Eigen::VectorXd finalZ, finalZL, finalZU, finalLambda;
  double finalObjective = 0;
  int iterations = 0;
  int linesPrinted = 0;
  IterationInfo last;
  SolveStatus stopReason = SolveStatus::Failed;
  double hessianSeconds = 0;
  std::string lastEvaluationError;
  bool haveDerivs_ = false;
  Eigen::VectorXd derivZ_;

 private:
  bool same(const Eigen::VectorXd& a, const Number* x, Index n) const {
    return a.size() == n && std::equal(x, x + n, a.data());
  }
  bool values(Index n, const Number* x) {
    if (haveValues_ && same(valueZ_, x, n)) return valuesOk_;
    if (haveDerivs_ && derivsOk_ && same(derivZ_, x, n)) {
      valueZ_ = derivZ_;
      f_ = derivF_;
      g_ = derivG_;
      valuesOk_ = std::isfinite(f_) && g_.allFinite();
      return valuesOk_;
    }
    valueZ_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    haveValues_ = true;
    try {
      nlp_.evalValues(valueZ_, f_, g_);
      valuesOk_ = std::isfinite(f_) && g_.allFinite();
    } catch (const NumericalError& e) {
      lastEvaluationError = e.what();
      valuesOk_ = false;
    }
    return valuesOk_;
  }
  bool derivatives(Index n, const Number* x) {
    if (haveDerivs_ && same(derivZ_, x, n)) return derivsOk_;
    derivZ_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    haveDerivs_ = true;
    try {
      nlp_.evalDerivatives(derivZ_, derivF_, derivG_, grad_, jac_);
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
  std::chrono::steady_clock::time_point start_;
  bool haveValues_ = false, valuesOk_ = false, derivsOk_ = false;
  Eigen::VectorXd valueZ_, g_, grad_, jac_, derivG_;
  double f_ = 0, derivF_ = 0;
};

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

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(true);
  Ipopt::SmartPtr<Ipopt::OptionsList> ol = app->Options();
  auto setS = [&](const std::string& k, const std::string& v) {
    if (!ol->SetStringValue(k, v))
      throw InputError("solver options", k, "Ipopt rejects \"" + v + "\"");
  };
  auto setN = [&](const std::string& k, double v) {
    if (!ol->SetNumericValue(k, v))
      throw InputError("solver options", k, "Ipopt rejects " + std::to_string(v));
  };
  auto setI = [&](const std::string& k, int v) {
    if (!ol->SetIntegerValue(k, v))
      throw InputError("solver options", k, "Ipopt rejects " + std::to_string(v));
  };
  setI("print_level", o.ipoptPrintLevel);
  setS("sb", "yes");
  setN("tol", o.tolerance);
  setN("acceptable_tol", o.acceptableTolerance);
  setN("constr_viol_tol", o.constraintTolerance);
  setI("max_iter", o.maxIterations);
  setS("nlp_scaling_method", "user-scaling");
  if (o.hessian == HessianApproximation::LimitedMemory) {
    setS("hessian_approximation", "limited-memory");
    setI("limited_memory_max_history", o.limitedMemoryHistory);
  } else {
    setS("hessian_approximation", "exact");
  }
  const bool warm = guess.constraintMultipliers.size() == nlp.numConstraints() &&
                    guess.lowerBoundMultipliers.size() == nlp.numVariables() &&
                    guess.upperBoundMultipliers.size() == nlp.numVariables();
  if (warm) {
    // Continue from the saved multipliers and barrier parameter instead of re-centring.
    setS("warm_start_init_point", "yes");
    setN("mu_init", guess.barrier > 0 ? guess.barrier : 1e-6);
    setN("warm_start_bound_push", 1e-9);
    setN("warm_start_slack_bound_push", 1e-9);
    setN("warm_start_mult_bound_push", 1e-9);
  } else if (guess.barrier > 0) {
    setN("mu_init", guess.barrier);
  }
  for (const auto& [k, v] : o.ipoptStringOptions) setS(k, v);
  for (const auto& [k, v] : o.ipoptNumericOptions) setN(k, v);
  for (const auto& [k, v] : o.ipoptIntegerOptions) setI(k, v);
  // An empty file name: never read ipopt.opt from the working directory.
  if (app->Initialize("") != Ipopt::Solve_Succeeded)
    throw InputError("solver options", "", "Ipopt initialisation failed");

  Ipopt::SmartPtr<OcpTnlp> tnlp = new OcpTnlp(o, nlp, z0, guess);
  if (o.progress)
    *o.progress << "ocp: solving '" << nlp.problem().name << "' (" << nlp.numVariables()
                << " variables, " << nlp.numConstraints() << " constraints, "
                << nlp.jacobianRows().size() << " Jacobian nonzeros, "
                << (o.hessian == HessianApproximation::BlockBfgs ? "block BFGS" : "limited-memory")
                << " Hessian, " << o.evaluation.threads << " thread(s))\n";
  Ipopt::ApplicationReturnStatus rs =
      app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));

  SolveResult r;
  r.iterations = tnlp->iterations;
  Eigen::VectorXd zf = z0;
  if (tnlp->finalized) {
    r.status = mapStatus(tnlp->finalStatus);
    if (tnlp->finalStatus == Ipopt::USER_REQUESTED_STOP) r.status = tnlp->stopReason;
    r.statusText = ipoptStatusName(tnlp->finalStatus);
    zf = tnlp->finalZ;
    r.iterate = nlp.unpack(zf);
    r.iterate.constraintMultipliers = tnlp->finalLambda;
    r.iterate.lowerBoundMultipliers = tnlp->finalZL;
    r.iterate.upperBoundMultipliers = tnlp->finalZU;
    r.iterate.barrier = tnlp->last.mu;
  } else {
    r.status =
        rs == Ipopt::Invalid_Number_Detected ? SolveStatus::EvaluationError : SolveStatus::Failed;
    r.statusText = "Ipopt return status " + std::to_string(static_cast<int>(rs));
    if (tnlp->haveDerivs_) zf = tnlp->derivZ_;
    r.iterate = nlp.unpack(zf);
  }
  if (!tnlp->lastEvaluationError.empty() && r.status == SolveStatus::EvaluationError)
    r.statusText += ": " + tnlp->lastEvaluationError;
  r.dualInfeasibility = tnlp->last.dualInfeasibility;
  r.evaluation = nlp.stats();
  try {
    double f;
    Eigen::VectorXd g;
    nlp.evalValues(zf, f, g);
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
  r.timing.hessian = tnlp->hessianSeconds;
  r.timing.ipopt = std::max(
      0.0, r.timing.total - r.timing.integration - r.timing.sensitivities - r.timing.hessian);
  if (!o.checkpointFile.empty()) {
    try {
      saveIterate(o.checkpointFile, nlp.problem(), r.iterate, summaryJson(r));
    } catch (const std::exception& e) {
      if (o.progress) *o.progress << "warning: final iterate not written: " << e.what() << "\n";
    }
  }
  if (o.progress) *o.progress << formatSummary(r);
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
                      {"jacobians", r.evaluation.jacobianCalls}};
  return j;
}

}  // namespace longjump::ocp
