#include "common/signal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/error.hpp"

namespace longjump {

namespace {

constexpr double kPi = 3.14159265358979323846;

void checkFilterSettings(double fs, double fc, int order) {
  if (!(fs > 0) || !std::isfinite(fs))
    throw InputError("", "sample_rate_hz",
                     "expected a positive sample rate, got " + std::to_string(fs));
  if (!(fc > 0) || !(fc < 0.5 * fs))
    throw InputError("", "cutoff_hz",
                     "expected 0 < cutoff < " + std::to_string(0.5 * fs) +
                         " Hz (half the sample rate), got " + std::to_string(fc));
  if (order < 1 || order > 16)
    throw InputError("", "order",
                     "expected a filter order from 1 to 16, got " + std::to_string(order));
}

// Direct form II transposed, starting from the steady state for a constant input u0.
void filterSection(const Biquad& s, std::vector<double>& x) {
  if (x.empty()) return;
  const double u0 = x.front();
  const double g = (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
  const double y0 = g * u0;
  double z2 = s.b2 * u0 - s.a2 * y0;
  double z1 = s.b1 * u0 - s.a1 * y0 + z2;
  for (double& v : x) {
    const double in = v;
    const double out = s.b0 * in + z1;
    z1 = s.b1 * in - s.a1 * out + z2;
    z2 = s.b2 * in - s.a2 * out;
    v = out;
  }
}

void filterCascade(const std::vector<Biquad>& sections, std::vector<double>& x) {
  for (const auto& s : sections) filterSection(s, x);
}

std::vector<double> filtfilt(const std::vector<Biquad>& sections, const std::vector<double>& x,
                             int pad) {
  const int n = static_cast<int>(x.size());
  if (n < 2) return x;
  pad = std::min(pad, n - 1);
  // The straight line through the end samples passes a zero-phase low-pass unchanged:
  // filter only the residual, whose odd reflections about the ends are the same padding
  // as the odd reflections of x about its end samples, and add the line back.
  const double x0 = x[0], slope = (x[n - 1] - x[0]) / (n - 1);
  std::vector<double> r(x.size());
  for (int i = 0; i < n; ++i) r[i] = x[i] - (x0 + slope * i);
  std::vector<double> ext;
  ext.reserve(n + 2 * pad);
  for (int i = pad; i >= 1; --i) ext.push_back(-r[i]);
  ext.insert(ext.end(), r.begin(), r.end());
  for (int i = 1; i <= pad; ++i) ext.push_back(-r[n - 1 - i]);
  filterCascade(sections, ext);
  std::reverse(ext.begin(), ext.end());
  filterCascade(sections, ext);
  std::reverse(ext.begin(), ext.end());
  std::vector<double> y(x.size());
  for (int i = 0; i < n; ++i) y[i] = ext[pad + i] + x0 + slope * i;
  return y;
}

int padLength(double fs, double fc, int order) {
  // At least scipy's 3 (order + 1) samples, and one period of the cutoff frequency so that
  // the start-up transient of the reflected part has decayed where the data begin.
  return std::max(3 * (order + 1), static_cast<int>(std::ceil(fs / fc)));
}

std::vector<double> toVector(const Eigen::MatrixXd& m, Eigen::Index col) {
  std::vector<double> v(static_cast<size_t>(m.rows()));
  for (Eigen::Index r = 0; r < m.rows(); ++r) v[static_cast<size_t>(r)] = m(r, col);
  return v;
}

void setColumn(Eigen::MatrixXd& m, Eigen::Index col, const std::vector<double>& v) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) m(r, col) = v[static_cast<size_t>(r)];
}

template <class F>
Eigen::MatrixXd columnwise(const Eigen::MatrixXd& x, F&& f) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    try {
      setColumn(out, c, f(toVector(x, c)));
    } catch (const InputError& e) {
      throw InputError("", "column " + std::to_string(c), e.what());
    }
  }
  return out;
}

void checkDt(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("", "dt", "expected a positive sample interval, got " + std::to_string(dt));
}

}  // namespace

double butterworthZeroLagGain(double f, double fs, double fc, int order) {
  checkFilterSettings(fs, fc, order);
  const double r = std::tan(kPi * std::abs(f) / fs) / std::tan(kPi * fc / fs);
  return 1.0 / (1.0 + std::pow(r, 2.0 * order));
}

double doublePassCutoff(double fs, double fc, int order) {
  checkFilterSettings(fs, fc, order);
  const double c = std::pow(std::sqrt(2.0) - 1.0, 1.0 / (2.0 * order));
  return fs / kPi * std::atan(std::tan(kPi * fc / fs) / c);
}

std::vector<Biquad> butterworthLowpassSections(double fs, double fc, int order) {
  checkFilterSettings(fs, fc, order);
  const double w = std::tan(kPi * fc / fs);  // pre-warped analog cutoff (s = (z-1)/(z+1))
  const double w2 = w * w;
  std::vector<Biquad> sections;
  for (int k = 0; k < order / 2; ++k) {
    // Conjugate analog pole pair p = w exp(i (pi/2 + theta)), theta = pi (2k+1) / (2n):
    // H(s) = w^2 / (s^2 + alpha s + w^2), alpha = 2 w sin(theta).
    const double alpha = 2.0 * w * std::sin(kPi * (2.0 * k + 1.0) / (2.0 * order));
    const double a0 = 1.0 + alpha + w2;
    Biquad s;
    s.b0 = w2 / a0;
    s.b1 = 2.0 * w2 / a0;
    s.b2 = w2 / a0;
    s.a1 = 2.0 * (w2 - 1.0) / a0;
    s.a2 = (1.0 - alpha + w2) / a0;
    sections.push_back(s);
  }
  if (order % 2 == 1) {
    // Real pole -w: H(s) = w / (s + w).
    Biquad s;
    s.b0 = w / (1.0 + w);
    s.b1 = s.b0;
    s.b2 = 0;
    s.a1 = (w - 1.0) / (1.0 + w);
    s.a2 = 0;
    sections.push_back(s);
  }
  return sections;
}

std::vector<double> lowpassButterworth(const std::vector<double>& x, double fs, double fc,
                                       int order) {
  const auto sections = butterworthLowpassSections(fs, fc, order);
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw InputError("", "signal",
                       "sample " + std::to_string(i) +
                           " is not finite (NaN or infinite); use lowpassButterworthRuns "
                           "for signals with gaps");
  return filtfilt(sections, x, padLength(fs, fc, order));
}

Eigen::MatrixXd lowpassButterworth(const Eigen::MatrixXd& x, double fs, double fc, int order) {
  return columnwise(
      x, [&](const std::vector<double>& v) { return lowpassButterworth(v, fs, fc, order); });
}

std::vector<double> lowpassButterworthRuns(const std::vector<double>& x, double fs, double fc,
                                           int order) {
  const auto sections = butterworthLowpassSections(fs, fc, order);
  const int pad = padLength(fs, fc, order);
  std::vector<double> out = x;
  size_t i = 0;
  while (i < x.size()) {
    if (!std::isfinite(x[i])) {
      out[i] = std::numeric_limits<double>::quiet_NaN();
      ++i;
      continue;
    }
    size_t j = i;
    while (j < x.size() && std::isfinite(x[j])) ++j;
    if (j - i >= 3) {
      std::vector<double> run(x.begin() + static_cast<long>(i), x.begin() + static_cast<long>(j));
      run = filtfilt(sections, run, pad);
      std::copy(run.begin(), run.end(), out.begin() + static_cast<long>(i));
    }
    i = j;
  }
  return out;
}

Eigen::MatrixXd lowpassButterworthRuns(const Eigen::MatrixXd& x, double fs, double fc, int order) {
  return columnwise(
      x, [&](const std::vector<double>& v) { return lowpassButterworthRuns(v, fs, fc, order); });
}

std::vector<double> centralDifference(const std::vector<double>& x, double dt, int accuracy) {
  checkDt(dt);
  if (accuracy != 2 && accuracy != 4)
    throw InputError("", "accuracy", "expected 2 or 4, got " + std::to_string(accuracy));
  const int n = static_cast<int>(x.size());
  std::vector<double> d(x.size());
  if (accuracy == 2) {
    if (n < 2)
      throw InputError("", "signal",
                       "a derivative needs at least 2 samples, got " + std::to_string(n));
    if (n == 2) {
      d[0] = d[1] = (x[1] - x[0]) / dt;
      return d;
    }
    d[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * dt);
    for (int i = 1; i < n - 1; ++i) d[i] = (x[i + 1] - x[i - 1]) / (2.0 * dt);
    d[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / (2.0 * dt);
    return d;
  }
  if (n < 5)
    throw InputError(
        "", "signal",
        "a fourth-order derivative needs at least 5 samples, got " + std::to_string(n));
  const double h12 = 12.0 * dt;
  d[0] = (-25.0 * x[0] + 48.0 * x[1] - 36.0 * x[2] + 16.0 * x[3] - 3.0 * x[4]) / h12;
  d[1] = (-3.0 * x[0] - 10.0 * x[1] + 18.0 * x[2] - 6.0 * x[3] + x[4]) / h12;
  for (int i = 2; i < n - 2; ++i)
    d[i] = (x[i - 2] - 8.0 * x[i - 1] + 8.0 * x[i + 1] - x[i + 2]) / h12;
  d[n - 2] = (3.0 * x[n - 1] + 10.0 * x[n - 2] - 18.0 * x[n - 3] + 6.0 * x[n - 4] - x[n - 5]) / h12;
  d[n - 1] =
      (25.0 * x[n - 1] - 48.0 * x[n - 2] + 36.0 * x[n - 3] - 16.0 * x[n - 4] + 3.0 * x[n - 5]) /
      h12;
  return d;
}

int firstIrregularSample(const Eigen::VectorXd& t) {
  const Eigen::Index n = t.size();
  if (n < 2) return -1;
  const double dt = (t[n - 1] - t[0]) / static_cast<double>(n - 1);
  for (Eigen::Index i = 1; i < n; ++i)
    if (std::fabs((t[i] - t[i - 1]) - dt) > 1e-6 * std::fabs(dt) + 1e-12)
      return static_cast<int>(i);
  return -1;
}

Eigen::MatrixXd centralDifference(const Eigen::MatrixXd& x, double dt, int accuracy) {
  return columnwise(
      x, [&](const std::vector<double>& v) { return centralDifference(v, dt, accuracy); });
}

std::vector<double> centralDifference(const std::vector<double>& x, const std::vector<double>& t) {
  const int n = static_cast<int>(x.size());
  if (t.size() != x.size())
    throw InputError(
        "", "time",
        "expected " + std::to_string(n) + " sample times, got " + std::to_string(t.size()));
  if (n < 2)
    throw InputError("", "signal",
                     "a derivative needs at least 2 samples, got " + std::to_string(n));
  for (int i = 1; i < n; ++i)
    if (!(t[i] > t[i - 1]))
      throw InputError("", "time",
                       "sample times must increase strictly; sample " + std::to_string(i) + " (" +
                           std::to_string(t[i]) + ") follows " + std::to_string(t[i - 1]));
  std::vector<double> d(x.size());
  if (n == 2) {
    d[0] = d[1] = (x[1] - x[0]) / (t[1] - t[0]);
    return d;
  }
  // Derivative at t[k] of the quadratic through samples i0, i0+1, i0+2.
  auto lagrange = [&](int i0, int k) {
    const double t0 = t[i0], t1 = t[i0 + 1], t2 = t[i0 + 2], tk = t[k];
    const double l0 = ((tk - t1) + (tk - t2)) / ((t0 - t1) * (t0 - t2));
    const double l1 = ((tk - t0) + (tk - t2)) / ((t1 - t0) * (t1 - t2));
    const double l2 = ((tk - t0) + (tk - t1)) / ((t2 - t0) * (t2 - t1));
    return l0 * x[i0] + l1 * x[i0 + 1] + l2 * x[i0 + 2];
  };
  d[0] = lagrange(0, 0);
  for (int i = 1; i < n - 1; ++i) d[i] = lagrange(i - 1, i);
  d[n - 1] = lagrange(n - 3, n - 1);
  return d;
}

Eigen::MatrixXd centralDifference(const Eigen::MatrixXd& x, const Eigen::VectorXd& t) {
  std::vector<double> tv(t.data(), t.data() + t.size());
  return columnwise(x, [&](const std::vector<double>& v) { return centralDifference(v, tv); });
}

std::vector<double> secondDifference(const std::vector<double>& x, double dt) {
  checkDt(dt);
  const int n = static_cast<int>(x.size());
  if (n < 3)
    throw InputError("", "signal",
                     "a second derivative needs at least 3 samples, got " + std::to_string(n));
  const double h2 = dt * dt;
  std::vector<double> d(x.size());
  for (int i = 1; i < n - 1; ++i) d[i] = (x[i - 1] - 2.0 * x[i] + x[i + 1]) / h2;
  if (n == 3) {
    d[0] = d[2] = d[1];
    return d;
  }
  d[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / h2;
  d[n - 1] = (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / h2;
  return d;
}

Eigen::MatrixXd secondDifference(const Eigen::MatrixXd& x, double dt) {
  return columnwise(x, [&](const std::vector<double>& v) { return secondDifference(v, dt); });
}

}  // namespace longjump
