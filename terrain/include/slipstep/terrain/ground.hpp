#pragma once
/// \file
/// A Terrain as the simulator's Ground (common/ground.hpp): height from the polyline (the
/// higher side at a vertical step, clamped to the terrain's x range), normal of the segment of
/// positive length under x.

#include <slipstep/common/ground.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain {

/// Keeps a reference: the terrain must outlive the adapter.
class TerrainGround final : public common::Ground {
 public:
  explicit TerrainGround(const Terrain& terrain) : terrain_(terrain) {}
  [[nodiscard]] double height(double x) const override { return terrain_.groundHeight(x); }
  [[nodiscard]] Point normal(double x) const override;
  [[nodiscard]] const Terrain& terrain() const { return terrain_; }

 private:
  const Terrain& terrain_;
};

}  // namespace slipstep::terrain
