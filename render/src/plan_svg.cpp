#include <slipstep/render/plan_svg.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

namespace slipstep::render {
namespace {

using terrain::Point;

// Two apexes closer than this are the same point: the chain is unbroken there [m].
constexpr double kChainGap = 1e-9;

Point bodyAt(const dynamics::FlightState& s) { return {s.x, s.y}; }
Point apexPoint(const dynamics::ApexState& a) { return {a.x, a.y}; }

bool drawable(const dynamics::Jump& j) { return j.ok() && j.stance.has_value(); }

// Six significant digits, trailing zeros dropped, independent of the locale.
std::string sixDigits(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v,
                               std::chars_format::general, 6);
  return std::string(buf.data(), r.ptr);
}

plot::Style strokeStyle(const std::string& colour, double width, std::string dash,
                           std::string css_class) {
  plot::Style s;
  s.stroke = colour;
  s.stroke_width = width;
  s.dash = std::move(dash);
  s.css_class = std::move(css_class);
  return s;
}

// True if a mark at world x, `slack_px` wide either side, shows in the plot's x range.
bool inViewX(const plot::SvgPlot& plot, double x, double slack_px = 0.0) {
  const double px = plot.toPixelX(x);
  return px >= plot.plotLeft() - slack_px && px <= plot.plotRight() + slack_px;
}

}  // namespace

std::vector<Point> bodyPath(const dynamics::Jump& j, int samples_per_phase) {
  std::vector<Point> out;
  if (!drawable(j)) return out;
  const int n = std::max(1, samples_per_phase);
  out.reserve(static_cast<std::size_t>(3 * n + 1));
  // g is recovered from the jump itself so the picture needs no SlipParams; for a jump
  // built by the apex maps it equals the params' g up to rounding.
  const double g = j.t_descent > 0.0
                       ? 2.0 * (j.apex.y - j.touchdown.state.y) / (j.t_descent * j.t_descent)
                       : 0.0;

  // Descent: x = x_a + vx t, y = y_a - g t^2 / 2, t in [0, t_descent].
  out.push_back(apexPoint(j.apex));
  for (int k = 1; k < n; ++k) {
    const double t = j.t_descent * k / n;
    out.push_back({j.apex.x + j.apex.vx * t, j.apex.y - 0.5 * g * t * t});
  }
  out.push_back(bodyAt(j.touchdown.state));

  // Stance: uniform in time, the leg angle from the closed form, body on the leg.
  const dynamics::ActiveStance& st = *j.stance;
  const Point foot{j.touchdown.foothold.x, j.touchdown.foothold.y};
  for (int k = 1; k < n; ++k) {
    const double t = j.t_stance * k / n;
    const double a = st.alphaAt(t);
    const double l = st.legLength(a);
    out.push_back({foot.x - l * std::cos(a), foot.y + l * std::sin(a)});
  }
  out.push_back(bodyAt(j.takeoff));

  // Ascent: x = x_to + vx t, y = y_to + vy t - g t^2 / 2, t in [0, t_ascent].
  const double g_up = j.t_ascent > 0.0 ? j.takeoff.vy / j.t_ascent : g;
  for (int k = 1; k < n; ++k) {
    const double t = j.t_ascent * k / n;
    out.push_back({j.takeoff.x + j.takeoff.vx * t,
                   j.takeoff.y + j.takeoff.vy * t - 0.5 * g_up * t * t});
  }
  out.push_back(apexPoint(j.next_apex));
  return out;
}

void drawPlan(plot::SvgPlot& plot, const planner::Plan& plan, const DrawPlanOptions& o) {
  std::vector<const dynamics::Jump*> jumps;
  for (const auto& j : plan.steps)
    if (drawable(j)) jumps.push_back(&j);
  if (jumps.empty()) return;

  const plot::Style leg = strokeStyle(o.leg_colour, o.leg_width_px, {}, "leg");
  const plot::Style left = strokeStyle(o.left_leg_colour, o.biped_leg_width_px, {}, "leg leg-left");
  const plot::Style right = strokeStyle(o.right_leg_colour, o.biped_leg_width_px, {}, "leg leg-right");
  bool any_left = false, any_right = false;
  if (o.legs) {
    // Drawn first so the body path and the markers lie on top of them.
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      const dynamics::Jump& j = plan.steps[i];
      if (!drawable(j) || !inViewX(plot, j.touchdown.foothold.x)) continue;
      const bool is_left = i % 2 == 0;
      const plot::Style& st = !o.alternate_legs ? leg : is_left ? left : right;
      (is_left ? any_left : any_right) = true;
      const Point foot{j.touchdown.foothold.x, j.touchdown.foothold.y};
      plot.line(foot, bodyAt(j.touchdown.state), st);
      plot.line(foot, bodyAt(j.takeoff), st);
    }
  }

  const plot::Style body =
      strokeStyle(o.body_colour, o.body_width_px, o.body_dash, "body-path");
  if (o.body_path) {
    std::vector<Point> chain;
    const dynamics::Jump* prev = nullptr;
    for (const dynamics::Jump* j : jumps) {
      const bool joined = prev && std::hypot(prev->next_apex.x - j->apex.x,
                                             prev->next_apex.y - j->apex.y) <= kChainGap;
      if (!joined && !chain.empty()) {
        plot.polyline(chain, body);
        chain.clear();
      }
      std::vector<Point> path = bodyPath(*j, o.samples_per_phase);
      // The shared apex is already the last point of the chain.
      chain.insert(chain.end(), path.begin() + (joined ? 1 : 0), path.end());
      prev = j;
    }
    plot.polyline(chain, body);
  }

  plot::Style foothold = strokeStyle(o.foothold_colour, 1.5, {}, "foothold");
  if (o.footholds) {
    for (const dynamics::Jump* j : jumps) {
      if (!inViewX(plot, j->touchdown.foothold.x, o.foothold_size_px)) continue;
      plot.marker({j->touchdown.foothold.x, j->touchdown.foothold.y}, plot::MarkerShape::x,
                  o.foothold_size_px, foothold);
    }
  }

  plot::Style apex = strokeStyle(o.apex_colour, 0.8, {}, "apex");
  apex.fill = o.apex_colour;
  if (o.apexes) {
    // The first apex, then every next apex (one per step; a broken chain's first apex too).
    const dynamics::Jump* prev = nullptr;
    for (const dynamics::Jump* j : jumps) {
      const bool joined = prev && std::hypot(prev->next_apex.x - j->apex.x,
                                             prev->next_apex.y - j->apex.y) <= kChainGap;
      if (!joined && inViewX(plot, j->apex.x, o.apex_size_px)) plot.circle(apexPoint(j->apex), o.apex_size_px, apex);
      if (inViewX(plot, j->next_apex.x, o.apex_size_px)) plot.circle(apexPoint(j->next_apex), o.apex_size_px, apex);
      prev = j;
    }
  }

  if (o.legend) {
    if (o.body_path) plot.addLegendEntry("body path", body);
    if (o.footholds) plot.addLegendEntry("foothold", foothold, plot::MarkerShape::x);
    if (o.apexes) plot.addLegendEntry("apex", apex, plot::MarkerShape::circle);
    if (o.legs && !o.alternate_legs)
      plot.addLegendEntry("leg at touch-down / take-off", strokeStyle(o.leg_colour, 1.5, {}, "leg"));
    if (o.legs && o.alternate_legs) {
      if (any_left) plot.addLegendEntry("left leg at touch-down / take-off (steps 1, 3, ...)", left);
      if (any_right) plot.addLegendEntry("right leg at touch-down / take-off (steps 2, 4, ...)", right);
    }
  }
}

std::string planTitle(const planner::World& world, const planner::Plan& plan) {
  std::string t = "plan on " + world.terrain().name() + ": " + std::string(toString(plan.status)) +
                  ", " + std::to_string(plan.steps.size()) +
                  (plan.steps.size() == 1 ? " step" : " steps") + ", cost " +
                  sixDigits(plan.cost);
  if (!plan.stats.algorithm.empty()) t += ", " + plan.stats.algorithm;
  return t;
}

plot::SvgPlot plotPlan(const planner::World& world, const planner::Plan& plan, const PlanPlotOptions& options) {
  render::TerrainPlotOptions to = options.terrain;
  if (to.title.empty()) to.title = planTitle(world, plan);
  // Highest point the plan reaches; the apex is the top of each flight, but take the whole
  // path so a stance that rises above its apexes (not physical, yet drawable) still fits.
  // In a narrowed view, only the path inside it counts (unless none of it is).
  const auto [x_lo, x_hi] = viewXBounds(world.terrain(), to.view);
  double y_top = -std::numeric_limits<double>::infinity(), y_top_all = y_top;
  for (const auto& j : plan.steps) {
    for (const Point& p : bodyPath(j, options.draw.samples_per_phase)) {
      y_top_all = std::max(y_top_all, p.y);
      if (p.x >= x_lo && p.x <= x_hi) y_top = std::max(y_top, p.y);
    }
  }
  if (!std::isfinite(y_top)) y_top = y_top_all;
  if (std::isfinite(y_top)) to.y_top = y_top + options.margin;
  plot::SvgPlot plot = render::plotTerrain(world.terrain(), world.segmentation(), to);
  drawPlan(plot, plan, options.draw);
  return plot;
}

void drawStepNumbers(plot::SvgPlot& plot, const std::vector<dynamics::Jump>& steps) {
  constexpr double kFontPx = 10.0, kFirstRowPx = 14.0, kRowPx = 11.0, kGapPx = 3.0;
  constexpr int kRows = 3;
  plot::TextStyle number;
  number.size_px = kFontPx;
  number.anchor = plot::TextAnchor::middle;
  number.css_class = "step-number";
  // Right edge [px] of the last label in each row; a label goes into the first row it clears.
  std::array<double, kRows> row_end;
  row_end.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const dynamics::Jump& j = steps[i];
    if (!drawable(j) || !inViewX(plot, j.touchdown.foothold.x)) continue;
    const std::string label = std::to_string(i + 1);
    const double half = 0.3 * kFontPx * static_cast<double>(label.size());  // 0.6 em per digit
    const double px = plot.toPixelX(j.touchdown.foothold.x);
    int row = 0;
    while (row < kRows && px - half < row_end[static_cast<std::size_t>(row)] + kGapPx) ++row;
    if (row == kRows)  // no row is clear: the one whose last label ends furthest left
      row = static_cast<int>(std::min_element(row_end.begin(), row_end.end()) - row_end.begin());
    row_end[static_cast<std::size_t>(row)] = px + half;
    double dy = kFirstRowPx + kRowPx * row;
    // Below the plot area the label would be clipped: mirror the rows above the foothold.
    if (plot.toPixelY(j.touchdown.foothold.y) + dy > plot.plotBottom() - 2.0) dy = -(kFirstRowPx - kFontPx + 4.0) - kRowPx * row;
    number.dy_px = dy;
    plot.text({j.touchdown.foothold.x, j.touchdown.foothold.y}, label, number);
  }
}

void drawPlanMarks(plot::SvgPlot& plot, const planner::Plan& plan, const dynamics::ApexState& start, double goal_x) {
  plot::Style start_style = strokeStyle("#1f3fd6", 1.5, {}, "start");
  start_style.fill = "white";
  plot.circle(apexPoint(start), 5.0, start_style);
  plot::TextStyle label;
  label.size_px = 11.0;
  label.dy_px = -9.0;
  label.anchor = plot::TextAnchor::middle;
  label.css_class = "start-label";
  plot.text(apexPoint(start), "start", label);
  plot.addLegendEntry("start apex", start_style, plot::MarkerShape::circle);

  const plot::Style goal = strokeStyle("#b8860b", 1.5, "6 3", "goal");
  plot.line({goal_x, plot.yMin()}, {goal_x, plot.yMax()}, goal);
  label.css_class = "goal-label";
  label.anchor = plot::TextAnchor::end;
  label.dx_px = -4.0;
  label.dy_px = 14.0;
  plot.text({goal_x, plot.yMax()}, "goal", label);
  plot.addLegendEntry("goal", goal);

  drawStepNumbers(plot, plan.steps);

  const plot::Style round = strokeStyle("#7f7f7f", 1.0, "2 4", "round");
  bool any = false;
  for (std::size_t r = 1; r < plan.round_starts.size(); ++r) {
    const std::size_t k = plan.round_starts[r];
    if (k >= plan.steps.size()) continue;
    const double x = plan.steps[k].apex.x;
    plot.line({x, plot.yMin()}, {x, plot.yMax()}, round);
    any = true;
  }
  if (any) plot.addLegendEntry("replanned here (receding horizon)", round);
}

plot::SvgPlot plotActuator(const planner::World& world, const planner::Plan& plan, double width_px) {
  const auto [x_min, x_max] = viewXBounds(world.terrain(), SvgView{});
  return plotActuator(world, plan, width_px, x_min, x_max);
}

plot::SvgPlot plotActuator(const planner::World& world, const planner::Plan& plan, double width_px, double x_min,
                           double x_max) {
  const dynamics::Bounds& b = world.slip().actuatorBounds();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const dynamics::Jump& j : plan.steps) {
    if (!drawable(j) || !j.actuator_checked || j.touchdown.foothold.x < x_min || j.touchdown.foothold.x > x_max) continue;
    lo = std::min(lo, j.actuator.min);
    hi = std::max(hi, j.actuator.max);
  }
  if (std::isfinite(b.min)) lo = std::min(lo, b.min);
  if (std::isfinite(b.max)) hi = std::max(hi, b.max);
  if (!(std::isfinite(lo) && std::isfinite(hi))) lo = -0.1, hi = 0.1;  // no steps, no bounds
  const double pad = 0.08 * std::max(hi - lo, 1e-3);
  plot::PlotOptions po;
  po.width_px = width_px;
  po.min_plot_height_px = po.max_plot_height_px = 160.0;
  po.note_exaggeration = false;
  po.y_label = "actuator [m]";
  po.title = "actuator displacement over each stance (eq 3) against slip.actuator";
  if (!b.isBounded()) po.title += " (open: no bound)";
  plot::SvgPlot plot(x_min, x_max, lo - pad, hi + pad, po);
  const plot::Style bound = strokeStyle("#d62728", 1.2, "6 3", "actuator-bound");
  for (double v : {b.min, b.max})
    if (std::isfinite(v)) plot.line({plot.xMin(), v}, {plot.xMax(), v}, bound);
  const plot::Style bar = strokeStyle("#1f3fd6", 3.0, {}, "actuator-range");
  for (const dynamics::Jump& j : plan.steps) {
    if (!drawable(j) || !j.actuator_checked || !inViewX(plot, j.touchdown.foothold.x)) continue;
    plot.line({j.touchdown.foothold.x, j.actuator.min}, {j.touchdown.foothold.x, j.actuator.max}, bar);
  }
  plot.addLegendEntry("actuator range of a step (at its foothold)", bar);
  if (b.isBounded()) plot.addLegendEntry("slip.actuator bound", bound);
  return plot;
}

std::string planSvg(const planner::World& world, const planner::Plan& plan, const dynamics::ApexState& start, double goal_x,
                    const PlanPlotOptions& options) {
  plot::SvgPlot top = plotPlan(world, plan, options);
  drawPlanMarks(top, plan, start, goal_x);
  const plot::SvgPlot bottom = plotActuator(world, plan, options.terrain.width_px, top.xMin(), top.xMax());
  return plot::stackPlots({{&top, "plan"}, {&bottom, "actuator"}});
}

}  // namespace slipstep::render
