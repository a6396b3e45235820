#pragma once
/// \file
/// A terrain: the ground polyline, forbidden x intervals, obstacle polygons and the foothold
/// rules of the contract's `slipstep.terrain/1` format (docs/INTERFACE.md).
/// World frame: x forward, y up, metres.

#include <slipstep/common/field_error.hpp>
#include <slipstep/common/point.hpp>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace slipstep::terrain {

using common::Point;  ///< m, frame W

/// An x interval where no foot may land (a hole, water). `label` is free text.
struct ForbiddenInterval {
  double from = 0.0;
  double to = 0.0;
  std::string label;
};

/// A simple polygon the body and the stance leg must not touch (vertices in order, not
/// closed: the last vertex connects to the first).
using Polygon = std::vector<Point>;

/// Foothold rules. Absent rules are infinite (height, slope) or zero (margin).
struct Rules {
  double max_abs_height = std::numeric_limits<double>::infinity();  ///< |ground| >= this: forbidden
  double max_slope = std::numeric_limits<double>::infinity();       ///< |dy/dx| > this: forbidden
  double edge_margin = 0.0;  ///< forbidden within this of a vertical step or forbidden interval
};

/// The raw content of a terrain document, before validation.
struct TerrainSpec {
  std::string name;
  std::vector<Point> profile;  ///< x non-decreasing; equal x = vertical step
  std::vector<ForbiddenInterval> forbidden;
  std::vector<Polygon> obstacles;
  Rules rules;
};

/// A validated, immutable terrain. Construction checks every rule of the format and throws
/// common::FieldError with the field's path in the document (`profile[3][0]`); duplicate profile
/// points are removed (so no zero-length segment exists), forbidden intervals are sorted. After
/// that every query is well defined.
class Terrain {
 public:
  static constexpr std::size_t kMaxProfilePoints = 1'000'000;

  explicit Terrain(TerrainSpec spec);

  [[nodiscard]] const std::string& name() const { return spec_.name; }
  [[nodiscard]] const std::vector<Point>& profile() const { return spec_.profile; }
  [[nodiscard]] const std::vector<ForbiddenInterval>& forbidden() const { return spec_.forbidden; }
  [[nodiscard]] const std::vector<Polygon>& obstacles() const { return spec_.obstacles; }
  [[nodiscard]] const Rules& rules() const { return spec_.rules; }
  [[nodiscard]] const TerrainSpec& spec() const { return spec_; }
  [[nodiscard]] double xMin() const { return spec_.profile.front().x; }
  [[nodiscard]] double xMax() const { return spec_.profile.back().x; }
  /// Lowest and highest profile heights [m].
  [[nodiscard]] double yMin() const { return y_min_; }
  [[nodiscard]] double yMax() const { return y_max_; }

  /// Ground height at x [m]: the polyline, the higher side at a vertical step; clamps x to
  /// [xMin, xMax]. O(log n).
  [[nodiscard]] double groundHeight(double x) const;
  /// Highest ground over x in [min(a, b), max(a, b)] (m): the ends' heights and every profile
  /// vertex between them (the top of a riser included). Outside the profile, as groundHeight.
  [[nodiscard]] double maxHeight(double a, double b) const;
  /// True if x lies inside any forbidden interval (closed).
  [[nodiscard]] bool inForbiddenInterval(double x) const;

 private:
  TerrainSpec spec_;
  double y_min_ = 0.0, y_max_ = 0.0;
};

}  // namespace slipstep::terrain
