// Marker-based inverse kinematics on synthetic markers generated from a known q(t).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.hpp"
#include "common/paths.hpp"
#include "io/ik.hpp"
#include "model/model.hpp"

using namespace longjump;

namespace {

Model buildModel(const std::string& subject, Variant v) {
  return Model::build(loadSubject(resolveSubjectFile(subject, defaultProjectRoot())), v);
}

// Three non-collinear markers on every segment, a few centimetres off its axis.
std::vector<IkMarker> syntheticMarkers(const Model& m) {
  std::vector<IkMarker> out;
  for (size_t s = 0; s < m.segments().size(); ++s) {
    const auto& g = m.segments()[s];
    const double L = std::max(0.05, g.length_m);
    const double down = g.name.find("trunk") != std::string::npos || g.name == "head" ? 1.0 : -1.0;
    const Eigen::Vector3d offsets[3] = {
        {0.05, 0.03, 0.3 * down * L}, {-0.04, 0.05, 0.6 * down * L}, {0.02, -0.06, 0.9 * down * L}};
    for (int k = 0; k < 3; ++k) {
      IkMarker mk;
      mk.name = g.name + "_" + std::to_string(k);
      mk.segment = static_cast<int>(s);
      mk.local = offsets[k];
      if (g.name.rfind("foot", 0) == 0)
        mk.local = Eigen::Vector3d(0.08 * k - 0.05, 0.03 * (k - 1), -0.04);
      out.push_back(mk);
    }
  }
  return out;
}

// A smooth motion inside the bounds: each coordinate oscillates about the middle of a
// sub-range of its bounds; the base translates forward as in running.
Eigen::MatrixXd knownMotion(const Model& m, int frames) {
  const Eigen::VectorXd lo = m.lowerBounds(), hi = m.upperBounds(), q0 = m.referenceQ();
  Eigen::MatrixXd Q(frames, m.nq());
  for (int r = 0; r < frames; ++r) {
    const double t = r / 100.0;
    for (int j = 0; j < m.nq(); ++j) {
      const auto& d = m.dofs()[static_cast<size_t>(j)];
      if (d.kind == DofKind::Translational) {
        Q(r, j) = q0(j) + (d.name == "pelvis_tx" ? 3.0 * t : 0.03 * std::sin(5 * t + j));
        continue;
      }
      const double lo2 = std::max(lo(j), -1.0), hi2 = std::min(hi(j), 1.0);
      const double mid = 0.5 * (lo2 + hi2), amp = 0.3 * (hi2 - lo2);
      Q(r, j) = mid + amp * std::sin(4.0 * t + 0.7 * j);
    }
  }
  return Q;
}

}  // namespace

class SyntheticIk : public ::testing::TestWithParam<std::pair<const char*, Variant>> {};

TEST_P(SyntheticIk, RecoversAKnownMotionTo1e6) {
  const auto [subject, variant] = GetParam();
  const Model model = buildModel(subject, variant);
  InverseKinematics ik(model, syntheticMarkers(model));
  const int frames = 30;
  const Eigen::MatrixXd Q = knownMotion(model, frames);
  Eigen::MatrixXd data(frames, 3 * ik.numMarkers());
  for (int r = 0; r < frames; ++r) {
    const Eigen::MatrixXd P = ik.markerPositions(Q.row(r).transpose());
    data.row(r) = Eigen::Map<const Eigen::RowVectorXd>(P.data(), P.size());
  }
  // From the reference posture (the solver's own initial guess) for the first frame.
  const IkTrajectory t = ik.solve(data, Eigen::VectorXd());
  for (int r = 0; r < frames; ++r) {
    EXPECT_TRUE(t.converged[static_cast<size_t>(r)]) << "frame " << r;
    EXPECT_LT((t.q.row(r) - Q.row(r)).cwiseAbs().maxCoeff(), 1e-6) << "frame " << r;
    EXPECT_LT(t.rms_m(r), 1e-8);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, SyntheticIk,
                         ::testing::Values(std::make_pair("nonamputee", Variant::ThreeD),
                                           std::make_pair("nonamputee", Variant::TwoDPlus),
                                           std::make_pair("amputee", Variant::ThreeD),
                                           std::make_pair("amputee", Variant::TwoDPlus)));
