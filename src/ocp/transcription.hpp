#pragma once
// Direct multiple shooting: the NLP behind a Problem, usable without Ipopt (benchmarks,
// derivative checks, custom solvers).
//
// Variables z, per phase i in order: h_i, then per node k: x_k and (if the node has one) the
// control value u_k; after all phases the global parameters p. Constraints, per phase:
// continuity defects X(s=1; x_k, u, p, h) - x_{k+1} for every interval, then the path
// constraints node by node; then the transitions x_{i+1,0} - c_i(x_{i,N}, p); then the point
// constraints. Every interval is integrated by CVODES on [0, 1] in scaled time with forward
// sensitivities with respect to x_k, its control values, the phase's free parameters, h_i
// and (for time-dependent dynamics after a free duration) the phase start time. Intervals run
// in parallel on a fixed pool of threads; results do not depend on the number of threads.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ocp/iterate.hpp"
#include "ocp/problem.hpp"

namespace longjump::ocp {

enum class SensitivityMethod { Simultaneous, Staggered };
/// Engine: the sensitivity right-hand side from the dense Jacobian (analytic, or built by
/// scaled forward differences once per distinct (t, x)). CvodesDifferenceQuotient: CVODES'
/// built-in centred difference quotients (two RHS calls per direction; for comparison).
enum class SensitivityRhs { Engine, CvodesDifferenceQuotient };

struct EvaluationOptions {
  int threads = 1;
  SensitivityMethod sensitivityMethod = SensitivityMethod::Staggered;
  SensitivityRhs sensitivityRhs = SensitivityRhs::Engine;
};

/// Counters and wall-clock seconds of the evaluations since construction or resetStats().
struct EvaluationStats {
  long valueEvaluations = 0;       ///< calcValues calls
  long derivativeEvaluations = 0;  ///< calcDerivatives calls
  long failedEvaluations = 0;      ///< evaluations that threw NumericalError
  double integrationSeconds = 0;   ///< wall time of value-only evaluations
  double sensitivitySeconds = 0;   ///< wall time of derivative evaluations
  long integratorSteps = 0;        ///< CVODES steps, all intervals
  long rhsCalls = 0;               ///< dynamics calcRhs calls (incl. finite differences)
  long jacobianCalls = 0;          ///< dense dynamics Jacobians built
  /// Thread-seconds in the node, point and Mayer functions (the constraints and objective
  /// terms, with their Jacobians): part of the two times above, summed over threads.
  double functionSeconds = 0;
};

struct ObjectiveTermValue {
  std::string name;
  std::string kind;  ///< "mayer", "lagrange", "least-squares"
  double weight = 1.0;
  double value = 0.0;  ///< unweighted
  double contribution() const { return weight * value; }
};

namespace detail {
struct Layout;
class Evaluator;
}  // namespace detail

class MultipleShooting {
 public:
  /// Validates the problem (InputError) and builds the NLP layout and sparsity.
  explicit MultipleShooting(Problem problem, EvaluationOptions options = {});
  ~MultipleShooting();
  MultipleShooting(const MultipleShooting&) = delete;
  MultipleShooting& operator=(const MultipleShooting&) = delete;

  const Problem& problem() const;
  const EvaluationOptions& options() const;
  int numVariables() const;
  int numConstraints() const;

  Eigen::VectorXd pack(const Iterate& iterate) const;  ///< checks dimensions
  Iterate unpack(const Eigen::VectorXd& z) const;

  const Eigen::VectorXd& variableLower() const;
  const Eigen::VectorXd& variableUpper() const;
  const Eigen::VectorXd& variableScale() const;
  const Eigen::VectorXd& constraintLower() const;
  const Eigen::VectorXd& constraintUpper() const;
  const Eigen::VectorXd& constraintScale() const;
  /// "phase 1 (flight), node 3, state v" / "phase 1 (flight), interval 3, defect v".
  std::string variableName(int j) const;
  std::string constraintName(int i) const;

  /// Sparse Jacobian pattern (row, column) in the order of the values of calcDerivatives.
  const std::vector<int>& jacobianRows() const;
  const std::vector<int>& jacobianCols() const;

  /// Objective and constraints without sensitivities (a line-search trial point).
  /// Throws NumericalError if an interval cannot be integrated.
  void calcValues(const Eigen::VectorXd& z, double& objective, Eigen::VectorXd& g);
  /// Objective, constraints, objective gradient and Jacobian values (with sensitivities).
  void calcDerivatives(const Eigen::VectorXd& z, double& objective, Eigen::VectorXd& g,
                       Eigen::VectorXd& gradient, Eigen::VectorXd& jacobian);
  /// Per-term objective values at z (same order as they appear in the problem).
  std::vector<ObjectiveTermValue> objectiveBreakdown(const Eigen::VectorXd& z);

  /// Initial guess by forward simulation: x0 at the start of phase 0, the given controls
  /// (nu x numControlNodes per phase), durations and parameters; transitions applied between
  /// phases. Throws NumericalError if the simulation fails.
  Iterate simulate(const Eigen::VectorXd& x0, const std::vector<Eigen::MatrixXd>& controls,
                   const std::vector<double>& durations, const Eigen::VectorXd& parameters);

  EvaluationStats stats() const;
  void resetStats();

  /// Internal structure for the solver's Hessian approximations.
  const detail::Layout& layout() const;
  /// The evaluator with the per-part results of the last evaluation (internal).
  const detail::Evaluator& evaluator() const;

 private:
  std::unique_ptr<detail::Layout> layout_;
  std::unique_ptr<detail::Evaluator> evaluator_;
};

// ---------------------------------------------------------------------------------------
// Derivative checker: the whole NLP Jacobian and objective gradient against central finite
// differences (perturbation relative to each variable's typical value).

struct DerivativeCheckOptions {
  /// Times the variable's typical value. Central differences of integrated values carry the
  /// integrator's noise divided by the step: check with tight tolerances (rtol 1e-12).
  double perturbation = 1e-5;
  double tolerance = 1e-6;  ///< on the scaled error below
  int worstEntries = 10;
};

struct DerivativeEntry {
  int row = -1;  ///< -1: the objective gradient
  int col = 0;
  std::string rowName;
  std::string colName;
  double analytic = 0;
  double finiteDifference = 0;
  /// |a - fd| / max(1, |fd|) on scaled quantities (row and column typical values applied).
  double error = 0;
  bool inPattern = true;  ///< false: a nonzero difference outside the sparsity pattern
};

struct DerivativeCheckReport {
  double maxJacobianError = 0;
  double maxGradientError = 0;
  long numChecked = 0;
  bool passed = true;
  std::vector<DerivativeEntry> worst;  ///< sorted, worst first
  std::string format() const;          ///< human-readable table
};

DerivativeCheckReport checkDerivatives(MultipleShooting& nlp, const Eigen::VectorXd& z,
                                       const DerivativeCheckOptions& options = {});

}  // namespace longjump::ocp
