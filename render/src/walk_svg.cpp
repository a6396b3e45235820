// The walk's SVG (Garofalo-Ott Figs 7-14 in one picture): CoM height against time with the SLIP
// reference, the virtual spring forces, the energy, and the VLO Poincare section.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <slipstep/plot/svg_plot.hpp>

#include <slipstep/render/walk_svg.hpp>

namespace slipstep::render {
namespace {

using plot::MarkerShape;
using plot::Point;
using plot::Style;

constexpr double kWalkWidthPx = 1200.0;
constexpr double kPanelPx = 200.0;
constexpr const char* kRobotColour = "#1f3fd6";
constexpr const char* kSlipColour = "#d62728";
constexpr const char* kLeftColour = "#1f77b4";
constexpr const char* kRightColour = "#ff7f0e";
constexpr const char* kWalkTargetColour = "#2ca02c";
// Room left of every panel for the tick labels and the rotated axis label beside them (the
// section's heights need four decimals); the same for all four so the time axes line up.
constexpr double kLeftMarginPx = 80.0;
// The series are sampled every record_dt (thousands of points per panel): what is drawn is
// simplified to within a third of a pixel (Douglas-Peucker) and written to 0.1 px, which
// changes nothing a screen or a printer shows and keeps a 30-step walk's SVG small. What is
// computed (and written to the CSV) is untouched.
constexpr double kSimplifyPx = 0.3;
constexpr int kPointDecimals = 1;

plot::PlotOptions walkOptions() {
  plot::PlotOptions po;
  po.width_px = kWalkWidthPx;
  po.margins.left = kLeftMarginPx;
  po.simplify_px = kSimplifyPx;
  po.point_decimals = kPointDecimals;
  po.note_exaggeration = false;  // no panel has lengths on both axes
  return po;
}


struct Series {
  std::string label;
  plot::Style style;
  std::vector<Point> points;
};

// A panel of time series; the y range covers every finite point with a margin.
plot::SvgPlot timePanel(const std::string& title, const std::string& y_label, double t_end,
                           const std::vector<Series>& series, const std::vector<double>& extra_y = {}) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& s : series)
    for (const Point& p : s.points)
      if (std::isfinite(p.y)) {
        lo = std::min(lo, p.y);
        hi = std::max(hi, p.y);
      }
  for (double y : extra_y) {
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  const double pad = std::max(0.08 * (hi - lo), 1e-3 * std::max(1.0, std::fabs(hi)));
  plot::PlotOptions po = walkOptions();
  po.min_plot_height_px = po.max_plot_height_px = kPanelPx;
  po.title = title;
  po.x_label = "t [s]";
  po.y_label = y_label;
  plot::SvgPlot plot(0.0, std::max(t_end, 1e-3), lo - pad, hi + pad, po);
  for (const Series& s : series) {
    plot.polyline(s.points, s.style);
    plot.addLegendEntry(s.label, s.style);
  }
  return plot;
}

}  // namespace

std::string walkSvg(const io::WalkRun& run) {
  const bool robot = run.robot.has_value();
  const double t_end = robot ? run.robot->t_final : run.slip.final_state.t;
  const std::string who = robot ? run.model_name + " (" + std::string(toString(run.request.options.controller)) + ")"
                                : std::string("bipedal SLIP");

  Series robot_y{who + " CoM", plot::strokeStyle(kRobotColour, 1.4, "", "robot-com"), {}};
  Series slip_y{robot ? "SLIP from the same VLO start" : "SLIP CoM", plot::strokeStyle(kSlipColour, 1.2, robot ? "6 3" : "", "slip-com"), {}};
  Series left{"left leg (vertical)", plot::strokeStyle(kLeftColour, 1.2, "", "spring-left"), {}};
  Series right{"right leg (vertical)", plot::strokeStyle(kRightColour, 1.2, "", "spring-right"), {}};
  Series e_slip{"SLIP energy at the CoM state (eq 15 regulates it)", plot::strokeStyle(kRobotColour, 1.3, "", "slip-energy"), {}};
  Series e_robot{"robot total energy", plot::strokeStyle("#7f7f7f", 1.0, "4 2", "robot-energy"), {}};
  for (const auto& s : run.slip.samples) slip_y.points.push_back({s.t, s.x.y()});
  if (robot) {
    for (const auto& s : run.robot->samples) {
      robot_y.points.push_back({s.t, s.com.y()});
      left.points.push_back({s.t, s.spring_left.y()});
      right.points.push_back({s.t, s.spring_right.y()});
      e_slip.points.push_back({s.t, s.slip_energy});
      e_robot.points.push_back({s.t, s.energy});
    }
  } else {
    for (const auto& s : run.slip.samples) {
      left.points.push_back({s.t, s.f_left.y()});
      right.points.push_back({s.t, s.f_right.y()});
      e_slip.points.push_back({s.t, s.energy});
    }
  }
  std::vector<Series> heights;
  if (robot) heights.push_back(robot_y);
  heights.push_back(slip_y);
  plot::SvgPlot height = timePanel("CoM height (Fig 7): " + who + ", k_E = " + io::Json(run.request.options.k_E).dump() + " 1/s",
                                      "y_G [m]", t_end, heights);
  plot::SvgPlot springs = timePanel(robot ? "virtual spring forces on the CoM (Figs 9, 10)" : "leg forces (Fig 8)",
                                       "f_y [N]", t_end, {left, right});
  std::vector<Series> energy{e_slip};
  if (robot) energy.push_back(e_robot);
  plot::SvgPlot en = timePanel("energy (Figs 11, 12)", "E [J]", t_end, energy, {run.request.options.energy_desired});
  const plot::Style target = plot::strokeStyle(kWalkTargetColour, 1.2, "6 4", "energy-desired");
  en.line({0.0, run.request.options.energy_desired}, {std::max(t_end, 1e-3), run.request.options.energy_desired}, target);
  en.addLegendEntry("E_d", target);

  // The section (Figs 13, 14): every VLO crossing, joined in order, and the SLIP's fixed point.
  std::vector<Point> pts;
  if (robot)
    for (const auto& c : run.robot->vlo) pts.push_back({c.velocity_angle, c.height});
  else
    for (const auto& c : run.slip.vlo) pts.push_back({c.velocity_angle, c.height});
  const bipedal_slip::VloPoint fp = run.slip_fixed_point.point;
  double a_lo = fp.velocity_angle, a_hi = fp.velocity_angle, h_lo = fp.height, h_hi = fp.height;
  for (const Point& p : pts) {
    a_lo = std::min(a_lo, p.x);
    a_hi = std::max(a_hi, p.x);
    h_lo = std::min(h_lo, p.y);
    h_hi = std::max(h_hi, p.y);
  }
  // The basin's cells (template runs that asked for it): centres on the grid, half a spacing
  // either side.
  double da = 0.0, dh = 0.0;
  if (run.basin) {
    const bipedal_slip::VloBasinGrid& g = run.basin->grid;
    da = g.n_angle > 1 ? (g.angle_max - g.angle_min) / (g.n_angle - 1) : 0.01;
    dh = g.n_height > 1 ? (g.height_max - g.height_min) / (g.n_height - 1) : 0.001;
    a_lo = std::min(a_lo, g.angle_min - da / 2);
    a_hi = std::max(a_hi, g.angle_max + da / 2);
    h_lo = std::min(h_lo, g.height_min - dh / 2);
    h_hi = std::max(h_hi, g.height_max + dh / 2);
  }
  const double pa = std::max(0.1 * (a_hi - a_lo), 0.005), ph = std::max(0.1 * (h_hi - h_lo), 0.002);
  plot::PlotOptions po = walkOptions();
  po.min_plot_height_px = po.max_plot_height_px = 2.0 * kPanelPx;
  po.vertical_exaggeration = 1e6;  // the two axes have different units: fill the panel
  po.title = "Poincare section at VLO (Figs 13, 14)";
  po.x_label = "velocity angle [rad]";
  po.y_label = "CoM height [m]";
  plot::SvgPlot section(a_lo - pa, a_hi + pa, h_lo - ph, h_hi + ph, po);
  if (run.basin) {
    plot::Style cell = plot::strokeStyle("none", 0.0, "", "basin-cell");
    cell.fill = "#b7e4b0";
    for (const bipedal_slip::VloBasinCell& c : run.basin->cells) {
      if (c.outcome != bipedal_slip::VloBasinOutcome::converged) continue;
      const double a = c.start.velocity_angle, h = c.start.height;
      section.polygon({{a - da / 2, h - dh / 2}, {a + da / 2, h - dh / 2}, {a + da / 2, h + dh / 2}, {a - da / 2, h + dh / 2}},
                      cell);
    }
    section.addLegendEntry("basin of attraction (" + std::to_string(run.basin->converged) + " of " +
                               std::to_string(run.basin->cells.size()) + " cells converge)",
                           cell, plot::MarkerShape::square);
  }
  const plot::Style path = plot::strokeStyle(kRobotColour, 1.0, "", "section-path");
  section.polyline(pts, path);
  plot::Style dot = plot::strokeStyle(kRobotColour, 1.0, "", "section-crossing");
  dot.fill = kRobotColour;
  for (const Point& p : pts) section.circle(p, 2.5, dot);
  if (!pts.empty()) {
    plot::Style last = plot::strokeStyle("black", 1.5, "", "section-last");
    section.marker(pts.back(), plot::MarkerShape::cross, 6.0, last);
    section.addLegendEntry("last crossing", last, plot::MarkerShape::cross);
  }
  plot::Style slip_fp = plot::strokeStyle(kSlipColour, 2.0, "", "slip-fixed-point");
  section.circle({fp.velocity_angle, fp.height}, 7.0, slip_fp);
  section.addLegendEntry(who + " VLO crossings", dot, plot::MarkerShape::circle);
  section.addLegendEntry("SLIP fixed point", slip_fp, plot::MarkerShape::circle);

  return plot::stackPlots({{&height, "height"}, {&springs, "springs"}, {&en, "energy"}, {&section, "section"}});
}

}  // namespace slipstep::render
