#pragma once
/// \file
/// The drawing of an execution: a main panel with the terrain, the planned SLIP path (sampled
/// closed form and ballistic flights), the robot's CoM path, stick figures at touch-downs and
/// take-offs, the step numbers and the bad footholds; under it a panel with every step's
/// foothold, apex height and apex speed errors against the run's tolerances.

#include <slipstep/execution/executor.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/multibody/model.hpp>
#include <slipstep/render/terrain_svg.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace slipstep::render {

/// Which links of a model form which leg, for drawing its stick figures: a leg is a foot (one
/// contact of the model) and the links from the foot's link up to, not including, the first
/// link every foot hangs from (the trunk). Only a model with two or more feet has legs; a
/// hopper's one leg is the robot.
struct ModelLegs {
  std::vector<int> leg_of_link;    ///< per link (the stick figures' order): its leg, -1 for the body
  std::vector<std::string> names;  ///< per leg: "left" / "right" from the contact's name (foot_l, foot_r), else "leg k"
};
[[nodiscard]] ModelLegs modelLegs(const multibody::Model& model);

struct ExecutionSvgOptions {
  /// The run's tolerance (ExecutorOptions::tolerance): the error panel's lines and band, and
  /// which footholds the main panel marks bad.
  execution::ExecutionTolerance tolerance{};
  SvgView view{};  ///< x range and true aspect of the main panel
  ModelLegs legs{};  ///< empty: every link of a figure in its event's colour
  /// A stick figure is drawn only if its x extent (links plus a pixel of stroke either side)
  /// overlaps every figure already drawn by at most this fraction of the narrower of the two;
  /// figures are taken in time order. 1: every figure.
  double figure_overlap = 0.2;
  double width_px = 1600.0;
};

/// The figures of `figures` that executionSvg draws: in time order, skipping "start" and any
/// figure whose x extent [min - pad, max + pad] (metres) lies outside [x_lo, x_hi] or overlaps
/// an already chosen one's by more than `max_overlap` times the narrower extent. Indices into
/// `figures`, ascending.
[[nodiscard]] std::vector<std::size_t> selectFigures(const std::vector<execution::StickFigure>& figures,
                                                     double max_overlap, double pad, double x_lo, double x_hi);

/// The whole SVG document: the main panel (elements with classes `com-path`, `stick` in
/// groups `stick-figure`, `step-number`, `bad-foothold`) above the error panel (`tolerance`,
/// `tolerance-band`, `error-foothold`, `error-apex-height`, `error-apex-speed`).
[[nodiscard]] std::string executionSvg(const terrain::TerrainSpec& terrain, const io::PlanDocument& plan,
                                       const execution::ExecutionResult& r, const std::string& model_name,
                                       const ExecutionSvgOptions& options = {});

/// Writes executionSvg to `file` (std::runtime_error naming it on failure).
void writeExecutionSvg(const std::string& file, const terrain::TerrainSpec& terrain, const io::PlanDocument& plan,
                       const execution::ExecutionResult& r, const std::string& model_name,
                       const ExecutionSvgOptions& options = {});

}  // namespace slipstep::render
