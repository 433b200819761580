#include "experiments/ocp_functions.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "common/spline.hpp"
#include "model/workspace.hpp"

namespace longjump {

// --- tracking ---------------------------------------------------------------------------

TrackingResidual::TrackingResidual(const Model& model,
                                   std::shared_ptr<const CubicSplineSet> reference,
                                   Eigen::VectorXd weights)
    : layout_(model), reference_(std::move(reference)), weights_(std::move(weights)) {
  LONGJUMP_ASSERT(reference_ && reference_->size() == model.nq(), "reference spline size");
  LONGJUMP_ASSERT(weights_.size() == model.nq(), "tracking weight size");
  for (const DofInfo& d : model.dofs()) names_.push_back(d.name);
}

void TrackingResidual::calc(ocp::Workspace&, const ocp::NodePoint& at, ocp::VectorIn x,
                            ocp::VectorIn, ocp::VectorIn, ocp::VectorOut out) const {
  out = weights_.cwiseProduct(layout_.q(x) - reference_->value(at.t));
}

bool TrackingResidual::calcJacobian(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn,
                                    ocp::VectorIn, ocp::VectorIn, ocp::MatrixOut gx, ocp::MatrixOut,
                                    ocp::MatrixOut) const {
  for (int i = 0; i < layout_.nq(); ++i) gx(i, layout_.qOffset() + i) = weights_[i];
  return true;
}

// --- control regularisation -------------------------------------------------------------

TorqueStates::TorqueStates(const StateLayout& layout) : layout_(layout) {
  const std::vector<std::string> all = layout.names();
  names_.assign(all.begin() + layout.tauOffset(), all.begin() + layout.tauOffset() + layout.nact());
}

void TorqueStates::calc(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn x, ocp::VectorIn,
                        ocp::VectorIn, ocp::VectorOut out) const {
  out = layout_.tau(x);
}

bool TorqueStates::calcJacobian(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn,
                                ocp::VectorIn, ocp::VectorIn, ocp::MatrixOut gx, ocp::MatrixOut,
                                ocp::MatrixOut) const {
  gx.middleCols(layout_.tauOffset(), layout_.nact()).setIdentity();
  return true;
}

ControlResidual::ControlResidual(const StateLayout& layout) : layout_(layout) {}

void ControlResidual::calc(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn, ocp::VectorIn u,
                           ocp::VectorIn, ocp::VectorOut out) const {
  out = u;
}

bool ControlResidual::calcJacobian(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn,
                                   ocp::VectorIn, ocp::VectorIn, ocp::MatrixOut, ocp::MatrixOut gu,
                                   ocp::MatrixOut) const {
  gu.setIdentity();
  return true;
}

// --- contact force ----------------------------------------------------------------------

Eigen::VectorXd selectParameters(const std::vector<int>& map, ocp::VectorIn p) {
  Eigen::VectorXd out(map.size());
  for (size_t i = 0; i < map.size(); ++i) out[i] = p[map[i]];
  return out;
}

ContactForceCombination::ContactForceCombination(
    std::shared_ptr<const LongJumpPhaseDynamics> contact, std::vector<int> parameterMap)
    : contact_(std::move(contact)), parameterMap_(std::move(parameterMap)) {
  LONGJUMP_ASSERT(contact_ && contact_->contact(), "a contact force needs a contact phase");
  LONGJUMP_ASSERT(static_cast<int>(parameterMap_.size()) == contact_->numParameters(),
                  "contact force parameter map size");
}

const std::vector<int>& ContactForceCombination::axes() const { return contact_->contact()->axes; }

void ContactForceCombination::setCombinations(Eigen::MatrixXd weights,
                                              std::vector<std::string> names) {
  LONGJUMP_ASSERT(weights.cols() == contact_->contact()->size() &&
                      weights.rows() == static_cast<int>(names.size()),
                  "contact force combinations");
  weights_ = std::move(weights);
  names_ = std::move(names);
}

std::unique_ptr<ocp::Workspace> ContactForceCombination::createWorkspace() const {
  return contact_->createWorkspace();
}

void ContactForceCombination::calc(ocp::Workspace& ws, const ocp::NodePoint&, ocp::VectorIn x,
                                   ocp::VectorIn, ocp::VectorIn p, ocp::VectorOut out) const {
  Eigen::VectorXd lambda(contact_->contact()->size());
  contact_->calcContactForce(ws, x, selectParameters(parameterMap_, p), lambda);
  out = weights_ * lambda;
}

bool ContactForceCombination::calcJacobian(ocp::Workspace& ws, const ocp::NodePoint&,
                                           ocp::VectorIn x, ocp::VectorIn, ocp::VectorIn p,
                                           ocp::MatrixOut gx, ocp::MatrixOut,
                                           ocp::MatrixOut gp) const {
  const int m = contact_->contact()->size();
  Eigen::MatrixXd dx(m, x.size()), dp(m, parameterMap_.size());
  dx.setZero();
  dp.setZero();
  contact_->calcContactForceJacobian(ws, x, selectParameters(parameterMap_, p), dx, dp);
  gx = weights_ * dx;
  for (size_t i = 0; i < parameterMap_.size(); ++i)
    gp.col(parameterMap_[i]) += weights_ * dp.col(i);
  return true;
}

namespace {
const char* const kAxisName[] = {"x", "y", "z"};

int verticalRow(const std::vector<int>& axes) {
  const int z = static_cast<int>(std::find(axes.begin(), axes.end(), 2) - axes.begin());
  LONGJUMP_ASSERT(z < static_cast<int>(axes.size()), "contact without a vertical axis");
  return z;
}
}  // namespace

VerticalContactForce::VerticalContactForce(std::shared_ptr<const LongJumpPhaseDynamics> contact,
                                           std::vector<int> parameterMap)
    : ContactForceCombination(contact, std::move(parameterMap)) {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(1, static_cast<int>(axes().size()));
  w(0, verticalRow(axes())) = 1.0;
  setCombinations(std::move(w), {contact->contact()->name + "_grf_z"});
}

FrictionCone::FrictionCone(std::shared_ptr<const LongJumpPhaseDynamics> contact,
                           std::vector<int> parameterMap, double mu)
    : ContactForceCombination(contact, std::move(parameterMap)) {
  const int m = static_cast<int>(axes().size()), z = verticalRow(axes());
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(2 * (m - 1), m);
  std::vector<std::string> names;
  int row = 0;
  for (int k = 0; k < m; ++k) {
    if (k == z) continue;
    for (const double sign : {-1.0, 1.0}) {
      w(row, z) = mu;
      w(row, k) = sign;
      names.push_back(contact->contact()->name +
                      (sign < 0 ? "_friction_minus_" : "_friction_plus_") + kAxisName[axes()[k]]);
      ++row;
    }
  }
  setCombinations(std::move(w), std::move(names));
}

// --- point kinematics -------------------------------------------------------------------

std::string PointComponent::name() const {
  static const char* const axisName[] = {"x", "y", "z"};
  return point + (rollRadius_m > 0 ? "_rolling" : "") + (velocity ? "_v" : "_") + axisName[axis];
}

ModelWorkspace& kinematicsWorkspace(ocp::Workspace& ws) {
  auto* k = dynamic_cast<KinematicsWorkspace*>(&ws);
  LONGJUMP_ASSERT(k, "workspace was not created by a kinematic node function");
  return k->ws;
}

PointKinematics::PointKinematics(const Model& model, std::vector<PointComponent> components)
    : model_(model), layout_(model), components_(std::move(components)) {
  for (const PointComponent& c : components_) {
    LONGJUMP_ASSERT(c.axis >= 0 && c.axis < 3, "point component axis");
    LONGJUMP_ASSERT(c.rollRadius_m >= 0 && !(c.rollRadius_m > 0 && c.velocity && c.axis != 2),
                    "a rolling contact's point kinematics: its position or vertical velocity");
    const ContactPoint contact = ContactPoint::of(model_, c.point, c.rollRadius_m);
    segment_.push_back(contact.segment);
    station_.push_back(contact.centre);
  }
}

std::vector<std::string> PointKinematics::outputNames() const {
  std::vector<std::string> out;
  for (const PointComponent& c : components_) out.push_back(c.name());
  return out;
}

std::unique_ptr<ocp::Workspace> PointKinematics::createWorkspace() const {
  return std::make_unique<KinematicsWorkspace>(model_);
}

void PointKinematics::calc(ocp::Workspace& wsBase, const ocp::NodePoint&, ocp::VectorIn x,
                           ocp::VectorIn, ocp::VectorIn, ocp::VectorOut out) const {
  ModelWorkspace& ws = kinematicsWorkspace(wsBase);
  ws.setState(layout_.q(x), layout_.qdot(x));
  for (size_t i = 0; i < components_.size(); ++i) {
    const PointComponent& c = components_[i];
    // The lowest point of a rolling sphere is R below its centre; v_C,z is its vertical
    // velocity (the sphere's rotation moves it horizontally only).
    out[i] = c.velocity ? ws.stationVelocity(segment_[i], station_[i])[c.axis]
                        : ws.stationPosition(segment_[i], station_[i])[c.axis] -
                              (c.axis == 2 ? c.rollRadius_m : 0.0);
  }
}

bool PointKinematics::calcJacobian(ocp::Workspace& wsBase, const ocp::NodePoint&, ocp::VectorIn x,
                                   ocp::VectorIn, ocp::VectorIn, ocp::MatrixOut gx, ocp::MatrixOut,
                                   ocp::MatrixOut) const {
  ModelWorkspace& ws = kinematicsWorkspace(wsBase);
  const int n = layout_.nq();
  const auto q = layout_.q(x), qd = layout_.qdot(x);
  ws.setState(q, qd);
  bool anyVelocity = false;
  Eigen::VectorXd base(components_.size());
  for (size_t i = 0; i < components_.size(); ++i) {
    const PointComponent& c = components_[i];
    // Every mobilizer has qdot = u (model/workspace.hpp), so dp/dq = dv/dqdot = J.
    const Eigen::MatrixXd J = ws.stationJacobian(segment_[i], station_[i]);
    if (c.velocity) {
      gx.block(i, layout_.qdotOffset(), 1, n) = J.row(c.axis);
      base[i] = ws.stationVelocity(segment_[i], station_[i])[c.axis];
      anyVelocity = true;
    } else {
      gx.block(i, layout_.qOffset(), 1, n) = J.row(c.axis);
    }
  }
  if (!anyVelocity) return true;
  // d(J(q) qdot)/dq: forward differences of the velocity (one O(n) kinematics pass each).
  Eigen::VectorXd qp = q;
  for (int j = 0; j < n; ++j) {
    const double h = 1e-7 * std::max(1.0, std::abs(q[j]));
    qp[j] = q[j] + h;
    ws.setState(qp, qd);
    for (size_t i = 0; i < components_.size(); ++i) {
      const PointComponent& c = components_[i];
      if (!c.velocity) continue;
      gx(i, layout_.qOffset() + j) =
          (ws.stationVelocity(segment_[i], station_[i])[c.axis] - base[i]) / h;
    }
    qp[j] = q[j];
  }
  return true;
}

}  // namespace longjump
