#include <slipstep/terrain/ground.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace slipstep::terrain {

Point TerrainGround::normal(double x) const {
  const std::vector<Point>& p = terrain_.profile();
  // The segment containing x (the first of positive length whose end is beyond x).
  auto it = std::upper_bound(p.begin(), p.end(), x, [](double v, const Point& a) { return v < a.x; });
  std::size_t i = it == p.begin() ? 0 : static_cast<std::size_t>(it - p.begin()) - 1;
  if (i + 1 >= p.size()) i = p.size() - 2;
  while (i + 1 < p.size() && p[i + 1].x == p[i].x) ++i;  // skip vertical steps
  if (i + 1 >= p.size()) return {0.0, 1.0};
  const double dx = p[i + 1].x - p[i].x, dy = p[i + 1].y - p[i].y;
  // As Eigen's normalized() of (-dy, dx): divide by the norm (sqrt of the squared norm).
  const double n = std::sqrt(dy * dy + dx * dx);
  return {-dy / n, dx / n};
}

}  // namespace slipstep::terrain
