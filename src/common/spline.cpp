#include "common/spline.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.hpp"

namespace longjump {

double interpolateLinear(const Eigen::VectorXd& time, const Eigen::VectorXd& y, double at) {
  const int n = static_cast<int>(time.size());
  if (at <= time[0]) return y[0];
  if (at >= time[n - 1]) return y[n - 1];
  const int k =
      static_cast<int>(std::upper_bound(time.data(), time.data() + n, at) - time.data()) - 1;
  const double a = (at - time[k]) / (time[k + 1] - time[k]);
  return (1 - a) * y[k] + a * y[k + 1];
}

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

Eigen::VectorXd slopeVector(const Eigen::VectorXd& s, Eigen::Index cols, const char* field) {
  if (s.size() == cols) return s;
  if (s.size() == 1) return Eigen::VectorXd::Constant(cols, s(0));
  throw InputError("", field,
                   "a clamped end needs one slope per signal (" + std::to_string(cols) +
                       ") or a single slope, got " + std::to_string(s.size()));
}

}  // namespace

CubicSplineSet::CubicSplineSet(const Eigen::VectorXd& t, const Eigen::MatrixXd& y,
                               const SplineOptions& options)
    : t_(t), y_(y), extrapolate_(options.extrapolate) {
  const Eigen::Index n = t.size();
  if (n < 2)
    throw InputError("", "time", "a spline needs at least 2 samples, got " + std::to_string(n));
  if (y.rows() != n)
    throw InputError("", "values",
                     "expected " + std::to_string(n) + " rows (one per sample time), got " +
                         std::to_string(y.rows()));
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(t(i)))
      throw InputError("", "time", "sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t(i) > t(i - 1)))
      throw InputError("", "time",
                       "sample times must increase strictly; sample " + std::to_string(i) + " (" +
                           num(t(i)) + ") follows " + num(t(i - 1)));
  }
  for (Eigen::Index c = 0; c < y.cols(); ++c)
    for (Eigen::Index i = 0; i < n; ++i)
      if (!std::isfinite(y(i, c)))
        throw InputError("", "column " + std::to_string(c),
                         "sample " + std::to_string(i) + " (t = " + num(t(i)) +
                             ") is not finite (NaN or infinite)");

  const Eigen::Index k = y.cols();
  SplineEnd start = options.start, end = options.end;
  Eigen::VectorXd s0, s1;
  if (start == SplineEnd::Clamped) s0 = slopeVector(options.start_slope, k, "start_slope");
  if (end == SplineEnd::Clamped) s1 = slopeVector(options.end_slope, k, "end_slope");
  // Not-a-knot needs 4 knots to differ from a single polynomial: with 2 knots the spline is
  // the straight line, with 3 the parabola through them.
  if (n == 2) {
    if (start == SplineEnd::NotAKnot) start = SplineEnd::Natural;
    if (end == SplineEnd::NotAKnot) end = SplineEnd::Natural;
  }
  Eigen::VectorXd h = t.tail(n - 1) - t.head(n - 1);
  Eigen::MatrixXd slope(n - 1, k);
  for (Eigen::Index i = 0; i + 1 < n; ++i) slope.row(i) = (y.row(i + 1) - y.row(i)) / h(i);

  m_.setZero(n, k);
  if (n == 3 && start == SplineEnd::NotAKnot && end == SplineEnd::NotAKnot) {
    // The parabola through the three points: constant second derivative.
    Eigen::RowVectorXd second = 2.0 * (slope.row(1) - slope.row(0)) / (h(0) + h(1));
    for (Eigen::Index i = 0; i < 3; ++i) m_.row(i) = second;
    return;
  }

  std::vector<Eigen::Triplet<double>> a;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, k);
  switch (start) {
    case SplineEnd::Natural:
      a.emplace_back(0, 0, 1.0);
      break;
    case SplineEnd::Clamped:
      a.emplace_back(0, 0, 2.0 * h(0));
      a.emplace_back(0, 1, h(0));
      rhs.row(0) = 6.0 * (slope.row(0) - s0.transpose());
      break;
    case SplineEnd::NotAKnot:  // third derivative continuous at t(1)
      a.emplace_back(0, 0, h(1));
      a.emplace_back(0, 1, -(h(0) + h(1)));
      a.emplace_back(0, 2, h(0));
      break;
  }
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    a.emplace_back(i, i - 1, h(i - 1));
    a.emplace_back(i, i, 2.0 * (h(i - 1) + h(i)));
    a.emplace_back(i, i + 1, h(i));
    rhs.row(i) = 6.0 * (slope.row(i) - slope.row(i - 1));
  }
  const Eigen::Index l = n - 1;
  switch (end) {
    case SplineEnd::Natural:
      a.emplace_back(l, l, 1.0);
      break;
    case SplineEnd::Clamped:
      a.emplace_back(l, l - 1, h(l - 1));
      a.emplace_back(l, l, 2.0 * h(l - 1));
      rhs.row(l) = 6.0 * (s1.transpose() - slope.row(l - 1));
      break;
    case SplineEnd::NotAKnot:
      a.emplace_back(l, l - 2, h(l - 1));
      a.emplace_back(l, l - 1, -(h(l - 2) + h(l - 1)));
      a.emplace_back(l, l, h(l - 2));
      break;
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(a.begin(), a.end());
  A.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success)
    throw InputError("", "time", "the spline system is singular (knots too close?)");
  m_ = lu.solve(rhs);
}

int CubicSplineSet::interval(double t, double& tc) const {
  const Eigen::Index n = t_.size();
  const double t0 = t_(0), t1 = t_(n - 1);
  const double tol = 1e-9 * std::max(1.0, t1 - t0);
  tc = t;
  if (!std::isfinite(t)) throw InputError("", "time", "cannot evaluate a spline at " + num(t));
  if (t < t0 || t > t1) {
    if (t >= t0 - tol && t <= t1 + tol) {
      tc = std::clamp(t, t0, t1);
    } else if (!extrapolate_) {
      throw InputError(
          "", "time",
          "t = " + num(t) + " s is outside the sampled range [" + num(t0) + ", " + num(t1) + "] s");
    }
  }
  const double* begin = t_.data();
  const double* it = std::upper_bound(begin, begin + n, tc);
  long i = static_cast<long>(it - begin) - 1;
  return static_cast<int>(std::clamp<long>(i, 0, n - 2));
}

Eigen::VectorXd CubicSplineSet::evaluate(double t, int order) const {
  if (order < 0 || order > 3)
    throw InputError("", "derivative_order", "expected 0, 1, 2 or 3, got " + std::to_string(order));
  double tc = t;
  const int i = interval(t, tc);
  const double h = t_(i + 1) - t_(i);
  const double a = t_(i + 1) - tc;  // distance to the right knot
  const double b = tc - t_(i);      // distance to the left knot
  const auto mi = m_.row(i).transpose();
  const auto mj = m_.row(i + 1).transpose();
  const auto yi = y_.row(i).transpose();
  const auto yj = y_.row(i + 1).transpose();
  switch (order) {
    case 0:
      return mi * (a * a * a / (6 * h)) + mj * (b * b * b / (6 * h)) + (yi / h - mi * (h / 6)) * a +
             (yj / h - mj * (h / 6)) * b;
    case 1:
      return -mi * (a * a / (2 * h)) + mj * (b * b / (2 * h)) + (yj - yi) / h - (mj - mi) * (h / 6);
    case 2:
      return mi * (a / h) + mj * (b / h);
    default:
      return (mj - mi) / h;
  }
}

Eigen::MatrixXd CubicSplineSet::evaluate(const Eigen::VectorXd& times, int order) const {
  Eigen::MatrixXd out(times.size(), y_.cols());
  for (Eigen::Index r = 0; r < times.size(); ++r)
    out.row(r) = evaluate(times(r), order).transpose();
  return out;
}

CubicSpline::CubicSpline(const std::vector<double>& t, const std::vector<double>& y,
                         const SplineOptions& options) {
  if (t.size() != y.size())
    throw InputError("", "values",
                     "expected " + std::to_string(t.size()) + " values (one per time), got " +
                         std::to_string(y.size()));
  Eigen::VectorXd tv = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<long>(t.size()));
  Eigen::MatrixXd yv = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<long>(y.size()));
  set_ = CubicSplineSet(tv, yv, options);
}

}  // namespace longjump
