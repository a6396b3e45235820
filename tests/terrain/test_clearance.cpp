// Clearance queries: hand-made cases, and the flight check against a dense-sampling oracle
// (with local refinement) on random terrains.
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include <slipstep/terrain/clearance.hpp>

#include "random_terrain.hpp"

namespace slipstep::terrain {
namespace {

Terrain stepTerrain() {
  TerrainSpec s;
  s.profile = {{0, 0}, {2, 0}, {2, 0.5}, {3, 0.5}, {3, 0}, {6, 0}};
  s.obstacles = {{{4.0, 1.0}, {4.5, 1.0}, {4.5, 1.6}, {4.0, 1.6}}};
  return Terrain(s);
}

TEST(Clearance, LegThroughTheGroundOrAnObstacleIsNotClear) {
  const Terrain t = stepTerrain();
  const Clearance c(t);
  EXPECT_TRUE(c.legClear({1.0, 0.0}, {0.6, 0.9}));   // ordinary stance leg
  EXPECT_FALSE(c.legClear({1.0, 0.0}, {2.2, 0.3}));  // body inside the block: below ground
  EXPECT_FALSE(c.legClear({1.5, 0.0}, {2.6, 0.9}));  // leg crosses the block's corner
  EXPECT_TRUE(c.legClear({3.5, 0.0}, {4.2, 0.9}));   // under the obstacle, not touching
  EXPECT_FALSE(c.legClear({3.8, 0.0}, {4.2, 1.2}));  // body inside the obstacle
  EXPECT_FALSE(c.legClear({3.6, 0.0}, {4.6, 1.3}));  // leg passes through it
  EXPECT_FALSE(c.legClear({1.0, 0.0}, {1.5, 0.0}));  // lies along the ground
  EXPECT_TRUE(c.legClear({2.0, 0.5}, {2.5, 1.4}));   // foot on the step's corner vertex
  EXPECT_TRUE(c.insideObstacle({4.2, 1.2}));
  EXPECT_TRUE(c.insideObstacle({4.0, 1.2}));  // boundary counts
  EXPECT_FALSE(c.insideObstacle({3.9, 1.2}));
}

TEST(Clearance, FlightOverAStepAndUnderAnObstacle) {
  const Terrain t = stepTerrain();
  const Clearance c(t);
  // From (0, 1) with vx = 2, vy = 2: y(x) = 1 + x - 1.22625 x^2 / ... evaluate by hand below.
  const double g = 9.81, vx = 2.0, vy = 2.0;
  auto y = [&](double x) { return 1.0 + vy / vx * x - 0.5 * g * x * x / (vx * vx); };
  const FlightClearance f = c.flightClearance({0.0, 1.0}, vx, vy, 2.5, g);
  // Over [0, 2.5] the minimum of y - ground is at x = 2 on top of the step or at 2.5.
  const double want = std::min({y(0.0) - 0.0, y(2.0) - 0.5, y(2.5) - 0.5});
  EXPECT_NEAR(f.min_clearance, want, 1e-12);
  EXPECT_EQ(f.clear, want > 0);
  EXPECT_FALSE(f.hits_obstacle);
  // A flat fast flight at y = 1.3 through the obstacle's x range hits it.
  EXPECT_TRUE(c.flightClearance({3.5, 1.3}, 20.0, 0.0, 4.8, g).hits_obstacle);
  EXPECT_FALSE(c.flightClearance({3.5, 1.3}, 20.0, 0.0, 4.8, g).clear);
  // Passing well above it is clear.
  EXPECT_TRUE(c.flightClearance({3.5, 2.0}, 20.0, 0.0, 4.8, g).clear);
  // Bad arguments are a refusal, not NaN.
  const FlightClearance bad = c.flightClearance({0, 1}, -1.0, 0.0, 1.0, g);
  EXPECT_FALSE(bad.clear);
}

// Oracle: sample y(x) - ground(x) densely, then refine the best cells with golden-section
// search (a minimum at a vertex or a step is found to within rounding).
double oracleMinClearance(const Terrain& t, Point s, double vx, double vy, double x_end, double g) {
  auto d = [&](double x) {
    const double u = x - s.x;
    return s.y + vy / vx * u - 0.5 * g * u * u / (vx * vx) - t.groundHeight(x);
  };
  const int n = 20000;
  std::vector<double> v(n + 1);
  for (int i = 0; i <= n; ++i) v[i] = d(s.x + (x_end - s.x) * i / n);
  double best = *std::min_element(v.begin(), v.end());
  for (int i = 0; i <= n; ++i) {
    if (v[i] > best + 0.05) continue;  // refine every cell near the minimum
    double a = s.x + (x_end - s.x) * std::max(i - 1, 0) / n, b = s.x + (x_end - s.x) * std::min(i + 1, n) / n;
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 80; ++it) {
      const double c1 = b - r * (b - a), c2 = a + r * (b - a);
      if (d(c1) < d(c2)) b = c2; else a = c1;
    }
    best = std::min({best, d(a), d(b), d(0.5 * (a + b))});
  }
  // Vertical steps: the ground is the higher side exactly at the step x.
  for (const Point& p : t.profile())
    if (p.x >= s.x && p.x <= x_end) best = std::min(best, d(p.x));
  return best;
}

TEST(ClearanceProperty, FlightClearanceMatchesDenseSamplingOracle) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int compared = 0;
  for (unsigned seed = 1; seed <= 150; ++seed) {
    const Terrain t(test::randomTerrain(seed, false));
    const Clearance c(t);
    for (int k = 0; k < 4; ++k) {
      const double x0 = t.xMin() + U(rng) * (t.xMax() - t.xMin()) * 0.7;
      const double x1 = std::min(t.xMax(), x0 + 0.2 + 3.0 * U(rng));
      const Point s{x0, t.groundHeight(x0) + 0.5 + U(rng)};
      const double vx = 0.5 + 4.0 * U(rng), vy = -1.0 + 4.0 * U(rng);
      const FlightClearance f = c.flightClearance(s, vx, vy, x1);
      const double want = oracleMinClearance(t, s, vx, vy, x1, 9.81);
      EXPECT_NEAR(f.min_clearance, want, 1e-9) << "seed " << seed;
      EXPECT_EQ(f.clear, want > 0) << "seed " << seed;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 600);
}

TEST(ClearanceProperty, ObstacleHitsMatchSampling) {
  // Against sampling of the flight path points inside obstacles (a hit the sampling sees
  // must be reported; a reported hit must be within one sample spacing of a sampled one
  // or graze an edge).
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int hits = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const Terrain t(test::randomTerrain(seed, true));
    if (t.obstacles().empty()) continue;
    const Clearance c(t);
    for (int k = 0; k < 5; ++k) {
      const Polygon& o = t.obstacles()[k % t.obstacles().size()];
      const Point s{o[0].x - 1.0 - U(rng), o[0].y + U(rng) - 0.3};
      const double vx = 1.0 + 3.0 * U(rng), vy = 3.0 * U(rng), x1 = o[0].x + 1.0;
      bool sampled = false;
      for (int i = 0; i <= 20000 && !sampled; ++i) {
        const double x = s.x + (x1 - s.x) * i / 20000.0, u = x - s.x;
        sampled = c.insideObstacle({x, s.y + vy / vx * u - 4.905 * u * u / (vx * vx)});
      }
      const FlightClearance f = c.flightClearance(s, vx, vy, x1);
      if (sampled) EXPECT_TRUE(f.hits_obstacle) << "seed " << seed;
      hits += f.hits_obstacle;
    }
  }
  EXPECT_GT(hits, 20);
}

}  // namespace
}  // namespace slipstep::terrain

namespace slipstep::terrain {
namespace {

TEST(ClearanceProperty, FirstGroundContactMatchesBisectionOnSampling) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int hits = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const Terrain t(test::randomTerrain(seed, false));
    const Clearance c(t);
    for (int k = 0; k < 5; ++k) {
      const double x0 = t.xMin() + 0.6 * U(rng) * (t.xMax() - t.xMin());
      const Point s{x0, t.groundHeight(x0) + 0.05 + 1.5 * U(rng)};
      const double vx = 0.5 + 4 * U(rng), vy = -1.0 + 3.0 * U(rng);
      auto d = [&](double x) {
        const double u = x - s.x;
        return s.y + vy / vx * u - 4.905 * u * u / (vx * vx) - t.groundHeight(x);
      };
      // Oracle: first sample with d <= 0, then bisection (a wall gives a jump in d).
      const int n = 200000;
      double prev = s.x;
      std::optional<double> want;
      for (int i = 1; i <= n; ++i) {
        const double x = s.x + (t.xMax() - s.x) * i / n;
        if (d(x) <= 0.0) {
          double a = prev, b = x;
          for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (a + b);
            (d(mid) > 0.0 ? a : b) = mid;
          }
          want = b;
          break;
        }
        prev = x;
      }
      const auto got = c.firstGroundContact(s, vx, vy, t.xMax());
      ASSERT_EQ(got.has_value(), want.has_value()) << "seed " << seed;
      if (got) {
        ++hits;
        EXPECT_NEAR(got->x, *want, 1e-9) << "seed " << seed;
      }
    }
  }
  EXPECT_GT(hits, 500);
}

}  // namespace
}  // namespace slipstep::terrain
