#include "slipstep/dynamics/tracking/biped_run.hpp"

#include "slipstep/dynamics/multibody/kinematics.hpp"
#include "slipstep/dynamics/tracking/stance_control.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace slipstep::dynamics {

namespace {

constexpr double kAlphaToReach = 0.2;      // rad: take-off angles searched around the planned one
constexpr double kMaxTouchdownGap = 1e-3;  // m: a foot higher than this at the planned time has not landed

// Indices of the biped's parts in the floating model.
struct Parts {
  int trunk = -1;
  std::array<int, 2> thigh{-1, -1}, shank{-1, -1};
  std::array<int, 2> contact{-1, -1};  // foot_l, foot_r
  std::array<int, 2> foot_point{-1, -1};
};

std::string findParts(const LoadedModel& robot, Parts& p) {
  const Model& m = robot.model;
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
    const ContactSpec& c = m.contact(p.contact[leg]);
    if (c.type != ContactType::point) return "the biped runner needs point feet";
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
  RunFlightController(const Model& model, int foot_point, int thigh_o, int shank_o, Hermite2 foot, Hermite2 other,
                      PdGains gains)
      : model_(&model), foot_point_(foot_point), thigh_o_(thigh_o), shank_o_(shank_o), foot_(foot), other_(other),
        gains_(gains), A_(absoluteAngleMap(model)), data_(model) {}

  bool torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> u) const {
    const Model& m = *model_;
    const AffineAcceleration acc = affineAcceleration(m, data_, q, qd, ContactSet());
    if (acc.status != DynamicsStatus::ok) {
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
  const Model* model_;
  int foot_point_, thigh_o_, shank_o_;
  Hermite2 foot_, other_;
  PdGains gains_;
  Eigen::MatrixXd A_;
  mutable Data data_;
};

// Stance: CoM polar coordinates about the foot on the active-SLIP closed form, the swing leg's
// absolute angles on a cubic to the take-off posture.
class RunStanceController {
 public:
  RunStanceController(const Model& model, int contact, Eigen::Vector2d foot, double t_td, ActiveSlipReference ref,
                      int thigh_o, int shank_o, Hermite2 swing, PdGains gains)
      : model_(&model), contact_(contact), foot_(foot), t_td_(t_td), ref_(std::move(ref)), thigh_o_(thigh_o),
        shank_o_(shank_o), swing_(swing), gains_(gains), A_(absoluteAngleMap(model)), data_(model) {}

  bool torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, ContactSet active,
               Eigen::Ref<Eigen::VectorXd> u) const {
    // The same torques whether the simulator holds the contact or has just released it (a
    // lift-off before the reference's take-off): the torque law is then continuous across the
    // normal force's zero, so the released foot rises instead of being driven into the ground.
    (void)active;
    const Model& m = *model_;
    const AffineAcceleration acc = affineAcceleration(m, data_, q, qd, ContactSet(&contact_, 1));
    if (acc.status != DynamicsStatus::ok) {
      u.setZero();
      return false;
    }
    const ComPolar pol = comPolar(m, data_, q, qd, foot_);
    const SlipReferenceState ref = ref_.at(t - t_td_);
    const Eigen::Vector2d ydd_t(ref.lddot + gains_.kd * (ref.ldot - pol.ldot) + gains_.kp * (ref.l - pol.l),
                                ref.alphaddot + gains_.kd * (ref.alphadot - pol.alphadot) +
                                    gains_.kp * (ref.alpha - pol.alpha));
    const Eigen::VectorXd th = absoluteAngles(m, q);
    const Eigen::VectorXd thd = A_ * qd;
    Eigen::Vector2d ps, vs, as;
    swing_.eval(t, ps, vs, as);
    const Eigen::Vector2d y(th[thigh_o_], th[shank_o_]), yd(thd[thigh_o_], thd[shank_o_]);
    const Eigen::Vector2d ydd_l = as + gains_.kd * (vs - yd) + gains_.kp * (ps - y);
    if (!solveFour(acc, pol.J, pol.drift, ydd_t, A_, thigh_o_, shank_o_, ydd_l, u)) {
      u.setZero();
      return false;
    }
    return true;
  }
  [[nodiscard]] double takeoffTime() const { return t_td_ + ref_.takeoffTime(); }
  [[nodiscard]] double lengthError(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    const ComPolar pol = comPolar(*model_, data_, q, qd, foot_);
    return pol.l - ref_.at(t - t_td_).l;
  }
  [[nodiscard]] int contact() const { return contact_; }

 private:
  const Model* model_;
  int contact_;
  Eigen::Vector2d foot_;
  double t_td_;
  ActiveSlipReference ref_;
  int thigh_o_, shank_o_;
  Hermite2 swing_;
  PdGains gains_;
  Eigen::MatrixXd A_;
  mutable Data data_;
};

class BipedRunner {
 public:
  BipedRunner(const LoadedModel& robot, const Parts& parts, const terrain::Terrain& terrain, const SlipParams& p,
              const ExecutorOptions& o, const BipedRunPostures& post, std::vector<BipedRunSample>* trace)
      : robot_(robot), model_(robot.model), parts_(parts), terrain_(terrain), p_(p), o_(o), post_(post),
        trace_(trace), A_(absoluteAngleMap(robot.model)), data_(robot.model) {}

  ExecutionResult run(const std::vector<Jump>& steps) {
    ExecutionResult r;
    const double g = p_.g();
    const double l0 = p_.l0();
    // Start at the first apex: trunk upright, the first landing leg (left) below the hip, the
    // other leg tucked; absolute rates zero (H = 0).
    const ApexState a0{steps.front().apex.x + o_.start_offset.x, steps.front().apex.y + o_.start_offset.y,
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
        return failExecution(r, FaultReason::body_below_ground, t,
                    "the start posture puts a foot below the ground (apex too low for the posture)");
    }
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const Jump& planned = steps[i];
      const int leg = static_cast<int>(i % 2), other = 1 - leg;
      const int contact = parts_.contact[leg];
      const int foot_point = parts_.foot_point[leg];
      ExecutedStep s;
      s.index = static_cast<int>(i);
      s.apex_planned = planned.apex;
      s.foothold_planned = planned.touchdown.foothold;
      s.alpha_td_planned = planned.alpha_td;
      s.alpha_to_planned = planned.alpha_to;
      s.next_apex_planned = planned.next_apex;
      for (int k = 0; k < model_.nu(); ++k) {
        JointTorquePeak jp;
        const int dof = model_.actuatedDofs()[static_cast<std::size_t>(k)];
        int link = 0;
        for (int li = 0; li < model_.numLinks(); ++li)
          if (model_.jointDof(li) == dof) link = li;
        jp.joint = model_.link(link).name;
        jp.limit = std::max(std::abs(model_.link(link).tau_min), std::abs(model_.link(link).tau_max));
        s.torques.push_back(jp);
      }
      // --- flight to the touch-down of step i
      const FlightState com = comState(q, qd);
      s.apex_achieved = apexOf(g, com);
      StepCorrection& c = s.correction;
      double alpha_td = planned.alpha_td;
      if (o_.correct_touchdown) {
        alpha_td = correctTouchdown(p_, com, planned, c);
      } else {
        StepCorrection tmp;
        (void)correctTouchdown(p_, com, planned, tmp);
        c = tmp;
        c.touchdown_corrected = false;
        c.alpha_td_applied = planned.alpha_td;
        c.foothold_predicted = c.foothold_uncorrected;
      }
      s.alpha_td_applied = alpha_td;
      const double y_ground = planned.touchdown.foothold.y - o_.touchdown_lowering;
      const double T = ballisticTimeTo(g, com.y, com.vy, y_ground + l0 * std::sin(alpha_td));
      if (!(T > 1e-3)) {
        r.steps.push_back(s);
        return failExecution(r, FaultReason::none, t, "step " + std::to_string(i) +
                                                 ": the CoM does not descend to the touch-down height (alpha_td " +
                                                 formatNumber(alpha_td) + " rad)");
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
        foot_ref.p1 = l0 * Eigen::Vector2d(std::cos(alpha_td), -std::sin(alpha_td));
        foot_ref.v1 = -Eigen::Vector2d(com.vx, post_.foot_rest_fraction * (com.vy - g * T));
      }
      const Hermite2 tuck_ref = angleRef(t, T, q, qd, other, post_.tuck_thigh, post_.tuck_shank);
      const RunFlightController fc(model_, foot_point, parts_.thigh[other], parts_.shank[other], foot_ref, tuck_ref,
                                   o_.flight_gains);
      const Controller flight_u = [&fc](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, HybridMode,
                                        ContactSet, Eigen::Ref<Eigen::VectorXd> u) { (void)fc.torques(tt, qq, qqd, u); };
      HybridResult fr = simulateHybrid(model_, terrain_, HybridInitialState{t, q, qd, {}}, flight_u, phaseOptions(t + T));
      const HybridEvent* td = nullptr;
      for (const HybridEvent& e : fr.events) {
        if (e.type == HybridEventType::fault) break;
        if (e.type == HybridEventType::impact) {
          td = &e;
          break;
        }
      }
      const double t_end_flight = td ? td->t : fr.t_final;
      absorbSamples(r, fr, t, t_end_flight, s, static_cast<int>(i), -1,
                    [&fc](double tt, const HybridSample& sm, Eigen::Ref<Eigen::VectorXd> u) {
                      (void)fc.torques(tt, sm.q, sm.qd, u);
                    });
      if (td && td->contact != contact) {
        r.steps.push_back(s);
        return failExecution(r, FaultReason::none, td->t,
                    "step " + std::to_string(i) + " flight: the wrong foot (" + model_.contact(td->contact).name +
                        ") touched the ground");
      }
      if (!td && fr.status == HybridStatus::fault) {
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
          return failExecution(r, FaultReason::none, t,
                      "step " + std::to_string(i) + ": the foot is " + formatNumber(gap, 3) + " m above the ground at the planned touch-down");
        }
        const ImpactResult ir = impactMap(model_, data_, q, fr.qd, ContactSet(&parts_.contact[leg], 1));
        if (ir.status != DynamicsStatus::ok) {
          r.steps.push_back(s);
          return failExecution(r, FaultReason::dynamics_singular, t, "step " + std::to_string(i) + ": touch-down impact singular");
        }
        qd = ir.qd_plus;
        s.impact_energy = ir.energy_lost;
      }
      r.energy_lost += s.impact_energy;
      s.t_touchdown = t;
      figure(r, t, q, "touch_down");
      const Eigen::Vector2d foot = pointPosition(model_, data_, q, foot_point);
      s.foothold_achieved = Foothold{foot.x(), foot.y()};
      const FlightState com_td = comState(q, qd);
      s.alpha_td_achieved = std::atan2(com_td.y - foot.y(), foot.x() - com_td.x);
      s.l_td_achieved = std::hypot(com_td.y - foot.y(), foot.x() - com_td.x);
      s.foothold_error = foot.x() - planned.touchdown.foothold.x;
      s.foothold_error_rel = std::abs(s.foothold_error) / l0;
      for (const Range& f : o_.forbidden)
        if (foot.x() >= f.min && foot.x() <= f.max) s.foothold_forbidden = true;

      // --- stance, re-initialised at the actual touch-down
      const Foothold fh{foot.x(), foot.y()};
      const double h_next = i + 1 < steps.size() ? steps[i + 1].touchdown.foothold.y : planned.touchdown.foothold.y;
      bool ok_to = false;
      if (o_.correct_takeoff) {
        ok_to = correctTakeoff(p_, com_td, fh, planned, o_.takeoff_goal, c);
        // No apex floor, unlike the 3-link: the biped's other foot is tucked well clear of the
        // ground, and l_to is capped at l0 by the almost straight leg.
        if (o_.balanced_takeoff) {
          const double height_tol = o_.tolerance.apex_height * std::max(planned.next_apex.y - h_next, 1e-9);
          const double speed_tol = o_.tolerance.apex_speed * std::max(std::abs(planned.next_apex.vx), 1e-9);
          ok_to = balancedTakeoff(p_, com_td, fh, planned, height_tol, speed_tol, kAlphaToReach, c,
                                  /*apex_floor=*/false) ||
                  ok_to;
        }
      } else {
        StepCorrection tmp = c;
        (void)correctTakeoff(p_, com_td, fh, planned, o_.takeoff_goal, tmp);
        const ApexState va = apexOf(g, com_td);
        const double a_td = std::atan2(com_td.y - fh.y, fh.x - com_td.x);
        c.l_to_planned = planned.l_to;
        c.alpha_to_planned = planned.alpha_to;
        c.next_apex_planned = planned.next_apex;
        c.next_apex_uncorrected = tmp.next_apex_uncorrected;
        c.takeoff_corrected = false;
        c.l_to_applied = planned.l_to;
        c.jump = jumpWithLegLengthTo(p_, va, a_td, fh.y, planned.l_to);
        c.alpha_to_applied = c.jump.alpha_to;
        c.next_apex_predicted = c.jump.ok() ? c.jump.next_apex : ApexState{};
        ok_to = c.jump.ok();
      }
      if (!ok_to || !c.jump.stance) {
        r.steps.push_back(s);
        return failExecution(r, FaultReason::none, t,
                    "step " + std::to_string(i) + ": no closed-form stance from the actual touch-down: " + c.jump.reason);
      }
      s.alpha_to_applied = c.jump.alpha_to;
      ActiveSlipReference ref(g, *c.jump.stance, c.jump.alpha_to);
      const double t_to = t + ref.takeoffTime();
      // Swing leg to its take-off posture; its thigh biased by the trunk's pitch now.
      const double trunk_td = absoluteAngles(model_, q)[parts_.trunk];
      const Hermite2 swing_ref = angleRef(t, t_to - t, q, qd, other, post_.swing_thigh + post_.trunk_feedback * trunk_td,
                                          post_.swing_shank + post_.trunk_feedback * trunk_td);
      const RunStanceController sc(model_, contact, foot, t, std::move(ref), parts_.thigh[other], parts_.shank[other],
                                   swing_ref, o_.stance_gains);
      const Controller stance_u = [&sc](double tt, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, HybridMode,
                                        ContactSet active, Eigen::Ref<Eigen::VectorXd> u) {
        (void)sc.torques(tt, qq, qqd, active, u);
      };
      HybridResult sr = simulateHybrid(model_, terrain_, HybridInitialState{t, q, qd, {contact}}, stance_u, phaseOptions(t_to));
      absorbSamples(r, sr, t, sr.t_final, s, static_cast<int>(i), leg,
                    [&sc](double tt, const HybridSample& sm, Eigen::Ref<Eigen::VectorXd> u) {
                      (void)sc.torques(tt, sm.q, sm.qd, ContactSet(sm.active), u);
                    });
      for (const HybridSample& sm : sr.samples)
        if (std::find(sm.active.begin(), sm.active.end(), contact) != sm.active.end())
          s.max_stance_error = std::max(s.max_stance_error, std::abs(sc.lengthError(sm.t, sm.q, sm.qd)));
      if (sr.status == HybridStatus::fault) {
        r.steps.push_back(s);
        return failExecution(r, sr.fault, sr.t_final, "step " + std::to_string(i) + " stance: " + sr.message);
      }
      for (const HybridEvent& e : sr.events) {
        if (e.type == HybridEventType::lift_off && s.early_liftoff == 0.0) s.early_liftoff = std::max(0.0, t_to - e.t);
        if ((e.type == HybridEventType::impact || e.type == HybridEventType::touch_down) && e.contact != contact) {
          r.steps.push_back(s);
          return failExecution(r, FaultReason::none, e.t,
                      "step " + std::to_string(i) + " stance: the swing foot (" + model_.contact(e.contact).name +
                          ") touched the ground");
        }
      }
      t = sr.t_final;
      q = sr.q;
      qd = sr.qd;
      s.t_takeoff = t;
      figure(r, t, q, "take_off");
      const FlightState com_to = comState(q, qd);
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
    r.duration = t;
    if (r.first_bad_step >= 0) {
      r.status = ExecutionStatus::degraded;
      r.message = "step " + std::to_string(r.first_bad_step) + " out of tolerance: " +
                  r.steps[static_cast<std::size_t>(r.first_bad_step)].note;
    } else {
      r.status = ExecutionStatus::tracked;
      r.message = std::to_string(steps.size()) + " steps within tolerance";
    }
    return r;
  }

 private:
  FlightState comState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    const Eigen::Vector2d c = centerOfMass(model_, data_, q);
    const Eigen::Vector2d v = centerOfMassVelocity(model_, data_, q, qd);
    return FlightState{c.x(), c.y(), v.x(), v.y()};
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

  HybridOptions phaseOptions(double t_end) const {
    HybridOptions h = o_.hybrid;
    h.t_end = t_end;
    h.record_dt = o_.record_dt;
    h.contact_law = ContactLaw::unilateral;
    h.mu = o_.mu;
    // A near-singular leg collapses the step size; stop such a phase in bounded time (a fault).
    h.max_steps = std::min<std::size_t>(h.max_steps, 20000);
    return h;
  }

  void figure(ExecutionResult& r, double t, const Eigen::VectorXd& q, const char* event) {
    StickFigure f;
    f.t = t;
    f.event = event;
    forwardKinematics(model_, data_, q);
    for (int i = 0; i < model_.numLinks(); ++i) {
      const Eigen::Vector2d o = data_.link_origin_W[static_cast<std::size_t>(i)];
      const double phi = data_.link_angle[static_cast<std::size_t>(i)];
      const double len = static_cast<std::size_t>(i) < robot_.link_lengths.size()
                             ? robot_.link_lengths[static_cast<std::size_t>(i)]
                             : 0.0;
      f.links.emplace_back(o, o + len * Eigen::Vector2d(std::cos(phi), std::sin(phi)));
    }
    r.figures.push_back(std::move(f));
  }

  template <class TorqueFn>
  void absorbSamples(ExecutionResult& r, const HybridResult& hr, double t_from, double t_to, ExecutedStep& s, int step,
                     int stance_leg, const TorqueFn& torque) {
    Eigen::VectorXd u(model_.nu());
    bool first_stance_sample = s.min_normal_force == 0.0;
    for (const HybridSample& sm : hr.samples) {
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

  const LoadedModel& robot_;
  const Model& model_;
  Parts parts_;
  const terrain::Terrain& terrain_;
  const SlipParams& p_;
  const ExecutorOptions& o_;
  BipedRunPostures post_;
  std::vector<BipedRunSample>* trace_;
  Eigen::MatrixXd A_;
  Data data_;
};

}  // namespace

std::string bipedRunSupports(const LoadedModel& robot) {
  Parts p;
  return findParts(robot, p);
}

ExecutionResult executeBipedRun(const LoadedModel& robot, const terrain::Terrain& terrain, const SlipParams& slip,
                                const std::vector<Jump>& steps, const ExecutorOptions& options) {
  return executeBipedRun(robot, terrain, slip, steps, options, BipedRunPostures{}, nullptr);
}

ExecutionResult executeBipedRun(const LoadedModel& robot, const terrain::Terrain& terrain, const SlipParams& slip,
                                const std::vector<Jump>& steps, const ExecutorOptions& options,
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

}  // namespace slipstep::dynamics
