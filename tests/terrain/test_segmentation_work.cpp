// The work bound of segmentation (terrain::segmentationWork, kMaxSegmentationWork) and its stop:
// the estimate against an independent brute-force count over every (profile segment, obstacle,
// edge) on hand-built and random terrains; io's terrainFromJson refusing a terrain above the limit
// at "<path>.obstacles" and accepting one at it; segment() throwing common::Cancelled when its
// flag is set and answering as before when it is not.
// Why: the service refuses a costly terrain from this number before spending anything on it, so
// the number must never be below the work segment() does (an upper bound), and a stop must end a
// segmentation rather than be ignored.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <slipstep/common/field_error.hpp>
#include <slipstep/common/stop_token.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include "random_terrain.hpp"

namespace slipstep::terrain::segmentation_work_test {
namespace {

// ---- the independent count ----------------------------------------------------------------

// Per (segment, polygon) pair, by plain loops: the filter test; when the segment meets the
// polygon's x extent, 4 visits per vertex (edge intersections, inside tests at the ends and the
// middle); and 4 more per vertex for every edge whose bounding box meets the segment's (the
// only edges that can cross it, each adding two tested pieces). The estimate replaces the
// segment's own heights by the profile's over the edge's x range, so it may only be larger.
struct BruteCount {
  double filter = 0.0;
  double under = 0.0;
  double edges = 0.0;
  [[nodiscard]] double total() const { return filter + under + edges; }
};

BruteCount bruteForce(const TerrainSpec& s) {
  BruteCount c;
  for (std::size_t i = 0; i + 1 < s.profile.size(); ++i) {
    const Point& a = s.profile[i];
    const Point& b = s.profile[i + 1];
    const double sx0 = std::min(a.x, b.x), sx1 = std::max(a.x, b.x);
    const double sy0 = std::min(a.y, b.y), sy1 = std::max(a.y, b.y);
    for (const Polygon& poly : s.obstacles) {
      c.filter += 1.0;
      if (poly.empty()) continue;
      const double v = static_cast<double>(poly.size());
      double lo = poly[0].x, hi = poly[0].x;
      for (const Point& q : poly) {
        lo = std::min(lo, q.x);
        hi = std::max(hi, q.x);
      }
      if (!(sx1 >= lo && sx0 <= hi)) continue;
      c.under += 4.0 * v;
      for (std::size_t k = 0; k < poly.size(); ++k) {
        const Point& p = poly[k];
        const Point& q = poly[(k + 1) % poly.size()];
        const bool x_meet = std::max(p.x, q.x) >= sx0 && std::min(p.x, q.x) <= sx1;
        const bool y_meet = std::max(p.y, q.y) >= sy0 && std::min(p.y, q.y) <= sy1;
        if (x_meet && y_meet) c.edges += 4.0 * v;
      }
    }
  }
  return c;
}

double segmentsOf(const TerrainSpec& s) { return s.profile.size() > 1 ? static_cast<double>(s.profile.size() - 1) : 0.0; }

// The estimate bounds the brute count from above, and its filter term is exactly the brute's.
void expectBound(const TerrainSpec& s) {
  const BruteCount brute = bruteForce(s);
  const double estimate = segmentationWork(s);
  EXPECT_DOUBLE_EQ(brute.filter, segmentsOf(s) * static_cast<double>(s.obstacles.size()));
  EXPECT_LE(brute.total(), estimate * (1.0 + 1e-12));
}

// A unit grid profile 0, 1, ..., n on flat ground.
std::vector<Point> grid(int n) {
  std::vector<Point> p;
  for (int i = 0; i <= n; ++i) p.push_back({static_cast<double>(i), 0.0});
  return p;
}

Polygon box(double x0, double x1, double y0 = -0.5, double y1 = 0.5) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

TerrainSpec specOf(std::vector<Point> profile, std::vector<Polygon> obstacles) {
  TerrainSpec s;
  s.profile = std::move(profile);
  s.obstacles = std::move(obstacles);
  return s;
}

// ---- the estimate against hand counts ---------------------------------------------------------

TEST(SegmentationWork, HandCountsOnAUnitGrid) {
  // 10 segments [0,1] ... [9,10] on y = 0. A box over [2.5, 3.5] x [-0.5, 0.5]: 10 filter tests;
  // [2,3] and [3,4] under it, 4 x 4 visits each; its two vertical edges reach y = 0, each over one
  // segment (16 visits); its horizontal edges do not (y = -0.5, 0.5).
  EXPECT_DOUBLE_EQ(segmentationWork(specOf(grid(10), {box(2.5, 3.5)})), 10.0 + 2.0 * 16.0 + 2.0 * 16.0);
  EXPECT_DOUBLE_EQ(bruteForce(specOf(grid(10), {box(2.5, 3.5)})).total(), 10.0 + 2.0 * 16.0 + 2.0 * 16.0);
  // Inside one segment: [4,5] under it, each vertical edge over it.
  EXPECT_DOUBLE_EQ(segmentationWork(specOf(grid(10), {box(4.2, 4.8)})), 10.0 + 16.0 + 2.0 * 16.0);
  // Lifted off the ground: no edge can cross, only the segments under it.
  EXPECT_DOUBLE_EQ(segmentationWork(specOf(grid(10), {box(2.5, 3.5, 1.0, 2.0)})), 10.0 + 2.0 * 16.0);
  // A triangle over [0.5, 7.5] standing on y = 0: [0,1] ... [7,8] under it (8 x 3 x 4); its base
  // (on the ground) over the same 8 segments, and each slanted edge over 5 (closed intervals:
  // x in [0.5, 4] meets [0,1] ... [4,5], x in [4, 7.5] meets [3,4] ... [7,8]) reaching y = 0:
  // (8 + 5 + 5) x 3 x 4.
  EXPECT_DOUBLE_EQ(segmentationWork(specOf(grid(10), {{{0.5, 0.0}, {7.5, 0.0}, {4.0, 1.0}}})),
                   10.0 + 8.0 * 12.0 + 18.0 * 12.0);
  // No obstacles: nothing to test; a single point: no segment.
  EXPECT_DOUBLE_EQ(segmentationWork(specOf(grid(10), {})), 0.0);
  EXPECT_DOUBLE_EQ(segmentationWork(specOf({{0.0, 0.0}}, {box(0.0, 1.0)})), 0.0);
}

TEST(SegmentationWork, BoxesPastTheProfileEndsCostOnlyTheFilter) {
  for (const Polygon& p : {box(20.0, 21.0), box(-5.0, -4.0)}) {
    SCOPED_TRACE("box x from " + std::to_string(p[0].x));
    EXPECT_DOUBLE_EQ(segmentationWork(specOf(grid(10), {p})), 10.0);
  }
  for (const Polygon& p : {box(-1.0, 5.0), box(5.0, 12.0)}) expectBound(specOf(grid(10), {p}));
}

TEST(SegmentationWork, VerticalStepsCountAsSegments) {
  // Segments [0,1], the step at x = 1, [1,2] (y 0.2), the step at x = 2, [2,3] (y 0.4). A box over
  // [1, 1.5] x [-1, 1]: the first three under it (48); its left edge (x = 1) over those three
  // (48), its right edge (x = 1.5) over [1,2] (16); the horizontal edges miss the heights.
  const std::vector<Point> steps = {{0, 0}, {1, 0}, {1, 0.2}, {2, 0.2}, {2, 0.4}, {3, 0.4}};
  const TerrainSpec s = specOf(steps, {box(1.0, 1.5, -1.0, 1.0)});
  EXPECT_DOUBLE_EQ(segmentationWork(s), 5.0 + 48.0 + 48.0 + 16.0);
  EXPECT_DOUBLE_EQ(bruteForce(s).total(), 5.0 + 48.0 + 48.0 + 16.0);
  expectBound(specOf(steps, {box(2.0, 2.5, -1.0, 1.0)}));
}

// A comb: one segment under a polygon whose teeth cross it again and again. Its inside tests
// grow as vertices squared, and so does the estimate (a linear count would let it through).
TEST(SegmentationWork, ACombCostsVerticesSquared) {
  for (const int teeth : {10, 100, 1000}) {
    Polygon comb;
    for (int t = 0; t < teeth; ++t) {
      const double x = 0.1 + 0.8 * t / teeth, w = 0.4 / teeth;
      comb.push_back({x, -1.0});
      comb.push_back({x + w, 1.0});
    }
    comb.push_back({0.9, 2.0});
    comb.push_back({0.1, 2.0});
    const TerrainSpec s = specOf({{0.0, 0.0}, {1.0, 0.0}}, {comb});
    const double v = static_cast<double>(comb.size());
    SCOPED_TRACE(std::to_string(teeth) + " teeth");
    expectBound(s);
    EXPECT_GE(segmentationWork(s), 4.0 * v * (2.0 * teeth));  // every tooth edge can cross
  }
}

// Random terrains (the shared generator's, and denser ones with polygons of many vertices, some
// outside the profile): the estimate bounds the brute count.
TEST(SegmentationWork, BoundsTheBruteCountOnRandomTerrains) {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("randomTerrain seed " + std::to_string(seed));
    expectBound(test::randomTerrain(seed));
    if (::testing::Test::HasFailure()) return;
  }
  std::mt19937_64 rng(20261223);
  auto U = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  for (int trial = 0; trial < 100; ++trial) {
    SCOPED_TRACE("dense trial " + std::to_string(trial));
    TerrainSpec s;
    double x = U(-3.0, 3.0);
    const int points = 2 + static_cast<int>(U(0.0, 300.0));
    for (int i = 0; i < points; ++i) {
      s.profile.push_back({x, U(-1.0, 1.0)});
      if (U(0.0, 1.0) < 0.2) s.profile.push_back({x, U(-1.0, 1.0)});  // vertical step
      x += U(0.001, 0.5);
    }
    const double x0 = s.profile.front().x, x1 = s.profile.back().x;
    const int polys = static_cast<int>(U(0.0, 6.0));
    for (int k = 0; k < polys; ++k) {
      // A star-shaped polygon of 3..60 vertices anywhere from before the profile to after it.
      const double cx = U(x0 - 5.0, x1 + 5.0), cy = U(-1.0, 1.0), r = U(0.01, 3.0);
      const int n = 3 + static_cast<int>(U(0.0, 58.0));
      Polygon p;
      for (int i = 0; i < n; ++i) {
        const double a = 2.0 * 3.141592653589793 * i / n;
        const double ri = r * U(0.3, 1.0);
        p.push_back({cx + ri * std::cos(a), cy + ri * std::sin(a)});
      }
      // Now and then a vertex exactly on a profile point's x (closed-interval touching).
      if (U(0.0, 1.0) < 0.3) p[0].x = s.profile[std::uniform_int_distribution<std::size_t>(0, s.profile.size() - 1)(rng)].x;
      s.obstacles.push_back(std::move(p));
    }
    expectBound(s);
    if (::testing::Test::HasFailure()) return;
  }
}

// ---- the limit where a terrain is read -----------------------------------------------------

// A flat profile of `segments` segments over [0, 100] under one convex polygon of `vertices`
// vertices spanning more than the profile, 4 to 6 m above it: every segment is under it and no
// edge reaches the ground, so the work is segments x (1 + 4 vertices) by the brute count.
io::Json wideTerrain(int segments, int vertices) {
  io::Json prof = io::Json::array();
  for (int i = 0; i <= segments; ++i) prof.push_back({100.0 * i / segments, 0.0});
  io::Json poly = io::Json::array();
  for (int i = 0; i < vertices; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / vertices;
    poly.push_back({50.0 + 51.0 * std::cos(a), 5.0 + 1.0 * std::sin(a)});
  }
  return io::Json{{"format", "slipstep.terrain/1"}, {"profile", prof}, {"obstacles", io::Json::array({poly})}};
}

// The spec of such a document read by hand (not by io), for the brute count.
TerrainSpec specOfDocument(const io::Json& doc) {
  TerrainSpec s;
  for (const auto& p : doc["profile"]) s.profile.push_back({p[0].get<double>(), p[1].get<double>()});
  for (const auto& poly : doc["obstacles"]) {
    Polygon vertices;
    for (const auto& v : poly) vertices.push_back({v[0].get<double>(), v[1].get<double>()});
    s.obstacles.push_back(std::move(vertices));
  }
  return s;
}

TEST(SegmentationWorkLimit, TerrainFromJsonRefusesAboveTheLimitNamingObstacles) {
  ASSERT_DOUBLE_EQ(kMaxSegmentationWork, 1e9);
  // 20000 segments x (1 + 4 x 12500 vertices) = 1.00002e9 > 1e9.
  const io::Json over = wideTerrain(20000, 12500);
  ASSERT_DOUBLE_EQ(bruteForce(specOfDocument(over)).total(), 20000.0 * 50001.0);
  try {
    (void)io::terrainFromJson(over, "terrain");
    FAIL() << "a terrain of 1.00002e9 vertex visits was accepted";
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "terrain.obstacles") << e.what();
    EXPECT_NE(e.rule().find("1e9"), std::string::npos) << e.rule();
  }
  try {
    (void)io::terrainFromJson(over);
    FAIL();
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "obstacles") << e.what();
  }
}

TEST(SegmentationWorkLimit, TerrainFromJsonAcceptsOneUnderTheLimit) {
  // 20000 x (1 + 4 x 12499) = 9.9994e8: under 1e9, accepted.
  const io::Json at = wideTerrain(20000, 12499);
  ASSERT_DOUBLE_EQ(bruteForce(specOfDocument(at)).total(), 20000.0 * 49997.0);
  const Terrain t = io::terrainFromJson(at, "terrain");
  EXPECT_EQ(t.profile().size(), 20001u);
  ASSERT_EQ(t.obstacles().size(), 1u);
  EXPECT_EQ(t.obstacles()[0].size(), 12499u);
  // A smaller one, segmented: the obstacle is 4 m above the ground, so everything is allowed.
  const Terrain small = io::terrainFromJson(wideTerrain(200, 99));
  const Segmentation seg = segment(small);
  ASSERT_EQ(seg.allowed.size(), 1u);
  EXPECT_DOUBLE_EQ(seg.allowed[0].from, 0.0);
  EXPECT_DOUBLE_EQ(seg.allowed[0].to, 100.0);
  EXPECT_TRUE(seg.forbidden.empty());
}

// ---- the stop ---------------------------------------------------------------------------------

TEST(SegmentationStop, ASetFlagThrowsCancelled) {
  std::atomic<bool> stop{true};
  // Flat ground [0, 4] with a box on [1, 2] (one segment, and a random terrain with many).
  const Terrain boxed(specOf({{0, 0}, {4, 0}}, {box(1.0, 2.0)}));
  EXPECT_THROW((void)segment(boxed, common::StopToken(&stop)), common::Cancelled);
  const Terrain random(test::randomTerrain(7));
  EXPECT_THROW((void)segment(random, common::StopToken(&stop)), common::Cancelled);
  // io's segment result (the service's segment method) passes the stop on.
  EXPECT_THROW((void)io::segmentToJson(random, std::nullopt, "resolution", common::StopToken(&stop)), common::Cancelled);
}

TEST(SegmentationStop, AnUnsetFlagGivesTheSameAnswer) {
  std::atomic<bool> stop{false};
  // By hand: the box forbids [1, 2]; allowed [0, 1] and [2, 4].
  const Terrain boxed(specOf({{0, 0}, {4, 0}}, {box(1.0, 2.0)}));
  const Segmentation s = segment(boxed, common::StopToken(&stop));
  ASSERT_EQ(s.allowed.size(), 2u);
  EXPECT_DOUBLE_EQ(s.allowed[0].from, 0.0);
  EXPECT_DOUBLE_EQ(s.allowed[0].to, 1.0);
  EXPECT_DOUBLE_EQ(s.allowed[1].from, 2.0);
  EXPECT_DOUBLE_EQ(s.allowed[1].to, 4.0);
  ASSERT_EQ(s.forbidden.size(), 1u);
  EXPECT_DOUBLE_EQ(s.forbidden[0].from, 1.0);
  EXPECT_DOUBLE_EQ(s.forbidden[0].to, 2.0);
  EXPECT_EQ(s.forbidden[0].reason, ForbidReason::obstacle);
  // Random terrains: with the token or without, the same stretches to the bit.
  for (unsigned seed = 1; seed <= 50; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Terrain t(test::randomTerrain(seed));
    const Segmentation a = segment(t), b = segment(t, common::StopToken(&stop));
    ASSERT_EQ(a.allowed.size(), b.allowed.size());
    ASSERT_EQ(a.forbidden.size(), b.forbidden.size());
    for (std::size_t i = 0; i < a.allowed.size(); ++i) {
      EXPECT_EQ(a.allowed[i].from, b.allowed[i].from);
      EXPECT_EQ(a.allowed[i].to, b.allowed[i].to);
    }
    for (std::size_t i = 0; i < a.forbidden.size(); ++i) {
      EXPECT_EQ(a.forbidden[i].from, b.forbidden[i].from);
      EXPECT_EQ(a.forbidden[i].to, b.forbidden[i].to);
      EXPECT_EQ(a.forbidden[i].reason, b.forbidden[i].reason);
    }
  }
}

}  // namespace
}  // namespace slipstep::terrain::segmentation_work_test
