#include <slipstep/terrain/clearance.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/intersections.h>

namespace slipstep::terrain {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// CGAL 5.5's AABB tree is 3-D: segments live in the z = 0 plane.
using Segment3 = K::Segment_3;
using SegmentIt = std::vector<Segment3>::const_iterator;
using Primitive = CGAL::AABB_segment_primitive<K, SegmentIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

constexpr double kInf = std::numeric_limits<double>::infinity();

K::Point_3 p3(const Point& p) { return {p.x, p.y, 0.0}; }

// Real roots of a s^2 + b s + c in [0, 1] (numerically stable form).
int unitRoots(double a, double b, double c, double out[2]) {
  int n = 0;
  auto keep = [&](double s) { if (s >= 0.0 && s <= 1.0) out[n++] = s; };
  if (a == 0.0) {
    if (b != 0.0) keep(-c / b);
    return n;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return 0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q != 0.0) {
    keep(q / a);
    keep(c / q);
  } else {
    keep(0.0);  // b = c = 0: double root at 0
  }
  return n;
}

}  // namespace

struct Clearance::Index {
  std::vector<Segment3> segments;  // ground segments first, then obstacle edges
  std::size_t n_ground = 0;
  std::vector<CGAL::Polygon_2<K>> polygons;
  std::vector<CGAL::Bbox_2> polygon_boxes;
  Tree tree;
};

Clearance::Clearance(const Terrain& terrain) : terrain_(&terrain), index_(std::make_unique<Index>()) {
  Index& ix = *index_;
  const auto& P = terrain.profile();
  for (std::size_t i = 0; i + 1 < P.size(); ++i) ix.segments.emplace_back(p3(P[i]), p3(P[i + 1]));
  ix.n_ground = ix.segments.size();
  for (const Polygon& poly : terrain.obstacles()) {
    CGAL::Polygon_2<K> cg;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      cg.push_back(K::Point_2(poly[i].x, poly[i].y));
      ix.segments.emplace_back(p3(poly[i]), p3(poly[(i + 1) % poly.size()]));
    }
    ix.polygon_boxes.push_back(cg.bbox());
    ix.polygons.push_back(std::move(cg));
  }
  ix.tree.insert(ix.segments.cbegin(), ix.segments.cend());
  ix.tree.build();
}

Clearance::~Clearance() = default;
Clearance::Clearance(Clearance&&) noexcept = default;
Clearance& Clearance::operator=(Clearance&&) noexcept = default;

double Clearance::groundHeight(double x) const { return terrain_->groundHeight(x); }

bool Clearance::insideObstacle(const Point& p) const {
  const Index& ix = *index_;
  for (std::size_t i = 0; i < ix.polygons.size(); ++i) {
    const CGAL::Bbox_2& b = ix.polygon_boxes[i];
    if (p.x < b.xmin() || p.x > b.xmax() || p.y < b.ymin() || p.y > b.ymax()) continue;
    if (ix.polygons[i].bounded_side(K::Point_2(p.x, p.y)) != CGAL::ON_UNBOUNDED_SIDE) return true;
  }
  return false;
}

bool Clearance::legClear(const Point& foot, const Point& body, double foot_tolerance) const {
  if (!(body.y > groundHeight(body.x)) || insideObstacle(body)) return false;
  const Index& ix = *index_;
  const Segment3 leg(p3(foot), p3(body));
  if (leg.is_degenerate()) return false;
  const K::Point_2 f(foot.x, foot.y);
  const K::Segment_2 leg2(f, K::Point_2(body.x, body.y));
  const double tol2 = foot_tolerance * foot_tolerance;
  std::vector<Primitive::Id> hits;
  ix.tree.all_intersected_primitives(leg, std::back_inserter(hits));
  for (const Primitive::Id& id : hits) {
    const Segment3& s = *id;
    const K::Segment_2 other(K::Point_2(s.source().x(), s.source().y()),
                             K::Point_2(s.target().x(), s.target().y()));
    const auto hit = CGAL::intersection(leg2, other);
    if (!hit) continue;
    if (const K::Point_2* p = boost::get<K::Point_2>(&*hit)) {
      if (CGAL::squared_distance(*p, f) > tol2) return false;
    } else if (const K::Segment_2* o = boost::get<K::Segment_2>(&*hit)) {
      if (CGAL::squared_distance(o->source(), f) > tol2 || CGAL::squared_distance(o->target(), f) > tol2)
        return false;  // the leg runs along the ground or an obstacle edge
    }
  }
  return true;
}

std::optional<Point> Clearance::firstGroundContact(const Point& start, double vx, double vy,
                                                   double x_max, double g) const {
  if (!(vx > 0.0) || !std::isfinite(vy) || !(g > 0.0) || !(x_max >= start.x)) return std::nullopt;
  if (!(start.y > groundHeight(start.x))) return start;
  const double m = vy / vx, k = 0.5 * g / (vx * vx);
  auto y_at = [&](double x) { const double u = x - start.x; return start.y + (m - k * u) * u; };
  const auto& P = terrain_->profile();
  // First segment whose right end is past the start.
  auto it = std::upper_bound(P.begin(), P.end(), start.x, [](double x, const Point& q) { return x < q.x; });
  std::size_t i = it == P.begin() ? 0 : static_cast<std::size_t>(it - P.begin()) - 1;
  for (; i + 1 < P.size() && P[i].x <= x_max; ++i) {
    const Point& a = P[i];
    const Point& b = P[i + 1];
    if (a.x == b.x) {  // a wall: met if the path is below its top there
      if (a.x >= start.x && y_at(a.x) <= std::max(a.y, b.y)) return Point{a.x, y_at(a.x)};
      continue;
    }
    // Path minus segment line: -k u^2 + (m - s) u + (y0 - ya - s (x0 - xa)) over u = x - x0.
    const double s = (b.y - a.y) / (b.x - a.x);
    const double lo = std::max(a.x, start.x), hi = std::min(b.x, x_max);
    if (lo > hi) continue;
    const double qa = -k, qb = m - s, qc = start.y - a.y - s * (start.x - a.x);
    // The path starts above this line at lo (it was above every earlier piece); the
    // difference is concave, so the first contact is the larger root u+ when it lies in range.
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0) continue;
    const double sq = std::sqrt(disc);
    const double u = (qb + sq) / (2.0 * k);  // the root of -k u^2 + qb u + qc past the vertex
    const double x = start.x + u;
    if (x >= lo && x <= hi) return Point{x, y_at(x)};
  }
  return std::nullopt;
}

FlightClearance Clearance::flightClearance(const Point& start, double vx, double vy, double x_end,
                                           double g) const {
  FlightClearance out;
  if (!(vx > 0.0) || !(x_end >= start.x) || !std::isfinite(vy) || !(g > 0.0)) {
    out.clear = false;
    out.min_clearance = -kInf;
    out.x_at_min = start.x;
    return out;
  }
  const Index& ix = *index_;
  // Height along the flight as a function of x: y(x) = y0 + m u - k u^2, u = x - x0.
  const double m = vy / vx, k = 0.5 * g / (vx * vx);
  auto y_at = [&](double x) { const double u = x - start.x; return start.y + (m - k * u) * u; };
  const double y_end = y_at(x_end);
  double y_top = std::max(start.y, y_end);
  const double u_apex = m / (2.0 * k);
  if (u_apex > 0.0 && start.x + u_apex < x_end) y_top = std::max(y_top, y_at(start.x + u_apex));
  // The box spans every ground height (the minimum clearance needs every ground segment in
  // [x0, x_end], even one far above a flight that is already below ground).
  const CGAL::Bbox_3 box(start.x, std::min(terrain_->yMin(), std::min(start.y, y_end)) - 1.0, -1.0,
                         x_end, std::max(y_top, terrain_->yMax()) + 1.0, 1.0);
  std::vector<Primitive::Id> hits;
  ix.tree.all_intersected_primitives(box, std::back_inserter(hits));

  out.min_clearance = kInf;
  auto consider = [&](double x, double ground) {
    const double c = y_at(x) - ground;
    if (c < out.min_clearance) { out.min_clearance = c; out.x_at_min = x; }
  };
  for (const Primitive::Id& id : hits) {
    const std::size_t i = static_cast<std::size_t>(id - ix.segments.cbegin());
    const Segment3& s = *id;
    const double ax = s.source().x(), ay = s.source().y(), bx = s.target().x(), by = s.target().y();
    if (i < ix.n_ground) {
      // y(x) - ground(x) is concave on a linear piece: its minimum is at an end of the overlap.
      const double lo = std::max(ax, start.x), hi = std::min(bx, x_end);
      if (lo > hi) continue;
      if (ax == bx) { consider(ax, std::max(ay, by)); continue; }  // vertical step: the top
      const double slope = (by - ay) / (bx - ax);
      consider(lo, ay + slope * (lo - ax));
      consider(hi, ay + slope * (hi - ax));
    } else if (!out.hits_obstacle) {
      // Edge A + s (B - A) meets the flight where y_edge(s) = y(x_edge(s)): a quadratic in s.
      const double dx = bx - ax, dy = by - ay, u0 = ax - start.x;
      double roots[2];
      const int n = unitRoots(k * dx * dx, dy - m * dx + 2.0 * k * u0 * dx,
                              ay - start.y - m * u0 + k * u0 * u0, roots);
      for (int r = 0; r < n; ++r) {
        const double x = ax + roots[r] * dx;
        if (x >= start.x && x <= x_end) out.hits_obstacle = true;
      }
    }
  }
  if (!out.hits_obstacle) out.hits_obstacle = insideObstacle(start);  // wholly inside one
  if (out.min_clearance == kInf) {  // no ground segment returned: outside the profile
    consider(start.x, groundHeight(start.x));
    consider(x_end, groundHeight(x_end));
  }
  out.clear = out.min_clearance > 0.0 && !out.hits_obstacle;
  return out;
}

}  // namespace slipstep::terrain
