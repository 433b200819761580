#pragma once
// Strictly validated reading of TOML configuration (subjects, experiments, muscle files):
// every value is read through a typed accessor that names the file and the dotted key in
// its error, and rejectUnknownKeys() turns any key nobody read into an error with a
// "did you mean" suggestion (CasADi/Drake style: an unknown option is an error).
// Writing goes through toml++ too (writeTomlFile), so every string is quoted and escaped.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace longjump {

class TomlTable {
 public:
  /// Parses a file / a string; syntax errors become InputError with line and column. A
  /// path that is not a regular file (a directory, /dev/zero) or is larger than
  /// kMaxInputFileBytes is refused before reading (common/read_file.hpp).
  static TomlTable read(const std::filesystem::path& file);
  /// The old name of read() (docs/conventions.md: `read` takes a path, `parse` text), kept
  /// so that branches written before the rename still build.
  static TomlTable parseFile(const std::filesystem::path& file) { return read(file); }
  static TomlTable parseString(std::string_view text, const std::string& source);

  const std::string& source() const { return source_; }
  /// The dotted path of a key in this table, e.g. "prosthesis.upper.mass_kg".
  std::string keyPath(const std::string& key) const;
  bool has(const std::string& key) const;
  std::vector<std::string> keys() const;
  /// The TOML type of a present key: "string", "integer", "float", "boolean", "array",
  /// "table" or "other" (marks the key as read).
  std::string typeOf(const std::string& key) const;

  /// Required; integer or float, finite and at most kMaxInputMagnitude (1e9) in magnitude:
  /// every number of the project's TOML files is a physical value or a count.
  double number(const std::string& key) const;
  std::optional<double> optionalNumber(const std::string& key) const;
  double numberOr(const std::string& key, double fallback) const;
  /// Required number with lo <= value <= hi; `expected` explains the range with its unit.
  double numberInRange(const std::string& key, double lo, double hi,
                       const std::string& expected) const;
  double positive(const std::string& key) const;  ///< > 0
  bool boolean(const std::string& key) const;
  std::optional<bool> optionalBoolean(const std::string& key) const;
  std::string string(const std::string& key) const;
  std::optional<std::string> optionalString(const std::string& key) const;
  /// One of the allowed strings.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) const;
  /// Array of numbers, each checked as number() checks one.
  std::vector<double> numbers(const std::string& key) const;
  std::vector<std::string> strings(const std::string& key) const;
  Eigen::Vector3d vector3(const std::string& key) const;
  TomlTable table(const std::string& key) const;
  std::optional<TomlTable> optionalTable(const std::string& key) const;
  /// Array of tables ([[name]]).
  std::vector<TomlTable> tables(const std::string& key) const;

  /// Throws InputError for the first key that no accessor read (with a suggestion).
  void rejectUnknownKeys() const;

  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  TomlTable(const TomlTable&);
  TomlTable& operator=(const TomlTable&);
  ~TomlTable();

 private:
  TomlTable(std::shared_ptr<const toml::table> root, const toml::table* table, std::string source,
            std::string prefix);
  const toml::node* find(const std::string& key) const;  // marks the key as read
  const toml::node& require(const std::string& key) const;

  std::shared_ptr<const toml::table> root_;  // keeps the parsed document alive
  const toml::table* table_;
  std::string source_;
  std::string prefix_;
  mutable std::set<std::string> read_;   // present and read
  mutable std::set<std::string> asked_;  // asked for, present or not (the implied schema)
};

/// TOML text of `table` formatted by toml++ (every string quoted and escaped, floats in
/// the shortest form that reads back exactly), after `comments` as '#' lines (a comment
/// with newlines becomes several lines).
std::string formatToml(const toml::table& table, const std::vector<std::string>& comments = {});
/// Writes formatToml(table, comments) to `file` through writeFileAtomically.
void writeTomlFile(const std::filesystem::path& file, const toml::table& table,
                   const std::vector<std::string>& comments = {});

/// "a table", "an array", "a string", "an integer", "a number", "a boolean", "a date/time":
/// the type of a TOML value as the error messages say it.
const char* tomlTypeName(const toml::node& node);

/// The closest candidate by edit distance, or "" if none is close.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace longjump
