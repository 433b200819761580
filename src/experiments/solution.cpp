#include "experiments/solution.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "common/cvodes_core.hpp"
#include "common/error.hpp"
#include "common/spline.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "experiments/ocp_functions.hpp"
#include "io/trajectory_table.hpp"
#include "model/model_description.hpp"
#include "model/workspace.hpp"

namespace longjump::experiments {

namespace {

Eigen::VectorXd phaseParameters(const ocp::Problem& P, int phase, const Eigen::VectorXd& p) {
  return selectParameters(P.phases[phase].parameterMap, p);
}

/// u at relative time a in [0, 1] of interval k (piecewise linear or constant controls).
Eigen::VectorXd controlAt(const ocp::Phase& ph, const ocp::PhaseIterate& it, int k, double a) {
  if (ph.controlType == ocp::ControlType::PiecewiseConstant) return it.controls.col(k);
  return (1 - a) * it.controls.col(k) + a * it.controls.col(k + 1);
}

struct IntervalIntegration {
  const LongJumpPhaseDynamics* dynamics = nullptr;
  ocp::Workspace* ws = nullptr;
  CvodesCore* core = nullptr;
  const ocp::Phase* phase = nullptr;
  const ocp::PhaseIterate* iterate = nullptr;
  int interval = 0;
  double t0 = 0, t1 = 0;
  Eigen::VectorXd p;
};

int intervalRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& I = *static_cast<IntervalIntegration*>(data);
  return I.core->guard([&] {
    const int n = I.dynamics->numStates();
    Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), n);
    Eigen::Map<Eigen::VectorXd> xdot(N_VGetArrayPointer(ydot), n);
    const double a = std::clamp((t - I.t0) / (I.t1 - I.t0), 0.0, 1.0);
    const Eigen::VectorXd u = controlAt(*I.phase, *I.iterate, I.interval, a);
    I.dynamics->calcRhs(*I.ws, t, x, u, I.p, xdot);
    return 0;
  });
}

void fillDerived(const LongJumpPhaseDynamics& dyn, ocp::Workspace& ws, const Eigen::VectorXd& p,
                 SolutionSample& s) {
  const StateLayout& L = dyn.layout();
  s.grf.setZero();
  if (dyn.contact()) {
    Eigen::VectorXd lambda(dyn.contact()->size());
    dyn.calcContactForce(ws, s.x, p, lambda);
    for (int k = 0; k < lambda.size(); ++k) s.grf[dyn.contact()->axes[k]] = lambda[k];
  }
  MultibodyDynamics& md = LongJumpPhaseDynamics::dynamicsOf(ws);
  md.setState(L.q(s.x), L.qdot(s.x));
  s.com = md.centerOfMass();
  s.comVelocity = md.centerOfMassVelocity();
}

double trapezoid(const Eigen::VectorXd& t, const Eigen::VectorXd& y) {
  double sum = 0;
  for (int k = 0; k + 1 < t.size(); ++k) sum += 0.5 * (y[k] + y[k + 1]) * (t[k + 1] - t[k]);
  return sum;
}

nlohmann::json vec2(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.z()}); }
nlohmann::json vec3(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

}  // namespace

std::vector<SolutionSample> sampleSolution(const LongJumpOcp& ocp, const ocp::Iterate& sol,
                                           double interval_s) {
  const ocp::Problem& P = ocp.problem;
  std::vector<SolutionSample> out;
  SundialsContext ctx;
  const int nx = ocp.phases.front().dynamics->numStates();
  CvodesCore core(ctx.get(), nx, IntegratorMethod::Bdf);
  bool initialised = false;
  for (size_t i = 0; i < ocp.phases.size(); ++i) {
    const LongJumpPhaseDynamics& dyn = *ocp.phases[i].dynamics;
    auto ws = dyn.createWorkspace();
    const ocp::Phase& ph = P.phases[i];
    const ocp::PhaseIterate& it = sol.phases[i];
    const Eigen::VectorXd times = ocp::nodeTimes(P, sol, static_cast<int>(i));
    const Eigen::VectorXd p = phaseParameters(P, static_cast<int>(i), sol.parameters);
    IntervalIntegration I{&dyn, ws.get(), &core, &ph, &it, 0, 0, 0, p};
    for (int k = 0; k + 1 < times.size(); ++k) {
      I.interval = k;
      I.t0 = times[k];
      I.t1 = times[k + 1];
      SolutionSample s;
      s.t = times[k];
      s.phase = ocp.phases[i].specIndex;
      s.x = it.states.col(k);
      s.u = controlAt(ph, it, k, 0.0);
      fillDerived(dyn, *ws, p, s);
      out.push_back(s);
      // Output times strictly inside the interval on the global grid.
      std::vector<double> outputs;
      const double t0 = P.initialTime;
      for (long j = static_cast<long>(std::floor((I.t0 - t0) / interval_s)) + 1;; ++j) {
        const double t = t0 + j * interval_s;
        if (t >= I.t1 - 1e-12) break;
        if (t > I.t0 + 1e-12) outputs.push_back(t);
      }
      if (outputs.empty()) continue;
      std::copy(s.x.data(), s.x.data() + nx, core.stateData());
      core.clearErrors();
      core.setContext("trajectory of phase " + std::to_string(i + 1) + " (" + ph.name +
                      "), interval " + std::to_string(k + 1));
      if (!initialised) {
        core.init(intervalRhs, &I, I.t0);
        core.setTolerances(1e-10, 1e-10);
        core.useNewton();
        core.setMaxSteps(100000);
        initialised = true;
      } else {
        core.check(CVodeReInit(core.mem(), I.t0, core.state()), "CVodeReInit");
        core.check(CVodeSetUserData(core.mem(), &I), "CVodeSetUserData");
      }
      core.check(CVodeSetStopTime(core.mem(), I.t1), "CVodeSetStopTime");
      for (double t : outputs) {
        double tret = 0;
        core.check(CVode(core.mem(), t, core.state(), &tret, CV_NORMAL), "CVode");
        SolutionSample si;
        si.t = t;
        si.phase = s.phase;
        si.x = Eigen::Map<const Eigen::VectorXd>(core.stateData(), nx);
        si.u = controlAt(ph, it, k, (t - I.t0) / (I.t1 - I.t0));
        fillDerived(dyn, *ws, p, si);
        out.push_back(si);
      }
    }
    if (i + 1 == ocp.phases.size()) {  // the very last node
      SolutionSample s;
      s.t = times[times.size() - 1];
      s.phase = ocp.phases[i].specIndex;
      s.x = it.states.col(it.states.cols() - 1);
      s.u = it.controls.col(it.controls.cols() - 1);
      fillDerived(dyn, *ws, p, s);
      out.push_back(s);
    }
  }
  return out;
}

namespace {
int maxSpecIndex(const LongJumpOcp& ocp) { return ocp.phases.back().specIndex; }
}  // namespace

Table trajectoryTable(const LongJumpOcp& ocp, const ocp::Iterate& sol,
                      const std::vector<SolutionSample>& samples, const ReferenceMotion& ref) {
  const Model& model = ocp.phases.front().dynamics->model();
  const StateLayout L(model);
  std::vector<TrajectoryRow> rows;
  rows.reserve(samples.size());
  for (const SolutionSample& s : samples)
    rows.push_back({s.t, s.phase, L.q(s.x), L.qdot(s.x), L.tau(s.x), s.com, s.comVelocity, s.grf});
  // Labels indexed like the experiment's phases (touchdowns included, as simulate's).
  std::vector<std::string> labels(maxSpecIndex(ocp) + 1, "touchdown");
  for (const ComposedPhase& c : ocp.phases)
    labels[c.specIndex] = PhaseSpec{c.kind, c.point}.label();
  for (size_t i = 1; i < ocp.phases.size(); ++i)
    if (!ocp.phases[i].touchdownPoint.empty())
      labels[ocp.phases[i].specIndex - 1] = "touchdown:" + ocp.phases[i].touchdownPoint;
  Table t = makeTrajectoryTable(model, rows, labels,
                                "longjump run " + ocp.problem.name + ": " + model.name());
  const int n = static_cast<int>(samples.size());
  const auto controlNames = L.controlNames();
  for (int a = 0; a < L.nact(); ++a) {
    Eigen::VectorXd c(n);
    for (int k = 0; k < n; ++k) c[k] = samples[k].u[a];
    t.addColumn(controlNames[a], c);
  }
  for (int i = 0; i < L.nq(); ++i) {
    Eigen::VectorXd c(n);
    for (int k = 0; k < n; ++k) c[k] = ref.spline.value(samples[k].t)[i];
    t.addColumn("ref_" + model.dofs()[i].name, c);
  }
  if (model.passiveAnkle()) {
    const PassiveSpringDamper s = ocp.rspSpring(model, sol.parameters);
    Eigen::VectorXd c(n);
    for (int k = 0; k < n; ++k)
      c[k] = s.torque(L.q(samples[k].x)[s.dof], L.qdot(samples[k].x)[s.dof]);
    t.addColumn("rsp_torque", c);
  }
  t.comments.push_back("ref_<dof>: the reference motion (" +
                       std::filesystem::path(ref.source).filename().string() +
                       "); <dof>_taudot: the controls u = dtau/dt (N m/s)");
  return t;
}

Table nodesTable(const LongJumpOcp& ocp, const ocp::Iterate& sol, const ReferenceMotion& ref) {
  const ocp::Problem& P = ocp.problem;
  const Model& model = ocp.phases.front().dynamics->model();
  const StateLayout L(model);
  std::vector<std::string> names = {"phase", "node", "t"};
  for (const auto& s : L.names()) names.push_back(s);
  for (const auto& s : L.controlNames()) names.push_back(s);
  for (const DofInfo& d : model.dofs()) names.push_back("ref_" + d.name);
  for (const char* c : {"grf_x", "grf_y", "grf_z"}) names.push_back(c);
  Table t(names);
  for (size_t i = 0; i < ocp.phases.size(); ++i) {
    const LongJumpPhaseDynamics& dyn = *ocp.phases[i].dynamics;
    auto ws = dyn.createWorkspace();
    const Eigen::VectorXd times = ocp::nodeTimes(P, sol, static_cast<int>(i));
    const Eigen::VectorXd p = phaseParameters(P, static_cast<int>(i), sol.parameters);
    const ocp::PhaseIterate& it = sol.phases[i];
    for (int k = 0; k < times.size(); ++k) {
      SolutionSample s;
      s.x = it.states.col(k);
      fillDerived(dyn, *ws, p, s);
      const int uc = std::min<int>(k, static_cast<int>(it.controls.cols()) - 1);
      Eigen::RowVectorXd row(names.size());
      row << ocp.phases[i].specIndex, k, times[k], s.x.transpose(), it.controls.col(uc).transpose(),
          ref.spline.value(times[k]).transpose(), s.grf.transpose();
      t.appendRow(row);
    }
  }
  t.comments = {"longjump run " + P.name +
                ": the NLP's shooting nodes; phase = index of the "
                "experiment's phase (touchdowns counted), node within the phase"};
  return t;
}

Table measuredGrfTable(const ReferenceMotion& ref) {
  Table t({"t", "contact", "force_x", "force_y", "force_z"});
  for (size_t c = 0; c < ref.measuredGrf.size(); ++c) {
    const Table& m = ref.measuredGrf[c];
    const Eigen::VectorXd time = m.column("time"), fx = m.column("force_x"),
                          fz = m.column("force_z");
    const Eigen::VectorXd fy =
        m.hasColumn("force_y") ? m.column("force_y") : Eigen::VectorXd::Zero(time.size());
    for (int k = 0; k < time.size(); ++k) {
      Eigen::RowVectorXd row(5);
      row << time[k], static_cast<double>(c + 1), fx[k], fy[k], fz[k];
      t.appendRow(row);
    }
  }
  t.comments = {"measured ground reaction force on the athlete per contact (N), world frame"};
  return t;
}

TrackingError calcTrackingError(const LongJumpOcp& ocp, const ocp::Iterate& sol,
                                const ReferenceMotion& ref) {
  const Model& model = ocp.phases.front().dynamics->model();
  double st = 0, sr = 0;
  long nt = 0, nr = 0;
  for (size_t i = 0; i < ocp.phases.size(); ++i) {
    const Eigen::VectorXd times = ocp::nodeTimes(ocp.problem, sol, static_cast<int>(i));
    for (int k : ocp.trackedNodes[i]) {
      const Eigen::VectorXd d =
          sol.phases[i].states.col(k).head(model.nq()) - ref.spline.value(times[k]);
      for (int j = 0; j < model.nq(); ++j) {
        if (model.dofs()[j].kind == DofKind::Translational) {
          st += d[j] * d[j];
          ++nt;
        } else {
          sr += d[j] * d[j];
          ++nr;
        }
      }
    }
  }
  return {nt ? std::sqrt(st / nt) : 0.0, nr ? std::sqrt(sr / nr) : 0.0};
}

SignalAgreement compareSignals(const Eigen::VectorXd& modelTime, const Eigen::VectorXd& model,
                               const Eigen::VectorXd& measuredTime,
                               const Eigen::VectorXd& measured) {
  const int n = static_cast<int>(measuredTime.size());
  if (n < 2 || modelTime.size() < 2) return {std::numeric_limits<double>::quiet_NaN(), 0};
  // The model's force is zero outside its contact (a shorter contact than the plate's is
  // compared as such, not held at its last value).
  Eigen::VectorXd m(n);
  const double t0 = modelTime[0], t1 = modelTime[modelTime.size() - 1];
  for (int k = 0; k < n; ++k)
    m[k] = measuredTime[k] < t0 || measuredTime[k] > t1
               ? 0.0
               : interpolateLinear(modelTime, model, measuredTime[k]);
  const Eigen::VectorXd a = m.array() - m.mean(), b = measured.array() - measured.mean();
  const double denom = std::sqrt(a.squaredNorm() * b.squaredNorm());
  return {denom > 0 ? a.dot(b) / denom : std::numeric_limits<double>::quiet_NaN(),
          std::sqrt((m - measured).squaredNorm() / n)};
}

nlohmann::json summarizeSolution(const LongJumpOcp& ocp, const ocp::Iterate& sol,
                                 const std::vector<SolutionSample>& samples,
                                 const ReferenceMotion& ref, const ExperimentSpec& spec) {
  using nlohmann::json;
  const ocp::Problem& P = ocp.problem;
  const Model& model = ocp.phases.front().dynamics->model();
  const StateLayout L(model);
  const double g = model.description().gravity_m_s2;
  const double mass = model.totalMass(), weight = mass * g;
  json s;
  s["body_mass_kg"] = mass;
  const TrackingError e = calcTrackingError(ocp, sol, ref);
  s["rmse_translation_m"] = e.translation_m;
  s["rmse_rotation_rad"] = e.rotation_rad;

  // Phases as the experiment lists them (touchdowns as instants).
  json phases = json::array();
  std::vector<double> start(spec.phases.size(), 0), end(spec.phases.size(), 0);
  for (size_t i = 0; i < ocp.phases.size(); ++i) {
    const Eigen::VectorXd times = ocp::nodeTimes(P, sol, static_cast<int>(i));
    start[ocp.phases[i].specIndex] = times[0];
    end[ocp.phases[i].specIndex] = times[times.size() - 1];
    if (!ocp.phases[i].touchdownPoint.empty())
      start[ocp.phases[i].specIndex - 1] = end[ocp.phases[i].specIndex - 1] = times[0];
  }
  for (size_t k = 0; k < spec.phases.size(); ++k)
    phases.push_back({{"name", spec.phases[k].name},
                      {"kind", toString(spec.phases[k].kind)},
                      {"point", spec.phases[k].point},
                      {"start_s", start[k]},
                      {"end_s", end[k]},
                      {"duration_s", end[k] - start[k]}});
  s["phases"] = phases;

  // Samples of each OCP phase (a phase's samples are contiguous).
  auto samplesOf = [&](int ocpPhase) {
    std::vector<const SolutionSample*> out;
    for (const SolutionSample& x : samples)
      if (x.phase == ocp.phases[ocpPhase].specIndex) out.push_back(&x);
    return out;
  };

  // Contacts: consecutive contact phases of one reference contact form one contact.
  json contacts = json::array(), contactTimes = json::array(), flightTimes = json::array(),
       peaks = json::array(), impulses = json::array(), events = json::array();
  const int np = static_cast<int>(ocp.phases.size());
  MultibodyDynamics md(model);
  for (int i = 0; i < np;) {
    const ComposedPhase& c = ocp.phases[i];
    if (c.kind == PhaseKind::Flight) {
      flightTimes.push_back(sol.phases[i].duration);
      ++i;
      continue;
    }
    int j = i;
    std::vector<const SolutionSample*> ss;
    std::vector<const ContactPoint*> contactOf;  // each sample's phase's contact
    double roll = 0;  // the contact's rolling radius (its first rolling phase's)
    while (j < np && ocp.phases[j].kind == PhaseKind::Contact &&
           (j == i || ocp.phases[j].contactIndex == c.contactIndex)) {
      for (auto* x : samplesOf(j)) {
        ss.push_back(x);
        contactOf.push_back(&*ocp.phases[j].dynamics->contact());
      }
      if (roll == 0) roll = ocp.phases[j].rollRadius_m;
      ++j;
    }
    const int n = static_cast<int>(ss.size());
    Eigen::VectorXd t(n), fz(n), fx(n);
    for (int k = 0; k < n; ++k) t[k] = ss[k]->t, fz[k] = ss[k]->grf.z(), fx[k] = ss[k]->grf.x();
    // The touchdown's impulse (the impact map's instantaneous share of the ground reaction,
    // paper eq. modelingDiscontinuity) belongs to the contact as the plates measure it.
    Eigen::Vector3d touchdownImpulse = Eigen::Vector3d::Zero();
    if (!c.touchdownPoint.empty() && i > 0) {
      const ContactPoint& cp = *c.dynamics->contact();  // the touchdown's point is the contact's
      const Eigen::VectorXd xm = sol.phases[i - 1].states.col(sol.phases[i - 1].states.cols() - 1);
      Eigen::VectorXd after(model.nq()), imp(cp.size());
      md.applyImpactMap(cp, L.q(xm), L.qdot(xm), after, imp);
      for (int k = 0; k < cp.size(); ++k) touchdownImpulse[cp.axes[k]] = imp[k];
    }
    const double peak = fz.maxCoeff();
    const double impulse = trapezoid(t, fz) + touchdownImpulse.z();
    const double contactTime = t[n - 1] - t[0];
    json cj = {{"phase", c.name},
               {"point", c.point},
               {"start_s", t[0]},
               {"end_s", t[n - 1]},
               {"contact_time_s", contactTime},
               {"peak_grf_N", peak},
               {"peak_grf_bw", peak / weight},
               {"vertical_impulse_Ns", impulse},
               {"vertical_impulse_Ns_per_kg", impulse / mass},
               {"vertical_impulse_contact_Ns", impulse - touchdownImpulse.z()},
               {"touchdown_impulse_Ns", vec3(touchdownImpulse)},
               {"horizontal_impulse_Ns", trapezoid(t, fx) + touchdownImpulse.x()},
               {"com_velocity_start_mps", vec2(ss.front()->comVelocity)},
               {"com_velocity_end_mps", vec2(ss.back()->comVelocity)}};
    cj["side"] = sideOfPoint(model, c.point);
    // How far the load travels forward, from the first to the last sample that carries over
    // 20 % of the peak (the plates' centre of pressure is noise below that): 0 on a point,
    // the roll on a rolling forefoot.
    auto loadedTravel = [](const Eigen::VectorXd& force, const Eigen::VectorXd& x) {
      const double threshold = 0.2 * force.maxCoeff();
      int first = -1, last = -1;
      for (int k = 0; k < force.size(); ++k)
        if (force[k] > threshold) {
          if (first < 0) first = k;
          last = k;
        }
      return first < 0 ? 0.0 : x[last] - x[first];
    };
    if (roll > 0) {
      Eigen::VectorXd px(n);
      for (int k = 0; k < n; ++k) {
        md.setState(L.q(ss[k]->x), L.qdot(ss[k]->x));
        px[k] = md.contactPosition(*contactOf[k]).x();
      }
      cj["roll_radius_m"] = roll;
      cj["contact_travel_m"] = loadedTravel(fz, px);
    }
    if (c.point == "rsp_tip" && model.passiveAnkle()) {
      // Blade compression: the stump end (the prosthesis' proximal segment origin) to the tip,
      // at the peak load against the unloaded reference posture.
      const int tipSeg = model.segmentIndex(model.points()[model.pointIndex("rsp_tip")].segment);
      int top = tipSeg;
      while (top >= 0 && model.segments()[top].parent.rfind("rsp", 0) == 0)
        top = model.segmentIndex(model.segments()[top].parent);
      ModelWorkspace ws(model);
      auto length = [&](const Eigen::VectorXd& q) {
        ws.setQ(q);
        return (ws.pointPosition(model.pointIndex("rsp_tip")) - ws.segmentOrigin(top)).norm();
      };
      int kPeak = 0;
      fz.maxCoeff(&kPeak);
      cj["blade_compression_m"] = length(model.referenceQ()) - length(L.q(ss[kPeak]->x));
    }
    // The plates, where measured.
    cj["measured"] = nullptr;
    if (c.contactIndex >= 0 && c.contactIndex < static_cast<int>(ref.measuredGrf.size())) {
      const Table& m = ref.measuredGrf[c.contactIndex];
      const Eigen::VectorXd mt = m.column("time"), mz = m.column("force_z"),
                            mx = m.column("force_x");
      const SignalAgreement az = compareSignals(t, fz, mt, mz), ax = compareSignals(t, fx, mt, mx);
      cj["measured"] = {{"contact_time_s", mt[mt.size() - 1] - mt[0]},
                        {"peak_grf_N", mz.maxCoeff()},
                        {"vertical_impulse_Ns", trapezoid(mt, mz)},
                        {"horizontal_impulse_Ns", trapezoid(mt, mx)},
                        {"r_vertical", az.r},
                        {"r_horizontal", ax.r},
                        {"rmse_vertical_N", az.rmse},
                        {"rmse_vertical_pct_bw", 100 * az.rmse / weight},
                        {"rmse_horizontal_N", ax.rmse},
                        {"rmse_horizontal_pct_bw", 100 * ax.rmse / weight}};
      if (roll > 0 && m.hasColumn("cop_x"))
        cj["measured"]["cop_travel_m"] = loadedTravel(mz, m.column("cop_x"));
    }
    contacts.push_back(cj);
    contactTimes.push_back(contactTime);
    peaks.push_back(peak);
    impulses.push_back(impulse);
    i = j;
  }
  s["contacts"] = contacts;
  s["contact_times_s"] = contactTimes;
  s["flight_times_s"] = flightTimes;
  s["peak_grf_N"] = peaks;
  s["vertical_impulse_Ns"] = impulses;
  json perKg = json::array();
  for (const auto& v : impulses) perKg.push_back(v.get<double>() / mass);
  s["vertical_impulse_Ns_per_kg"] = perKg;

  // CoM velocity at every touchdown (before and after the impact) and lift-off.
  int lastLiftoff = -1;
  for (int i = 0; i + 1 < np; ++i) {
    const auto before = samplesOf(i), after = samplesOf(i + 1);
    const std::string& td = ocp.phases[i + 1].touchdownPoint;
    json ev = {{"t_s", after.front()->t},
               {"com_m", vec3(after.front()->com)},
               {"com_velocity_before_mps", vec3(before.back()->comVelocity)},
               {"com_velocity_after_mps", vec3(after.front()->comVelocity)}};
    if (!td.empty()) {
      ev["event"] = "touchdown";
      ev["point"] = td;
    } else {
      ev["event"] = "liftoff";
      ev["point"] = ocp.phases[i].point;
      if (ocp.phases[i + 1].kind == PhaseKind::Flight) lastLiftoff = i + 1;
    }
    events.push_back(ev);
  }
  s["events"] = events;

  s["takeoff_angle_deg"] = nullptr;
  s["takeoff_com_velocity_mps"] = nullptr;
  s["jump_distance_parabolic_m"] = nullptr;
  s["jump_distance_m"] = nullptr;
  if (lastLiftoff >= 0) {
    const SolutionSample& lo = *samplesOf(lastLiftoff).front();
    const Eigen::Vector3d v = lo.comVelocity;
    s["takeoff_angle_deg"] = std::atan2(v.z(), v.x()) * 180 / M_PI;
    s["takeoff_com_velocity_mps"] = vec2(v);
    // After Willwacher et al. (2017) and Hay's split: the take-off distance (CoM ahead of the
    // board at lift-off), the CoM's parabolic flight down to its landing height, and the
    // landing distance (the landing point ahead of the CoM then). Where the motion ends at a
    // landing (its lowest heel or RSP tip within 5 cm of the ground at the last sample, as a
    // stand-in ends: docs/stand_ins.md), the landing is that last sample. Otherwise the
    // landing CoM height is assumed to be half the standing CoM height (legs stretched
    // forward, hips low) and no landing distance is added.
    ModelWorkspace ws(model);
    md.setState(model.referenceQ(), Eigen::VectorXd::Zero(model.nq()));
    double zLanding = 0.5 * md.centerOfMass().z();
    double landingDistance = 0;
    const SolutionSample& end = samples.back();
    ws.setQ(L.q(end.x));
    std::string landingPoint;
    double lowest = 1e9, landingX = 0;
    for (const char* p : {"heel_r", "heel_l", "rsp_tip"})
      if (model.hasPoint(p)) {
        const Eigen::Vector3d x = ws.pointPosition(model.pointIndex(p));
        if (x.z() < lowest) {
          lowest = x.z();
          landingX = x.x();
          landingPoint = p;
        }
      }
    const bool landed = end.phase > lastLiftoff - 1 && lowest < 0.05;
    if (landed) {
      zLanding = end.com.z();
      landingDistance = landingX - end.com.x();
      s["landing_point"] = landingPoint;
      s["landing_com_height_m"] = zLanding;
      // The jump measured at the rearmost heel of the landing (the paper's p_d: both heels
      // without a BKA, the left heel with one), as a synthesis measures it.
      double rear = 1e9;
      for (const char* p : {"heel_r", "heel_l"})
        if (model.hasPoint(p)) rear = std::min(rear, ws.pointPosition(model.pointIndex(p)).x());
      if (rear < 1e9) s["jump_distance_m"] = rear - spec.constraints.boardX_m;
    }
    const double dz = lo.com.z() - zLanding;
    const double disc = v.z() * v.z() + 2 * g * dz;
    if (disc >= 0) {
      const double tf = (v.z() + std::sqrt(disc)) / g;
      const double board = spec.constraints.boardX_m;
      s["takeoff_distance_m"] = lo.com.x() - board;
      s["flight_distance_m"] = v.x() * tf;
      s["landing_distance_m"] = landed ? json(landingDistance) : json(nullptr);
      s["jump_distance_parabolic_m"] = (lo.com.x() - board) + v.x() * tf + landingDistance;
      if (!landed) s["landing_com_height_assumed_m"] = zLanding;
    }
    // Heel at landing: only where the motion has a touchdown after the last lift-off.
    for (int i = lastLiftoff + 1; i < np; ++i)
      if (!ocp.phases[i].touchdownPoint.empty()) {
        const SolutionSample& land = *samplesOf(i).front();
        ws.setQ(L.q(land.x));
        const std::string side =
            ocp.phases[i].touchdownPoint.substr(ocp.phases[i].touchdownPoint.size() - 2);
        const std::string heel =
            model.hasPoint("heel" + side) ? "heel" + side : ocp.phases[i].touchdownPoint;
        s["jump_distance_m"] =
            ws.pointPosition(model.pointIndex(heel)).x() - spec.constraints.boardX_m;
        break;
      }
  }

  s["rsp_k_Nm_per_rad"] = nullptr;
  if (const auto& rsp = model.passiveAnkle()) {
    s["rsp_k_Nm_per_rad"] = ocp.springParameterOffset >= 0
                                ? sol.parameters[ocp.springParameterOffset]
                                : rsp->stiffness_Nm_per_rad;
    s["rsp_k_estimated"] = ocp.springParameterOffset >= 0;
  }
  double violation = 0;
  for (const SolutionSample& x : samples)
    violation =
        std::max(violation, L.tau(x.x).cwiseAbs().maxCoeff() - spec.constraints.torqueLimit_Nm);
  s["max_torque_limit_violation_Nm"] = std::max(0.0, violation);
  s["board_x_m"] =
      spec.constraints.takeoffBehindBoard ? json(spec.constraints.boardX_m) : json(nullptr);
  return s;
}

}  // namespace longjump::experiments
