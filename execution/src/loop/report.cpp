#include "loop/report.hpp"

#include <slipstep/common/format.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace slipstep::execution {

ExecutionResult& failExecution(ExecutionResult& r, multibody::FaultReason reason, double t, const std::string& why) {
  r.status = ExecutionStatus::failed;
  r.fault = reason;
  r.fault_time = t;
  r.duration = t;
  r.message = why + " (t = " + common::formatNumber(t, 6) + " s)";
  for (const ExecutedStep& s : r.steps) {
    r.max_foothold_error_rel = std::max(r.max_foothold_error_rel, s.foothold_error_rel);
    if (s.t_takeoff > 0.0) {
      r.max_apex_height_error_rel = std::max(r.max_apex_height_error_rel, s.apex_height_error_rel);
      r.max_apex_speed_error_rel = std::max(r.max_apex_speed_error_rel, s.apex_speed_error_rel);
    }
    if (std::isfinite(s.zmp_margin))
      r.min_zmp_margin = std::isfinite(r.min_zmp_margin) ? std::min(r.min_zmp_margin, s.zmp_margin) : s.zmp_margin;
  }
  return r;
}

void judgeStep(ExecutionResult& r, ExecutedStep& s, const ExecutionTolerance& tol, std::string_view forbidden_detail) {
  std::string note;
  if (s.foothold_forbidden)
    note += "foothold x = " + common::formatNumber(s.foothold_achieved.x, 6) + " m is forbidden" + std::string(forbidden_detail) + "; ";
  if (s.foothold_error_rel > tol.foothold)
    note += "foothold off by " + common::formatNumber(s.foothold_error, 3) + " m (" + common::formatNumber(100 * s.foothold_error_rel, 3) + "% of l0); ";
  if (s.apex_height_error_rel > tol.apex_height)
    note += "apex height off by " + common::formatNumber(s.apex_height_error, 3) + " m (" + common::formatNumber(100 * s.apex_height_error_rel, 3) + "%); ";
  if (s.apex_speed_error_rel > tol.apex_speed)
    note += "apex speed off by " + common::formatNumber(s.apex_speed_error, 3) + " m/s (" + common::formatNumber(100 * s.apex_speed_error_rel, 3) + "%); ";
  for (const JointTorquePeak& jp : s.torques)
    if (jp.peak > jp.limit) note += "torque of " + jp.joint + " " + common::formatNumber(jp.peak) + " N m over its limit; ";
  if (std::isfinite(s.zmp_margin) && s.zmp_margin < 0.0)
    note += "ZMP " + common::formatNumber(-s.zmp_margin, 3) + " m outside the real sole; ";
  if (!note.empty()) {
    note.resize(note.size() - 2);
    s.within_tolerance = false;
    s.note = note;
    if (r.first_bad_step < 0) r.first_bad_step = s.index;
  }
  r.max_foothold_error_rel = std::max(r.max_foothold_error_rel, s.foothold_error_rel);
  r.max_apex_height_error_rel = std::max(r.max_apex_height_error_rel, s.apex_height_error_rel);
  r.max_apex_speed_error_rel = std::max(r.max_apex_speed_error_rel, s.apex_speed_error_rel);
  if (std::isfinite(s.zmp_margin))
    r.min_zmp_margin = std::isfinite(r.min_zmp_margin) ? std::min(r.min_zmp_margin, s.zmp_margin) : s.zmp_margin;
}

Eigen::Vector2d terrainNormal(const terrain::Terrain& terrain, double x) {
  const double dx = 1e-4;
  const double slope = (terrain.groundHeight(x + dx) - terrain.groundHeight(x - dx)) / (2 * dx);
  if (!std::isfinite(slope) || std::abs(slope) > 10.0) return Eigen::Vector2d::UnitY();
  return Eigen::Vector2d(-slope, 1.0).normalized();
}

void accountContactForces(const terrain::Terrain& terrain, const std::vector<multibody::ContactForce>& forces, ExecutedStep& s,
                          bool& first) {
  for (const multibody::ContactForce& f : forces) {
    const Eigen::Vector2d n = terrainNormal(terrain, f.reference_W.x());
    const double fn = f.force_W.dot(n);
    const double ft = std::abs(f.force_W.x() * n.y() - f.force_W.y() * n.x());
    if (first || fn < s.min_normal_force) s.min_normal_force = fn;
    first = false;
    if (fn > 1e-9) s.peak_friction_use = std::max(s.peak_friction_use, ft / fn);
  }
}

void finishExecution(ExecutionResult& r, double duration) {
  r.duration = duration;
  if (r.first_bad_step >= 0) {
    r.status = ExecutionStatus::degraded;
    r.message = "step " + std::to_string(r.first_bad_step) + " out of tolerance: " +
                r.steps[static_cast<std::size_t>(r.first_bad_step)].note;
  } else {
    r.status = ExecutionStatus::tracked;
    r.message = std::to_string(r.steps.size()) + " steps within tolerance";
  }
}

ExecutedStep beginStep(const multibody::Model& model, int index, const dynamics::Jump& planned) {
  ExecutedStep s;
  s.index = index;
  s.apex_planned = planned.apex;
  s.foothold_planned = planned.touchdown.foothold;
  s.alpha_td_planned = planned.alpha_td;
  s.alpha_to_planned = planned.alpha_to;
  s.next_apex_planned = planned.next_apex;
  s.correction.alpha_td_planned = planned.alpha_td;
  s.correction.alpha_to_planned = planned.alpha_to;
  s.correction.l_to_planned = planned.l_to;
  // What a controller applies is NaN until it says (the report writes null for it).
  constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  s.alpha_td_applied = s.alpha_to_applied = kUnset;
  s.correction.alpha_td_applied = s.correction.alpha_to_applied = s.correction.l_to_applied = kUnset;
  s.correction.foothold_planned = planned.touchdown.foothold.x;
  s.correction.next_apex_planned = planned.next_apex;
  s.correction.foothold_uncorrected = std::numeric_limits<double>::quiet_NaN();
  s.correction.foothold_predicted = std::numeric_limits<double>::quiet_NaN();
  for (const int dof : model.actuatedDofs()) {
    for (int li = 0; li < model.numLinks(); ++li) {
      if (model.jointDof(li) != dof) continue;
      const multibody::LinkSpec& l = model.link(li);
      JointTorquePeak jp;
      jp.joint = l.name;
      jp.limit = std::max(std::abs(l.tau_min), std::abs(l.tau_max));
      s.torques.push_back(jp);
      break;
    }
  }
  return s;
}

dynamics::FlightState comFlightState(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const Eigen::Vector2d c = centerOfMass(model, data, q);
  const Eigen::Vector2d v = centerOfMassVelocity(model, data, q, qd);
  return dynamics::FlightState{c.x(), c.y(), v.x(), v.y()};
}

multibody::HybridOptions phaseOptionsFor(const ExecutorOptions& options, double t_end) {
  multibody::HybridOptions h = options.hybrid;
  h.t_end = t_end;
  h.record_dt = options.record_dt;
  h.contact_law = multibody::ContactLaw::unilateral;
  h.mu = options.mu;
  return h;
}

StickFigure stickFigure(const multibody::Robot& robot, const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q, double t,
                        const char* event) {
  StickFigure f;
  f.t = t;
  f.event = event;
  f.links = multibody::figureSegments(robot, model, data, q).links;
  return f;
}

}  // namespace slipstep::execution
