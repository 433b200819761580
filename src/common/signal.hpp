#pragma once
// Sampled-signal helpers shared by the layers: a zero-lag (forward-backward) Butterworth
// low-pass filter and finite-difference derivatives of uniformly or non-uniformly sampled
// signals. Column-wise Eigen variants treat each column as one signal (rows = samples).
//
// Filter convention: `order` is the order n of the Butterworth design applied in each
// direction; the forward-backward result has zero phase, the squared magnitude
//   |H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2n))
// (butterworthZeroLagGain), i.e. gain 1/2 at the cutoff, and an effective order 2n.
// The common biomechanics "4th-order zero-lag Butterworth" is order = 2 here; its
// cutoff is often corrected for the double pass (Winter 2009, Sect. 3.4.4.3):
// doublePassCutoff() returns the design cutoff that puts the -3 dB point of the
// zero-lag result at the requested frequency.
#include <Eigen/Core>
#include <vector>

namespace longjump {

/// Magnitude of the zero-lag (forward-backward) Butterworth response at frequency f.
double butterworthZeroLagGain(double frequencyHz, double sampleRateHz, double cutoffHz, int order);

/// The single-pass design cutoff whose forward-backward filter has its -3 dB point at
/// `cutoffHz` (the double-pass correction; exact for the bilinear design).
double doublePassCutoff(double sampleRateHz, double cutoffHz, int order);

/// One second-order section y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

/// The digital Butterworth low-pass (bilinear transform with frequency pre-warping) as a
/// cascade of second-order sections (one first-order section, b2 = a2 = 0, for odd n).
/// Throws InputError unless 0 < cutoff < fs / 2 and 1 <= order <= 16.
std::vector<Biquad> butterworthLowpassSections(double sampleRateHz, double cutoffHz, int order);

/// Zero-lag Butterworth low-pass of one finite signal. The ends are padded by odd
/// reflection about the first/last sample (value and slope continue; max(3 (n + 1),
/// fs / fc) samples), each pass starts from the filter's steady state, and the straight
/// line through the end samples is taken out before and added back after filtering, so a
/// constant or a straight line passes exactly unchanged. Throws InputError on a non-finite sample
/// (naming its index) or bad settings.
std::vector<double> lowpassButterworth(const std::vector<double>& x, double sampleRateHz,
                                       double cutoffHz, int order = 4);
/// Column-wise: each column is one signal.
Eigen::MatrixXd lowpassButterworth(const Eigen::MatrixXd& x, double sampleRateHz, double cutoffHz,
                                   int order = 4);

/// As lowpassButterworth, but NaN samples (gaps, e.g. occluded markers) stay NaN and every
/// run of finite samples is filtered on its own (runs of fewer than 3 samples unchanged).
std::vector<double> lowpassButterworthRuns(const std::vector<double>& x, double sampleRateHz,
                                           double cutoffHz, int order = 4);
Eigen::MatrixXd lowpassButterworthRuns(const Eigen::MatrixXd& x, double sampleRateHz,
                                       double cutoffHz, int order = 4);

/// The first sample i (>= 1) whose step t[i] - t[i-1] differs from the mean step by more
/// than 1e-6 of it (+ 1e-12 s): the filter above needs a fixed rate. -1 when uniform.
int firstIrregularSample(const Eigen::VectorXd& t);

/// First derivative of a signal sampled every dt seconds: central differences inside and
/// one-sided differences of the same accuracy at the ends. accuracy 2 (3-point stencils,
/// exact for quadratics) or 4 (5-point stencils, exact for quartics). Needs at least
/// accuracy + 1 samples (2 samples with accuracy 2 give the forward difference twice).
std::vector<double> centralDifference(const std::vector<double>& x, double dt, int accuracy = 2);
Eigen::MatrixXd centralDifference(const Eigen::MatrixXd& x, double dt, int accuracy = 2);

/// First derivative on non-uniform, strictly increasing sample times t (3-point Lagrange
/// stencils, second order, exact for quadratics).
std::vector<double> centralDifference(const std::vector<double>& x, const std::vector<double>& t);
Eigen::MatrixXd centralDifference(const Eigen::MatrixXd& x, const Eigen::VectorXd& t);

/// Second derivative, uniform dt: (x[i-1] - 2 x[i] + x[i+1]) / dt^2 inside and the
/// second-order 4-point one-sided stencil at the ends (both exact for cubics).
/// Needs at least 4 samples (3 give the same central value at every sample).
std::vector<double> secondDifference(const std::vector<double>& x, double dt);
Eigen::MatrixXd secondDifference(const Eigen::MatrixXd& x, double dt);

}  // namespace longjump
