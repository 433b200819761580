#include "common/toml_reader.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/read_file.hpp"

namespace longjump {

namespace {
std::string formatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const char* tomlTypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

namespace {

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<double> asNumber(const toml::node& n) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

// "" when `v` is an acceptable input number, else what is wrong with it.
std::string numberProblem(double v) {
  if (!std::isfinite(v)) return "expected a finite number, got " + formatNumber(v);
  if (std::fabs(v) > kMaxInputMagnitude)
    return "expected a number of physical size (|x| <= " + formatNumber(kMaxInputMagnitude) +
           "), got " + formatNumber(v);
  return "";
}

[[noreturn]] void throwSyntaxError(const std::string& source, const toml::parse_error& e) {
  const auto& b = e.source().begin;
  throw InputError(source, "",
                   "TOML syntax error at line " + std::to_string(b.line) + ", column " +
                       std::to_string(b.column) + ": " + std::string(e.description()));
}
}  // namespace

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  // Close in edit distance, or one a prefix of the other ("mass" for "mass_kg").
  std::string best;
  size_t bestDistance = std::max<size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    size_t d = editDistance(word, c);
    bool prefix = word.size() >= 3 && (c.rfind(word, 0) == 0 || word.rfind(c, 0) == 0);
    if (prefix) d = std::min<size_t>(d, 1);
    if (d < bestDistance) {
      bestDistance = d;
      best = c;
    }
  }
  return best;
}

TomlTable::TomlTable(std::shared_ptr<const toml::table> root, const toml::table* table,
                     std::string source, std::string prefix)
    : root_(std::move(root)),
      table_(table),
      source_(std::move(source)),
      prefix_(std::move(prefix)) {}

TomlTable::TomlTable(const TomlTable&) = default;
TomlTable& TomlTable::operator=(const TomlTable&) = default;
TomlTable::~TomlTable() = default;

TomlTable TomlTable::parseString(std::string_view text, const std::string& source) {
  try {
    auto root = std::make_shared<const toml::table>(toml::parse(text, source));
    return TomlTable(root, root.get(), source, "");
  } catch (const toml::parse_error& e) {
    throwSyntaxError(source, e);
  }
}

TomlTable TomlTable::read(const std::filesystem::path& file) {
  // Read through readFileText (not toml::parse_file): it refuses directories, devices and
  // oversized files before reading, and names the path in every failure.
  return parseString(readFileText(file, "a TOML file"), file.string());
}

std::string TomlTable::keyPath(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

bool TomlTable::has(const std::string& key) const {
  asked_.insert(key);
  return table_->contains(key);
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : *table_) out.emplace_back(k.str());
  return out;
}

void TomlTable::fail(const std::string& key, const std::string& message) const {
  throw InputError(source_, keyPath(key), message);
}

const toml::node* TomlTable::find(const std::string& key) const {
  asked_.insert(key);
  const toml::node* n = table_->get(key);
  if (n) read_.insert(key);
  return n;
}

const toml::node& TomlTable::require(const std::string& key) const {
  const toml::node* n = find(key);
  if (!n) fail(key, "missing (required)");
  return *n;
}

std::string TomlTable::typeOf(const std::string& key) const {
  switch (require(key).type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::array:
      return "array";
    case toml::node_type::table:
      return "table";
    default:
      return "other";
  }
}

double TomlTable::number(const std::string& key) const {
  const toml::node& n = require(key);
  auto v = asNumber(n);
  if (!v) fail(key, std::string("expected a number, got ") + tomlTypeName(n));
  if (const std::string problem = numberProblem(*v); !problem.empty()) fail(key, problem);
  return *v;
}

std::optional<double> TomlTable::optionalNumber(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return number(key);
}

double TomlTable::numberOr(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

double TomlTable::numberInRange(const std::string& key, double lo, double hi,
                                const std::string& expected) const {
  double v = number(key);
  if (v < lo || v > hi) fail(key, "expected " + expected + ", got " + formatNumber(v));
  return v;
}

double TomlTable::positive(const std::string& key) const {
  double v = number(key);
  if (!(v > 0)) fail(key, "expected a positive number, got " + formatNumber(v));
  return v;
}

bool TomlTable::boolean(const std::string& key) const {
  const toml::node& n = require(key);
  if (auto b = n.as_boolean()) return b->get();
  fail(key, std::string("expected true or false, got ") + tomlTypeName(n));
}

std::optional<bool> TomlTable::optionalBoolean(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return boolean(key);
}

std::string TomlTable::string(const std::string& key) const {
  const toml::node& n = require(key);
  if (auto s = n.as_string()) return s->get();
  fail(key, std::string("expected a string, got ") + tomlTypeName(n));
}

std::optional<std::string> TomlTable::optionalString(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return string(key);
}

std::string TomlTable::choice(const std::string& key,
                              const std::vector<std::string>& allowed) const {
  std::string v = string(key);
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  fail(key, "expected one of " + list + ", got \"" + v + "\"");
}

std::vector<double> TomlTable::numbers(const std::string& key) const {
  const toml::node& n = require(key);
  const toml::array* a = n.as_array();
  if (!a) fail(key, std::string("expected an array of numbers, got ") + tomlTypeName(n));
  std::vector<double> out;
  for (size_t i = 0; i < a->size(); ++i) {
    auto v = asNumber(*a->get(i));
    if (!v)
      fail(key, "expected an array of finite numbers, element " + std::to_string(i) + " is " +
                    tomlTypeName(*a->get(i)));
    if (const std::string problem = numberProblem(*v); !problem.empty())
      fail(key, "element " + std::to_string(i) + ": " + problem);
    out.push_back(*v);
  }
  return out;
}

std::vector<std::string> TomlTable::strings(const std::string& key) const {
  const toml::node& n = require(key);
  const toml::array* a = n.as_array();
  if (!a) fail(key, std::string("expected an array of strings, got ") + tomlTypeName(n));
  std::vector<std::string> out;
  for (size_t i = 0; i < a->size(); ++i) {
    auto s = a->get(i)->as_string();
    if (!s)
      fail(key, "expected an array of strings, element " + std::to_string(i) + " is " +
                    tomlTypeName(*a->get(i)));
    out.push_back(s->get());
  }
  return out;
}

Eigen::Vector3d TomlTable::vector3(const std::string& key) const {
  std::vector<double> v = numbers(key);
  if (v.size() != 3) fail(key, "expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

TomlTable TomlTable::table(const std::string& key) const {
  const toml::node& n = require(key);
  const toml::table* t = n.as_table();
  if (!t) fail(key, std::string("expected a table, got ") + tomlTypeName(n));
  return TomlTable(root_, t, source_, keyPath(key));
}

std::optional<TomlTable> TomlTable::optionalTable(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return table(key);
}

std::vector<TomlTable> TomlTable::tables(const std::string& key) const {
  const toml::node& n = require(key);
  const toml::array* a = n.as_array();
  if (!a) fail(key, std::string("expected an array of tables, got ") + tomlTypeName(n));
  std::vector<TomlTable> out;
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    if (!t) fail(key, "element " + std::to_string(i) + " is not a table");
    out.push_back(TomlTable(root_, t, source_, keyPath(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

void TomlTable::rejectUnknownKeys() const {
  // Suggestions come from every key an accessor asked for, present or not: that is the
  // schema of whoever read this table.
  std::vector<std::string> known(asked_.begin(), asked_.end());
  for (const auto& [k, v] : *table_) {
    std::string key(k.str());
    if (read_.count(key)) continue;
    std::string suggestion = closestMatch(key, known);
    fail(key, "unknown key" +
                  (suggestion.empty() ? std::string() : " (did you mean \"" + suggestion + "\"?)"));
  }
}

std::string formatToml(const toml::table& table, const std::vector<std::string>& comments) {
  std::ostringstream out;
  for (const auto& c : comments) {
    std::istringstream lines(c);
    std::string line;
    bool any = false;
    while (std::getline(lines, line)) {
      // Control characters are not allowed in TOML comments.
      for (char& ch : line)
        if ((static_cast<unsigned char>(ch) < 0x20 && ch != '\t') || ch == 0x7f) ch = ' ';
      out << "#" << (line.empty() ? "" : " ") << line << "\n";
      any = true;
    }
    if (!any) out << "#\n";
  }
  // Basic strings only ("..." with escapes): toml++ 3.3 writes a key with a newline as a
  // literal string, which no TOML parser reads back.
  out << toml::toml_formatter(table, toml::format_flags::allow_unicode_strings) << "\n";
  return out.str();
}

void writeTomlFile(const std::filesystem::path& file, const toml::table& table,
                   const std::vector<std::string>& comments) {
  writeFileAtomically(file, formatToml(table, comments));
}

}  // namespace longjump
