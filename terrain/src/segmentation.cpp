#include <slipstep/terrain/segmentation.hpp>

#include <algorithm>
#include <array>
#include <iterator>
#include <limits>
#include <utility>
#include <cmath>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/intersections.h>

namespace slipstep::terrain {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
constexpr int kReasons = 5;
// Allowed stretches shorter than this are rounding slivers between forbidden ones.
constexpr double kSliver = 1e-9;

struct Raw {
  double from, to;
  ForbidReason reason;
};

// Where |y| >= H on the segment a-b (non-vertical): up to two closed x intervals.
void heightIntervals(const Point& a, const Point& b, double H, std::vector<Raw>& out) {
  auto side = [&](double sign) {  // sign * y >= H
    const double ya = sign * a.y, yb = sign * b.y;
    if (ya < H && yb < H) return;
    if (ya >= H && yb >= H) { out.push_back({a.x, b.x, ForbidReason::height}); return; }
    const double xc = a.x + (b.x - a.x) * (H - ya) / (yb - ya);  // the crossing
    if (ya >= H) out.push_back({a.x, std::clamp(xc, a.x, b.x), ForbidReason::height});
    else out.push_back({std::clamp(xc, a.x, b.x), b.x, ForbidReason::height});
  };
  side(1.0);
  side(-1.0);
}

// Where the ground segment a-b is inside or on the polygon: its intersection parameters
// with the polygon's edges split it into pieces, each wholly in or out (tested at the
// midpoint); touching points are kept as isolated points.
void obstacleIntervals(const Point& a, const Point& b, const CGAL::Polygon_2<K>& poly,
                       std::vector<Raw>& out) {
  const K::Segment_2 ground(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y));
  const double len2 = (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y);
  auto param = [&](const K::Point_2& p) {
    return std::clamp(((p.x() - a.x) * (b.x - a.x) + (p.y() - a.y) * (b.y - a.y)) / len2, 0.0, 1.0);
  };
  std::vector<double> ts = {0.0, 1.0};
  for (auto e = poly.edges_begin(); e != poly.edges_end(); ++e) {
    const auto hit = CGAL::intersection(ground, *e);
    if (!hit) continue;
    if (const K::Point_2* p = boost::get<K::Point_2>(&*hit)) {
      ts.push_back(param(*p));
    } else if (const K::Segment_2* s = boost::get<K::Segment_2>(&*hit)) {
      ts.push_back(param(s->source()));
      ts.push_back(param(s->target()));
    }
  }
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
  auto at = [&](double t) { return K::Point_2(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)); };
  auto inside = [&](double t) { return poly.bounded_side(at(t)) != CGAL::ON_UNBOUNDED_SIDE; };
  auto x_of = [&](double t) { return a.x + t * (b.x - a.x); };
  for (std::size_t i = 0; i < ts.size(); ++i) {
    if (inside(ts[i])) out.push_back({x_of(ts[i]), x_of(ts[i]), ForbidReason::obstacle});
    if (i + 1 < ts.size() && inside(0.5 * (ts[i] + ts[i + 1])))
      out.push_back({x_of(ts[i]), x_of(ts[i + 1]), ForbidReason::obstacle});
  }
}

std::vector<Raw> rawIntervals(const Terrain& t, const common::StopToken& stop) {
  std::vector<Raw> raw;
  const Rules& r = t.rules();
  const auto& P = t.profile();
  const double x0 = t.xMin(), x1 = t.xMax(), m = r.edge_margin;
  auto clipped = [&](double from, double to, ForbidReason why) {
    from = std::max(from, x0);
    to = std::min(to, x1);
    if (from <= to) raw.push_back({from, to, why});
  };
  for (const ForbiddenInterval& f : t.forbidden()) {
    clipped(f.from, f.to, ForbidReason::forbidden);
    if (m > 0.0) {
      clipped(f.from - m, f.from, ForbidReason::edge);
      clipped(f.to, f.to + m, ForbidReason::edge);
    }
  }
  std::vector<CGAL::Polygon_2<K>> polys;
  std::vector<std::array<double, 2>> poly_x;  // x extent of each polygon
  for (const Polygon& poly : t.obstacles()) {
    CGAL::Polygon_2<K> cg;
    for (const Point& p : poly) cg.push_back(K::Point_2(p.x, p.y));
    poly_x.push_back({cg.left_vertex()->x(), cg.right_vertex()->x()});
    polys.push_back(std::move(cg));
  }
  for (std::size_t i = 0; i + 1 < P.size(); ++i) {
    stop.throwIfCancelled();
    const Point& a = P[i];
    const Point& b = P[i + 1];
    if (a.x == b.x) {  // vertical step: its edge margin (a point when the margin is 0)
      clipped(a.x - m, a.x + m, ForbidReason::edge);
    } else {
      if (std::isfinite(r.max_abs_height)) heightIntervals(a, b, r.max_abs_height, raw);
      if (std::fabs((b.y - a.y) / (b.x - a.x)) > r.max_slope) raw.push_back({a.x, b.x, ForbidReason::slope});
    }
    for (std::size_t k = 0; k < polys.size(); ++k)
      if (b.x >= poly_x[k][0] && a.x <= poly_x[k][1]) {
        stop.throwIfCancelled();
        obstacleIntervals(a, b, polys[k], raw);
      }
  }
  return raw;
}

}  // namespace

std::string_view toString(ForbidReason r) {
  switch (r) {
    case ForbidReason::forbidden: return "forbidden";
    case ForbidReason::obstacle: return "obstacle";
    case ForbidReason::height: return "height";
    case ForbidReason::slope: return "slope";
    case ForbidReason::edge: return "edge";
  }
  return "unknown";
}

namespace {

// Min and max of the profile heights over index ranges, O(log n) a query (an iterative segment
// tree over the points).
class HeightRange {
 public:
  explicit HeightRange(const std::vector<Point>& p) : n_(p.size()), lo_(2 * n_), hi_(2 * n_) {
    for (std::size_t i = 0; i < n_; ++i) lo_[n_ + i] = hi_[n_ + i] = p[i].y;
    for (std::size_t i = n_ - 1; i > 0; --i) {
      lo_[i] = std::min(lo_[2 * i], lo_[2 * i + 1]);
      hi_[i] = std::max(hi_[2 * i], hi_[2 * i + 1]);
    }
  }
  /// [min, max] of the heights of points [first, last) (last > first).
  [[nodiscard]] std::pair<double, double> operator()(std::size_t first, std::size_t last) const {
    double a = std::numeric_limits<double>::infinity(), b = -a;
    for (std::size_t l = first + n_, r = last + n_; l < r; l /= 2, r /= 2) {
      if (l & 1) a = std::min(a, lo_[l]), b = std::max(b, hi_[l]), ++l;
      if (r & 1) --r, a = std::min(a, lo_[r]), b = std::max(b, hi_[r]);
    }
    return {a, b};
  }

 private:
  std::size_t n_;
  std::vector<double> lo_, hi_;
};

}  // namespace

double segmentationWork(const TerrainSpec& spec) {
  const auto& P = spec.profile;
  if (P.size() < 2) return 0.0;
  const double segments = static_cast<double>(P.size() - 1);
  // Segments [P[i], P[i+1]] meeting [x0, x1] in x: i in [first, last) (clamped: an unsorted
  // profile, refused later, gives a meaningless but bounded count).
  auto meeting = [&](double x0, double x1) -> std::pair<std::size_t, std::size_t> {
    const auto a = std::lower_bound(P.begin(), P.end(), x0, [](const Point& p, double x) { return p.x < x; });
    const auto b = std::upper_bound(P.begin(), P.end(), x1, [](double x, const Point& p) { return x < p.x; });
    const std::size_t first = a == P.begin() ? 0 : static_cast<std::size_t>(a - P.begin()) - 1;
    const std::size_t last = std::min(static_cast<std::size_t>(b - P.begin()), P.size() - 1);
    return {first, std::max(first, last)};
  };
  const HeightRange heights(P);
  double work = segments * static_cast<double>(spec.obstacles.size());  // the x-extent filter
  for (const Polygon& poly : spec.obstacles) {
    if (poly.empty()) continue;
    const auto v = static_cast<double>(poly.size());
    const auto [lo, hi] = std::minmax_element(poly.begin(), poly.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    const auto [f, l] = meeting(lo->x, hi->x);
    // Each segment under the polygon: one intersection test per edge, and inside tests (each
    // visiting every vertex) at its ends and its middle.
    work += static_cast<double>(l - f) * v * 4.0;
    // Each edge a segment may cross adds two pieces, each tested at a point and its middle: an
    // edge can cross only segments under its x range whose heights there reach its y range.
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const Point& a = poly[k];
      const Point& b = poly[(k + 1) % poly.size()];
      const auto [ef, el] = meeting(std::min(a.x, b.x), std::max(a.x, b.x));
      if (el <= ef) continue;
      const auto [ylo, yhi] = heights(ef, el + 1);
      if (std::max(a.y, b.y) < ylo || std::min(a.y, b.y) > yhi) continue;
      work += static_cast<double>(el - ef) * v * 4.0;
    }
  }
  return work;
}

Segmentation segment(const Terrain& t, common::StopToken stop) {
  // Sweep over the breakpoints of all closed raw intervals. The line is cut into points
  // (the breakpoints) and the open gaps between them; each piece is forbidden for the
  // highest-priority reason covering it, and equal neighbours are merged.
  const std::vector<Raw> raw = rawIntervals(t, stop);
  struct Event {
    double x;
    int kind;  // 0 start, 1 point-only, 2 end
    int reason;
  };
  std::vector<Event> ev;
  ev.reserve(2 * raw.size() + 2);
  for (const Raw& r : raw) {
    if (r.from == r.to) {
      ev.push_back({r.from, 1, static_cast<int>(r.reason)});
    } else {
      ev.push_back({r.from, 0, static_cast<int>(r.reason)});
      ev.push_back({r.to, 2, static_cast<int>(r.reason)});
    }
  }
  std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.x < b.x; });

  // Piece states in order: reason index, or kReasons for allowed.
  struct Piece {
    double from, to;
    int state;
  };
  std::vector<Piece> pieces;
  auto emit = [&](double from, double to, int state) {
    if (!pieces.empty() && pieces.back().state == state) pieces.back().to = to;
    else pieces.push_back({from, to, state});
  };
  auto top = [](const std::array<int, kReasons>& c) {
    for (int i = 0; i < kReasons; ++i)
      if (c[i] > 0) return i;
    return kReasons;
  };
  std::array<int, kReasons> open{};  // raws strictly spanning the current gap
  double cursor = t.xMin();
  std::size_t e = 0;
  while (true) {
    const double x = e < ev.size() ? ev[e].x : t.xMax();
    if (x > cursor) emit(cursor, x, top(open));  // the open gap before x
    std::array<int, kReasons> here = open;       // coverage of the point x itself
    std::array<int, kReasons> starts{}, ends{};
    for (; e < ev.size() && ev[e].x == x; ++e) {
      here[ev[e].reason]++;
      if (ev[e].kind == 0) starts[ev[e].reason]++;
      if (ev[e].kind == 2) ends[ev[e].reason]++;
    }
    emit(x, x, top(here));
    for (int i = 0; i < kReasons; ++i) open[i] += starts[i] - ends[i];
    cursor = x;
    if (e >= ev.size()) {
      if (x < t.xMax()) {
        emit(x, t.xMax(), top(open));
        emit(t.xMax(), t.xMax(), top(open));
      }
      break;
    }
  }
  // Allowed slivers (rounding noise, or an uncovered point between forbidden pieces) take
  // the state of a forbidden neighbour; then equal neighbours are merged once more.
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    Piece& p = pieces[i];
    if (p.state != kReasons || p.to - p.from >= kSliver) continue;
    if (i > 0 && pieces[i - 1].state != kReasons) p.state = pieces[i - 1].state;
    else if (i + 1 < pieces.size() && pieces[i + 1].state != kReasons) p.state = pieces[i + 1].state;
  }
  Segmentation seg;
  int last = -1;  // state of the previous piece
  for (const Piece& p : pieces) {
    if (p.state == last) {  // merge with the previous piece
      if (p.state == kReasons) seg.allowed.back().to = p.to;
      else seg.forbidden.back().to = p.to;
      continue;
    }
    if (p.state == kReasons) seg.allowed.push_back({p.from, p.to});
    else seg.forbidden.push_back({p.from, p.to, static_cast<ForbidReason>(p.state)});
    last = p.state;
  }
  return seg;
}

std::vector<Candidate> candidates(const Terrain& t, const Segmentation& seg, double resolution) {
  std::vector<Candidate> out;
  // Candidates ascend, so the profile segment under each is found by walking forward.
  const auto& P = t.profile();
  std::size_t i = 0;
  auto ground = [&](double x) {
    while (i + 1 < P.size() && P[i + 1].x < x) ++i;
    if (i + 1 < P.size() && P[i + 1].x == x) return t.groundHeight(x);  // vertex or step
    const Point& a = P[i];
    const Point& b = P[i + 1];
    return a.x == b.x ? std::max(a.y, b.y) : a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
  };
  for (const Interval& iv : seg.allowed) {
    const double k0 = std::floor(iv.from / resolution) + 1.0;
    for (double k = k0;; k += 1.0) {
      const double x = k * resolution;
      if (!(x < iv.to - kCandidateInset)) break;
      if (x <= iv.from + kCandidateInset) continue;
      out.push_back({x, ground(x), std::min(x - iv.from, iv.to - x)});
    }
  }
  return out;
}

bool isAllowed(const Segmentation& seg, double x) {
  auto it = std::upper_bound(seg.allowed.begin(), seg.allowed.end(), x,
                             [](double v, const Interval& i) { return v < i.from; });
  if (it == seg.allowed.begin()) return false;
  --it;
  return x > it->from && x < it->to;
}

}  // namespace slipstep::terrain
