#pragma once
/// \file
/// SVG output without external libraries: a 2-D canvas in world coordinates (metres, y up).
/// The drawings of terrains, plans, executions, experiments and walks are built on it in
/// slipstep::render.
///
/// Why a canvas class rather than one function per picture: terrains, segmentations and,
/// later, plans (body path, landing points, apexes) are drawn on the same axes, so the
/// world-to-pixel transform and a few general primitives live in one place and each layer
/// only adds elements. The SVG is assembled as text; every string that reaches the output
/// is XML-escaped, every number is finite and written in the C locale.

#include <slipstep/common/xml.hpp>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <slipstep/common/point.hpp>

namespace slipstep::plot {

using common::Point;

/// A position in SVG pixels: x right, y down, origin at the top-left corner of the image.
struct PixelPoint {
  double x = 0.0;
  double y = 0.0;
};

/// Space around the plot area for tick labels, axis labels and the title [px].
struct Margins {
  double left = 64.0;
  double right = 24.0;
  double top = 40.0;
  double bottom = 48.0;
};

/// Where the legend goes: in a strip under the x-axis label (the image grows by its rows,
/// nothing is covered), or in a box at the top right inside the plot area.
enum class LegendPlacement { below, inside };

/// Canvas layout. The plot-area height follows from the world aspect ratio times
/// `vertical_exaggeration`, clamped to [min_plot_height_px, max_plot_height_px]; the
/// clamp means the effective exaggeration may differ (the y-axis label then states it).
struct PlotOptions {
  double width_px = 1000.0;            ///< total image width [px], >= margins + 50
  double vertical_exaggeration = 1.0;  ///< y scale / x scale before clamping, > 0
  double min_plot_height_px = 200.0;   ///< lower clamp of the plot-area height [px]
  double max_plot_height_px = 900.0;   ///< upper clamp of the plot-area height [px]
  Margins margins{};
  std::string title{};                 ///< drawn centred above the plot area; may be empty
  std::string x_label = "x [m]";
  std::string y_label = "y [m]";
  bool grid = true;                    ///< light grid lines at the ticks
  /// Append "vertical scale xN" to the y label when the axes are not to scale. Only for plots
  /// whose two axes are both lengths (terrain panels): every other plot (against time, against
  /// the step number, value panels) must turn it off, since there is no true shape to compare.
  bool note_exaggeration = true;
  LegendPlacement legend = LegendPlacement::below;
  /// > 0: polylines and polygons are simplified (Douglas-Peucker, in pixels) so that every
  /// dropped point lies within this many pixels of the segment that replaces it; 0 keeps every
  /// point. For dense series (thousands of samples across a panel) a sub-pixel tolerance
  /// draws the same picture with a few points per pixel column at most.
  double simplify_px = 0.0;
  /// > 0: the x ticks are never closer than this (world units; 1 for a step or apex count,
  /// whose ticks must be whole numbers). Ranges with fewer than two such ticks get finer ones.
  double x_tick_min_step = 0.0;
  /// Decimals of the pixel coordinates of polyline and polygon points, in [0, 2] (2: the
  /// other elements' precision; 1 keeps them within 0.05 px).
  int point_decimals = 2;
};

/// Stroke and fill of a primitive. Colours are any SVG colour ("#1f77b4", "red", "none").
struct Style {
  std::string stroke = "black";
  double stroke_width = 1.0;  ///< [px]
  std::string dash{};         ///< SVG stroke-dasharray, e.g. "6 3"; empty = solid
  std::string fill = "none";
  double opacity = 1.0;       ///< whole-element opacity in [0, 1]
  std::string css_class{};    ///< optional `class` attribute, for tests and styling
};

/// A stroke of `colour` and `width` px, dashed by `dash` (SVG stroke-dasharray, "" solid), with
/// the class `css` (the drawings' common style; set `fill` after for a filled shape).
[[nodiscard]] inline Style strokeStyle(std::string colour, double width, std::string dash = {}, std::string css = {}) {
  Style s;
  s.stroke = std::move(colour);
  s.stroke_width = width;
  s.dash = std::move(dash);
  s.css_class = std::move(css);
  return s;
}

enum class TextAnchor { start, middle, end };

struct TextStyle {
  double size_px = 12.0;
  std::string colour = "black";
  TextAnchor anchor = TextAnchor::start;
  double dx_px = 0.0;  ///< pixel offset from the anchor point (x right)
  double dy_px = 0.0;  ///< pixel offset from the anchor point (y down)
  std::string css_class{};
};

/// Marker shapes, sized by their half-extent in pixels.
enum class MarkerShape { cross, x, circle, square, diamond, triangle };

/// A 2-D SVG canvas mapping world bounds [x_min, x_max] x [y_min, y_max] (metres, y up)
/// onto a rectangular plot area with axes, ticks (1-2-5 spacing), optional grid, a title
/// and a legend. Data primitives are clipped to the plot area and drawn in call order.
class SvgPlot {
 public:
  /// Throws std::invalid_argument if a bound is not finite, x_max <= x_min, y_max <= y_min,
  /// or the options are out of range (width too small for the margins, exaggeration <= 0,
  /// min height > max height).
  SvgPlot(double x_min, double x_max, double y_min, double y_max, PlotOptions options = {});

  /// World [m] -> pixel. (x_min, y_min) maps to the bottom-left corner of the plot area,
  /// (x_max, y_max) to the top-right; points outside the bounds map outside the area.
  [[nodiscard]] PixelPoint toPixel(Point p) const;
  [[nodiscard]] double toPixelX(double x) const;
  [[nodiscard]] double toPixelY(double y) const;
  /// Pixel -> world [m], the inverse of toPixel.
  [[nodiscard]] Point toWorld(PixelPoint p) const;

  /// Image size [px]; with LegendPlacement::below the height includes the legend strip,
  /// so it grows as entries are added.
  [[nodiscard]] double width() const { return width_; }
  [[nodiscard]] double height() const;
  /// Plot-area edges [px] (left < right, top < bottom since pixel y points down).
  [[nodiscard]] double plotLeft() const { return left_; }
  [[nodiscard]] double plotRight() const { return right_; }
  [[nodiscard]] double plotTop() const { return top_; }
  [[nodiscard]] double plotBottom() const { return bottom_; }
  /// World bounds [m].
  [[nodiscard]] double xMin() const { return x_min_; }
  [[nodiscard]] double xMax() const { return x_max_; }
  [[nodiscard]] double yMin() const { return y_min_; }
  [[nodiscard]] double yMax() const { return y_max_; }
  /// Pixels per metre along x and y.
  [[nodiscard]] double scaleX() const { return sx_; }
  [[nodiscard]] double scaleY() const { return sy_; }
  /// scaleY / scaleX after clamping: how much taller than true shape the picture is.
  [[nodiscard]] double effectiveExaggeration() const { return sy_ / sx_; }
  /// Tick positions [m] drawn on each axis.
  [[nodiscard]] const std::vector<double>& xTicks() const { return x_ticks_; }
  [[nodiscard]] const std::vector<double>& yTicks() const { return y_ticks_; }

  /// Open polyline through world points (fewer than two points: nothing is drawn).
  void polyline(const std::vector<Point>& points, const Style& style);
  /// Straight segment between two world points.
  void line(Point a, Point b, const Style& style);
  /// Closed polygon (last vertex joins the first); fewer than three points: nothing drawn.
  void polygon(const std::vector<Point>& points, const Style& style);
  /// Circle at a world point with a radius in pixels (stays round under exaggeration).
  void circle(Point centre, double radius_px, const Style& style);
  /// A marker of half-extent `size_px` at a world point; one SVG element per call.
  void marker(Point p, MarkerShape shape, double size_px, const Style& style);
  /// Text anchored at a world point (escaped; newlines are not interpreted).
  void text(Point p, std::string_view content, const TextStyle& style = {});
  /// Text anchored at a pixel position, not clipped (annotations in the margins).
  void textAt(PixelPoint p, std::string_view content, const TextStyle& style = {});
  /// Open a <g> with the class `css_class` around the data elements drawn until endGroup (one
  /// drawn object of several elements, e.g. a stick figure, stays one element of the document).
  /// Groups nest; str() closes any left open.
  void beginGroup(std::string_view css_class);
  /// Close the innermost open group; throws std::logic_error when none is open.
  void endGroup();
  /// Add a legend entry: a short swatch drawn with `swatch` (as a line, or as a marker if
  /// `marker` is given) and a label, placed as PlotOptions::legend says.
  void addLegendEntry(std::string label, Style swatch);
  void addLegendEntry(std::string label, Style swatch, MarkerShape marker);

  /// The whole document, starting with the XML declaration and a single <svg> root.
  [[nodiscard]] std::string str() const;
  /// Write str() to `path`; throws std::runtime_error naming the path on failure.
  void write(const std::string& path) const;

 private:
  struct LegendEntry {
    std::string label;
    Style swatch;
    bool has_marker = false;
    MarkerShape marker = MarkerShape::cross;
  };
  [[nodiscard]] std::string axesSvg() const;
  [[nodiscard]] std::string legendSvg() const;
  /// Top-left corner of each legend entry's slot and the strip height (placement below).
  [[nodiscard]] std::pair<std::vector<PixelPoint>, double> legendBelowLayout() const;

  double x_min_, x_max_, y_min_, y_max_;
  PlotOptions options_;
  double width_ = 0.0, base_height_ = 0.0;  ///< image size without a legend strip
  double left_ = 0.0, right_ = 0.0, top_ = 0.0, bottom_ = 0.0;
  double sx_ = 1.0, sy_ = 1.0;
  std::vector<double> x_ticks_, y_ticks_;
  std::vector<std::string> elements_;     ///< clipped data elements, in call order
  std::vector<std::string> annotations_;  ///< unclipped elements (textAt)
  std::vector<LegendEntry> legend_;
  int open_groups_ = 0;
};

/// The points of `points` Douglas-Peucker keeps with tolerance `tolerance` (same units): the
/// first and last always, and enough others that every dropped point lies within `tolerance`
/// of the kept segment spanning it. tolerance <= 0 or fewer than three points: all of them.
[[nodiscard]] std::vector<PixelPoint> simplifyPolyline(const std::vector<PixelPoint>& points, double tolerance);

/// The 1-2-5 tick spacing for a range: the smallest m * 10^k, m in {1, 2, 5}, with at
/// most `target_count` intervals across `range`. Precondition: range > 0 finite,
/// target_count >= 1 (otherwise throws std::invalid_argument).
[[nodiscard]] double niceTickStep(double range, int target_count);

/// Ticks at every multiple of niceTickStep(hi - lo, target_count) within [lo, hi]
/// (a small tolerance admits ends that are multiples up to rounding), ascending. Should
/// fewer than two fall inside, the next finer 1-2-5 step is used until two do. Throws
/// std::invalid_argument unless lo < hi, both finite.
[[nodiscard]] std::vector<double> niceTicks(double lo, double hi, int target_count);

/// A tick label for `value` with the decimals the step needs ("0.25", "10", never "-0").
[[nodiscard]] std::string formatTick(double value, double step);

/// Replace & < > " ' by their XML entities (common/xml.hpp).
using common::escapeXml;

/// Panels stacked top to bottom in one SVG document (each a nested <svg>, its clip-path id
/// made unique by "-" + its name, since ids are document-wide); the width is the widest
/// panel's.
[[nodiscard]] std::string stackPlots(const std::vector<std::pair<const SvgPlot*, std::string>>& panels);

}  // namespace slipstep::plot
