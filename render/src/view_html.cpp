#include <slipstep/render/view_html.hpp>

#include "view_assets.hpp"

#include <slipstep/common/field_error.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/planner/world.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::render {

using io::Json;
using common::FieldError;

namespace {

Json pointJson(double x, double y) { return Json::array({x, y}); }

// ---- the terrain and the plan -------------------------------------------------------------------

Json terrainJson(const planner::World& world) {
  const terrain::Terrain& t = world.terrain();
  Json profile = Json::array();
  for (const terrain::Point& p : t.profile()) profile.push_back(pointJson(p.x, p.y));
  Json allowed = Json::array();
  for (const terrain::Interval& a : world.segmentation().allowed) allowed.push_back(Json::array({a.from, a.to}));
  Json forbidden = Json::array();
  for (const terrain::ForbiddenStretch& f : world.segmentation().forbidden)
    forbidden.push_back({{"from", f.from}, {"to", f.to}, {"reason", std::string(terrain::toString(f.reason))}});
  Json obstacles = Json::array();
  for (const terrain::Polygon& poly : t.obstacles()) {
    Json pts = Json::array();
    for (const terrain::Point& p : poly) pts.push_back(pointJson(p.x, p.y));
    obstacles.push_back(std::move(pts));
  }
  Json labels = Json::array();
  for (const terrain::ForbiddenInterval& fi : t.forbidden())
    if (!fi.label.empty()) labels.push_back({{"from", fi.from}, {"to", fi.to}, {"label", fi.label}});
  return {{"name", t.name()}, {"profile", std::move(profile)}, {"allowed", std::move(allowed)},
          {"forbidden", std::move(forbidden)}, {"obstacles", std::move(obstacles)}, {"labels", std::move(labels)}};
}

Json apexJson(const dynamics::ApexState& a) { return Json::array({a.x, a.y, a.vx}); }

Json planJson(const io::PlanDocument& plan, const std::vector<io::SlipSample>& path) {
  Json steps = Json::array();
  for (const dynamics::Jump& j : plan.steps)
    steps.push_back({{"apex", apexJson(j.apex)},
                     {"foothold", pointJson(j.touchdown.foothold.x, j.touchdown.foothold.y)},
                     {"next_apex", apexJson(j.next_apex)},
                     {"alpha_td", j.alpha_td},
                     {"alpha_to", j.alpha_to},
                     {"l_to", j.l_to},
                     {"t_stance", j.t_stance}});
  Json com = Json::array();
  for (const io::SlipSample& s : path) com.push_back(pointJson(s.x, s.y));
  return {{"status", plan.status}, {"steps", std::move(steps)}, {"com", std::move(com)}};
}

// ---- frames -------------------------------------------------------------------------------------

// Every k-th of n rows (and the last), so that at most kMaxViewFrames remain.
std::vector<std::size_t> keptRows(std::size_t n) {
  std::vector<std::size_t> rows;
  const std::size_t every = n <= kMaxViewFrames ? 1 : (n + kMaxViewFrames - 2) / (kMaxViewFrames - 1);
  for (std::size_t i = 0; i < n; i += every) rows.push_back(i);
  if (n > 0 && rows.back() != n - 1) rows.push_back(n - 1);
  return rows;
}

// A plan's frames: the SLIP as one leg, foot to CoM (no soles: `soles` is empty, not a list
// per frame).
Json slipFrames(const std::vector<io::SlipSample>& path) {
  Json t = Json::array(), step = Json::array(), phase = Json::array(), com = Json::array(), links = Json::array();
  for (std::size_t i : keptRows(path.size())) {
    const io::SlipSample& s = path[i];
    t.push_back(s.t);
    step.push_back(s.step);
    phase.push_back(s.phase);
    com.push_back(pointJson(s.x, s.y));
    links.push_back(Json::array({Json::array({s.foot_x, s.foot_y, s.x, s.y})}));
  }
  return {{"t", std::move(t)}, {"step", std::move(step)}, {"phase", std::move(phase)}, {"com", std::move(com)},
          {"links", std::move(links)}, {"soles", Json::array()}};
}

// "left", "right" or "body" from a link's name (the biped's thigh_l, shank_r).
std::string linkRole(const std::string& name) {
  auto ends = [&](std::string_view s) { return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0; };
  if (ends("_l") || ends("_left")) return "left";
  if (ends("_r") || ends("_right")) return "right";
  return "body";
}

Json robotJson(const multibody::Robot& robot) {
  Json links = Json::array();
  for (int i = 0; i < robot.model.numLinks(); ++i) {
    const std::string& n = robot.model.link(i).name;
    links.push_back({{"name", n}, {"role", linkRole(n)}});
  }
  return {{"name", robot.name}, {"links", std::move(links)}};
}

Json segmentJson(const multibody::Segment& s) { return Json::array({s.first.x(), s.first.y(), s.second.x(), s.second.y()}); }

int columnOf(const std::vector<std::string>& cols, std::string_view name, const std::string& path) {
  const auto it = std::find(cols.begin(), cols.end(), name);
  if (it == cols.end()) throw FieldError(path, "has no column '" + std::string(name) + "'");
  return static_cast<int>(it - cols.begin());
}

// An execution's frames: the robot at each (kept) row of its trajectory.
Json robotFrames(const Json& traj, const multibody::Robot& robot, const std::string& report_model) {
  const std::string p = "trajectory";
  (void)io::readObject(traj, p);
  io::checkFields(traj, p, {"format", "model", "dt", "columns", "rows"});
  io::checkFormat(traj, p, "slipstep.trajectory/1", io::FormatField::required);
  const std::string model = io::stringAt(traj, "model", p);
  if (model != report_model)
    throw FieldError(p + ".model", "is '" + model + "' but the report is of '" + report_model + "': not this execution's motion");
  std::vector<std::string> cols;
  const Json& jc = io::readArray(io::required(traj, "columns", p), p + ".columns", "of column names");
  for (std::size_t k = 0; k < jc.size(); ++k) cols.push_back(io::readString(jc[k], io::element(p + ".columns", k)));
  const std::vector<std::string> expected = io::trajectoryColumns(robot.model);
  if (cols != expected)
    throw FieldError(p + ".columns", "are not the columns of model '" + robot.name + "' (" + std::to_string(expected.size()) +
                                         " columns from t to com.vy, as `execute --trajectory` writes them)");
  const int c_step = columnOf(cols, "step", p + ".columns"), c_phase = columnOf(cols, "phase", p + ".columns");
  const int c_q = 3;  // t, step, phase, then q in the model's coordinate order (trajectoryColumns)
  const int c_cx = columnOf(cols, "com.x", p + ".columns"), c_cy = columnOf(cols, "com.y", p + ".columns");
  const Json& rows = io::readArray(io::required(traj, "rows", p), p + ".rows", "of rows");
  if (rows.empty()) throw FieldError(p + ".rows", "is empty: no motion to draw");
  const int nq = robot.model.nv();
  multibody::Data data(robot.model);
  Eigen::VectorXd q(nq);
  Json t = Json::array(), step = Json::array(), phase = Json::array(), com = Json::array(), links = Json::array(),
       soles = Json::array();
  double t_prev = -1.0;
  const std::vector<std::size_t> kept = keptRows(rows.size());
  std::size_t next_kept = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string rp = io::element(p + ".rows", i);
    const Json& row = io::readArray(rows[i], rp);
    if (row.size() != cols.size())
      throw FieldError(rp, "has " + std::to_string(row.size()) + " values for " + std::to_string(cols.size()) + " columns");
    const double ti = io::readFinite(row[0], io::element(rp, 0));
    if (!(ti > t_prev)) throw FieldError(io::element(rp, 0), "must be later than the row before (times increase)");
    t_prev = ti;
    if (next_kept >= kept.size() || kept[next_kept] != i) continue;  // checked, not drawn
    ++next_kept;
    for (int k = 0; k < nq; ++k) q[k] = io::readFinite(row[static_cast<std::size_t>(c_q + k)], io::element(rp, static_cast<std::size_t>(c_q + k)));
    const multibody::FigureSegments f = multibody::figureSegments(robot, robot.model, data, q);
    Json lj = Json::array(), sj = Json::array();
    for (const auto& s : f.links) lj.push_back(segmentJson(s));
    for (const auto& s : f.soles) sj.push_back(segmentJson(s));
    t.push_back(ti);
    step.push_back(io::readInteger(row[static_cast<std::size_t>(c_step)], io::element(rp, static_cast<std::size_t>(c_step)), 0, 1000000));
    phase.push_back(io::readString(row[static_cast<std::size_t>(c_phase)], io::element(rp, static_cast<std::size_t>(c_phase))));
    com.push_back(pointJson(io::readFinite(row[static_cast<std::size_t>(c_cx)], io::element(rp, static_cast<std::size_t>(c_cx))),
                            io::readFinite(row[static_cast<std::size_t>(c_cy)], io::element(rp, static_cast<std::size_t>(c_cy)))));
    links.push_back(std::move(lj));
    soles.push_back(std::move(sj));
  }
  return {{"t", std::move(t)}, {"step", std::move(step)}, {"phase", std::move(phase)}, {"com", std::move(com)},
          {"links", std::move(links)}, {"soles", std::move(soles)}, {"rows", rows.size()}};
}

// ---- the report ---------------------------------------------------------------------------------

// The number at the dotted \p key below \p obj (at \p path): "foothold.planned.x".
double numberBelow(const Json& obj, std::string_view key, const std::string& path) {
  const Json* v = &obj;
  std::string at = path;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = key.find('.', from);
    const std::string_view part = key.substr(from, dot == std::string_view::npos ? std::string_view::npos : dot - from);
    (void)io::readObject(*v, at);
    v = &io::required(*v, part, at);
    at = io::sub(at, part);
    if (dot == std::string_view::npos) break;
    from = dot + 1;
  }
  return io::readFinite(*v, at);
}

Json reportJson(const Json& rep, const io::PlanDocument& plan, double l0) {
  const std::string p = "report";
  (void)io::readObject(rep, p);
  io::checkFormat(rep, p, io::kExecutionFormat, io::FormatField::required);
  io::checkFields(rep, p, {"format", "status", "message", "model", "executor", "relaxation", "engine", "first_bad_step", "fault",
                           "steps", "totals", "replans", "trajectory"});
  const std::string model = io::stringAt(rep, "model", p);
  if (plan.model && plan.model->name != model)
    throw FieldError(p + ".model", "is '" + model + "' but the plan was made for '" + plan.model->name + "'");
  const Json& steps = io::readArray(io::required(rep, "steps", p), p + ".steps", "of executed steps");
  if (steps.size() > plan.steps.size())
    throw FieldError(p + ".steps", "has " + std::to_string(steps.size()) + " steps; the plan has " +
                                       std::to_string(plan.steps.size()) + ": not a report of this plan");
  // A closed-loop run (--replan) plans anew from its first replan on: its steps' planned
  // footholds are the new plans', not this plan's.
  std::size_t first_replan = steps.size();
  if (const Json* rp = io::optional(rep, "replans")) {
    const Json& arr = io::readArray(*rp, p + ".replans");
    for (std::size_t k = 0; k < arr.size(); ++k) {
      const std::string kp = io::element(p + ".replans", k);
      (void)io::readObject(arr[k], kp);
      first_replan = std::min(first_replan, static_cast<std::size_t>(io::readInteger(io::required(arr[k], "step", kp),
                                                                                      io::sub(kp, "step"), 0, 1000000)));
    }
  }
  Json out = Json::array();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string sp = io::element(p + ".steps", i);
    const Json& s = io::readObject(steps[i], sp);
    const double fx = numberBelow(s, "foothold.planned.x", sp);
    if (i < first_replan && std::abs(fx - plan.steps[i].touchdown.foothold.x) > 1e-9)
      throw FieldError(sp + ".foothold.planned.x", "is " + std::to_string(fx) + " m but the plan's step " + std::to_string(i) +
                                                       " lands at " + std::to_string(plan.steps[i].touchdown.foothold.x) +
                                                       " m: not a report of this plan");
    // The step's worst torque against its limit (by ratio where a limit exists).
    Json torque = nullptr;
    double best = -1.0;
    if (const Json* tq = io::optional(s, "torques")) {
      const Json& arr = io::readArray(*tq, sp + ".torques");
      for (std::size_t k = 0; k < arr.size(); ++k) {
        const std::string tp = io::element(sp + ".torques", k);
        const double peak = io::numberAt(arr[k], "peak", tp);
        const Json& lim = io::required(arr[k], "limit", tp);
        const double limit = lim.is_null() ? NAN : io::readPositive(lim, io::sub(tp, "limit"), "N m");
        const double key = std::isfinite(limit) ? 1e6 + peak / limit : peak;  // limited joints first
        if (key > best) {
          best = key;
          torque = {{"joint", io::stringAt(arr[k], "joint", tp)}, {"peak", peak}, {"limit", io::finiteOrNull(limit)},
                    {"ratio", io::finiteOrNull(peak / limit)}};
        }
      }
    }
    // How far the step got: the report's `reached` (null is written for what a failed step did
    // not reach); a report written before that field existed has zeros there instead (t_touchdown
    // 0, the next apex at the origin), read the same way.
    bool touched_down = false, took_off = false;
    if (io::optional(s, "reached")) {
      const std::string r = io::stringAt(s, "reached", sp);
      if (r != "start" && r != "apex" && r != "touch_down" && r != "take_off")
        throw FieldError(sp + ".reached", "must be one of start, apex, touch_down, take_off (is '" + r + "')");
      touched_down = r == "touch_down" || r == "take_off";
      took_off = r == "take_off";
    } else {
      touched_down = numberBelow(s, "t_touchdown", sp) > 0.0;
      took_off = touched_down && numberBelow(s, "t_takeoff", sp) > 0.0 && numberBelow(s, "next_apex.achieved.y", sp) != 0.0;
    }
    const bool reached_apex = took_off;
    const auto unless = [](bool reached, auto&& make) { return reached ? Json(make()) : Json(nullptr); };
    out.push_back({{"index", i},
                   {"within_tolerance", unless(took_off, [&] { return io::boolAt(s, "within_tolerance", sp, true); })},
                   {"note", io::optional(s, "note") ? io::stringAt(s, "note", sp) : std::string()},
                   {"foothold_planned", pointJson(fx, numberBelow(s, "foothold.planned.y", sp))},
                   {"foothold_achieved", unless(touched_down, [&] {
                      return pointJson(numberBelow(s, "foothold.achieved.x", sp), numberBelow(s, "foothold.achieved.y", sp));
                    })},
                   {"foothold_error_rel_l0", unless(touched_down, [&] { return numberBelow(s, "foothold.error", sp) / l0; })},
                   {"forbidden", touched_down && io::boolAt(io::objectAt(s, "foothold", sp), "forbidden", sp + ".foothold", false)},
                   {"apex_planned", pointJson(numberBelow(s, "next_apex.planned.x", sp), numberBelow(s, "next_apex.planned.y", sp))},
                   {"apex_achieved", unless(reached_apex, [&] {
                      return pointJson(numberBelow(s, "next_apex.achieved.x", sp), numberBelow(s, "next_apex.achieved.y", sp));
                    })},
                   {"height_error_rel", unless(reached_apex, [&] { return numberBelow(s, "next_apex.height_error_rel", sp); })},
                   {"speed_error_rel", unless(reached_apex, [&] { return numberBelow(s, "next_apex.speed_error_rel", sp); })},
                   {"t_touchdown", unless(touched_down, [&] { return numberBelow(s, "t_touchdown", sp); })},
                   {"t_takeoff", unless(took_off, [&] { return numberBelow(s, "t_takeoff", sp); })},
                   {"torque", std::move(torque)}});
  }
  const Json& fb = io::required(rep, "first_bad_step", p);
  const Json* engine = io::optional(rep, "engine");
  const execution::ExecutionTolerance tol;  // the executors' (the CLI and the service do not change it)
  return {{"status", io::stringAt(rep, "status", p)},
          {"message", io::stringAt(rep, "message", p)},
          {"model", model},
          {"engine", engine && engine->is_object() && engine->contains("name") ? (*engine)["name"] : Json(nullptr)},
          {"first_bad_step", fb.is_null() ? Json(nullptr) : Json(io::readInteger(fb, p + ".first_bad_step", 0, 1000000))},
          {"fault", io::optional(rep, "fault") ? rep["fault"] : Json(nullptr)},
          {"tolerance", {{"foothold_rel_l0", tol.foothold}, {"apex_height_rel", tol.apex_height}, {"apex_speed_rel", tol.apex_speed}}},
          {"steps", std::move(out)}};
}

}  // namespace

Json viewData(const ViewSources& in) {
  const planner::World world(in.terrain, in.plan.slip.spec(), 0.1);
  const double l0 = in.plan.slip.l0();
  const std::vector<io::SlipSample> path = io::planTrajectory(in.plan.steps, in.plan.slip.g(), 1.0 / in.plan_rate);
  Json d = {{"format", kViewFormat},
            {"kind", in.report ? "execution" : "plan"},
            {"title", in.title},
            {"terrain", terrainJson(world)},
            {"slip", {{"l0", l0}, {"g", in.plan.slip.g()}}},
            {"plan", planJson(in.plan, path)}};
  if (!in.report) {
    d["robot"] = nullptr;
    d["execution"] = nullptr;
    d["frames"] = slipFrames(path);
    if (in.title.empty())
      d["title"] = std::to_string(in.plan.steps.size()) + "-step plan (" + in.plan.status + ") on " + world.terrain().name();
    return d;
  }
  if (!in.robot) throw FieldError("model", "an execution is drawn on its robot: the plan names no model; give --model");
  Json ex = reportJson(*in.report, in.plan, l0);
  const Json* traj = in.trajectory ? &*in.trajectory : io::optional(*in.report, "trajectory");
  if (!traj)
    throw FieldError("trajectory", "an execution is animated from its trajectory: the report has none; give the file "
                                   "`execute --trajectory FILE.json` wrote");
  d["frames"] = robotFrames(*traj, *in.robot, ex["model"].get<std::string>());
  d["robot"] = robotJson(*in.robot);
  if (in.title.empty())
    d["title"] = "execution of a " + std::to_string(in.plan.steps.size()) + "-step plan on " + in.robot->name + ": " +
                 ex["status"].get<std::string>();
  d["execution"] = std::move(ex);
  return d;
}

std::string viewHtml(const Json& data) {
  std::string json = data.dump();
  // "</script>" (or "<!--") inside a string would end the element: write every '<' as \u003c,
  // which JSON reads back as '<'.
  std::string safe;
  safe.reserve(json.size() + 64);
  for (char c : json) {
    if (c == '<') safe += "\\u003c";
    else safe += c;
  }
  std::string title = data.value("title", std::string("slipstep view"));
  std::string esc;
  for (char c : title) {
    switch (c) {
      case '<': esc += "&lt;"; break;
      case '>': esc += "&gt;"; break;
      case '&': esc += "&amp;"; break;
      default: esc += c;
    }
  }
  std::string html;
  html.reserve(safe.size() + detail::kViewCss.size() + detail::kViewJs.size() + detail::kViewBody.size() + 512);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
          "<meta name=\"generator\" content=\"slipstep view\">\n<title>";
  html += esc;
  html += "</title>\n<style>\n";
  html += detail::kViewCss;
  html += "</style>\n</head>\n<body>\n";
  html += detail::kViewBody;
  html += "<script type=\"application/json\" id=\"slipstep-data\">";
  html += safe;
  html += "</script>\n<script>\n";
  html += detail::kViewJs;
  html += "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace slipstep::render
