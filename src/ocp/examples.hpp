#pragma once
// Textbook optimal control problems with known optima, used by the tests and by
// `longjump example NAME`. Each is built only from the engine's public interfaces, so they are
// also the shortest worked examples of composing a problem.
#include <functional>
#include <string>
#include <vector>

#include "ocp/iterate.hpp"
#include "ocp/problem.hpp"

namespace longjump::ocp {

struct Example {
  std::string name;
  std::string description;
  Problem problem;
  Iterate guess;
  double knownOptimum = 0;    ///< of the continuous problem
  std::string optimumSource;  ///< where the number comes from
  /// Optimum of the discretised NLP if known exactly (equal to knownOptimum when the
  /// discretisation represents the analytic solution exactly).
  double discreteOptimum = 0;
  /// Extra solution check: name and function (e.g. max |u - u*| at the nodes).
  std::string errorName;
  std::function<double(const Iterate&)> error;
};

/// "double-integrator", "bryson-denham", "min-time", "bouncing-ball", plus variants used in
/// tests ("double-integrator-pwc", "double-integrator-lsq").
std::vector<std::string> exampleNames();
/// intervals <= 0: the example's default. Throws InputError for an unknown name (listing them).
Example makeExample(const std::string& name, int intervals = 0);

}  // namespace longjump::ocp
