// Tests of the drawings a roboticist reads (issue 20 part 4), from real runs of the bundled
// requests: the execution (stick figures that do not overprint, step numbers, a biped's legs
// in two colours, bad footholds marked, the error panel against the run's tolerance, the x
// range), the walk (its size for 30 steps, what is drawn within a pixel of what was computed,
// labels clear of each other) and the experiment (no "vertical scale" on its value panel).
// The SVG is read back by the tests' own XML parser (svg_xml.hpp).
#include "jobs/jobs.hpp"

#include <gtest/gtest.h>

#include <slipstep/execution/executor.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/walk_codec.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/regulation/regulation.hpp>
#include <slipstep/render/execution_svg.hpp>
#include <slipstep/render/experiment_svg.hpp>
#include <slipstep/render/walk_svg.hpp>

#include "svg_xml.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace svgtest;
using slipstep::plot::PixelPoint;
namespace ex = slipstep::execution;
namespace io = slipstep::io;
namespace jobs = slipstep::app::jobs;
namespace render = slipstep::render;

const std::string kData = SLIPSTEP_DATA_DIR;

struct Executed {
  io::PlanDocument plan;
  slipstep::multibody::Robot robot;
  ex::ExecutionResult result;
};

// Plan a bundled request for its model and run the plan on the internal plant, as
// `slipstep plan REQUEST -o PLAN && slipstep execute PLAN --engine internal` would.
Executed planAndExecute(const std::string& request) {
  const std::string file = kData + "/requests/" + request + ".json";
  io::PlanModel model;
  const slipstep::planner::PlanRequest req =
      io::readPlanRequest(io::readRequestFile(file), std::filesystem::path(file).parent_path().string(), nullptr, &model);
  const slipstep::planner::Plan plan = slipstep::planner::plan(req);
  if (plan.status != slipstep::planner::PlanStatus::reached) throw std::runtime_error(request + ": " + plan.message);
  model.file = std::filesystem::absolute(model.file).string();
  Executed e{io::planFromJson(io::planToJson(plan, req, model)), io::loadModelFile(model.file), {}};
  jobs::ExecuteInput in{e.plan, e.robot, *e.plan.terrain, true, nullptr, jobs::Engine::internal, std::nullopt};
  e.result = jobs::execute(in);
  return e;
}

const Executed& tamaddoniRough() {
  static const Executed e = planAndExecute("tamaddoni_rough");
  return e;
}
const Executed& garofaloRough() {
  static const Executed e = planAndExecute("garofalo5_rough");
  return e;
}

render::ExecutionSvgOptions optionsFor(const Executed& e) {
  render::ExecutionSvgOptions o;
  o.legs = render::modelLegs(e.robot.model);
  return o;
}

struct Extent {
  double lo, hi;
};

// The x extent [px] of every drawn stick figure (its group's lines, plus a pixel of stroke).
std::vector<Extent> figureExtents(const XmlDoc& doc) {
  std::vector<Extent> out;
  for (const auto& group : groupsOf(doc, "stick-figure")) {
    Extent e{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (const Element* l : group) {
      if (l->name != "line") continue;
      e.lo = std::min({e.lo, numberAttr(*l, "x1"), numberAttr(*l, "x2")});
      e.hi = std::max({e.hi, numberAttr(*l, "x1"), numberAttr(*l, "x2")});
    }
    out.push_back({e.lo - 1.0, e.hi + 1.0});
  }
  return out;
}

// Elements of class `cls` in the panel whose nested <svg> is the k-th (0-based).
std::vector<const Element*> inPanel(const XmlDoc& doc, std::size_t k, const std::string& cls) {
  const std::vector<std::size_t> panel = panelOf(doc);
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < doc.elements.size(); ++i)
    if (doc.elements[i].name == "svg" && doc.elements[i].depth == 1) roots.push_back(i);
  std::vector<const Element*> out;
  if (k >= roots.size()) return out;
  for (std::size_t i = 0; i < doc.elements.size(); ++i)
    if (panel[i] == roots[k] && hasClass(doc.elements[i], cls)) out.push_back(&doc.elements[i]);
  return out;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Executions

// The rule, on a synthetic run: figures side by side are all kept, a figure mostly on top of
// one drawn is skipped, "start" never drawn, one outside the range neither.
TEST(ExecutionSvgFigures, SelectionSkipsFiguresThatWouldOverprint) {
  auto fig = [](double x0, double x1, const char* event) {
    ex::StickFigure f;
    f.event = event;
    f.links = {{Eigen::Vector2d(x0, 0.0), Eigen::Vector2d(x1, 1.0)}};
    return f;
  };
  const std::vector<ex::StickFigure> figs{fig(0.0, 1.0, "start"),     fig(0.0, 1.0, "touch_down"),
                                          fig(0.9, 1.9, "take_off"),  // 10% over the last: kept
                                          fig(1.2, 2.2, "touch_down"),  // 70% over the last: skipped
                                          fig(2.05, 3.0, "take_off"), fig(10.0, 11.0, "touch_down")};
  EXPECT_EQ(render::selectFigures(figs, 0.2, 0.0, -1.0, 5.0), (std::vector<std::size_t>{1, 2, 4}));
  EXPECT_EQ(render::selectFigures(figs, 1.0, 0.0, -1.0, 20.0), (std::vector<std::size_t>{1, 2, 3, 4, 5}));
  // No overlap at all: the take-off at 0.9 touches the first; 1.2-2.2 is clear of it, 2.05 not of that.
  EXPECT_EQ(render::selectFigures(figs, 0.0, 0.0, -1.0, 5.0), (std::vector<std::size_t>{1, 3}));
  // A vertical figure on top of another: its stroke pad makes them overlap wholly.
  const std::vector<ex::StickFigure> upright{fig(1.0, 1.0, "touch_down"), fig(1.0, 1.0, "take_off")};
  EXPECT_EQ(render::selectFigures(upright, 0.2, 0.01, 0.0, 2.0).size(), 1u);
}

// The real 10-step run on rough ground: no two drawn figures' x extents overlap by more than
// the rule's 20% of the narrower; fewer figures than the run recorded; every step numbered.
TEST(ExecutionSvgFigures, TamaddoniRoughFiguresDoNotOverprint) {
  const Executed& e = tamaddoniRough();
  ASSERT_EQ(e.result.status, ex::ExecutionStatus::tracked) << e.result.message;
  const render::ExecutionSvgOptions o = optionsFor(e);
  EXPECT_TRUE(o.legs.names.empty()) << "a hopper has no left and right";
  const XmlDoc doc = parseXml(render::executionSvg(*e.plan.terrain, e.plan, e.result, e.robot.name, o));
  const std::vector<Extent> figs = figureExtents(doc);
  const auto recorded = std::count_if(e.result.figures.begin(), e.result.figures.end(),
                                      [](const ex::StickFigure& f) { return f.event != "start"; });
  ASSERT_GE(figs.size(), 5u);
  EXPECT_LT(static_cast<long>(figs.size()), recorded) << "the 3-link's figures overprint: some must go";
  for (std::size_t a = 0; a < figs.size(); ++a)
    for (std::size_t b = a + 1; b < figs.size(); ++b) {
      const double over = std::max(0.0, std::min(figs[a].hi, figs[b].hi) - std::max(figs[a].lo, figs[b].lo));
      const double narrower = std::min(figs[a].hi - figs[a].lo, figs[b].hi - figs[b].lo);
      EXPECT_LE(over, o.figure_overlap * narrower + 0.05) << "figures " << a << " and " << b;
    }
  // Step numbers 1..n, none overlapping another.
  EXPECT_EQ(countWhere(doc, [](const Element& el) { return hasClass(el, "step-number"); }), e.plan.steps.size());
  EXPECT_EQ(overlappingTexts(doc, {"step-number"}), std::vector<std::string>{});
  // Tracked: no bad foothold; the error panel has one point per step and series.
  EXPECT_EQ(countWhere(doc, [](const Element& el) { return hasClass(el, "bad-foothold"); }), 0u);
  for (const char* cls : {"error-foothold", "error-apex-height", "error-apex-speed"})
    EXPECT_EQ(inPanel(doc, 1, cls).size(), e.result.steps.size()) << cls;
  EXPECT_EQ(countWhere(doc, [](const Element& el) { return hasClass(el, "out-of-tolerance") && el.name == "circle"; }), 0u);
  EXPECT_EQ(overlappingTexts(doc, {"tick-label", "axis-label", "title", "tolerance-label"}), std::vector<std::string>{});
}

// The biped: its legs' links in the two leg colours (left = foot_l's chain, the first step's
// leg), legend entries for both, and the steps out of tolerance marked in the main panel.
TEST(ExecutionSvgLegs, BipedLegsInTwoColoursAndBadStepsMarked) {
  const Executed& e = garofaloRough();
  const render::ModelLegs legs = render::modelLegs(e.robot.model);
  ASSERT_EQ(legs.names, (std::vector<std::string>{"left", "right"}));
  const auto& m = e.robot.model;
  EXPECT_EQ(legs.leg_of_link[static_cast<std::size_t>(m.linkIndex("trunk"))], -1);
  EXPECT_EQ(legs.leg_of_link[static_cast<std::size_t>(m.linkIndex("thigh_l"))], 0);
  EXPECT_EQ(legs.leg_of_link[static_cast<std::size_t>(m.linkIndex("shank_l"))], 0);
  EXPECT_EQ(legs.leg_of_link[static_cast<std::size_t>(m.linkIndex("thigh_r"))], 1);
  EXPECT_EQ(legs.leg_of_link[static_cast<std::size_t>(m.linkIndex("shank_r"))], 1);

  // The run on the internal plant tracks: two of its steps made bad by hand (one out of
  // tolerance on its speed, one on forbidden ground) so the marks have something to show.
  ex::ExecutionResult r = e.result;
  ASSERT_GE(r.steps.size(), 3u);
  r.steps[1].within_tolerance = false;
  r.steps[1].apex_speed_error_rel = 0.05;
  r.steps[2].foothold_forbidden = true;
  const XmlDoc doc = parseXml(render::executionSvg(*e.plan.terrain, e.plan, r, e.robot.name, optionsFor(e)));
  const auto groups = groupsOf(doc, "stick-figure");
  ASSERT_FALSE(groups.empty());
  for (const auto& g : groups) {  // two links per leg, one trunk
    std::map<std::string, int> per;
    for (const Element* l : g) {
      if (hasClass(*l, "stick-leg-left")) ++per["left"];
      else if (hasClass(*l, "stick-leg-right")) ++per["right"];
      else ++per["body"];
    }
    EXPECT_EQ(per["left"], 2);
    EXPECT_EQ(per["right"], 2);
    EXPECT_EQ(per["body"], 1);
  }
  std::map<std::string, std::string> colour;
  for (const Element& el : doc.elements) {
    if (hasClass(el, "stick-leg-left")) colour["left"] = attrOr(el, "stroke");
    if (hasClass(el, "stick-leg-right")) colour["right"] = attrOr(el, "stroke");
  }
  EXPECT_NE(colour["left"], colour["right"]);
  bool legend_left = false, legend_right = false;
  for (const Element& el : doc.elements) {
    if (!hasClass(el, "legend-label")) continue;
    legend_left = legend_left || el.text.rfind("left leg", 0) == 0;
    legend_right = legend_right || el.text.rfind("right leg", 0) == 0;
  }
  EXPECT_TRUE(legend_left && legend_right);

  std::size_t bad = 0;
  for (const ex::ExecutedStep& s : r.steps) bad += (!s.within_tolerance || s.foothold_forbidden) ? 1 : 0;
  ASSERT_GE(bad, 2u);
  EXPECT_EQ(inPanel(doc, 0, "bad-foothold").size(), bad);
  for (const Element* x : inPanel(doc, 0, "bad-foothold")) EXPECT_EQ(x->name, "path");  // an X, one element each
  // Each out-of-tolerance value is an open marker in the error panel.
  std::size_t out = 0;
  const ex::ExecutionTolerance tol;
  for (const ex::ExecutedStep& s : r.steps)
    out += (std::fabs(s.foothold_error_rel) > tol.foothold) + (std::fabs(s.apex_height_error_rel) > tol.apex_height) +
           (std::fabs(s.apex_speed_error_rel) > tol.apex_speed);
  EXPECT_EQ(countWhere(doc, [](const Element& el) { return el.name == "circle" && hasClass(el, "out-of-tolerance"); }), out);
}

// The tolerance is the caller's, not a constant of the drawing: its lines move with it and
// the bad-foothold marks follow the report (the run's judgement).
TEST(ExecutionSvgErrors, ToleranceLinesAreThePassedTolerance) {
  const Executed& e = tamaddoniRough();
  auto lineLevels = [](const std::string& svg) {
    const XmlDoc doc = parseXml(svg);
    std::vector<std::string> labels;
    for (const Element* el : inPanel(doc, 1, "tolerance-label")) labels.push_back(el->text);
    std::sort(labels.begin(), labels.end());
    return std::make_pair(inPanel(doc, 1, "tolerance").size(), labels);
  };
  render::ExecutionSvgOptions o = optionsFor(e);
  const auto dflt = lineLevels(render::executionSvg(*e.plan.terrain, e.plan, e.result, e.robot.name, o));
  EXPECT_EQ(dflt.first, 4u) << "+-2% (foothold, apex height) and +-3% (apex speed)";
  EXPECT_EQ(dflt.second, (std::vector<std::string>{"+2%: foothold, apex height", "+3%: apex speed",
                                                   "-2%: foothold, apex height", "-3%: apex speed"}));
  o.tolerance = {0.01, 0.05, 0.03};
  const auto mine = lineLevels(render::executionSvg(*e.plan.terrain, e.plan, e.result, e.robot.name, o));
  EXPECT_EQ(mine.first, 6u);
  EXPECT_EQ(mine.second, (std::vector<std::string>{"+1%: foothold", "+3%: apex speed", "+5%: apex height", "-1%: foothold",
                                                   "-3%: apex speed", "-5%: apex height"}));
}

// A narrowed view: the main panel's axis is the range, figures, numbers and marks outside it
// are not drawn, and the error panel still has every step.
TEST(ExecutionSvgView, XRangeClipsTheMainPanel) {
  const Executed& e = tamaddoniRough();
  render::ExecutionSvgOptions o = optionsFor(e);
  const std::size_t all_figures =
      figureExtents(parseXml(render::executionSvg(*e.plan.terrain, e.plan, e.result, e.robot.name, o))).size();
  o.view.x_range = slipstep::dynamics::Range{0.22, 0.48};
  const XmlDoc doc = parseXml(render::executionSvg(*e.plan.terrain, e.plan, e.result, e.robot.name, o));
  std::vector<double> ticks;
  for (const Element* el : inPanel(doc, 0, "tick-label"))
    if (attrOr(*el, "text-anchor") == "middle") ticks.push_back(std::stod(el->text));
  ASSERT_GE(ticks.size(), 2u);
  for (double t : ticks) {
    EXPECT_GE(t, 0.22 - 1e-9);
    EXPECT_LE(t, 0.48 + 1e-9);
  }
  std::size_t in_range = 0;
  for (const auto& s : e.plan.steps) in_range += s.touchdown.foothold.x >= 0.22 && s.touchdown.foothold.x <= 0.48;
  ASSERT_GT(in_range, 0u);
  EXPECT_EQ(inPanel(doc, 0, "step-number").size(), in_range);
  EXPECT_EQ(inPanel(doc, 0, "foothold").size(), in_range);
  const std::size_t shown = figureExtents(doc).size();
  EXPECT_GT(shown, 0u);
  EXPECT_LT(shown, all_figures);
  EXPECT_EQ(inPanel(doc, 1, "error-foothold").size(), e.result.steps.size());
}

// ------------------------------------------------------------------------------------------
// Walks

namespace {

// The pixel transform of a panel, read back from two of its tick labels per axis.
struct Transform {
  double ax = 1, bx = 0, ay = 1, by = 0;  // px = ax * world + bx
  PixelPoint operator()(double x, double y) const { return {ax * x + bx, ay * y + by}; }
};

Transform transformOf(const XmlDoc& doc, std::size_t panel) {
  std::vector<std::pair<double, double>> xs, ys;  // (value, pixel)
  for (const Element* el : inPanel(doc, panel, "tick-label")) {
    const double v = std::stod(el->text);
    if (attrOr(*el, "text-anchor") == "middle") xs.push_back({v, numberAttr(*el, "x")});
    else ys.push_back({v, numberAttr(*el, "y") - 12.0 * 0.35});  // the label sits 0.35 em below its tick
  }
  if (xs.size() < 2 || ys.size() < 2) throw std::runtime_error("panel without two ticks per axis");
  Transform t;
  t.ax = (xs.back().second - xs.front().second) / (xs.back().first - xs.front().first);
  t.bx = xs.front().second - t.ax * xs.front().first;
  t.ay = (ys.back().second - ys.front().second) / (ys.back().first - ys.front().first);
  t.by = ys.front().second - t.ay * ys.front().first;
  return t;
}

double distanceToPolyline(PixelPoint q, const std::vector<PixelPoint>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < line.size(); ++k) {
    const PixelPoint a = line[k - 1], b = line[k];
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(q.x - a.x - t * dx, q.y - a.y - t * dy));
  }
  return best;
}

io::WalkRun walkOf(const std::string& name) {
  const std::string file = kData + "/walks/" + name + ".json";
  return jobs::walk(io::readWalkRequest(io::readRequestFile(file), std::filesystem::path(file).parent_path().string()));
}

}  // namespace

// The 30-step walk of controller 1: its SVG was 1.1 MB (every 1 ms sample of six series at
// 0.01 px); drawn within a third of a pixel it stays under 64 kB, and what is drawn is within a
// pixel of every computed sample.
TEST(WalkSvg, ThirtyStepsAreSmallAndDrawnWithinAPixelOfTheSamples) {
  const io::WalkRun run = walkOf("fl_energy_control");
  ASSERT_TRUE(run.robot.has_value());
  ASSERT_TRUE(io::walkSucceeded(run));
  ASSERT_GE(run.robot->samples.size(), 10000u);
  const std::string svg = render::walkSvg(run);
  EXPECT_LT(svg.size(), 64u * 1024u) << "the walk's SVG grew back";
  const XmlDoc doc = parseXml(svg);
  // Panel 0: the CoM height against time.
  const Transform t = transformOf(doc, 0);
  const auto com = inPanel(doc, 0, "robot-com");
  ASSERT_EQ(com.size(), 1u);
  const std::vector<PixelPoint> drawn = parsePoints(attrOr(*com.front(), "points"));
  EXPECT_LT(drawn.size(), run.robot->samples.size() / 4);
  double worst = 0.0;
  for (const auto& s : run.robot->samples) worst = std::max(worst, distanceToPolyline(t(s.t, s.com.y()), drawn));
  EXPECT_LE(worst, 1.0) << "px";
  // Panel 1: the left spring force.
  const Transform f = transformOf(doc, 1);
  const auto left = inPanel(doc, 1, "spring-left");
  ASSERT_EQ(left.size(), 1u);
  const std::vector<PixelPoint> drawn_f = parsePoints(attrOr(*left.front(), "points"));
  worst = 0.0;
  for (const auto& s : run.robot->samples) worst = std::max(worst, distanceToPolyline(f(s.t, s.spring_left.y()), drawn_f));
  EXPECT_LE(worst, 1.0) << "px";
}

// The section panel's "CoM height [m]" ran into its four-decimal tick labels: no tick label,
// axis label or title of any panel overlaps another now, for the robot and the template.
TEST(WalkSvg, AxisLabelsClearTheTickLabels) {
  for (const char* name : {"fl_energy_control", "slip_table1"}) {
    const XmlDoc doc = parseXml(render::walkSvg(walkOf(name)));
    EXPECT_EQ(overlappingTexts(doc, {"tick-label", "axis-label", "title"}), std::vector<std::string>{}) << name;
    const auto labels = inPanel(doc, 3, "axis-label");
    EXPECT_EQ(labels.size(), 2u) << name;
  }
}

// ------------------------------------------------------------------------------------------
// Experiments

// The value panel plots a speed (or height) against the apex number: "vertical scale xN" means
// nothing there. Only the terrain panel, metres on both axes, may say it.
TEST(ExperimentSvg, OnlyTheTerrainPanelStatesAVerticalScale) {
  for (const auto& [name, kind] : {std::pair{"speed_fig7b", slipstep::regulation::RegulationTarget::speed},
                                   std::pair{"height_fig8a", slipstep::regulation::RegulationTarget::height}}) {
    const std::string file = kData + "/experiments/" + name + ".json";
    const io::ExperimentRequest req =
        io::readExperimentRequest(io::readRequestFile(file), kind, std::filesystem::path(file).parent_path().string());
    const slipstep::terrain::Terrain terrain(req.terrain);
    const auto res = slipstep::regulation::runExperiment(slipstep::dynamics::SlipParams(req.slip), terrain, req.spec);
    const XmlDoc doc = parseXml(render::experimentSvg(terrain, req, res));
    const auto value_labels = inPanel(doc, 1, "axis-label");
    ASSERT_EQ(value_labels.size(), 2u) << name;
    for (const Element* el : value_labels) EXPECT_EQ(el->text.find("vertical scale"), std::string::npos) << name << ": " << el->text;
    EXPECT_EQ(overlappingTexts(doc, {"tick-label", "axis-label", "title"}), std::vector<std::string>{}) << name;
  }
}
