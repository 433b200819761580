// The one Ipopt adapter (ocp/nlp.hpp): the status words and the converged predicate that the
// OCP solver and the muscle fit share, on NLPs small enough to know their answer.
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.hpp"
#include "ocp/nlp.hpp"

namespace longjump::ocp {
namespace {

// min (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0 + x1 <= c,  -10 <= x <= 10; c = 1 has the optimum
// (0, 1); x0^2 + x1^2 <= c with c < 0 is infeasible.
class SmallNlp final : public Nlp {
 public:
  explicit SmallNlp(double c, bool quadratic = false) : c_(c), quadratic_(quadratic) {}
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  int numJacobianNonZeros() const override { return 2; }
  void getBounds(double* xl, double* xu, double* gl, double* gu) const override {
    xl[0] = xl[1] = -10;
    xu[0] = xu[1] = 10;
    gl[0] = -std::numeric_limits<double>::infinity();
    gu[0] = c_;
  }
  void getStart(double* x) const override { x[0] = x[1] = 3; }
  bool calcObjective(const double* x, double& f) override {
    f = (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
    return true;
  }
  bool calcGradient(const double* x, double* g) override {
    g[0] = 2 * (x[0] - 1);
    g[1] = 2 * (x[1] - 2);
    return true;
  }
  bool calcConstraints(const double* x, double* g) override {
    g[0] = quadratic_ ? x[0] * x[0] + x[1] * x[1] : x[0] + x[1];
    return true;
  }
  void getJacobianStructure(int* rows, int* cols) const override {
    rows[0] = rows[1] = 0;
    cols[0] = 0;
    cols[1] = 1;
  }
  bool calcJacobian(const double* x, double* v) override {
    v[0] = quadratic_ ? 2 * x[0] : 1;
    v[1] = quadratic_ ? 2 * x[1] : 1;
    return true;
  }
  bool onIteration(const IterationInfo& info) override {
    lastIteration = info.iteration;
    return info.iteration < stopAfter;
  }
  int lastIteration = -1;
  int stopAfter = 1000;

 private:
  double c_;
  bool quadratic_;
};

IpoptOptions quietOptions() {
  IpoptOptions o;
  o.integers["print_level"] = 0;
  o.strings["sb"] = "yes";
  o.strings["hessian_approximation"] = "limited-memory";
  return o;
}

TEST(IpoptAdapter, SolvedInIpoptsWords) {
  SmallNlp nlp(1.0);
  const NlpResult r = solveWithIpopt(nlp, quietOptions());
  EXPECT_EQ(r.status, "Solve_Succeeded");
  EXPECT_EQ(r.kind, SolveStatus::Solved);
  EXPECT_TRUE(r.converged);
  ASSERT_TRUE(r.finalized);
  EXPECT_NEAR(r.x[0], 0.0, 1e-7);
  EXPECT_NEAR(r.x[1], 1.0, 1e-7);
  EXPECT_NEAR(r.objective, 2.0, 1e-7);
  EXPECT_NEAR(r.constraintMultipliers[0], 2.0, 1e-6);  // df/dc at the optimum
  EXPECT_EQ(r.iterations, nlp.lastIteration);
}

TEST(IpoptAdapter, IterationLimitIsNotConverged) {
  SmallNlp nlp(1.0);
  IpoptOptions o = quietOptions();
  o.integers["max_iter"] = 1;
  const NlpResult r = solveWithIpopt(nlp, o);
  EXPECT_EQ(r.status, "Maximum_Iterations_Exceeded");
  EXPECT_EQ(r.kind, SolveStatus::MaxIterations);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 1);
}

TEST(IpoptAdapter, InfeasibleProblemIsNotConverged) {
  SmallNlp nlp(-1.0, true);
  const NlpResult r = solveWithIpopt(nlp, quietOptions());
  EXPECT_EQ(r.status, "Infeasible_Problem_Detected");
  EXPECT_EQ(r.kind, SolveStatus::Infeasible);
  EXPECT_FALSE(r.converged);
}

TEST(IpoptAdapter, StopFromTheCallbackIsAUserStop) {
  SmallNlp nlp(1.0);
  nlp.stopAfter = 2;
  const NlpResult r = solveWithIpopt(nlp, quietOptions());
  EXPECT_EQ(r.status, "User_Requested_Stop");
  EXPECT_EQ(r.kind, SolveStatus::Interrupted);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(nlp.lastIteration, 2);
}

TEST(IpoptAdapter, RejectedOptionIsAnInputErrorNamingIt) {
  SmallNlp nlp(1.0);
  IpoptOptions o = quietOptions();
  o.source = "fit of test";
  o.strings["hessian_approximation"] = "sometimes";
  try {
    solveWithIpopt(nlp, o);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fit of test"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hessian_approximation"), std::string::npos) << e.what();
  }
}

TEST(IpoptAdapter, AnIntegerForARealOptionIsThatNumber) {
  // TOML and --set read "barrier_tol_factor = 1000" as an integer; Ipopt's option is real.
  SmallNlp nlp(1.0);
  IpoptOptions o = quietOptions();
  o.integers["barrier_tol_factor"] = 1000;
  o.integers["obj_scaling_factor"] = 2;
  const NlpResult r = solveWithIpopt(nlp, o);
  EXPECT_EQ(r.status, "Solve_Succeeded");
  EXPECT_NEAR(r.objective, 2.0, 1e-7);
  // An integer is still no string.
  o.integers["hessian_approximation"] = 1;
  EXPECT_THROW(solveWithIpopt(nlp, o), InputError);
}

TEST(IpoptAdapter, ConvergedMeansSolvedOrAcceptable) {
  for (SolveStatus s :
       {SolveStatus::Solved, SolveStatus::SolvedToAcceptableLevel, SolveStatus::SolvedAtStall})
    EXPECT_TRUE(isConverged(s)) << toString(s);
  for (SolveStatus s : {SolveStatus::MaxIterations, SolveStatus::MaxTime, SolveStatus::Infeasible,
                        SolveStatus::Interrupted, SolveStatus::StepFailure,
                        SolveStatus::EvaluationError, SolveStatus::Failed})
    EXPECT_FALSE(isConverged(s)) << toString(s);
}

}  // namespace
}  // namespace longjump::ocp
