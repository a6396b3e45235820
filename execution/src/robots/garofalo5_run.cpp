#include "slipstep/execution/robots/garofalo5_run.hpp"
#include "loop/report.hpp"
#include "slipstep/terrain/ground.hpp"

#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/execution/control/stance_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace slipstep::execution {

namespace {

constexpr double kAlphaToReach = 0.2;      // rad: take-off angles searched around the planned one
constexpr double kMaxTouchdownGap = 1e-3;  // m: a foot higher than this at the planned time has not landed
constexpr double kStanceTimeFactor = 1.5;
constexpr int kMomentumIterations = 6;     // secant steps of the take-off momentum search
constexpr double kFlightOvertime = 0.25;
constexpr double kAlphaTdMargin = 2.0 * std::numbers::pi / 180.0;  // the correction's room past the plan's steepest alpha_td
constexpr double kApexCostGoal = 0.25;     // stop re-aiming once the apex errors are within a quarter of their tolerances   // share of the planned flight time a late touch-down may take
constexpr double kMomentumTolerance = 0.05;  // kg m^2/s about the CoM at take-off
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

// The closed form's leg length as a function of the leg angle, with its first two
// alpha-derivatives. Eq (5): l = g / (A w) + c2 / sqrt(w), w = alphadot(alpha) = A sin + c1
// (eq 4), dw/dalpha = A cos alpha, so with f = g / w^2 + (A c2 / 2) w^-3/2:
//   l'  = -cos(alpha) f,
//   l'' = sin(alpha) f + cos^2(alpha) A (2 g / w^3 + (3/4) A c2 w^-5/2).
// (l' w is ActiveStance::legRate, a check the tests make.) Outside [alpha_lo, alpha_hi] the
// path continues as its second-order Taylor polynomial, so the output stays smooth when the
// event search evaluates a little past take-off.
struct SlipPath {
  dynamics::ActiveStance stance;
  double g = 9.81, alpha_lo = 0.0, alpha_hi = 0.0;

  void eval(double alpha, double& l, double& dl, double& ddl) const {
    const double a = std::clamp(alpha, alpha_lo, alpha_hi);
    const double sn = std::sin(a), cs = std::cos(a);
    const double A = stance.A(), c2 = stance.c2();
    const double w = stance.alphadot(a);
    const double sw = std::sqrt(w);
    const double f = g / (w * w) + 0.5 * A * c2 / (w * sw);
    l = stance.legLength(a);
    dl = -cs * f;
    ddl = sn * f + cs * cs * A * (2.0 * g / (w * w * w) + 0.75 * A * c2 / (w * w * sw));
    const double d = alpha - a;
    l += dl * d + 0.5 * ddl * d * d;
    dl += ddl * d;
  }
};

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
  RunStanceController(const multibody::Model& model, int contact, Eigen::Vector2d foot, SlipPath path, int trunk, int thigh_s,
                      int thigh_o, int shank_o, Hermite2 trunk_ref, Hermite2 swing, PdGains gains)
      : model_(&model), contact_(contact), foot_(foot), path_(std::move(path)), trunk_(trunk), thigh_s_(thigh_s),
        thigh_o_(thigh_o), shank_o_(shank_o), trunk_ref_(trunk_ref), swing_(swing), gains_(gains),
        A_(absoluteAngleMap(model)), data_(model) {}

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
  SlipPath path_;
  int trunk_, thigh_s_, thigh_o_, shank_o_;
  Hermite2 trunk_ref_, swing_;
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

class BipedRunner {
 public:
  BipedRunner(const multibody::Robot& robot, const Parts& parts, const terrain::Terrain& terrain, const dynamics::SlipParams& p,
              const ExecutorOptions& o, const BipedRunPostures& post, std::vector<BipedRunSample>* trace)
      : robot_(robot), model_(robot.model), parts_(parts), terrain_(terrain), p_(p), o_(o), post_(post),
        trace_(trace), A_(absoluteAngleMap(robot.model)), data_(robot.model) {}

  ExecutionResult run(const std::vector<dynamics::Jump>& steps) {
    ExecutionResult r;
    const double g = p_.g();
    const double l0 = p_.l0();
    // Start at the first apex: trunk upright, the first landing leg (left) below the hip, the
    // other leg tucked; absolute rates zero (H = 0).
    const dynamics::ApexState a0{steps.front().apex.x + o_.start_offset.x, steps.front().apex.y + o_.start_offset.y,
                       steps.front().apex.vx + o_.start_offset.vx};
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
    double t = 0.0;
    figure(r, t, q, "start");
    for (int leg = 0; leg < 2; ++leg) {
      const Eigen::Vector2d f = pointPosition(model_, data_, q, parts_.foot_point[leg]);
      if (f.y() <= terrain_.groundHeight(f.x()))
        return failExecution(r, multibody::FaultReason::body_below_ground, t,
                    "the start posture puts a foot below the ground (apex too low for the posture)");
    }
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const dynamics::Jump& planned = steps[i];
      const int leg = static_cast<int>(i % 2), other = 1 - leg;
      const int contact = parts_.contact[leg];
      const int foot_point = parts_.foot_point[leg];
      ExecutedStep s = beginStep(model_, static_cast<int>(i), planned);
      // --- flight to the touch-down of step i
      const dynamics::FlightState com = comState(q, qd);
      s.apex_achieved = apexOf(g, com);
      StepCorrection& c = s.correction;
      double alpha_td = planned.alpha_td;
      // The touch-down leg: up to touchdown_shortening shorter than the template's l0, so that
      // the take-off, at most the plan's l_to bound (l0: the leg is nearly straight there), can
      // give back what the impact and the legs' momentum take (the plan's own jumps touch down
      // at l0 and can only keep or remove energy). A shorter leg lands later and further on,
      // which the touch-down correction takes back with a steeper angle (plans for the biped
      // keep alpha_td <= 86 deg for that: slipForModel). The closed form is used with this
      // rest length.
      const dynamics::SlipParams pr = touchdownTemplate(p_, post_.touchdown_shortening);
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
      if (!(T > 1e-3)) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, t, "step " + std::to_string(i) +
                                                 ": the CoM does not descend to the touch-down height (alpha_td " +
                                                 common::formatNumber(alpha_td) + " rad)");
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
      const RunFlightController fc(model_, foot_point, parts_.thigh[other], parts_.shank[other], foot_ref, tuck_ref,
                                   o_.flight_gains);
      const multibody::Controller flight_u = [&fc](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, multibody::HybridMode,
                                        multibody::ContactSet, Eigen::Ref<Eigen::VectorXd> u) { (void)fc.torques(tt, qq, qqd, u); };
      // Past T the foot reference continues at its touch-down velocity, so a foot a little short
      // of the ground at T still lands (within kFlightOvertime T).
      multibody::HybridResult fr = simulateHybrid(model_, slipstep::terrain::TerrainGround(terrain_), multibody::HybridInitialState{t, q, qd, {}}, flight_u,
                                       phaseOptions(t + (1.0 + kFlightOvertime) * T));
      const multibody::HybridEvent* td = nullptr;
      for (const multibody::HybridEvent& e : fr.events) {
        if (e.type == multibody::HybridEventType::fault) break;
        if (e.type == multibody::HybridEventType::impact) {
          td = &e;
          break;
        }
      }
      const double t_end_flight = td ? td->t : fr.t_final;
      absorbSamples(r, fr, t, t_end_flight, s, static_cast<int>(i), -1,
                    [&fc](double tt, const multibody::HybridSample& sm, Eigen::Ref<Eigen::VectorXd> u) {
                      (void)fc.torques(tt, sm.q, sm.qd, u);
                    });
      if (td && td->contact != contact) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, td->t,
                    "step " + std::to_string(i) + " flight: the wrong foot (" + model_.contact(td->contact).name +
                        ") touched the ground");
      }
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
        t = fr.t_final;
        q = fr.q;
        const Eigen::Vector2d f = pointPosition(model_, data_, q, foot_point);
        const double gap = f.y() - terrain_.groundHeight(f.x());
        if (gap > kMaxTouchdownGap) {
          r.steps.push_back(s);
          return failExecution(r, multibody::FaultReason::none, t,
                      "step " + std::to_string(i) + ": the foot is " + common::formatNumber(gap, 3) + " m above the ground " +
                                   common::formatNumber(kFlightOvertime * T, 3) + " s after the planned touch-down");
        }
        const multibody::ImpactResult ir = impactMap(model_, data_, q, fr.qd, multibody::ContactSet(&parts_.contact[leg], 1));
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
      const Eigen::Vector2d foot = pointPosition(model_, data_, q, foot_point);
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
      const double h_next = i + 1 < steps.size() ? steps[i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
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
        double cost = std::numeric_limits<double>::infinity();
        dynamics::ApexState apex;
        std::string fail;
      };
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
        const double t_to_ref = at.t_to_ref;
        const SlipPath path{st, g, std::min(st.touchdown().alpha, cc.jump.alpha_to), cc.jump.alpha_to};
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
                      parts_.shank[other], trunk_ref, swing_ref, post_.stance_gains);
          const RunStanceController* sc = &*ctl;
          const multibody::Controller u_fn = [sc](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, multibody::HybridMode,
                                       multibody::ContactSet active, Eigen::Ref<Eigen::VectorXd> u) {
            (void)sc->torques(tt, qq, qqd, active, u);
          };
          multibody::HybridOptions so = phaseOptions(t + kStanceTimeFactor * t_to_ref);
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
        if (sr.status == multibody::HybridStatus::completed && sr.stopped) {
          at.apex = apexOf(g, comState(sr.q, sr.qd));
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
      if (!best.fail.empty()) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, t, "step " + std::to_string(i) + ": " + best.fail);
      }
      c = best.c;
      s.alpha_to_applied = c.jump.alpha_to;
      const double alpha_to = c.jump.alpha_to;
      const multibody::HybridResult& sr = best.sr;
      const std::optional<RunStanceController>& ctl = best.ctl;
      const RunStanceController& sc = *ctl;
      absorbSamples(r, sr, t, sr.t_final, s, static_cast<int>(i), leg,
                    [&sc](double tt, const multibody::HybridSample& sm, Eigen::Ref<Eigen::VectorXd> u) {
                      (void)sc.torques(tt, sm.q, sm.qd, multibody::ContactSet(sm.active), u);
                    });
      for (const multibody::HybridSample& sm : sr.samples)
        if (std::find(sm.active.begin(), sm.active.end(), contact) != sm.active.end())
          s.max_stance_error = std::max(s.max_stance_error, std::abs(sc.pathError(sm.q, sm.qd)));
      if (sr.status == multibody::HybridStatus::fault) {
        r.steps.push_back(s);
        return failExecution(r, sr.fault, sr.t_final, "step " + std::to_string(i) + " stance: " + sr.message);
      }
      if (!sr.stopped) {
        r.steps.push_back(s);
        return failExecution(r, multibody::FaultReason::none, sr.t_final,
                             "step " + std::to_string(i) + " stance: the leg did not reach alpha_to = " +
                                 common::formatNumber(alpha_to) + " rad within " + common::formatNumber(kStanceTimeFactor) +
                                 " times the closed form's stance time (leg angle " +
                                 common::formatNumber(sc.legAngle(sr.q)) + " rad)");
      }
      for (const multibody::HybridEvent& e : sr.events) {
        if (e.type == multibody::HybridEventType::lift_off && s.early_liftoff == 0.0) s.early_liftoff = std::max(0.0, sr.t_final - e.t);
        if ((e.type == multibody::HybridEventType::impact || e.type == multibody::HybridEventType::touch_down) && e.contact != contact) {
          r.steps.push_back(s);
          return failExecution(r, multibody::FaultReason::none, e.t,
                      "step " + std::to_string(i) + " stance: the swing foot (" + model_.contact(e.contact).name +
                          ") touched the ground");
        }
      }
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
      s.apex_height_error_rel = std::abs(s.apex_height_error) / std::max(planned.next_apex.y - h_next, 1e-9);
      s.apex_speed_error_rel = std::abs(s.apex_speed_error) / std::max(std::abs(planned.next_apex.vx), 1e-9);
      judgeStep(r, s, o_.tolerance);
      r.steps.push_back(std::move(s));
      // Lift the foot clear of rounding below the ground so the next flight does not start
      // with a touch-down (0.01 um; the CoM moves by the same).
      if (i + 1 < steps.size()) {
        const Eigen::Vector2d f = pointPosition(model_, data_, q, foot_point);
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

  multibody::HybridOptions phaseOptions(double t_end) const {
    multibody::HybridOptions h = phaseOptionsFor(o_, t_end);
    // A near-singular leg collapses the step size; stop such a phase in bounded time (a fault).
    h.max_steps = std::min<std::size_t>(h.max_steps, 20000);
    return h;
  }

  void figure(ExecutionResult& r, double t, const Eigen::VectorXd& q, const char* event) {
    r.figures.push_back(stickFigure(robot_, model_, data_, q, t, event));
  }

  template <class TorqueFn>
  void absorbSamples(ExecutionResult& r, const multibody::HybridResult& hr, double t_from, double t_to, ExecutedStep& s, int step,
                     int stance_leg, const TorqueFn& torque) {
    Eigen::VectorXd u(model_.nu());
    bool first_stance_sample = s.min_normal_force == 0.0;
    for (const multibody::HybridSample& sm : hr.samples) {
      if (sm.t < t_from - 1e-12 || sm.t > t_to + 1e-12) continue;
      const Eigen::Vector2d c = centerOfMass(model_, data_, sm.q);
      r.com_path.emplace_back(sm.t, c.x(), c.y());
      if (trace_) trace_->push_back(BipedRunSample{step, stance_leg >= 0, stance_leg, sm.t, sm.q, sm.qd});
      u.setZero();
      torque(sm.t, sm, u);
      for (int k = 0; k < model_.nu(); ++k) {
        JointTorquePeak& jp = s.torques[static_cast<std::size_t>(k)];
        if (std::isfinite(u[k])) jp.peak = std::max(jp.peak, std::abs(u[k]));
        else jp.peak = std::numeric_limits<double>::infinity();
      }
      accountContactForces(terrain_, sm.contact_forces, s, first_stance_sample);
    }
  }

  const multibody::Robot& robot_;
  const multibody::Model& model_;
  Parts parts_;
  const terrain::Terrain& terrain_;
  const dynamics::SlipParams& p_;
  const ExecutorOptions& o_;
  BipedRunPostures post_;
  std::vector<BipedRunSample>* trace_;
  Eigen::MatrixXd A_;
  multibody::Data data_;
};

}  // namespace

std::string bipedRunSupports(const multibody::Robot& robot) {
  Parts p;
  return findParts(robot, p);
}

ExecutionResult executeBipedRun(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                                const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options) {
  return executeBipedRun(robot, terrain, slip, steps, options, BipedRunPostures{}, nullptr);
}

ExecutionResult executeBipedRun(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                                const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options,
                                const BipedRunPostures& postures, std::vector<BipedRunSample>* trace) {
  Parts parts;
  const std::string why = findParts(robot, parts);
  if (!why.empty()) throw std::invalid_argument("model: " + why);
  if (steps.empty()) throw std::invalid_argument("steps: the plan has no steps to execute");
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!steps[i].ok() || !steps[i].stance)
      throw std::invalid_argument("steps[" + std::to_string(i) + "]: not a feasible jump");
  BipedRunner runner(robot, parts, terrain, slip, options, postures, trace);
  ExecutionResult r = runner.run(steps);
  r.executor = "biped_running";
  return r;
}

}  // namespace slipstep::execution
