#pragma once
/// \file
/// 2.5-D elevation maps (grid_map's layout) and the sagittal terrain along a line through one.
///
/// Map frame M: x and y horizontal, z up, metres. A map is a square-celled grid of `rows` x
/// `cols` cells of side `resolution`, centred at `position`, indexed as grid_map indexes it:
/// cell (i, j) has its centre at
///     x = position.x + length_x / 2 - (i + 1/2) resolution,
///     y = position.y + length_y / 2 - (j + 1/2) resolution,
/// with length_x = rows * resolution and length_y = cols * resolution: row 0 is the largest x,
/// column 0 the largest y. A height is NaN where the cell is unknown.
///
/// The slice (sliceHeightMap) is the profile seen walking from a point along a heading: the
/// terrain's x is the distance s along the line, its y the height. Between cell centres the
/// ground is bilinear; where two neighbouring cells differ by more than the step threshold the
/// ground has a vertical step at their shared boundary, and the cells beside such a step are
/// flat treads at their own heights (a bilinear patch would smear the step into a ramp).
/// Unknown cells are forbidden stretches; the 2-D rules (cross-slope, roughness in a foot-sized
/// window) forbid cells the profile alone cannot judge.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain {

struct HeightMap {
  /// Grids larger than this are refused where they are read (25e6 cells: 200 MB of doubles).
  static constexpr std::size_t kMaxCells = 25'000'000;

  std::string name;
  double resolution = 0.0;         ///< m, the side of a cell (> 0)
  double position_x = 0.0;         ///< m, the map's centre in M
  double position_y = 0.0;
  std::size_t rows = 0, cols = 0;  ///< cells along x (index i) and along y (index j)
  std::vector<double> elevation;   ///< rows * cols, row-major: (i, j) at i * cols + j; NaN unknown

  [[nodiscard]] double at(std::size_t i, std::size_t j) const { return elevation[i * cols + j]; }
  [[nodiscard]] double lengthX() const { return static_cast<double>(rows) * resolution; }
  [[nodiscard]] double lengthY() const { return static_cast<double>(cols) * resolution; }
  /// The centre of cell (i, j) in M.
  [[nodiscard]] double centreX(std::size_t i) const;
  [[nodiscard]] double centreY(std::size_t j) const;
  /// Whether (x, y) lies on the map (its closed rectangle).
  [[nodiscard]] bool contains(double x, double y) const;
};

/// Checks a map's shape and values: resolution > 0 and finite, at least 2 x 2 cells and at
/// most kMaxCells, `elevation` of rows * cols values, each finite or NaN, position finite.
/// Throws common::FieldError at `field` ("elevation", "resolution", ...) prefixed by \p path.
void validate(const HeightMap& map, const std::string& path = "");

/// How a slice is taken and judged. Absent 2-D rules (infinity) forbid nothing.
struct SliceOptions {
  double from_x = 0.0, from_y = 0.0;  ///< m, the start of the line in M (on the map)
  double heading = 0.0;               ///< rad, the line's direction from M's x axis, about z
  /// m; infinity: to where the line leaves the map. At least two cells long.
  double length = std::numeric_limits<double>::infinity();
  /// m; neighbouring cells differing by more are a vertical step. NaN: the map's resolution
  /// (a rise steeper than 45 degrees from one cell to the next).
  double step_threshold = std::numeric_limits<double>::quiet_NaN();
  /// |dz/dn| across the heading (n: the horizontal normal of the line) above this forbids the cell.
  double max_cross_slope = std::numeric_limits<double>::infinity();
  /// m; the largest deviation of the heights in the foot window from their least-squares plane
  /// above this forbids the cell.
  double max_roughness = std::numeric_limits<double>::infinity();
  /// m, the side of the square foot window (centred on the cell's centre, aligned with the
  /// map); NaN: three cells.
  double foot_size = std::numeric_limits<double>::quiet_NaN();
  Rules rules;  ///< the sliced terrain's own 1-D rules (edge margin, slope, height)
};

/// The sagittal terrain along the options' line (docs/INTERFACE.md, the heightmap section): its
/// profile, starting at x = 0, sampled at every crossing of a cell boundary and of a line of
/// cell centres and midway between (bilinear heights are quadratic along a line; with the
/// midpoints the polyline is within resolution^2 * curvature / 32 of them); forbidden stretches
/// labelled "unknown", "cross_slope" and "roughness"; the options' rules. Throws
/// common::FieldError for a start off the map (at "from"), a slice shorter than two cells (at
/// "length") or a line with no known cell.
[[nodiscard]] TerrainSpec sliceHeightMap(const HeightMap& map, const SliceOptions& options);

/// The map of a sagittal profile swept sideways: cells of `resolution` along x from
/// profile.front().x to profile.back().x, `cols` cells wide (y centred on 0), each cell the
/// ground height (the higher side at a step) at its centre's x; row 0 is the largest x (the
/// grid_map order). The inverse of a slice along heading 0 from the left edge at y = 0, to
/// within the resolution (steps move to cell boundaries).
[[nodiscard]] HeightMap rasteriseProfile(const Terrain& terrain, double resolution, std::size_t cols);

}  // namespace slipstep::terrain
