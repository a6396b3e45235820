#include "loop/phase_loop.hpp"

#include <slipstep/common/format.hpp>
#include <slipstep/execution/control/correction.hpp>
#include <slipstep/execution/control/sample_hold.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace slipstep::execution {

namespace {

constexpr double kMaxRelease = 0.02;  // s: a foot still on the ground this long after the planned take-off fails the step

// Keeps a sample in the trajectory when trajectory_dt has passed since the last one kept.
void keepTrajectory(const multibody::Model& m, multibody::Data& data, const PlantSample& sm, const StepEnv& env,
                    TrajectoryPhase phase, ExecutionResult& r) {
  const double dt = env.o.trajectory_dt;
  if (!(dt > 0.0)) return;
  if (!r.trajectory.empty() && sm.t < r.trajectory.back().t + dt - 1e-9) return;
  const dynamics::FlightState c = comFlightState(m, data, sm.q, sm.qd);
  r.trajectory.push_back(TrajectorySample{sm.t, static_cast<int>(env.i), phase, sm.q, sm.qd, sm.u, sm.forces,
                                          Eigen::Vector2d(c.x, c.y), Eigen::Vector2d(c.vx, c.vy)});
}

// Folds a phase's samples into the report: the CoM path, the torque peaks, the contact forces
// (and the trajectory, when it is kept).
void absorb(RobotHooks& h, const StepEnv& env, multibody::Data& data, const std::vector<PlantSample>& samples,
            bool stance, ExecutedStep& s, ExecutionResult& r, bool& first,
            TrajectoryPhase phase = TrajectoryPhase::flight) {
  const multibody::Model& m = h.model();
  const bool inf = h.nonFiniteTorqueIsInfinite();
  for (const PlantSample& sm : samples) {
    keepTrajectory(m, data, sm, env, stance ? TrajectoryPhase::stance : phase, r);
    const Eigen::Vector2d c = centerOfMass(m, data, sm.q);
    r.com_path.emplace_back(sm.t, c.x(), c.y());
    for (int k = 0; k < m.nu(); ++k) {
      JointTorquePeak& jp = s.torques[static_cast<std::size_t>(k)];
      if (!inf) jp.peak = std::max(jp.peak, std::abs(sm.u[k]));
      else if (std::isfinite(sm.u[k])) jp.peak = std::max(jp.peak, std::abs(sm.u[k]));
      else jp.peak = std::numeric_limits<double>::infinity();
    }
    h.accountForces(env, stance, sm, s, r, first);
  }
}

// The law with the run's stop polled at every evaluation: a stop unwinds the plant's phase
// (both plants call the law from their own C++ loops, never from inside MuJoCo's).
TorqueLaw stoppable(TorqueLaw law, const common::StopToken& stop) {
  if (!stop.active()) return law;
  return [law = std::move(law), stop](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) {
    stop.throwIfCancelled();
    law(v, u);
  };
}

ExecutionResult runPhasesOf(RobotHooks& h, Plant& plant, const std::vector<dynamics::Jump>& plan, const ExecutorOptions& o,
                            const terrain::Terrain& terrain, const dynamics::SlipParams& slip, ExecutionResult& r) {
  const multibody::Model& m = h.model();
  multibody::Data data(m);
  const double g = slip.g();
  const double l0 = slip.l0();
  double t = 0.0;
  // Each law is evaluated at the middle of the period the plant holds its torque for
  // (control/sample_hold.hpp), with the phase's contacts on the controller's model.
  const double h_hold = o.midpoint_hold ? plant.controlPeriod() : 0.0;
  const auto held = [&m, h_hold](TorqueLaw law, std::vector<int> contacts) {
    return midpointHeld(std::move(law), m, std::move(contacts), h_hold);
  };
  std::vector<dynamics::Jump> steps = plan;  // the plan in force (replaced from step i by a replan)
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (i > 0 && o.replan) {
      const SensorState xr = plant.read();
      ReplanRecord rec;
      rec.step = static_cast<int>(i);
      rec.apex = apexOf(g, comFlightState(m, data, xr.q, xr.qd));
      std::vector<dynamics::Jump> next = o.replan(i, rec.apex);
      o.stop.throwIfCancelled();  // a replan cut short by the stop is no plan to follow
      rec.steps = static_cast<int>(next.size());
      if (!next.empty()) {
        rec.replaced = true;
        rec.foothold_shift = next.front().touchdown.foothold.x - steps[i].touchdown.foothold.x;
        steps.resize(i);
        steps.insert(steps.end(), std::make_move_iterator(next.begin()), std::make_move_iterator(next.end()));
      }
      r.replans.push_back(rec);
    }
    const dynamics::Jump& planned = steps[i];
    const StepEnv env{steps, i, planned, o, terrain, slip};
    const std::string where = "step " + std::to_string(i);
    ExecutedStep s = beginStep(m, static_cast<int>(i), planned);
    bool first = true;  // the step's first contact-force sample is still to come
    if (const std::string why = h.prepareStep(env, s, r); !why.empty()) {
      r.steps.push_back(s);
      return failExecution(r, multibody::FaultReason::none, t, where + ": " + why);
    }
    if (i == 0) {
      const auto [q0, qd0] = h.startState(env);
      plant.reset(0.0, q0, qd0);
      const SensorState x0 = plant.read();
      h.figure(r, x0, "start");
      if (const std::string why = h.startProblem(x0); !why.empty())
        return failExecution(r, multibody::FaultReason::body_below_ground, x0.t, why);
    }
    // --- flight to the touch-down of step i
    const SensorState x = plant.read();
    t = x.t;
    s.apex_achieved = apexOf(g, comFlightState(m, data, x.q, x.qd));
    s.reached = StepReached::apex;
    const FlightSetup F = h.flight(env, x, s);
    if (!F.fail.empty()) {
      r.steps.push_back(s);
      return failExecution(r, multibody::FaultReason::none, t, where + ": " + F.fail);
    }
    s.t_touchdown_expected = F.t_expected;  // the flight controller's prediction, also for a flight that fails
    const PhaseReport fr = plant.run(stoppable(held(F.law, {}), o.stop), PhaseRequest{F.t_end, {}, EndOn::first_touchdown, {}});
    first = h.firstForceSample(false, first, s);
    absorb(h, env, data, fr.samples, false, s, r, first);
    if (fr.touchdown && F.landing_contact >= 0 && fr.touchdown->contact != F.landing_contact) {
      r.steps.push_back(s);
      return failExecution(r, multibody::FaultReason::none, fr.touchdown->t,
                           where + " flight: the wrong foot (" + m.contact(fr.touchdown->contact).name +
                               ") touched the ground");
    }
    if (!fr.touchdown && fr.end == PhaseEnd::fault) {
      r.steps.push_back(s);
      return failExecution(r, fr.fault, fr.t, where + " flight: " + fr.message);
    }
    if (fr.touchdown) {
      if (F.check_touchdown) {
        if (const std::string why = F.check_touchdown(fr.touchdown->t); !why.empty()) {
          r.steps.push_back(s);
          return failExecution(r, multibody::FaultReason::none, fr.touchdown->t, where + ": " + why);
        }
      }
      s.impact_energy = fr.touchdown->energy_lost;
    } else {
      // The horizon passed in the air: the plant did not land the foot, and nothing puts it there.
      const SensorState xe = plant.read();
      const int lc = F.landing_contact >= 0 ? F.landing_contact : 0;
      const Eigen::Vector2d f = pointPosition(m, data, xe.q, m.contact(lc).point);
      r.steps.push_back(s);
      return failExecution(r, multibody::FaultReason::none, fr.t,
                           where + ": " + F.no_touchdown + " (the foot is " +
                               common::formatNumber(f.y() - terrain.groundHeight(f.x()), 3) + " m above the ground)");
    }
    const SensorState xt = plant.read();
    t = xt.t;
    r.energy_lost += s.impact_energy;
    s.t_touchdown = t;
    h.figure(r, xt, "touch_down");
    const Eigen::Vector2d foot = pointPosition(m, data, xt.q, h.footholdPoint(env));
    s.foothold_achieved = dynamics::Foothold{foot.x(), foot.y()};
    const dynamics::FlightState com_td = comFlightState(m, data, xt.q, xt.qd);
    s.alpha_td_achieved = std::atan2(com_td.y - foot.y(), foot.x() - com_td.x);
    s.l_td_achieved = std::hypot(com_td.y - foot.y(), foot.x() - com_td.x);
    s.reached = StepReached::touch_down;
    s.foothold_error = foot.x() - planned.touchdown.foothold.x;
    s.foothold_error_rel = std::abs(s.foothold_error) / l0;
    for (const dynamics::Range& f : o.forbidden)
      if (foot.x() >= f.min && foot.x() <= f.max) s.foothold_forbidden = true;
    h.touchedDown(env, foot, s);

    // --- stance, from the actual touch-down
    const StanceSetup S = h.stance(env, xt, foot, s);
    if (!S.fail.empty()) {
      r.steps.push_back(s);
      return failExecution(r, multibody::FaultReason::none, t, where + ": " + S.fail);
    }
    const PhaseReport sr = plant.run(stoppable(held(S.law, {S.contact}), o.stop), PhaseRequest{S.t_end, {S.contact}, EndOn::horizon, S.stop});
    first = h.firstForceSample(true, first, s);
    absorb(h, env, data, sr.samples, true, s, r, first);
    if (S.stance_error)
      for (const PlantSample& sm : sr.samples)
        if (const std::optional<double> e = S.stance_error(sm)) s.max_stance_error = std::max(s.max_stance_error, std::abs(*e));
    if (sr.end == PhaseEnd::fault) {
      r.steps.push_back(s);
      return failExecution(r, sr.fault, sr.t, where + " stance: " + sr.message);
    }
    if (S.stop && sr.end != PhaseEnd::stopped) {
      r.steps.push_back(s);
      return failExecution(r, multibody::FaultReason::none, sr.t, where + " stance: " + S.not_stopped(plant.read()));
    }
    s.t_takeoff_expected = S.liftoff_reference;
    const double t_ref = std::isnan(S.liftoff_reference) ? sr.t : S.liftoff_reference;
    for (const PlantEvent& e : sr.events) {
      if (e.kind == PlantEventKind::lift_off && s.early_liftoff == 0.0 && !(sr.liftoff && e.t == sr.liftoff->t))
        s.early_liftoff = std::max(0.0, t_ref - e.t);
      if (S.other_touchdown_fails && e.kind == PlantEventKind::touch_down && e.contact != S.contact) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, e.t,
                             where + " stance: the swing foot (" + m.contact(e.contact).name + ") touched the ground");
      }
    }
    SensorState xo = plant.read();
    if (std::find(xo.contacts.begin(), xo.contacts.end(), S.contact) != xo.contacts.end()) {
      // Still on the ground at the planned take-off: the robot's release law runs until the
      // plant lets the foot go (the take-off is the plant's lift-off).
      if (TorqueLaw release = h.releaseLaw(env, xo)) {
        const double t_max = xo.t + kMaxRelease;
        const PhaseReport lr =
            plant.run(stoppable(held(release, {S.contact}), o.stop), PhaseRequest{t_max, {S.contact}, EndOn::liftoff, {}, xo.t});
        absorb(h, env, data, lr.samples, false, s, r, first, TrajectoryPhase::release);  // not the stance's forces
        if (lr.end != PhaseEnd::liftoff) {
          r.steps.push_back(s);
          if (lr.end == PhaseEnd::fault) return failExecution(r, lr.fault, lr.t, where + " take-off: " + lr.message);
          return failExecution(r, multibody::FaultReason::none, lr.t,
                               where + " take-off: the foot had not left the ground " +
                                   common::formatNumber(kMaxRelease, 3) + " s after the planned take-off");
        }
        xo = plant.read();
      }
    }
    t = xo.t;
    s.t_takeoff = t;
    h.figure(r, xo, "take_off");
    const dynamics::FlightState com_to = comFlightState(m, data, xo.q, xo.qd);
    s.alpha_to_achieved = std::atan2(com_to.y - foot.y(), foot.x() - com_to.x);
    s.l_to_achieved = std::hypot(com_to.y - foot.y(), foot.x() - com_to.x);
    s.next_apex_achieved = apexOf(g, com_to);
    s.reached = StepReached::take_off;
    s.apex_height_error = s.next_apex_achieved.y - planned.next_apex.y;
    s.apex_speed_error = s.next_apex_achieved.vx - planned.next_apex.vx;
    const double h_next = i + 1 < steps.size() ? steps[i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
    s.apex_height_error_rel = std::abs(s.apex_height_error) / std::max(planned.next_apex.y - h_next, 1e-9);
    s.apex_speed_error_rel = std::abs(s.apex_speed_error) / std::max(std::abs(planned.next_apex.vx), 1e-9);
    h.tookOff(env, foot, s);
    judgeStep(r, s, o.tolerance, h.forbiddenDetail());
    r.steps.push_back(std::move(s));
    if (o.progress) o.progress(i + 1, steps.size());
    if (i + 1 < steps.size()) plant.clearGround(h.clearance(env));
  }
  finishExecution(r, t);
  return r;
}

}  // namespace

ExecutionResult runPhases(RobotHooks& h, Plant& plant, const std::vector<dynamics::Jump>& plan, const ExecutorOptions& o,
                          const terrain::Terrain& terrain, const dynamics::SlipParams& slip, ExecutionResult r) {
  try {
    o.stop.throwIfCancelled();
    return runPhasesOf(h, plant, plan, o, terrain, slip, r);
  } catch (const common::Cancelled&) {
    // The steps finished before the stop are the partial report; the step under way is not
    // (nor its samples on the CoM path). The time is the plant's when the stop landed.
    const double kept = r.steps.empty() ? 0.0 : r.steps.back().t_takeoff;
    std::erase_if(r.com_path, [kept](const Eigen::Vector3d& sample) { return sample[0] > kept + 1e-12; });
    std::erase_if(r.trajectory, [kept](const TrajectorySample& sample) { return sample.t > kept + 1e-12; });
    return failExecution(r, multibody::FaultReason::none, plant.read().t,
                         "step " + std::to_string(r.steps.size()) + ": cancelled");
  }
}

}  // namespace slipstep::execution
