#include <slipstep/render/campaign_svg.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <slipstep/plot/svg_plot.hpp>

namespace slipstep::render {
namespace {

using plot::Style;
using plot::Point;

constexpr const char* kFamilyColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};


std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f%%", 100 * v);
  return buf;
}

// Roughness in the unit that reads best for the robot's range (mm below 1 cm, else cm).
std::pair<double, std::string> roughnessUnit(double max_sigma) {
  return max_sigma < 0.01 + 1e-12 ? std::pair<double, std::string>{1000.0, "mm"} : std::pair<double, std::string>{100.0, "cm"};
}

std::unique_ptr<plot::SvgPlot> ratePanel(const io::Json& robot) {
  double s_max = 0.0;
  for (const io::Json& row : robot.at("rows")) s_max = std::max(s_max, row.at("roughness").get<double>());
  for (const io::Json& t : robot.at("targets")) s_max = std::max(s_max, t.at("roughness_at_most").get<double>());
  const auto [scale, unit] = roughnessUnit(s_max);
  const double x_hi = std::max(1e-9, s_max * scale * 1.1);
  plot::PlotOptions o;
  o.width_px = 800;
  o.min_plot_height_px = o.max_plot_height_px = 260;
  o.note_exaggeration = false;
  o.x_label = "roughness sigma [" + unit + "]";
  o.y_label = "success rate";
  o.legend = plot::LegendPlacement::below;
  const std::string rate = robot.at("rate").is_number() ? percent(robot.at("rate").get<double>()) : "n/a";
  o.title = robot.at("robot").get<std::string>() + ": " + std::to_string(robot.at("successes").get<std::size_t>()) + " of " +
            std::to_string(robot.at("runs").get<std::size_t>()) + " runs succeed (" + rate + ")";
  auto p = std::make_unique<plot::SvgPlot>(0.0, x_hi, 0.0, 1.05, o);
  std::map<std::string, std::vector<Point>> by_family;
  std::vector<std::string> order;
  for (const io::Json& row : robot.at("rows")) {
    if (!row.at("rate").is_number()) continue;
    const std::string f = row.at("family").get<std::string>();
    if (!by_family.count(f)) order.push_back(f);
    by_family[f].push_back({row.at("roughness").get<double>() * scale, row.at("rate").get<double>()});
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::string colour = kFamilyColours[i % std::size(kFamilyColours)];
    std::vector<Point>& pts = by_family[order[i]];
    std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    const Style s = plot::strokeStyle(colour, 2.0, "", "rate");
    p->polyline(pts, s);
    for (const Point& q : pts) p->marker(q, plot::MarkerShape::circle, 4.0, plot::strokeStyle(colour, 1.5, "", "rate"));
    p->addLegendEntry(order[i], s, plot::MarkerShape::circle);
  }
  bool target_legend = false;
  for (const io::Json& t : robot.at("targets")) {
    const double x = t.at("roughness_at_most").get<double>() * scale, y = t.at("rate_at_least").get<double>();
    const Style s = plot::strokeStyle("#555555", 1.5, "6 3", "target");
    p->polyline({{0.0, y}, {x, y}, {x, 0.0}}, s);
    const bool met = t.at("met").get<bool>();
    plot::TextStyle ts;
    ts.size_px = 11;
    ts.dy_px = -4;
    ts.colour = met ? "#2ca02c" : "#d62728";
    p->text({0.02 * x_hi, y}, std::string(met ? "met: " : "missed: ") + t.at("text").get<std::string>(), ts);
    if (!target_legend) p->addLegendEntry("target", s);
    target_legend = true;
  }
  return p;
}

std::unique_ptr<plot::SvgPlot> failurePanel(const io::Json& robot) {
  std::map<std::string, int> counts;
  for (const io::Json& row : robot.at("rows"))
    for (const auto& [reason, n] : row.at("failures").items()) counts[reason] += n.get<int>();
  std::vector<std::pair<std::string, int>> v(counts.begin(), counts.end());
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second != b.second ? a.second > b.second : a.first < b.first; });
  const double n_max = v.empty() ? 1.0 : static_cast<double>(v.front().second);
  const double rows = std::max<double>(1.0, static_cast<double>(v.size()));
  plot::PlotOptions o;
  o.width_px = 800;
  o.min_plot_height_px = o.max_plot_height_px = std::max(60.0, 22.0 * rows);
  o.note_exaggeration = false;
  o.grid = false;
  o.margins.left = 64;
  o.x_label = "failed runs";
  o.y_label = "";
  o.title = v.empty() ? robot.at("robot").get<std::string>() + ": no failures" : robot.at("robot").get<std::string>() + ": why runs fail";
  auto p = std::make_unique<plot::SvgPlot>(0.0, n_max * 1.6, 0.0, rows, o);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double y0 = rows - static_cast<double>(i) - 0.85, y1 = rows - static_cast<double>(i) - 0.15;
    const double x1 = static_cast<double>(v[i].second);
    Style s = plot::strokeStyle("#d62728", 1.0, "", "failure-bar");
    s.fill = "#f4a6a6";
    p->polygon({{0.0, y0}, {x1, y0}, {x1, y1}, {0.0, y1}}, s);
    plot::TextStyle ts;
    ts.size_px = 11;
    ts.dx_px = 4;
    ts.dy_px = 4;
    p->text({x1, 0.5 * (y0 + y1)}, v[i].first + " (" + std::to_string(v[i].second) + ")", ts);
  }
  return p;
}

}  // namespace

std::string campaignSvg(const io::Json& summary) {
  std::vector<std::unique_ptr<plot::SvgPlot>> plots;
  std::vector<std::pair<const plot::SvgPlot*, std::string>> panels;
  std::size_t i = 0;
  for (const io::Json& robot : summary.at("robots")) {
    plots.push_back(ratePanel(robot));
    panels.emplace_back(plots.back().get(), "rate-" + std::to_string(i));
    plots.push_back(failurePanel(robot));
    panels.emplace_back(plots.back().get(), "failures-" + std::to_string(i));
    ++i;
  }
  return plot::stackPlots(panels);
}

}  // namespace slipstep::render
