#include "ocp/functions.hpp"

#include "common/error.hpp"

namespace longjump::ocp {

std::vector<std::string> defaultNames(const std::string& prefix, int n) {
  std::vector<std::string> names;
  names.reserve(n);
  for (int i = 0; i < n; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

std::vector<std::string> PhaseDynamics::stateNames() const {
  return defaultNames("x", numStates());
}
std::vector<std::string> PhaseDynamics::controlNames() const {
  return defaultNames("u", numControls());
}
std::vector<std::string> PhaseDynamics::parameterNames() const {
  return defaultNames("p", numParameters());
}
std::vector<std::string> NodeFunction::outputNames() const {
  return defaultNames("", numOutputs());
}
std::vector<std::string> PointFunction::outputNames() const {
  return defaultNames("", numOutputs());
}

namespace {
std::vector<std::string> namesOrDefault(const std::vector<std::string>& names,
                                        const std::string& prefix, int n, const char* what) {
  if (names.empty()) return defaultNames(prefix, n);
  checkSize(what, n, static_cast<long>(names.size()));
  return names;
}
}  // namespace

// --- LambdaDynamics ---------------------------------------------------------------------

LambdaDynamics::LambdaDynamics(int nx, int nu, int np, Rhs rhs, Jacobian jacobian,
                               std::vector<std::string> stateNames,
                               std::vector<std::string> controlNames, bool timeDependent)
    : nx_(nx),
      nu_(nu),
      np_(np),
      rhs_(std::move(rhs)),
      jacobian_(std::move(jacobian)),
      stateNames_(namesOrDefault(stateNames, "x", nx, "LambdaDynamics state names")),
      controlNames_(namesOrDefault(controlNames, "u", nu, "LambdaDynamics control names")),
      timeDependent_(timeDependent) {
  if (!rhs_) throw InputError("LambdaDynamics: no right-hand side given");
}

std::vector<std::string> LambdaDynamics::stateNames() const { return stateNames_; }
std::vector<std::string> LambdaDynamics::controlNames() const { return controlNames_; }
std::unique_ptr<Workspace> LambdaDynamics::createWorkspace() const {
  return std::make_unique<Workspace>();
}
void LambdaDynamics::calcRhs(Workspace&, double t, VectorIn x, VectorIn u, VectorIn p,
                             VectorOut xdot) const {
  rhs_(t, x, u, p, xdot);
}
bool LambdaDynamics::calcJacobian(Workspace&, double t, VectorIn x, VectorIn u, VectorIn p,
                                  MatrixOut fx, MatrixOut fu, MatrixOut fp) const {
  if (!jacobian_) return false;
  jacobian_(t, x, u, p, fx, fu, fp);
  return true;
}

// --- LambdaNodeFunction -----------------------------------------------------------------

LambdaNodeFunction::LambdaNodeFunction(int n, Calc calc, Jacobian jacobian,
                                       std::vector<std::string> outputNames, bool timeDependent)
    : n_(n),
      calc_(std::move(calc)),
      jacobian_(std::move(jacobian)),
      names_(namesOrDefault(outputNames, "", n, "LambdaNodeFunction output names")),
      timeDependent_(timeDependent) {
  if (!calc_) throw InputError("LambdaNodeFunction: no function given");
}
std::vector<std::string> LambdaNodeFunction::outputNames() const { return names_; }
void LambdaNodeFunction::calc(Workspace&, const NodePoint& at, VectorIn x, VectorIn u, VectorIn p,
                              VectorOut out) const {
  calc_(at, x, u, p, out);
}
bool LambdaNodeFunction::calcJacobian(Workspace&, const NodePoint& at, VectorIn x, VectorIn u,
                                      VectorIn p, MatrixOut gx, MatrixOut gu, MatrixOut gp) const {
  if (!jacobian_) return false;
  jacobian_(at, x, u, p, gx, gu, gp);
  return true;
}

// --- LambdaPointFunction ----------------------------------------------------------------

LambdaPointFunction::LambdaPointFunction(int n, Calc calc, Jacobian jacobian,
                                         std::vector<std::string> outputNames, bool timeDependent)
    : n_(n),
      calc_(std::move(calc)),
      jacobian_(std::move(jacobian)),
      names_(namesOrDefault(outputNames, "", n, "LambdaPointFunction output names")),
      timeDependent_(timeDependent) {
  if (!calc_) throw InputError("LambdaPointFunction: no function given");
}
std::vector<std::string> LambdaPointFunction::outputNames() const { return names_; }
void LambdaPointFunction::calc(Workspace&, const PointArgs& args, VectorOut out) const {
  calc_(args, out);
}
bool LambdaPointFunction::calcJacobian(Workspace&, const PointArgs& args,
                                       PointJacobian& jac) const {
  if (!jacobian_) return false;
  jacobian_(args, jac);
  return true;
}

// --- LambdaTransition -------------------------------------------------------------------

LambdaTransition::LambdaTransition(int nin, int nout, int np, Calc calc, Jacobian jacobian)
    : nin_(nin), nout_(nout), np_(np), calc_(std::move(calc)), jacobian_(std::move(jacobian)) {
  if (!calc_) throw InputError("LambdaTransition: no map given");
}
void LambdaTransition::calc(Workspace&, VectorIn xMinus, VectorIn p, VectorOut xPlus) const {
  calc_(xMinus, p, xPlus);
}
bool LambdaTransition::calcJacobian(Workspace&, VectorIn xMinus, VectorIn p, MatrixOut jx,
                                    MatrixOut jp) const {
  if (!jacobian_) return false;
  jacobian_(xMinus, p, jx, jp);
  return true;
}

}  // namespace longjump::ocp
