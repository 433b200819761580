#pragma once
// Shared set-up of the muscle tests: subjects and muscle sets built from the project's own
// data (subjects/, musclemodels/), models built once per test binary.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/paths.hpp"
#include "model/model.hpp"
#include "model/subject.hpp"
#include "muscle/muscle_set.hpp"

namespace longjump::test_muscle {

inline std::filesystem::path root() { return defaultProjectRoot(); }
inline std::filesystem::path musclemodels() { return root() / "musclemodels"; }

inline const Subject& subject(const std::string& name) {
  static std::map<std::string, Subject> cache;
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache.emplace(name, loadSubject(root() / "subjects" / (name + ".toml"))).first;
  return it->second;
}

inline const Model& model(const std::string& name, Variant v) {
  static std::map<std::pair<std::string, int>, Model> cache;
  const auto key = std::make_pair(name, static_cast<int>(v));
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, Model::build(subject(name), v)).first;
  return it->second;
}

/// The reference athlete of SOURCES.md: young male, 69 kg, 1.732 m.
inline Subject referenceSubject() {
  Subject s;
  s.name = "reference";
  s.sex = Sex::Male;
  s.age_years = 21;
  s.mass_kg = 69;
  s.height_m = 1.732;
  return s;
}

/// Every coordinate with a rule in defaults.toml.
inline std::vector<std::string> allRuleCoordinates() {
  std::vector<std::string> out;
  for (const auto& r : muscle::DefaultRules::load(musclemodels()).rules)
    out.push_back(r.coordinate);
  return out;
}

/// The factory of the derivative battery: every muscle of both athletes (3d covers the
/// 2d+ coordinates), defaults applied, no fitted files.
inline std::vector<std::pair<std::string, muscle::MuscleSet>> everyAthleteSet() {
  std::vector<std::pair<std::string, muscle::MuscleSet>> out;
  for (const char* name : {"nonamputee", "amputee"})
    out.emplace_back(name, muscle::MuscleSet::forModel(model(name, Variant::ThreeD), root(),
                                                       /*applyFit=*/false));
  return out;
}

}  // namespace longjump::test_muscle
