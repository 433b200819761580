#pragma once
// Phase dynamics of the long-jump model on the states x = (q, qdot, tau), controls
// u = dtau/dt (paper, section "Mathematical Description of Long Jump Motions"):
//  - flight:   M(q) qddot + N(q, qdot) = tau                      (eq. modelingODEFlight)
//  - contact:  [M G^T; G 0] [qddot; -lambda] = [-N + tau; gamma]  (eq. modelingEoMContactLinear)
//  - touchdown impact map: [M G^T; G 0] [v+; Lambda] = [M v-; 0]  (eq. modelingDiscontinuity)
// "tau" here is the actuator torque vector (one entry per actuated coordinate); the
// generalized force adds the passive RSP ankle torque tau_F = -d qdot - k (q - theta0)
// (eq. springDamper) and gravity. The contact KKT system is solved through its Schur
// complement on Simbody's O(n) operators (M^-1 products, the point's Jacobian and bias).
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/model.hpp"

namespace longjump {

class ModelWorkspace;
class NewtonEulerResidual;

/// Whose KKT residual the finite-difference acceleration Jacobian differentiates: the
/// project's own recursive Newton-Euler pass (the default; src/dynamics/newton_euler.hpp) or
/// Simbody's (realize, residual force, station Jacobian and bias), the reference the tests
/// and `longjump bench dynamics` compare it with.
enum class JacobianResidual { NewtonEuler, Simbody };

/// A single rigid, non-sliding contact with the ground along `axes` (x, z in 2d+; x, y, z
/// in 3d), of one of two shapes:
///  - a point (rollRadius_m = 0): the named point's world coordinates are held fixed;
///  - a rolling forefoot (rollRadius_m = R > 0): a sphere of radius R whose centre sits R
///    along the segment's z axis (the sole's normal) above the named point rolls on the
///    ground without slipping. The ground touches it at its lowest point P = C - R e_z, so
///    the contact is the named point while the sole is level and moves forward along an arc
///    as the heel rises: the roll-over of the forefoot and toes that the rigid foot has no
///    joint for (docs/ocp.md, "A rolling forefoot"). The constraint holds P's material
///    velocity at zero, v_C + R e_z x omega = 0: its rows are G = J_C + R [e_z]x J_omega.
struct ContactPoint {
  std::string name;  ///< point name, e.g. "toe_r", "rsp_tip"
  int point = -1;    ///< Model::pointIndex
  int segment = -1;
  Eigen::Vector3d local = Eigen::Vector3d::Zero();  ///< the point, in the segment frame
  std::vector<int> axes;    ///< constrained world directions (0 = x, 1 = y, 2 = z)
  double rollRadius_m = 0;  ///< 0: a point contact; > 0: the rolling sphere's radius
  /// The rolling sphere's centre in the segment frame (= local for a point contact).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();

  /// The contact of a named point with the directions the model's variant constrains; a
  /// rollRadius > 0 makes it a rolling forefoot (only on a foot segment, whose z axis is the
  /// sole's normal: InputError otherwise, or for a negative radius).
  static ContactPoint of(const Model& model, const std::string& pointName, double rollRadius_m = 0);
  /// Why the named point cannot carry a rolling forefoot ("" when it can: it is on a foot).
  static std::string whyItCannotRoll(const Model& model, const std::string& pointName);
  int size() const { return static_cast<int>(axes.size()); }
  bool rolls() const { return rollRadius_m > 0; }
};

/// A load on one segment in world coordinates: a force applied at a world point (e.g. a
/// measured ground reaction at its centre of pressure) plus a free couple (the plate's free
/// moment). Units N, m, N m.
struct ExternalLoad {
  int segment = -1;  ///< Model segment index
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

/// Per-thread evaluator of the phase dynamics (owns its Simbody system via a workspace).
class MultibodyDynamics {
 public:
  explicit MultibodyDynamics(const Model& model);
  ~MultibodyDynamics();
  MultibodyDynamics(const MultibodyDynamics&) = delete;
  MultibodyDynamics& operator=(const MultibodyDynamics&) = delete;

  const Model& model() const;
  ModelWorkspace& workspace() { return *ws_; }
  int nq() const { return nq_; }
  int nact() const { return nact_; }

  /// The RSP ankle's spring-damper this evaluator uses: the model's until set (an OCP that
  /// estimates k, d or theta0 sets it per evaluation; per thread, as the evaluator).
  const std::optional<PassiveSpringDamper>& passiveAnkle() const { return passiveAnkle_; }
  /// Throws InternalError for a model without an RSP or another DOF.
  void setPassiveAnkle(const PassiveSpringDamper& spring);

  /// Generalized applied force from the actuators and the passive RSP ankle (no gravity).
  void calcGeneralizedForce(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& qdot,
                            const Eigen::Ref<const Eigen::VectorXd>& tau,
                            Eigen::Ref<Eigen::VectorXd> force) const;

  /// Flight: qddot = M^-1 (force - N) with gravity.
  void calcFlightAcceleration(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qdot,
                              const Eigen::Ref<const Eigen::VectorXd>& tau,
                              Eigen::Ref<Eigen::VectorXd> qddot);

  /// Single point contact: qddot and the contact force lambda (world components along
  /// contact.axes, the force the ground exerts on the athlete: the ground reaction force).
  void calcContactAcceleration(const ContactPoint& contact,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& qdot,
                               const Eigen::Ref<const Eigen::VectorXd>& tau,
                               Eigen::Ref<Eigen::VectorXd> qddot,
                               Eigen::Ref<Eigen::VectorXd> lambda);

  /// qddot, and with a contact its force lambda, as calcFlightAcceleration and
  /// calcContactAcceleration give them, by the project's own tree dynamics (M(q) and the
  /// residual of NewtonEulerResidual, a Cholesky factor of M, the contact's Schur complement):
  /// no Simbody call, and the workspace's Simbody state is left as it was. The phase
  /// right-hand sides and the acceleration Jacobian's base point use it (about a fifth of
  /// Simbody's cost, `longjump bench dynamics`).
  void calcAcceleration(const ContactPoint* contact, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qdot,
                        const Eigen::Ref<const Eigen::VectorXd>& tau,
                        Eigen::Ref<Eigen::VectorXd> qddot, Eigen::Ref<Eigen::VectorXd> lambda);

  /// d qddot / d tau (nq x nact): M^-1 S in flight; the constraint-projected
  /// (M^-1 - M^-1 G^T (G M^-1 G^T)^-1 G M^-1) S in contact. Analytic: the torque enters
  /// linearly. Also d lambda / d tau when `dlambda` is non-null.
  void calcTorqueJacobian(const ContactPoint* contact, const Eigen::Ref<const Eigen::VectorXd>& q,
                          Eigen::Ref<Eigen::MatrixXd> dqddot, Eigen::MatrixXd* dlambda = nullptr);
  /// The same for a generalized force at any coordinates `dofs` (nq x dofs.size()): e.g. the
  /// passive RSP ankle, whose torque depends on the spring's parameters (d qddot / d k =
  /// this column times d tau_F / d k). Exact: qddot is affine in the generalized force.
  void calcForceJacobian(const ContactPoint* contact, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const std::vector<int>& dofs, Eigen::Ref<Eigen::MatrixXd> dqddot,
                         Eigen::MatrixXd* dlambda = nullptr);

  /// The whole Jacobian of qddot(q, qdot, tau) (each nq x ...): dtau analytic as in
  /// calcTorqueJacobian; the q and qdot columns by differences of the inverse-dynamics
  /// residual of the KKT system (paper eq. modelingEoMContactLinear), linearised at the
  /// base point: with R = M qddot + N - f - G^T lambda and r = G qddot + Gdot qdot,
  /// [M -G^T; G 0] [d qddot; d lambda] = -[dR; dr]. One residual costs an O(n) recursive
  /// Newton-Euler pass (NewtonEulerResidual unless setJacobianResidual says Simbody)
  /// instead of a forward-dynamics solve, M^-1 and G come from the base
  /// point, and the base translations (positions and velocities) get exact zero columns:
  /// accelerations are invariant under translating the body or moving it at constant
  /// velocity (uniform gravity, a ground-fixed contact direction). `central` selects
  /// central instead of forward differences. Returns qddot at the base point in `qddot`.
  void calcAccelerationJacobian(const ContactPoint* contact,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                const Eigen::Ref<const Eigen::VectorXd>& tau,
                                Eigen::Ref<Eigen::VectorXd> qddot, Eigen::Ref<Eigen::MatrixXd> dq,
                                Eigen::Ref<Eigen::MatrixXd> dqdot, Eigen::Ref<Eigen::MatrixXd> dtau,
                                bool central = false);

  void setJacobianResidual(JacobianResidual r) { jacobianResidual_ = r; }

  /// Inverse dynamics (recursive Newton-Euler): the generalized force that, with gravity,
  /// the passive RSP ankle and the external loads, produces qddot at (q, qdot):
  ///   f = M qddot + N(q, qdot) - f_RSP - sum_i J_i^T [torque_i; force_i].
  /// At actuated coordinates f is the joint torque; at the floating base it is the residual
  /// load (zero when the loads and the motion agree: Newton-Euler of the whole body), at
  /// the RSP ankle the torque its spring-damper misses. Size nq.
  void calcInverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qdot,
                           const Eigen::Ref<const Eigen::VectorXd>& qddot,
                           const std::vector<ExternalLoad>& loads,
                           Eigen::Ref<Eigen::VectorXd> generalizedForce);

  /// Touchdown impact map: given q and the velocity before impact, the velocity after
  /// (contact point at rest along the axes) and the impulse the ground exerts on the athlete
  /// (world components, N s): v+ = v- + M^-1 G^T P with G v+ = 0. Equals the paper's
  /// [M G^T; G 0][v+; Lambda] = [M v-; 0] with Lambda = -P.
  void applyImpactMap(const ContactPoint& contact, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qdotBefore,
                      Eigen::Ref<Eigen::VectorXd> qdotAfter, Eigen::Ref<Eigen::VectorXd> impulse);

  /// Mass matrix M(q) (nq x nq).
  Eigen::MatrixXd calcMassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q);

  // --- kinematic and whole-body quantities at (q, qdot)
  void setState(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qdot);
  Eigen::Vector3d pointPosition(int point);
  Eigen::Vector3d pointVelocity(int point);
  /// Where the ground touches the contact: the point, or the rolling sphere's lowest point
  /// (world, m; needs positions).
  Eigen::Vector3d contactPosition(const ContactPoint& c);
  /// Contact invariants: g_pos = contact position - anchor, g_vel = G qdot (along the axes).
  /// A rolling contact's g_pos moves along x (and y) as it rolls: only its z is an invariant.
  Eigen::VectorXd calcContactPositionResidual(const ContactPoint& c, const Eigen::Vector3d& anchor);
  Eigen::VectorXd calcContactVelocityResidual(const ContactPoint& c);
  Eigen::Vector3d centerOfMass();
  Eigen::Vector3d centerOfMassVelocity();
  Eigen::Vector3d linearMomentum();
  Eigen::Vector3d angularMomentumAboutCenterOfMass();
  double calcKineticEnergy();
  double calcGravitationalPotentialEnergy();  ///< m g z_com (zero at z = 0)
  /// Elastic energy stored in the RSP spring, k (q - theta0)^2 / 2 (0 without a prosthesis).
  double calcSpringPotentialEnergy();
  /// Absolute sagittal head angle: the head's long axis from vertical, about +y (forward
  /// tilt positive), the quantity of the gaze-stabilisation objective.
  double calcHeadAngle();

 private:
  /// Realizes to Dynamics so that gravity and velocity-dependent terms are cached.
  void realizeDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qdot);
  /// The contact's Jacobian rows along its axes into the scratch G (m x nq); needs
  /// positions only. `withBias`: also the bias Gdot qdot (needs velocities).
  void contactRows(const ContactPoint& c, bool withBias);
  /// contactRows without the bias.
  void contactGeometry(const ContactPoint& c);
  /// G and the bias Gdot qdot (m) into the scratch; needs velocities.
  void contactJacobian(const ContactPoint& c);
  /// The scratch M^-1 G^T (nq x m) from the scratch G, by m O(n) solves.
  void minvGTranspose(int m);
  /// R = M qddot + N - f(q, qdot, tau) - G^T lambda and r = G qddot + Gdot qdot at the
  /// workspace's current (q, qdot), for given qddot and lambda (out: r1 n, r2 m).
  void kktResidual(const ContactPoint* c, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qdot,
                   const Eigen::Ref<const Eigen::VectorXd>& tau, const Eigen::VectorXd& qddot,
                   const Eigen::VectorXd& lambda, Eigen::Ref<Eigen::VectorXd> r1,
                   Eigen::Ref<Eigen::VectorXd> r2);

  std::unique_ptr<ModelWorkspace> ws_;
  std::unique_ptr<NewtonEulerResidual> ne_;
  JacobianResidual jacobianResidual_ = JacobianResidual::NewtonEuler;
  std::optional<PassiveSpringDamper> passiveAnkle_;
  int nq_ = 0, nact_ = 0;
  int headSegment_ = -1;
  std::vector<bool> translational_;  // base translations: exact zero Jacobian columns
  // Scratch, preallocated: the hot path does not allocate.
  struct Scratch;
  std::unique_ptr<Scratch> s_;
};

}  // namespace longjump
