#include <slipstep/io/execution_codec.hpp>

#include <slipstep/execution/robots/garofalo5_run.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <slipstep/io/plan_codec.hpp>
#include <cmath>
#include <limits>
#include <numbers>

#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/planner/world.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

using dynamics::ApexState;
using dynamics::FlightState;
using dynamics::Jump;

void agree(double stored, double computed, const std::string& path) {
  const double tol = 1e-9 * std::max(1.0, std::abs(stored));
  if (!(std::abs(stored - computed) <= tol))
    throw FieldError(path, "stored " + std::to_string(stored) + " disagrees with the apex map's " +
                               std::to_string(computed) + " (beyond 1e-9)");
}

Json apexJson(const dynamics::ApexState& a) { return Json{{"x", a.x}, {"y", a.y}, {"vx", a.vx}}; }

}  // namespace

PlanDocument planFromJson(const Json& j) {
  (void)readObject(j, "");
  checkFields(j, "", {"format", "status", "message", "slip", "start", "goal", "planner", "steps", "cost", "stats",
                      "model", "terrain"});
  checkFormat(j, "", kPlanFormat, FormatField::required);
  PlanDocument d;
  d.slip = readSlip(required(j, "slip", ""), "slip", AbsentBound::open);
  if (j.contains("status") && j["status"].is_string()) d.status = j["status"].get<std::string>();
  if (j.contains("terrain")) d.terrain = io::terrainFromJson(j["terrain"], "terrain").spec();
  if (const Json* g = optional(j, "goal")) {
    checkFields(readObject(*g, "goal", "{x}"), "goal", {"x"});
    d.goal_x = numberAt(*g, "x", "goal");
  }
  if (j.contains("planner")) d.planner = readPlannerOptions(j);
  if (const Json* m = optional(j, "model")) {
    if (m->is_string()) {  // plans written before models were named: the file alone
      d.model = PlanModel{"", m->get<std::string>()};
    } else {
      checkFields(readObject(*m, "model", "{name, file}"), "model", {"name", "file"});
      std::string name = stringAt(*m, "name", "model");
      d.model = PlanModel{std::move(name), stringAt(*m, "file", "model")};
    }
  }
  const Json& steps = readArray(required(j, "steps", ""), "steps");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string p = element("steps", i);
    const Json& s = readObject(steps[i], p);
    checkFields(s, p, {"apex", "alpha_td", "foothold", "touchdown", "alpha_to", "l_to", "takeoff", "t_descent",
                       "t_stance", "t_ascent", "next_apex", "actuator", "stance"});
    const dynamics::ApexState apex = readApex(required(s, "apex", p), p + ".apex");
    const double alpha_td = numberAt(s, "alpha_td", p);
    const Json& fh = required(s, "foothold", p);
    const double h = numberAt(fh, "y", p + ".foothold");
    const double alpha_to = numberAt(s, "alpha_to", p);
    const dynamics::Jump jump = dynamics::jumpWithAlphaTo(d.slip, apex, alpha_td, h, alpha_to);
    if (!jump.ok()) throw FieldError(p, "the apex map refuses this step: " + jump.reason);
    agree(numberAt(fh, "x", p + ".foothold"), jump.touchdown.foothold.x, p + ".foothold.x");
    agree(numberAt(s, "l_to", p), jump.l_to, p + ".l_to");
    const Json& td = required(s, "touchdown", p);
    agree(numberAt(td, "x", p + ".touchdown"), jump.touchdown.state.x, p + ".touchdown.x");
    agree(numberAt(td, "y", p + ".touchdown"), jump.touchdown.state.y, p + ".touchdown.y");
    const Json& to = required(s, "takeoff", p);
    agree(numberAt(to, "x", p + ".takeoff"), jump.takeoff.x, p + ".takeoff.x");
    agree(numberAt(to, "y", p + ".takeoff"), jump.takeoff.y, p + ".takeoff.y");
    agree(numberAt(to, "vx", p + ".takeoff"), jump.takeoff.vx, p + ".takeoff.vx");
    agree(numberAt(to, "vy", p + ".takeoff"), jump.takeoff.vy, p + ".takeoff.vy");
    const dynamics::ApexState next = readApex(required(s, "next_apex", p), p + ".next_apex");
    agree(next.x, jump.next_apex.x, p + ".next_apex.x");
    agree(next.y, jump.next_apex.y, p + ".next_apex.y");
    agree(next.vx, jump.next_apex.vx, p + ".next_apex.vx");
    if (!d.steps.empty()) {
      const dynamics::ApexState& prev = d.steps.back().next_apex;
      if (std::abs(prev.x - apex.x) > 1e-9 || std::abs(prev.y - apex.y) > 1e-9 || std::abs(prev.vx - apex.vx) > 1e-9)
        throw FieldError(p + ".apex", "must be the previous step's next_apex");
    }
    d.steps.push_back(jump);
  }
  return d;
}

multibody::Robot modelForPlan(const PlanDocument& plan, const std::string& plan_dir,
                                   const std::optional<std::string>& model_file, const std::string& field,
                                   const std::string& plan_field, std::string* file_out) {
  std::string file;
  if (model_file) {
    file = *model_file;
  } else if (plan.model) {
    std::filesystem::path f = plan.model->file;
    if (f.is_relative() && !plan_dir.empty()) f = std::filesystem::path(plan_dir) / f;
    file = f.lexically_normal().string();
  } else {
    throw FieldError(field, "is required: the plan was made for no robot model (it has no `model`)");
  }
  multibody::Robot robot = [&] {
    try {
      return io::loadModelFile(file);
    } catch (const FieldError& e) {
      if (model_file) throw FieldError(field, e.what());
      throw FieldError(plan_field + "model.file", std::string("the plan's model: ") + e.what() + "; give " + field);
    }
  }();
  const dynamics::SlipSpec want = slipForModel(robot);
  const dynamics::SlipParams& have = plan.slip;
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); };
  const bool template_matches = same(want.g, have.g()) && same(want.mass, have.mass()) &&
                                same(want.k_over_m, have.kOverM()) && same(want.l_k0, have.lK0()) &&
                                same(want.l_act0, have.lAct0());
  char tmpl[400];
  std::snprintf(tmpl, sizeof tmpl,
                "its SLIP template has g %.6g m/s^2, mass %.6g kg, k/m %.6g 1/s^2, l_k0 %.6g m, l_act0 %.6g m; the "
                "plan's slip has g %.6g, mass %.6g, k/m %.6g, l_k0 %.6g, l_act0 %.6g",
                want.g, want.mass, want.k_over_m, want.l_k0, want.l_act0, have.g(), have.mass(), have.kOverM(),
                have.lK0(), have.lAct0());
  const bool named = plan.model && !plan.model->name.empty();
  if (named && plan.model->name != robot.name)
    throw FieldError(field, "the plan was made for '" + plan.model->name + "' but " + file + " is '" + robot.name +
                                "': plan for that model, or leave " + field + " out to use the plan's own");
  if (!template_matches && named)
    throw FieldError(field, file + " is '" + robot.name + "', but not the '" + robot.name +
                                "' the plan was made for (" + tmpl + "): plan again for this file");
  if (!template_matches)
    throw FieldError(field, "the plan was made for no robot model (a bare SLIP), not for '" + robot.name + "' (" +
                                tmpl + "): plan with \"model\" in the request");
  const std::string why = execution::executorSupports(robot);
  if (!why.empty()) throw FieldError(field, why);
  if (file_out) *file_out = file;
  return robot;
}

dynamics::SlipSpec slipForModel(const multibody::Robot& robot) {
  // The executors own the envelope of their plans, with a reason per bound (registry.hpp).
  return execution::planningEnvelope(robot).spec;
}

Json engineJson(const execution::PlantInfo& e) {
  Json parameters = Json::object();
  for (const execution::PlantParameter& p : e.parameters) {
    if (p.values.empty()) parameters[p.name] = p.text;
    else if (p.values.size() == 1) parameters[p.name] = p.values.front();
    else parameters[p.name] = p.values;
  }
  return {{"name", e.engine},
          {"version", e.version},
          {"time_step", e.time_step > 0.0 ? Json(e.time_step) : Json(nullptr)},
          {"parameters", std::move(parameters)}};
}

Json executionToJson(const execution::ExecutionResult& r, const std::string& model_name) {
  Json steps = Json::array();
  for (const execution::ExecutedStep& s : r.steps) {
    const auto& c = s.correction;
    Json torques = Json::array();
    for (const auto& jp : s.torques)
      torques.push_back({{"joint", jp.joint}, {"peak", jp.peak}, {"limit", finiteOrNull(jp.limit)}});
    // A failed step writes null for what it did not reach (ExecutedStep::reached), never zeros.
    using execution::StepReached;
    const auto at = [&](StepReached level, Json value) { return s.reached >= level ? std::move(value) : Json(nullptr); };
    const bool stance_planned = s.reached >= StepReached::touch_down;  // the take-off correction ran
    steps.push_back(
        {{"index", s.index},
         {"reached", std::string(execution::toString(s.reached))},
         {"within_tolerance", at(StepReached::take_off, s.within_tolerance)},
         {"note", s.note},
         {"apex", {{"planned", apexJson(s.apex_planned)}, {"achieved", at(StepReached::apex, apexJson(s.apex_achieved))}}},
         {"foothold",
          {{"planned", {{"x", s.foothold_planned.x}, {"y", s.foothold_planned.y}}},
           {"achieved", at(StepReached::touch_down, {{"x", s.foothold_achieved.x}, {"y", s.foothold_achieved.y}})},
           {"error", at(StepReached::touch_down, s.foothold_error)},
           {"error_rel_l0", at(StepReached::touch_down, s.foothold_error_rel)},
           {"forbidden", at(StepReached::touch_down, s.foothold_forbidden)}}},
         {"alpha_td",
          {{"planned", s.alpha_td_planned},
           {"applied", at(StepReached::apex, finiteOrNull(s.alpha_td_applied))},
           {"achieved", at(StepReached::touch_down, s.alpha_td_achieved)}}},
         {"alpha_to",
          {{"planned", s.alpha_to_planned},
           {"applied", at(StepReached::touch_down, finiteOrNull(s.alpha_to_applied))},
           {"achieved", at(StepReached::take_off, s.alpha_to_achieved)}}},
         {"l_td_achieved", at(StepReached::touch_down, s.l_td_achieved)},
         {"l_to",
          {{"planned", c.l_to_planned},
           {"applied", at(StepReached::touch_down, finiteOrNull(c.l_to_applied))},
           {"achieved", at(StepReached::take_off, s.l_to_achieved)}}},
         {"next_apex",
          {{"planned", apexJson(s.next_apex_planned)},
           {"achieved", at(StepReached::take_off, apexJson(s.next_apex_achieved))},
           {"model_predicted", std::isfinite(s.next_apex_model_predicted.y) ? apexJson(s.next_apex_model_predicted) : Json(nullptr)},
           {"height_error", at(StepReached::take_off, s.apex_height_error)},
           {"height_error_rel", at(StepReached::take_off, s.apex_height_error_rel)},
           {"speed_error", at(StepReached::take_off, s.apex_speed_error)},
           {"speed_error_rel", at(StepReached::take_off, s.apex_speed_error_rel)}}},
         {"corrections",
          {{"touchdown_corrected", at(StepReached::apex, c.touchdown_corrected)},
           {"alpha_td_delta", at(StepReached::apex, finiteOrNull(c.alpha_td_applied - c.alpha_td_planned))},
           {"foothold_uncorrected", finiteOrNull(c.foothold_uncorrected)},
           {"foothold_predicted", finiteOrNull(c.foothold_predicted)},
           {"takeoff_corrected", stance_planned ? Json(c.takeoff_corrected) : Json(nullptr)},
           {"l_to_delta", stance_planned ? finiteOrNull(c.l_to_applied - c.l_to_planned) : Json(nullptr)},
           {"next_apex_uncorrected", stance_planned ? apexJson(c.next_apex_uncorrected) : Json(nullptr)},
           {"next_apex_predicted", stance_planned ? apexJson(c.next_apex_predicted) : Json(nullptr)}}},
         {"t_touchdown", at(StepReached::touch_down, s.t_touchdown)},
         {"t_touchdown_expected", finiteOrNull(s.t_touchdown_expected)},
         {"t_takeoff", at(StepReached::take_off, s.t_takeoff)},
         {"t_takeoff_expected", finiteOrNull(s.t_takeoff_expected)},
         {"flight_lift", finiteOrNull(s.flight_lift)},
         {"pivot_shift", at(StepReached::touch_down, s.pivot_shift)},
         {"stance_extension", at(StepReached::touch_down, s.stance_extension)},
         {"swing_lift", at(StepReached::touch_down, s.swing_lift)},
         {"impact_energy", at(StepReached::touch_down, s.impact_energy)},
         {"early_liftoff", at(StepReached::take_off, s.early_liftoff)},
         {"torques", torques},
         {"min_normal_force", at(StepReached::touch_down, s.min_normal_force)},
         {"peak_friction_use", at(StepReached::touch_down, s.peak_friction_use)},
         {"zmp_margin", finiteOrNull(s.zmp_margin)},
         {"commands", std::isfinite(s.step_length_command)
                          ? Json{{"step_length", s.step_length_command},
                                 {"step_height", finiteOrNull(s.step_height_command)},
                                 {"speed", finiteOrNull(s.speed_command)},
                                 {"gait_cost", finiteOrNull(s.gait_cost)}}
                          : Json(nullptr)},
         {"max_stance_leg_error", at(StepReached::touch_down, s.max_stance_error)}});
  }
  Json fault = nullptr;
  if (r.status == execution::ExecutionStatus::failed)
    fault = {{"reason", std::string(toString(r.fault))}, {"t", finiteOrNull(r.fault_time)}};
  Json doc = {{"format", kExecutionFormat},
          {"status", std::string(toString(r.status))},
          {"message", r.message},
          {"model", model_name},
          {"executor", r.executor},
          {"relaxation", r.relaxation.empty() ? Json(nullptr) : Json(r.relaxation)},
          {"engine", engineJson(r.engine)},
          {"first_bad_step", r.first_bad_step >= 0 ? Json(r.first_bad_step) : Json(nullptr)},
          {"fault", fault},
          {"steps", std::move(steps)},
          {"totals",
           {{"steps", r.steps.size()},
            {"duration", r.duration},
            {"max_foothold_error_rel_l0", r.max_foothold_error_rel},
            {"max_apex_height_error_rel", r.max_apex_height_error_rel},
            {"max_apex_speed_error_rel", r.max_apex_speed_error_rel},
            {"energy_lost", r.energy_lost},
            {"min_zmp_margin", finiteOrNull(r.min_zmp_margin)},
            {"gaits_optimised", r.gaits_optimised}}}};
  // Closed loop only (ExecutorOptions::replan): every replan, before the flight of its step.
  if (!r.replans.empty()) {
    Json replans = Json::array();
    for (const execution::ReplanRecord& p : r.replans)
      replans.push_back({{"step", p.step}, {"apex", toJson(p.apex)}, {"replaced", p.replaced}, {"steps", p.steps},
                         {"foothold_shift", p.foothold_shift}});
    doc["replans"] = std::move(replans);
  }
  return doc;
}

}  // namespace slipstep::io

namespace slipstep::io {

std::vector<std::string> trajectoryColumns(const multibody::Model& m) {
  std::vector<std::string> names(static_cast<std::size_t>(m.nv()));
  if (m.floatingBase()) {
    names[0] = "base_x";
    names[1] = "base_y";
  }
  for (int i = 0; i < m.numLinks(); ++i)
    names[static_cast<std::size_t>(m.jointDof(i))] = i == 0 && m.floatingBase() ? "base_theta" : m.link(i).name;
  std::vector<std::string> cols{"t", "step", "phase"};
  for (const std::string& n : names) cols.push_back("q." + n);
  for (const std::string& n : names) cols.push_back("qd." + n);
  for (int dof : m.actuatedDofs()) cols.push_back("u." + names[static_cast<std::size_t>(dof)]);
  for (int c = 0; c < m.numContacts(); ++c)
    for (const char* part : {".x", ".y", ".moment"}) cols.push_back("f." + m.contact(c).name + part);
  for (const char* part : {"com.x", "com.y", "com.vx", "com.vy"}) cols.emplace_back(part);
  return cols;
}

namespace {

// One sample's numbers after t, step and phase, in trajectoryColumns' order.
std::vector<double> trajectoryNumbers(const execution::TrajectorySample& s, const multibody::Model& m) {
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(3 * m.nv() + 3 * m.numContacts() + 4));
  for (int k = 0; k < m.nv(); ++k) v.push_back(s.q[k]);
  for (int k = 0; k < m.nv(); ++k) v.push_back(s.qd[k]);
  for (int k = 0; k < m.nu(); ++k) v.push_back(s.u[k]);
  for (int c = 0; c < m.numContacts(); ++c) {
    const auto f = std::find_if(s.forces.begin(), s.forces.end(), [c](const multibody::ContactForce& x) { return x.contact == c; });
    v.push_back(f == s.forces.end() ? 0.0 : f->force_W.x());
    v.push_back(f == s.forces.end() ? 0.0 : f->force_W.y());
    v.push_back(f == s.forces.end() ? 0.0 : f->moment);
  }
  v.insert(v.end(), {s.com.x(), s.com.y(), s.com_velocity.x(), s.com_velocity.y()});
  return v;
}

}  // namespace

std::string trajectoryToCsv(const execution::ExecutionResult& r, const multibody::Model& m) {
  std::string out;
  const std::vector<std::string> cols = trajectoryColumns(m);
  for (std::size_t k = 0; k < cols.size(); ++k) out += (k ? "," : "") + cols[k];
  out += "\n";
  char buf[32];
  for (const execution::TrajectorySample& s : r.trajectory) {
    std::snprintf(buf, sizeof buf, "%.17g", s.t);
    out += buf;
    out += "," + std::to_string(s.step) + "," + std::string(execution::toString(s.phase));
    for (double x : trajectoryNumbers(s, m)) {
      std::snprintf(buf, sizeof buf, ",%.17g", x);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

Json trajectoryToJson(const execution::ExecutionResult& r, const multibody::Model& m, double dt) {
  Json rows = Json::array();
  for (const execution::TrajectorySample& s : r.trajectory) {
    Json row = Json::array({s.t, s.step, std::string(execution::toString(s.phase))});
    for (double x : trajectoryNumbers(s, m)) row.push_back(finiteOrNull(x));
    rows.push_back(std::move(row));
  }
  return {{"format", "slipstep.trajectory/1"}, {"model", m.name()}, {"dt", dt},
          {"columns", trajectoryColumns(m)}, {"rows", std::move(rows)}};
}

}  // namespace slipstep::io

namespace slipstep::io {

std::vector<SlipSample> planTrajectory(const std::vector<dynamics::Jump>& steps, double g, double dt) {
  std::vector<SlipSample> out;
  if (!(dt > 0.0) || steps.empty()) return out;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double t0 = 0.0;  // the step's apex time
  std::size_t k = 0;
  auto flight = [&](SlipSample& s, const dynamics::FlightState& from, double tau, double l, double alpha) {
    s.x = from.x + from.vx * tau;
    s.y = from.y + from.vy * tau - 0.5 * g * tau * tau;
    s.vx = from.vx;
    s.vy = from.vy - g * tau;
    s.leg_length = l;
    s.leg_angle = alpha;
    s.foot_x = s.x + l * std::cos(alpha);
    s.foot_y = s.y - l * std::sin(alpha);
    s.actuator = kNaN;
  };
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const dynamics::Jump& j = steps[i];
    const double t_td = t0 + j.t_descent, t_to = t_td + j.t_stance, t_end = t_to + j.t_ascent;
    const bool last = i + 1 == steps.size();
    for (;; ++k) {
      const double t = static_cast<double>(k) * dt;
      if (t > t_end + 1e-12 || (!last && t >= t_end - 1e-12)) break;
      SlipSample s;
      s.t = t;
      s.step = static_cast<int>(i);
      if (t < t_td) {
        s.phase = "descent";
        flight(s, dynamics::FlightState{j.apex.x, j.apex.y, j.apex.vx, 0.0}, t - t0, j.touchdown.polar.l, j.alpha_td);
      } else if (t <= t_to && j.stance) {
        s.phase = "stance";
        const double alpha = j.stance->alphaAt(t - t_td);
        const dynamics::PolarState p = j.stance->stateAt(alpha);
        const double ca = std::cos(alpha), sa = std::sin(alpha);
        s.foot_x = j.touchdown.foothold.x;
        s.foot_y = j.touchdown.foothold.y;
        s.x = s.foot_x - p.l * ca;
        s.y = s.foot_y + p.l * sa;
        s.vx = -p.ldot * ca + p.l * sa * p.alphadot;
        s.vy = p.ldot * sa + p.l * ca * p.alphadot;
        s.leg_length = p.l;
        s.leg_angle = alpha;
        s.actuator = j.stance->actuator(alpha);
      } else {
        s.phase = "ascent";
        flight(s, j.takeoff, t - t_to, j.l_to, j.alpha_to);
      }
      out.push_back(s);
    }
    t0 = t_end;
  }
  // The last step's next apex closes the path.
  const dynamics::Jump& j = steps.back();
  if (out.empty() || out.back().t < t0 - 1e-12) {
    SlipSample s;
    s.t = t0;
    s.step = static_cast<int>(steps.size() - 1);
    s.phase = "ascent";
    flight(s, j.takeoff, j.t_ascent, j.l_to, j.alpha_to);
    out.push_back(s);
  }
  return out;
}

namespace {
constexpr const char* kSlipColumns[] = {"t",      "step",   "phase",      "com.x",     "com.y",  "com.vx",
                                        "com.vy", "leg.length", "leg.angle", "foot.x", "foot.y", "actuator"};
std::vector<double> slipNumbers(const SlipSample& s) {
  return {s.x, s.y, s.vx, s.vy, s.leg_length, s.leg_angle, s.foot_x, s.foot_y, s.actuator};
}
}  // namespace

std::string planTrajectoryToCsv(const std::vector<SlipSample>& samples) {
  std::string out;
  for (std::size_t k = 0; k < std::size(kSlipColumns); ++k) out += std::string(k ? "," : "") + kSlipColumns[k];
  out += "\n";
  char buf[32];
  for (const SlipSample& s : samples) {
    std::snprintf(buf, sizeof buf, "%.17g", s.t);
    out += buf;
    out += "," + std::to_string(s.step) + "," + s.phase;
    for (double x : slipNumbers(s)) {
      if (std::isfinite(x)) std::snprintf(buf, sizeof buf, ",%.17g", x);
      else std::snprintf(buf, sizeof buf, ",nan");
      out += buf;
    }
    out += "\n";
  }
  return out;
}

Json planTrajectoryToJson(const std::vector<SlipSample>& samples, double dt) {
  Json rows = Json::array();
  for (const SlipSample& s : samples) {
    Json row = Json::array({s.t, s.step, std::string(s.phase)});
    for (double x : slipNumbers(s)) row.push_back(finiteOrNull(x));
    rows.push_back(std::move(row));
  }
  Json cols = Json::array();
  for (const char* c : kSlipColumns) cols.push_back(c);
  return {{"format", "slipstep.plan_trajectory/1"}, {"dt", dt}, {"columns", std::move(cols)}, {"rows", std::move(rows)}};
}

}  // namespace slipstep::io
