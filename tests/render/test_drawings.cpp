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
