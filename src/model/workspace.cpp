#include "model/workspace.hpp"

#include "common/error.hpp"
#include "model/model_description.hpp"

namespace longjump {

namespace {
SimTK::Vec3 toVec3(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }

SimTK::Rotation toRotation(const Eigen::Matrix3d& R) {
  SimTK::Mat33 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R(i, j);
  return SimTK::Rotation(m, true);  // orthonormal by construction (checked by the builder)
}
}  // namespace

std::vector<SimTK::MobilizedBodyIndex> addModelBodies(const Model& model,
                                                      SimTK::SimbodyMatterSubsystem& matter) {
  const Model::Description& d = model.description();
  std::vector<SimTK::MobilizedBodyIndex> bodies;
  bodies.reserve(d.segments.size());
  for (const JointSpec& j : d.joints) {
    const SegmentInfo& s = d.segments[j.child];
    const SimTK::Vec3 com = toVec3(s.com_m);
    // MassProperties takes the inertia about the body origin (docs/pitfalls.md).
    const SimTK::Inertia central(toVec3(s.inertia_kgm2));
    SimTK::Body::Rigid body(
        SimTK::MassProperties(s.mass_kg, com, central.shiftFromMassCenter(com, s.mass_kg)));
    SimTK::MobilizedBody& parent =
        j.parent < 0 ? matter.updGround() : matter.updMobilizedBody(bodies[j.parent]);
    const SimTK::Transform X_PF(toRotation(j.R_F), toVec3(j.p_parent));
    const SimTK::Transform X_BM(toRotation(j.R_F), SimTK::Vec3(0));
    SimTK::MobilizedBodyIndex index;
    switch (j.type) {
      case MobilizerType::Bushing:
        index = SimTK::MobilizedBody::Bushing(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
        break;
      case MobilizerType::Planar:
        index = SimTK::MobilizedBody::Planar(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
        break;
      case MobilizerType::Gimbal:
        index = SimTK::MobilizedBody::Gimbal(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
        break;
      case MobilizerType::Universal:
        index = SimTK::MobilizedBody::Universal(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
        break;
      case MobilizerType::Pin:
        index = SimTK::MobilizedBody::Pin(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
        break;
      case MobilizerType::Weld:
        index = SimTK::MobilizedBody::Weld(parent, X_PF, body, X_BM).getMobilizedBodyIndex();
        break;
    }
    bodies.push_back(index);
  }
  return bodies;
}

void checkCoordinateOrder(const Model& model, const SimTK::SimbodyMatterSubsystem& matter,
                          const std::vector<SimTK::MobilizedBodyIndex>& bodies,
                          const SimTK::State& state) {
  // Our coordinate order must be Simbody's, and every mobilizer must have qdot = u.
  LONGJUMP_ASSERT(state.getNQ() == model.nq() && state.getNU() == model.nq(),
                  "Simbody q/u sizes differ from the model's coordinates");
  for (const JointSpec& j : model.description().joints) {
    const auto& mb = matter.getMobilizedBody(bodies[j.child]);
    LONGJUMP_ASSERT(mb.getNumQ(state) == j.numDofs && mb.getNumU(state) == j.numDofs,
                    "mobilizer of " + j.name + " has an unexpected number of coordinates");
    if (j.numDofs > 0)
      LONGJUMP_ASSERT(static_cast<int>(mb.getFirstQIndex(state)) == j.firstDof,
                      "coordinate order of " + j.name + " differs from Simbody's");
  }
}

ModelWorkspace::ModelWorkspace(const Model& model)
    : model_(model),
      system_(),
      matter_(system_),
      forces_(system_),
      gravity_(forces_, matter_, SimTK::Vec3(0, 0, -model.description().gravity_m_s2)) {
  bodies_ = addModelBodies(model, matter_);
  system_.realizeTopology();
  state_ = system_.getDefaultState();
  checkCoordinateOrder(model, matter_, bodies_, state_);
  system_.realize(state_, SimTK::Stage::Velocity);
}
void ModelWorkspace::setQ(const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkSize("q", model_.nq(), q.size());
  // updQ() invalidates the Position stage even for equal values: write only on change.
  const SimTK::Vector& Q0 = state_.getQ();
  bool changed = false;
  for (int i = 0; i < q.size() && !changed; ++i) changed = Q0[i] != q[i];
  if (changed) {
    SimTK::Vector& Q = state_.updQ();
    for (int i = 0; i < q.size(); ++i) Q[i] = q[i];
  }
  system_.realize(state_, SimTK::Stage::Position);
}

void ModelWorkspace::setState(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  checkSize("q", model_.nq(), q.size());
  checkSize("qdot", model_.nq(), qdot.size());
  const int n = model_.nq();
  // updQ()/updU() invalidate their stages even for equal values: write only on change,
  // so that perturbing qdot or tau in a finite-difference loop keeps the Position cache.
  const SimTK::Vector& Q0 = state_.getQ();
  bool qChanged = false;
  for (int i = 0; i < n && !qChanged; ++i) qChanged = Q0[i] != q[i];
  if (qChanged) {
    SimTK::Vector& Q = state_.updQ();
    for (int i = 0; i < n; ++i) Q[i] = q[i];
  }
  const SimTK::Vector& U0 = state_.getU();
  bool uChanged = false;
  for (int i = 0; i < n && !uChanged; ++i) uChanged = U0[i] != qdot[i];
  if (uChanged) {
    SimTK::Vector& U = state_.updU();
    for (int i = 0; i < n; ++i) U[i] = qdot[i];
  }
  system_.realize(state_, SimTK::Stage::Velocity);
}

Eigen::VectorXd ModelWorkspace::q() const {
  const SimTK::Vector& Q = state_.getQ();
  Eigen::VectorXd out(Q.size());
  for (int i = 0; i < Q.size(); ++i) out[i] = Q[i];
  return out;
}

Eigen::VectorXd ModelWorkspace::qdot() const {
  const SimTK::Vector& U = state_.getU();
  Eigen::VectorXd out(U.size());
  for (int i = 0; i < U.size(); ++i) out[i] = U[i];
  return out;
}

const SimTK::MobilizedBody& ModelWorkspace::mobilizedBody(int segment) const {
  LONGJUMP_ASSERT(segment >= 0 && segment < static_cast<int>(bodies_.size()),
                  "segment index out of range");
  return matter_.getMobilizedBody(bodies_[segment]);
}

Eigen::Vector3d ModelWorkspace::stationPosition(int segment, const Eigen::Vector3d& local) const {
  SimTK::Vec3 p = mobilizedBody(segment).findStationLocationInGround(state_, toVec3(local));
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

Eigen::Vector3d ModelWorkspace::stationVelocity(int segment, const Eigen::Vector3d& local) const {
  SimTK::Vec3 v = mobilizedBody(segment).findStationVelocityInGround(state_, toVec3(local));
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::MatrixXd ModelWorkspace::stationJacobian(int segment, const Eigen::Vector3d& local) const {
  SimTK::Matrix JS;
  matter_.calcStationJacobian(state_, bodies_.at(segment), toVec3(local), JS);
  Eigen::MatrixXd J(3, JS.ncol());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < JS.ncol(); ++j) J(i, j) = JS(i, j);
  return J;
}

namespace {
int pointSegment(const Model& m, int point) {
  const auto& ps = m.description().pointSegment;
  LONGJUMP_ASSERT(point >= 0 && point < static_cast<int>(ps.size()), "point index out of range");
  return ps[point];
}
}  // namespace

Eigen::Vector3d ModelWorkspace::pointPosition(int point) const {
  return stationPosition(pointSegment(model_, point), model_.points()[point].position_m);
}
Eigen::Vector3d ModelWorkspace::pointVelocity(int point) const {
  return stationVelocity(pointSegment(model_, point), model_.points()[point].position_m);
}
Eigen::MatrixXd ModelWorkspace::pointJacobian(int point) const {
  return stationJacobian(pointSegment(model_, point), model_.points()[point].position_m);
}

Eigen::Matrix3d ModelWorkspace::segmentRotation(int segment) const {
  const SimTK::Rotation& R = mobilizedBody(segment).getBodyRotation(state_);
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R.asMat33()(i, j);
  return out;
}

Eigen::Vector3d ModelWorkspace::segmentAngularVelocity(int segment) const {
  const SimTK::Vec3& w = mobilizedBody(segment).getBodyAngularVelocity(state_);
  return Eigen::Vector3d(w[0], w[1], w[2]);
}

Eigen::Vector3d ModelWorkspace::segmentOrigin(int segment) const {
  SimTK::Vec3 p = mobilizedBody(segment).getBodyOriginLocation(state_);
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

}  // namespace longjump
