#pragma once
/// \file
/// Clearance queries for a planner's validity checks, backed by a CGAL AABB tree over the
/// ground polyline and the obstacle edges (CGAL stays inside terrain/src).

#include <memory>
#include <optional>

#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain {

/// Result of checking a ballistic flight against the terrain.
struct FlightClearance {
  bool clear = true;            ///< above the ground and outside every obstacle throughout
  bool hits_obstacle = false;   ///< crosses or lies inside an obstacle
  double min_clearance = 0.0;   ///< minimum of (body y - ground y at body x) [m]
  double x_at_min = 0.0;        ///< where that minimum is reached [m]
};

/// Spatial index over one terrain. Immutable after construction and safe to query from
/// several threads at once. Keeps a reference to the terrain, which must outlive it.
class Clearance {
 public:
  explicit Clearance(const Terrain& terrain);
  ~Clearance();
  Clearance(Clearance&&) noexcept;
  Clearance& operator=(Clearance&&) noexcept;
  Clearance(const Clearance&) = delete;
  Clearance& operator=(const Clearance&) = delete;

  [[nodiscard]] const Terrain& terrain() const { return *terrain_; }

  /// Ground height at x (the higher side at a vertical step) [m].
  [[nodiscard]] double groundHeight(double x) const;

  /// True if the point is strictly inside or on the boundary of an obstacle.
  [[nodiscard]] bool insideObstacle(const Point& p) const;

  /// The stance leg from foot to body is clear: the body is above the ground and outside
  /// every obstacle, and the segment meets no ground segment or obstacle edge except within
  /// `foot_tolerance` of the foot.
  [[nodiscard]] bool legClear(const Point& foot, const Point& body,
                              double foot_tolerance = 1e-9) const;

  /// Ballistic flight from `start` with velocity (vx > 0, vy) under gravity g, up to the
  /// abscissa x_end > start.x. Exact for the polyline: the vertical clearance to a linear
  /// segment is concave along a parabola, so its minimum is at segment ends, and obstacle
  /// edges are intersected by solving the quadratic.
  /// First point at or after start.x (up to x_max) where a ballistic path from `start` with
  /// velocity (vx > 0, vy) meets the ground polyline, solved exactly per segment (a wall of a
  /// vertical step is met at its x). The start itself if it is not above the ground;
  /// nullopt if the path stays above the ground up to x_max. Obstacles are not considered.
  [[nodiscard]] std::optional<Point> firstGroundContact(const Point& start, double vx, double vy,
                                                        double x_max, double g = 9.81) const;

  [[nodiscard]] FlightClearance flightClearance(const Point& start, double vx, double vy,
                                                double x_end, double g = 9.81) const;

 private:
  struct Index;
  const Terrain* terrain_;
  std::unique_ptr<Index> index_;
};

}  // namespace slipstep::terrain
