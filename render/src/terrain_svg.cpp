#include <slipstep/render/terrain_svg.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace slipstep::render {

using namespace plot;     // the canvas
using namespace terrain;  // the drawn documents

// ---------------------------------------------------------------------------------------------
// Terrain drawing

std::string_view forbidColour(terrain::ForbidReason reason) {
  switch (reason) {
    case terrain::ForbidReason::forbidden: return "#d62728";
    case terrain::ForbidReason::obstacle: return "#7f0000";
    case terrain::ForbidReason::height: return "#ff5a1f";
    case terrain::ForbidReason::slope: return "#c2185b";
    case terrain::ForbidReason::edge: return "#f28e8e";
  }
  return "#d62728";
}

namespace {

/// The ground polyline restricted to [from, to], heights interpolated at the ends. A vertical
/// step is included only strictly inside the interval, so a stretch that ends at a step
/// follows the side it lies on rather than the riser.
std::vector<Point> groundBetween(const std::vector<Point>& profile, double from, double to) {
  std::vector<Point> pts;
  auto add = [&pts](Point p) {
    if (pts.empty() || pts.back().x != p.x || pts.back().y != p.y) pts.push_back(p);
  };
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const Point a = profile[i], b = profile[i + 1];
    if (a.x == b.x) {
      if (from < a.x && a.x < to) {
        add(a);
        add(b);
      }
      continue;
    }
    const double lo = std::max(a.x, from), hi = std::min(b.x, to);
    if (!(lo < hi)) continue;  // no overlap, or touching in one point only
    auto at = [&](double x) { return Point{x, a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)}; };
    add(at(lo));
    add(at(hi));
  }
  return pts;
}

std::string reasonLabel(terrain::ForbidReason r) {
  if (r == terrain::ForbidReason::forbidden) return "forbidden: interval";
  if (r == terrain::ForbidReason::edge) return "forbidden: edge margin";
  return "forbidden: " + std::string(toString(r));
}

std::string reasonClass(terrain::ForbidReason r) {
  switch (r) {
    case terrain::ForbidReason::forbidden: return "forbidden forbidden-interval";
    case terrain::ForbidReason::obstacle: return "forbidden forbidden-obstacle";
    case terrain::ForbidReason::height: return "forbidden forbidden-height";
    case terrain::ForbidReason::slope: return "forbidden forbidden-slope";
    case terrain::ForbidReason::edge: return "forbidden forbidden-edge";
  }
  return "forbidden";
}

plot::Style stretchStyle(std::string_view colour, double width, std::string css_class) {
  plot::Style s;
  s.stroke = std::string(colour);
  s.stroke_width = width;
  s.css_class = std::move(css_class);
  return s;
}

/// One element for the stretch [from, to]: a stroke along the ground, or a dot when the
/// stretch is a point (or, for malformed input, lies off the profile).
void drawStretch(plot::SvgPlot& plot, const terrain::Terrain& terrain, double from, double to,
                 std::string_view colour, std::string css_class, const DrawTerrainOptions& o) {
  const std::vector<Point> path = groundBetween(terrain.profile(), from, to);
  if (path.size() >= 2) {
    plot.polyline(path, stretchStyle(colour, o.stretch_width_px, std::move(css_class)));
    return;
  }
  const double x = 0.5 * (from + to);
  plot::Style dot = stretchStyle(colour, 1.0, std::move(css_class));
  dot.fill = std::string(colour);
  plot.circle({x, terrain.groundHeight(x)}, o.point_radius_px, dot);
}

}  // namespace

void drawTerrain(plot::SvgPlot& plot, const terrain::Terrain& terrain, const terrain::Segmentation& seg,
                 const DrawTerrainOptions& options) {
  const auto& profile = terrain.profile();
  if (options.fill_ground && profile.size() >= 2) {
    std::vector<Point> fill = profile;
    const double bottom = std::min(plot.yMin(), terrain.yMin());
    fill.push_back({profile.back().x, bottom});
    fill.push_back({profile.front().x, bottom});
    plot::Style s;
    s.stroke = "none";
    s.stroke_width = 0.0;
    s.fill = std::string(kGroundFillColour);
    s.css_class = "ground-fill";
    plot.polygon(fill, s);
  }
  for (const Polygon& poly : terrain.obstacles()) {
    plot::Style s;
    s.stroke = std::string(kObstacleStrokeColour);
    s.stroke_width = 1.0;
    s.fill = std::string(kObstacleFillColour);
    s.css_class = "obstacle";
    plot.polygon(poly, s);
  }
  for (const Interval& a : seg.allowed) {
    drawStretch(plot, terrain, a.from, a.to, kAllowedColour, "allowed", options);
  }
  for (const terrain::ForbiddenStretch& f : seg.forbidden) {
    drawStretch(plot, terrain, f.from, f.to, forbidColour(f.reason), reasonClass(f.reason),
                options);
  }
  plot::Style ground;
  ground.stroke = std::string(kGroundColour);
  ground.stroke_width = options.ground_width_px;
  ground.css_class = "ground";
  plot.polyline(profile, ground);

  if (options.label_forbidden_intervals) {
    plot::TextStyle ts{11.0, "#8b0000", plot::TextAnchor::middle, 0.0, -10.0, "forbidden-label"};
    for (const terrain::ForbiddenInterval& fi : terrain.forbidden()) {
      if (fi.label.empty()) continue;
      const double x = 0.5 * (fi.from + fi.to);
      const double y = std::max({terrain.groundHeight(fi.from), terrain.groundHeight(x),
                                 terrain.groundHeight(fi.to)});
      plot.text({x, y}, fi.label, ts);
    }
  }
}

std::pair<double, double> viewXBounds(const terrain::Terrain& terrain, const SvgView& view) {
  if (view.x_range) return {view.x_range->min, view.x_range->max};
  double x_lo = terrain.xMin(), x_hi = terrain.xMax();
  if (!(x_hi > x_lo)) x_hi = x_lo + 1.0;
  const double x_pad = 0.01 * (x_hi - x_lo);
  return {x_lo - x_pad, x_hi + x_pad};
}

std::pair<double, double> groundExtent(const terrain::Terrain& terrain, double x_lo, double x_hi) {
  const double a = std::max(x_lo, terrain.xMin()), b = std::min(x_hi, terrain.xMax());
  if (!(a <= b)) return {terrain.yMin(), terrain.yMax()};
  double lo = std::min(terrain.groundHeight(a), terrain.groundHeight(b)), hi = std::max(terrain.groundHeight(a), terrain.groundHeight(b));
  for (const Point& p : terrain.profile())
    if (p.x >= a && p.x <= b) {  // both sides of a vertical step
      lo = std::min(lo, p.y);
      hi = std::max(hi, p.y);
    }
  return {lo, hi};
}

namespace {
/// True if the obstacle reaches into [x_lo, x_hi].
bool obstacleInView(const Polygon& poly, double x_lo, double x_hi) {
  return std::any_of(poly.begin(), poly.end(), [&](const Point& p) { return p.x >= x_lo; }) &&
         std::any_of(poly.begin(), poly.end(), [&](const Point& p) { return p.x <= x_hi; });
}
}  // namespace

plot::SvgPlot plotTerrain(const terrain::Terrain& terrain, const terrain::Segmentation& seg,
                    const TerrainPlotOptions& options) {
  const auto [x_lo, x_hi] = viewXBounds(terrain, options.view);
  // The whole terrain unless the view narrows it; obstacles in view are never cut off.
  double y_lo = terrain.yMin(), y_ground = terrain.yMax();
  if (options.view.x_range) std::tie(y_lo, y_ground) = groundExtent(terrain, x_lo, x_hi);
  double y_hi = options.y_top ? std::max(y_ground, *options.y_top) : y_ground + options.body_headroom;
  for (const Polygon& poly : terrain.obstacles()) {
    if (options.view.x_range && !obstacleInView(poly, x_lo, x_hi)) continue;
    for (const Point& p : poly) {
      y_lo = std::min(y_lo, p.y);
      y_hi = std::max(y_hi, p.y);
    }
  }
  if (!(y_hi > y_lo)) y_hi = y_lo + 1.0;
  // Room below the lowest ground for the ground shading.
  const double y_pad = 0.08 * (y_hi - y_lo);

  plot::PlotOptions po;
  po.width_px = options.width_px;
  po.vertical_exaggeration = options.vertical_exaggeration;
  po.min_plot_height_px = options.min_plot_height_px;
  po.max_plot_height_px = options.max_plot_height_px;
  if (options.view.true_aspect) {
    po.vertical_exaggeration = 1.0;
    po.min_plot_height_px = 1.0;
    po.max_plot_height_px = kTrueAspectMaxPx;
  }
  po.title = options.title.empty() ? "terrain " + terrain.name() : options.title;
  po.legend = options.legend;
  plot::SvgPlot plot(x_lo, x_hi, y_lo - y_pad, y_hi, po);
  drawTerrain(plot, terrain, seg, options.draw);

  plot.addLegendEntry("allowed", stretchStyle(kAllowedColour, 5.0, {}));
  for (terrain::ForbidReason r : {terrain::ForbidReason::forbidden, terrain::ForbidReason::obstacle, terrain::ForbidReason::height,
                         terrain::ForbidReason::slope, terrain::ForbidReason::edge}) {
    const bool present = std::any_of(seg.forbidden.begin(), seg.forbidden.end(),
                                     [r](const terrain::ForbiddenStretch& f) { return f.reason == r; });
    if (present) plot.addLegendEntry(reasonLabel(r), stretchStyle(forbidColour(r), 5.0, {}));
  }
  if (!terrain.obstacles().empty()) {
    plot::Style s;
    s.stroke = std::string(kObstacleStrokeColour);
    s.fill = std::string(kObstacleFillColour);
    plot.addLegendEntry("obstacle", s, plot::MarkerShape::square);
  }
  return plot;
}

}  // namespace slipstep::render
