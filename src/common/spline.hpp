#pragma once
// Cubic spline interpolation of sampled signals: value, first and second derivative at
// arbitrary times. Used to evaluate reference motions at shooting-node times (paper,
// "Objective Function for Dynamics Reconstruction") and wherever a sampled signal is
// needed between its samples.
//
// End conditions: not-a-knot (the default, as scipy's CubicSpline and MATLAB's spline:
// reproduces any cubic exactly), natural (zero second derivative at the end) and clamped
// (given first derivative at the end).
#include <Eigen/Core>
#include <vector>

namespace longjump {

/// Linear interpolation of samples (time[k], y[k]), time increasing, held constant beyond
/// them (y[0] before, y[n-1] after): torques of a reference at node times, a model force at a
/// plate's sample times.
double interpolateLinear(const Eigen::VectorXd& time, const Eigen::VectorXd& y, double at);

enum class SplineEnd { NotAKnot, Natural, Clamped };

struct SplineOptions {
  SplineEnd start = SplineEnd::NotAKnot;
  SplineEnd end = SplineEnd::NotAKnot;
  /// Clamped ends: the first derivative there, one value per column (a set) or one value.
  Eigen::VectorXd start_slope, end_slope;
  /// Outside [t_first, t_last] evaluate the end cubic instead of throwing InputError.
  /// (Times within 1e-9 of the span beyond the ends are always accepted and clamped.)
  bool extrapolate = false;
};

/// Several signals on the same knots (the columns of y; rows are samples at times t),
/// e.g. all coordinates of a reference motion. Immutable once built.
class CubicSplineSet {
 public:
  CubicSplineSet() = default;
  /// Throws InputError: fewer than 2 knots, times not strictly increasing, a non-finite
  /// value (naming its row and column), wrong slope sizes.
  CubicSplineSet(const Eigen::VectorXd& t, const Eigen::MatrixXd& y,
                 const SplineOptions& options = {});

  int size() const { return static_cast<int>(y_.cols()); }  ///< number of signals
  int numKnots() const { return static_cast<int>(t_.size()); }
  double startTime() const { return t_(0); }
  double endTime() const { return t_(t_.size() - 1); }
  const Eigen::VectorXd& knots() const { return t_; }

  /// All signals at time t (derivativeOrder 0, 1 or 2; 3 gives the piecewise-constant
  /// third derivative).
  Eigen::VectorXd evaluate(double t, int derivativeOrder = 0) const;
  Eigen::VectorXd value(double t) const { return evaluate(t, 0); }
  Eigen::VectorXd derivative(double t) const { return evaluate(t, 1); }
  Eigen::VectorXd secondDerivative(double t) const { return evaluate(t, 2); }
  /// Rows = times, columns = signals.
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& times, int derivativeOrder = 0) const;

 private:
  int interval(double t, double& tc) const;
  Eigen::VectorXd t_;
  Eigen::MatrixXd y_;
  Eigen::MatrixXd m_;  // second derivatives at the knots
  bool extrapolate_ = false;
};

/// One signal.
class CubicSpline {
 public:
  CubicSpline() = default;
  CubicSpline(const std::vector<double>& t, const std::vector<double>& y,
              const SplineOptions& options = {});
  double value(double t) const { return set_.evaluate(t, 0)(0); }
  double derivative(double t) const { return set_.evaluate(t, 1)(0); }
  double secondDerivative(double t) const { return set_.evaluate(t, 2)(0); }
  double startTime() const { return set_.startTime(); }
  double endTime() const { return set_.endTime(); }

 private:
  CubicSplineSet set_;
};

}  // namespace longjump
