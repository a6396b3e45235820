#include <slipstep/render/execution_svg.hpp>

#include <slipstep/plot/svg_plot.hpp>
#include <slipstep/render/plan_svg.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace slipstep::render {
namespace {

constexpr const char* kTouchdownColour = "#202020";
constexpr const char* kTakeoffColour = "#2ca02c";
constexpr std::array<const char*, 4> kLegColours{"#1f77b4", "#ff7f0e", "#9467bd", "#8c564b"};  // left, right, ...
constexpr const char* kBadColour = "#d62728";
constexpr const char* kFootholdErrorColour = "#2ca02c";
constexpr const char* kApexHeightErrorColour = "#1f3fd6";
constexpr const char* kApexSpeedErrorColour = "#9467bd";
constexpr double kErrorPanelPx = 200.0;
constexpr double kStickWidthPx = 1.2;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string legName(const std::string& contact, std::size_t k) {
  const std::string n = lower(contact);
  auto ends = [&](const char* suffix) {
    const std::string s(suffix);
    return n.size() >= s.size() && n.compare(n.size() - s.size(), s.size(), s) == 0;
  };
  if (ends("_l") || n.find("left") != std::string::npos) return "left";
  if (ends("_r") || n.find("right") != std::string::npos) return "right";
  return "leg " + std::to_string(k + 1);
}

std::string classWord(const std::string& leg_name) {
  std::string s;
  for (char c : leg_name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  return s;
}

// "2%", "2.5%": a tolerance as a person reads it.
std::string tolerancePercent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g%%", 100.0 * fraction);
  return buf;
}

struct Extent {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
};

Extent extentOf(const execution::StickFigure& f) {
  Extent e;
  for (const auto& [a, b] : f.links) {
    e.lo = std::min({e.lo, a.x(), b.x()});
    e.hi = std::max({e.hi, a.x(), b.x()});
  }
  return e;
}

double overlap(const Extent& a, const Extent& b) { return std::max(0.0, std::min(a.hi, b.hi) - std::max(a.lo, b.lo)); }

// The error panel: per executed step its three relative errors (in %) against the tolerances.
plot::SvgPlot errorPanel(const execution::ExecutionResult& r, const execution::ExecutionTolerance& tol, double width_px) {
  struct Series {
    const char* label;
    const char* css;
    const char* colour;
    double tolerance;
    double execution::ExecutedStep::*value;
    execution::StepReached needs;  // a failed step that did not get this far has no such error
  };
  using execution::StepReached;
  const std::array<Series, 3> series{{
      {"foothold error / l0", "error-foothold", kFootholdErrorColour, tol.foothold,
       &execution::ExecutedStep::foothold_error_rel, StepReached::touch_down},
      {"apex height error (relative)", "error-apex-height", kApexHeightErrorColour, tol.apex_height,
       &execution::ExecutedStep::apex_height_error_rel, StepReached::take_off},
      {"apex speed error (relative)", "error-apex-speed", kApexSpeedErrorColour, tol.apex_speed,
       &execution::ExecutedStep::apex_speed_error_rel, StepReached::take_off},
  }};
  double lo = 0.0, hi = 0.0;
  for (const Series& s : series) {
    if (std::isfinite(s.tolerance)) {
      lo = std::min(lo, -100.0 * s.tolerance);
      hi = std::max(hi, 100.0 * s.tolerance);
    }
    for (const execution::ExecutedStep& st : r.steps) {
      const double v = 100.0 * (st.*s.value);
      if (!std::isfinite(v) || st.reached < s.needs) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(hi > lo)) lo = -1.0, hi = 1.0;
  const double pad = 0.1 * (hi - lo);
  const double n = std::max<double>(1.0, static_cast<double>(r.steps.size()));

  plot::PlotOptions po;
  po.width_px = width_px;
  po.min_plot_height_px = po.max_plot_height_px = kErrorPanelPx;
  po.note_exaggeration = false;  // percent against the step number
  po.x_tick_min_step = 1.0;      // steps are whole numbers
  po.title = "errors of each step against the tolerance (within: inside the lines)";
  po.x_label = "step";
  po.y_label = "error [%]";
  plot::SvgPlot plot(0.5, n + 0.5, lo - pad, hi + pad, po);

  // The tightest tolerance as a band, every distinct one as a pair of lines with its label.
  double tightest = std::numeric_limits<double>::infinity();
  std::map<double, std::string> lines;  // tolerance -> what it bounds
  for (const Series& s : series) {
    if (!std::isfinite(s.tolerance)) continue;
    tightest = std::min(tightest, s.tolerance);
    std::string& names = lines[s.tolerance];
    const std::string what = std::string(s.label).substr(0, std::string(s.label).find(" error"));
    names += (names.empty() ? "" : ", ") + what;
  }
  if (std::isfinite(tightest)) {
    plot::Style band = plot::strokeStyle("none", 0.0, {}, "tolerance-band");
    band.fill = "#e3f2e1";
    const double t = 100.0 * tightest;
    plot.polygon({{plot.xMin(), -t}, {plot.xMax(), -t}, {plot.xMax(), t}, {plot.xMin(), t}}, band);
    plot.addLegendEntry("within the tightest tolerance (" + tolerancePercent(tightest) + ")", band, plot::MarkerShape::square);
  }
  const plot::Style line = plot::strokeStyle("#555555", 1.0, "6 3", "tolerance");
  plot::TextStyle label;
  label.size_px = 10.0;
  label.colour = "#333333";
  label.anchor = plot::TextAnchor::end;
  label.dx_px = -4.0;
  label.css_class = "tolerance-label";
  for (const auto& [t, names] : lines) {
    for (double sign : {1.0, -1.0}) plot.line({plot.xMin(), sign * 100.0 * t}, {plot.xMax(), sign * 100.0 * t}, line);
    label.dy_px = -3.0;
    plot.text({plot.xMax(), 100.0 * t}, "+" + tolerancePercent(t) + ": " + names, label);
    label.dy_px = 11.0;
    plot.text({plot.xMax(), -100.0 * t}, "-" + tolerancePercent(t) + ": " + names, label);
  }
  if (!lines.empty()) plot.addLegendEntry("tolerance (ExecutionTolerance)", line);

  for (const Series& s : series) {
    const plot::Style path = plot::strokeStyle(s.colour, 1.2, {}, std::string(s.css) + "-line");
    plot::Style in = plot::strokeStyle(s.colour, 1.2, {}, s.css);
    in.fill = s.colour;
    plot::Style out = plot::strokeStyle(s.colour, 1.6, {}, std::string(s.css) + " out-of-tolerance");
    out.fill = "white";
    std::vector<terrain::Point> pts;
    for (const execution::ExecutedStep& st : r.steps) {
      const double v = st.*s.value;
      if (!std::isfinite(v) || st.reached < s.needs) continue;
      pts.push_back({st.index + 1.0, 100.0 * v});
    }
    plot.polyline(pts, path);
    for (const execution::ExecutedStep& st : r.steps) {
      const double v = st.*s.value;
      if (!std::isfinite(v) || st.reached < s.needs) continue;
      const bool within = std::fabs(v) <= s.tolerance;
      plot.circle({st.index + 1.0, 100.0 * v}, 3.5, within ? in : out);
    }
    plot.addLegendEntry(s.label, in, plot::MarkerShape::circle);
  }
  plot::Style open = plot::strokeStyle("#555555", 1.6, {}, "out-of-tolerance");
  open.fill = "white";
  plot.addLegendEntry("outside its tolerance", open, plot::MarkerShape::circle);
  return plot;
}

}  // namespace

ModelLegs modelLegs(const multibody::Model& model) {
  ModelLegs legs;
  legs.leg_of_link.assign(static_cast<std::size_t>(model.numLinks()), -1);
  if (model.numContacts() < 2) return legs;
  // Each foot's chain of links up to the root; the links all chains share are the body.
  std::vector<std::vector<int>> chains;
  for (int c = 0; c < model.numContacts(); ++c) {
    std::vector<int> chain;
    for (int l = model.point(model.contact(c).point).link; l >= 0; l = model.parent(l)) chain.push_back(l);
    chains.push_back(std::move(chain));
  }
  std::set<int> shared(chains.front().begin(), chains.front().end());
  for (const auto& chain : chains) {
    std::set<int> both;
    for (int l : chain)
      if (shared.count(l)) both.insert(l);
    shared = std::move(both);
  }
  for (std::size_t c = 0; c < chains.size(); ++c) {
    legs.names.push_back(legName(model.contact(static_cast<int>(c)).name, c));
    for (int l : chains[c])
      if (!shared.count(l)) legs.leg_of_link[static_cast<std::size_t>(l)] = static_cast<int>(c);
  }
  return legs;
}

std::vector<std::size_t> selectFigures(const std::vector<execution::StickFigure>& figures, double max_overlap,
                                       double pad, double x_lo, double x_hi) {
  std::vector<std::size_t> chosen;
  std::vector<Extent> drawn;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const execution::StickFigure& f = figures[i];
    if (f.event == "start" || f.links.empty()) continue;
    Extent e = extentOf(f);
    if (!(e.hi >= e.lo)) continue;
    e.lo -= pad;
    e.hi += pad;
    if (e.hi < x_lo || e.lo > x_hi) continue;
    const bool clear = std::all_of(drawn.begin(), drawn.end(), [&](const Extent& d) {
      return overlap(e, d) <= max_overlap * std::min(e.hi - e.lo, d.hi - d.lo);
    });
    if (!clear) continue;
    chosen.push_back(i);
    drawn.push_back(e);
  }
  return chosen;
}

std::string executionSvg(const terrain::TerrainSpec& terrain_spec, const io::PlanDocument& plan,
                         const execution::ExecutionResult& r, const std::string& model_name,
                         const ExecutionSvgOptions& options) {
  const planner::World world(terrain_spec, plan.slip.spec(), 0.1);
  planner::Plan p;
  p.status = planner::PlanStatus::reached;
  p.steps = plan.steps;
  PlanPlotOptions po;
  po.terrain.width_px = options.width_px;
  po.terrain.view = options.view;
  // Not a structured binding: clang 14 (the sanitizer build) cannot capture one in a lambda.
  const std::pair<double, double> x_bounds = viewXBounds(world.terrain(), options.view);
  const double x_lo = x_bounds.first, x_hi = x_bounds.second;
  auto inView = [&](double x) { return x >= x_lo && x <= x_hi; };
  // Tall enough for the stick figures too (a trunk can reach above the CoM's apex).
  double body_top = -std::numeric_limits<double>::infinity(), figure_top = body_top;
  for (const auto& s : plan.steps) {
    if (inView(s.apex.x)) body_top = std::max(body_top, s.apex.y);
    if (inView(s.next_apex.x)) body_top = std::max(body_top, s.next_apex.y);
  }
  for (const auto& f : r.figures)
    for (const auto& [a, b] : f.links) {
      if (inView(a.x())) figure_top = std::max(figure_top, a.y());
      if (inView(b.x())) figure_top = std::max(figure_top, b.y());
    }
  po.margin = std::isfinite(body_top) && std::isfinite(figure_top) ? std::max(0.05, figure_top - body_top + 0.05) : 0.05;
  po.terrain.vertical_exaggeration = 1.0;
  po.terrain.title = "execution of a " + std::to_string(plan.steps.size()) + "-step plan on " + model_name + ": " +
                     std::string(execution::toString(r.status));
  po.draw.legs = false;
  plot::SvgPlot plot = plotPlan(world, p, po);

  std::vector<terrain::Point> com;
  for (const auto& c : r.com_path) com.push_back({c[1], c[2]});
  const plot::Style cs = plot::strokeStyle("#d62728", 1.4, {}, "com-path");
  if (com.size() >= 2) plot.polyline(com, cs);
  plot.addLegendEntry("robot CoM (" + model_name + ")", cs);

  // Stick figures, thinned so none overprints another (selectFigures).
  const double pad = kStickWidthPx / plot.scaleX();
  const std::vector<std::size_t> chosen = selectFigures(r.figures, options.figure_overlap, pad, plot.xMin(), plot.xMax());
  const plot::Style td = plot::strokeStyle(kTouchdownColour, kStickWidthPx, {}, "stick");
  const plot::Style to = plot::strokeStyle(kTakeoffColour, kStickWidthPx, {}, "stick stick-takeoff");
  const bool has_legs = !options.legs.names.empty();
  auto legStyle = [&](int leg, bool takeoff) {
    const std::string name = classWord(options.legs.names[static_cast<std::size_t>(leg)]);
    return plot::strokeStyle(kLegColours[static_cast<std::size_t>(leg) % kLegColours.size()], kStickWidthPx + 0.4,
                             takeoff ? "5 2" : "", std::string("stick stick-leg-") + name + (takeoff ? " stick-takeoff" : ""));
  };
  bool any_td = false, any_to = false;
  for (std::size_t i : chosen) {
    const execution::StickFigure& f = r.figures[i];
    const bool takeoff = f.event == "take_off";
    (takeoff ? any_to : any_td) = true;
    plot.beginGroup(takeoff ? "stick-figure stick-figure-takeoff" : "stick-figure stick-figure-touchdown");
    for (std::size_t k = 0; k < f.links.size(); ++k) {
      const int leg = has_legs && k < options.legs.leg_of_link.size() ? options.legs.leg_of_link[k] : -1;
      const plot::Style st = leg >= 0 ? legStyle(leg, takeoff) : takeoff ? to : td;
      plot.line({f.links[k].first.x(), f.links[k].first.y()}, {f.links[k].second.x(), f.links[k].second.y()}, st);
    }
    plot.endGroup();
  }
  if (any_td) plot.addLegendEntry("robot at touch-down", td);
  if (any_to) plot.addLegendEntry("robot at take-off", to);
  if (has_legs && (any_td || any_to))
    for (std::size_t leg = 0; leg < options.legs.names.size(); ++leg)
      plot.addLegendEntry(options.legs.names[leg] + " leg (dashed at take-off)", legStyle(static_cast<int>(leg), false));
  if (chosen.size() < static_cast<std::size_t>(std::count_if(r.figures.begin(), r.figures.end(),
                                                             [](const auto& f) { return f.event != "start"; }))) {
    plot::TextStyle note;
    note.size_px = 11.0;
    note.colour = "#555555";
    note.anchor = plot::TextAnchor::end;
    note.css_class = "figure-note";
    plot.textAt({plot.plotRight() - 4.0, plot.plotTop() + 14.0},
                "stick figures: " + std::to_string(chosen.size()) + " drawn, the others would overprint them", note);
  }

  // Numbers, and the footholds of steps out of tolerance or on forbidden ground.
  drawStepNumbers(plot, plan.steps);
  const plot::Style bad = plot::strokeStyle(kBadColour, 2.4, {}, "bad-foothold");
  bool any_bad = false;
  for (const execution::ExecutedStep& s : r.steps) {
    if (s.within_tolerance && !s.foothold_forbidden) continue;
    if (s.reached < execution::StepReached::touch_down) continue;  // no foothold
    if (!std::isfinite(s.foothold_achieved.x) || !std::isfinite(s.foothold_achieved.y)) continue;
    if (!inView(s.foothold_achieved.x)) continue;
    plot.marker({s.foothold_achieved.x, s.foothold_achieved.y}, plot::MarkerShape::x, 8.0, bad);
    any_bad = true;
  }
  if (any_bad) plot.addLegendEntry("bad step: out of tolerance or on forbidden ground", bad, plot::MarkerShape::x);

  const plot::SvgPlot errors = errorPanel(r, options.tolerance, options.width_px);
  return plot::stackPlots({{&plot, "execution"}, {&errors, "errors"}});
}

void writeExecutionSvg(const std::string& file, const terrain::TerrainSpec& terrain, const io::PlanDocument& plan,
                       const execution::ExecutionResult& r, const std::string& model_name,
                       const ExecutionSvgOptions& options) {
  const std::string svg = executionSvg(terrain, plan, r, model_name, options);
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot open '" + file + "' for writing: " + std::strerror(errno));
  const bool ok = std::fwrite(svg.data(), 1, svg.size(), f) == svg.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write '" + file + "': " + std::strerror(errno));
}

}  // namespace slipstep::render
