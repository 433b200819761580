#include "experiments/synthesis_functions.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "model/workspace.hpp"

namespace longjump {

namespace {
std::vector<PointComponent> xOf(const std::vector<std::string>& points) {
  std::vector<PointComponent> out;
  for (const std::string& p : points) out.push_back({p, false, 0});
  return out;
}
}  // namespace

LandingMark::LandingMark(const Model& model, std::vector<std::string> points, int parameterIndex,
                         double boardX_m)
    : kinematics_(model, xOf(points)),
      points_(std::move(points)),
      parameterIndex_(parameterIndex),
      boardX_m_(boardX_m) {}

std::vector<std::string> LandingMark::outputNames() const {
  std::vector<std::string> out;
  for (const std::string& p : points_) out.push_back(p + "_x_minus_jump_distance");
  return out;
}

std::unique_ptr<ocp::Workspace> LandingMark::createWorkspace() const {
  return kinematics_.createWorkspace();
}

void LandingMark::calc(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x,
                       ocp::VectorIn u, ocp::VectorIn p, ocp::VectorOut out) const {
  kinematics_.calc(ws, at, x, u, p, out);
  out.array() -= boardX_m_ + p[parameterIndex_];
}

bool LandingMark::calcJacobian(ocp::Workspace& ws, const ocp::NodePoint& at, ocp::VectorIn x,
                               ocp::VectorIn u, ocp::VectorIn p, ocp::MatrixOut gx,
                               ocp::MatrixOut gu, ocp::MatrixOut gp) const {
  if (!kinematics_.calcJacobian(ws, at, x, u, p, gx, gu, gp)) return false;
  gp.col(parameterIndex_).setConstant(-1.0);
  return true;
}

PointDistanceSquared::PointDistanceSquared(const Model& model,
                                           std::vector<std::pair<std::string, std::string>> pairs)
    : model_(model), layout_(model), pairs_(std::move(pairs)) {
  for (const auto& [a, b] : pairs_) index_.push_back({model_.pointIndex(a), model_.pointIndex(b)});
}

std::vector<std::string> PointDistanceSquared::outputNames() const {
  std::vector<std::string> out;
  for (const auto& [a, b] : pairs_) out.push_back("distance2_" + a + "_" + b);
  return out;
}

std::unique_ptr<ocp::Workspace> PointDistanceSquared::createWorkspace() const {
  return std::make_unique<KinematicsWorkspace>(model_);
}

void PointDistanceSquared::calc(ocp::Workspace& wsBase, const ocp::NodePoint&, ocp::VectorIn x,
                                ocp::VectorIn, ocp::VectorIn, ocp::VectorOut out) const {
  ModelWorkspace& ws = kinematicsWorkspace(wsBase);
  ws.setState(layout_.q(x), layout_.qdot(x));
  for (size_t i = 0; i < index_.size(); ++i)
    out[i] = (ws.pointPosition(index_[i].first) - ws.pointPosition(index_[i].second)).squaredNorm();
}

bool PointDistanceSquared::calcJacobian(ocp::Workspace& wsBase, const ocp::NodePoint&,
                                        ocp::VectorIn x, ocp::VectorIn, ocp::VectorIn,
                                        ocp::MatrixOut gx, ocp::MatrixOut, ocp::MatrixOut) const {
  ModelWorkspace& ws = kinematicsWorkspace(wsBase);
  ws.setState(layout_.q(x), layout_.qdot(x));
  for (size_t i = 0; i < index_.size(); ++i) {
    const auto [a, b] = index_[i];
    const Eigen::Vector3d d = ws.pointPosition(a) - ws.pointPosition(b);
    // d|d|^2/dq = 2 d^T (J_a - J_b)
    gx.block(i, layout_.qOffset(), 1, layout_.nq()) =
        2.0 * d.transpose() * (ws.pointJacobian(a) - ws.pointJacobian(b));
  }
  return true;
}

SagittalSegmentAngle::SagittalSegmentAngle(const Model& model, const std::string& segment,
                                           double weight)
    : layout_(model), coefficients_(Eigen::VectorXd::Zero(model.nq())), name_(segment + "_angle") {
  const int start = model.segmentIndex(segment);
  for (int s = start; s >= 0;) {
    const SegmentInfo& info = model.segments()[s];
    for (int k = 0; k < model.nq(); ++k) {
      const DofInfo& d = model.dofs()[k];
      if (d.segment != info.name || d.kind != DofKind::Rotational) continue;
      // A y axis in the parent's frame is the world's y in the plane: the angles add.
      if (std::abs(std::abs(d.axis.y()) - 1.0) > 1e-12)
        throw InputError(model.name(), segment,
                         "the absolute angle of this segment is a sum of sagittal angles only "
                         "when every joint from the ground to it turns about y (2d+); " +
                             d.name + " does not");
      coefficients_[k] = weight * d.axis.y();
    }
    s = info.parent.empty() ? -1 : model.segmentIndex(info.parent);
  }
}

void SagittalSegmentAngle::calc(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn x,
                                ocp::VectorIn, ocp::VectorIn, ocp::VectorOut out) const {
  out[0] = coefficients_.dot(layout_.q(x));
}

bool SagittalSegmentAngle::calcJacobian(ocp::Workspace&, const ocp::NodePoint&, ocp::VectorIn,
                                        ocp::VectorIn, ocp::VectorIn, ocp::MatrixOut gx,
                                        ocp::MatrixOut, ocp::MatrixOut) const {
  gx.block(0, layout_.qOffset(), 1, layout_.nq()) = coefficients_.transpose();
  return true;
}

CentreOfMassVelocity::CentreOfMassVelocity(const Model& model, int axis)
    : model_(model), layout_(model), totalMass_kg_(model.totalMass()), axis_(axis) {
  LONGJUMP_ASSERT(axis >= 0 && axis <= 2, "a centre-of-mass velocity axis is 0, 1 or 2");
}

std::unique_ptr<ocp::Workspace> CentreOfMassVelocity::createWorkspace() const {
  return std::make_unique<KinematicsWorkspace>(model_);
}

double CentreOfMassVelocity::velocity(ModelWorkspace& ws) const {
  // setState realises the velocity stage.
  return ws.matter().calcSystemMassCenterVelocityInGround(ws.state())[axis_];
}

void CentreOfMassVelocity::calc(ocp::Workspace& wsBase, const ocp::NodePoint&, ocp::VectorIn x,
                                ocp::VectorIn, ocp::VectorIn, ocp::VectorOut out) const {
  ModelWorkspace& ws = kinematicsWorkspace(wsBase);
  ws.setState(layout_.q(x), layout_.qdot(x));
  out[0] = velocity(ws);
}

bool CentreOfMassVelocity::calcJacobian(ocp::Workspace& wsBase, const ocp::NodePoint&,
                                        ocp::VectorIn x, ocp::VectorIn, ocp::VectorIn,
                                        ocp::MatrixOut gx, ocp::MatrixOut, ocp::MatrixOut) const {
  ModelWorkspace& ws = kinematicsWorkspace(wsBase);
  const int n = layout_.nq();
  const auto q = layout_.q(x), qd = layout_.qdot(x);
  ws.setState(q, qd);
  const std::vector<SegmentInfo>& segments = model_.segments();
  Eigen::RowVectorXd dv = Eigen::RowVectorXd::Zero(n);
  for (size_t i = 0; i < segments.size(); ++i)
    dv +=
        segments[i].mass_kg * ws.stationJacobian(static_cast<int>(i), segments[i].com_m).row(axis_);
  gx.block(0, layout_.qdotOffset(), 1, n) = dv / totalMass_kg_;
  const double base = velocity(ws);
  Eigen::VectorXd qp = q;
  for (int j = 0; j < n; ++j) {
    const double h = 1e-7 * std::max(1.0, std::abs(q[j]));
    qp[j] = q[j] + h;
    ws.setState(qp, qd);
    gx(0, layout_.qOffset() + j) = (velocity(ws) - base) / h;
    qp[j] = q[j];
  }
  return true;
}

std::shared_ptr<const ocp::PointFunction> makeNegatedParameter(int parameterIndex,
                                                               const std::string& name) {
  return std::make_shared<const ocp::LambdaPointFunction>(
      1,
      [parameterIndex](const ocp::PointArgs& a, ocp::VectorOut r) { r[0] = -a.p[parameterIndex]; },
      [parameterIndex](const ocp::PointArgs&, ocp::PointJacobian& j) {
        j.p(0, parameterIndex) = -1.0;
      },
      std::vector<std::string>{name});
}

}  // namespace longjump
