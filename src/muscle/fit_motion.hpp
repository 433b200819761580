#pragma once
// Preparing a motion for the per-athlete fit: joint velocities from joint angles when a
// motion has none (zero-lag Butterworth low-pass, then central differences, as the RBDL
// add-on's fitting notes recommend: "a zero-phase 2nd order low-pass Butterworth filter
// with a cutoff frequency of 8-10 Hz (for human data)"), and the samples of one joint.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "muscle/fit.hpp"

namespace longjump::muscle {

struct SmoothedAngles {
  Eigen::VectorXd q;     ///< filtered angles (the input if cutoffHz == 0)
  Eigen::VectorXd qdot;  ///< central differences of q in time
};

/// Filters q with a 2nd-order zero-lag Butterworth low-pass whose -3 dB point is at
/// cutoffHz (Winter's double-pass correction; cutoffHz = 0: no filter) and differentiates
/// it by central differences (second order, non-uniform times allowed without the filter).
/// Throws InputError(source, column, ...) for fewer than 3 samples, times that do not
/// increase, non-uniform sampling with the filter on, or a cutoff at or above Nyquist.
SmoothedAngles smoothAndDifferentiate(const Eigen::VectorXd& time, const Eigen::VectorXd& q,
                                      double cutoffHz, const std::string& source,
                                      const std::string& column);

/// The samples of one joint.
std::vector<FitSample> jointSamples(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                    const Eigen::VectorXd& tau);

}  // namespace longjump::muscle
