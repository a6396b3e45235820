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
