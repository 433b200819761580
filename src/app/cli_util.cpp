#include "app/cli_util.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <thread>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/paths.hpp"
#include "common/shell.hpp"
#include "io/table.hpp"

namespace longjump::app {

namespace fs = std::filesystem;

std::string runPlot(const fs::path& root, const std::string& script,
                    const std::vector<std::string>& args, bool* drawn, bool quiet) {
  *drawn = false;
  const fs::path py = "/usr/bin/python3";
  fs::path file = defaultProjectRoot() / "scripts" / script;
  if (!fs::exists(file)) file = root / "scripts" / script;
  if (!fs::exists(py)) return "figure not drawn: /usr/bin/python3 not found";
  if (!fs::exists(file)) return "figure not drawn: " + file.string() + " not found";
  std::string cmd = shellQuote(py.string()) + " " + shellQuote(file.string());
  for (const auto& a : args) cmd += " " + shellQuote(a);
  cmd += quiet ? " > /dev/null 2>&1" : " 1>&2";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) return "figure not drawn: " + script + " failed (exit " + std::to_string(rc) + ")";
  *drawn = true;
  return "";
}

std::pair<double, double> parseTimeWindow(const std::string& text, const std::string& option) {
  const auto colon = text.find(':');
  const std::optional<double> a = parseNumber(text.substr(0, colon));
  std::optional<double> b;
  if (colon != std::string::npos) b = parseNumber(text.substr(colon + 1));
  if (!a || !b || !(*b > *a))
    throw InputError("", option,
                     "expected FIRST:LAST in seconds with LAST > FIRST, got '" + text + "'");
  return {*a, *b};
}

int maxThreads() { return 4 * std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

const std::map<std::string, ocp::HessianApproximation>& hessianNames() {
  static const std::map<std::string, ocp::HessianApproximation> names = {
      {"block-bfgs", ocp::HessianApproximation::BlockBfgs},
      {"limited-memory", ocp::HessianApproximation::LimitedMemory}};
  return names;
}

const std::map<std::string, ocp::SensitivityMethod>& sensitivityNames() {
  static const std::map<std::string, ocp::SensitivityMethod> names = {
      {"staggered", ocp::SensitivityMethod::Staggered},
      {"simultaneous", ocp::SensitivityMethod::Simultaneous}};
  return names;
}

CLI::Validator realRange(double lo, double hi, bool openBelow) {
  char text[96];
  std::snprintf(text, sizeof text, "%s%g, %g]", openBelow ? "in (" : "in [", lo, hi);
  const std::string range = text;
  return CLI::Validator(
      [=](std::string& input) -> std::string {
        const std::optional<double> v = parseNumber(input);
        if (!v) return "expected a number, got '" + input + "'";
        if (!(openBelow ? *v > lo : *v >= lo) || !(*v <= hi))
          return "expected a value " + range + ", got " + input;
        return "";
      },
      range);
}

std::shared_ptr<SolverCliOptions> addSolverOptions(CLI::App& cmd, unsigned which,
                                                   const SolverCliOptions& defaults) {
  auto o = std::make_shared<SolverCliOptions>(defaults);
  if (which & kThreads)
    cmd.add_option("--threads", o->threads, "threads for the shooting intervals")
        ->check(CLI::Range(1, maxThreads()))
        ->capture_default_str();
  if (which & kHessian)
    addNamedOption(cmd, "--hessian", o->hessian, hessianNames(), "Hessian approximation");
  if (which & kSensitivity)
    addNamedOption(cmd, "--sensitivity", o->sensitivity, sensitivityNames(),
                   "CVODES sensitivity method");
  if (which & kMaxIterations)
    cmd.add_option("--max-iter", o->maxIterations, "Ipopt iteration limit")
        ->check(CLI::Range(0, 100000))
        ->capture_default_str();
  if (which & kTolerance)
    cmd.add_option("--tol", o->tolerance, "Ipopt tolerance (scaled NLP)")
        ->check(positiveUpTo(1.0))
        ->capture_default_str();
  if (which & kRtol)
    cmd.add_option("--rtol", o->rtol,
                   "CVODES relative (and, times the typical values, absolute) tolerance")
        ->check(positiveUpTo(1e-2));
  return o;
}

void checkOutputFolder(const fs::path& dir, const std::string& option) {
  std::error_code ec;
  fs::path existing = fs::absolute(dir, ec);
  while (!existing.empty() && !fs::exists(existing, ec) && existing.has_parent_path() &&
         existing.parent_path() != existing)
    existing = existing.parent_path();
  if (fs::exists(existing, ec) && !fs::is_directory(existing, ec))
    throw InputError(dir.string(), option,
                     existing == fs::absolute(dir, ec)
                         ? "is a file, expected a folder"
                         : existing.string() + " is a file, so the folder cannot be created");
}

void checkOutputFile(const fs::path& file, const std::string& option) {
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw InputError(file.string(), option, "is a folder, expected a file name");
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec))
    throw InputError(file.string(), option, "the folder " + folder.string() + " does not exist");
}

void writeJsonFile(const fs::path& file, const nlohmann::json& j) {
  writeFileAtomically(file, j.dump(2) + "\n");
}

void createOutputFolder(const fs::path& dir, const std::string& option) {
  std::error_code ec;
  if (dir.empty() || fs::is_directory(dir, ec)) return;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir.string(), option,
                     "cannot create the output folder" + (ec ? ": " + ec.message() : ""));
}

}  // namespace longjump::app
