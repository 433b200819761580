#pragma once
// A nonlinear program as Ipopt sees it, and the project's one Ipopt adapter: the OCP solver
// (solver.cpp) and the muscle fit (muscle/fit.cpp) both state their NLPs through Nlp and run
// them with solveWithIpopt, so both report status in the same words (Ipopt's
// ApplicationReturnStatus names) and decide convergence with the same predicate.
//
//   min f(x)   s.t.   gl <= g(x) <= gu,   xl <= x <= xu       (bounds may be +-infinity)
#include <Eigen/Core>
#include <map>
#include <string>

namespace longjump::ocp {

/// How a solve ended, by class (the words are NlpResult::status).
enum class SolveStatus {
  Solved,
  SolvedToAcceptableLevel,
  /// Ended by the engine at a feasible stall of the objective once the block BFGS restarts were
  /// spent (SolverOptions::stopAtStall); converged in the sense of Ipopt's acceptable test.
  SolvedAtStall,
  MaxIterations,
  MaxTime,
  Infeasible,
  Interrupted,
  StepFailure,  ///< tiny step, restoration failure, error in step computation
  EvaluationError,
  Failed,  ///< any other Ipopt failure
};

const char* toString(SolveStatus status);
/// The one converged predicate: solved, solved to Ipopt's acceptable level, or at a stall.
bool isConverged(SolveStatus status);

/// One iteration as Ipopt reports it.
struct IterationInfo {
  int iteration = 0;
  double objective = 0;
  double primalInfeasibility = 0;
  double dualInfeasibility = 0;
  double mu = 0;
  double stepNorm = 0;
  double regularization = 0;  ///< Ipopt's delta_w of the inertia correction (0: none)
  double alphaPrimal = 0;
  double alphaDual = 0;
  int lineSearchTrials = 0;
  bool restoration = false;
  double seconds = 0;  ///< since the start of the solve
};

class Nlp {
 public:
  virtual ~Nlp() = default;
  virtual int numVariables() const = 0;
  virtual int numConstraints() const = 0;
  virtual int numJacobianNonZeros() const = 0;
  /// 0: no Hessian (Ipopt's limited-memory quasi-Newton must be chosen).
  virtual int numHessianNonZeros() const { return 0; }

  virtual void getBounds(double* xl, double* xu, double* gl, double* gu) const = 0;
  /// Factors Ipopt multiplies the objective, variables and constraints by (its
  /// user-scaling); false: none.
  virtual bool getScaling(double& /*objective*/, double* /*x*/, double* /*g*/) const {
    return false;
  }
  virtual void getStart(double* x) const = 0;
  /// Multipliers for a warm start; false if there are none.
  virtual bool getStartMultipliers(double* /*zL*/, double* /*zU*/, double* /*lambda*/) const {
    return false;
  }

  /// Each returns false where it cannot evaluate (Ipopt then backtracks).
  virtual bool calcObjective(const double* x, double& f) = 0;
  virtual bool calcConstraints(const double* x, double* g) = 0;
  virtual bool calcGradient(const double* x, double* gradient) = 0;
  /// Row and column of every Jacobian value, in the order of calcJacobian's values.
  virtual void getJacobianStructure(int* rows, int* cols) const = 0;
  virtual bool calcJacobian(const double* x, double* values) = 0;
  /// Lower triangle of the Lagrangian's Hessian.
  virtual void getHessianStructure(int* /*rows*/, int* /*cols*/) const {}
  virtual bool calcHessian(const double* /*x*/, double /*objectiveFactor*/,
                           const double* /*lambda*/, double* /*values*/) {
    return false;
  }
  /// Called at every iteration; false stops the solve (User_Requested_Stop).
  virtual bool onIteration(const IterationInfo&) { return true; }
};

/// Ipopt options by name. `source` names them in the InputError for one Ipopt rejects.
struct IpoptOptions {
  std::string source = "solver options";
  /// Where an option came from, for the message when Ipopt rejects it: Ipopt's name ->
  /// (source, key), e.g. "acceptable_iter" -> ("--set solver.ipopt.acceptable_iter=x",
  /// "solver.ipopt.acceptable_iter"). Options not listed are named by `source` and Ipopt's name.
  std::map<std::string, std::pair<std::string, std::string>> origins;
  std::map<std::string, std::string> strings;
  std::map<std::string, double> numbers;
  std::map<std::string, int> integers;
};

struct NlpResult {
  std::string status = "Not_Run";  ///< Ipopt's words: "Solve_Succeeded", "Restoration_Failed"
  SolveStatus kind = SolveStatus::Failed;
  bool converged = false;  ///< isConverged(kind)
  bool finalized = false;  ///< Ipopt reported a final point (the members below)
  int iterations = 0;
  double objective = 0;
  Eigen::VectorXd x, lowerBoundMultipliers, upperBoundMultipliers, constraintMultipliers;
};

/// Runs Ipopt on `nlp` with `options` (never reading an ipopt.opt file). Throws InputError
/// for an option Ipopt rejects; exceptions from the Nlp's methods propagate.
NlpResult solveWithIpopt(Nlp& nlp, const IpoptOptions& options);

}  // namespace longjump::ocp
