// `longjump example`: one JSON object with the required fields, the list, and clear errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct CliRun {
  int status;
  std::string out;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(LONGJUMP_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

TEST(ExampleCommand, PrintsOneJsonObjectWithTheRequiredFields) {
  CliRun r = run("example double-integrator --intervals 10 --threads 2 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "double-integrator");
  EXPECT_EQ(j["status"], "solved");
  EXPECT_NEAR(j["objective"].get<double>(), 12.0, 1e-5);
  EXPECT_EQ(j["known_optimum"].get<double>(), 12.0);
  EXPECT_GT(j["iterations"].get<int>(), 0);
  EXPECT_GT(j["seconds"].get<double>(), 0.0);
  EXPECT_EQ(j["intervals"], 10);
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["objective_terms"][0]["name"], "control");
}

TEST(ExampleCommand, ListsTheExamples) {
  CliRun r = run("example --list --json");
  ASSERT_EQ(r.status, 0);
  const auto j = nlohmann::json::parse(r.out);
  std::vector<std::string> names;
  for (const auto& e : j["examples"]) names.push_back(e["name"]);
  EXPECT_THAT(names, ::testing::IsSupersetOf(
                         {"double-integrator", "bryson-denham", "min-time", "bouncing-ball"}));
}

TEST(ExampleCommand, UnknownNameIsAnInputError) {
  const std::string cmd = std::string(LONGJUMP_CLI) + " example nope 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[1024];
  std::string out;
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  EXPECT_EQ(WEXITSTATUS(pclose(p)), 2);
  EXPECT_THAT(out, ::testing::HasSubstr("unknown example 'nope'"));
}

TEST(ExampleCommand, FailedSolveExitsNonZeroAndStillReports) {
  CliRun r = run("example bryson-denham --max-iter 2 --json");
  EXPECT_EQ(r.status, 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "max-iterations");
}

}  // namespace
