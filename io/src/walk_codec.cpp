#include <slipstep/io/walk_codec.hpp>
#include <slipstep/io/file_access.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <thread>
#include <vector>

#include <slipstep/common/format.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/execution/robots/garofalo5_model.hpp>

#include <slipstep/io/strict_json.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

using bipedal_slip::BipedalSlipParams;
namespace garofalo5 = execution::garofalo5;
using bipedal_slip::SlipSimulation;

void readSlipOverrides(const Json& s, bipedal_slip::BipedalSlipParams& p) {
  checkFields(readObject(s, "slip"), "slip", {"mass", "l0", "k", "angle_of_attack", "energy", "gravity"});
  p.mass = numberAt(s, "mass", "slip", &p.mass);
  p.l0 = numberAt(s, "l0", "slip", &p.l0);
  p.k = numberAt(s, "k", "slip", &p.k);
  p.angle_of_attack = numberAt(s, "angle_of_attack", "slip", &p.angle_of_attack);
  p.energy = numberAt(s, "energy", "slip", &p.energy);
  p.gravity = numberAt(s, "gravity", "slip", &p.gravity);
}

// The model's SLIP template where it gives one (Table I for garofalo5.json).
bipedal_slip::BipedalSlipParams templateOf(const multibody::Robot& m) {
  bipedal_slip::BipedalSlipParams p;
  const multibody::SlipTemplate& t = m.slip;
  if (t.mass > 0.0) p.mass = t.mass;
  if (t.l0 > 0.0) p.l0 = t.l0;
  if (t.k > 0.0) p.k = t.k;
  if (std::isfinite(t.angle_of_attack)) p.angle_of_attack = t.angle_of_attack;
  if (std::isfinite(t.energy)) p.energy = t.energy;
  p.gravity = m.model.gravity();
  return p;
}

multibody::Robot loadModel(const std::string& file) {
  try {
    return io::loadModelFile(file);
  } catch (const FieldError& e) {
    throw FieldError("model", e.what());
  }
}

Json xy(const Eigen::Vector2d& v) { return Json::array({v.x(), v.y()}); }

bool slipRunOk(const bipedal_slip::SlipSimulation& s) {
  using bipedal_slip::SlipSimStatus;
  return s.status == bipedal_slip::SlipSimStatus::vlo_reached || s.status == bipedal_slip::SlipSimStatus::time_limit ||
         s.status == bipedal_slip::SlipSimStatus::step_limit;
}

// The SLIP height at time t (linear between samples; NaN outside the samples).
double slipHeightAt(const bipedal_slip::SlipSimulation& s, double t) {
  const auto& v = s.samples;
  if (v.empty() || t < v.front().t || t > v.back().t) return std::numeric_limits<double>::quiet_NaN();
  const auto it = std::lower_bound(v.begin(), v.end(), t, [](const bipedal_slip::SlipSample& a, double x) { return a.t < x; });
  if (it == v.begin()) return it->x.y();
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  return a.x.y() + w * (b.x.y() - a.x.y());
}

const char* jointName(int i) {
  static constexpr const char* kNames[] = {"ankle_l", "ankle_r", "hip_l", "knee_l", "hip_r", "knee_r"};
  return i >= 0 && i < 6 ? kNames[i] : "joint";
}

}  // namespace

WalkRequest readWalkRequest(const Json& j, const std::string& base_dir) {
  checkFormat(j, "", kWalkRequestFormat, FormatField::optional);
  checkFields(j, "", {"format", "model", "controller", "k_E", "energy_desired", "steps", "t_max", "slip",
                      "start", "pushes", "record_dt", "dt", "mu", "touchdown_loss", "basin"});
  WalkRequest r;
  std::string controller = "feedback_linearisation";
  if (j.contains("controller")) controller = stringAt(j, "controller", "");
  if (controller == "slip") {
    r.template_only = true;
  } else if (const auto kind = execution::garofalo5::controllerKindFromString(controller)) {
    r.options.controller = *kind;
  } else {
    throw FieldError("controller", "unknown '" + controller +
                                       "'; expected feedback_linearisation, multi_priority or slip");
  }
  if (j.contains("model")) {
    const std::string m = stringAt(j, "model", "");
    std::filesystem::path p(m);
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    r.model_file = p.string();
    try {
      checkFileAccess(r.model_file);
    } catch (const FieldError& e) {
      throw FieldError("model", r.model_file + ": " + e.rule());
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(r.model_file, ec))
      throw FieldError("model", "no such file '" + r.model_file + "'");
    r.robot = loadModel(r.model_file);
    const multibody::Robot& lm = *r.robot;
    r.slip = templateOf(lm);
    if (!r.template_only) {
      try {
        (void)execution::garofalo5::Model(lm.model);  // two legs and a trunk, or why not
      } catch (const std::invalid_argument& e) {
        throw FieldError("model", std::string("not a walking biped (data/models/garofalo5.json): ") + e.what());
      }
    }
  } else if (!r.template_only) {
    throw FieldError("model", "is required for a robot walk: the path of a slipstep.model/1 biped "
                              "(data/models/garofalo5.json); controller \"slip\" runs the template alone");
  }
  if (j.contains("slip")) readSlipOverrides(j.at("slip"), r.slip);
  try {
    bipedal_slip::validateBipedalSlipParams(r.slip);
  } catch (const std::invalid_argument& e) {
    throw FieldError("slip", e.what());
  }

  execution::garofalo5::WalkOptions& o = r.options;
  o.k_E = checkInRange(numberAt(j, "k_E", "", &o.k_E), "k_E", {.lo = 0.0, .hi = 1000.0, .text = "[0, 1000] 1/s"});
  const double e_default = r.slip.energy;
  o.energy_desired = numberAt(j, "energy_desired", "", &e_default);
  if (!(o.energy_desired > 0.0)) throw FieldError("energy_desired", "must be > 0 J");
  if (j.contains("steps")) o.steps = static_cast<int>(readInteger(j.at("steps"), "steps", 1, kMaxWalkSteps));
  o.t_max = checkInRange(numberAt(j, "t_max", "", &o.t_max), "t_max",
                         {.lo = 0.0, .hi = 600.0, .text = "(0, 600] s", .lo_open = true});
  o.dt = checkInRange(numberAt(j, "dt", "", &o.dt), "dt",
                      {.lo = execution::garofalo5::kMinWalkDt, .hi = 0.01, .text = "[1e-6, 0.01] s"});
  o.record_dt = checkInRange(numberAt(j, "record_dt", "", &o.record_dt), "record_dt",
                             {.lo = 1e-4, .hi = 0.1, .text = "[1e-4, 0.1] s"});
  // The work, estimated before any is done (the robot's RK4 steps; the samples either run records).
  if (!r.template_only && o.t_max / o.dt > execution::garofalo5::kMaxWalkIntegratorSteps)
    throw FieldError("dt", "t_max / dt = " + common::formatNumber(o.t_max / o.dt, 3) +
                               " integrator steps; at most 2e6 (a larger dt or a shorter t_max)");
  if (o.t_max / o.record_dt > execution::garofalo5::kMaxWalkSamples)
    throw FieldError("record_dt", "t_max / record_dt = " + common::formatNumber(o.t_max / o.record_dt, 3) +
                                      " samples; at most 1e6 (a larger record_dt or a shorter t_max)");
  if (j.contains("mu")) {
    if (j.at("mu").is_null()) {
      o.mu = std::numeric_limits<double>::infinity();
    } else {
      o.mu = numberAt(j, "mu", "");
      if (!(o.mu > 0.0)) throw FieldError("mu", "must be > 0 (null: no friction check)");
    }
  }
  if (j.contains("touchdown_loss")) {
    if (!r.template_only)
      throw FieldError("touchdown_loss", "applies to controller \"slip\" only (the robot loses energy by its impacts)");
    r.touchdown_loss = readInRange(j.at("touchdown_loss"), "touchdown_loss",
                                   {.lo = 0.0, .hi = 1.0, .text = "[0, 1)", .hi_open = true});
  }
  if (j.contains("start")) {
    const Json& s = objectAt(j, "start", "");
    checkFields(s, "start", {"height", "velocity_angle"});
    o.initial_height = numberAt(s, "height", "start");
    o.initial_velocity_angle = numberAt(s, "velocity_angle", "start");
    if (!(o.initial_height > 0.0 && o.initial_height <= r.slip.l0))
      throw FieldError("start.height", "must be in (0, slip.l0] m (the stance leg is vertical and not stretched)");
    if (!(std::fabs(o.initial_velocity_angle) < std::numbers::pi / 2))
      throw FieldError("start.velocity_angle", "must be in (-pi/2, pi/2) rad (walking forward)");
    try {
      (void)bipedal_slip::vloState(r.slip, {o.initial_height, o.initial_velocity_angle}, o.energy_desired);
    } catch (const std::invalid_argument& e) {
      throw FieldError("start", e.what());
    }
  }
  if (j.contains("pushes")) {
    const Json& a = readArray(j.at("pushes"), "pushes", "of {t_start, duration, force}");
    if (a.size() > 100) throw FieldError("pushes", "at most 100 pushes");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string p = element("pushes", i);
      checkFields(readObject(a[i], p, "{t_start, duration, force}"), p, {"t_start", "duration", "force"});
      execution::garofalo5::Push push;
      push.t_start = numberAt(a[i], "t_start", p);
      push.duration = numberAt(a[i], "duration", p);
      if (!(push.t_start >= 0.0)) throw FieldError(p + ".t_start", "must be >= 0 s");
      (void)checkInRange(push.duration, p + ".duration", {.lo = 0.0, .hi = 10.0, .text = "(0, 10] s", .lo_open = true});
      if (!a[i].contains("force")) throw FieldError(p + ".force", "is required: [fx, fy] in N");
      const auto [fx, fy] = readPair(a[i].at("force"), p + ".force", "[fx, fy], two numbers in N");
      push.force = {fx, fy};
      if (push.force.norm() > 1e5) throw FieldError(p + ".force", "must be finite and at most 1e5 N");
      o.pushes.push_back(push);
    }
    if (r.template_only && !o.pushes.empty())
      throw FieldError("pushes", "apply to the robot only (controller \"slip\" has none)");
  }
  if (j.contains("basin")) {
    if (!r.template_only)
      throw FieldError("basin", "applies to controller \"slip\" only (the basin of the template's fixed point)");
    const Json& b = objectAt(j, "basin", "");
    checkFields(b, "basin", {"height_min", "height_max", "angle_min", "angle_max", "n_height", "n_angle",
                             "max_steps", "tolerance"});
    bipedal_slip::VloBasinGrid g;
    g.height_min = numberAt(b, "height_min", "basin", &g.height_min);
    g.height_max = numberAt(b, "height_max", "basin", &g.height_max);
    g.angle_min = numberAt(b, "angle_min", "basin", &g.angle_min);
    g.angle_max = numberAt(b, "angle_max", "basin", &g.angle_max);
    if (!(g.height_min > 0.0 && g.height_min <= g.height_max && g.height_max <= r.slip.l0))
      throw FieldError("basin.height_min", "must satisfy 0 < height_min <= height_max <= slip.l0");
    if (!(g.angle_min > -std::numbers::pi / 2 && g.angle_min <= g.angle_max && g.angle_max < std::numbers::pi / 2))
      throw FieldError("basin.angle_min", "must satisfy -pi/2 < angle_min <= angle_max < pi/2");
    if (b.contains("n_height")) g.n_height = static_cast<int>(readInteger(b.at("n_height"), "basin.n_height", 1, 200));
    if (b.contains("n_angle")) g.n_angle = static_cast<int>(readInteger(b.at("n_angle"), "basin.n_angle", 1, 200));
    if (b.contains("max_steps"))
      r.basin_options.max_steps = static_cast<int>(readInteger(b.at("max_steps"), "basin.max_steps", 1, 1000));
    const double iterations = static_cast<double>(g.n_height) * g.n_angle * r.basin_options.max_steps;
    if (iterations > kMaxBasinIterations)
      throw FieldError("basin", "n_height x n_angle x max_steps = " + common::formatNumber(iterations, 3) +
                                    " return-map iterations; at most 2e5 (a coarser grid or fewer steps)");
    if (const Json* v = optional(b, "tolerance")) r.basin_options.tolerance = readPositive(*v, "basin.tolerance");
    r.basin = g;
  }
  return r;
}


bool walkSucceeded(const WalkRun& run) {
  return run.robot ? run.robot->ok : slipRunOk(run.slip);
}

Json walkToJson(const WalkRun& run) {
  const WalkRequest& req = run.request;
  const execution::garofalo5::WalkOptions& o = req.options;
  Json j;
  j["format"] = kWalkFormat;
  j["model"] = run.model_name.empty() ? Json(nullptr) : Json(run.model_name);
  j["controller"] = req.template_only ? std::string("slip") : std::string(toString(o.controller));
  j["k_E"] = o.k_E;
  j["energy_desired"] = o.energy_desired;
  j["slip"] = {{"mass", req.slip.mass}, {"l0", req.slip.l0}, {"k", req.slip.k},
               {"angle_of_attack", req.slip.angle_of_attack}, {"energy", req.slip.energy},
               {"gravity", req.slip.gravity}};
  const bool ok = walkSucceeded(run);
  j["status"] = ok ? "walked" : "failed";
  const bipedal_slip::VloFixedPoint& fp = run.slip_fixed_point;
  Json eig = Json::array();
  for (int i = 0; i < 2; ++i)
    eig.push_back({{"re", fp.eigenvalues[i].real()}, {"im", fp.eigenvalues[i].imag()}, {"abs", std::abs(fp.eigenvalues[i])}});
  j["slip_fixed_point"] = {{"height", fp.point.height},
                           {"velocity_angle", fp.point.velocity_angle},
                           {"converged", fp.converged},
                           {"residual", fp.residual},
                           {"eigenvalues", eig},
                           {"step_time", fp.step.step_time},
                           {"step_length", fp.step.step_length},
                           {"double_support_time", fp.step.double_support_time}};
  j["start"] = {{"height", run.start.height}, {"velocity_angle", run.start.velocity_angle}};

  // The VLO crossings, the impacts and the energy, of the robot or of the template.
  Json vlo = Json::array(), impacts = Json::array();
  std::vector<double> energies;
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  if (run.robot) {
    const execution::garofalo5::WalkResult& r = *run.robot;
    j["fault"] = r.ok ? Json(nullptr) : Json(r.fault);
    j["fault_time"] = r.ok ? Json(nullptr) : Json(r.fault_time);
    j["steps_requested"] = o.steps;
    j["steps_completed"] = r.steps_completed;
    j["duration"] = r.t_final;
    for (const auto& c : r.vlo)
      vlo.push_back({{"t", c.t}, {"step", c.step}, {"height", c.height}, {"velocity_angle", c.velocity_angle}, {"energy", c.energy}});
    for (const auto& i : r.impacts) impacts.push_back({{"t", i.t}, {"leg", i.leg == 0 ? "left" : "right"}, {"energy_lost", i.energy_lost}});
    for (const auto& s : r.samples) {
      energies.push_back(s.slip_energy);
      y_min = std::min(y_min, s.com.y());
      y_max = std::max(y_max, s.com.y());
    }
  } else {
    const bipedal_slip::SlipSimulation& s = run.slip;
    j["fault"] = slipRunOk(s) ? Json(nullptr) : Json(std::string(toString(s.status)) + (s.reason.empty() ? "" : ": " + s.reason));
    j["fault_time"] = slipRunOk(s) ? Json(nullptr) : Json(s.final_state.t);
    j["steps_requested"] = o.steps;
    j["steps_completed"] = s.touchdowns;
    j["duration"] = s.final_state.t;
    int step = 0;
    for (const auto& c : s.vlo)
      vlo.push_back({{"t", c.t}, {"step", step++}, {"height", c.height}, {"velocity_angle", c.velocity_angle}, {"energy", c.energy}});
    for (const auto& e : s.events)
      if (e.kind == bipedal_slip::SlipEventKind::touchdown)
        impacts.push_back({{"t", e.after.t}, {"leg", e.leg == bipedal_slip::kSlipLeft ? "left" : "right"},
                           {"energy_lost", e.energy_before - e.energy_after}});
    for (const auto& sm : s.samples) {
      energies.push_back(sm.energy);
      y_min = std::min(y_min, sm.x.y());
      y_max = std::max(y_max, sm.x.y());
    }
  }
  j["vlo"] = vlo;
  // The run's own fixed point: where its last VLO crossings settle (last_change says how well).
  if (vlo.size() >= 2) {
    const Json& a = vlo[vlo.size() - 2];
    const Json& b = vlo.back();
    const double change = std::max(std::fabs(b["height"].get<double>() - a["height"].get<double>()),
                                   std::fabs(b["velocity_angle"].get<double>() - a["velocity_angle"].get<double>()));
    j["fixed_point"] = {{"height", b["height"]}, {"velocity_angle", b["velocity_angle"]}, {"last_change", change},
                        {"distance_to_slip", std::hypot(b["height"].get<double>() - fp.point.height,
                                                        b["velocity_angle"].get<double>() - fp.point.velocity_angle)}};
  } else {
    j["fixed_point"] = nullptr;
  }
  j["impacts"] = impacts;
  if (energies.empty()) {
    j["energy"] = nullptr;
  } else {
    const auto [lo, hi] = std::minmax_element(energies.begin(), energies.end());
    j["energy"] = {{"initial", energies.front()}, {"final", energies.back()}, {"min", *lo}, {"max", *hi}};
  }
  Json height = {{"min", finiteOrNull(y_min)}, {"max", finiteOrNull(y_max)}};
  if (run.robot) {
    // Fig 7: the robot's CoM height against the SLIP's from the same start, at the same time.
    double dev = 0.0, dev_first = 0.0;
    const double t_first = run.robot->vlo.size() >= 2 ? run.robot->vlo[1].t : run.robot->t_final;
    for (const auto& s : run.robot->samples) {
      const double ys = slipHeightAt(run.slip, s.t);
      if (!std::isfinite(ys)) continue;
      dev = std::max(dev, std::fabs(s.com.y() - ys));
      if (s.t <= t_first) dev_first = std::max(dev_first, std::fabs(s.com.y() - ys));
    }
    double s_lo = std::numeric_limits<double>::infinity(), s_hi = -s_lo;
    for (const auto& s : run.slip.samples) {
      s_lo = std::min(s_lo, s.x.y());
      s_hi = std::max(s_hi, s.x.y());
    }
    height["slip_min"] = finiteOrNull(s_lo);
    height["slip_max"] = finiteOrNull(s_hi);
    height["max_deviation_from_slip"] = dev;
    height["max_deviation_first_step"] = dev_first;
    const execution::garofalo5::WalkResult& r = *run.robot;
    Json peaks;
    for (Eigen::Index i = 0; i < r.peak_torque.size(); ++i) peaks[jointName(static_cast<int>(i))] = r.peak_torque[i];
    j["peak_torque"] = peaks;
    j["min_normal_force"] = r.min_normal_force;
    j["peak_friction_ratio"] = r.peak_friction_ratio;
    j["mu"] = finiteOrNull(o.mu);
    Json pushes = Json::array();
    for (const auto& p : o.pushes) pushes.push_back({{"t_start", p.t_start}, {"duration", p.duration}, {"force", xy(p.force)}});
    j["pushes"] = pushes;
  } else {
    j["touchdown_loss"] = req.touchdown_loss;
  }
  j["com_height"] = height;
  if (run.basin) {
    const bipedal_slip::VloBasin& b = *run.basin;
    Json rows = Json::array();
    for (int i = 0; i < b.grid.n_height; ++i) {
      Json row = Json::array();
      for (int k = 0; k < b.grid.n_angle; ++k)
        row.push_back(toString(b.cells[static_cast<std::size_t>(i * b.grid.n_angle + k)].outcome));
      rows.push_back(std::move(row));
    }
    j["basin"] = {{"height_min", b.grid.height_min}, {"height_max", b.grid.height_max}, {"n_height", b.grid.n_height},
                  {"angle_min", b.grid.angle_min},   {"angle_max", b.grid.angle_max},   {"n_angle", b.grid.n_angle},
                  {"max_steps", req.basin_options.max_steps}, {"tolerance", req.basin_options.tolerance},
                  {"converged", b.converged}, {"cells", b.cells.size()}, {"outcomes", rows}};
  }
  return j;
}

std::string walkToCsv(const WalkRun& run) {
  std::ostringstream out;
  out.precision(10);
  if (run.robot) {
    out << "t,support,com_x,com_y,com_vx,com_vy,energy,slip_energy,spring_left_x,spring_left_y,spring_right_x,"
           "spring_right_y,grf_left_x,grf_left_y,grf_right_x,grf_right_y,trunk,slip_com_y";
    for (int i = 0; i < 6; ++i) out << ",tau_" << jointName(i);
    out << "\n";
    for (const auto& s : run.robot->samples) {
      const double ys = slipHeightAt(run.slip, s.t);
      out << s.t << ',' << s.support << ',' << s.com.x() << ',' << s.com.y() << ',' << s.com_velocity.x() << ','
          << s.com_velocity.y() << ',' << s.energy << ',' << s.slip_energy << ',' << s.spring_left.x() << ','
          << s.spring_left.y() << ',' << s.spring_right.x() << ',' << s.spring_right.y() << ',' << s.grf_left.x()
          << ',' << s.grf_left.y() << ',' << s.grf_right.x() << ',' << s.grf_right.y() << ',' << s.trunk << ',';
      if (std::isfinite(ys)) out << ys;
      for (int i = 0; i < 6; ++i) {
        out << ',';
        if (i < s.tau.size()) out << s.tau[i];
      }
      out << "\n";
    }
  } else {
    out << "t,support,com_x,com_y,com_vx,com_vy,energy,force_left_x,force_left_y,force_right_x,force_right_y\n";
    for (const auto& s : run.slip.samples) {
      const int support = s.support == bipedal_slip::SlipSupport::double_support ? 0
                          : s.support == bipedal_slip::SlipSupport::left         ? 1
                          : s.support == bipedal_slip::SlipSupport::right        ? 2
                                                                             : 3;
      out << s.t << ',' << support << ',' << s.x.x() << ',' << s.x.y() << ',' << s.v.x() << ',' << s.v.y() << ','
          << s.energy << ',' << s.f_left.x() << ',' << s.f_left.y() << ',' << s.f_right.x() << ',' << s.f_right.y()
          << "\n";
    }
  }
  return out.str();
}

}  // namespace slipstep::io
