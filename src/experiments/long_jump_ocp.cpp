#include "experiments/long_jump_ocp.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "common/error.hpp"
#include "common/spline.hpp"
#include "common/strings.hpp"
#include "dynamics/multibody_dynamics.hpp"
#include "experiments/ocp_functions.hpp"
#include "model/model_description.hpp"
#include "model/state_layout.hpp"

namespace longjump::experiments {

namespace {

/// The default points held above the ground. Not the hallux: a rigid foot that lands
/// plantar-flexed on the ball puts the toe tip below the ground, where a real forefoot bends
/// at the metatarsophalangeal joint (list it in above_ground to hold it anyway).
bool isGroundPoint(const std::string& name) {
  for (const char* prefix : {"toe_", "heel_", "hand_"})
    if (name.rfind(prefix, 0) == 0) return true;
  return name == "rsp_tip";
}

std::string phaseKey(int specIndex, const std::string& field) {
  return "phases." + std::to_string(specIndex + 1) + (field.empty() ? "" : "." + field);
}

/// The OCP phases of the experiment's sequence: touchdowns fold into the next contact.
std::vector<ComposedPhase> ocpPhases(const ExperimentSpec& spec) {
  std::vector<ComposedPhase> out;
  std::string pendingTouchdown;
  for (size_t i = 0; i < spec.phases.size(); ++i) {
    const ExperimentPhase& ph = spec.phases[i];
    if (ph.kind == PhaseKind::Touchdown) {
      pendingTouchdown = ph.point;
      continue;
    }
    ComposedPhase c;
    c.name = ph.name;
    c.kind = ph.kind;
    c.point = ph.point;
    c.rollRadius_m = ph.rollRadius_m;
    c.specIndex = static_cast<int>(i);
    c.touchdownPoint = pendingTouchdown;
    pendingTouchdown.clear();
    out.push_back(c);
  }
  return out;
}

/// The reference's boundaries of every OCP phase: contact phases take their contact event
/// (consecutive contacts joined by a touchdown, e.g. ball then hallux, share one event and
/// split it evenly), flights fill the gaps, the window bounds the first and last.
void assignReferenceTimes(const ExperimentSpec& spec, const Model& model,
                          const ReferenceMotion& ref, std::vector<ComposedPhase>& phases) {
  const double t0 = spec.reference.start_s, t1 = spec.reference.end_s;
  // Groups of consecutive contact phases, each matched to the next contact event.
  std::vector<std::vector<int>> groups;
  for (size_t i = 0; i < phases.size(); ++i) {
    if (phases[i].kind != PhaseKind::Contact) continue;
    const bool continues = i > 0 && phases[i - 1].kind == PhaseKind::Contact;
    if (continues)
      groups.back().push_back(static_cast<int>(i));
    else
      groups.push_back({static_cast<int>(i)});
  }
  if (groups.size() > ref.contacts.size()) {
    std::vector<std::string> found;
    for (const ContactEvent& e : ref.contacts)
      found.push_back(e.side + " " + formatNumber(e.start_s) + "-" + formatNumber(e.end_s) +
                      " s (" + e.source + ")");
    throw InputError(sourceOf(spec, "phases"), "phases",
                     std::to_string(groups.size()) + " contacts in the phase sequence, but the " +
                         "reference has " + std::to_string(ref.contacts.size()) + " in " +
                         formatNumber(t0) + "-" + formatNumber(t1) + " s" +
                         (found.empty() ? "" : ": " + join(found, "; ")));
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    const ContactEvent& e = ref.contacts[g];
    const double s = std::max(e.start_s, t0), end = std::min(e.end_s, t1);
    const int n = static_cast<int>(groups[g].size());
    for (int k = 0; k < n; ++k) {
      ComposedPhase& c = phases[groups[g][k]];
      const std::string side = sideOfPoint(model, c.point);
      if (!e.side.empty() && !side.empty() && side != e.side)
        throw InputError(
            sourceOf(spec, phaseKey(c.specIndex, "point")), phaseKey(c.specIndex, "point"),
            "contact " + std::to_string(g + 1) + " of the sequence is on the " + side + " (" +
                c.point + "), but the reference's contact " + std::to_string(g + 1) + " is " +
                e.side + " (" + e.source + ", " + formatNumber(e.start_s) + " s)");
      c.contactIndex = static_cast<int>(g);
      c.refStart_s = s + (end - s) * k / n;
      c.refEnd_s = s + (end - s) * (k + 1) / n;
    }
  }
  for (size_t i = 0; i < phases.size(); ++i) {
    ComposedPhase& c = phases[i];
    if (c.kind == PhaseKind::Contact) continue;
    c.refStart_s = i == 0 ? t0 : phases[i - 1].refEnd_s;
    c.refEnd_s = t1;
    for (size_t j = i + 1; j < phases.size(); ++j)
      if (phases[j].kind == PhaseKind::Contact) {
        c.refEnd_s = phases[j].refStart_s;
        break;
      }
  }
  if (phases.front().kind == PhaseKind::Contact && phases.front().refStart_s > t0 + 1e-9)
    throw InputError(sourceOf(spec, phaseKey(phases.front().specIndex, "")),
                     phaseKey(phases.front().specIndex, ""),
                     "the sequence starts with a contact, but the reference's first contact "
                     "starts at " +
                         formatNumber(phases.front().refStart_s) + " s, after the window's start " +
                         formatNumber(t0) + " s: start the window there or begin with a flight");
  for (const ComposedPhase& c : phases)
    if (!(c.refEnd_s - c.refStart_s > 1e-4))
      throw InputError(sourceOf(spec, phaseKey(c.specIndex, "")), phaseKey(c.specIndex, ""),
                       "phase " + c.name + " has no time in the reference (" +
                           formatNumber(c.refStart_s) + "-" + formatNumber(c.refEnd_s) +
                           " s): check reference.start_s/end_s against its contacts");
}

Eigen::VectorXd trackingWeights(const ExperimentSpec& spec, const Model& model) {
  const ObjectiveSpec& o = spec.objective;
  Eigen::VectorXd w(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const DofInfo& d = model.dofs()[i];
    double scale = d.kind == DofKind::Translational ? o.translationScale_m : o.rotationScale_rad;
    if (auto it = o.dofScale.find(d.name); it != o.dofScale.end()) scale = it->second;
    w[i] = std::sqrt(o.trackingWeight) / scale;
  }
  return w;
}

std::vector<int> range(int from, int to) {  // [from, to)
  std::vector<int> out;
  for (int k = from; k < to; ++k) out.push_back(k);
  return out;
}

}  // namespace

ocp::PathConstraint torqueBoundsBetweenNodes(const StateLayout& layout, const ocp::Phase& phase,
                                             int interiorPoints) {
  ocp::PathConstraint pc;
  pc.name = kTorqueBoundsBetweenNodes;
  pc.function = std::make_shared<const TorqueStates>(layout);
  pc.lower = layout.tau(phase.stateBounds.lower);
  pc.upper = layout.tau(phase.stateBounds.upper);
  pc.scale = layout.tau(phase.stateScale);
  pc.atNodes = false;
  pc.interiorPoints = interiorPoints;
  return pc;
}

LongJumpOcp composeLongJumpOcp(const ExperimentSpec& spec, const Model& model,
                               const std::shared_ptr<const ReferenceMotion>& reference) {
  LONGJUMP_ASSERT(reference, "composeLongJumpOcp needs a reference");
  LongJumpOcp out;
  out.phases = ocpPhases(spec);
  if (out.phases.empty())
    throw InputError(sourceOf(spec, "phases"), "phases",
                     "the sequence has no flight or contact phase");
  assignReferenceTimes(spec, model, *reference, out.phases);
  out.trackingWeights = trackingWeights(spec, model);

  const StateLayout L(model);
  const int nq = L.nq(), nx = L.nx(), nu = L.nact();
  ocp::Problem& P = out.problem;
  P.name = spec.name;
  P.initialTime = spec.reference.start_s;
  P.integrator.method = spec.solver.integrator;
  P.integrator.relativeTolerance = spec.solver.relativeTolerance;
  P.integrator.absoluteTolerance = spec.solver.relativeTolerance;

  // Parameters: the RSP's spring when any of them is estimated (the fixed ones then sit at
  // lower = upper); otherwise the model's values are built into the dynamics.
  bool estimateSpring = false;
  std::vector<double> guesses;
  for (const auto& [name, p] : spec.parameters) estimateSpring |= p.estimate;
  if (estimateSpring) {
    const PassiveSpringDamper& rsp = *model.passiveAnkle();
    const double defaults[] = {rsp.stiffness_Nm_per_rad, rsp.damping_Nms_per_rad,
                               rsp.restAngle_rad};
    const double scales[] = {1000.0, 10.0, 0.1};
    const auto names = LongJumpPhaseDynamics::springParameterNames();
    out.springParameterOffset = 0;
    for (int i = 0; i < 3; ++i) {
      ocp::Parameter par;
      par.name = names[i];
      par.scale = scales[i];
      par.lower = par.upper = defaults[i];
      double guess = defaults[i];
      if (auto it = spec.parameters.find(names[i]); it != spec.parameters.end()) {
        par.lower = par.upper = guess = it->second.value;
        if (it->second.estimate) {
          par.lower = it->second.bounds.lower;
          par.upper = it->second.bounds.upper;
        }
      }
      P.parameters.push_back(par);
      guesses.push_back(guess);
    }
  }
  out.parameterGuess = Eigen::Map<Eigen::VectorXd>(guesses.data(), guesses.size());

  auto flight = std::make_shared<const LongJumpPhaseDynamics>(
      model, std::nullopt, LongJumpPhaseDynamics::Differences::Forward, estimateSpring);
  std::vector<int> parameterMap;
  if (estimateSpring) parameterMap = {0, 1, 2};

  // Typical values (as in `bench ocp`): speeds 10, torques 100, torque rates 1000.
  Eigen::VectorXd xScale = Eigen::VectorXd::Ones(nx);
  L.qdot(xScale).setConstant(10.0);
  L.tau(xScale).setConstant(100.0);
  const Eigen::VectorXd uScale = Eigen::VectorXd::Constant(nu, 1000.0);

  // Bounds: the model's ranges, widened to hold the reference over the window (a
  // reconstruction must not be kept from its reference by our model's anatomical limits).
  Eigen::VectorXd xLower(nx), xUpper(nx);
  L.q(xLower) = model.lowerBounds();
  L.q(xUpper) = model.upperBounds();
  {
    const ReferenceMotion& r = *reference;
    for (int k = 0; k < r.time.size(); ++k) {
      if (r.time[k] < spec.reference.start_s - 0.05 || r.time[k] > spec.reference.end_s + 0.05)
        continue;
      for (int i = 0; i < nq; ++i) {
        xLower[i] = std::min(xLower[i], r.q(k, i) - 0.05);
        xUpper[i] = std::max(xUpper[i], r.q(k, i) + 0.05);
      }
    }
  }
  for (int i = 0; i < nq; ++i) {
    const bool translation = model.dofs()[i].kind == DofKind::Translational;
    const double limit =
        translation ? spec.constraints.speedLimit_m_per_s : spec.constraints.speedLimit_rad_per_s;
    L.qdot(xLower)[i] = -limit;
    L.qdot(xUpper)[i] = limit;
  }
  // Speeds are not widened to the reference's: an IK reference's speeds are differentiated
  // noise in places (the sprint's arms exceed 100 rad/s), and a guess inside these bounds is
  // what Ipopt starts from (widening them made the sprint reconstruction diverge).
  L.tau(xLower).setConstant(-spec.constraints.torqueLimit_Nm);
  L.tau(xUpper).setConstant(spec.constraints.torqueLimit_Nm);
  const Eigen::VectorXd uLimit =
      Eigen::VectorXd::Constant(nu, spec.constraints.torqueRateLimit_Nm_per_s);

  // Points held above the ground.
  std::vector<std::string> groundPoints = spec.constraints.aboveGround;
  const bool defaultGroundPoints = groundPoints.empty();
  if (defaultGroundPoints)
    for (const PointInfo& p : model.points())
      if (isGroundPoint(p.name)) groundPoints.push_back(p.name);
  // A synthesis lands: its landing points are on the ground at the very end (an equality, like
  // a touchdown's) and above it before, in the last flight. A landing point that is not a
  // ground point elsewhere (the blade's pin rsp_heel) is held there only: the two rigid
  // segments of the RSP take it below the ground in the blade's contacts (8.8 cm at
  // reconstruct-amputee-2d's take-off) and at their touchdowns (1.9 cm).
  const bool synthesis = spec.kind == "synthesis";
  std::vector<std::string> landingOnlyPoints;
  if (synthesis)
    for (const std::string& p : spec.synthesis.landingPoints)
      if (std::find(groundPoints.begin(), groundPoints.end(), p) == groundPoints.end())
        landingOnlyPoints.push_back(p);

  auto tracking = std::make_shared<const TrackingResidual>(
      model, std::shared_ptr<const CubicSplineSet>(reference, &reference->spline),
      out.trackingWeights);
  auto control = std::make_shared<const ControlResidual>(L);
  const double bodyWeight_N = model.totalMass() * model.description().gravity_m_s2;

  // The take-off: the last contact that a flight follows.
  int takeoff = -1;
  for (size_t i = 0; i + 1 < out.phases.size(); ++i)
    if (out.phases[i].kind == PhaseKind::Contact && out.phases[i + 1].kind == PhaseKind::Flight)
      takeoff = static_cast<int>(i);

  const int np = static_cast<int>(out.phases.size());
  for (int i = 0; i < np; ++i) {
    ComposedPhase& c = out.phases[i];
    const ExperimentPhase& ps = spec.phases[c.specIndex];
    const bool contact = c.kind == PhaseKind::Contact;
    c.dynamics = contact ? std::make_shared<const LongJumpPhaseDynamics>(
                               model, c.point, LongJumpPhaseDynamics::Differences::Forward,
                               estimateSpring, c.rollRadius_m)
                         : flight;
    ocp::Phase ph;
    ph.name = c.name;
    ph.dynamics = c.dynamics;
    ph.numIntervals = ps.intervals;
    ph.controlType = spec.solver.controls == "constant" ? ocp::ControlType::PiecewiseConstant
                                                        : ocp::ControlType::PiecewiseLinear;
    const double refDuration = c.refEnd_s - c.refStart_s;
    if (ps.duration_s) {
      ph.duration.lower = ps.duration_s->lower;
      ph.duration.upper = ps.duration_s->upper;
    } else {
      ph.duration.lower = refDuration * ps.durationFactor.lower;
      ph.duration.upper = refDuration * ps.durationFactor.upper;
    }
    ph.duration.scale = refDuration;
    ph.stateScale = xScale;
    ph.controlScale = uScale;
    ph.stateBounds = ocp::Bounds::between(xLower, xUpper);
    if (contact && model.passiveAnkle() &&
        !std::isnan(spec.constraints.rspContactMinDeflection_rad) &&
        model.points()[model.pointIndex(c.point)].segment == "rsp_lower") {
      // The blade in contact is compressed (constraints.rsp_contact_min_deflection_rad).
      const PassiveSpringDamper& rsp = *model.passiveAnkle();
      double& lo = L.q(ph.stateBounds.lower)[rsp.dof];
      lo = std::max(lo, rsp.restAngle_rad + spec.constraints.rspContactMinDeflection_rad);
    }
    ph.controlBounds = ocp::Bounds::between(-uLimit, uLimit);
    ph.parameterMap = parameterMap;
    if (spec.constraints.interiorPoints > 0)
      ph.pathConstraints.push_back(
          torqueBoundsBetweenNodes(L, ph, spec.constraints.interiorPoints));
    const int N = ps.intervals;
    const std::vector<int> allButLast = range(0, N);

    // The touchdown that ends this phase (into the next one), if any.
    const std::string endTouchdown = i + 1 < np ? out.phases[i + 1].touchdownPoint : "";
    const double endRoll = i + 1 < np ? out.phases[i + 1].rollRadius_m : 0.0;
    std::vector<std::string> endPoints;
    if (!endTouchdown.empty()) endPoints.push_back(endTouchdown);
    const bool landing = synthesis && i + 1 == np;
    if (landing) endPoints = spec.synthesis.landingPoints;
    // The contact point that this phase starts from (lift-off), if any: its height at node 0
    // is the contact's invariant, fixed by the touchdown equality, so z >= 0 there would be a
    // second, degenerate copy of that equality (docs/ocp.md, "Block BFGS on the
    // reconstructions").
    const std::string startLiftoff =
        i > 0 && out.phases[i - 1].kind == PhaseKind::Contact ? out.phases[i - 1].point : "";

    // Points above the ground (not the phase's own contact point; a listed hallux is let go
    // in a ball contact of its foot, where a rigid forefoot takes it below the ground).
    std::vector<PointComponent> above, aboveButLast, aboveButFirst, aboveInner;
    std::vector<std::string> phaseGroundPoints = groundPoints;
    if (landing)
      phaseGroundPoints.insert(phaseGroundPoints.end(), landingOnlyPoints.begin(),
                               landingOnlyPoints.end());
    for (const std::string& p : phaseGroundPoints) {
      if (contact && p == c.point) continue;
      if (contact && p.rfind("hallux_", 0) == 0 &&
          sideOfPoint(model, p) == sideOfPoint(model, c.point))
        continue;
      const bool last = std::find(endPoints.begin(), endPoints.end(), p) != endPoints.end();
      const bool first = p == startLiftoff;
      (last ? (first ? aboveInner : aboveButLast) : (first ? aboveButFirst : above))
          .push_back({p, false, 2});
    }
    auto addAbove = [&](const std::vector<PointComponent>& comps, const std::string& name,
                        std::vector<int> nodes) {
      if (comps.empty()) return;
      ocp::PathConstraint pc;
      pc.name = name;
      pc.function = std::make_shared<const PointKinematics>(model, comps);
      pc.scale = Eigen::VectorXd::Constant(static_cast<int>(comps.size()), 0.1);
      pc.nodes = std::move(nodes);
      ph.pathConstraints.push_back(pc);
    };
    addAbove(above, "above_ground", {});
    addAbove(aboveButLast, "above_ground_before_touchdown", allButLast);
    addAbove(aboveButFirst, "above_ground_after_liftoff", range(1, N + 1));
    addAbove(aboveInner, "above_ground_between_liftoff_and_touchdown", range(1, N));

    if (!endTouchdown.empty() &&
        (spec.constraints.touchdownHeight || spec.constraints.touchdownVelocity)) {
      std::vector<PointComponent> comps;
      std::vector<double> lo, hi, sc;
      // A rolling forefoot touches down with its sphere's lowest point.
      if (spec.constraints.touchdownHeight) {
        comps.push_back({endTouchdown, false, 2, endRoll});
        lo.push_back(0);
        hi.push_back(0);
        sc.push_back(0.1);
      }
      if (spec.constraints.touchdownVelocity) {
        comps.push_back({endTouchdown, true, 2, endRoll});
        lo.push_back(-ocp::kInf);
        hi.push_back(0);
        sc.push_back(1.0);
      }
      ocp::PathConstraint pc;
      pc.name = "touchdown_" + endTouchdown;
      pc.function = std::make_shared<const PointKinematics>(model, comps);
      pc.lower = Eigen::Map<Eigen::VectorXd>(lo.data(), lo.size());
      pc.upper = Eigen::Map<Eigen::VectorXd>(hi.data(), hi.size());
      pc.scale = Eigen::Map<Eigen::VectorXd>(sc.data(), sc.size());
      pc.nodes = {-1};
      ph.pathConstraints.push_back(pc);
    }

    if (landing) {
      // The landing (paper, "Motion Synthesis"): the heels (and the blade's landing point)
      // touch the sand at the end of the last flight.
      std::vector<PointComponent> comps;
      for (const std::string& p : endPoints) comps.push_back({p, false, 2});
      ocp::PathConstraint pc;
      pc.name = "landing";
      pc.function = std::make_shared<const PointKinematics>(model, comps);
      pc.lower = pc.upper = Eigen::VectorXd::Zero(static_cast<int>(comps.size()));
      pc.scale = Eigen::VectorXd::Constant(static_cast<int>(comps.size()), 0.1);
      pc.nodes = {-1};
      ph.pathConstraints.push_back(pc);
    }

    if (contact && c.touchdownPoint.empty()) {
      // A sequence that starts in contact: the point on the ground and at rest.
      std::vector<PointComponent> comps = {{c.point, false, 2}};
      for (int axis : c.dynamics->contact()->axes) comps.push_back({c.point, true, axis});
      ocp::PathConstraint pc;
      pc.name = "initial_contact_" + c.point;
      pc.function = std::make_shared<const PointKinematics>(model, comps);
      pc.lower = pc.upper = Eigen::VectorXd::Zero(static_cast<int>(comps.size()));
      pc.nodes = {0};
      ph.pathConstraints.push_back(pc);
    }

    if (contact) {
      const bool liftoff = spec.constraints.liftoffZeroForce && i + 1 < np &&
                           out.phases[i + 1].kind == PhaseKind::Flight;
      auto force = std::make_shared<const VerticalContactForce>(c.dynamics, parameterMap);
      if (spec.constraints.grfNonNegative) {
        ocp::PathConstraint pc;
        pc.name = "grf_nonnegative";
        pc.function = force;
        pc.scale = Eigen::VectorXd::Constant(1, bodyWeight_N);
        // The last node is the equality below; the last interval's interior points are not.
        if (liftoff) pc.nodes = allButLast;
        pc.interiorPoints = spec.constraints.interiorPoints;
        ph.pathConstraints.push_back(pc);
      }
      if (!std::isnan(spec.constraints.frictionCoefficient)) {
        ocp::PathConstraint pc;
        pc.name = "friction_cone";
        pc.function = std::make_shared<const FrictionCone>(c.dynamics, parameterMap,
                                                           spec.constraints.frictionCoefficient);
        pc.scale = Eigen::VectorXd::Constant(pc.function->numOutputs(), bodyWeight_N);
        if (liftoff) pc.nodes = allButLast;  // F_z = 0 there: the pyramid would pin F_h too
        pc.interiorPoints = spec.constraints.interiorPoints;
        ph.pathConstraints.push_back(pc);
      }
      if (liftoff) {
        ocp::PathConstraint pc;
        pc.name = "liftoff_zero_force";
        pc.function = force;
        pc.lower = pc.upper = Eigen::VectorXd::Zero(1);
        pc.scale = Eigen::VectorXd::Constant(1, bodyWeight_N);
        pc.nodes = {-1};
        ph.pathConstraints.push_back(pc);
      }
      if (spec.constraints.takeoffBehindBoard && i == takeoff) {
        ocp::PathConstraint pc;
        pc.name = "takeoff_behind_board";
        pc.function = std::make_shared<const PointKinematics>(
            model, std::vector<PointComponent>{{c.point, false, 0, c.rollRadius_m}});
        pc.lower = Eigen::VectorXd::Constant(1, -ocp::kInf);
        pc.upper = Eigen::VectorXd::Constant(1, spec.constraints.boardX_m);
        // A pinned point stays where it touched down; a rolling one moves: every node.
        if (c.rollRadius_m == 0) pc.nodes = {0};
        ph.pathConstraints.push_back(pc);
      }
    }

    // Objective: tracking at every node once, control regularisation at every node.
    std::vector<int> tracked = i == 0 ? range(0, N + 1) : range(1, N + 1);
    out.trackedNodes.push_back(tracked);
    if (spec.objective.trackingWeight > 0 && !synthesis) {
      ocp::LeastSquaresTerm t;
      t.name = "tracking";
      t.residual = tracking;
      t.nodes = tracked;
      ph.leastSquaresTerms.push_back(t);
    }
    if (spec.objective.controlWeight > 0) {
      ocp::LeastSquaresTerm t;
      t.name = "control";
      t.weight = 2 * spec.objective.controlWeight;  // weight/2 |u|^2 = gamma_u |u|^2
      t.residual = control;
      ph.leastSquaresTerms.push_back(t);
    }
    P.phases.push_back(std::move(ph));
  }

  if (spec.constraints.endAtWindow && !synthesis) {
    // t_end = reference.end_s at the last node of the last phase.
    ocp::PointConstraint pc;
    pc.name = "end_at_window";
    const double end = spec.reference.end_s;
    pc.function = std::make_shared<const ocp::LambdaPointFunction>(
        1, [end](const ocp::PointArgs& a, ocp::VectorOut r) { r[0] = a.t[0] - end; },
        [](const ocp::PointArgs&, ocp::PointJacobian& j) { j.t[0][0] = 1.0; },
        std::vector<std::string>{"end_time"}, true);
    pc.nodes = {{np - 1, -1}};
    pc.scale = Eigen::VectorXd::Constant(1, 0.01);
    P.pointConstraints.push_back(pc);
  }

  for (int i = 0; i + 1 < np; ++i) {
    ocp::Transition t;
    const std::string& td = out.phases[i + 1].touchdownPoint;
    t.name = td.empty() ? "liftoff" : "touchdown_" + td;
    if (!td.empty())
      t.map = std::make_shared<const TouchdownImpactMap>(model, td, out.phases[i + 1].rollRadius_m);
    P.transitions.push_back(t);
  }
  return out;
}

PassiveSpringDamper LongJumpOcp::rspSpring(const Model& model,
                                           const Eigen::VectorXd& parameters) const {
  const PassiveSpringDamper& spring = *model.passiveAnkle();
  if (springParameterOffset < 0) return spring;
  return LongJumpPhaseDynamics::withSpringParameters(spring,
                                                     parameters.segment(springParameterOffset, 3));
}

ocp::Iterate guessFromReference(const LongJumpOcp& ocp, const ReferenceMotion& ref) {
  const ocp::Problem& P = ocp.problem;
  const Model& model = ocp.phases.front().dynamics->model();
  const StateLayout L(model);
  const int nu = L.nact();
  // Without given torques: inverse dynamics of the reference (paper: torques "from inverse
  // dynamics where loads exist"). In flight the load is known (none); in contact the measured
  // GRF acts at the contact point where it was measured, else none (the stance leg's torques
  // are then only a start).
  MultibodyDynamics dyn(model);
  if (model.passiveAnkle() && ocp.springParameterOffset >= 0)
    dyn.setPassiveAnkle(ocp.rspSpring(model, ocp.parameterGuess));
  Eigen::VectorXd generalized(model.nq());
  auto inverseDynamicsAt = [&](const ComposedPhase& c, double t) -> Eigen::VectorXd {
    std::vector<ExternalLoad> loads;
    if (c.kind == PhaseKind::Contact && c.contactIndex >= 0 &&
        c.contactIndex < static_cast<int>(ref.measuredGrf.size())) {
      const Table& m = ref.measuredGrf[c.contactIndex];
      const Eigen::VectorXd mt = m.column("time");
      if (t >= mt[0] && t <= mt[mt.size() - 1]) {
        ExternalLoad load;
        const int point = model.pointIndex(c.point);
        load.segment = model.segmentIndex(model.points()[point].segment);
        dyn.setState(ref.spline.value(t), ref.spline.derivative(t));
        // The point, or where a rolling forefoot touches the ground.
        load.point = dyn.contactPosition(*c.dynamics->contact());
        const char* names[] = {"force_x", "force_y", "force_z"};
        for (int a = 0; a < 3; ++a)
          if (m.hasColumn(names[a])) load.force[a] = interpolateLinear(mt, m.column(names[a]), t);
        loads.push_back(load);
      }
    }
    dyn.calcInverseDynamics(ref.spline.value(t), ref.spline.derivative(t),
                            ref.spline.secondDerivative(t), loads, generalized);
    Eigen::VectorXd tau(nu);
    for (int k = 0; k < nu; ++k) tau[k] = generalized[model.actuatedDofs()[k]];
    return tau;
  };
  auto torqueAt = [&](const ComposedPhase& c, double t) -> Eigen::VectorXd {
    const Eigen::VectorXd& T = ref.torqueTime;
    if (T.size() == 0) return inverseDynamicsAt(c, t);
    Eigen::VectorXd tau(nu);
    for (int k = 0; k < nu; ++k) tau[k] = interpolateLinear(T, ref.torques.col(k), t);
    return tau;
  };
  std::vector<ocp::PhaseTrajectory> trajectories;
  std::vector<double> durations;
  for (size_t i = 0; i < ocp.phases.size(); ++i) {
    const ComposedPhase& c = ocp.phases[i];
    const ocp::Duration& d = P.phases[i].duration;
    const double duration = std::clamp(c.refEnd_s - c.refStart_s, d.lower, d.upper);
    durations.push_back(duration);
    const int K = std::max(3, static_cast<int>(std::ceil(duration / 0.002)) + 1);
    ocp::PhaseTrajectory tr;
    tr.times.resize(K);
    tr.states.resize(L.nx(), K);
    tr.controls.resize(nu, K);
    for (int k = 0; k < K; ++k) {
      const double rel = duration * k / (K - 1);
      const double t = c.refStart_s + (c.refEnd_s - c.refStart_s) * k / (K - 1);
      tr.times[k] = rel;
      Eigen::VectorXd x(L.nx());
      L.q(x) = ref.spline.value(t);
      L.qdot(x) = ref.spline.derivative(t);
      L.tau(x) = torqueAt(c, t);
      tr.states.col(k) = x;
      constexpr double h = 0.01;  // ID torques are noisy: a 20 ms difference for dtau/dt
      tr.controls.col(k) = (torqueAt(c, t + h) - torqueAt(c, t - h)) / (2 * h);
    }
    trajectories.push_back(std::move(tr));
  }
  Eigen::VectorXd parameters = ocp.parameterGuess;
  for (size_t i = 0; i < P.parameters.size(); ++i)
    parameters[i] = std::clamp(parameters[i], P.parameters[i].lower, P.parameters[i].upper);
  return ocp::guessFromTrajectories(P, trajectories, durations, parameters);
}

}  // namespace longjump::experiments
