#pragma once
/// \file
/// The browser viewer (`slipstep view`): one self-contained HTML page (its script, style and
/// data inline; nothing fetched) that draws a plan or an execution on its terrain, animates the
/// robot (or, for a plan, the SLIP) from a trajectory, and lists the steps.
///
/// The page's data is the `slipstep.view/1` document built here (viewData); the page's script
/// (render/assets/view.js) only draws it, so everything a test wants to know about what is
/// drawn can be checked against the inputs, independently of the page: the robot at frame k is
/// the forward kinematics of the trajectory's row k, the SLIP at frame k is planTrajectory's
/// sample k.

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/strict_json.hpp>
#include <slipstep/multibody/robot.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <cstddef>
#include <optional>
#include <string>

namespace slipstep::render {

inline constexpr const char* kViewFormat = "slipstep.view/1";

/// At most this many animation frames in one page: a longer trajectory is thinned evenly
/// (every k-th row, the last row kept), so a page stays a few megabytes at most.
inline constexpr std::size_t kMaxViewFrames = 20000;

/// What a page is made from.
struct ViewSources {
  terrain::TerrainSpec terrain;
  io::PlanDocument plan;
  /// The robot the plan was made for: needed to draw an execution (forward kinematics of its
  /// trajectory); a plan alone is drawn as the SLIP.
  const multibody::Robot* robot = nullptr;
  /// A `slipstep.execution/1` report of this plan; absent for a plan's view.
  std::optional<io::Json> report;
  /// The report's motion, `slipstep.trajectory/1` (execute --trajectory FILE.json, or the
  /// report's own `trajectory`); required with a report.
  std::optional<io::Json> trajectory;
  /// Frames per second of a plan's SLIP animation (planTrajectory's rate).
  double plan_rate = 100.0;
  std::string title;  ///< "" for a title made from the inputs
};

/// The page's data. Checks the report and the trajectory (common::FieldError naming the field:
/// `report.steps[3].foothold.planned.x`, `trajectory.rows[10][4]`): the report must be of this
/// plan (model and planned footholds to 1e-9 m), the trajectory of the report's model with the
/// model's columns and finite coordinates, times increasing.
[[nodiscard]] io::Json viewData(const ViewSources& sources);

/// The page for \p data (viewData's document): HTML with the style, the script and the data
/// inline. The data is embedded as JSON in a script element, '<' escaped, so no text in it
/// (a terrain's name, a report's message) can close the element.
[[nodiscard]] std::string viewHtml(const io::Json& data);

}  // namespace slipstep::render
