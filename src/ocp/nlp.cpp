#include "ocp/nlp.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>

#include "common/error.hpp"

namespace longjump::ocp {

using Ipopt::Index;
using Ipopt::Number;

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::Solved:
      return "solved";
    case SolveStatus::SolvedToAcceptableLevel:
      return "solved-to-acceptable-level";
    case SolveStatus::SolvedAtStall:
      return "solved-at-stall";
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

bool isConverged(SolveStatus s) {
  return s == SolveStatus::Solved || s == SolveStatus::SolvedToAcceptableLevel ||
         s == SolveStatus::SolvedAtStall;
}

namespace {

struct StatusEntry {
  Ipopt::ApplicationReturnStatus code;
  const char* name;
  SolveStatus kind;
};

// The one status table: Ipopt's own names and their class.
constexpr StatusEntry kStatuses[] = {
    {Ipopt::Solve_Succeeded, "Solve_Succeeded", SolveStatus::Solved},
    {Ipopt::Solved_To_Acceptable_Level, "Solved_To_Acceptable_Level",
     SolveStatus::SolvedToAcceptableLevel},
    {Ipopt::Infeasible_Problem_Detected, "Infeasible_Problem_Detected", SolveStatus::Infeasible},
    {Ipopt::Search_Direction_Becomes_Too_Small, "Search_Direction_Becomes_Too_Small",
     SolveStatus::StepFailure},
    {Ipopt::Diverging_Iterates, "Diverging_Iterates", SolveStatus::Failed},
    {Ipopt::User_Requested_Stop, "User_Requested_Stop", SolveStatus::Interrupted},
    {Ipopt::Feasible_Point_Found, "Feasible_Point_Found", SolveStatus::Failed},
    {Ipopt::Maximum_Iterations_Exceeded, "Maximum_Iterations_Exceeded", SolveStatus::MaxIterations},
    {Ipopt::Restoration_Failed, "Restoration_Failed", SolveStatus::StepFailure},
    {Ipopt::Error_In_Step_Computation, "Error_In_Step_Computation", SolveStatus::StepFailure},
    {Ipopt::Maximum_CpuTime_Exceeded, "Maximum_CpuTime_Exceeded", SolveStatus::MaxTime},
    {Ipopt::Not_Enough_Degrees_Of_Freedom, "Not_Enough_Degrees_Of_Freedom", SolveStatus::Failed},
    {Ipopt::Invalid_Problem_Definition, "Invalid_Problem_Definition", SolveStatus::Failed},
    {Ipopt::Invalid_Option, "Invalid_Option", SolveStatus::Failed},
    {Ipopt::Invalid_Number_Detected, "Invalid_Number_Detected", SolveStatus::EvaluationError},
    {Ipopt::Unrecoverable_Exception, "Unrecoverable_Exception", SolveStatus::Failed},
    {Ipopt::NonIpopt_Exception_Thrown, "NonIpopt_Exception_Thrown", SolveStatus::Failed},
    {Ipopt::Insufficient_Memory, "Insufficient_Memory", SolveStatus::Failed},
    {Ipopt::Internal_Error, "Internal_Error", SolveStatus::Failed},
};

StatusEntry lookUp(Ipopt::ApplicationReturnStatus s) {
  for (const StatusEntry& e : kStatuses)
    if (e.code == s) return e;
  return {s, "Unknown_Status", SolveStatus::Failed};
}

constexpr double kIpoptInf = 1e20;  // beyond Ipopt's nlp_{lower,upper}_bound_inf (1e19)
double toIpopt(double v) { return std::isinf(v) ? (v > 0 ? kIpoptInf : -kIpoptInf) : v; }

class TnlpAdapter : public Ipopt::TNLP {
 public:
  TnlpAdapter(Nlp& nlp, NlpResult& out)
      : nlp_(nlp), out_(out), start_(std::chrono::steady_clock::now()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_.numVariables();
    m = nlp_.numConstraints();
    nnz_jac_g = nlp_.numJacobianNonZeros();
    nnz_h_lag = nlp_.numHessianNonZeros();
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    nlp_.getBounds(x_l, x_u, g_l, g_u);
    for (Index j = 0; j < n; ++j) x_l[j] = toIpopt(x_l[j]), x_u[j] = toIpopt(x_u[j]);
    for (Index i = 0; i < m; ++i) g_l[i] = toIpopt(g_l[i]), g_u[i] = toIpopt(g_u[i]);
    return true;
  }

  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index, Number* x_scaling,
                              bool& use_g_scaling, Index, Number* g_scaling) override {
    obj_scaling = 1.0;
    use_x_scaling = use_g_scaling = nlp_.getScaling(obj_scaling, x_scaling, g_scaling);
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index, bool init_lambda, Number* lambda) override {
    if (init_x) nlp_.getStart(x);
    if (init_z || init_lambda) return nlp_.getStartMultipliers(z_L, z_U, lambda);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override { return nlp_.calcObjective(x, f); }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    return nlp_.calcConstraints(x, g);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    return nlp_.calcGradient(x, grad_f);
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      nlp_.getJacobianStructure(iRow, jCol);
      return true;
    }
    return nlp_.calcJacobian(x, values);
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* iRow, Index* jCol, Number* values) override {
    if (nlp_.numHessianNonZeros() == 0) return false;
    if (values == nullptr) {
      nlp_.getHessianStructure(iRow, jCol);
      return true;
    }
    return nlp_.calcHessian(x, obj_factor, lambda, values);
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.finalized = true;
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    out_.lowerBoundMultipliers = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    out_.upperBoundMultipliers = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    out_.constraintMultipliers = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    out_.objective = obj_value;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value, Number inf_pr,
                             Number inf_du, Number mu, Number d_norm, Number reg, Number alpha_du,
                             Number alpha_pr, Index ls_trials, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    IterationInfo info;
    info.iteration = iter;
    info.objective = obj_value;
    info.primalInfeasibility = inf_pr;
    info.dualInfeasibility = inf_du;
    info.mu = mu;
    info.stepNorm = d_norm;
    info.regularization = reg;
    info.alphaPrimal = alpha_pr;
    info.alphaDual = alpha_du;
    info.lineSearchTrials = ls_trials;
    info.restoration = mode == Ipopt::RestorationPhaseMode;
    info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return nlp_.onIteration(info);
  }

 private:
  Nlp& nlp_;
  NlpResult& out_;
  std::chrono::steady_clock::time_point start_;
};

void setOptions(Ipopt::IpoptApplication& app, const IpoptOptions& o) {
  Ipopt::OptionsList& list = *app.Options();
  auto rejected = [&](const std::string& k, const std::string& value) {
    const auto it = o.origins.find(k);
    if (it == o.origins.end()) return InputError(o.source, k, "Ipopt rejects " + value);
    return InputError(it->second.first, it->second.second,
                      "Ipopt rejects " + value + " for its option \"" + k + "\"");
  };
  for (const auto& [k, v] : o.strings)
    if (!list.SetStringValue(k, v)) throw rejected(k, "\"" + v + "\"");
  for (const auto& [k, v] : o.numbers)
    if (!list.SetNumericValue(k, v)) throw rejected(k, std::to_string(v));
  for (const auto& [k, v] : o.integers) {
    // An integer written for a real option (`barrier_tol_factor = 1000`, as TOML and --set
    // read it) is that number: Ipopt's SetIntegerValue would reject it.
    const Ipopt::SmartPtr<const Ipopt::RegisteredOption> registered =
        app.RegOptions()->GetOption(k);
    const bool real = Ipopt::IsValid(registered) && registered->Type() == Ipopt::OT_Number;
    if (!(real ? list.SetNumericValue(k, static_cast<double>(v)) : list.SetIntegerValue(k, v)))
      throw rejected(k, std::to_string(v));
  }
}

}  // namespace

NlpResult solveWithIpopt(Nlp& nlp, const IpoptOptions& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(true);
  setOptions(*app, options);
  // An empty file name: never read ipopt.opt from the working directory.
  if (app->Initialize("") != Ipopt::Solve_Succeeded)
    throw InputError(options.source, "", "Ipopt initialisation failed");
  NlpResult r;
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new TnlpAdapter(nlp, r);
  const StatusEntry status = lookUp(app->OptimizeTNLP(tnlp));
  r.status = status.name;
  r.kind = status.kind;
  r.converged = isConverged(status.kind);
  if (Ipopt::IsValid(app->Statistics())) r.iterations = app->Statistics()->IterationCount();
  return r;
}

}  // namespace longjump::ocp
