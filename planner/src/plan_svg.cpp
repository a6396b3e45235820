#include <slipstep/planner/plan_svg.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

namespace slipstep::planner {
namespace {

using terrain::Point;

// Two apexes closer than this are the same point: the chain is unbroken there [m].
constexpr double kChainGap = 1e-9;

Point bodyAt(const dynamics::FlightState& s) { return {s.x, s.y}; }
Point apexPoint(const dynamics::ApexState& a) { return {a.x, a.y}; }

bool drawable(const dynamics::Jump& j) { return j.ok() && j.stance.has_value(); }

// Six significant digits, trailing zeros dropped, independent of the locale.
std::string formatNumber(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v,
                               std::chars_format::general, 6);
  return std::string(buf.data(), r.ptr);
}

terrain::Style strokeStyle(const std::string& colour, double width, std::string dash,
                           std::string css_class) {
  terrain::Style s;
  s.stroke = colour;
  s.stroke_width = width;
  s.dash = std::move(dash);
  s.css_class = std::move(css_class);
  return s;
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

void drawPlan(terrain::SvgPlot& plot, const Plan& plan, const DrawPlanOptions& o) {
  std::vector<const dynamics::Jump*> jumps;
  for (const auto& j : plan.steps)
    if (drawable(j)) jumps.push_back(&j);
  if (jumps.empty()) return;

  if (o.legs) {
    // Drawn first so the body path and the markers lie on top of them.
    const terrain::Style leg = strokeStyle(o.leg_colour, o.leg_width_px, {}, "leg");
    for (const dynamics::Jump* j : jumps) {
      const Point foot{j->touchdown.foothold.x, j->touchdown.foothold.y};
      plot.line(foot, bodyAt(j->touchdown.state), leg);
      plot.line(foot, bodyAt(j->takeoff), leg);
    }
  }

  const terrain::Style body =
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

  terrain::Style foothold = strokeStyle(o.foothold_colour, 1.5, {}, "foothold");
  if (o.footholds) {
    for (const dynamics::Jump* j : jumps) {
      plot.marker({j->touchdown.foothold.x, j->touchdown.foothold.y}, terrain::MarkerShape::x,
                  o.foothold_size_px, foothold);
    }
  }

  terrain::Style apex = strokeStyle(o.apex_colour, 0.8, {}, "apex");
  apex.fill = o.apex_colour;
  if (o.apexes) {
    // The first apex, then every next apex (one per step; a broken chain's first apex too).
    const dynamics::Jump* prev = nullptr;
    for (const dynamics::Jump* j : jumps) {
      const bool joined = prev && std::hypot(prev->next_apex.x - j->apex.x,
                                             prev->next_apex.y - j->apex.y) <= kChainGap;
      if (!joined) plot.circle(apexPoint(j->apex), o.apex_size_px, apex);
      plot.circle(apexPoint(j->next_apex), o.apex_size_px, apex);
      prev = j;
    }
  }

  if (o.legend) {
    if (o.body_path) plot.addLegendEntry("body path", body);
    if (o.footholds) plot.addLegendEntry("foothold", foothold, terrain::MarkerShape::x);
    if (o.apexes) plot.addLegendEntry("apex", apex, terrain::MarkerShape::circle);
    if (o.legs) plot.addLegendEntry("leg at touch-down / take-off",
                                    strokeStyle(o.leg_colour, 1.5, {}, "leg"));
  }
}

std::string planTitle(const World& world, const Plan& plan) {
  std::string t = "plan on " + world.terrain().name() + ": " + std::string(toString(plan.status)) +
                  ", " + std::to_string(plan.steps.size()) +
                  (plan.steps.size() == 1 ? " step" : " steps") + ", cost " +
                  formatNumber(plan.cost);
  if (!plan.stats.algorithm.empty()) t += ", " + plan.stats.algorithm;
  return t;
}

terrain::SvgPlot plotPlan(const World& world, const Plan& plan, const PlanPlotOptions& options) {
  terrain::TerrainPlotOptions to = options.terrain;
  if (to.title.empty()) to.title = planTitle(world, plan);
  // Highest point the plan reaches; the apex is the top of each flight, but take the whole
  // path so a stance that rises above its apexes (not physical, yet drawable) still fits.
  double y_top = -std::numeric_limits<double>::infinity();
  for (const auto& j : plan.steps) {
    for (const Point& p : bodyPath(j, options.draw.samples_per_phase)) y_top = std::max(y_top, p.y);
  }
  if (std::isfinite(y_top)) {
    to.body_headroom = std::max(0.0, y_top + options.margin - world.terrain().yMax());
  }
  terrain::SvgPlot plot = terrain::plotTerrain(world.terrain(), world.segmentation(), to);
  drawPlan(plot, plan, options.draw);
  return plot;
}

}  // namespace slipstep::planner
