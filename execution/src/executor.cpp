#include "slipstep/execution/executor.hpp"
#include "loop/report.hpp"
#include "slipstep/terrain/ground.hpp"
#include "slipstep/execution/robots/garofalo5_run.hpp"

#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/execution/robots/guo4.hpp"
#include "slipstep/execution/control/stance_control.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace slipstep::execution {

std::string_view toString(ExecutionStatus s) {
  switch (s) {
    case ExecutionStatus::tracked: return "tracked";
    case ExecutionStatus::degraded: return "degraded";
    case ExecutionStatus::failed: return "failed";
  }
  return "?";
}

namespace {
std::string pointFootSupports(const multibody::Robot& robot) {
  const multibody::Model& m = robot.model;
  if (!m.floatingBase()) return "the executor needs a floating-base model";
  if (m.numLinks() != 3 || m.nu() != 2) return "the executor drives 3-link models with 2 actuated joints (the Tamaddoni hopper)";
  if (m.numContacts() < 1 || m.contact(0).type != multibody::ContactType::point) return "the executor needs a point foot as contact 0";
  if (robot.postures.empty()) return "the model has no nominal posture to start the flight from";
  return "";
}
}  // namespace

std::string executorSupports(const multibody::Robot& robot) {
  if (isGuoHopper(robot)) return guoExecutorSupports(robot);
  if (bipedRunSupports(robot).empty()) return "";
  const std::string why = pointFootSupports(robot);
  if (why.empty()) return "";
  return why + "; or the 4-link flat-foot hopper (Guo), or the 5-link biped (running)";
}

namespace {

constexpr int kFootContact = 0;
constexpr double kAlphaToReach = 0.2;  // rad: the take-off angles searched around the planned one
constexpr double kMaxTouchdownGap = 1e-3;  // m: a foot higher than this at the planned time has not landed

struct Phase {
  multibody::HybridResult run;
  bool ended_by_event = false;
  double t = 0.0;
  Eigen::VectorXd q, qd;
};

class Runner {
 public:
  Runner(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& p, const ExecutorOptions& o)
      : robot_(robot), model_(robot.model), terrain_(terrain), p_(p), o_(o), data_(model_) {
    foot_point_ = model_.contact(kFootContact).point;
  }

  ExecutionResult run(const std::vector<dynamics::Jump>& steps) {
    ExecutionResult r;
    const double g = p_.g();
    // Start at the first apex in the first nominal posture, absolute rates zero.
    const dynamics::ApexState a0{steps.front().apex.x + o_.start_offset.x, steps.front().apex.y + o_.start_offset.y,
                       steps.front().apex.vx + o_.start_offset.vx};
    const Eigen::VectorXd theta = absoluteAngles(model_, robot_.postures.front().q);
    Eigen::VectorXd q = configurationFromAbsolute(model_, theta, Eigen::Vector2d::Zero());
    const Eigen::Vector2d c0 = centerOfMass(model_, data_, q);
    q = configurationFromAbsolute(model_, theta, Eigen::Vector2d(a0.x, a0.y) - c0);
    Eigen::VectorXd qd = velocityFromAbsolute(model_, Eigen::VectorXd::Zero(model_.numLinks()), Eigen::Vector2d(a0.vx, 0.0));
    double t = 0.0;
    figure(r, t, q, "start");
    {
      const Eigen::Vector2d foot = pointPosition(model_, data_, q, foot_point_);
      if (foot.y() <= terrain_.groundHeight(foot.x())) {
        return failExecution(r, multibody::FaultReason::body_below_ground, t,
                    "the start posture puts the foot below the ground (apex too low for the posture)");
      }
    }
    const double l0 = p_.l0();
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const dynamics::Jump& planned = steps[i];
      ExecutedStep s = beginStep(model_, static_cast<int>(i), planned);
      // --- flight to the touch-down of step i
      const dynamics::FlightState com = comState(q, qd);
      s.apex_achieved = apexOf(g, com);
      StepCorrection& c = s.correction;
      double alpha_td = planned.alpha_td;
      if (o_.correct_touchdown) {
        alpha_td = correctTouchdown(p_, com, planned, c);
      } else {
        StepCorrection tmp;
        (void)correctTouchdown(p_, com, planned, tmp);  // the predictions, for the report
        c = tmp;
        c.touchdown_corrected = false;
        c.alpha_td_applied = planned.alpha_td;
        c.foothold_predicted = c.foothold_uncorrected;
      }
      s.alpha_td_applied = alpha_td;
      const TouchdownTarget target{l0, alpha_td, planned.touchdown.foothold.y - o_.touchdown_lowering};
      FlightOptions fo;
      fo.foot_point = foot_point_;
      fo.gains = o_.flight_gains;
      const FlightPlan fp = planFlight(model_, q, qd, t, target, fo);
      if (!fp.ok()) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, t, "step " + std::to_string(i) + ": no flight plan to the touch-down posture (alpha_td " +
                                                 common::formatNumber(alpha_td) + " rad)");
      }
      const FlightController fc(model_, fp, o_.flight_gains);
      const multibody::Controller flight_u = [&fc](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, multibody::HybridMode,
                                        multibody::ContactSet, Eigen::Ref<Eigen::VectorXd> u) { fc.torques(tt, qq, qqd, u); };
      // The flight ends at the planned touch-down time (the foot meets the ground there at
      // rest: the guard's double root), or earlier at a touch-down the simulator detects.
      multibody::HybridOptions ho = phaseOptions(t + fp.T);
      multibody::HybridResult fr = simulateHybrid(model_, slipstep::terrain::TerrainGround(terrain_), multibody::HybridInitialState{t, q, qd, {}}, flight_u, ho);
      const multibody::HybridEvent* td = nullptr;
      for (const multibody::HybridEvent& e : fr.events) {
        if (e.type == multibody::HybridEventType::fault) break;
        if (e.type == multibody::HybridEventType::impact) {
          td = &e;
          break;
        }
      }
      const double t_end_flight = td ? td->t : fr.t_final;
      absorbSamples(r, fr, t, t_end_flight, s, [&fc](double tt, const multibody::HybridSample& sm, Eigen::Ref<Eigen::VectorXd> u) {
        fc.torques(tt, sm.q, sm.qd, u);
      });
      if (!td && fr.status == multibody::HybridStatus::fault) {
        r.steps.push_back(s);
        return failExecution(r, fr.fault, fr.t_final, "step " + std::to_string(i) + " flight: " + fr.message);
      }
      if (td) {
        t = td->t;
        q = td->q;
        qd = td->qd;
        s.impact_energy = td->energy_lost;
      } else {
        // At the planned time: the foot is anchored where it is (within the flight's tracking
        // error of the ground) and its residual velocity removed by the impact map.
        t = fr.t_final;
        q = fr.q;
        const Eigen::Vector2d f = pointPosition(model_, data_, q, foot_point_);
        const double gap = f.y() - terrain_.groundHeight(f.x());
        if (gap > kMaxTouchdownGap) {
          r.steps.push_back(s);
          return failExecution(r, multibody::FaultReason::none, t, "step " + std::to_string(i) + ": the foot is " + common::formatNumber(gap, 3) +
                                                   " m above the ground at the planned touch-down");
        }
        const multibody::ImpactResult ir = impactMap(model_, data_, q, fr.qd, multibody::ContactSet(&kFootContact, 1));
        if (ir.status != multibody::DynamicsStatus::ok) {
          r.steps.push_back(s);
          return failExecution(r, multibody::FaultReason::dynamics_singular, t, "step " + std::to_string(i) + ": touch-down impact singular");
        }
        qd = ir.qd_plus;
        s.impact_energy = ir.energy_lost;
      }
      r.energy_lost += s.impact_energy;
      s.t_touchdown = t;
      figure(r, t, q, "touch_down");
      const Eigen::Vector2d foot = pointPosition(model_, data_, q, foot_point_);
      s.foothold_achieved = dynamics::Foothold{foot.x(), foot.y()};
      const dynamics::FlightState com_td = comState(q, qd);
      s.alpha_td_achieved = std::atan2(com_td.y - foot.y(), foot.x() - com_td.x);
      s.l_td_achieved = std::hypot(com_td.y - foot.y(), foot.x() - com_td.x);
      s.foothold_error = foot.x() - planned.touchdown.foothold.x;
      s.foothold_error_rel = std::abs(s.foothold_error) / l0;
      for (const dynamics::Range& f : o_.forbidden)
        if (foot.x() >= f.min && foot.x() <= f.max) s.foothold_forbidden = true;

      // --- stance, re-initialised at the actual touch-down
      const dynamics::Foothold fh{foot.x(), foot.y()};
      bool ok_to = false;
      if (o_.correct_takeoff) {
        ok_to = correctTakeoff(p_, com_td, fh, planned, o_.takeoff_goal, c);
      } else {
        ok_to = plannedTakeoff(p_, com_td, fh, planned, c);
      }
      if (o_.correct_takeoff && o_.balanced_takeoff) {
        const double h_next = i + 1 < steps.size() ? steps[i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
        ok_to = balancedTakeoff(p_, com_td, fh, planned,
                                o_.tolerance.apex_height * std::max(planned.next_apex.y - h_next, 1e-9),
                                o_.tolerance.apex_speed * std::max(std::abs(planned.next_apex.vx), 1e-9),
                                kAlphaToReach, c) ||
                ok_to;
      }
      if (!ok_to || !c.jump.stance) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, t, "step " + std::to_string(i) +
                                                 ": no closed-form stance from the actual touch-down: " + c.jump.reason);
      }
      s.alpha_to_applied = c.jump.alpha_to;
      const StanceController sc(model_, foot, t, ActiveSlipReference(g, *c.jump.stance, c.jump.alpha_to), o_.stance_gains);
      const multibody::Controller stance_u = [&sc](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, multibody::HybridMode,
                                        multibody::ContactSet active, Eigen::Ref<Eigen::VectorXd> u) {
        (void)sc.torques(tt, qq, qqd, active, u);
      };
      const double t_to = sc.takeoffTime();
      multibody::HybridResult sr = simulateHybrid(model_, slipstep::terrain::TerrainGround(terrain_), multibody::HybridInitialState{t, q, qd, {kFootContact}}, stance_u, phaseOptions(t_to));
      absorbSamples(r, sr, t, sr.t_final, s, [&sc](double tt, const multibody::HybridSample& sm, Eigen::Ref<Eigen::VectorXd> u) {
        (void)sc.torques(tt, sm.q, sm.qd, multibody::ContactSet(sm.active), u);
      });
      for (const multibody::HybridSample& sm : sr.samples) {
        const StanceOutputs out = sc.outputs(sm.t, sm.q, sm.qd);
        if (out.ref.in_stance) s.max_stance_error = std::max(s.max_stance_error, std::abs(out.e[0]));
      }
      if (sr.status == multibody::HybridStatus::fault) {
        r.steps.push_back(s);
        return failExecution(r, sr.fault, sr.t_final, "step " + std::to_string(i) + " stance: " + sr.message);
      }
      for (const multibody::HybridEvent& e : sr.events)
        if (e.type == multibody::HybridEventType::lift_off && s.early_liftoff == 0.0) s.early_liftoff = std::max(0.0, t_to - e.t);
      t = sr.t_final;
      q = sr.q;
      qd = sr.qd;
      s.t_takeoff = t;
      figure(r, t, q, "take_off");
      const dynamics::FlightState com_to = comState(q, qd);
      s.alpha_to_achieved = std::atan2(com_to.y - foot.y(), foot.x() - com_to.x);
      s.l_to_achieved = std::hypot(com_to.y - foot.y(), foot.x() - com_to.x);
      s.next_apex_achieved = apexOf(g, com_to);
      s.apex_height_error = s.next_apex_achieved.y - planned.next_apex.y;
      s.apex_speed_error = s.next_apex_achieved.vx - planned.next_apex.vx;
      const double h_next = i + 1 < steps.size() ? steps[i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
      s.apex_height_error_rel = std::abs(s.apex_height_error) / std::max(planned.next_apex.y - h_next, 1e-9);
      s.apex_speed_error_rel = std::abs(s.apex_speed_error) / std::max(std::abs(planned.next_apex.vx), 1e-9);
      judgeStep(r, s, o_.tolerance);
      r.steps.push_back(std::move(s));
      // Lift the foot clear of rounding below the ground so the next flight does not start
      // with a touch-down (0.01 um; the CoM moves by the same).
      if (i + 1 < steps.size()) {
        const Eigen::Vector2d f = pointPosition(model_, data_, q, foot_point_);
        const double clearance = f.y() - terrain_.groundHeight(f.x());
        if (clearance < 1e-8) q[1] += 1e-8 - clearance;
      }
    }
    finishExecution(r, t);
    return r;
  }

 private:
  dynamics::FlightState comState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    return comFlightState(model_, data_, q, qd);
  }

  multibody::HybridOptions phaseOptions(double t_end) const { return phaseOptionsFor(o_, t_end); }

  void figure(ExecutionResult& r, double t, const Eigen::VectorXd& q, const char* event) {
    r.figures.push_back(stickFigure(robot_, model_, data_, q, t, event));
  }

  template <class TorqueFn>
  void absorbSamples(ExecutionResult& r, const multibody::HybridResult& hr, double t_from, double t_to, ExecutedStep& s,
                     const TorqueFn& torque) {
    Eigen::VectorXd u(model_.nu());
    bool first_stance_sample = true;
    for (const multibody::HybridSample& sm : hr.samples) {
      if (sm.t < t_from - 1e-12 || sm.t > t_to + 1e-12) continue;
      const Eigen::Vector2d c = centerOfMass(model_, data_, sm.q);
      r.com_path.emplace_back(sm.t, c.x(), c.y());
      u.setZero();
      torque(sm.t, sm, u);
      for (int k = 0; k < model_.nu(); ++k) {
        JointTorquePeak& jp = s.torques[static_cast<std::size_t>(k)];
        jp.peak = std::max(jp.peak, std::abs(u[k]));
      }
      accountContactForces(terrain_, sm.contact_forces, s, first_stance_sample);
    }
  }

  const multibody::Robot& robot_;
  const multibody::Model& model_;
  const terrain::Terrain& terrain_;
  const dynamics::SlipParams& p_;
  const ExecutorOptions& o_;
  multibody::Data data_;
  int foot_point_ = 0;
};

}  // namespace

ExecutionResult executePlan(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                            const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options) {
  if (isGuoHopper(robot)) return executeGuoPlan(robot, terrain, slip, steps, options);
  if (bipedRunSupports(robot).empty()) return executeBipedRun(robot, terrain, slip, steps, options);
  const std::string why = executorSupports(robot);
  if (!why.empty()) throw std::invalid_argument("model: " + why);
  if (steps.empty()) throw std::invalid_argument("steps: the plan has no steps to execute");
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!steps[i].ok() || !steps[i].stance) throw std::invalid_argument("steps[" + std::to_string(i) + "]: not a feasible jump");
  Runner runner(robot, terrain, slip, options);
  ExecutionResult r = runner.run(steps);
  r.executor = "slip_synchronisation";
  return r;
}

}  // namespace slipstep::execution
