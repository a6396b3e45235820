#pragma once
/// \file
/// Terrain drawing on the SVG canvas (plot/svg_plot.hpp): the ground, the allowed and forbidden
/// stretches of a segmentation, obstacles and their labels.

#include <slipstep/plot/svg_plot.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <slipstep/dynamics/states.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace slipstep::render {

/// Colours used by drawTerrain.
inline constexpr std::string_view kGroundColour = "#404040";
inline constexpr std::string_view kGroundFillColour = "#e8e2d6";
inline constexpr std::string_view kAllowedColour = "#2ca02c";
inline constexpr std::string_view kObstacleFillColour = "#9a9a9a";
inline constexpr std::string_view kObstacleStrokeColour = "#505050";
/// Forbidden stretches are shades of red, one per reason, so the legend can tell them apart.
[[nodiscard]] std::string_view forbidColour(terrain::ForbidReason reason);

struct DrawTerrainOptions {
  double stretch_width_px = 6.0;      ///< stroke width of allowed/forbidden stretches [px]
  double ground_width_px = 1.5;       ///< stroke width of the ground line [px]
  double point_radius_px = 4.0;       ///< radius of the mark for an isolated forbidden point
  bool fill_ground = true;            ///< shade below the ground down to the plot's y_min
  bool label_forbidden_intervals = true;  ///< print each forbidden interval's label
};

/// Draw a terrain and its segmentation on `plot`: the ground (filled below, dark grey line
/// on top), each allowed interval as one green stroke and each forbidden stretch as one red
/// stroke following the ground between its ends (ground height interpolated there; an
/// isolated forbidden point as one small red circle), obstacles as filled grey polygons and,
/// optionally, the forbidden intervals' labels. Elements carry the classes `allowed`,
/// `forbidden forbidden-<reason>`, `ground`, `obstacle`, `forbidden-label`.
void drawTerrain(plot::SvgPlot& plot, const terrain::Terrain& terrain, const terrain::Segmentation& seg,
                 const DrawTerrainOptions& options = {});

/// How much of the world a terrain-frame drawing (terrain, plan, execution) shows, and at
/// what aspect: the `--svg-true-aspect` and `--svg-x-range` flags of plan and execute.
struct SvgView {
  /// True shape: one metre up is as long as one metre along (vertical scale 1); the plot
  /// area's height follows the world's aspect, not clamped to [min, max]_plot_height_px
  /// (a long flat view is then a thin strip, a short one a tall picture; at most
  /// kTrueAspectMaxPx).
  bool true_aspect = false;
  /// Set: the x axis is exactly [min, max] (metres, min < max): what lies outside is clipped
  /// or not drawn, and the y range covers only the ground, obstacles and bodies inside it.
  /// Unset: the terrain's x range with 1% either side.
  std::optional<dynamics::Range> x_range;
};

/// The tallest plot area a true-aspect view is given [px].
inline constexpr double kTrueAspectMaxPx = 20000.0;

/// The x bounds of a terrain drawing under `view`: view.x_range, or the terrain's x range
/// with 1% either side (so the end strokes are not half clipped).
[[nodiscard]] std::pair<double, double> viewXBounds(const terrain::Terrain& terrain, const SvgView& view);

/// Lowest and highest ground and obstacle point over [x_lo, x_hi] (the ends interpolated;
/// obstacles that reach into the interval count whole); the terrain's own extent when
/// nothing of it lies there.
[[nodiscard]] std::pair<double, double> groundExtent(const terrain::Terrain& terrain, double x_lo, double x_hi);

struct TerrainPlotOptions {
  double width_px = 1600.0;
  double body_headroom = 1.5;          ///< world space above the highest ground [m]
  double vertical_exaggeration = 1.0;  ///< see PlotOptions (clamping keeps flat terrain readable)
  double min_plot_height_px = 240.0;
  double max_plot_height_px = 700.0;
  std::string title{};                 ///< empty: "terrain <name>"
  plot::LegendPlacement legend = plot::LegendPlacement::below;
  DrawTerrainOptions draw{};
  SvgView view{};  ///< x range and true aspect (replace vertical_exaggeration and the clamps)
  /// Set: the plot reaches at least this high [m] instead of the highest ground plus
  /// body_headroom (a plan's body path plus its margin).
  std::optional<double> y_top;
};

/// A canvas sized to the terrain (its x range, or options.view's, the lowest ground or
/// obstacle below, the highest ground plus `body_headroom` (or y_top) or obstacle above), with
/// the terrain drawn by drawTerrain and a legend: allowed, and one entry per forbid reason
/// that occurs.
[[nodiscard]] plot::SvgPlot plotTerrain(const terrain::Terrain& terrain, const terrain::Segmentation& seg,
                                  const TerrainPlotOptions& options = {});

}  // namespace slipstep::render
