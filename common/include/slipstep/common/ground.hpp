#pragma once
/// \file
/// The ground as a simulator sees it: a height and a unit normal at each x of the sagittal
/// plane (frame W, metres). The minimal interface between the terrain documents and the
/// rigid-body layer (after towr's terrain/height_map.h): multibody simulates on any Ground and
/// never sees a terrain document; terrain::TerrainGround adapts a Terrain, a test can pass a
/// plane or a step in a few lines, and another engine (MuJoCo) can be fed the same profile.

#include <slipstep/common/point.hpp>

namespace slipstep::common {

class Ground {
 public:
  virtual ~Ground() = default;
  /// Height of the ground at x (m), for every finite x.
  [[nodiscard]] virtual double height(double x) const = 0;
  /// Outward unit normal of the ground under x (a vector, not a point; straight up where the
  /// ground is a vertical step or undefined).
  [[nodiscard]] virtual Point normal(double x) const = 0;
};

}  // namespace slipstep::common
