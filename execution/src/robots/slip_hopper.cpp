#include "robots/slip_hopper.hpp"

#include "loop/report.hpp"

#include <slipstep/common/format.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/execution/control/correction.hpp>
#include <slipstep/execution/control/flight_control.hpp>
#include <slipstep/execution/control/stance_control.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace slipstep::execution::slip_hopper {

namespace {

constexpr double kAlphaToReach = 0.2;  // rad: the take-off angles searched around the planned one
constexpr double kFlightOvertime = 0.5;  // the flight may last this fraction of its plan longer before it fails
// Joint PD of the release (N m/rad, N m s/rad): about 20 rad/s on the torso (0.1 kg m^2),
// stiff against the few ms a soft contact takes to let go.
constexpr double kReleaseKp = 50.0;
constexpr double kReleaseKd = 1.0;

}  // namespace

// The stance's closed form is a central force about its pivot, so on a point foot the ground
// force passes through the CoM and the angular momentum about it, H, stays what the touch-down
// left. A ball foot (MuJoCo's sphere) rolls: the force acts at its moving contact, off the
// pivot, and adds some every stance (1.25e-3 kg m^2/s with the 1 mm sphere), which nothing
// took out: over 20 hops the torso turned by a radian. With the force along CoM - pivot, only
// the pivot's offset along the ground from where the force acts has a moment about the CoM:
// dH/dt = (x_force - x_pivot) F_y. Pivoting the closed form a distance s ahead of the foot
// therefore changes H over the stance by -s J_y, J_y the vertical impulse, m (vy_to - vy_td) +
// m g t_stance (predicted from the plan). s = H / J_y takes out the momentum there is at the
// touch-down; what the stance's contact adds is taken out at the next one, so H stays near
// that one stance's share instead of growing. The closed form is exact about any pivot (the
// take-off correction plans about it), so the shift costs no unpredicted speed, unlike a force
// across the leg; the foot itself stays where it landed. On the internal plant's point foot H
// stays ~1e-5 and the shift is micrometres.
double momentumPivotShift(const multibody::Model& m, multibody::Data& d, const SensorState& x, const dynamics::Jump& planned,
                          double g, double max_shift, double H_target) {
  const double mass = m.totalMass();
  const double vy = centerOfMassVelocity(m, d, x.q, x.qd).y();
  const double J = mass * (planned.takeoff.vy - vy) + mass * g * planned.t_stance;
  if (!(J > 0.0)) return 0.0;
  return std::clamp((angularMomentumAboutCom(m, d, x.q, x.qd) - H_target) / J, -max_shift, max_shift);
}

Hooks::Hooks(const multibody::Robot& robot, const terrain::Terrain& terrain, Layout layout)
    : robot_(robot), model_(robot.model), terrain_(terrain), data_(model_), layout_(layout) {}

// At the first apex (plus start_offset) in the first nominal posture, absolute rates zero (H = 0).
std::pair<Eigen::VectorXd, Eigen::VectorXd> Hooks::startState(const StepEnv& env) {
  const ExecutorOptions& o = env.o;
  const dynamics::ApexState a0{env.steps.front().apex.x + o.start_offset.x, env.steps.front().apex.y + o.start_offset.y,
                               env.steps.front().apex.vx + o.start_offset.vx};
  const Eigen::VectorXd theta = absoluteAngles(model_, robot_.postures.front().q);
  Eigen::VectorXd q = configurationFromAbsolute(model_, theta, Eigen::Vector2d::Zero());
  const Eigen::Vector2d c0 = centerOfMass(model_, data_, q);
  q = configurationFromAbsolute(model_, theta, Eigen::Vector2d(a0.x, a0.y) - c0);
  Eigen::VectorXd qd = velocityFromAbsolute(model_, Eigen::VectorXd::Zero(model_.numLinks()), Eigen::Vector2d(a0.vx, 0.0));
  return {std::move(q), std::move(qd)};
}

std::string Hooks::startProblem(const SensorState& x) {
  const Eigen::Vector2d foot = pointPosition(model_, data_, x.q, layout_.foot_point);
  const double ground = layout_.sole_back > 0.0 || layout_.sole_front > 0.0
                            ? terrain_.maxHeight(foot.x() - layout_.sole_back, foot.x() + layout_.sole_front)
                            : terrain_.groundHeight(foot.x());
  if (foot.y() <= ground) return "the start posture puts the foot below the ground (apex too low for the posture)";
  return "";
}

// The flight ends at the plant's touch-down: a little before the planned time (tracking error)
// or, when the foot arrives at rest just above the ground, just after it, the posture then held
// (FlightPlan::profile) so the foot falls with the body.
FlightSetup Hooks::flight(const StepEnv& env, const SensorState& x, ExecutedStep& s) {
  const ExecutorOptions& o = env.o;
  const dynamics::Jump& planned = env.planned;
  const dynamics::FlightState com = comFlightState(model_, data_, x.q, x.qd);
  StepCorrection& c = s.correction;
  double alpha_td = planned.alpha_td;
  if (o.correct_touchdown) {
    alpha_td = correctTouchdown(env.slip, com, planned, c);
  } else {
    StepCorrection tmp;
    (void)correctTouchdown(env.slip, com, planned, tmp);  // the predictions, for the report
    c = tmp;
    c.touchdown_corrected = false;
    c.alpha_td_applied = planned.alpha_td;
    c.foothold_predicted = c.foothold_uncorrected;
  }
  s.alpha_td_applied = alpha_td;
  const TouchdownTarget target{env.slip.l0(), alpha_td, planned.touchdown.foothold.y - o.touchdown_lowering};
  FlightOptions fo;
  fo.foot_point = layout_.foot_point;
  fo.profiled_links = layout_.profiled;
  fo.held_link = layout_.held_link;
  fo.held_angle = layout_.held_angle;
  fo.late_decay = layout_.late_decay;
  fo.toe_pitch = layout_.toe_pitch;
  fo.pitch_heel = layout_.sole_back;
  fo.gains = o.flight_gains;
  ClearanceSpec clear;
  clear.margin = o.foot_clearance;
  clear.sole_back = layout_.sole_back;
  clear.sole_front = layout_.sole_front;
  clear.joint_margin = layout_.joint_margin;
  const FlightPlan fp = planFlightClear(model_, x.q, x.qd, x.t, target, fo, terrain_, clear);
  s.flight_lift = fp.lift;
  FlightSetup f;
  if (!fp.ok()) {
    static constexpr const char* kWhy[] = {"ok", "no touch-down height on the ballistic path", "Newton did not converge",
                                           "singular Jacobian"};
    f.fail = "no flight plan to the touch-down posture (alpha_td " + common::formatNumber(alpha_td) + " rad: " +
             kWhy[static_cast<int>(fp.status)] + ", residual " + common::formatNumber(fp.residual, 3) + ")";
    return f;
  }
  const auto fc = std::make_shared<const FlightController>(model_, fp, o.flight_gains);
  f.law = [fc](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) { (void)fc->torques(v.t, v.q, v.qd, u); };
  // Past T the profiled angles hold their touch-down values at zero rate (FlightPlan::profile),
  // so a foot short of the ground at T falls with the body until it lands.
  f.t_expected = x.t + fp.T;
  f.t_end = x.t + (1.0 + kFlightOvertime) * fp.T;
  f.landing_contact = layout_.contact;
  f.no_touchdown = "no touch-down " + common::formatNumber(kFlightOvertime * fp.T, 3) + " s after the planned touch-down";
  return f;
}

// correctTakeoff from the actual CoM after the impact (variable take-off length, Piovan-Byl
// IV.B) gives the re-solved closed-form jump; StanceController tracks it to its take-off time.
StanceSetup Hooks::stance(const StepEnv& env, const SensorState& x, const Eigen::Vector2d& foot, ExecutedStep& s) {
  const ExecutorOptions& o = env.o;
  const dynamics::Jump& planned = env.planned;
  const dynamics::SlipParams& p = env.slip;
  StepCorrection& c = s.correction;
  const dynamics::FlightState com_td = comFlightState(model_, data_, x.q, x.qd);
  // The closed form's pivot, shifted along the ground so the ground force's moment about the
  // CoM takes out the angular momentum (momentumPivotShift); the foot stays where it landed.
  double H_target = 0.0;
  if (layout_.trunk_link >= 0) {
    const Eigen::VectorXd th = absoluteAngles(model_, x.q);
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(model_.numLinks());
    unit[layout_.trunk_link] = 1.0;
    const double h = angularMomentumAboutCom(model_, data_, x.q, velocityFromAbsolute(model_, unit, Eigen::Vector2d::Zero()));
    H_target = -h * (th[layout_.trunk_link] - layout_.trunk_angle) / layout_.trunk_time;
  }
  const double shift =
      o.momentum_pivot ? momentumPivotShift(model_, data_, x, planned, p.g(), layout_.max_pivot_shift, H_target) : 0.0;
  s.pivot_shift = shift;
  const Eigen::Vector2d pivot(foot.x() + shift, foot.y());
  const dynamics::Foothold fh{pivot.x(), pivot.y()};
  bool ok_to = false;
  if (o.correct_takeoff) {
    ok_to = correctTakeoff(p, com_td, fh, planned, o.takeoff_goal, c);
  } else {
    ok_to = plannedTakeoff(p, com_td, fh, planned, c);
  }
  if (o.correct_takeoff && o.balanced_takeoff) {
    const double h_next =
        env.i + 1 < env.steps.size() ? env.steps[env.i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
    ok_to = balancedTakeoff(p, com_td, fh, planned, o.tolerance.apex_height * std::max(planned.next_apex.y - h_next, 1e-9),
                            o.tolerance.apex_speed * std::max(std::abs(planned.next_apex.vx), 1e-9), kAlphaToReach, c) ||
            ok_to;
  }
  StanceSetup st;
  if (!ok_to || !c.jump.stance) {
    st.fail = "no closed-form stance from the actual touch-down: " + c.jump.reason;
    return st;
  }
  s.alpha_to_applied = c.jump.alpha_to;
  const auto sc = std::make_shared<const StanceController>(
      model_, pivot, x.t, ActiveSlipReference(p.g(), *c.jump.stance, c.jump.alpha_to), o.stance_gains, 0.0,
      layout_.idle_actuator);
  // The law's model of the stance is the foot held (the phase's mode), whatever the contact
  // flag says at an instant: a soft contact (MuJoCo) flickers while it settles, and a
  // computed torque on the free-floating model then asks for unbounded torques.
  st.law = [sc, contact = layout_.contact](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) {
    (void)sc->torques(v.t, v.q, v.qd, multibody::ContactSet(&contact, 1), u);
  };
  st.contact = layout_.contact;
  st.t_end = sc->takeoffTime();
  st.liftoff_reference = st.t_end;
  st.stance_error = [sc](const PlantSample& sm) -> std::optional<double> {
    const StanceOutputs out = sc->outputs(sm.t, sm.q, sm.qd);
    if (!out.ref.in_stance) return std::nullopt;
    return out.e[0];
  };
  return st;
}

// Lift the foot clear of rounding below the ground so the next flight does not start with a
// touch-down (0.01 um; the CoM moves by the same).
Clearance Hooks::clearance(const StepEnv&) const { return Clearance{layout_.foot_point, 1e-8, 0.0}; }

// Past the planned take-off on a soft contact: hold the take-off posture (joint PD, zero
// rates) so the leg, rigid, is carried off the ground by the body's upward speed; or the next
// flight's law (Layout::release_flies).
TorqueLaw Hooks::releaseLaw(const StepEnv& env, const SensorState& end) {
  if (layout_.release_flies) {
    // The next flight's law, planned from here (flight() plans it again from the lift-off).
    ExecutedStep scratch;
    if (env.i + 1 < env.steps.size()) {
      const StepEnv next{env.steps, env.i + 1, env.steps[env.i + 1], env.o, env.terrain, env.slip};
      FlightSetup f = flight(next, end, scratch);
      if (f.fail.empty() && f.law) return std::move(f.law);
    } else {
      // After the last step: the flight of the same jump repeated from the planned next apex on
      // the same ground, so that the last release is the others' (limp, the sole did not leave
      // the ground; held, the leg pushed on while the soft contact let go: +3 % of apex speed).
      const std::vector<dynamics::Jump> again{dynamics::symmetricJump(env.slip, env.planned.next_apex, env.planned.alpha_td,
                                                                      env.planned.touchdown.foothold.y)};
      if (again[0].ok()) {
        const StepEnv next{again, 0, again[0], env.o, env.terrain, env.slip};
        FlightSetup f = flight(next, end, scratch);
        if (f.fail.empty() && f.law) return std::move(f.law);
      }
    }
    // With no flight plan the posture is held, below.
  }
  const std::vector<int>& dofs = model_.actuatedDofs();
  Eigen::VectorXd hold(static_cast<Eigen::Index>(dofs.size()));
  for (std::size_t k = 0; k < dofs.size(); ++k) hold[static_cast<Eigen::Index>(k)] = end.q[dofs[k]];
  return [hold, dofs](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) {
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      u[i] = kReleaseKp * (hold[i] - v.q[dofs[k]]) - kReleaseKd * v.qd[dofs[k]];
    }
  };
}

// The stance's samples only: a soft contact meets and leaves the ground at zero force, in the
// flight's last sample and in the release after the planned take-off.
void Hooks::accountForces(const StepEnv&, bool stance, const PlantSample& sm, ExecutedStep& s, ExecutionResult&,
                          bool& first) {
  if (stance) accountContactForces(terrain_, sm.forces, s, first);
}

void Hooks::figure(ExecutionResult& r, const SensorState& x, const char* event) {
  r.figures.push_back(stickFigure(robot_, model_, data_, x.q, x.t, event));
}

}  // namespace slipstep::execution::slip_hopper
