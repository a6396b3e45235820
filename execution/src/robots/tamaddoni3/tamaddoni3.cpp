/// \file
/// The Tamaddoni 3-link point-foot hopper's executor ("slip_synchronisation"; executor.hpp
/// describes its phases): its hooks of the phase loop (loop/phase_loop.hpp) and its registry
/// entry.
#include "loop/phase_loop.hpp"
#include "loop/report.hpp"
#include "plants/home_plant.hpp"
#include "robots/envelope.hpp"
#include "robots/robots.hpp"

#include <slipstep/common/format.hpp>
#include <slipstep/execution/control/correction.hpp>
#include <slipstep/execution/control/flight_control.hpp>
#include <slipstep/execution/control/stance_control.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace slipstep::execution::tamaddoni3 {

namespace {

constexpr int kFootContact = 0;
constexpr double kAlphaToReach = 0.2;  // rad: the take-off angles searched around the planned one
constexpr double kFlightOvertime = 0.5;  // the flight may last this fraction of its plan longer before it fails
// Joint PD of the release (N m/rad, N m s/rad): about 20 rad/s on the torso (0.1 kg m^2),
// stiff against the few ms a soft contact takes to let go.
constexpr double kReleaseKp = 50.0;
constexpr double kReleaseKd = 1.0;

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
                          double g) {
  constexpr double kMaxShift = 0.002;  // m: ten times what the 1 mm sphere's momentum asks
  const double mass = m.totalMass();
  const double vy = centerOfMassVelocity(m, d, x.q, x.qd).y();
  const double J = mass * (planned.takeoff.vy - vy) + mass * g * planned.t_stance;
  if (!(J > 0.0)) return 0.0;
  return std::clamp(angularMomentumAboutCom(m, d, x.q, x.qd) / J, -kMaxShift, kMaxShift);
}

class Hooks final : public RobotHooks {
 public:
  Hooks(const multibody::Robot& robot, const terrain::Terrain& terrain)
      : robot_(robot), model_(robot.model), terrain_(terrain), data_(model_),
        foot_point_(model_.contact(kFootContact).point) {}

  [[nodiscard]] const multibody::Model& model() const override { return model_; }

  // At the first apex (plus start_offset) in the first nominal posture, absolute rates zero (H = 0).
  [[nodiscard]] std::pair<Eigen::VectorXd, Eigen::VectorXd> startState(const StepEnv& env) override {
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

  [[nodiscard]] std::string startProblem(const SensorState& x) override {
    const Eigen::Vector2d foot = pointPosition(model_, data_, x.q, foot_point_);
    if (foot.y() <= terrain_.groundHeight(foot.x()))
      return "the start posture puts the foot below the ground (apex too low for the posture)";
    return "";
  }

  // correctTouchdown from the actual (ballistic) CoM gives alpha_td; planFlight shapes the leg to
  // touch down at l0 and that angle with the foot at rest (eq 33). The flight ends at the
  // plant's touch-down: a little before the planned time (tracking error) or, when the foot
  // arrives at rest just above the ground, just after it, the posture then held (FlightPlan::
  // profile) so the foot falls with the body. The leg is lifted mid-flight where the plain
  // profiles would swing the foot into the ground between the footholds (planFlightClear).
  FlightSetup flight(const StepEnv& env, const SensorState& x, ExecutedStep& s) override {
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
    fo.foot_point = foot_point_;
    fo.gains = o.flight_gains;
    ClearanceSpec clear;
    clear.margin = o.foot_clearance;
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
    f.landing_contact = kFootContact;
    f.no_touchdown = "no touch-down " + common::formatNumber(kFlightOvertime * fp.T, 3) + " s after the planned touch-down";
    return f;
  }

  [[nodiscard]] int footholdPoint(const StepEnv&) const override { return foot_point_; }

  // correctTakeoff from the actual CoM after the impact (variable take-off length, Piovan-Byl
  // IV.B) gives the re-solved closed-form jump; StanceController tracks it to its take-off time.
  StanceSetup stance(const StepEnv& env, const SensorState& x, const Eigen::Vector2d& foot, ExecutedStep& s) override {
    const ExecutorOptions& o = env.o;
    const dynamics::Jump& planned = env.planned;
    const dynamics::SlipParams& p = env.slip;
    StepCorrection& c = s.correction;
    const dynamics::FlightState com_td = comFlightState(model_, data_, x.q, x.qd);
    // The closed form's pivot, shifted along the ground so the ground force's moment about the
    // CoM takes out the angular momentum (momentumPivotShift); the foot stays where it landed.
    const double shift = o.momentum_pivot ? momentumPivotShift(model_, data_, x, planned, p.g()) : 0.0;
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
        model_, pivot, x.t, ActiveSlipReference(p.g(), *c.jump.stance, c.jump.alpha_to), o.stance_gains);
    // The law's model of the stance is the foot pinned (the phase's mode), whatever the contact
    // flag says at an instant: a soft contact (MuJoCo) flickers while it settles, and a
    // computed torque on the free-floating model then asks for unbounded torques.
    st.law = [sc](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) {
      (void)sc->torques(v.t, v.q, v.qd, multibody::ContactSet(&kFootContact, 1), u);
    };
    st.contact = kFootContact;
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
  [[nodiscard]] Clearance clearance(const StepEnv&) const override { return Clearance{foot_point_, 1e-8, 0.0}; }

  // Past the planned take-off on a soft contact: hold the take-off posture (joint PD, zero
  // rates) so the leg, rigid, is carried off the ground by the body's upward speed.
  [[nodiscard]] TorqueLaw releaseLaw(const StepEnv&, const SensorState& end) override {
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

  [[nodiscard]] bool firstForceSample(bool, bool, const ExecutedStep&) const override { return true; }

  // The stance's samples only: a soft contact meets and leaves the ground at zero force, in the
  // flight's last sample and in the release after the planned take-off.
  void accountForces(const StepEnv&, bool stance, const PlantSample& sm, ExecutedStep& s, ExecutionResult&,
                     bool& first) override {
    if (stance) accountContactForces(terrain_, sm.forces, s, first);
  }

  void figure(ExecutionResult& r, const SensorState& x, const char* event) override {
    r.figures.push_back(stickFigure(robot_, model_, data_, x.q, x.t, event));
  }

 private:
  const multibody::Robot& robot_;
  const multibody::Model& model_;
  const terrain::Terrain& terrain_;
  multibody::Data data_;
  int foot_point_ = 0;
};

std::string tamaddoni3Supports(const multibody::Robot& robot) {
  const multibody::Model& m = robot.model;
  if (!m.floatingBase()) return "the executor needs a floating-base model";
  if (m.numLinks() != 3 || m.nu() != 2) return "the executor drives 3-link models with 2 actuated joints (the Tamaddoni hopper)";
  if (m.numContacts() < 1 || m.contact(0).type != multibody::ContactType::point) return "the executor needs a point foot as contact 0";
  if (robot.postures.empty()) return "the model has no nominal posture to start the flight from";
  return "";
}

class HopperExecutor final : public Executor {
 public:
  [[nodiscard]] std::string_view name() const override { return "slip_synchronisation"; }
  [[nodiscard]] std::string_view robot() const override { return "tamaddoni3"; }
  [[nodiscard]] std::string_view summary() const override { return "the 3-link point-foot hopper (Tamaddoni)"; }
  [[nodiscard]] std::string supports(const multibody::Robot& robot) const override { return tamaddoni3Supports(robot); }
  [[nodiscard]] PlanningEnvelope envelope(const multibody::Robot& robot) const override { return commonEnvelope(robot); }
  [[nodiscard]] std::unique_ptr<Plant> homePlant(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                 const ExecutorOptions& options) const override {
    return std::make_unique<HomePlant>(HomePlantSetup{robot.model, phaseOptionsFor(options, 0.0)}, terrain);
  }
  [[nodiscard]] ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                        const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                        const ExecutorOptions& options, Plant& plant) const override {
    Hooks hooks(robot, terrain);
    ExecutionResult r;
    r.executor = std::string(name());
    return runPhases(hooks, plant, steps, options, terrain, correctionSlip(slip), std::move(r));
  }
};

}  // namespace

const Executor& executor() {
  static const HopperExecutor e;
  return e;
}

}  // namespace slipstep::execution::tamaddoni3
