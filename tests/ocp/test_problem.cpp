// Problem validation messages, names, iterate files and initial guesses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "ocp/examples.hpp"
#include "ocp/problems.hpp"
#include "ocp/transcription.hpp"

namespace longjump::ocp {
namespace {

using ::testing::HasSubstr;

std::string validationError(const Problem& p) {
  try {
    validate(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Validation, NamesInfeasibleBounds) {
  Example ex = makeExample("double-integrator");
  ex.problem.phases[0].stateBounds = Bounds::between(testing::v({0, 2}), testing::v({1, 1}));
  EXPECT_EQ(validationError(ex.problem),
            "phase 0 (move): stateBounds: lower > upper for v (2 > 1)");
  ex = makeExample("min-time");
  ex.problem.phases[0].duration = {3, 2, 1};
  EXPECT_THAT(validationError(ex.problem), HasSubstr("duration: lower > upper (3 > 2)"));
  ex = makeExample("bouncing-ball");
  ex.problem.parameters.push_back({"k", 2.0, 1.0, 1.0});
  EXPECT_THAT(validationError(ex.problem),
              HasSubstr("parameter 0 (k): bounds: lower > upper (2 > 1)"));
}

TEST(Validation, SizeMismatchesSayExpectedAndGot) {
  Example ex = makeExample("double-integrator");
  ex.problem.phases[0].stateScale = testing::v({1, 2, 3});
  EXPECT_EQ(validationError(ex.problem), "phase 0 (move): stateScale: expected 2, got 3");
  ex = makeExample("double-integrator");
  ex.problem.phases[0].controlBounds.lower = testing::v({0, 0});
  EXPECT_EQ(validationError(ex.problem), "phase 0 (move): controlBounds: lower: expected 1, got 2");
  ex = makeExample("bouncing-ball");
  ex.problem.transitions[0].map =
      std::make_shared<LambdaTransition>(3, 4, 0, [](VectorIn, VectorIn, VectorOut) {});
  EXPECT_THAT(validationError(ex.problem), HasSubstr("map numStatesIn(): expected 4, got 3"));
  ex = makeExample("bouncing-ball");
  ex.problem.pointConstraints[0].nodes = {{0, 11}};
  EXPECT_THAT(validationError(ex.problem), HasSubstr("node 11 out of range"));
  ex = makeExample("bouncing-ball");
  ex.problem.mayerTerms[0].nodes = {{2, 0}};
  EXPECT_THAT(validationError(ex.problem), HasSubstr("phase 2 out of range"));
  Problem sink = testing::kitchenSink(testing::JacobianKind::Analytic);
  sink.phases[0].parameterMap.clear();
  EXPECT_THAT(validationError(sink), HasSubstr("uses 1 parameters but the problem has 3"));
  EXPECT_EQ(validationError(testing::kitchenSink(testing::JacobianKind::Analytic)), "");
}

TEST(Validation, SolverAndTranscriptionThrowInputErrors) {
  Example ex = makeExample("double-integrator");
  ex.problem.phases[0].numIntervals = 0;
  EXPECT_THROW(MultipleShooting nlp(ex.problem), InputError);
  Example good = makeExample("double-integrator");
  MultipleShooting nlp(good.problem);
  Iterate it = good.guess;
  it.phases[0].states = Eigen::MatrixXd::Zero(2, 5);
  try {
    nlp.pack(it);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "iterate: phase 0 (move): state columns (nodes): expected 21, got 5");
  }
  EXPECT_THROW(makeExample("no-such-example"), InputError);
}

TEST(Names, VariablesAndConstraintsAreNamedByPhaseNodeAndComponent) {
  Problem p = testing::kitchenSink(testing::JacobianKind::Analytic);
  MultipleShooting nlp(p);
  std::vector<std::string> vars, cons;
  for (int j = 0; j < nlp.numVariables(); ++j) vars.push_back(nlp.variableName(j));
  for (int i = 0; i < nlp.numConstraints(); ++i) cons.push_back(nlp.constraintName(i));
  EXPECT_THAT(vars, ::testing::Contains("phase 0 (first), duration"));
  EXPECT_THAT(vars, ::testing::Contains("phase 1 (second), node 3, state w"));
  EXPECT_THAT(vars, ::testing::Contains("phase 1 (second), node 3, control f"));
  EXPECT_THAT(vars, ::testing::Contains("parameter k"));
  EXPECT_THAT(cons, ::testing::Contains("phase 0 (first), interval 3, defect x2"));
  EXPECT_THAT(cons, ::testing::Contains("phase 0 (first), node 4, path constraint 'timed' [g1]"));
  EXPECT_THAT(cons, ::testing::Contains(
                        "transition 0 'impact' (phase 0 (first) -> phase 1 (second)), state y"));
  EXPECT_THAT(cons, ::testing::Contains("point constraint 'link' [0]"));
  // Bounds and scales land where they belong.
  EXPECT_EQ(nlp.variableScale()[0], 0.5);
  EXPECT_EQ(nlp.variableLower()[0], 0.2);
}

TEST(Iterates, JsonRoundTripAndInterpolationOntoAnotherGrid) {
  Problem p = testing::kitchenSink(testing::JacobianKind::Analytic);
  Iterate it = testing::kitchenSinkPoint(p);
  it.constraintMultipliers = Eigen::VectorXd::LinSpaced(5, 0, 1);
  const auto file = std::filesystem::path(LONGJUMP_TEST_BINARY_DIR) / "ocp_roundtrip.json";
  saveIterate(file, p, it, {{"note", "test"}});
  Iterate back = loadIterate(file, p);
  for (size_t i = 0; i < it.phases.size(); ++i) {
    EXPECT_EQ(back.phases[i].states, it.phases[i].states);
    EXPECT_EQ(back.phases[i].controls, it.phases[i].controls);
    EXPECT_EQ(back.phases[i].duration, it.phases[i].duration);
  }
  EXPECT_EQ(back.parameters, it.parameters);
  EXPECT_EQ(back.constraintMultipliers, it.constraintMultipliers);
  // Same file into a finer grid: states interpolated linearly in relative time.
  Problem fine = p;
  fine.phases[0].numIntervals = 8;
  Iterate f = loadIterate(file, fine);
  EXPECT_EQ(f.phases[0].states.cols(), 9);
  EXPECT_TRUE(f.phases[0].states.col(2).isApprox(it.phases[0].states.col(1)));
  EXPECT_TRUE(f.phases[0].states.col(1).isApprox(
      0.5 * (it.phases[0].states.col(0) + it.phases[0].states.col(1))));
  EXPECT_EQ(f.constraintMultipliers.size(), 0);
  // A problem with another state name is rejected with the name.
  Problem renamed = p;
  renamed.phases[1].stateNames = {"y", "omega"};
  try {
    loadIterate(file, renamed);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no entry named omega"));
  }
}

TEST(Guesses, FromTrajectoriesAndBySimulation) {
  Example ex = makeExample("double-integrator", 4);
  PhaseTrajectory tr;
  tr.times = testing::v({0, 1});
  tr.states = Eigen::MatrixXd(2, 2);
  tr.states << 0, 1, 0, 0;
  tr.controls = Eigen::MatrixXd(1, 2);
  tr.controls << 6, -6;
  Iterate g = guessFromTrajectories(ex.problem, {tr}, {1.0}, Eigen::VectorXd());
  EXPECT_NEAR(g.phases[0].states(0, 1), 0.25, 1e-15);
  EXPECT_NEAR(g.phases[0].controls(0, 2), 0.0, 1e-15);
  // Forward simulation with the analytic optimal control reaches (1, 0).
  MultipleShooting nlp(ex.problem);
  Eigen::MatrixXd u(1, 5);
  for (int k = 0; k <= 4; ++k) u(0, k) = 6 - 12 * (k / 4.0);
  Iterate s = nlp.simulate(testing::v({0, 0}), {u}, {1.0}, Eigen::VectorXd());
  EXPECT_NEAR(s.phases[0].states(0, 4), 1.0, 1e-7);
  EXPECT_NEAR(s.phases[0].states(1, 4), 0.0, 1e-7);
  EXPECT_NEAR(s.phases[0].states(1, 2), 1.5, 1e-7);
}

}  // namespace
}  // namespace longjump::ocp
