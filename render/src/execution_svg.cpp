#include <slipstep/render/execution_svg.hpp>

#include <slipstep/plot/svg_plot.hpp>
#include <slipstep/render/plan_svg.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace slipstep::render {

void writeExecutionSvg(const std::string& file, const terrain::TerrainSpec& terrain_spec, const io::PlanDocument& plan,
                       const execution::ExecutionResult& r, const std::string& model_name) {
  const planner::World world(terrain_spec, plan.slip.spec(), 0.1);
  planner::Plan p;
  p.status = planner::PlanStatus::reached;
  p.steps = plan.steps;
  PlanPlotOptions po;
  // Tall enough for the stick figures too (a trunk can reach above the CoM's apex).
  double body_top = -std::numeric_limits<double>::infinity(), figure_top = body_top;
  for (const auto& s : plan.steps) body_top = std::max({body_top, s.apex.y, s.next_apex.y});
  for (const auto& f : r.figures)
    for (const auto& [a, b] : f.links) figure_top = std::max({figure_top, a.y(), b.y()});
  po.margin = std::isfinite(body_top) && std::isfinite(figure_top) ? std::max(0.05, figure_top - body_top + 0.05) : 0.05;
  po.terrain.vertical_exaggeration = 1.0;
  po.terrain.title = "execution of a " + std::to_string(plan.steps.size()) + "-step plan on " + model_name + ": " +
                     std::string(execution::toString(r.status));
  po.draw.legs = false;
  plot::SvgPlot plot = plotPlan(world, p, po);
  std::vector<terrain::Point> com;
  for (const auto& c : r.com_path) com.push_back({c[1], c[2]});
  plot::Style cs;
  cs.stroke = "#d62728";
  cs.stroke_width = 1.4;
  cs.css_class = "com-path";
  if (com.size() >= 2) plot.polyline(com, cs);
  plot.addLegendEntry("robot CoM (" + model_name + ")", cs);
  plot::Style ls;
  ls.stroke = "#202020";
  ls.stroke_width = 1.2;
  ls.css_class = "stick";
  plot::Style lso = ls;
  lso.stroke = "#2ca02c";
  lso.css_class = "stick stick-takeoff";
  for (const auto& f : r.figures) {
    if (f.event == "start") continue;
    const plot::Style& st = f.event == "take_off" ? lso : ls;
    for (const auto& [a, b] : f.links) plot.line({a.x(), a.y()}, {b.x(), b.y()}, st);
  }
  plot.addLegendEntry("robot at touch-down", ls);
  plot.addLegendEntry("robot at take-off", lso);
  plot.write(file);
}

}  // namespace slipstep::render
