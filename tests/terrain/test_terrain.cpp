// Terrain documents: every loader rule refuses bad input with the JSON path and the rule;
// cleaning of duplicate points; ground height semantics.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/terrain/terrain.hpp>
#include <slipstep/io/terrain_json.hpp>

#include "random_terrain.hpp"

#include <random>

namespace slipstep::terrain {

using slipstep::io::Json;
using slipstep::io::loadTerrainFile;
using slipstep::io::terrainFromJson;
using slipstep::io::toJson;
namespace {

std::string errorOf(const std::string& text, const std::string& path = "") {
  try {
    (void)terrainFromJson(Json::parse(text), path);
  } catch (const common::FieldError& e) {
    return e.what();
  }
  return "";
}

std::string doc(const std::string& body) {
  return R"({"format": "slipstep.terrain/1", )" + body + "}";
}

TEST(TerrainLoader, ReadsTheContractExample) {
  const Terrain t = terrainFromJson(Json::parse(R"({"format": "slipstep.terrain/1", "name": "demo",
      "profile": [[0.0, 0.0], [0.6, 0.0], [0.6, 0.13], [1.2, 0.13]],
      "forbidden": [{"from": 12.0, "to": 13.5, "label": "water"}],
      "obstacles": [[[20.0, 0.0], [20.4, 0.0], [20.4, 1.1], [20.0, 1.1]]],
      "rules": {"max_abs_height": 0.2, "max_slope": 0.5, "edge_margin": 0.1}})"));
  EXPECT_EQ(t.name(), "demo");
  EXPECT_EQ(t.profile().size(), 4u);
  EXPECT_EQ(t.forbidden().at(0).label, "water");
  EXPECT_EQ(t.obstacles().size(), 1u);
  EXPECT_DOUBLE_EQ(t.rules().max_slope, 0.5);
  EXPECT_DOUBLE_EQ(t.xMax(), 1.2);
}

TEST(TerrainLoader, EveryRuleNamesTheFieldAndTheRule) {
  const std::string ok_profile = R"("profile": [[0, 0], [1, 0]])";
  struct Case { std::string text, expect; };
  const Case cases[] = {
      {R"({"profile": [[0, 0], [1, 0]]})", "format: is required"},
      {R"({"format": "slipstep.terrain/2", "profile": []})",
       R"(format: unknown format "slipstep.terrain/2"; expected "slipstep.terrain/1")"},
      {doc(R"("name": 3, )" + ok_profile), "name: must be a string"},
      {doc(R"("name": "a")"), "profile: is required"},
      {doc(R"("x": 1)"), "x: unknown field; expected one of format, name, profile, forbidden, obstacles, rules"},
      {doc(R"("profil": [])"), "profil: unknown field; did you mean 'profile'? expected one of format, name, profile, "
                               "forbidden, obstacles, rules"},
      {doc(R"("profile": {"a": 1})"), "profile: must be an array"},
      {doc(R"("profile": [[0, 0]])"), "profile: needs at least 2 points"},
      {doc(R"("profile": [[0, 0], [1]])"), "profile[1]: must be an [x, y] pair"},
      {doc(R"("profile": [[0, 0], [1, "a"]])"), "profile[1][1]: must be a number"},
      {doc(R"("profile": [[0, 0], [1, 0], [0.5, 0]])"), "profile[2][0]: x must not decrease (x = 0.5 after 1)"},
      {doc(R"("profile": [[0, 0], [1, 0], [1, 1], [1, 2]])"),
       "profile[3]: more than two points share x = 1 (a vertical step has exactly two)"},
      {doc(R"("profile": [[0, 0], [0, 0], [0, 1]])"), "profile: must span a positive length in x"},
      {doc(ok_profile + R"(, "forbidden": [{"from": 2, "to": 1}])"), "forbidden[0]: from must be < to (from = 2, to = 1)"},
      {doc(ok_profile + R"(, "forbidden": [{"from": 2}])"), "forbidden[0].to: is required"},
      {doc(ok_profile + R"(, "forbidden": [{"from": "a", "to": 1}])"), "forbidden[0].from: must be a number"},
      {doc(ok_profile + R"(, "obstacles": [[[0, 0], [1, 1]]])"), "obstacles[0]: a polygon needs at least 3 vertices"},
      {doc(ok_profile + R"(, "obstacles": [[[0, 0], [1, 1], [1, 0], [0, 1]]])"),
       "obstacles[0]: is not simple (its edges intersect)"},
      {doc(ok_profile + R"(, "obstacles": [[[0, 0], [1, 1], [2, 2]]])"), "obstacles[0]: is degenerate (zero area)"},
      {doc(ok_profile + R"(, "obstacles": [[[0, 0], [1, 0], [1, 0], [0, 1]]])"),
       "obstacles[0][1]: repeats the next vertex (degenerate polygon)"},
      {doc(ok_profile + R"(, "rules": {"max_abs_height": 0})"), "rules.max_abs_height: must be > 0"},
      {doc(ok_profile + R"(, "rules": {"edge_margin": -1})"), "rules.edge_margin: must be a finite number >= 0"},
      {doc(ok_profile + R"(, "rules": {"max_slope": -1})"), "rules.max_slope: must be >= 0"},
      {doc(ok_profile + R"(, "rules": [])"), "rules: must be a JSON object"},
  };
  for (const Case& c : cases) EXPECT_EQ(errorOf(c.text), c.expect) << c.text;
  // Inside a request the path is anchored at the request's field.
  EXPECT_EQ(errorOf(doc(R"("profile": [[0, 0], [1, 0], [0.5, 0]])"), "terrain"),
            "terrain.profile[2][0]: x must not decrease (x = 0.5 after 1)");
}

TEST(TerrainLoader, NonFiniteNumbersAreRefused) {
  Json j = Json::parse(doc(R"("profile": [[0, 0], [1, 0]])"));
  j["profile"][1][1] = std::numeric_limits<double>::infinity();
  try {
    (void)terrainFromJson(j);
    FAIL() << "accepted inf";
  } catch (const common::FieldError& e) {
    EXPECT_EQ(std::string(e.what()), "profile[1][1]: must be a finite number");
  }
  TerrainSpec s;
  s.profile = {{0, 0}, {1, std::nan("")}};
  EXPECT_THROW(Terrain{s}, common::FieldError);
}

TEST(TerrainLoader, TooManyPointsAreRefused) {
  TerrainSpec s;
  s.profile.resize(Terrain::kMaxProfilePoints + 1);
  for (std::size_t i = 0; i < s.profile.size(); ++i) s.profile[i] = {static_cast<double>(i), 0.0};
  try {
    Terrain t(s);
    FAIL();
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), "profile");
    EXPECT_NE(e.rule().find("at most 1000000"), std::string::npos);
  }
}

TEST(TerrainLoader, FileErrorsNameTheFile) {
  EXPECT_THROW((void)loadTerrainFile("/nonexistent/terrain.json"), common::FieldError);
  // Devices and directories are refused before reading (a service must not block on them).
  for (const char* special : {"/dev/zero", "/dev/null", "/tmp"}) {
    try {
      (void)loadTerrainFile(special);
      FAIL() << special;
    } catch (const common::FieldError& e) {
      EXPECT_EQ(e.rule(), "is not a regular file") << special;
    }
  }
  const std::string f = testing::TempDir() + "bad_terrain.json";
  std::ofstream(f) << "{ not json";
  try {
    (void)loadTerrainFile(f);
    FAIL();
  } catch (const common::FieldError& e) {
    EXPECT_EQ(e.path(), f);
    EXPECT_NE(e.rule().find("not valid JSON"), std::string::npos);
  }
  std::ofstream(f) << doc(R"("profile": [[0, 0], [1, 1e999]])");
  EXPECT_THROW((void)loadTerrainFile(f), common::FieldError);  // overflow is a syntax-level refusal
}

TEST(Terrain, DuplicatePointsAreCleanedAndClockwiseObstaclesReoriented) {
  TerrainSpec s;
  s.profile = {{0, 0}, {0, 0}, {1, 0}, {1, 0}, {1, 0.5}, {2, 0.5}, {2, 0.5}};
  s.obstacles = {{{0, 1}, {0, 2}, {1, 2}, {1, 1}}};  // clockwise
  const Terrain t(s);
  ASSERT_EQ(t.profile().size(), 4u);
  for (std::size_t i = 0; i + 1 < t.profile().size(); ++i) {
    const Point a = t.profile()[i], b = t.profile()[i + 1];
    EXPECT_FALSE(a.x == b.x && a.y == b.y) << "zero-length segment left at " << i;
  }
  // Counter-clockwise now: positive signed area.
  double area2 = 0.0;
  const Polygon& p = t.obstacles()[0];
  for (std::size_t i = 0; i < p.size(); ++i)
    area2 += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  EXPECT_GT(area2, 0.0);
}

TEST(Terrain, GroundHeightInterpolatesAndTakesTheHigherSideAtSteps) {
  TerrainSpec s;
  s.profile = {{0, 0}, {1, 1}, {2, 1}, {2, 0.25}, {3, 0.25}};
  const Terrain t(s);
  EXPECT_DOUBLE_EQ(t.groundHeight(0.5), 0.5);
  EXPECT_DOUBLE_EQ(t.groundHeight(1.0), 1.0);
  EXPECT_DOUBLE_EQ(t.groundHeight(2.0), 1.0);  // step down: higher side
  EXPECT_DOUBLE_EQ(t.groundHeight(2.5), 0.25);
  EXPECT_DOUBLE_EQ(t.groundHeight(-5.0), 0.0);  // clamped to the ends
  EXPECT_DOUBLE_EQ(t.groundHeight(9.0), 0.25);
  EXPECT_DOUBLE_EQ(t.yMin(), 0.0);
  EXPECT_DOUBLE_EQ(t.yMax(), 1.0);
}

// maxHeight against a dense scan of groundHeight (every 10 um, plus the interval's ends):
// the scan can only miss a riser's top by stepping past it, so it is at most maxHeight, and
// within the slope times the scan step of it; on random polylines with steps and slopes.
TEST(Terrain, MaxHeightIsTheHighestGroundOverTheInterval) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Terrain t(test::randomTerrain(seed, false));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> X(t.xMin() - 0.5, t.xMax() + 0.5), L(0.0, 0.2);
    for (int k = 0; k < 20; ++k) {
      const double a = X(rng), b = a + (k % 2 ? -1.0 : 1.0) * L(rng);
      double scan = std::max(t.groundHeight(a), t.groundHeight(b));
      const double lo = std::min(a, b), hi = std::max(a, b);
      for (double x = lo; x <= hi; x += 1e-5) scan = std::max(scan, t.groundHeight(x));
      // Each vertex at x in [lo, hi] is the scan's limit from one side (a step: the higher).
      bool vertex_inside = false;
      for (const Point& p : t.profile()) vertex_inside = vertex_inside || (p.x >= lo && p.x <= hi);
      const double m = t.maxHeight(a, b);
      EXPECT_GE(m, scan - 1e-12) << seed << " " << a << " " << b;
      EXPECT_LE(m, scan + (vertex_inside ? 2e-5 : 1e-12)) << seed << " " << a << " " << b;  // slopes <= 1 here
      EXPECT_EQ(m, t.maxHeight(b, a));
    }
  }
  // A kerb 1 um wide, narrower than any sampling: its top is found.
  TerrainSpec s;
  s.profile = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.2}, {1.0 + 1e-6, 0.2}, {1.0 + 1e-6, 0.0}, {2.0, 0.0}};
  const Terrain spike(s);
  EXPECT_EQ(spike.maxHeight(0.5, 1.5), 0.2);
  EXPECT_EQ(spike.maxHeight(0.5, 0.99), 0.0);
}

TEST(TerrainJson, RoundTripsThroughTheWriter) {
  TerrainSpec s;
  s.name = "rt";
  s.profile = {{0, 0}, {1, 0}, {1, 0.1}, {3, 0.1}};
  s.forbidden = {{1.5, 2.0, "water"}};
  s.obstacles = {{{2.0, 0.5}, {2.5, 0.5}, {2.5, 1.0}}};
  s.rules.edge_margin = 0.1;
  const Terrain a(s);
  const Terrain b = terrainFromJson(toJson(a.spec()));
  EXPECT_EQ(b.profile().size(), a.profile().size());
  EXPECT_EQ(b.forbidden().at(0).label, "water");
  EXPECT_DOUBLE_EQ(b.rules().edge_margin, 0.1);
  EXPECT_TRUE(std::isinf(b.rules().max_slope));
}

}  // namespace
}  // namespace slipstep::terrain
