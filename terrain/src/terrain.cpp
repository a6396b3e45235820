#include <slipstep/terrain/terrain.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>

namespace slipstep::terrain {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

std::string at(const std::string& base, std::size_t i) { return base + "[" + std::to_string(i) + "]"; }

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void requireFinite(double v, const std::string& path) {
  if (!std::isfinite(v)) throw common::FieldError(path, "must be a finite number");
}

// Removes exact duplicate consecutive points (zero-length segments never reach CGAL) and
// checks the x order and vertical steps.
void validateProfile(std::vector<Point>& profile) {
  if (profile.size() < 2) throw common::FieldError("profile", "needs at least 2 points");
  if (profile.size() > Terrain::kMaxProfilePoints)
    throw common::FieldError("profile", "has " + std::to_string(profile.size()) +
                                            " points; at most 1000000 are accepted");
  for (std::size_t i = 0; i < profile.size(); ++i) {
    // Paths are built only on failure: this loop runs over up to a million points.
    if (!std::isfinite(profile[i].x)) requireFinite(profile[i].x, at(at("profile", i), 0));
    if (!std::isfinite(profile[i].y)) requireFinite(profile[i].y, at(at("profile", i), 1));
    if (i > 0 && profile[i].x < profile[i - 1].x)
      throw common::FieldError(at(at("profile", i), 0),
                               "x must not decrease (x = " + num(profile[i].x) + " after " +
                                   num(profile[i - 1].x) + ")");
  }
  std::vector<Point> clean;
  clean.reserve(profile.size());
  std::size_t same_x = 1;
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const Point& p = profile[i];
    if (!clean.empty() && clean.back().x == p.x && clean.back().y == p.y) continue;  // duplicate
    same_x = (!clean.empty() && clean.back().x == p.x) ? same_x + 1 : 1;
    if (same_x > 2)
      throw common::FieldError(at("profile", i), "more than two points share x = " + num(p.x) +
                                                     " (a vertical step has exactly two)");
    clean.push_back(p);
  }
  if (clean.size() < 2 || !(clean.back().x > clean.front().x))
    throw common::FieldError("profile", "must span a positive length in x");
  profile = std::move(clean);
}

void validatePolygon(Polygon& poly, const std::string& path) {
  if (poly.size() < 3) throw common::FieldError(path, "a polygon needs at least 3 vertices");
  for (std::size_t i = 0; i < poly.size(); ++i) {
    requireFinite(poly[i].x, at(at(path, i), 0));
    requireFinite(poly[i].y, at(at(path, i), 1));
  }
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    if (a.x == b.x && a.y == b.y)
      throw common::FieldError(at(path, i), "repeats the next vertex (degenerate polygon)");
  }
  CGAL::Polygon_2<K> cg;
  for (const Point& p : poly) cg.push_back(K::Point_2(p.x, p.y));
  // All vertices on one line: zero area (CGAL would call it non-simple; say what it is).
  bool collinear = true;
  for (std::size_t i = 2; i < poly.size() && collinear; ++i)
    collinear = CGAL::collinear(cg[0], cg[1], cg[static_cast<int>(i)]);
  if (collinear) throw common::FieldError(path, "is degenerate (zero area)");
  if (!cg.is_simple()) throw common::FieldError(path, "is not simple (its edges intersect)");
  if (cg.orientation() == CGAL::CLOCKWISE) std::reverse(poly.begin(), poly.end());
}

}  // namespace

Terrain::Terrain(TerrainSpec spec) : spec_(std::move(spec)) {
  validateProfile(spec_.profile);
  for (std::size_t i = 0; i < spec_.forbidden.size(); ++i) {
    const ForbiddenInterval& f = spec_.forbidden[i];
    requireFinite(f.from, at("forbidden", i) + ".from");
    requireFinite(f.to, at("forbidden", i) + ".to");
    if (!(f.from < f.to))
      throw common::FieldError(at("forbidden", i), "from must be < to (from = " + num(f.from) +
                                                       ", to = " + num(f.to) + ")");
  }
  std::stable_sort(spec_.forbidden.begin(), spec_.forbidden.end(),
                   [](const ForbiddenInterval& a, const ForbiddenInterval& b) { return a.from < b.from; });
  for (std::size_t i = 0; i < spec_.obstacles.size(); ++i)
    validatePolygon(spec_.obstacles[i], at("obstacles", i));
  const Rules& r = spec_.rules;
  if (!(r.max_abs_height > 0.0) || std::isnan(r.max_abs_height))
    throw common::FieldError("rules.max_abs_height", "must be > 0");
  if (!(r.max_slope >= 0.0)) throw common::FieldError("rules.max_slope", "must be >= 0");
  if (!(r.edge_margin >= 0.0) || !std::isfinite(r.edge_margin))
    throw common::FieldError("rules.edge_margin", "must be a finite number >= 0");
  y_min_ = y_max_ = spec_.profile.front().y;
  for (const Point& p : spec_.profile) {
    y_min_ = std::min(y_min_, p.y);
    y_max_ = std::max(y_max_, p.y);
  }
}

double Terrain::groundHeight(double x) const {
  const auto& P = spec_.profile;
  x = std::clamp(x, P.front().x, P.back().x);
  auto lo = std::lower_bound(P.begin(), P.end(), x, [](const Point& p, double v) { return p.x < v; });
  auto hi = std::upper_bound(lo, P.end(), x, [](double v, const Point& p) { return v < p.x; });
  if (lo != hi) {  // points exactly at x: a vertex or a vertical step (take the higher side)
    double y = lo->y;
    for (auto it = lo; it != hi; ++it) y = std::max(y, it->y);
    return y;
  }
  const Point& a = *(lo - 1);
  const Point& b = *lo;
  return a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
}

double Terrain::maxHeight(double a, double b) const {
  const auto& P = spec_.profile;
  const double lo = std::clamp(std::min(a, b), P.front().x, P.back().x);
  const double hi = std::clamp(std::max(a, b), P.front().x, P.back().x);
  double y = std::max(groundHeight(lo), groundHeight(hi));
  auto it = std::lower_bound(P.begin(), P.end(), lo, [](const Point& p, double v) { return p.x < v; });
  for (; it != P.end() && it->x <= hi; ++it) y = std::max(y, it->y);
  return y;
}

bool Terrain::inForbiddenInterval(double x) const {
  for (const ForbiddenInterval& f : spec_.forbidden) {
    if (f.from > x) break;  // sorted by from
    if (x <= f.to) return true;
  }
  return false;
}

}  // namespace slipstep::terrain
