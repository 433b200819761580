#include "muscle/fit_motion.hpp"

#include <cmath>

#include "common/error.hpp"
#include "common/signal.hpp"

namespace longjump::muscle {

SmoothedAngles smoothAndDifferentiate(const Eigen::VectorXd& time, const Eigen::VectorXd& q,
                                      double cutoffHz, const std::string& source,
                                      const std::string& column) {
  const int n = static_cast<int>(q.size());
  checkSize("smoothAndDifferentiate: time", n, time.size());
  if (n < 3)
    throw InputError(
        source, column,
        "velocities by central differences need at least 3 samples, got " + std::to_string(n));
  for (int i = 1; i < n; ++i)
    if (!(time[i] > time[i - 1]))
      throw InputError(source, "time",
                       "times must increase strictly (row " + std::to_string(i) + ")");
  SmoothedAngles out;
  out.q = q;
  if (cutoffHz > 0) {
    const double dt = (time[n - 1] - time[0]) / (n - 1);
    if (const int i = firstIrregularSample(time); i >= 0)
      throw InputError(source, "time",
                       "the low-pass filter needs uniformly sampled times (row " +
                           std::to_string(i) +
                           " breaks the step); give velocities as <dof>_qdot columns or "
                           "pass --cutoff-hz 0 to differentiate unfiltered angles");
    const double fs = 1 / dt;
    if (!(cutoffHz < 0.5 * fs))
      throw InputError(
          source, "--cutoff-hz",
          "the cutoff must lie below half the sampling rate (" + std::to_string(0.5 * fs) + " Hz)");
    const int order = 2;
    const Eigen::MatrixXd f =
        lowpassButterworth(Eigen::MatrixXd(q), fs, doublePassCutoff(fs, cutoffHz, order), order);
    out.q = f.col(0);
  }
  out.qdot = centralDifference(Eigen::MatrixXd(out.q), time).col(0);
  return out;
}

std::vector<FitSample> jointSamples(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                    const Eigen::VectorXd& tau) {
  checkSize("jointSamples: qdot", q.size(), qdot.size());
  checkSize("jointSamples: tau", q.size(), tau.size());
  std::vector<FitSample> s(q.size());
  for (int i = 0; i < q.size(); ++i) s[i] = {q[i], qdot[i], tau[i]};
  return s;
}

}  // namespace longjump::muscle
