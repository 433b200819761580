#pragma once
// One single-direction rigid-tendon torque muscle (Millard et al. 2013's rigid-tendon
// limit; the torque muscles of the RBDL muscle add-on, Millard et al. 2019):
//
//   tau_fibre = tau_iso * [ a t_A(theta) t_V(w) + (1 - lambda) t_P(theta - delta) (1 - beta w) ]
//   w = omega / omega_max,  omega = concentric (shortening) speed, positive
//
// with the joint mapping from our coordinate q (docs/coordinates.md) to the data set's
// anatomical angle theta = angleSign * q + angleOffset, omega = torqueSign * qdot and the
// joint torque tau = torqueSign * tau_fibre (torqueSign = +1 for the muscle that turns q
// positive). Fitted parameters scale the defaults: tau_iso = s_tau tau_iso0, omega_max =
// s_V omega_max0, the active curve's width s_A (about its peak), and the passive curve's
// offset delta and blending lambda (lambda = 1 removes it). docs/muscle.md has it all.
#include <string>

#include "muscle/curves.hpp"

namespace longjump::muscle {

/// theta = angleSign * q + angleOffset_rad; omega = torqueSign * qdot; tau = torqueSign * tau_f.
struct JointMapping {
  double angleSign = 1;
  double angleOffset_rad = 0;
  double torqueSign = 1;
};

/// The curve parameters of the default muscle, in the data set's anatomical angle.
struct MuscleCurves {
  AngleCurveKind angleKind = AngleCurveKind::Gaussian;
  double anglePeak_rad = 0;   ///< t_A = 1 here (Anderson c3; gymnast peak angle)
  double angleWidth_rad = 1;  ///< Cosine: pi / (2 c2); Gaussian: the standard deviation
  double tvHalfSpeed = 0.25;  ///< t_V(1/2)
  double tvEccentric = 1.1;   ///< eccentric plateau of t_V
  bool hasPassive = false;
  double passiveOneAngle_rad = 0;  ///< t_P = 1 here
  double passiveRate_per_rad = 1;  ///< x = rate * (theta - oneAngle); sign = stretch direction
  double beta = 0.1;               ///< passive damping, normalised (the add-on's default)
};

/// The five fitted parameters (defaults: no change).
struct FitParameters {
  double angleWidthScale = 1;       ///< s_A
  double maxSpeedScale = 1;         ///< s_V
  double isometricTorqueScale = 1;  ///< s_tau
  double passiveOffset_rad = 0;     ///< delta
  double passiveBlend = 0;          ///< lambda in [0, 1]
};

/// Where a default muscle comes from (for reports and --json).
struct MuscleProvenance {
  std::string dataSet;  ///< "anderson2007", "gymnast", "generic"
  std::string row;      ///< "hip,extension,male,18-25", "lumbar,flexion", ...
  std::string scaling;  ///< the stated scaling rule with its numbers
  std::string fit;      ///< "" (defaults) or "<file>: <motion>, <when>, <status>"
};

/// Value and partial derivatives of a muscle's joint torque (signed, N m).
struct MuscleTorque {
  double tau = 0;  ///< at the given activation
  double dtau_dq = 0;
  double dtau_dqdot = 0;
  double dtau_da = 0;  ///< = the active torque at a = 1 (signed)
  double passive = 0;  ///< torque at a = 0 (signed): passive elastic and damping
  double dpassive_dq = 0, dpassive_dqdot = 0;
};

/// The normalised pieces at one state, fibre side (for the fit and reports).
struct MuscleState {
  double theta = 0, omega = 0, w = 0;
  CurveValue tA, tV, tP;  ///< tP includes (1 - lambda), derivatives in theta / w
  double passiveRaw = 0;  ///< t_P without the blending factor (1 - lambda)
  double damping = 1;     ///< 1 - beta w
  double xA = 0;          ///< normalised angle-curve argument
  double xP = 0;          ///< passive-curve argument
};

/// Derivatives of the fibre torque (N m) with respect to the fit parameters.
struct FitGradient {
  double dWidth = 0, dSpeed = 0, dIso = 0, dOffset = 0, dBlend = 0;
};

class TorqueMuscle {
 public:
  TorqueMuscle() = default;
  TorqueMuscle(std::string name, std::string dof, std::string direction, JointMapping mapping,
               double isometricTorque_Nm, double maxSpeed_rad_s, const MuscleCurves& curves,
               MuscleProvenance provenance);

  const std::string& name() const { return name_; }
  const std::string& dof() const { return dof_; }
  const std::string& direction() const { return direction_; }
  const JointMapping& mapping() const { return mapping_; }
  const MuscleCurves& curves() const { return curves_; }
  const MuscleProvenance& provenance() const { return provenance_; }
  const VelocityCurve& velocityCurve() const { return velocity_; }

  /// Default (data set, scaled to the athlete) and in use (after any fit).
  double defaultIsometricTorque() const { return tauIso0_; }
  double defaultMaxSpeed() const { return omegaMax0_; }
  double isometricTorque() const { return tauIso0_ * fit_.isometricTorqueScale; }
  double maxSpeed() const { return omegaMax0_ * fit_.maxSpeedScale; }

  const FitParameters& fitParameters() const { return fit_; }
  /// Throws InputError (naming the muscle) for scales <= 0 or a blend outside [0, 1].
  void setFitParameters(const FitParameters& p, const std::string& fitNote = "");

  /// Anatomical angle and concentric speed from our coordinate.
  double fibreAngle(double q) const { return mapping_.angleSign * q + mapping_.angleOffset_rad; }
  double fibreSpeed(double qdot) const { return mapping_.torqueSign * qdot; }
  /// Inverse of fibreAngle.
  double jointAngle(double theta) const {
    return (theta - mapping_.angleOffset_rad) / mapping_.angleSign;
  }

  /// Normalised curve values at (q, qdot) with the given fit parameters.
  MuscleState state(double q, double qdot, const FitParameters& p) const;
  MuscleState state(double q, double qdot) const { return state(q, qdot, fit_); }

  /// Joint torque (signed) and its partials. Allocation-free.
  MuscleTorque torque(double q, double qdot, double activation) const;
  double torqueOnly(double q, double qdot, double activation) const;

  /// Fibre torque (>= 0 for sensible states, N m) at activation a with parameters p, and
  /// its gradient with respect to p (for the fit).
  double fibreTorque(const MuscleState& s, double activation, const FitParameters& p) const;
  FitGradient fibreTorqueGradient(const MuscleState& s, double activation,
                                  const FitParameters& p) const;

  /// Activation needed for a fibre torque demand (N m, in the muscle's direction);
  /// +inf if unreachable at a = 1 with t_A t_V = 0 and the demand above the passive part,
  /// negative if the passive part alone exceeds the demand.
  double activationNeeded(double q, double qdot, double demand_Nm, const FitParameters& p) const;

 private:
  std::string name_, dof_, direction_;
  JointMapping mapping_;
  double tauIso0_ = 0, omegaMax0_ = 1;
  MuscleCurves curves_;
  VelocityCurve velocity_;
  MuscleProvenance provenance_;
  FitParameters fit_;
};

}  // namespace longjump::muscle
