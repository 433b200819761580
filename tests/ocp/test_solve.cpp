// Solves the textbook problems and compares with their analytic optima; thread-count
// independence of whole solves; robustness (integration failures, iteration limits, infeasible
// problems, interrupts) and checkpoint/warm start.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <tuple>

#include "common/error.hpp"
#include "ocp/examples.hpp"
#include "ocp/problems.hpp"
#include "ocp/solver.hpp"

namespace longjump::ocp {
namespace {

SolverOptions quiet(HessianApproximation h = HessianApproximation::BlockBfgs) {
  SolverOptions o = SolverOptions::quiet();
  o.hessian = h;
  o.tolerance = 1e-9;
  o.maxIterations = 300;
  return o;
}

std::filesystem::path tempFile(const std::string& name) {
  return std::filesystem::path(LONGJUMP_TEST_BINARY_DIR) / ("ocp_" + name);
}

struct OptimumCase {
  const char* example;
  HessianApproximation hessian;
  double tolerance;  ///< relative, on the objective
  BlockUpdate update = BlockUpdate::Bfgs;
};

const char* hessianName(const OptimumCase& c) {
  if (c.hessian == HessianApproximation::LimitedMemory) return "limited-memory";
  return c.update == BlockUpdate::None              ? "gauss-newton"
         : c.update == BlockUpdate::GaussNewtonBfgs ? "gauss-newton-bfgs"
                                                    : "block-bfgs";
}

class KnownOptimum : public ::testing::TestWithParam<OptimumCase> {};

// Tolerances: the discretisations are exact (see examples.cpp), so what remains is the
// integration error of the quadratures and states (rtol 1e-9) and Ipopt's tolerance.
TEST_P(KnownOptimum, MatchesAnalyticValue) {
  const OptimumCase c = GetParam();
  Example ex = makeExample(c.example);
  SolverOptions o = quiet(c.hessian);
  o.blockUpdate = c.update;
  Solver solver(ex.problem, o);
  SolveResult r = solver.solve(ex.guess);
  ASSERT_TRUE(r.success()) << toString(r.status) << " " << r.statusText;
  // Ipopt's own words, the same as the muscle fit's (ocp/nlp.hpp).
  EXPECT_TRUE(r.statusText == "Solve_Succeeded" || r.statusText == "Solved_To_Acceptable_Level")
      << r.statusText;
  const double expected = std::isnan(ex.discreteOptimum) ? ex.knownOptimum : ex.discreteOptimum;
  EXPECT_NEAR(r.objective, expected, c.tolerance * std::abs(expected)) << ex.name;
  EXPECT_LT(r.primalInfeasibility, 1e-7);
  ASSERT_TRUE(ex.error);
  // Solution checks: controls within 1e-3 of the analytic control at the nodes (the control is
  // less well determined than the objective), the optimal time to 1e-6, the launch angle to
  // 0.01 degree.
  const double err = ex.error(r.iterate);
  const double bound = ex.errorName == "max_control_error" ? 1e-3
                       : ex.errorName == "duration_error"  ? 1e-6
                                                           : 1e-2;
  EXPECT_LT(err, bound) << ex.name << " " << ex.errorName;
  // The breakdown sums to the objective.
  double sum = 0;
  for (const auto& t : r.breakdown) sum += t.contribution();
  EXPECT_NEAR(sum, r.objective, 1e-9 * std::max(1.0, std::abs(r.objective)));
  std::printf("[ iterations ] %-22s %-14s %3d iterations, objective %.10g (known %.10g)\n",
              ex.name.c_str(), hessianName(c), r.iterations, r.objective, expected);
}

INSTANTIATE_TEST_SUITE_P(
    Textbook, KnownOptimum,
    ::testing::Values(OptimumCase{"double-integrator", HessianApproximation::BlockBfgs, 1e-6},
                      OptimumCase{"double-integrator", HessianApproximation::LimitedMemory, 1e-6},
                      OptimumCase{"double-integrator-pwc", HessianApproximation::BlockBfgs, 1e-6},
                      OptimumCase{"double-integrator-lsq", HessianApproximation::BlockBfgs, 1e-6},
                      OptimumCase{"double-integrator-lsq", HessianApproximation::BlockBfgs, 1e-6,
                                  BlockUpdate::None},
                      OptimumCase{"double-integrator-lsq", HessianApproximation::BlockBfgs, 1e-6,
                                  BlockUpdate::GaussNewtonBfgs},
                      OptimumCase{"bryson-denham", HessianApproximation::BlockBfgs, 1e-6},
                      OptimumCase{"bryson-denham", HessianApproximation::LimitedMemory, 1e-6},
                      OptimumCase{"min-time", HessianApproximation::BlockBfgs, 1e-6},
                      OptimumCase{"min-time", HessianApproximation::LimitedMemory, 1e-6},
                      OptimumCase{"bouncing-ball", HessianApproximation::BlockBfgs, 1e-6},
                      OptimumCase{"bouncing-ball", HessianApproximation::LimitedMemory, 1e-6}),
    [](const auto& info) {
      std::string n = std::string(info.param.example) + "_" + hessianName(info.param);
      for (char& ch : n)
        if (ch == '-') ch = '_';
      return n;
    });

// On a linear system with a least-squares objective the Gauss-Newton blocks are the exact
// Hessian of the Lagrangian (the constraints have no curvature): constrained Gauss-Newton needs
// no curvature to learn and so fewer iterations than the block BFGS, which starts from a scaled
// identity.
TEST(GaussNewton, IsExactOnALinearLeastSquaresProblem) {
  Example ex = makeExample("double-integrator-lsq");
  auto solve = [&](BlockUpdate u) {
    SolverOptions o = quiet();
    o.blockUpdate = u;
    return Solver(ex.problem, o).solve(ex.guess);
  };
  const SolveResult gn = solve(BlockUpdate::None), bfgs = solve(BlockUpdate::Bfgs);
  ASSERT_TRUE(gn.success() && bfgs.success());
  EXPECT_NEAR(gn.objective, bfgs.objective, 1e-7 * std::abs(bfgs.objective));
  EXPECT_LT(gn.iterations, bfgs.iterations);
}

// A nonlinear tracking problem with a large residual: a pendulum, theta'' = -9.81 sin(theta)
// + u, tracks theta_ref = 1.2 sin(2 pi t) over 1 s from rest at 0, with a small control
// weight: the constraints' curvature (sin) is far from negligible, which is what the
// Gauss-Newton variants leave out or learn. Each Hessian approximation changes the steps, never
// the solution: all reach the same optimum.
Problem pendulumTracking() {
  Problem p;
  p.name = "pendulum-tracking";
  Phase ph;
  ph.name = "swing";
  ph.dynamics = std::make_shared<LambdaDynamics>(
      2, 1, 0,
      [](double, VectorIn x, VectorIn u, VectorIn, VectorOut xd) {
        xd[0] = x[1];
        xd[1] = -9.81 * std::sin(x[0]) + u[0];
      },
      [](double, VectorIn x, VectorIn, VectorIn, MatrixOut fx, MatrixOut fu, MatrixOut) {
        fx(0, 1) = 1;
        fx(1, 0) = -9.81 * std::cos(x[0]);
        fu(1, 0) = 1;
      });
  ph.numIntervals = 12;
  ph.controlType = ControlType::PiecewiseLinear;
  ph.duration = {1.0, 1.0, 1.0};
  ph.initialStateBounds = Bounds::fixed(Eigen::Vector2d(0, 0));
  ph.controlScale = Eigen::VectorXd::Constant(1, 10);
  LeastSquaresTerm track;
  track.name = "tracking";
  track.residual = std::make_shared<LambdaNodeFunction>(
      1,
      [](const NodePoint& at, VectorIn x, VectorIn, VectorIn, VectorOut r) {
        r[0] = (x[0] - 1.2 * std::sin(2 * M_PI * at.t)) / 0.05;
      },
      [](const NodePoint&, VectorIn, VectorIn, VectorIn, MatrixOut gx, MatrixOut, MatrixOut) {
        gx(0, 0) = 1 / 0.05;
      });
  for (int k = 0; k <= ph.numIntervals; ++k) track.nodes.push_back(k);
  ph.leastSquaresTerms.push_back(track);
  LeastSquaresTerm effort;
  effort.name = "control";
  effort.weight = 1e-3;
  effort.residual = std::make_shared<LambdaNodeFunction>(
      1, [](const NodePoint&, VectorIn, VectorIn u, VectorIn, VectorOut r) { r[0] = u[0]; },
      [](const NodePoint&, VectorIn, VectorIn, VectorIn, MatrixOut, MatrixOut gu, MatrixOut) {
        gu(0, 0) = 1;
      });
  for (int k = 0; k <= ph.numIntervals; ++k) effort.nodes.push_back(k);
  ph.leastSquaresTerms.push_back(effort);
  p.phases.push_back(ph);
  p.objectiveScale = 10.0;
  return p;
}

TEST(GaussNewton, AllHessianApproximationsReachTheSameTrackingOptimum) {
  const Problem p = pendulumTracking();
  const Iterate guess = linearGuess(p, {Eigen::Vector2d(0, 0)}, {Eigen::Vector2d(0, 0)},
                                    {Eigen::VectorXd::Zero(1)}, {1.0}, Eigen::VectorXd());
  std::map<std::string, SolveResult> r;
  for (auto [name, h, u] :
       {std::tuple{"gauss-newton", HessianApproximation::BlockBfgs, BlockUpdate::None},
        std::tuple{"gauss-newton-bfgs", HessianApproximation::BlockBfgs,
                   BlockUpdate::GaussNewtonBfgs},
        std::tuple{"block-bfgs", HessianApproximation::BlockBfgs, BlockUpdate::Bfgs},
        std::tuple{"limited-memory", HessianApproximation::LimitedMemory, BlockUpdate::Bfgs}}) {
    SolverOptions o = quiet(h);
    o.blockUpdate = u;
    r[name] = Solver(p, o).solve(guess);
    ASSERT_TRUE(r[name].success()) << name << " " << r[name].statusText;
    std::printf("[ iterations ] pendulum-tracking %-18s %3d iterations, objective %.10g\n", name,
                r[name].iterations, r[name].objective);
  }
  // The residual is large: the optimum is far from a perfect track (a check that the problem
  // has the curvature this test is about).
  EXPECT_GT(r["block-bfgs"].objective, 1.0);
  for (const auto& [name, res] : r)
    EXPECT_NEAR(res.objective, r["block-bfgs"].objective, 1e-6 * r["block-bfgs"].objective) << name;
}

// The discrete optimum of the piecewise-constant double integrator converges to the continuous
// one as 12/(1 - 1/N^2).
TEST(KnownOptimum, PiecewiseConstantConvergesAtSecondOrder) {
  for (int N : {4, 10}) {
    Example ex = makeExample("double-integrator-pwc", N);
    SolveResult r = Solver(ex.problem, quiet()).solve(ex.guess);
    ASSERT_TRUE(r.success());
    EXPECT_NEAR(r.objective, 12.0 / (1.0 - 1.0 / (N * N)), 1e-6 * 12);
  }
}

TEST(Threads, SolveIsBitIdenticalForOneAndTwoThreads) {
  Example ex = makeExample("bouncing-ball", 8);
  auto run = [&](int threads) {
    SolverOptions o = quiet();
    o.evaluation.threads = threads;
    return Solver(ex.problem, o).solve(ex.guess);
  };
  SolveResult a = run(1), b = run(2);
  ASSERT_TRUE(a.success());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(0, std::memcmp(&a.objective, &b.objective, sizeof(double)));
  for (size_t i = 0; i < a.iterate.phases.size(); ++i) {
    const auto& pa = a.iterate.phases[i];
    const auto& pb = b.iterate.phases[i];
    EXPECT_EQ(0, std::memcmp(&pa.duration, &pb.duration, sizeof(double)));
    ASSERT_EQ(pa.states.size(), pb.states.size());
    EXPECT_EQ(0,
              std::memcmp(pa.states.data(), pb.states.data(), sizeof(double) * pa.states.size()));
  }
}

// A dynamics that cannot be evaluated where |u| > 7 (the Bryson-Denham optimum has |u| <= 6):
// integration failures inside the iterations are reported to Ipopt as evaluation errors, which
// shortens its steps, and the solve still converges to the optimum.
TEST(Robustness, IntegratorFailuresBecomeEvaluationErrors) {
  Example ex = makeExample("bryson-denham");
  auto fragile = std::make_shared<LambdaDynamics>(
      2, 1, 0,
      [](double, VectorIn x, VectorIn u, VectorIn, VectorOut xd) {
        if (std::abs(u[0]) > 7) throw NumericalError("control out of the model's range");
        xd[0] = x[1];
        xd[1] = u[0];
      },
      [](double, VectorIn, VectorIn, VectorIn, MatrixOut fx, MatrixOut fu, MatrixOut) {
        fx(0, 1) = 1;
        fu(1, 0) = 1;
      });
  ex.problem.phases[0].dynamics = fragile;
  {
    Iterate bad = ex.guess;
    bad.phases[0].controls(0, 5) = 8;
    MultipleShooting nlp(ex.problem);
    double f;
    Eigen::VectorXd g;
    try {
      nlp.calcValues(nlp.pack(bad), f, g);
      ADD_FAILURE() << "no NumericalError";
    } catch (const NumericalError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("phase 0 (arc), interval 4"));
    }
    EXPECT_EQ(nlp.stats().failedEvaluations, 1);
  }
  SolveResult r = Solver(ex.problem, quiet()).solve(ex.guess);
  EXPECT_TRUE(r.success()) << r.statusText;
  EXPECT_NEAR(r.objective, 4.0, 4e-6);
  EXPECT_GT(r.evaluation.failedEvaluations, 0);
  std::printf("[ robustness ] %ld failed evaluations during the solve, %d iterations\n",
              r.evaluation.failedEvaluations, r.iterations);
}

// Too few steps allowed (a setting a user can get wrong) is a NumericalError naming the
// interval and CVODES' flag and message, never a bare runtime_error.
TEST(Robustness, TooManyIntegratorStepsIsANumericalErrorNamingTheInterval) {
  Example ex = makeExample("double-integrator");
  ex.problem.integrator.maxSteps = 1;
  MultipleShooting nlp(ex.problem);
  double f;
  Eigen::VectorXd g;
  try {
    nlp.calcValues(nlp.pack(ex.guess), f, g);
    ADD_FAILURE() << "no NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_THAT(std::string(e.what()),
                ::testing::HasSubstr("interval 0: CVode failed (CV_TOO_MUCH_WORK)"));
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("mxstep"));
  }
}

TEST(Robustness, FailedSolveReturnsAndWritesItsLastIterate) {
  Example ex = makeExample("bryson-denham");
  const auto file = tempFile("maxiter.json");
  std::filesystem::remove(file);
  SolverOptions o = quiet();
  o.maxIterations = 3;
  o.checkpointFile = file;
  SolveResult r = Solver(ex.problem, o).solve(ex.guess);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations);
  EXPECT_EQ(r.statusText, "Maximum_Iterations_Exceeded");
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.iterations, 3);
  ASSERT_TRUE(std::filesystem::exists(file));
  // The written iterate is the returned one and resumes the solve.
  Iterate saved = loadIterate(file, ex.problem);
  EXPECT_TRUE(saved.phases[0].states.isApprox(r.iterate.phases[0].states));
  EXPECT_EQ(saved.constraintMultipliers.size(), r.iterate.constraintMultipliers.size());
  SolveResult resumed = Solver(ex.problem, quiet()).solve(saved);
  SolveResult fresh = Solver(ex.problem, quiet()).solve(ex.guess);
  ASSERT_TRUE(resumed.success());
  EXPECT_NEAR(resumed.objective, 4.0, 4e-6);
  EXPECT_LE(resumed.iterations, fresh.iterations);
  std::printf("[ warm start ] resumed after 3 iterations: %d more (from scratch %d)\n",
              resumed.iterations, fresh.iterations);
}

TEST(Robustness, InfeasibleProblemEndsWithAClearStatus) {
  // |u| <= 1 for one second cannot move 1 m from rest to rest (at most 0.25 m).
  Example ex = makeExample("min-time");
  ex.problem.phases[0].duration = {1.0, 1.0, 1.0};
  ex.problem.mayerTerms.clear();
  ex.problem.phases[0].lagrangeTerms.push_back(
      {"u2", 1.0,
       std::make_shared<LambdaNodeFunction>(1, [](const NodePoint&, VectorIn, VectorIn u, VectorIn,
                                                  VectorOut o) { o[0] = u[0] * u[0]; })});
  ex.guess.phases[0].duration = 1.0;
  SolveResult r = Solver(ex.problem, quiet()).solve(ex.guess);
  EXPECT_FALSE(r.success());
  EXPECT_TRUE(r.status == SolveStatus::Infeasible || r.status == SolveStatus::StepFailure)
      << toString(r.status);
  EXPECT_GT(r.primalInfeasibility, 1e-3);
  EXPECT_EQ(r.iterate.phases[0].states.cols(), 21);
}

TEST(Robustness, InterruptStopsWithTheLastIterate) {
  Example ex = makeExample("bouncing-ball");
  SolverOptions o = quiet();
  o.onIteration = [](const IterationInfo& info) { return info.iteration < 2; };
  SolveResult r = Solver(ex.problem, o).solve(ex.guess);
  EXPECT_EQ(r.status, SolveStatus::Interrupted);
  EXPECT_EQ(r.iterations, 2);
  std::atomic<bool> stop{true};
  o.onIteration = {};
  o.interrupt = &stop;
  r = Solver(ex.problem, o).solve(ex.guess);
  EXPECT_EQ(r.status, SolveStatus::Interrupted);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.iterate.phases.size(), 2u);
}

TEST(Progress, OneLinePerIterationAndASummaryOrNothing) {
  Example ex = makeExample("double-integrator", 6);
  std::ostringstream out;
  SolverOptions o = quiet();
  o.progress = &out;
  SolveResult r = Solver(ex.problem, o).solve(ex.guess);
  const std::string s = out.str();
  EXPECT_NE(s.find(" iter   objective"), std::string::npos);
  EXPECT_NE(s.find("ocp: status solved"), std::string::npos);
  EXPECT_NE(s.find("integration"), std::string::npos);
  EXPECT_NE(s.find("lagrange       control"), std::string::npos);
  int lines = 0;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);)
    if (line.size() > 4 && std::isdigit(static_cast<unsigned char>(line[3]))) ++lines;
  EXPECT_EQ(lines, r.iterations + 1);
  // Silent: nothing on std::cerr.
  std::ostringstream captured;
  auto* old = std::cerr.rdbuf(captured.rdbuf());
  Solver(ex.problem, quiet()).solve(ex.guess);
  std::cerr.rdbuf(old);
  EXPECT_EQ(captured.str(), "");
}

TEST(WarmStart, MultipliersRestartAtTheOptimum) {
  Example ex = makeExample("bryson-denham");
  SolveResult first = Solver(ex.problem, quiet()).solve(ex.guess);
  ASSERT_TRUE(first.success());
  const auto file = tempFile("optimum.json");
  saveIterate(file, ex.problem, first.iterate);
  SolveResult again = Solver(ex.problem, quiet()).solve(loadIterate(file, ex.problem));
  ASSERT_TRUE(again.success());
  // The Hessian approximation starts afresh, so a few iterations are still needed.
  EXPECT_LT(again.iterations, first.iterations / 2);
  EXPECT_NEAR(again.objective, first.objective, 1e-8);
}

}  // namespace
}  // namespace longjump::ocp
