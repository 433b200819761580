#include "dynamics/newton_euler.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "common/error.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "model/model_description.hpp"

namespace longjump {

namespace {
// The elementary chain of a mobilizer as (prismatic, axis, q offset), in the order the
// frames move: Simbody's Planar is q = (rz, tx, ty) with X_FM = (Rz, (tx, ty, 0)), its Bushing
// q = (rx, ry, rz, tx, ty, tz) with X_FM = (R_xyz body-fixed, (tx, ty, tz) in F).
struct Elementary {
  bool prismatic;
  int axis, q;
};
std::vector<Elementary> chainOf(MobilizerType type) {
  switch (type) {
    case MobilizerType::Pin:
      return {{false, 2, 0}};
    case MobilizerType::Universal:
      return {{false, 0, 0}, {false, 1, 1}};
    case MobilizerType::Gimbal:
      return {{false, 0, 0}, {false, 1, 1}, {false, 2, 2}};
    case MobilizerType::Planar:
      return {{true, 0, 1}, {true, 1, 2}, {false, 2, 0}};
    case MobilizerType::Bushing:
      return {{true, 0, 3},  {true, 1, 4},  {true, 2, 5},
              {false, 0, 0}, {false, 1, 1}, {false, 2, 2}};
    case MobilizerType::Weld:
      return {};
  }
  return {};
}

// R times the elementary rotation about its own axis `axis` by angle q (body-fixed).
void rotateAbout(Eigen::Matrix3d& R, int axis, double q) {
  const double c = std::cos(q), s = std::sin(q);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;  // the plane the rotation turns
  const Eigen::Vector3d ci = R.col(i), cj = R.col(j);
  R.col(i) = c * ci + s * cj;
  R.col(j) = -s * ci + c * cj;
}
}  // namespace

NewtonEulerResidual::NewtonEulerResidual(const Model& model) {
  const Model::Description& d = model.description();
  bodies_.resize(d.segments.size());
  for (const JointSpec& j : d.joints) {
    LONGJUMP_ASSERT(
        j.child >= 0 && j.child < static_cast<int>(bodies_.size()) && j.parent < j.child,
        "NewtonEulerResidual: segments must come after their parents");
    Body& b = bodies_[j.child];
    b.parent = j.parent;
    b.R_F = j.R_F;
    b.p_parent = j.p_parent;
    const auto chain = chainOf(j.type);
    LONGJUMP_ASSERT(static_cast<int>(chain.size()) == j.numDofs,
                    "NewtonEulerResidual: mobilizer of " + j.name + " has an unexpected size");
    for (const Elementary& e : chain) b.joints.push_back({e.prismatic, e.axis, j.firstDof + e.q});
    const SegmentInfo& s = d.segments[j.child];
    b.mass = s.mass_kg;
    b.com = s.com_m;
    b.inertia = s.inertia_kgm2;
  }
  axes_.assign(model.nq(), Eigen::Vector3d::Zero());
  dofBody_.assign(model.nq(), -1);
  dofPrismatic_.assign(model.nq(), false);
  path_.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].parent >= 0) path_[i] = path_[bodies_[i].parent];
    for (const ElementaryJoint& e : bodies_[i].joints) {
      dofBody_[e.dof] = static_cast<int>(i);
      dofPrismatic_[e.dof] = e.prismatic;
      path_[i].push_back(e.dof);
    }
  }
  st_.resize(bodies_.size());
  gravity_ = Eigen::Vector3d(0, 0, -d.gravity_m_s2);
}

void NewtonEulerResidual::positions(const Eigen::Ref<const Eigen::VectorXd>& q) {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    BodyState& s = st_[i];
    const Eigen::Matrix3d Rp = b.parent < 0 ? Eigen::Matrix3d::Identity() : st_[b.parent].R;
    const Eigen::Vector3d op = b.parent < 0 ? Eigen::Vector3d::Zero() : st_[b.parent].o;
    Eigen::Matrix3d R = Rp * b.R_F;  // frame F, then M as the elementary joints move it
    Eigen::Vector3d o = op + Rp * b.p_parent;
    for (const ElementaryJoint& e : b.joints) {
      axes_[e.dof] = R.col(e.axis);
      if (e.prismatic)
        o += q[e.dof] * R.col(e.axis);
      else
        rotateAbout(R, e.axis, q[e.dof]);
    }
    s.R.noalias() = R * b.R_F.transpose();  // X_BM = (R_F, 0): the body frame from M
    s.o = o;
    s.d = o - op;
    s.comOffset.noalias() = s.R * b.com;
    s.inertiaWorld.noalias() = s.R * b.inertia.asDiagonal() * s.R.transpose();
  }
  qCached_ = q;
  positionsValid_ = true;
}

void NewtonEulerResidual::evaluate(const ContactPoint* c,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd,
                                   const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                   const Eigen::Ref<const Eigen::VectorXd>& f,
                                   const Eigen::Ref<const Eigen::VectorXd>& lambda,
                                   Eigen::Ref<Eigen::VectorXd> r1, Eigen::Ref<Eigen::VectorXd> r2) {
  ensurePositions(q);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  // Outward: velocities and accelerations of the body origins.
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    BodyState& s = st_[i];
    const Eigen::Vector3d& wp = b.parent < 0 ? zero : st_[b.parent].omega;
    const Eigen::Vector3d& vp = b.parent < 0 ? zero : st_[b.parent].v;
    const Eigen::Vector3d& ap = b.parent < 0 ? zero : st_[b.parent].alpha;
    const Eigen::Vector3d& lp = b.parent < 0 ? zero : st_[b.parent].a;
    Eigen::Vector3d w = wp, al = ap;
    s.v = vp + wp.cross(s.d);
    s.a = lp + ap.cross(s.d) + wp.cross(wp.cross(s.d));
    for (const ElementaryJoint& e : b.joints) {
      const Eigen::Vector3d& ax = axes_[e.dof];
      if (e.prismatic) {
        // An axis fixed in the parent: d/dt (ax qd) = ax qdd + wp x ax qd, and the same again
        // from wp x d as d grows along ax. (Only the floating base translates, and its parent,
        // the ground, does not turn: no model exercises this term.)
        s.v += qd[e.dof] * ax;
        s.a += qdd[e.dof] * ax + 2 * qd[e.dof] * wp.cross(ax);
      } else {
        // The axis turns with the frame the earlier rotations moved (angular velocity w).
        al += qdd[e.dof] * ax + qd[e.dof] * w.cross(ax);
        w += qd[e.dof] * ax;
      }
    }
    s.omega = w;
    s.alpha = al;
  }
  // The body's own Newton-Euler equations: the wrench its joint must supply, about o.
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    BodyState& s = st_[i];
    const Eigen::Vector3d& cm = s.comOffset;
    const Eigen::Vector3d acom = s.a + s.alpha.cross(cm) + s.omega.cross(s.omega.cross(cm));
    s.f = b.mass * (acom - gravity_);
    s.n = s.inertiaWorld * s.alpha + s.omega.cross(s.inertiaWorld * s.omega) + cm.cross(s.f);
  }
  if (c && c->size() > 0) {
    // G^T lambda: the contact's load on its segment (ContactPoint: G = J_P, or for a rolling
    // forefoot J_C + R [e_z]x J_omega, whose transpose is a force at C and a couple).
    BodyState& s = st_[c->segment];
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), couple = Eigen::Vector3d::Zero();
    for (int r = 0; r < c->size(); ++r) force[c->axes[r]] = lambda[r];
    if (c->rolls()) couple = c->rollRadius_m * Eigen::Vector3d(force.y(), -force.x(), 0);
    const Eigen::Vector3d x = s.R * (c->rolls() ? c->centre : c->local);
    s.f -= force;
    s.n -= x.cross(force) + couple;
    // r2: the constrained components of the point's (rolling: the centre's, with R e_z x
    // alpha) acceleration.
    Eigen::Vector3d acc = s.a + s.alpha.cross(x) + s.omega.cross(s.omega.cross(x));
    if (c->rolls()) acc += c->rollRadius_m * Eigen::Vector3d(-s.alpha.y(), s.alpha.x(), 0);
    for (int r = 0; r < c->size(); ++r) r2[r] = acc[c->axes[r]];
  }
  // Inward: each body passes its subtree's wrench to its parent; the joint's generalized
  // forces are the wrench's components along its axes.
  for (std::size_t k = bodies_.size(); k-- > 0;) {
    const Body& b = bodies_[k];
    BodyState& s = st_[k];
    for (const ElementaryJoint& e : b.joints)
      r1[e.dof] = (e.prismatic ? s.f : s.n).dot(axes_[e.dof]) - f[e.dof];
    if (b.parent >= 0) {
      BodyState& p = st_[b.parent];
      p.f += s.f;
      p.n += s.n + s.d.cross(s.f);
    }
  }
}

void NewtonEulerResidual::jacobianColumn(int dof, const Eigen::Vector3d& x, Eigen::Vector3d& w,
                                         Eigen::Vector3d& v) const {
  const Eigen::Vector3d& ax = axes_[dof];
  if (dofPrismatic_[dof]) {
    w.setZero();
    v = ax;
  } else {
    // Every rotation of a mobilizer turns about its body's origin (translations come first).
    w = ax;
    v = ax.cross(x - st_[dofBody_[dof]].o);
  }
}

void NewtonEulerResidual::massMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     Eigen::Ref<Eigen::MatrixXd> M) {
  ensurePositions(q);
  M.setZero();
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 64> Jw, Jv;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const std::vector<int>& path = path_[i];
    const int k = static_cast<int>(path.size());
    if (k == 0 || bodies_[i].mass == 0) continue;
    Jw.resize(3, k);
    Jv.resize(3, k);
    const Eigen::Vector3d com = st_[i].o + st_[i].comOffset;
    for (int c = 0; c < k; ++c) {
      Eigen::Vector3d w, v;
      jacobianColumn(path[c], com, w, v);
      Jw.col(c) = w;
      Jv.col(c) = v;
    }
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 64, 64> block(k, k);
    block.noalias() = bodies_[i].mass * Jv.transpose() * Jv;
    block.noalias() += Jw.transpose() * (st_[i].inertiaWorld * Jw);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) M(path[a], path[b]) += block(a, b);
  }
}

void NewtonEulerResidual::contactRows(const ContactPoint& c,
                                      const Eigen::Ref<const Eigen::VectorXd>& q,
                                      Eigen::Ref<Eigen::MatrixXd> G) {
  ensurePositions(q);
  G.setZero();
  const BodyState& s = st_[c.segment];
  const Eigen::Vector3d x = s.o + s.R * (c.rolls() ? c.centre : c.local);
  for (int dof : path_[c.segment]) {
    Eigen::Vector3d w, v;
    jacobianColumn(dof, x, w, v);
    if (c.rolls()) v += c.rollRadius_m * Eigen::Vector3d(-w.y(), w.x(), 0);
    for (int r = 0; r < c.size(); ++r) G(r, dof) = v[c.axes[r]];
  }
}

}  // namespace longjump
