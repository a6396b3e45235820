// Tests of the plan pictures: the sampled body path against independent readings of the
// jump (the ballistic equation with the params' g, the leg length at the point's own leg
// angle, the stance time law inverted by timeTo), and the SVG by counting classed elements
// and checking the tags balance.

#include <gtest/gtest.h>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/render/plan_svg.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/planner/world.hpp>

#include "svg_xml.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace sd = slipstep::dynamics;
namespace sp = slipstep::planner;
namespace st = slipstep::terrain;
using namespace slipstep::plot;
using namespace slipstep::render;

namespace {

sd::SlipSpec testSpec() {
  sd::SlipSpec s;
  s.k_over_m = 100.0;
  s.l_k0 = 0.5;
  s.l_act0 = 0.5;
  return s;
}

// A chain of symmetric jumps on flat ground (h = 0) from apex {0, 1.4, 3}, the touch-down
// angle varied a little around 1.2 rad so no two steps are alike.
std::vector<sd::Jump> flatChain(int n) {
  const sd::SlipParams p(testSpec());
  std::vector<sd::Jump> out;
  sd::ApexState apex{0.0, 1.4, 3.0};
  for (int i = 0; i < n; ++i) {
    const double alpha = 1.2 + 0.03 * std::sin(1.7 * i);
    sd::Jump j = sd::symmetricJump(p, apex, alpha, 0.0);
    if (!j.ok()) throw std::runtime_error("test chain: jump " + std::to_string(i) + " failed: " + j.reason);
    apex = j.next_apex;
    out.push_back(std::move(j));
  }
  return out;
}

// The jumps bodyPath is checked on: symmetric ones and one with a non-mirrored take-off.
std::vector<sd::Jump> sampleJumps() {
  std::vector<sd::Jump> js = flatChain(3);
  const sd::SlipParams p(testSpec());
  const double a_td = 1.2;
  sd::Jump asym = sd::jumpWithAlphaTo(p, {0.0, 1.4, 3.0}, a_td, 0.0,
                                      std::numbers::pi - a_td + 0.04);
  if (!asym.ok()) throw std::runtime_error("asymmetric test jump failed: " + asym.reason);
  js.push_back(std::move(asym));
  return js;
}

double dist(st::Point a, st::Point b) { return std::hypot(a.x - b.x, a.y - b.y); }

double maxGap(const std::vector<st::Point>& path) {
  double m = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) m = std::max(m, dist(path[i - 1], path[i]));
  return m;
}

std::size_t countOf(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = haystack.find(needle); pos != std::string::npos;
       pos = haystack.find(needle, pos + needle.size()))
    ++n;
  return n;
}

// Simple well-formedness check: one XML declaration, then tags that nest and balance
// (self-closing tags, comments and the declaration aside), a single root, nothing but
// whitespace outside it. Returns an empty string or the first problem found.
std::string tagBalanceProblem(const std::string& doc) {
  std::vector<std::string> stack;
  int roots = 0;
  std::size_t i = 0;
  while (i < doc.size()) {
    const std::size_t lt = doc.find('<', i);
    const std::string between = doc.substr(i, (lt == std::string::npos ? doc.size() : lt) - i);
    if (stack.empty() &&
        between.find_first_not_of(" \t\r\n") != std::string::npos)
      return "text outside the root: " + between.substr(0, 40);
    if (lt == std::string::npos) break;
    const std::size_t gt = doc.find('>', lt);
    if (gt == std::string::npos) return "unterminated tag";
    const std::string tag = doc.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (tag.starts_with("?") || tag.starts_with("!")) continue;
    if (tag.find('<') != std::string::npos) return "'<' inside a tag";
    if (tag.starts_with("/")) {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return "unbalanced </" + name + ">";
      stack.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \t\r\n/"));
    if (name.empty()) return "empty tag name";
    if (stack.empty() && ++roots > 1) return "more than one root";
    if (!tag.ends_with("/")) stack.push_back(name);
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return "no root";
  return {};
}

sp::Plan planOf(std::vector<sd::Jump> steps) {
  sp::Plan plan;
  plan.status = sp::PlanStatus::reached;
  plan.cost = static_cast<double>(steps.size());
  plan.stats.algorithm = "graph";
  plan.steps = std::move(steps);
  return plan;
}

SvgPlot canvas() { return SvgPlot(-1.0, 30.0, -0.5, 2.0); }

}  // namespace

// ------------------------------------------------------------------------------------------
// bodyPath

TEST(PlanSvgBodyPath, LayoutAndEndpointsAreTheJumpEvents) {
  for (int n : {1, 2, 7, 24}) {
    for (const sd::Jump& j : sampleJumps()) {
      const auto path = bodyPath(j, n);
      ASSERT_EQ(path.size(), static_cast<std::size_t>(3 * n + 1));
      const auto expectAt = [&](std::size_t k, double x, double y, const char* what) {
        EXPECT_NEAR(path[k].x, x, 1e-12) << what << " n=" << n;
        EXPECT_NEAR(path[k].y, y, 1e-12) << what << " n=" << n;
      };
      expectAt(0, j.apex.x, j.apex.y, "apex");
      expectAt(n, j.touchdown.state.x, j.touchdown.state.y, "touch-down");
      expectAt(2 * n, j.takeoff.x, j.takeoff.y, "take-off");
      expectAt(3 * n, j.next_apex.x, j.next_apex.y, "next apex");
    }
  }
}

TEST(PlanSvgBodyPath, ContinuousAndMovingForward) {
  for (const sd::Jump& j : sampleJumps()) {
    const auto coarse = bodyPath(j, 24);
    const auto fine = bodyPath(j, 96);
    for (const auto* path : {&coarse, &fine}) {
      for (std::size_t i = 1; i < path->size(); ++i) {
        EXPECT_GT((*path)[i].x, (*path)[i - 1].x) << "x not increasing at " << i;
        EXPECT_TRUE(std::isfinite((*path)[i].y));
      }
    }
    // Consecutive points are close, and the gaps shrink with the sampling: a jump between
    // phases (a wrong end point, a wrong time origin) would not shrink.
    EXPECT_LT(maxGap(coarse), 0.1);
    EXPECT_LT(maxGap(fine), 0.3 * maxGap(coarse));
  }
}

TEST(PlanSvgBodyPath, StanceSamplesLieOnTheLegAndAreUniformInTime) {
  const int n = 24;
  for (const sd::Jump& j : sampleJumps()) {
    const auto path = bodyPath(j, n);
    const sd::ActiveStance& stance = *j.stance;
    const st::Point foot{j.touchdown.foothold.x, j.touchdown.foothold.y};
    double prev_alpha = j.alpha_td;
    for (int k = n; k <= 2 * n; ++k) {
      const st::Point b = path[static_cast<std::size_t>(k)];
      // The leg angle of the point itself (clockwise from the negative x axis, seen from
      // the foot), and the closed-form leg length there.
      const double alpha = std::atan2(b.y - foot.y, -(b.x - foot.x));
      EXPECT_NEAR(dist(b, foot), stance.legLength(alpha), 1e-9) << "k=" << k;
      EXPECT_GE(alpha, prev_alpha - 1e-12) << "k=" << k;
      prev_alpha = alpha;
      // Uniform in time: the inverse time law puts sample k at (k - n)/n of the stance.
      const double t = j.t_stance * (k - n) / n;
      EXPECT_NEAR(stance.timeTo(alpha), t, 1e-9) << "k=" << k;
    }
    EXPECT_NEAR(prev_alpha, j.alpha_to, 1e-9);
    EXPECT_NEAR(dist(path[static_cast<std::size_t>(n)], foot), testSpec().l_k0 + testSpec().l_act0,
                1e-9);
    EXPECT_NEAR(dist(path[static_cast<std::size_t>(2 * n)], foot), j.l_to, 1e-9);
  }
}

TEST(PlanSvgBodyPath, FlightSamplesAreBallistic) {
  const int n = 24;
  const double g = sd::SlipParams(testSpec()).g();
  for (const sd::Jump& j : sampleJumps()) {
    const auto path = bodyPath(j, n);
    for (int k = 0; k <= n; ++k) {  // descent from the apex, vy = 0 there
      const st::Point b = path[static_cast<std::size_t>(k)];
      const double t = (b.x - j.apex.x) / j.apex.vx;
      EXPECT_NEAR(b.y, j.apex.y - 0.5 * g * t * t, 1e-9) << "descent k=" << k;
      EXPECT_NEAR(t, j.t_descent * k / n, 1e-9) << "descent k=" << k;
    }
    for (int k = 2 * n; k <= 3 * n; ++k) {  // ascent from take-off
      const st::Point b = path[static_cast<std::size_t>(k)];
      const double t = (b.x - j.takeoff.x) / j.takeoff.vx;
      EXPECT_NEAR(b.y, j.takeoff.y + j.takeoff.vy * t - 0.5 * g * t * t, 1e-9)
          << "ascent k=" << k;
      EXPECT_NEAR(t, j.t_ascent * (k - 2 * n) / n, 1e-9) << "ascent k=" << k;
    }
  }
}

TEST(PlanSvgBodyPath, ChainedJumpsJoinAtTheApexes) {
  const auto chain = flatChain(4);
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    const auto a = bodyPath(chain[i]);
    const auto b = bodyPath(chain[i + 1]);
    EXPECT_LT(dist(a.back(), b.front()), 1e-12);
  }
}

TEST(PlanSvgBodyPath, JumpThatIsNotOkGivesNoPath) {
  const sd::SlipParams p(testSpec());
  const sd::Jump bad = sd::symmetricJump(p, {0.0, 0.5, 3.0}, 1.2, 0.0);  // apex below the leg
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(bodyPath(bad).empty());
  // A non-positive sample count is treated as one interval per phase.
  EXPECT_EQ(bodyPath(flatChain(1).front(), 0).size(), 4u);
}

// ------------------------------------------------------------------------------------------
// drawPlan

TEST(PlanSvgDraw, OneMarkerPerFootholdAndApex) {
  for (int steps : {1, 5}) {
    const sp::Plan plan = planOf(flatChain(steps));
    SvgPlot plot = canvas();
    drawPlan(plot, plan);
    const std::string svg = plot.str();
    EXPECT_EQ(countOf(svg, "class=\"foothold\""), static_cast<std::size_t>(steps));
    EXPECT_EQ(countOf(svg, "class=\"apex\""), static_cast<std::size_t>(steps + 1));
    EXPECT_EQ(countOf(svg, "class=\"leg\""), static_cast<std::size_t>(2 * steps));
    EXPECT_EQ(countOf(svg, "class=\"body-path\""), 1u);  // one unbroken chain
    EXPECT_EQ(countOf(svg, "class=\"legend-label\""), 4u);
    EXPECT_EQ(tagBalanceProblem(svg), "");
  }
}

TEST(PlanSvgDraw, LayersCanBeSwitchedOff) {
  const sp::Plan plan = planOf(flatChain(3));
  SvgPlot plot = canvas();
  DrawPlanOptions o;
  o.legs = false;
  o.apexes = false;
  o.legend = false;
  drawPlan(plot, plan, o);
  const std::string svg = plot.str();
  EXPECT_EQ(countOf(svg, "class=\"leg\""), 0u);
  EXPECT_EQ(countOf(svg, "class=\"apex\""), 0u);
  EXPECT_EQ(countOf(svg, "class=\"foothold\""), 3u);
  EXPECT_EQ(countOf(svg, "class=\"legend-label\""), 0u);
}

TEST(PlanSvgDraw, BrokenChainStartsANewPathAndMarksBothApexes) {
  std::vector<sd::Jump> a = flatChain(2);
  // A second chain from an apex elsewhere: the picture must not join the two.
  const sd::SlipParams p(testSpec());
  sd::Jump far = sd::symmetricJump(p, {10.0, 1.4, 3.0}, 1.2, 0.0);
  ASSERT_TRUE(far.ok());
  a.push_back(far);
  SvgPlot plot = canvas();
  drawPlan(plot, planOf(a));
  const std::string svg = plot.str();
  EXPECT_EQ(countOf(svg, "class=\"body-path\""), 2u);
  EXPECT_EQ(countOf(svg, "class=\"apex\""), 5u);  // 2 + 1 apexes, then 1 + 1
  EXPECT_EQ(countOf(svg, "class=\"foothold\""), 3u);
}

TEST(PlanSvgDraw, EmptyPlanDrawsNothing) {
  SvgPlot plot = canvas();
  const std::string before = plot.str();
  drawPlan(plot, sp::Plan{});
  EXPECT_EQ(plot.str(), before);
}

// ------------------------------------------------------------------------------------------
// plotPlan

TEST(PlanSvgPlot, WellFormedWithTitleAndRoomForTheBody) {
  st::TerrainSpec spec;
  spec.name = "flat & wide";  // the ampersand must come out escaped
  spec.profile = {{-1.0, 0.0}, {25.0, 0.0}};
  const sp::World world(spec, testSpec(), 0.1);
  sp::Plan plan = planOf(flatChain(8));
  plan.cost = 7.25;

  const SvgPlot plot = plotPlan(world, plan);
  const std::string svg = plot.str();
  EXPECT_EQ(tagBalanceProblem(svg), "");
  EXPECT_TRUE(svg.starts_with("<?xml"));

  const std::string title = planTitle(world, plan);
  EXPECT_EQ(title, "plan on flat & wide: reached, 8 steps, cost 7.25, graph");
  EXPECT_NE(svg.find(escapeXml(title)), std::string::npos);

  // The highest body point (an apex: 1.4 m, preserved by the symmetric gait) plus the
  // margin is inside the world bounds.
  EXPECT_GE(plot.yMax(), 1.4 + PlanPlotOptions{}.margin - 1e-9);
  EXPECT_LT(plot.yMax(), 1.4 + PlanPlotOptions{}.margin + 0.5);
  EXPECT_EQ(countOf(svg, "class=\"foothold\""), 8u);
  EXPECT_EQ(countOf(svg, "class=\"apex\""), 9u);
  EXPECT_GE(countOf(svg, "class=\"allowed\""), 1u);  // the terrain is drawn too
}

TEST(PlanSvgPlot, TitleOfAnEmptyPlanAndACustomTitle) {
  st::TerrainSpec spec;
  spec.name = "flat";
  spec.profile = {{0.0, 0.0}, {5.0, 0.0}};
  const sp::World world(spec, testSpec(), 0.1);
  sp::Plan plan;  // infeasible, no steps, no algorithm
  EXPECT_EQ(planTitle(world, plan), "plan on flat: infeasible, 0 steps, cost 0");
  PlanPlotOptions o;
  o.terrain.title = "my title";
  const std::string svg = plotPlan(world, plan, o).str();
  EXPECT_EQ(tagBalanceProblem(svg), "");
  EXPECT_NE(svg.find("my title"), std::string::npos);
  EXPECT_EQ(countOf(svg, "class=\"foothold\""), 0u);
}

// ------------------------------------------------------------------------------------------
// planSvg: the marks a person needs to read a plan (issue 14) and the actuator panel

// A receding-horizon plan of the Fig 6 scenario under the physical default bounds: every step
// numbered, the start and goal marked, one line per replanning round after the first, and the
// actuator panel with one range per step inside two bound lines.
TEST(PlanSvgDocument, NumbersStepsMarksStartGoalRoundsAndDrawsTheActuatorAgainstItsBounds) {
  sp::PlanRequest req;
  req.terrain = slipstep::io::loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/piovan_fig6.json").spec();
  req.slip = sd::withPhysicalDefaults(testSpec());
  req.start = {1.3, 1.4, 3.0};
  req.goal_x = 20.0;
  req.options.horizon = 10.0;
  const sp::Plan plan = sp::plan(req);
  ASSERT_EQ(plan.status, sp::PlanStatus::reached) << plan.message;
  ASSERT_GE(plan.round_starts.size(), 2u);
  // One round per committed step (commit_steps = 1), in order.
  ASSERT_EQ(plan.round_starts.size(), plan.steps.size());
  for (std::size_t r = 0; r < plan.round_starts.size(); ++r) EXPECT_EQ(plan.round_starts[r], r);

  const sp::World world(req.terrain, req.slip, req.options.resolution);
  const std::string svg = planSvg(world, plan, req.start, req.goal_x);
  EXPECT_EQ(tagBalanceProblem(svg), "");
  const std::size_t n = plan.steps.size();
  EXPECT_EQ(countOf(svg, "class=\"step-number\""), n);
  for (std::size_t i = 1; i <= n; ++i)
    EXPECT_NE(svg.find(">" + std::to_string(i) + "</text>"), std::string::npos) << "step " << i;
  EXPECT_EQ(countOf(svg, "class=\"start\""), 1u);
  EXPECT_EQ(countOf(svg, "class=\"goal\""), 1u);
  EXPECT_EQ(countOf(svg, "class=\"round\""), plan.round_starts.size() - 1);
  EXPECT_EQ(countOf(svg, "class=\"actuator-range\""), n);
  EXPECT_EQ(countOf(svg, "class=\"actuator-bound\""), 2u);
  EXPECT_EQ(countOf(svg, "class=\"foothold\""), n);

  // Open bounds: no bound line, and the panel's title says so; a global plan has no rounds.
  sp::PlanRequest open = req;
  open.slip = testSpec();
  open.options.horizon.reset();
  const sp::Plan global = sp::plan(open);
  ASSERT_EQ(global.status, sp::PlanStatus::reached) << global.message;
  EXPECT_TRUE(global.round_starts.empty());
  const sp::World open_world(open.terrain, open.slip, open.options.resolution);
  const std::string svg2 = planSvg(open_world, global, open.start, open.goal_x);
  EXPECT_EQ(countOf(svg2, "class=\"actuator-bound\""), 0u);
  EXPECT_EQ(countOf(svg2, "class=\"round\""), 0u);
  EXPECT_NE(svg2.find("(open: no bound)"), std::string::npos);
}

// ------------------------------------------------------------------------------------------
// Views, legs and numbers (issue 20 part 4)

namespace {

sp::World flatWorld(double length) {
  st::TerrainSpec spec;
  spec.name = "flat";
  spec.profile = {{-1.0, 0.0}, {length, 0.0}};
  return sp::World(spec, testSpec(), 0.1);
}

std::size_t classCount(const std::string& svg, const std::string& cls) {
  const svgtest::XmlDoc doc = svgtest::parseXml(svg);
  return svgtest::countWhere(doc, [&](const svgtest::Element& e) { return svgtest::hasClass(e, cls); });
}

}  // namespace

// --svg-x-range: the axis is exactly the range, the marks outside it are not drawn, the plot
// is as tall as the body inside it needs, and the actuator panel keeps the same x range.
TEST(PlanSvgView, XRangeIsTheAxisAndClipsWhatIsDrawn) {
  const sp::World world = flatWorld(25.0);
  const sp::Plan plan = planOf(flatChain(8));
  PlanPlotOptions o;
  o.terrain.view.x_range = sd::Range{3.3, 9.1};
  const SvgPlot plot = plotPlan(world, plan, o);
  EXPECT_EQ(plot.xMin(), 3.3);
  EXPECT_EQ(plot.xMax(), 9.1);
  for (double t : plot.xTicks()) {
    EXPECT_GE(t, 3.3);
    EXPECT_LE(t, 9.1);
  }
  std::size_t feet = 0, apexes = 0;
  for (const sd::Jump& j : plan.steps) {
    feet += j.touchdown.foothold.x >= 3.3 && j.touchdown.foothold.x <= 9.1;
    apexes += j.next_apex.x >= 3.3 && j.next_apex.x <= 9.1;
  }
  ASSERT_GT(feet, 0u);
  ASSERT_LT(feet, plan.steps.size());
  const std::string svg = plot.str();
  EXPECT_EQ(classCount(svg, "foothold"), feet);
  EXPECT_EQ(classCount(svg, "apex"), apexes);
  EXPECT_EQ(classCount(svg, "leg"), 2 * feet);

  const std::string doc = planSvg(world, plan, plan.steps.front().apex, 20.0, o);
  EXPECT_EQ(classCount(doc, "step-number"), feet);
  EXPECT_EQ(classCount(doc, "actuator-range"), feet);
  // Both panels' x tick labels: the same values at the same pixels.
  const svgtest::XmlDoc x = svgtest::parseXml(doc);
  const auto panel = svgtest::panelOf(x);
  std::map<std::size_t, std::vector<std::pair<std::string, std::string>>> ticks;
  for (std::size_t i = 0; i < x.elements.size(); ++i) {
    const svgtest::Element& e = x.elements[i];
    if (svgtest::hasClass(e, "tick-label") && svgtest::attrOr(e, "text-anchor") == "middle")
      ticks[panel[i]].push_back({e.text, svgtest::attrOr(e, "x")});
  }
  ASSERT_EQ(ticks.size(), 2u);
  EXPECT_EQ(ticks.begin()->second, ticks.rbegin()->second);
  // The default plan picture lines its two panels up too (the actuator panel used to span
  // the bare terrain, the plan panel the terrain with 1% either side).
  const svgtest::XmlDoc d = svgtest::parseXml(planSvg(world, plan, plan.steps.front().apex, 20.0));
  const auto dpanel = svgtest::panelOf(d);
  ticks.clear();
  for (std::size_t i = 0; i < d.elements.size(); ++i) {
    const svgtest::Element& e = d.elements[i];
    if (svgtest::hasClass(e, "tick-label") && svgtest::attrOr(e, "text-anchor") == "middle")
      ticks[dpanel[i]].push_back({e.text, svgtest::attrOr(e, "x")});
  }
  ASSERT_EQ(ticks.size(), 2u);
  EXPECT_EQ(ticks.begin()->second, ticks.rbegin()->second);
}

// --svg-true-aspect: a metre up is a metre along, however flat and long the terrain (the
// default stretches it to a readable height and says so in the y label).
TEST(PlanSvgView, TrueAspectDrawsToScale) {
  const sp::World world = flatWorld(60.0);
  const sp::Plan plan = planOf(flatChain(8));
  const SvgPlot dflt = plotPlan(world, plan);
  EXPECT_GT(dflt.effectiveExaggeration(), 1.5);
  EXPECT_NE(dflt.str().find("vertical scale x"), std::string::npos);
  PlanPlotOptions o;
  o.terrain.view.true_aspect = true;
  const SvgPlot to_scale = plotPlan(world, plan, o);
  EXPECT_NEAR(to_scale.effectiveExaggeration(), 1.0, 1e-9);
  EXPECT_NEAR(to_scale.scaleX(), to_scale.scaleY(), 1e-9);
  EXPECT_EQ(to_scale.str().find("vertical scale"), std::string::npos);
  EXPECT_LT(to_scale.plotBottom() - to_scale.plotTop(), dflt.plotBottom() - dflt.plotTop());
  // A short view to scale is taller than the default clamp allowed.
  o.terrain.view.x_range = sd::Range{0.0, 2.0};
  const SvgPlot zoom = plotPlan(world, plan, o);
  EXPECT_NEAR(zoom.effectiveExaggeration(), 1.0, 1e-9);
  EXPECT_GT(zoom.plotBottom() - zoom.plotTop(), PlanPlotOptions{}.terrain.max_plot_height_px);
}

// A biped's SLIP legs take turns, the first step on the left: two colours, two classes, two
// legend entries; a hopper's stay one grey.
TEST(PlanSvgDraw, BipedLegsAlternateLeftAndRight) {
  for (int steps : {1, 5}) {
    const sp::Plan plan = planOf(flatChain(steps));
    DrawPlanOptions o;
    o.alternate_legs = true;
    SvgPlot plot = canvas();
    drawPlan(plot, plan, o);
    const std::string svg = plot.str();
    const std::size_t left = static_cast<std::size_t>((steps + 1) / 2), right = static_cast<std::size_t>(steps / 2);
    EXPECT_EQ(classCount(svg, "leg-left"), 2 * left);
    EXPECT_EQ(classCount(svg, "leg-right"), 2 * right);
    EXPECT_EQ(classCount(svg, "leg"), 2u * static_cast<std::size_t>(steps));
    EXPECT_EQ(countOf(svg, "left leg at touch-down"), 1u);
    EXPECT_EQ(countOf(svg, "right leg at touch-down"), right > 0 ? 1u : 0u);
    EXPECT_NE(o.left_leg_colour, o.right_leg_colour);
    EXPECT_EQ(countOf(svg, "stroke=\"" + o.left_leg_colour + "\""), 2 * left + 1);  // + its legend swatch
    SvgPlot hopper = canvas();
    drawPlan(hopper, plan);
    EXPECT_EQ(classCount(hopper.str(), "leg-left") + classCount(hopper.str(), "leg-right"), 0u);
  }
}

// Step numbers of footholds closer than a label is wide: staggered into rows so none covers
// another (boxes at 0.6 em per digit); before, they all sat 14 px under their foothold.
TEST(PlanSvgDocument, StepNumbersOfCloseFootholdsDoNotOverlap) {
  const sp::Plan plan = planOf(flatChain(40));
  const double end = plan.steps.back().next_apex.x + 1.0;
  for (double length : {end, 2.0 * end, 4.0 * end}) {
    const sp::World world = flatWorld(length);
    const std::string svg = planSvg(world, plan, plan.steps.front().apex, length - 1.0);
    const svgtest::XmlDoc doc = svgtest::parseXml(svg);
    EXPECT_EQ(svgtest::countWhere(doc, [](const svgtest::Element& e) { return svgtest::hasClass(e, "step-number"); }), 40u);
    EXPECT_EQ(svgtest::overlappingTexts(doc, {"step-number"}), std::vector<std::string>{}) << "terrain " << length << " m";
  }
}
