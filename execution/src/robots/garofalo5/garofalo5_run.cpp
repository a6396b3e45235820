#include "slipstep/execution/robots/garofalo5_run.hpp"
#include "loop/phase_loop.hpp"
#include "loop/report.hpp"
#include "plants/home_plant.hpp"
#include "robots/envelope.hpp"
#include "robots/robots.hpp"
#include "slipstep/terrain/ground.hpp"

#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/execution/control/shaped_stance.hpp"
#include "slipstep/execution/control/stance_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace slipstep::execution::garofalo5 {

namespace {

constexpr double kAlphaToReach = 0.2;      // rad: take-off angles searched around the planned one
constexpr double kStanceTimeFactor = 1.5;
constexpr int kMomentumIterations = 6;     // secant steps of the take-off momentum search
constexpr double kFlightOvertime = 0.25;
constexpr double kAlphaTdMargin = 2.0 * std::numbers::pi / 180.0;  // the correction's room past the plan's steepest alpha_td
constexpr double kApexCostGoal = 0.25;     // stop re-aiming once the apex errors are within a quarter of their tolerances   // share of the planned flight time a late touch-down may take
constexpr double kMomentumTolerance = 0.05;  // kg m^2/s about the CoM at take-off
constexpr double kClearanceSampling = 0.004;  // s between the stance search's samples of the swing foot
constexpr int kClearanceIterations = 3;      // stances tried for the swing foot's clearance
constexpr double kClearanceAim = 0.002;      // m past foot_clearance the lift aims at
constexpr double kClearanceSlack = 0.1;      // within this share of foot_clearance counts as clear
constexpr double kMaxSwingLift = 0.6;        // rad: the swing knee's extra bend at most
constexpr double kMaxSwingRate = 12.0;     // rad/s: bound on the swing leg's take-off rate  // a stance not at alpha_to by this times the closed form's time fails

// Indices of the biped's parts in the floating model.
struct Parts {
  int trunk = -1;
  std::array<int, 2> thigh{-1, -1}, shank{-1, -1};
  std::array<int, 2> contact{-1, -1};  // foot_l, foot_r
  std::array<int, 2> foot_point{-1, -1};
};

std::string findParts(const multibody::Robot& robot, Parts& p) {
  const multibody::Model& m = robot.model;
  if (!m.floatingBase()) return "the biped runner needs a floating-base model";
  p.trunk = m.linkIndex("trunk");
  p.thigh = {m.linkIndex("thigh_l"), m.linkIndex("thigh_r")};
  p.shank = {m.linkIndex("shank_l"), m.linkIndex("shank_r")};
  p.contact = {m.contactIndex("foot_l"), m.contactIndex("foot_r")};
  if (m.numLinks() != 5 || p.trunk < 0 || p.thigh[0] < 0 || p.thigh[1] < 0 || p.shank[0] < 0 || p.shank[1] < 0)
    return "the biped runner needs the 5 links trunk, thigh_l, shank_l, thigh_r, shank_r";
  if (m.nu() != 4) return "the biped runner needs 4 actuated joints (hips and knees)";
  for (int leg = 0; leg < 2; ++leg) {
    if (p.contact[leg] < 0) return "the biped runner needs the point contacts foot_l and foot_r";
    const multibody::ContactSpec& c = m.contact(p.contact[leg]);
    if (c.type != multibody::ContactType::point) return "the biped runner needs point feet";
    p.foot_point[leg] = c.point;
  }
  return "";
}

// Cubic Hermite of a 2-vector over [t0, t0 + T]; linear continuation past the end.
struct Hermite2 {
  double t0 = 0.0, T = 1.0;
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), v0 = Eigen::Vector2d::Zero();
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero(), v1 = Eigen::Vector2d::Zero();

  void eval(double t, Eigen::Vector2d& p, Eigen::Vector2d& v, Eigen::Vector2d& a) const {
    const double s = t - t0;
    if (s >= T) {
      p = p1 + v1 * (s - T);
      v = v1;
      a.setZero();
      return;
    }
    const double x = std::max(s, 0.0) / T;
    const double h00 = 2 * x * x * x - 3 * x * x + 1, h10 = x * x * x - 2 * x * x + x;
    const double h01 = -2 * x * x * x + 3 * x * x, h11 = x * x * x - x * x;
    const double d00 = (6 * x * x - 6 * x) / T, d10 = 3 * x * x - 4 * x + 1;
    const double d01 = (-6 * x * x + 6 * x) / T, d11 = 3 * x * x - 2 * x;
    const double a00 = (12 * x - 6) / (T * T), a10 = (6 * x - 4) / T;
    const double a01 = (-12 * x + 6) / (T * T), a11 = (6 * x - 2) / T;
    p = h00 * p0 + h10 * T * v0 + h01 * p1 + h11 * T * v1;
    v = d00 * p0 + d10 * v0 + d01 * p1 + d11 * v1;
    a = a00 * p0 + a10 * v0 + a01 * p1 + a11 * v1;
  }
};

// Four outputs linearised through the full dynamics: two "task" rows and two absolute link
// angles. Shared by the flight and stance controllers.
bool solveFour(const AffineAcceleration& acc, const Eigen::Matrix<double, 2, Eigen::Dynamic>& Jt,
               const Eigen::Vector2d& drift_t, const Eigen::Vector2d& ydd_t, const Eigen::MatrixXd& A, int link_a,
               int link_b, const Eigen::Vector2d& ydd_links, Eigen::Ref<Eigen::VectorXd> u) {
  const int nv = static_cast<int>(Jt.cols());
  Eigen::MatrixXd Jy(4, nv);
  Jy.topRows(2) = Jt;
  Jy.row(2) = A.row(link_a);
  Jy.row(3) = A.row(link_b);
  Eigen::VectorXd drift(4), ydd(4);
  drift << drift_t, 0.0, 0.0;
  ydd << ydd_t, ydd_links;
  return linearisingTorques(acc, Jy, drift, ydd, u);
}

// Flight: landing foot relative to the CoM on a cubic Hermite to the touch-down posture with
// rate -v_CoM(T) (foot at rest in W at T); the other leg's absolute angles on a cubic to the tuck.
class RunFlightController {
 public:
  RunFlightController(const multibody::Model& model, int foot_point, int thigh_o, int shank_o, Hermite2 foot, Hermite2 other,
                      PdGains gains)
      : model_(&model), foot_point_(foot_point), thigh_o_(thigh_o), shank_o_(shank_o), foot_(foot), other_(other),
        gains_(gains), A_(absoluteAngleMap(model)), data_(model) {}

  bool torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> u) const {
    const multibody::Model& m = *model_;
    const AffineAcceleration acc = affineAcceleration(m, data_, q, qd, multibody::ContactSet());
    if (acc.status != multibody::DynamicsStatus::ok) {
      u.setZero();
      return false;
    }
    Eigen::MatrixXd Jf(2, m.nv()), Jc(2, m.nv());
    pointJacobian(m, data_, q, foot_point_, Jf);
    centerOfMassJacobian(m, data_, q, Jc);
    const Eigen::Matrix<double, 2, Eigen::Dynamic> J = Jf - Jc;
    const Eigen::Vector2d r = pointPosition(m, data_, q, foot_point_) - centerOfMass(m, data_, q);
    const Eigen::Vector2d rd = J * qd;
    const Eigen::Vector2d drift = pointJdotQd(m, data_, q, qd, foot_point_) - centerOfMassJdotQd(m, data_, q, qd);
    Eigen::Vector2d pr, vr, ar;
    foot_.eval(t, pr, vr, ar);
    const Eigen::Vector2d ydd_t = ar + gains_.kd * (vr - rd) + gains_.kp * (pr - r);
    const Eigen::VectorXd th = absoluteAngles(m, q);
    const Eigen::VectorXd thd = A_ * qd;
    Eigen::Vector2d po, vo, ao;
    other_.eval(t, po, vo, ao);
    const Eigen::Vector2d y(th[thigh_o_], th[shank_o_]), yd(thd[thigh_o_], thd[shank_o_]);
    const Eigen::Vector2d ydd_l = ao + gains_.kd * (vo - yd) + gains_.kp * (po - y);
    if (!solveFour(acc, J, drift, ydd_t, A_, thigh_o_, shank_o_, ydd_l, u)) {
      u.setZero();
      return false;
    }
    return true;
  }

 private:
  const multibody::Model* model_;
  int foot_point_, thigh_o_, shank_o_;
  Hermite2 foot_, other_;
  PdGains gains_;
  Eigen::MatrixXd A_;
  mutable multibody::Data data_;
};

// b = 16 u^2 (1 - u)^2, u = s / T, with its s-derivatives; 0 outside [0, T]. Peaks at 1 mid-way.
void liftBump(double s, double T, double& b, double& db, double& ddb) {
  if (!(s > 0.0) || !(s < T)) {
    b = db = ddb = 0.0;
    return;
  }
  const double u = s / T;
  b = 16.0 * u * u * (1.0 - u) * (1.0 - u);
  db = 16.0 * (2.0 * u - 6.0 * u * u + 4.0 * u * u * u) / T;
  ddb = 16.0 * (2.0 - 12.0 * u + 12.0 * u * u) / (T * T);
}

// Stance: the hybrid zero dynamics of the SLIP path. Four outputs through the full dynamics:
// y0 = l - l_ref(alpha), the CoM's distance from the foot on the closed form's path (a
// function of the leg angle, not of time); the trunk's absolute angle on a cubic to upright
// at the reference's take-off time; the swing leg's absolute thigh and shank angles on cubics
// to the take-off posture. The leg angle alpha is not an output: with a point foot, the
// angular momentum about the foot changes only by gravity's moment whatever the motors do,
// so commanding alpha(t) as well (as the hopper executor does) can only be paid for by
// rotating the trunk. Left free, alpha obeys d/dt(m l^2 alphadot) = -m g l cos(alpha) +
// dH_c/dt (H_c: the links' momentum about the CoM, small with the trunk held), the point-mass
// SLIP's own equation on its path. The stance ends when alpha reaches alpha_to.
class RunStanceController {
 public:
  RunStanceController(const multibody::Model& model, int contact, Eigen::Vector2d foot, ShapedPath path, int trunk, int thigh_s,
                      int thigh_o, int shank_o, Hermite2 trunk_ref, Hermite2 swing, double swing_lift, PdGains gains)
      : model_(&model), contact_(contact), foot_(foot), path_(std::move(path)), trunk_(trunk), thigh_s_(thigh_s),
        thigh_o_(thigh_o), shank_o_(shank_o), trunk_ref_(trunk_ref), swing_(swing), swing_lift_(swing_lift),
        gains_(gains), A_(absoluteAngleMap(model)), data_(model) {}

  bool torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, multibody::ContactSet active,
               Eigen::Ref<Eigen::VectorXd> u) const {
    // The same torques whether the simulator holds the contact or has just released it (a
    // lift-off before alpha_to): the torque law is then continuous across the normal force's
    // zero, so the released foot rises instead of being driven into the ground.
    (void)active;
    const multibody::Model& m = *model_;
    const AffineAcceleration acc = affineAcceleration(m, data_, q, qd, multibody::ContactSet(&contact_, 1));
    if (acc.status != multibody::DynamicsStatus::ok) {
      u.setZero();
      return false;
    }
    const ComPolar pol = comPolar(m, data_, q, qd, foot_);
    double l_ref = 0.0, dl = 0.0, ddl = 0.0;
    path_.eval(pol.alpha, l_ref, dl, ddl);
    const double e = pol.l - l_ref, ed = pol.ldot - dl * pol.alphadot;
    Eigen::MatrixXd Jy(4, m.nv());
    Jy.row(0) = pol.J.row(0) - dl * pol.J.row(1);
    Jy.row(1) = A_.row(trunk_);
    Jy.row(2) = A_.row(thigh_o_);
    Jy.row(3) = A_.row(shank_o_);
    Eigen::VectorXd drift = Eigen::VectorXd::Zero(4), ydd(4);
    drift[0] = pol.drift[0] - dl * pol.drift[1] - ddl * pol.alphadot * pol.alphadot;
    ydd[0] = -gains_.kd * ed - gains_.kp * e;
    const Eigen::VectorXd th = absoluteAngles(m, q);
    const Eigen::VectorXd thd = A_ * qd;
    Eigen::Vector2d p, v, a;
    trunk_ref_.eval(t, p, v, a);
    ydd[1] = a.x() + gains_.kd * (v.x() - thd[trunk_]) + gains_.kp * (p.x() - th[trunk_]);
    swing_.eval(t, p, v, a);
    if (swing_lift_ != 0.0) {
      // The swing knee bent further mid-stance (the shank's absolute angle lowered by
      // lift * 16 u^2 (1 - u)^2, zero with zero rate at both ends), which raises the foot.
      double b = 0.0, db = 0.0, ddb = 0.0;
      liftBump(t - swing_.t0, swing_.T, b, db, ddb);
      p.y() -= swing_lift_ * b;
      v.y() -= swing_lift_ * db;
      a.y() -= swing_lift_ * ddb;
    }
    ydd[2] = a.x() + gains_.kd * (v.x() - thd[thigh_o_]) + gains_.kp * (p.x() - th[thigh_o_]);
    ydd[3] = a.y() + gains_.kd * (v.y() - thd[shank_o_]) + gains_.kp * (p.y() - th[shank_o_]);
    if (!linearisingTorques(acc, Jy, drift, ydd, u)) {
      u.setZero();
      return false;
    }
    return true;
  }
  /// l - l_ref(alpha) (m).
  [[nodiscard]] double pathError(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    const ComPolar pol = comPolar(*model_, data_, q, qd, foot_);
    double l_ref = 0.0, dl = 0.0, ddl = 0.0;
    path_.eval(pol.alpha, l_ref, dl, ddl);
    return pol.l - l_ref;
  }
  /// The leg angle of the CoM about the stance foot (rad).
  [[nodiscard]] double legAngle(const Eigen::VectorXd& q) const {
    const Eigen::Vector2d c = centerOfMass(*model_, data_, q) - foot_;
    return std::atan2(c.y(), -c.x());
  }

 private:
  const multibody::Model* model_;
  int contact_;
  Eigen::Vector2d foot_;
  ShapedPath path_;
  int trunk_, thigh_s_, thigh_o_, shank_o_;
  Hermite2 trunk_ref_, swing_;
  double swing_lift_;
  PdGains gains_;
  Eigen::MatrixXd A_;
  mutable multibody::Data data_;
};

// The executor's template: rest length shortened by \p shortening (from the actuator's share),
// and touch-down angles up to kAlphaTdMargin steeper than the plan's bound for the correction
// (the shortened leg lands further on; below pi/2).
dynamics::SlipParams touchdownTemplate(const dynamics::SlipParams& p, double shortening) {
  dynamics::SlipSpec spec = p.spec();
  spec.l_act0 -= shortening;
  spec.alpha_td.max = std::min(spec.alpha_td.max + kAlphaTdMargin, std::numbers::pi / 2 - 1e-3);
  return dynamics::SlipParams(spec);
}

// The integrator options of the biped's simulation (the plant's and the stance search's).
multibody::HybridOptions plantOptions(const ExecutorOptions& o) {
  multibody::HybridOptions h = phaseOptionsFor(o, 0.0);
  // A near-singular leg collapses the step size; stop such a phase in bounded time (a fault).
  h.max_steps = std::min<std::size_t>(h.max_steps, 20000);
  return h;
}

// The stance the search chose: its correction, its controller and its end.
struct StanceChoice {
  std::string fail;  // non-empty: no stance (before any simulation)
  StepCorrection c;
  std::shared_ptr<const RunStanceController> ctl;
  double t_to_ref = 0.0;  // s, the reference's stance time
  double extension = 0.0;  // m, the path's leg extension
  double swing_lift = 0.0;  // rad, the swing knee's extra bend mid-stance
  double swing_clearance = std::numeric_limits<double>::infinity();  // m, predicted
  // The search's own prediction of the chosen stance (the internal model): its take-off time
  // and the ballistic apex after it (NaN: no stance of the search ended at alpha_to).
  double t_takeoff = std::numeric_limits<double>::quiet_NaN();
  dynamics::ApexState apex{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::quiet_NaN()};
};

// The running biped's hooks of the phase loop: alternating legs, the Hermite flight, and the
// stance chosen by a search that simulates candidate stances on the executor's own model (a
// controller-owned predictor); the plant then runs the chosen controller.
class Hooks final : public RobotHooks {
 public:
  Hooks(const multibody::Robot& robot, const Parts& parts, const terrain::Terrain& terrain, const ExecutorOptions& o,
        const RunPostures& post, std::vector<RunSample>* trace)
      : robot_(robot), model_(robot.model), parts_(parts), terrain_(terrain), o_(o), post_(post), trace_(trace),
        A_(absoluteAngleMap(robot.model)), data_(robot.model) {}

  [[nodiscard]] const multibody::Model& model() const override { return model_; }

  // At the first apex: trunk upright, the first landing leg (left) below the hip, the other leg
  // tucked; absolute rates zero (H = 0).
  [[nodiscard]] std::pair<Eigen::VectorXd, Eigen::VectorXd> startState(const StepEnv& env) override {
    const dynamics::ApexState a0{env.steps.front().apex.x + o_.start_offset.x, env.steps.front().apex.y + o_.start_offset.y,
                                 env.steps.front().apex.vx + o_.start_offset.vx};
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(model_.numLinks());
    theta[parts_.trunk] = 0.0;
    theta[parts_.thigh[0]] = post_.start_thigh;
    theta[parts_.shank[0]] = post_.start_shank;
    theta[parts_.thigh[1]] = post_.tuck_thigh;
    theta[parts_.shank[1]] = post_.tuck_shank;
    Eigen::VectorXd q = configurationFromAbsolute(model_, theta, Eigen::Vector2d::Zero());
    const Eigen::Vector2d c0 = centerOfMass(model_, data_, q);
    q = configurationFromAbsolute(model_, theta, Eigen::Vector2d(a0.x, a0.y) - c0);
    Eigen::VectorXd qd =
        velocityFromAbsolute(model_, Eigen::VectorXd::Zero(model_.numLinks()), Eigen::Vector2d(a0.vx, 0.0));
    return {std::move(q), std::move(qd)};
  }

  [[nodiscard]] std::string startProblem(const SensorState& x) override {
    for (int leg = 0; leg < 2; ++leg) {
      const Eigen::Vector2d f = pointPosition(model_, data_, x.q, parts_.foot_point[leg]);
      if (f.y() <= terrain_.groundHeight(f.x()))
        return "the start posture puts a foot below the ground (apex too low for the posture)";
    }
    return "";
  }

  FlightSetup flight(const StepEnv& env, const SensorState& x, ExecutedStep& s) override {
    const dynamics::Jump& planned = env.planned;
    const int leg = static_cast<int>(env.i % 2), other = 1 - leg;
    const int foot_point = parts_.foot_point[leg];
    const Eigen::VectorXd& q = x.q;
    const Eigen::VectorXd& qd = x.qd;
    const double t = x.t;
    const double g = env.slip.g();
    const dynamics::FlightState com = comState(q, qd);
    StepCorrection& c = s.correction;
    double alpha_td = planned.alpha_td;
    // The touch-down leg: up to touchdown_shortening shorter than the template's l0, so that
    // the take-off, at most the plan's l_to bound (l0: the leg is nearly straight there), can
    // give back what the impact and the legs' momentum take (the plan's own jumps touch down
    // at l0 and can only keep or remove energy). A shorter leg lands later and further on,
    // which the touch-down correction takes back with a steeper angle (plans for the biped
    // keep alpha_td <= 86 deg for that: slipForModel). The closed form is used with this
    // rest length.
    const dynamics::SlipParams pr = touchdownTemplate(env.slip, post_.touchdown_shortening);
    const double l_td = pr.l0();
    if (o_.correct_touchdown) {
      alpha_td = correctTouchdown(pr, com, planned, c);
    } else {
      StepCorrection tmp;
      (void)correctTouchdown(pr, com, planned, tmp);
      c = tmp;
      c.touchdown_corrected = false;
      c.alpha_td_applied = planned.alpha_td;
      c.foothold_predicted = c.foothold_uncorrected;
    }
    s.alpha_td_applied = alpha_td;
    const double y_ground = planned.touchdown.foothold.y - o_.touchdown_lowering;
    const double T = ballisticTimeTo(g, com.y, com.vy, y_ground + l_td * std::sin(alpha_td));
    FlightSetup f;
    if (!(T > 1e-3)) {
      f.fail = "the CoM does not descend to the touch-down height (alpha_td " + common::formatNumber(alpha_td) + " rad)";
      return f;
    }
    Hermite2 foot_ref;
    {
      Eigen::MatrixXd Jf(2, model_.nv()), Jc(2, model_.nv());
      pointJacobian(model_, data_, q, foot_point, Jf);
      centerOfMassJacobian(model_, data_, q, Jc);
      foot_ref.t0 = t;
      foot_ref.T = T;
      foot_ref.p0 = pointPosition(model_, data_, q, foot_point) - centerOfMass(model_, data_, q);
      foot_ref.v0 = (Jf - Jc) * qd;
      foot_ref.p1 = l_td * Eigen::Vector2d(std::cos(alpha_td), -std::sin(alpha_td));
      foot_ref.v1 = -Eigen::Vector2d(com.vx, post_.foot_rest_fraction * (com.vy - g * T));
    }
    const Hermite2 tuck_ref = angleRef(t, T, q, qd, other, post_.tuck_thigh, post_.tuck_shank);
    const auto fc = std::make_shared<const RunFlightController>(model_, foot_point, parts_.thigh[other], parts_.shank[other],
                                                                foot_ref, tuck_ref, o_.flight_gains);
    f.law = [fc](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) { (void)fc->torques(v.t, v.q, v.qd, u); };
    // Past T the foot reference continues at its touch-down velocity, so a foot a little short
    // of the ground at T still lands (within kFlightOvertime T).
    f.t_end = t + (1.0 + kFlightOvertime) * T;
    f.landing_contact = parts_.contact[leg];
    f.t_expected = t + T;
    f.no_touchdown = "no touch-down " + common::formatNumber(kFlightOvertime * T, 3) + " s after the planned touch-down";
    return f;
  }

  [[nodiscard]] int footholdPoint(const StepEnv& env) const override { return parts_.foot_point[env.i % 2]; }

  StanceSetup stance(const StepEnv& env, const SensorState& x, const Eigen::Vector2d& foot, ExecutedStep& s) override {
    const int leg = static_cast<int>(env.i % 2);
    const int contact = parts_.contact[leg];
    StanceChoice best = predictStance(env, x, foot, s.correction);
    StanceSetup st;
    if (!best.fail.empty()) {
      st.fail = best.fail;
      return st;
    }
    StepCorrection& c = s.correction;
    c = best.c;
    s.alpha_to_applied = c.jump.alpha_to;
    s.next_apex_model_predicted = best.apex;
    s.stance_extension = best.extension;
    s.swing_lift = best.swing_lift;
    const double alpha_to = c.jump.alpha_to;
    const std::shared_ptr<const RunStanceController> sc = best.ctl;
    st.law = [sc](const SensorView& v, Eigen::Ref<Eigen::VectorXd> u) { (void)sc->torques(v.t, v.q, v.qd, v.contacts, u); };
    st.contact = contact;
    st.t_end = x.t + kStanceTimeFactor * best.t_to_ref;
    st.liftoff_reference = best.t_takeoff;  // the search's predicted take-off (NaN: none)
    st.stop = [sc, alpha_to](double, const Eigen::VectorXd& qq, const Eigen::VectorXd&) { return alpha_to - sc->legAngle(qq); };
    st.not_stopped = [sc, alpha_to](const SensorState& end) {
      return "the leg did not reach alpha_to = " + common::formatNumber(alpha_to) + " rad within " +
             common::formatNumber(kStanceTimeFactor) + " times the closed form's stance time (leg angle " +
             common::formatNumber(sc->legAngle(end.q)) + " rad)";
    };
    st.stance_error = [sc, contact](const PlantSample& sm) -> std::optional<double> {
      if (std::find(sm.contacts.begin(), sm.contacts.end(), contact) == sm.contacts.end()) return std::nullopt;
      return sc->pathError(sm.q, sm.qd);
    };
    st.other_touchdown_fails = true;
    return st;
  }

  // Lift the foot clear of rounding below the ground so the next flight does not start with a
  // touch-down (0.01 um; the CoM moves by the same).
  [[nodiscard]] Clearance clearance(const StepEnv& env) const override {
    return Clearance{parts_.foot_point[env.i % 2], 1e-8, 0.0};
  }

  [[nodiscard]] bool firstForceSample(bool, bool, const ExecutedStep& s) const override {
    return s.min_normal_force == 0.0;
  }

  void accountForces(const StepEnv& env, bool stance, const PlantSample& sm, ExecutedStep& s, ExecutionResult&,
                     bool& first) override {
    const int stance_leg = stance ? static_cast<int>(env.i % 2) : -1;
    if (trace_) trace_->push_back(RunSample{static_cast<int>(env.i), stance_leg >= 0, stance_leg, sm.t, sm.q, sm.qd});
    accountContactForces(terrain_, sm.forces, s, first);
  }

  [[nodiscard]] bool nonFiniteTorqueIsInfinite() const override { return true; }

  void figure(ExecutionResult& r, const SensorState& x, const char* event) override {
    r.figures.push_back(stickFigure(robot_, model_, data_, x.q, x.t, event));
  }

 private:
  // The stance search, a prediction on the executor's own model (the plant is not run ahead):
  // take-off attempts aimed at the planned next apex, then re-aimed by the miss, each with the
  // swing rate searched by whole simulated stances; the best attempt's controller is the
  // choice, which the plant then runs (on the internal plant, with the same model and options,
  // the stance is the winner's prediction exactly; on MuJoCo the report shows the prediction,
  // next_apex_model_predicted and t_takeoff_expected, beside what the plant did).
  StanceChoice predictStance(const StepEnv& env, const SensorState& x, const Eigen::Vector2d& foot,
                             const StepCorrection& c) {
    const dynamics::Jump& planned = env.planned;
    const std::size_t i = env.i;
    const int leg = static_cast<int>(i % 2), other = 1 - leg;
    const int contact = parts_.contact[leg];
    const Eigen::VectorXd& q = x.q;
    const Eigen::VectorXd& qd = x.qd;
    const double t = x.t;
    const double g = env.slip.g();
    const dynamics::SlipParams pr = touchdownTemplate(env.slip, post_.touchdown_shortening);
    const dynamics::FlightState com_td = comState(q, qd);
    const dynamics::Foothold fh{foot.x(), foot.y()};
    const double h_next = i + 1 < env.steps.size() ? env.steps[i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
    const double height_tol = o_.tolerance.apex_height * std::max(planned.next_apex.y - h_next, 1e-9);
    const double speed_tol = o_.tolerance.apex_speed * std::max(std::abs(planned.next_apex.vx), 1e-9);
    const double trunk_td = absoluteAngles(model_, q)[parts_.trunk];
    // One stance attempt aimed at `goal` (the planned jump, or one with its next apex shifted):
    // the take-off correction from the actual touch-down, then the simulated stance with the
    // swing rate searched for zero take-off momentum. Scored by the achieved next apex against
    // the planned one, in units of the tolerances.
    struct Attempt {
      StepCorrection c;
      std::optional<RunStanceController> ctl;
      multibody::HybridResult sr;
      double t_to_ref = 0.0;
      double extension = 0.0;
      double swing_lift = 0.0, swing_clearance = std::numeric_limits<double>::infinity();
      double cost = std::numeric_limits<double>::infinity();
      dynamics::ApexState apex{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::quiet_NaN()};
      double t_takeoff = std::numeric_limits<double>::quiet_NaN();
      std::string fail;
    };
    // The swing knee's extra bend (rad), kept from one attempt to the next once one needed it.
    double swing_lift = 0.0;
    auto attempt = [&](const dynamics::Jump& goal, Attempt& at) {
      StepCorrection& cc = at.c;
      cc = c;
      bool ok_to = false;
      if (o_.correct_takeoff) {
        ok_to = correctTakeoff(pr, com_td, fh, goal, o_.takeoff_goal, cc);
        // No apex floor, unlike the 3-link: the biped's other foot is tucked well clear of
        // the ground.
        if (o_.balanced_takeoff)
          ok_to = balancedTakeoff(pr, com_td, fh, goal, height_tol, speed_tol, kAlphaToReach, cc,
                                  /*apex_floor=*/false) ||
                  ok_to;
        cc.next_apex_planned = planned.next_apex;
      } else {
        ok_to = plannedTakeoff(pr, com_td, fh, planned, cc);
      }
      if (!ok_to || !cc.jump.stance) {
        at.fail = "no closed-form stance from the actual touch-down: " + cc.jump.reason;
        return;
      }
      const dynamics::ActiveStance& st = *cc.jump.stance;
      at.t_to_ref = st.timeTo(cc.jump.alpha_to);
      if (!std::isfinite(at.t_to_ref) || !(at.t_to_ref > 0.0)) {
        at.fail = "the closed-form stance never reaches alpha_to";
        return;
      }
      double extension = 0.0;
      if (o_.correct_takeoff && o_.stance_extension > 0.0) {
        // The second knob: the path's leg extension, chosen with alpha_to for both the goal's
        // apex height and speed (shaped_stance.hpp).
        const dynamics::Bounds& lb = pr.lToBounds();
        const ShapedBounds bounds{o_.stance_extension, std::isfinite(lb.min) ? lb.min : 0.5 * pr.l0(),
                                  std::isfinite(lb.max) ? lb.max : 1.5 * pr.l0(), kAlphaToReach};
        const ShapedChoice sh =
            chooseShapedTakeoff(st, g, fh, cc.jump.alpha_to, goal.next_apex, height_tol, speed_tol, bounds);
        if (sh.ok && std::isfinite(sh.takeoff.t_stance) && sh.takeoff.t_stance > 0.0) {
          extension = sh.extension;
          at.t_to_ref = sh.takeoff.t_stance;
          cc.jump.alpha_to = sh.takeoff.alpha_to;
          cc.jump.l_to = sh.takeoff.l_to;
          cc.jump.takeoff = sh.takeoff.takeoff;
          cc.jump.next_apex = sh.takeoff.next_apex;
          cc.jump.t_stance = sh.takeoff.t_stance;
          cc.alpha_to_applied = sh.takeoff.alpha_to;
          cc.l_to_applied = sh.takeoff.l_to;
          cc.next_apex_predicted = sh.takeoff.next_apex;
        }
      }
      at.extension = extension;
      const double t_to_ref = at.t_to_ref;
      const ShapedPath path{st, g, extension, std::min(st.touchdown().alpha, cc.jump.alpha_to), cc.jump.alpha_to};
      // Trunk to trunk_pitch by the reference's take-off, at rest.
      Hermite2 trunk_ref;
      {
        const Eigen::VectorXd thd = A_ * qd;
        trunk_ref.t0 = t;
        trunk_ref.T = t_to_ref;
        trunk_ref.p0 = Eigen::Vector2d(trunk_td, 0.0);
        trunk_ref.v0 = Eigen::Vector2d(thd[parts_.trunk], 0.0);
        trunk_ref.p1 = Eigen::Vector2d(post_.trunk_pitch, 0.0);
        trunk_ref.v1.setZero();
      }
      // Swing leg: absolute thigh and shank angles on cubics to the take-off posture, reached
      // swinging forward at a common rate omega. omega is searched (secant) so that the
      // angular momentum about the CoM at take-off is zero: the stance leg, still while the
      // body moves over it, leaves the stance with a large backward momentum about the CoM
      // (~ -9 kg m^2/s for the flat plan) that the flight would turn into a forward spin of
      // the whole body; the swing leg's forward rate cancels it. (The foot-to-CoM path, the
      // trunk and the posture do not depend on omega, only the swing leg's take-off rate.)
      const double alpha_to = cc.jump.alpha_to;
      auto stanceWith = [&](double omega, std::optional<RunStanceController>& ctl) {
        Hermite2 swing_ref = angleRef(t, t_to_ref, q, qd, other, post_.swing_thigh + post_.trunk_feedback * trunk_td,
                                      post_.swing_shank + post_.trunk_feedback * trunk_td);
        swing_ref.v1 = Eigen::Vector2d(omega, omega);
        ctl.emplace(model_, contact, foot, path, parts_.trunk, parts_.thigh[leg], parts_.thigh[other],
                    parts_.shank[other], trunk_ref, swing_ref, swing_lift, post_.stance_gains);
        const RunStanceController* sc = &*ctl;
        const common::StopToken stop = env.o.stop;  // the prediction stops with the run
        const multibody::Controller u_fn = [sc, stop](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd,
                                                      multibody::HybridMode, multibody::ContactSet active,
                                                      Eigen::Ref<Eigen::VectorXd> u) {
          stop.throwIfCancelled();
          (void)sc->torques(tt, qq, qqd, active, u);
        };
        multibody::HybridOptions so = phaseOptions(t + kStanceTimeFactor * t_to_ref);
        so.record_dt = kClearanceSampling;
        so.stop_when = [sc, alpha_to](double, const Eigen::VectorXd& qq, const Eigen::VectorXd&) {
          return alpha_to - sc->legAngle(qq);
        };
        return simulateHybrid(model_, slipstep::terrain::TerrainGround(terrain_), multibody::HybridInitialState{t, q, qd, {contact}}, u_fn, so);
      };
      auto momentum = [&](const multibody::HybridResult& hr) {
        return hr.status == multibody::HybridStatus::completed && hr.stopped
                   ? angularMomentumAboutCom(model_, data_, hr.q, hr.qd)
                   : std::numeric_limits<double>::quiet_NaN();
      };
      std::optional<RunStanceController>& ctl = at.ctl;
      multibody::HybridResult& sr = at.sr;
      double w_best = 0.0;
      auto searchOmega = [&] {
        double w0 = 0.0;
        sr = stanceWith(w0, ctl);
        double h0 = momentum(sr);
        if (post_.cancel_takeoff_momentum && std::isfinite(h0)) {
          double w1 = post_.omega_guess;
          std::optional<RunStanceController> ctl1;
          multibody::HybridResult sr1 = stanceWith(w1, ctl1);
          double h1 = momentum(sr1);
          for (int it = 0; it < kMomentumIterations && std::isfinite(h1); ++it) {
            if (std::abs(h1) < std::abs(h0)) {
              std::swap(w0, w1), std::swap(h0, h1), std::swap(sr, sr1), std::swap(ctl, ctl1);
            }
            if (std::abs(h0) < kMomentumTolerance || h1 == h0) break;
            const double w2 = w0 - h0 * (w0 - w1) / (h0 - h1);
            w1 = std::clamp(w2, -kMaxSwingRate, kMaxSwingRate);
            sr1 = stanceWith(w1, ctl1);
            h1 = momentum(sr1);
          }
          if (std::isfinite(h1) && std::abs(h1) < std::abs(h0)) {
            std::swap(w0, w1), std::swap(h0, h1), std::swap(sr, sr1), std::swap(ctl, ctl1);
          }
        }
        w_best = w0;
      };
      searchOmega();
      // The swing foot's clearance over the ground under it, on the search's own stance: a
      // stance foot below the ground the swing foot passes over (a step down behind it) brings
      // that foot down onto the higher ground as the stance leg compresses. Where it would pass
      // within foot_clearance, bend the swing knee further mid-stance (a secant on the lift,
      // each try one stance at the best rate), then search the rate again with that lift.
      const double margin = o_.foot_clearance;
      SwingClearance cl = swingClearance(sr, other, t, t_to_ref);
      if (margin > 0.0 && cl.min < margin) {
        double a0 = swing_lift, c0 = cl.min;
        // First try: the shortfall over the bump there and the foot's rise per radian of shank.
        double a1 = a0 + (margin + kClearanceAim - c0) / std::max(cl.bump * cl.rise, 0.05);
        for (int k = 0; k < kClearanceIterations; ++k) {
          a1 = std::clamp(a1, 0.0, kMaxSwingLift);
          swing_lift = a1;
          std::optional<RunStanceController> ctl1;
          const multibody::HybridResult sr1 = stanceWith(w_best, ctl1);
          const double c1 = swingClearance(sr1, other, t, t_to_ref).min;
          if (c1 >= (1.0 - kClearanceSlack) * margin || a1 >= kMaxSwingLift) break;
          // Still touching (the stance ended at the contact, its clearance 0 whatever the lift):
          // no slope to go by, so lift twice as much.
          const double a2 = c1 > c0 ? a1 + (margin + kClearanceAim - c1) * (a1 - a0) / (c1 - c0) : 2.0 * a1;
          a0 = a1, c0 = c1, a1 = a2;
        }
        searchOmega();
        cl = swingClearance(sr, other, t, t_to_ref);
      }
      at.swing_lift = swing_lift;
      at.swing_clearance = cl.min;
      if (sr.status == multibody::HybridStatus::completed && sr.stopped) {
        at.apex = apexOf(g, comState(sr.q, sr.qd));
        at.t_takeoff = sr.t_final;
        at.cost = std::max(std::abs(at.apex.y - planned.next_apex.y) / height_tol,
                           std::abs(at.apex.vx - planned.next_apex.vx) / speed_tol);
      }
    };
    // The closed form does not know the legs' mass (their momentum about the CoM changes the
    // leg angle's motion), so its prediction misses the achieved apex by a few per cent.
    // Re-aim: shift the goal by the miss and re-solve, keeping the best of a few attempts.
    Attempt best;
    attempt(planned, best);
    if (o_.correct_takeoff && std::isfinite(best.cost)) {
      dynamics::Jump goal = planned;
      for (int k = 0; k < post_.apex_iterations && best.cost > kApexCostGoal; ++k) {
        goal.next_apex.y += planned.next_apex.y - best.apex.y;
        goal.next_apex.vx += planned.next_apex.vx - best.apex.vx;
        Attempt next;
        attempt(goal, next);
        if (!(next.cost < best.cost)) break;
        best = std::move(next);
      }
    }
    StanceChoice choice;
    choice.fail = best.fail;
    if (!choice.fail.empty()) return choice;
    choice.c = best.c;
    choice.ctl = std::make_shared<const RunStanceController>(*best.ctl);
    choice.t_to_ref = best.t_to_ref;
    choice.extension = best.extension;
    choice.swing_lift = best.swing_lift;
    choice.swing_clearance = best.swing_clearance;
    choice.t_takeoff = best.t_takeoff;
    choice.apex = best.apex;
    return choice;
  }

  // The least height of leg's foot over the ground under it along a stance simulated from t0
  // (riser tops between samples included; a stance the foot's contact ended counts 0 there), the
  // bump of a lift over [t0, t0 + T] there and the foot's rise per radian of the shank lowered.
  struct SwingClearance {
    double min = std::numeric_limits<double>::infinity();
    double bump = 0.0, rise = 0.0;
  };
  SwingClearance swingClearance(const multibody::HybridResult& hr, int leg, double t0, double T) {
    SwingClearance c;
    double x_prev = std::numeric_limits<double>::quiet_NaN();
    auto visit = [&](double t, const Eigen::VectorXd& q) {
      const Eigen::Vector2d f = pointPosition(model_, data_, q, parts_.foot_point[leg]);
      const double ground =
          std::isfinite(x_prev) ? terrain_.maxHeight(std::min(x_prev, f.x()), std::max(x_prev, f.x())) : terrain_.groundHeight(f.x());
      x_prev = f.x();
      const double h = f.y() - ground;
      if (h < c.min) {
        c.min = h;
        double b = 0.0, db = 0.0, ddb = 0.0;
        liftBump(t - t0, T, b, db, ddb);
        c.bump = b;
        // The foot's rise per radian of the shank's absolute angle lowered (a central difference).
        Eigen::VectorXd th = absoluteAngles(model_, q);
        constexpr double kD = 1e-5;
        th[parts_.shank[leg]] -= kD;
        const double up = pointPosition(model_, data_, configurationFromAbsolute(model_, th, q.head<2>()), parts_.foot_point[leg]).y();
        th[parts_.shank[leg]] += 2.0 * kD;
        const double down = pointPosition(model_, data_, configurationFromAbsolute(model_, th, q.head<2>()), parts_.foot_point[leg]).y();
        c.rise = std::max((up - down) / (2.0 * kD), 0.0);
      }
    };
    for (const multibody::HybridSample& sm : hr.samples) visit(sm.t, sm.q);
    visit(hr.t_final, hr.q);
    return c;
  }

  dynamics::FlightState comState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    return comFlightState(model_, data_, q, qd);
  }

  // Cubic from leg's current absolute (thigh, shank) angles and rates to (thigh, shank) at rest
  // at t + T.
  Hermite2 angleRef(double t, double T, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, int leg, double thigh,
                    double shank) const {
    const Eigen::VectorXd th = absoluteAngles(model_, q);
    const Eigen::VectorXd thd = A_ * qd;
    Hermite2 h;
    h.t0 = t;
    h.T = std::max(T, 1e-3);
    h.p0 = Eigen::Vector2d(th[parts_.thigh[leg]], th[parts_.shank[leg]]);
    h.v0 = Eigen::Vector2d(thd[parts_.thigh[leg]], thd[parts_.shank[leg]]);
    h.p1 = Eigen::Vector2d(thigh, shank);
    h.v1.setZero();
    return h;
  }

  // The stance search's integrator: the plant's options at the search's own tolerance.
  multibody::HybridOptions phaseOptions(double t_end) const {
    multibody::HybridOptions h = plantOptions(o_);
    h.abs_tol = h.rel_tol = post_.prediction_tolerance;
    h.t_end = t_end;
    return h;
  }

  const multibody::Robot& robot_;
  const multibody::Model& model_;
  Parts parts_;
  const terrain::Terrain& terrain_;
  const ExecutorOptions& o_;
  RunPostures post_;
  std::vector<RunSample>* trace_;
  Eigen::MatrixXd A_;
  multibody::Data data_;
};

}  // namespace

namespace {

// Runs the biped's hooks on a plant (parts found, steps checked).
ExecutionResult runBiped(const multibody::Robot& robot, const Parts& parts, const terrain::Terrain& terrain,
                         const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                         const ExecutorOptions& options, const RunPostures& postures,
                         std::vector<RunSample>* trace, Plant& plant) {
  Hooks hooks(robot, parts, terrain, options, postures, trace);
  ExecutionResult r;
  r.executor = "biped_running";
  return runPhases(hooks, plant, steps, options, terrain, correctionSlip(slip), std::move(r));
}

class BipedExecutor final : public Executor {
 public:
  [[nodiscard]] std::string_view name() const override { return "biped_running"; }
  [[nodiscard]] std::string_view robot() const override { return "garofalo5"; }
  [[nodiscard]] std::string_view summary() const override { return "the 5-link biped (running)"; }
  [[nodiscard]] std::string supports(const multibody::Robot& robot) const override {
    Parts p;
    return findParts(robot, p);
  }
  [[nodiscard]] PlanningEnvelope envelope(const multibody::Robot& robot) const override {
    PlanningEnvelope e = commonEnvelope(robot);
    // The running biped touches down with its leg 3 cm short of l0 and lands a little further
    // on than the plan's l0 leg would, which its correction takes back with a steeper angle;
    // at 88 deg there is no steeper one left (measured: 1.534 rad plans then miss by 2-3 % of
    // l0, and near-vertical touch-downs need joint torques of several kN m).
    e.spec.alpha_td.max = 86.0 * std::numbers::pi / 180.0;
    setReason(e, "alpha_td",
              "[80, 86] deg: the running biped lands with its leg 3 cm short of l0 and its correction needs a steeper "
              "angle than the plan's; above 86 deg none is left (plans at 88 deg miss by 2-3 % of l0)");
    return e;
  }
  [[nodiscard]] std::unique_ptr<Plant> homePlant(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                 const ExecutorOptions& options) const override {
    return std::make_unique<HomePlant>(HomePlantSetup{robot.model, plantOptions(options)}, terrain);
  }
  [[nodiscard]] ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                        const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                        const ExecutorOptions& options, Plant& plant) const override {
    Parts parts;
    (void)findParts(robot, parts);
    return runBiped(robot, parts, terrain, slip, steps, options, RunPostures{}, nullptr, plant);
  }
};

}  // namespace

const Executor& executor() {
  static const BipedExecutor e;
  return e;
}

std::string runSupports(const multibody::Robot& robot) { return executor().supports(robot); }

ExecutionResult executeRun(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                           const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options) {
  return executeRun(robot, terrain, slip, steps, options, RunPostures{}, nullptr);
}

ExecutionResult executeRun(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                           const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options,
                           const RunPostures& postures, std::vector<RunSample>* trace) {
  Parts parts;
  const std::string why = findParts(robot, parts);
  if (!why.empty()) throw std::invalid_argument("model: " + why);
  if (steps.empty()) throw std::invalid_argument("steps: the plan has no steps to execute");
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!steps[i].ok() || !steps[i].stance)
      throw std::invalid_argument("steps[" + std::to_string(i) + "]: not a feasible jump");
  const std::unique_ptr<Plant> plant = executor().homePlant(robot, terrain, options);
  return runBiped(robot, parts, terrain, slip, steps, options, postures, trace, *plant);
}

}  // namespace slipstep::execution::garofalo5
