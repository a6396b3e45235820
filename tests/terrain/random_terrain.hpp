#pragma once
// Random terrains for property tests, independent of the generators under test: polylines
// with flat pieces, slopes and vertical steps, forbidden intervals and obstacles.
#include <random>

#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain::test {

inline TerrainSpec randomTerrain(unsigned seed, bool with_obstacles = true) {
  std::mt19937_64 rng(seed);
  auto U = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  TerrainSpec s;
  double x = 0.0, y = 0.0;
  s.profile.push_back({x, y});
  const int pieces = 5 + static_cast<int>(U(0, 30));
  for (int i = 0; i < pieces; ++i) {
    const double kind = U(0, 1);
    if (kind < 0.3) {  // vertical step
      y += U(-0.3, 0.3);
      s.profile.push_back({x, y});
    }
    const double len = U(0.05, 2.0);
    x += len;
    if (kind > 0.6) y += U(-1.0, 1.0) * len;  // slope
    s.profile.push_back({x, y});
  }
  const int nf = static_cast<int>(U(0, 4));
  for (int i = 0; i < nf; ++i) {
    const double a = U(-1.0, x + 1.0);
    s.forbidden.push_back({a, a + U(0.01, 1.5), "water"});
  }
  if (with_obstacles) {
    const int no = static_cast<int>(U(0, 3));
    for (int i = 0; i < no; ++i) {
      const double cx = U(0, x), cy = U(-0.5, 1.5), w = U(0.05, 0.6), h = U(0.05, 0.6);
      s.obstacles.push_back({{cx, cy}, {cx + w, cy}, {cx + w, cy + h}, {cx + 0.3 * w, cy + 1.2 * h}});
    }
  }
  s.rules.max_abs_height = U(0.1, 1.0);
  s.rules.max_slope = U(0.1, 1.5);
  s.rules.edge_margin = U(0, 1) < 0.2 ? 0.0 : U(0.0, 0.2);
  return s;
}

}  // namespace slipstep::terrain::test
