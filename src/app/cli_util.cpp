#include "app/cli_util.hpp"

#include <cstdlib>
#include <optional>

#include "common/error.hpp"
#include "common/paths.hpp"
#include "io/table.hpp"

namespace longjump::app {

namespace fs = std::filesystem;

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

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

}  // namespace longjump::app
