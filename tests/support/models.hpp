#pragma once
// The four models of the paper (two athletes x two variants), built once per test binary,
// and random states for property tests.
#include <Eigen/Core>
#include <ostream>
#include <random>
#include <string>

#include "common/paths.hpp"
#include "model/model.hpp"

namespace longjump::test {

inline Subject subject(const std::string& name) {
  return loadSubject(resolveSubjectFile(name, defaultProjectRoot()));
}

inline const Model& model(const std::string& subjectName, Variant variant) {
  static const Model na3 = Model::build(subject("nonamputee"), Variant::ThreeD);
  static const Model na2 = Model::build(subject("nonamputee"), Variant::TwoDPlus);
  static const Model a3 = Model::build(subject("amputee"), Variant::ThreeD);
  static const Model a2 = Model::build(subject("amputee"), Variant::TwoDPlus);
  if (subjectName == "nonamputee") return variant == Variant::ThreeD ? na3 : na2;
  return variant == Variant::ThreeD ? a3 : a2;
}

/// A configuration inside the bounds, away from Gimbal singularities: joint angles uniform
/// in the middle half of their ranges, base translations near standing.
inline Eigen::VectorXd randomQ(const Model& m, std::mt19937& rng) {
  Eigen::VectorXd q = m.referenceQ();
  for (int i = 0; i < m.nq(); ++i) {
    const DofInfo& d = m.dofs()[i];
    if (d.kind == DofKind::Translational) {
      q[i] += std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    } else {
      double mid = 0.5 * (d.lower + d.upper), half = 0.25 * (d.upper - d.lower);
      half = std::min(half, 0.6);
      q[i] = std::uniform_real_distribution<double>(mid - half, mid + half)(rng);
    }
  }
  return q;
}

inline Eigen::VectorXd randomVector(int n, double scale, std::mt19937& rng) {
  Eigen::VectorXd v(n);
  std::normal_distribution<double> dist(0.0, scale);
  for (int i = 0; i < n; ++i) v[i] = dist(rng);
  return v;
}

struct ModelCase {
  std::string subject;
  Variant variant;
};
inline std::string caseName(const ModelCase& c) {
  return c.subject + (c.variant == Variant::ThreeD ? "_3d" : "_2dplus");
}
/// Readable test names in CTest instead of a byte dump.
inline void PrintTo(const ModelCase& c, std::ostream* os) { *os << caseName(c); }
inline const ModelCase kAllModels[] = {{"nonamputee", Variant::ThreeD},
                                       {"nonamputee", Variant::TwoDPlus},
                                       {"amputee", Variant::ThreeD},
                                       {"amputee", Variant::TwoDPlus}};

}  // namespace longjump::test
