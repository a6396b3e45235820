// The bundled terrains load, and segment to answers worked out by hand from their files.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/terrain/clearance.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::terrain {

using slipstep::io::Json;
using slipstep::io::loadTerrainFile;
using slipstep::io::terrainFromJson;
using slipstep::io::toJson;
namespace {

Terrain bundled(const std::string& name) {
  return loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/" + name);
}

void expectIntervals(const std::vector<Interval>& got, const std::vector<Interval>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got[i].from, want[i].from, 1e-12) << i;
    EXPECT_NEAR(got[i].to, want[i].to, 1e-12) << i;
  }
}

TEST(BundledTerrain, StairsUpHaveAMarginAtEveryRiser) {
  // Risers at 3.0, 3.8, 4.6, 5.4 with margin 0.1.
  const Segmentation s = segment(bundled("stairs_up.json"));
  expectIntervals(s.allowed, {{0, 2.9}, {3.1, 3.7}, {3.9, 4.5}, {4.7, 5.3}, {5.5, 9.0}});
  for (const ForbiddenStretch& f : s.forbidden) EXPECT_EQ(f.reason, ForbidReason::edge);
}

TEST(BundledTerrain, GapsAreForbiddenWithTheirMargins) {
  const Segmentation s = segment(bundled("gaps.json"));
  expectIntervals(s.allowed, {{0, 2.9}, {3.6, 5.9}, {6.9, 9.4}, {10.8, 14.0}});
  // Hole bottoms (y = -1) break the height rule too; the explicit interval wins there.
  for (const ForbiddenStretch& f : s.forbidden)
    if (f.from >= 3.0 && f.to <= 3.5) EXPECT_EQ(f.reason, ForbidReason::forbidden);
}

TEST(BundledTerrain, WaterPondsAndMargins) {
  const Segmentation s = segment(bundled("water.json"));
  expectIntervals(s.allowed, {{0, 3.9}, {5.1, 8.9}, {10.6, 13.9}, {14.7, 20.0}});
}

TEST(BundledTerrain, ObstacleOnTheGroundForbidsFootholdsAndTheBeamBlocksFlight) {
  const Terrain t = bundled("obstacle.json");
  const Segmentation s = segment(t);
  expectIntervals(s.allowed, {{0, 14.0}, {14.4, 20.0}});
  ASSERT_EQ(s.forbidden.size(), 1u);
  EXPECT_EQ(s.forbidden[0].reason, ForbidReason::obstacle);
  const Clearance c(t);
  // Under the beam (y 1.6..1.9 over x 5..6) a flat flight at 1.7 m hits it; at 1.4 m not.
  EXPECT_TRUE(c.flightClearance({4.0, 1.7}, 30.0, 0.0, 7.0).hits_obstacle);
  EXPECT_TRUE(c.flightClearance({4.0, 1.4}, 30.0, 0.0, 7.0).clear);
}

TEST(BundledTerrain, PiovanFig6FollowsThePapersConstruction) {
  const Terrain t = bundled("piovan_fig6.json");
  EXPECT_DOUBLE_EQ(t.xMin(), 0.0);
  EXPECT_DOUBLE_EQ(t.xMax(), 50.0);
  EXPECT_DOUBLE_EQ(t.rules().max_abs_height, 0.2);
  EXPECT_DOUBLE_EQ(t.rules().edge_margin, 0.1);
  const Segmentation s = segment(t);
  const std::vector<Candidate> c = candidates(t, s, 0.1);
  EXPECT_GT(c.size(), 200u);
  for (const Candidate& k : c) EXPECT_LT(std::fabs(k.y), 0.2);
  // Pieces are 0.6 m long after the 2 m flat start.
  const auto& P = t.profile();
  for (std::size_t i = 0; i + 1 < P.size(); ++i)
    if (P[i].x != P[i + 1].x && P[i].x >= 2.0 && P[i + 1].x < 50.0)
      EXPECT_NEAR(P[i + 1].x - P[i].x, 0.6, 1e-9) << i;
}

}  // namespace
}  // namespace slipstep::terrain
