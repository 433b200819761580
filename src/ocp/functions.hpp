#pragma once
// Functions of the problem other than the dynamics: node functions (path constraints,
// least-squares residuals, Lagrange integrands), point functions that couple nodes of any
// phases (point constraints, Mayer terms) and transition (jump) maps between phases.
// Same rules as PhaseDynamics: objects are immutable and shared by threads; mutable state
// goes into a Workspace created once per thread. Jacobians are optional (return false); the
// engine then differentiates by central differences scaled with the variables' typical values.
// Lambda-based implementations at the end make small problems (tests, examples) short.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ocp/dynamics.hpp"

namespace longjump::ocp {

/// Where a node function is evaluated: phase index, node index within the phase (for a
/// Lagrange integrand: the interval index) and absolute time.
struct NodePoint {
  int phase = 0;
  int node = 0;
  double t = 0.0;
};

/// g(t, x, u, p) at one node of one phase. p is the full (global) parameter vector.
/// At the last node of a phase with piecewise-constant controls, u is the last interval's
/// control.
class NodeFunction {
 public:
  virtual ~NodeFunction() = default;
  virtual int numOutputs() const = 0;
  /// Defaults to "0", "1", ...
  virtual std::vector<std::string> outputNames() const;
  /// If true the engine differentiates in t (central differences) for free durations.
  virtual bool dependsOnTime() const { return false; }
  virtual std::unique_ptr<Workspace> createWorkspace() const {
    return std::make_unique<Workspace>();
  }
  virtual void calc(Workspace& ws, const NodePoint& at, VectorIn x, VectorIn u, VectorIn p,
                    VectorOut out) const = 0;
  /// gx (n x nx), gu (n x nu), gp (n x np), preallocated and zero-filled.
  virtual bool calcJacobian(Workspace& /*ws*/, const NodePoint& /*at*/, VectorIn /*x*/,
                            VectorIn /*u*/, VectorIn /*p*/, MatrixOut /*gx*/, MatrixOut /*gu*/,
                            MatrixOut /*gp*/) const {
    return false;
  }
};

/// A reference to a node: phase index and node index; negative nodes count from the end
/// (-1 is the last node of the phase).
struct NodeRef {
  int phase = 0;
  int node = 0;
};

/// Values at the nodes a point function refers to, in the order of its NodeRef list.
struct PointArgs {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
  std::vector<Eigen::VectorXd> u;
  Eigen::VectorXd p;  ///< full parameter vector
};

/// Jacobian of a point function, preallocated and zero-filled by the engine:
/// x[i] is n x nx_i, u[i] is n x nu_i, t[i] is n (used only if dependsOnTime()), p is n x np.
struct PointJacobian {
  std::vector<Eigen::MatrixXd> x;
  std::vector<Eigen::MatrixXd> u;
  std::vector<Eigen::VectorXd> t;
  Eigen::MatrixXd p;
};

/// r(t_0, x_0, u_0, ..., t_k, x_k, u_k, p) over any nodes of any phases (or none: a function
/// of the parameters only).
class PointFunction {
 public:
  virtual ~PointFunction() = default;
  virtual int numOutputs() const = 0;
  virtual std::vector<std::string> outputNames() const;
  virtual bool dependsOnTime() const { return false; }
  virtual std::unique_ptr<Workspace> createWorkspace() const {
    return std::make_unique<Workspace>();
  }
  virtual void calc(Workspace& ws, const PointArgs& args, VectorOut out) const = 0;
  virtual bool calcJacobian(Workspace& /*ws*/, const PointArgs& /*args*/,
                            PointJacobian& /*jac*/) const {
    return false;
  }
};

/// Zero-length transition phase between two phases: x+ = c(x-, p) (e.g. an inelastic impact).
/// p is the map's own parameter vector (Transition::parameterMap onto the global ones).
class TransitionMap {
 public:
  virtual ~TransitionMap() = default;
  virtual int numStatesIn() const = 0;
  virtual int numStatesOut() const = 0;
  virtual int numParameters() const { return 0; }
  virtual std::unique_ptr<Workspace> createWorkspace() const {
    return std::make_unique<Workspace>();
  }
  virtual void calc(Workspace& ws, VectorIn xMinus, VectorIn p, VectorOut xPlus) const = 0;
  /// jx (nout x nin), jp (nout x np), preallocated and zero-filled.
  virtual bool calcJacobian(Workspace& /*ws*/, VectorIn /*xMinus*/, VectorIn /*p*/,
                            MatrixOut /*jx*/, MatrixOut /*jp*/) const {
    return false;
  }
};

// ---------------------------------------------------------------------------------------
// Stateless implementations from std::function (no workspace); Jacobians optional.

class LambdaDynamics final : public PhaseDynamics {
 public:
  using Rhs = std::function<void(double t, VectorIn x, VectorIn u, VectorIn p, VectorOut xdot)>;
  using Jacobian = std::function<void(double t, VectorIn x, VectorIn u, VectorIn p, MatrixOut fx,
                                      MatrixOut fu, MatrixOut fp)>;
  LambdaDynamics(int nx, int nu, int np, Rhs rhs, Jacobian jacobian = {},
                 std::vector<std::string> stateNames = {},
                 std::vector<std::string> controlNames = {}, bool timeDependent = false);
  int numStates() const override { return nx_; }
  int numControls() const override { return nu_; }
  int numParameters() const override { return np_; }
  std::vector<std::string> stateNames() const override;
  std::vector<std::string> controlNames() const override;
  bool isTimeDependent() const override { return timeDependent_; }
  std::unique_ptr<Workspace> createWorkspace() const override;
  void calcRhs(Workspace&, double t, VectorIn x, VectorIn u, VectorIn p,
               VectorOut xdot) const override;
  bool calcJacobian(Workspace&, double t, VectorIn x, VectorIn u, VectorIn p, MatrixOut fx,
                    MatrixOut fu, MatrixOut fp) const override;

 private:
  int nx_, nu_, np_;
  Rhs rhs_;
  Jacobian jacobian_;
  std::vector<std::string> stateNames_, controlNames_;
  bool timeDependent_;
};

class LambdaNodeFunction final : public NodeFunction {
 public:
  using Calc =
      std::function<void(const NodePoint& at, VectorIn x, VectorIn u, VectorIn p, VectorOut out)>;
  using Jacobian = std::function<void(const NodePoint& at, VectorIn x, VectorIn u, VectorIn p,
                                      MatrixOut gx, MatrixOut gu, MatrixOut gp)>;
  LambdaNodeFunction(int n, Calc calc, Jacobian jacobian = {},
                     std::vector<std::string> outputNames = {}, bool timeDependent = false);
  int numOutputs() const override { return n_; }
  std::vector<std::string> outputNames() const override;
  bool dependsOnTime() const override { return timeDependent_; }
  void calc(Workspace&, const NodePoint& at, VectorIn x, VectorIn u, VectorIn p,
            VectorOut out) const override;
  bool calcJacobian(Workspace&, const NodePoint& at, VectorIn x, VectorIn u, VectorIn p,
                    MatrixOut gx, MatrixOut gu, MatrixOut gp) const override;

 private:
  int n_;
  Calc calc_;
  Jacobian jacobian_;
  std::vector<std::string> names_;
  bool timeDependent_;
};

class LambdaPointFunction final : public PointFunction {
 public:
  using Calc = std::function<void(const PointArgs& args, VectorOut out)>;
  using Jacobian = std::function<void(const PointArgs& args, PointJacobian& jac)>;
  LambdaPointFunction(int n, Calc calc, Jacobian jacobian = {},
                      std::vector<std::string> outputNames = {}, bool timeDependent = false);
  int numOutputs() const override { return n_; }
  std::vector<std::string> outputNames() const override;
  bool dependsOnTime() const override { return timeDependent_; }
  void calc(Workspace&, const PointArgs& args, VectorOut out) const override;
  bool calcJacobian(Workspace&, const PointArgs& args, PointJacobian& jac) const override;

 private:
  int n_;
  Calc calc_;
  Jacobian jacobian_;
  std::vector<std::string> names_;
  bool timeDependent_;
};

class LambdaTransition final : public TransitionMap {
 public:
  using Calc = std::function<void(VectorIn xMinus, VectorIn p, VectorOut xPlus)>;
  using Jacobian = std::function<void(VectorIn xMinus, VectorIn p, MatrixOut jx, MatrixOut jp)>;
  LambdaTransition(int nin, int nout, int np, Calc calc, Jacobian jacobian = {});
  int numStatesIn() const override { return nin_; }
  int numStatesOut() const override { return nout_; }
  int numParameters() const override { return np_; }
  void calc(Workspace&, VectorIn xMinus, VectorIn p, VectorOut xPlus) const override;
  bool calcJacobian(Workspace&, VectorIn xMinus, VectorIn p, MatrixOut jx,
                    MatrixOut jp) const override;

 private:
  int nin_, nout_, np_;
  Calc calc_;
  Jacobian jacobian_;
};

}  // namespace longjump::ocp
