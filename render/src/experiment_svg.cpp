#include <slipstep/render/experiment_svg.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>

#include <slipstep/render/plan_svg.hpp>
#include <slipstep/plot/svg_plot.hpp>

namespace slipstep::render {
namespace {

using regulation::ExperimentResult;
using regulation::ExperimentStep;
using regulation::RegulationTarget;
using plot::MarkerShape;
using terrain::Point;
using plot::Style;

constexpr double kExperimentWidthPx = 1400.0;
constexpr double kValuePanelPx = 220.0;
constexpr const char* kSensedColour = "#2ca02c";   // the paper's dotted green
constexpr const char* kBodyColour = "#1f3fd6";     // dotted blue mass trajectory
constexpr const char* kFootholdColour = "#d62728"; // red crosses (Fig 7, 8)
constexpr const char* kApexColour = "#d600d6";     // magenta dots (Fig 8)
constexpr const char* kTargetColour = "#d62728";
constexpr const char* kRangeColour = "#b0b0b0";


std::string fmt(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general, 6);
  return std::string(buf.data(), r.ptr);
}

bool drawableStep(const regulation::ExperimentStep& s) { return s.jump.ok() && s.jump.stance.has_value(); }

std::string title(const terrain::Terrain& t, const io::ExperimentRequest& req, const regulation::ExperimentResult& res) {
  const bool speed = req.kind == regulation::RegulationTarget::speed;
  std::string s = std::string(speed ? "speed regulation to vx_d = " : "height regulation to dy_d = ") +
                  fmt(req.spec.target) + (speed ? " m/s" : " m") + " on " +
                  (t.name().empty() ? std::string("terrain") : t.name()) + ", blind, alpha_td " +
                  fmt(req.spec.alpha_td * 180.0 / 3.14159265358979323846) + " deg: " +
                  std::string(toString(res.status)) + ", " + std::to_string(res.steps.size()) +
                  (res.steps.size() == 1 ? " step" : " steps");
  if (res.steps_to_target >= 1)
    s += ", on target after " + std::to_string(res.steps_to_target) +
         (res.steps_to_target == 1 ? " step" : " steps") + (res.held ? ", held" : ", not held");
  else
    s += ", target not reached";
  if (res.status == regulation::ExperimentStatus::failed) s += " (" + std::string(toString(res.failure)) + ")";
  return s;
}

// The top panel: terrain, sensed ground, body path, footholds, apexes.
plot::SvgPlot terrainPanel(const terrain::Terrain& t, const io::ExperimentRequest& req,
                              const regulation::ExperimentResult& res) {
  std::vector<Point> path;
  double x_lo = req.spec.start.x, x_hi = req.spec.start.x + 1.0;
  double y_hi = req.spec.start.y;
  for (const regulation::ExperimentStep& s : res.steps) {
    if (!drawableStep(s)) continue;
    std::vector<Point> p = render::bodyPath(s.jump, 24);
    path.insert(path.end(), p.begin() + (path.empty() ? 0 : 1), p.end());
  }
  for (const Point& p : path) {
    x_lo = std::min(x_lo, p.x);
    x_hi = std::max(x_hi, p.x);
    y_hi = std::max(y_hi, p.y);
  }
  if (res.failed_step) x_hi = std::max(x_hi, res.failed_step->jump.apex.x + 1.0);
  x_lo -= 0.5;
  x_hi += 0.5;
  // Ground over the shown x range (the profile's vertices there and the ends).
  double g_lo = std::numeric_limits<double>::infinity(), g_hi = -g_lo;
  auto ground = [&](double x) {
    if (x < t.xMin() || x > t.xMax()) return;
    const double y = t.groundHeight(x);
    g_lo = std::min(g_lo, y);
    g_hi = std::max(g_hi, y);
  };
  ground(std::clamp(x_lo, t.xMin(), t.xMax()));
  ground(std::clamp(x_hi, t.xMin(), t.xMax()));
  for (const Point& p : t.profile())
    if (p.x >= x_lo && p.x <= x_hi) {
      g_lo = std::min(g_lo, p.y);
      g_hi = std::max(g_hi, p.y);
    }
  for (const regulation::ExperimentStep& s : res.steps) g_lo = std::min(g_lo, s.sensed_ground);
  if (!std::isfinite(g_lo)) g_lo = g_hi = 0.0;
  const double y_lo = g_lo - 0.3;
  y_hi = std::max(y_hi, g_hi) + 0.3;

  plot::PlotOptions po;
  po.width_px = kExperimentWidthPx;
  po.vertical_exaggeration = 1.0;
  po.min_plot_height_px = 260.0;
  po.max_plot_height_px = 700.0;
  po.title = title(t, req, res);
  plot::SvgPlot plot(x_lo, x_hi, y_lo, y_hi, po);

  render::DrawTerrainOptions dto;
  dto.label_forbidden_intervals = false;
  render::drawTerrain(plot, t, terrain::Segmentation{}, dto);  // no footholds rules: the real ground

  const plot::Style sensed = plot::strokeStyle(kSensedColour, 1.6, "2 3", "sensed-ground");
  for (const regulation::ExperimentStep& s : res.steps)
    plot.line({s.jump.apex.x, s.sensed_ground}, {s.jump.next_apex.x, s.sensed_ground}, sensed);
  if (res.failed_step) {
    const regulation::ExperimentStep& f = *res.failed_step;
    plot.line({f.jump.apex.x, f.sensed_ground}, {f.jump.apex.x + 1.0, f.sensed_ground}, sensed);
  }

  const plot::Style body = plot::strokeStyle(kBodyColour, 1.6, "1.5 3", "body-path");
  plot.polyline(path, body);

  const plot::Style foot = plot::strokeStyle(kFootholdColour, 1.6, {}, "foothold");
  for (const regulation::ExperimentStep& s : res.steps)
    plot.marker({s.jump.touchdown.foothold.x, s.jump.touchdown.foothold.y}, plot::MarkerShape::cross, 5.0, foot);

  plot::Style apex = plot::strokeStyle(kApexColour, 0.8, {}, "apex");
  apex.fill = kApexColour;
  plot.circle({req.spec.start.x, req.spec.start.y}, 3.0, apex);
  for (const regulation::ExperimentStep& s : res.steps) plot.circle({s.jump.next_apex.x, s.jump.next_apex.y}, 3.0, apex);

  if (res.failed_step) {
    const plot::Style failed = plot::strokeStyle("black", 2.0, {}, "failed-apex");
    const dynamics::ApexState& a = res.failed_step->jump.apex;
    plot.marker({a.x, a.y}, plot::MarkerShape::x, 7.0, failed);
    plot::TextStyle ts;
    ts.size_px = 11.0;
    ts.dx_px = 9.0;
    ts.dy_px = -6.0;
    ts.css_class = "failed-label";
    plot.text({a.x, a.y}, "stopped: " + std::string(toString(res.failure)), ts);
  }

  plot.addLegendEntry("real terrain", plot::strokeStyle(std::string(render::kGroundColour), 1.5, {}, "ground"));
  plot.addLegendEntry("sensed terrain (flat at the last landing height)", sensed);
  plot.addLegendEntry("body path", body);
  plot.addLegendEntry("landing point", foot, plot::MarkerShape::cross);
  plot.addLegendEntry("apex", apex, plot::MarkerShape::circle);
  if (res.failed_step) plot.addLegendEntry("failed step", plot::strokeStyle("black", 2.0, {}, "failed-apex"), plot::MarkerShape::x);
  return plot;
}

// The bottom panel: the regulated value at every apex against the target.
plot::SvgPlot valuePanel(const io::ExperimentRequest& req, const regulation::ExperimentResult& res) {
  const bool speed = req.kind == regulation::RegulationTarget::speed;
  const double target = req.spec.target;
  struct Sample {
    double k, v;
    bool on_target;
  };
  std::vector<Sample> values;
  // Apex 0: the start. Its "height" is above the ground the controller assumed first.
  const double g0 = res.steps.empty() ? (res.failed_step ? res.failed_step->sensed_ground : 0.0)
                                      : res.steps.front().sensed_ground;
  const double v0 = speed ? req.spec.start.vx : req.spec.start.y - g0;
  values.push_back({0.0, v0, std::fabs(v0 - target) <= req.spec.tolerance});
  double lo = std::min(v0, target), hi = std::max(v0, target);
  for (const regulation::ExperimentStep& s : res.steps) {
    values.push_back({s.index + 1.0, s.achieved, s.on_target});
    lo = std::min(lo, s.achieved);
    hi = std::max(hi, s.achieved);
    if (!s.range.empty && std::isfinite(s.range.min) && std::isfinite(s.range.max)) {
      lo = std::min(lo, s.range.min);
      hi = std::max(hi, s.range.max);
    }
  }
  const double pad = std::max(0.08 * (hi - lo), 0.05);
  const double n = std::max(4.0, static_cast<double>(res.steps.size()));  // >= 4: whole-number ticks

  plot::PlotOptions po;
  po.width_px = kExperimentWidthPx;
  po.min_plot_height_px = kValuePanelPx;
  po.max_plot_height_px = kValuePanelPx;
  po.title = speed ? "forward speed at each apex" : "apex height above the previous landing point";
  po.x_label = "apex (0: start; k: after step k)";
  po.y_label = speed ? "vx [m/s]" : "dy [m]";
  // A value per step against the step number: the axes have different units, so there is no
  // true shape to exaggerate and "vertical scale xN" would mean nothing (only the terrain
  // panel, metres on both axes, says it).
  po.note_exaggeration = false;
  po.x_tick_min_step = 1.0;  // apexes are whole numbers: no "0.5" tick on a short run
  plot::SvgPlot plot(-0.5, n + 0.5, lo - pad, hi + pad, po);

  const plot::Style range = plot::strokeStyle(kRangeColour, 5.0, {}, "reachable-range");
  for (const regulation::ExperimentStep& s : res.steps)
    if (!s.range.empty && std::isfinite(s.range.min) && std::isfinite(s.range.max))
      plot.line({s.index + 1.0, s.range.min}, {s.index + 1.0, s.range.max}, range);
  const plot::Style tgt = plot::strokeStyle(kTargetColour, 1.4, "6 4", "target");
  plot.line({-0.5, target}, {n + 0.5, target}, tgt);

  std::vector<Point> line;
  for (const Sample& s : values) line.push_back({s.k, s.v});
  plot.polyline(line, plot::strokeStyle(kBodyColour, 1.0, {}, "value-line"));
  plot::Style hit = plot::strokeStyle(kBodyColour, 1.2, {}, "value on-target");
  hit.fill = kBodyColour;
  plot::Style miss = plot::strokeStyle(kBodyColour, 1.2, {}, "value off-target");
  miss.fill = "white";
  for (const Sample& s : values) plot.circle({s.k, s.v}, 3.5, s.on_target ? hit : miss);

  plot.addLegendEntry(std::string("target ") + (speed ? "vx_d" : "dy_d") + " = " + fmt(target), tgt);
  plot.addLegendEntry("one-step reachable range (slip.l_to, eq 11-13)", range);
  plot.addLegendEntry("achieved, on target", hit, plot::MarkerShape::circle);
  plot.addLegendEntry("achieved, not on target", miss, plot::MarkerShape::circle);
  return plot;
}

}  // namespace

std::string experimentSvg(const terrain::Terrain& terrain, const io::ExperimentRequest& req,
                          const regulation::ExperimentResult& res) {
  const plot::SvgPlot top = terrainPanel(terrain, req, res);
  const plot::SvgPlot bottom = valuePanel(req, res);
  return plot::stackPlots({{&top, "terrain"}, {&bottom, "value"}});
}

}  // namespace slipstep::render
