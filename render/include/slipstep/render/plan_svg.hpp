#pragma once
/// \file
/// Pictures of plans, drawn on the terrain's SVG canvas (terrain/svg.hpp): the body path of
/// every jump, the footholds, the apexes and, optionally, the leg at touch-down and
/// take-off, in the style of Piovan and Byl's Fig. 6 (blue dotted mass trajectory, black
/// crosses at the landing points, magenta apex dots).
///
/// Why the body path is sampled here rather than in dynamics: it is only needed for
/// pictures, and the closed forms it samples (ballistic flight, ActiveStance::alphaAt and
/// legLength) are already public, so the picture is an independent reading of the jump.

#include <string>
#include <vector>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/planner/problem.hpp>
#include <slipstep/planner/world.hpp>
#include <slipstep/plot/svg_plot.hpp>
#include <slipstep/render/terrain_svg.hpp>

namespace slipstep::render {

/// The body (point mass) trajectory of one jump in the world frame [m], x forward, y up:
/// the descent parabola from the apex to touch-down, the stance arc
/// body = foot + l(alpha) (-cos alpha, sin alpha) with alpha = stance->alphaAt(t) sampled
/// uniformly in time t over [0, t_stance], and the ascent parabola from take-off to the next
/// apex; each phase is sampled uniformly in time with `samples_per_phase` intervals.
///
/// Layout, with n = samples_per_phase: 3n + 1 points; [0] is the apex, [n] the touch-down
/// body position, [2n] the take-off body position and [3n] the next apex, each copied
/// exactly from the jump. Consecutive phases share their end point (no duplicates).
/// Returns an empty vector for a jump that is not ok (or has no stance); n < 1 counts as 1.
[[nodiscard]] std::vector<terrain::Point> bodyPath(const dynamics::Jump& j,
                                                   int samples_per_phase = 24);

/// What drawPlan draws and how. Colours are SVG colours; sizes in pixels.
struct DrawPlanOptions {
  int samples_per_phase = 24;            ///< see bodyPath
  bool body_path = true;                 ///< class "body-path", one polyline per unbroken chain
  bool footholds = true;                 ///< class "foothold", one marker per step
  bool apexes = true;                    ///< class "apex", one marker per apex (steps + 1)
  bool legs = true;                      ///< class "leg", touch-down and take-off leg per step
  bool legend = true;                    ///< legend entries for the layers drawn
  std::string body_colour = "#1f3fd6";   ///< blue, as the paper's mass trajectory
  double body_width_px = 1.6;
  std::string body_dash = "1.5 3";       ///< dotted, as the paper
  std::string foothold_colour = "black";
  double foothold_size_px = 5.0;         ///< half-extent of the cross
  std::string apex_colour = "#d600d6";   ///< magenta, as the paper's Fig. 8
  double apex_size_px = 3.0;             ///< radius of the dot
  std::string leg_colour = "#8c8c8c";
  double leg_width_px = 0.8;
  /// The model runs on two legs taking turns (a biped: the plan's `model` has two feet), the
  /// first step on the left: the SLIP leg of step i (0-based, counted over plan.steps) is drawn
  /// in left_leg_colour for even i and right_leg_colour for odd i, classes "leg leg-left" and
  /// "leg leg-right", one legend entry each. Otherwise every leg in leg_colour.
  bool alternate_legs = false;
  std::string left_leg_colour = "#1f77b4";
  std::string right_leg_colour = "#ff7f0e";
  double biped_leg_width_px = 1.4;  ///< thicker than leg_width_px: the colour must show
};

/// Draw a plan's steps on `plot`, in world coordinates: the body path as a dotted blue
/// polyline (a new polyline starts wherever steps[i].next_apex and steps[i+1].apex differ),
/// each foothold as a black cross, the first apex and every next apex as a magenta dot and,
/// if asked, the leg (foot to body) at touch-down and take-off as thin grey lines (or in the
/// left and right colours, see alternate_legs). Steps that are not ok are skipped, and so are
/// the markers and legs of steps outside the plot's x range (a narrowed view: the body path
/// is clipped). Legend entries are added for the layers drawn when the plan has at least one
/// step.
void drawPlan(plot::SvgPlot& plot, const planner::Plan& plan, const DrawPlanOptions& options = {});

struct PlanPlotOptions {
  /// Canvas and terrain drawing. For a plan with steps, the plot reaches `margin` above the
  /// highest body point (in view); an empty `title` becomes planTitle(). The x range is the
  /// terrain's, or terrain.view's: a path beyond it is clipped.
  TerrainPlotOptions terrain{};
  DrawPlanOptions draw{};
  double margin = 0.3;  ///< world space above the highest body point [m]
};

/// "plan on <terrain>: <status>, <n> steps, cost <c>, <algorithm>" (the algorithm part is
/// omitted when plan.stats.algorithm is empty). Numbers are written in the C locale.
[[nodiscard]] std::string planTitle(const planner::World& world, const planner::Plan& plan);

/// The terrain plot of world.terrain() and world.segmentation() (terrain::plotTerrain),
/// tall enough for the body path, with the plan drawn on it by drawPlan and a title.
[[nodiscard]] plot::SvgPlot plotPlan(const planner::World& world, const planner::Plan& plan,
                                        const PlanPlotOptions& options = {});

/// Each step's number under its foothold (class "step-number", 1-based as a person counts;
/// steps not ok and footholds outside the plot's x range get none). Numbers that would
/// overlap the previous one in their row move to a second or third row below it, so close
/// footholds keep readable labels; below the plot area the rows go above the foothold.
void drawStepNumbers(plot::SvgPlot& plot, const std::vector<dynamics::Jump>& steps);

/// Marks on a plan's terrain panel: the start apex (class "start"), the goal as a vertical
/// line at goal_x (class "goal"), the step numbers (drawStepNumbers), and for a
/// receding-horizon plan a vertical line at the apex where each round after the first
/// started (class "round").
void drawPlanMarks(plot::SvgPlot& plot, const planner::Plan& plan, const dynamics::ApexState& start, double goal_x);

/// The actuator panel: per step, at its foothold x, the eq (3) actuator range [min, max] as a
/// vertical bar (class "actuator-range"), beside the SLIP's actuator bounds as horizontal
/// lines (class "actuator-bound"; an open bound is drawn nowhere and said in the title).
/// The x range is [x_min, x_max]: pass the terrain panel's (plot.xMin(), plot.xMax()) so it
/// sits under it; without them, the default terrain drawing's (viewXBounds with no view).
[[nodiscard]] plot::SvgPlot plotActuator(const planner::World& world, const planner::Plan& plan, double width_px);
[[nodiscard]] plot::SvgPlot plotActuator(const planner::World& world, const planner::Plan& plan, double width_px,
                                         double x_min, double x_max);

/// The whole plan picture: plotPlan with drawPlanMarks on top, the actuator panel below it
/// on the same x range (terrain::stackPlots).
[[nodiscard]] std::string planSvg(const planner::World& world, const planner::Plan& plan, const dynamics::ApexState& start,
                                  double goal_x, const PlanPlotOptions& options = {});

}  // namespace slipstep::render
