// Elevation maps sliced into sagittal terrains (terrain/heightmap.hpp), against hand-built
// maps whose slices are known in closed form: a plane at an angle to the heading (its profile
// and its cross-slope a sin(phi - theta)), a step (one vertical step where the line crosses the
// cell boundary, none below the threshold), a hole of unknown cells (a forbidden stretch over
// exactly those cells), a bump (roughness against an independent least-squares fit with
// Eigen), and a round trip: a generated profile rasterised into a map and sliced back.
#include <cmath>
#include <set>
#include <string>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <slipstep/terrain/generators.hpp>
#include <slipstep/terrain/heightmap.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A rows x cols map of side r with its lower-left corner (smallest x and y) at (x0, y0), heights
// from z(x, y) at the cell centres, in grid_map's order (row 0 the largest x).
template <class F>
HeightMap mapOf(std::size_t rows, std::size_t cols, double r, double x0, double y0, F z) {
  HeightMap m;
  m.name = "test";
  m.resolution = r;
  m.rows = rows;
  m.cols = cols;
  m.position_x = x0 + 0.5 * r * static_cast<double>(rows);
  m.position_y = y0 + 0.5 * r * static_cast<double>(cols);
  m.elevation.resize(rows * cols);
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j) m.elevation[i * cols + j] = z(m.centreX(i), m.centreY(j));
  return m;
}

SliceOptions line(double x, double y, double heading, double length) {
  SliceOptions o;
  o.from_x = x;
  o.from_y = y;
  o.heading = heading;
  o.length = length;
  return o;
}

std::size_t verticalSteps(const TerrainSpec& t) {
  std::size_t n = 0;
  for (std::size_t k = 1; k < t.profile.size(); ++k) n += t.profile[k].x == t.profile[k - 1].x ? 1 : 0;
  return n;
}

TEST(HeightMap, CellCentresFollowGridMapsIndexOrder) {
  const HeightMap m = mapOf(4, 3, 0.5, 1.0, -2.0, [](double x, double y) { return 10 * x + y; });
  // Row 0 is the largest x, column 0 the largest y.
  EXPECT_DOUBLE_EQ(m.centreX(0), 1.0 + 4 * 0.5 - 0.25);
  EXPECT_DOUBLE_EQ(m.centreX(3), 1.25);
  EXPECT_DOUBLE_EQ(m.centreY(0), -2.0 + 1.5 - 0.25);
  EXPECT_DOUBLE_EQ(m.centreY(2), -1.75);
  EXPECT_DOUBLE_EQ(m.at(3, 2), 10 * 1.25 - 1.75);
  EXPECT_TRUE(m.contains(1.0, -2.0));
  EXPECT_FALSE(m.contains(0.99, -1.0));
}

TEST(HeightMap, APlaneAtAnAngleToTheHeadingIsSlicedExactly) {
  const double a = 0.4, phi = 0.3;  // z rises by a along the direction phi
  auto z = [&](double x, double y) { return 0.2 + a * (x * std::cos(phi) + y * std::sin(phi)); };
  const HeightMap m = mapOf(60, 60, 0.05, 0.0, 0.0, z);
  for (double theta : {0.0, 0.7, -1.2, 2.5}) {
    // Well inside the map: the border's outer half cells are flat.
    const double x = 1.5 - 0.6 * std::cos(theta), y = 1.5 - 0.6 * std::sin(theta);
    const TerrainSpec t = sliceHeightMap(m, line(x, y, theta, 1.2));
    ASSERT_GE(t.profile.size(), 10u);
    EXPECT_EQ(verticalSteps(t), 0u);
    EXPECT_TRUE(t.forbidden.empty());
    EXPECT_DOUBLE_EQ(t.profile.front().x, 0.0);
    EXPECT_NEAR(t.profile.back().x, 1.2, 1e-12);
    for (const Point& p : t.profile)  // the plane is bilinear: every sample is exact
      EXPECT_NEAR(p.y, z(x + p.x * std::cos(theta), y + p.x * std::sin(theta)), 1e-12) << "theta " << theta;
    // The slope along the line is a cos(phi - theta).
    const Terrain terrain(t);
    EXPECT_NEAR((terrain.groundHeight(1.0) - terrain.groundHeight(0.2)) / 0.8, a * std::cos(phi - theta), 1e-12);
    // Across it, a sin(phi - theta): a rule just below forbids the whole line, just above nothing.
    const double cross = a * std::abs(std::sin(phi - theta));
    SliceOptions strict = line(x, y, theta, 1.2), loose = strict;
    strict.max_cross_slope = cross - 1e-6;
    loose.max_cross_slope = cross + 1e-6;
    const TerrainSpec forbidden = sliceHeightMap(m, strict);
    ASSERT_EQ(forbidden.forbidden.size(), 1u) << "theta " << theta;
    EXPECT_EQ(forbidden.forbidden[0].label, "cross_slope");
    EXPECT_DOUBLE_EQ(forbidden.forbidden[0].from, 0.0);
    EXPECT_NEAR(forbidden.forbidden[0].to, 1.2, 1e-12);
    EXPECT_TRUE(sliceHeightMap(m, loose).forbidden.empty());
  }
}

TEST(HeightMap, AStepBetweenCellsIsOneVerticalStepWhereTheLineCrossesTheirBoundary) {
  // Cells of 5 cm from x = 0; the ground rises by 10 cm at x = 2 (a cell boundary).
  const HeightMap m = mapOf(80, 40, 0.05, 0.0, 0.0, [](double x, double) { return x < 2.0 ? 0.0 : 0.1; });
  for (double theta : {0.0, 0.5}) {
    const double x = 0.3, y = 0.2;
    const double at = (2.0 - x) / std::cos(theta);  // where the line crosses x = 2
    const TerrainSpec t = sliceHeightMap(m, line(x, y, theta, at + 0.8));
    ASSERT_EQ(verticalSteps(t), 1u) << theta;
    for (std::size_t k = 1; k < t.profile.size(); ++k) {
      const Point &p = t.profile[k - 1], &q = t.profile[k];
      if (p.x == q.x) {
        EXPECT_NEAR(p.x, at, 1e-12);
        EXPECT_DOUBLE_EQ(p.y, 0.0);
        EXPECT_DOUBLE_EQ(q.y, 0.1);
      } else {
        EXPECT_DOUBLE_EQ(p.y, q.y);  // flat treads on both sides
      }
    }
    // Along the heading the step's edge is square to the line: no cross-slope at heading 0;
    // at 0.5 rad the edge is oblique and the cells beside it slope across the line.
    SliceOptions o = line(x, y, theta, at + 0.8);
    o.max_cross_slope = 0.3;
    const TerrainSpec judged = sliceHeightMap(m, o);
    if (theta == 0.0) {
      EXPECT_TRUE(judged.forbidden.empty());
    } else {
      ASSERT_EQ(judged.forbidden.size(), 1u);
      EXPECT_EQ(judged.forbidden[0].label, "cross_slope");
      EXPECT_LT(judged.forbidden[0].from, at);
      EXPECT_GT(judged.forbidden[0].to, at);
      EXPECT_LT(judged.forbidden[0].to - judged.forbidden[0].from, 4 * 0.05 / std::cos(theta));
    }
  }
  // Below the threshold (the resolution, 5 cm, by default) a rise is ground, not a step.
  const HeightMap low = mapOf(80, 40, 0.05, 0.0, 0.0, [](double x, double) { return x < 2.0 ? 0.0 : 0.01; });
  const TerrainSpec t = sliceHeightMap(low, line(0.3, 0.2, 0.0, 2.5));
  EXPECT_EQ(verticalSteps(t), 0u);
  const Terrain g(t);
  EXPECT_NEAR(g.groundHeight(1.7), 0.005, 1e-15);  // at the boundary, halfway between the two centres
  SliceOptions fine = line(0.3, 0.2, 0.0, 2.5);
  fine.step_threshold = 0.005;
  EXPECT_EQ(verticalSteps(sliceHeightMap(low, fine)), 1u);
}

TEST(HeightMap, UnknownCellsAreForbiddenExactlyOverTheirExtent) {
  // Flat ground at 0.3 m with a hole of unknown cells for x in [1.0, 1.2) and y in [0.5, 0.7).
  const HeightMap m = mapOf(60, 30, 0.05, 0.0, 0.0, [](double x, double y) {
    return x > 1.0 && x < 1.2 && y > 0.5 && y < 0.7 ? kNaN : 0.3;
  });
  const TerrainSpec t = sliceHeightMap(m, line(0.2, 0.6, 0.0, 2.0));
  ASSERT_EQ(t.forbidden.size(), 1u);
  EXPECT_EQ(t.forbidden[0].label, "unknown");
  EXPECT_NEAR(t.forbidden[0].from, 0.8, 1e-12);
  EXPECT_NEAR(t.forbidden[0].to, 1.0, 1e-12);
  for (const Point& p : t.profile) EXPECT_DOUBLE_EQ(p.y, 0.3);  // the hole keeps the ground's height
  EXPECT_EQ(verticalSteps(t), 0u);
  // A line beside the hole sees none of it.
  EXPECT_TRUE(sliceHeightMap(m, line(0.2, 0.9, 0.0, 2.0)).forbidden.empty());
  // A line starting inside it takes the first known height.
  const TerrainSpec inside = sliceHeightMap(m, line(1.1, 0.6, 0.0, 1.0));
  ASSERT_EQ(inside.forbidden.size(), 1u);
  EXPECT_DOUBLE_EQ(inside.forbidden[0].from, 0.0);
  EXPECT_NEAR(inside.forbidden[0].to, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(inside.profile.front().y, 0.3);
}

// Independent of the slicer's Cramer solve: the window's least-squares plane by Eigen's QR.
double roughnessByEigen(const HeightMap& m, std::size_t i, std::size_t j, int reach) {
  std::vector<std::array<double, 3>> pts;
  for (int di = -reach; di <= reach; ++di)
    for (int dj = -reach; dj <= reach; ++dj) {
      const long ii = static_cast<long>(i) + di, jj = static_cast<long>(j) + dj;
      if (ii < 0 || jj < 0 || ii >= static_cast<long>(m.rows) || jj >= static_cast<long>(m.cols)) continue;
      pts.push_back({m.centreX(static_cast<std::size_t>(ii)), m.centreY(static_cast<std::size_t>(jj)),
                     m.at(static_cast<std::size_t>(ii), static_cast<std::size_t>(jj))});
    }
  Eigen::MatrixXd A(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    A.row(static_cast<Eigen::Index>(k)) << 1.0, pts[k][0], pts[k][1];
    b(static_cast<Eigen::Index>(k)) = pts[k][2];
  }
  const Eigen::VectorXd residual = A * A.colPivHouseholderQr().solve(b) - b;
  return residual.cwiseAbs().maxCoeff();
}

TEST(HeightMap, RoughnessIsTheLargestDeviationFromTheWindowsPlane) {
  // A tilted plane with one bump of 3 cm: a plane alone is smooth (the fit removes its slope).
  const double r = 0.05;
  HeightMap m = mapOf(40, 40, r, 0.0, 0.0, [](double x, double y) { return 0.1 * x - 0.2 * y; });
  SliceOptions o = line(0.1, 1.0 + 0.5 * r, 0.0, 1.8);  // along the row of centres y = 1.025
  o.max_roughness = 0.012;
  EXPECT_TRUE(sliceHeightMap(m, o).forbidden.empty());
  const std::size_t bump_i = 20, bump_j = 19;  // the centre (1.025, 1.025)
  ASSERT_NEAR(m.centreY(bump_j), 1.025, 1e-12);
  m.elevation[bump_i * m.cols + bump_j] += 0.03;
  const TerrainSpec t = sliceHeightMap(m, o);
  // The cells the line crosses whose 3 x 3 window's residual (by Eigen) exceeds the rule.
  std::set<std::size_t> expected_rows;
  for (std::size_t i = 0; i < m.rows; ++i) {
    const double cx = m.centreX(i);
    if (cx < 0.1 || cx > 1.9) continue;
    if (roughnessByEigen(m, i, bump_j, 1) > o.max_roughness) expected_rows.insert(i);
  }
  ASSERT_FALSE(expected_rows.empty());
  double lo = 1e9, hi = -1e9;
  for (std::size_t i : expected_rows) {
    lo = std::min(lo, m.centreX(i) - 0.5 * r - 0.1);
    hi = std::max(hi, m.centreX(i) + 0.5 * r - 0.1);
  }
  ASSERT_EQ(t.forbidden.size(), 1u);
  EXPECT_EQ(t.forbidden[0].label, "roughness");
  EXPECT_NEAR(t.forbidden[0].from, lo, 1e-9);
  EXPECT_NEAR(t.forbidden[0].to, hi, 1e-9);
  // The bump at the window's centre leaves its plane by 8/9 of its height.
  EXPECT_NEAR(roughnessByEigen(m, bump_i, bump_j, 1), 0.03 * 8 / 9, 1e-12);
}

TEST(HeightMap, AProfileRasterisedAndSlicedBackIsItselfToWithinACell) {
  GeneratorParams p;
  p.seed = 5;
  p.length = 6.0;
  p.step = 0.3;
  p.sigma = 0.05;
  p.lead_in = 0.5;
  const Terrain original(generate("gaussian-steps", p));
  const double r = 0.01;
  const HeightMap m = rasteriseProfile(original, r, 4);
  SliceOptions o = line(original.xMin(), 0.0, 0.0, std::numeric_limits<double>::infinity());
  o.step_threshold = 1e-9;  // every rise between cells is a step, as in the original
  const TerrainSpec spec = sliceHeightMap(m, o);
  const Terrain sliced(spec);
  EXPECT_NEAR(sliced.xMax(), original.xMax() - original.xMin(), r);
  // The original's vertical steps: each is in the slice within a cell, with its rise.
  std::vector<std::pair<double, double>> steps;  // (x, rise)
  for (std::size_t k = 1; k < original.profile().size(); ++k)
    if (original.profile()[k].x == original.profile()[k - 1].x)
      steps.emplace_back(original.profile()[k].x - original.xMin(), original.profile()[k].y - original.profile()[k - 1].y);
  ASSERT_GE(steps.size(), 10u);
  std::size_t sliced_steps = 0;
  for (std::size_t k = 1; k < spec.profile.size(); ++k) {
    if (spec.profile[k].x != spec.profile[k - 1].x) continue;
    ++sliced_steps;
    const double x = spec.profile[k].x, rise = spec.profile[k].y - spec.profile[k - 1].y;
    const auto near = std::find_if(steps.begin(), steps.end(), [&](const auto& s) { return std::abs(s.first - x) <= r; });
    ASSERT_NE(near, steps.end()) << "a step at " << x << " that the original does not have";
    EXPECT_NEAR(rise, near->second, 1e-12);
  }
  EXPECT_EQ(sliced_steps, steps.size());
  // Away from the steps the heights are the original's.
  for (double x = 0.005; x < sliced.xMax(); x += 0.0137) {
    const bool near_step =
        std::any_of(steps.begin(), steps.end(), [&](const auto& s) { return std::abs(s.first - x) <= r; });
    if (!near_step) EXPECT_NEAR(sliced.groundHeight(x), original.groundHeight(x + original.xMin()), 1e-12) << x;
  }
}

TEST(HeightMap, BadSlicesAndMapsAreRefusedNamingTheField) {
  const HeightMap m = mapOf(20, 20, 0.1, 0.0, 0.0, [](double, double) { return 0.0; });
  auto fieldOf = [&](const HeightMap& map, const SliceOptions& o) -> std::string {
    try {
      (void)sliceHeightMap(map, o);
    } catch (const common::FieldError& e) {
      return e.path() + ": " + e.rule();
    }
    return "";
  };
  EXPECT_EQ(fieldOf(m, line(-0.5, 1.0, 0.0, 1.0)).rfind("from: must lie on the map", 0), 0u);
  EXPECT_EQ(fieldOf(m, line(1.0, 1.0, 0.0, 1.5)), "length: the line leaves the map after 1 m");
  EXPECT_EQ(fieldOf(m, line(1.0, 1.0, 0.0, 0.1)).rfind("length: the slice must be at least two cells", 0), 0u);
  EXPECT_EQ(fieldOf(m, line(1.0, 1.0, kNaN, 1.0)), "heading: must be finite");
  SliceOptions o = line(1.0, 1.0, 0.0, 0.5);
  o.foot_size = 0.0;
  EXPECT_EQ(fieldOf(m, o), "foot_size: must be > 0 m and finite");
  HeightMap unknown = m;
  std::fill(unknown.elevation.begin(), unknown.elevation.end(), kNaN);
  EXPECT_EQ(fieldOf(unknown, line(1.0, 1.0, 0.0, 0.5)), "from: the line crosses no known cell of the map");
  HeightMap thin = m;
  thin.rows = 1;
  thin.elevation.resize(20);
  EXPECT_EQ(fieldOf(thin, line(0.05, 1.0, 0.0, 0.5)), "elevation: must have at least 2 x 2 cells");
  HeightMap inf = m;
  inf.elevation[3 * 20 + 4] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fieldOf(inf, line(1.0, 1.0, 0.0, 0.5)), "elevation[3][4]: must be finite (or unknown)");
  // To the edge by default: the whole remaining line.
  EXPECT_NEAR(sliceHeightMap(m, line(0.5, 1.0, 0.0, std::numeric_limits<double>::infinity())).profile.back().x, 1.5, 1e-12);
}

}  // namespace
}  // namespace slipstep::terrain
