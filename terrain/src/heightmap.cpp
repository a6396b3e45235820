#include <slipstep/terrain/heightmap.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include <slipstep/common/field_error.hpp>
#include <slipstep/common/format.hpp>

namespace slipstep::terrain {

using common::FieldError;

double HeightMap::centreX(std::size_t i) const {
  return position_x + 0.5 * lengthX() - (static_cast<double>(i) + 0.5) * resolution;
}
double HeightMap::centreY(std::size_t j) const {
  return position_y + 0.5 * lengthY() - (static_cast<double>(j) + 0.5) * resolution;
}
bool HeightMap::contains(double x, double y) const {
  return std::abs(x - position_x) <= 0.5 * lengthX() && std::abs(y - position_y) <= 0.5 * lengthY();
}

void validate(const HeightMap& m, const std::string& path) {
  if (!(m.resolution > 0.0) || !std::isfinite(m.resolution))
    throw FieldError(path + "resolution", "must be > 0 m and finite");
  if (!std::isfinite(m.position_x) || !std::isfinite(m.position_y))
    throw FieldError(path + "position", "must be finite");
  if (m.rows < 2 || m.cols < 2) throw FieldError(path + "elevation", "must have at least 2 x 2 cells");
  if (m.rows > HeightMap::kMaxCells / m.cols)
    throw FieldError(path + "elevation", "has " + std::to_string(m.rows) + " x " + std::to_string(m.cols) +
                                             " cells; at most " + std::to_string(HeightMap::kMaxCells));
  if (m.elevation.size() != m.rows * m.cols)
    throw FieldError(path + "elevation", "must hold rows x cols values");
  for (std::size_t k = 0; k < m.elevation.size(); ++k)
    if (std::isinf(m.elevation[k]))
      throw FieldError(path + "elevation[" + std::to_string(k / m.cols) + "][" + std::to_string(k % m.cols) + "]",
                       "must be finite (or unknown)");
}

namespace {

// Pieces of a slice: three profile points each at most, within Terrain::kMaxProfilePoints.
constexpr double kMaxSlicePieces = 300'000;

// The map seen with indices along +x and +y: cell (a, b) is grid_map's (rows-1-a, cols-1-b),
// its centre at (x0 + (a + 1/2) r, y0 + (b + 1/2) r).
struct Grid {
  const HeightMap& m;
  double x0, y0, r;
  long na, nb;

  explicit Grid(const HeightMap& map)
      : m(map), x0(map.position_x - 0.5 * map.lengthX()), y0(map.position_y - 0.5 * map.lengthY()),
        r(map.resolution), na(static_cast<long>(map.rows)), nb(static_cast<long>(map.cols)) {}

  [[nodiscard]] double h(long a, long b) const {
    return m.at(static_cast<std::size_t>(na - 1 - a), static_cast<std::size_t>(nb - 1 - b));
  }
  [[nodiscard]] bool known(long a, long b) const { return !std::isnan(h(a, b)); }
  [[nodiscard]] long cellA(double x) const { return std::clamp(static_cast<long>(std::floor((x - x0) / r)), 0L, na - 1); }
  [[nodiscard]] long cellB(double y) const { return std::clamp(static_cast<long>(std::floor((y - y0) / r)), 0L, nb - 1); }
};

// The ground at (x, y) inside cell (a, b), known: bilinear over the four cell centres around
// the point when they are all known and within the step threshold of each other (clamped at
// the map's border, where the ground is flat for the outer half cell); otherwise the cell's
// own height.
// The stencil (its lower corner a0, b0) is the one of a point inside the piece (its midpoint),
// so that the piece's ends are evaluated on the piece's own patch.
struct Stencil {
  long a0, b0;
};
Stencil stencilAt(const Grid& g, double x, double y) {
  const double u = (x - g.x0) / g.r - 0.5, v = (y - g.y0) / g.r - 0.5;
  return {std::clamp(static_cast<long>(std::floor(u)), 0L, g.na - 1),
          std::clamp(static_cast<long>(std::floor(v)), 0L, g.nb - 1)};
}

double groundAt(const Grid& g, long a, long b, Stencil st, double x, double y, double threshold) {
  const double u = (x - g.x0) / g.r - 0.5, v = (y - g.y0) / g.r - 0.5;  // continuous centre index
  const long a0 = st.a0, b0 = st.b0;
  const long a1 = std::min(a0 + 1, g.na - 1), b1 = std::min(b0 + 1, g.nb - 1);
  const double h00 = g.h(a0, b0), h10 = g.h(a1, b0), h01 = g.h(a0, b1), h11 = g.h(a1, b1);
  const double own = g.h(a, b);
  const double lo = std::min({h00, h10, h01, h11}), hi = std::max({h00, h10, h01, h11});
  if (std::isnan(h00) || std::isnan(h10) || std::isnan(h01) || std::isnan(h11) || hi - lo > threshold) return own;
  const double fu = std::clamp(u - static_cast<double>(a0), 0.0, 1.0), fv = std::clamp(v - static_cast<double>(b0), 0.0, 1.0);
  return (1 - fu) * (1 - fv) * h00 + fu * (1 - fv) * h10 + (1 - fu) * fv * h01 + fu * fv * h11;
}

// |dz/dn| across the line at cell (a, b) (n = (-sin, cos) of the heading), by central
// differences of the known neighbours (one-sided at the border or beside an unknown cell).
double crossSlope(const Grid& g, long a, long b, double c, double s) {
  auto derivative = [&](long da, long db) {
    const bool lo = a - da >= 0 && b - db >= 0 && g.known(a - da, b - db);
    const bool hi = a + da < g.na && b + db < g.nb && g.known(a + da, b + db);
    if (lo && hi) return (g.h(a + da, b + db) - g.h(a - da, b - db)) / (2 * g.r);
    if (hi) return (g.h(a + da, b + db) - g.h(a, b)) / g.r;
    if (lo) return (g.h(a, b) - g.h(a - da, b - db)) / g.r;
    return 0.0;
  };
  return std::abs(-s * derivative(1, 0) + c * derivative(0, 1));
}

// The largest deviation of the known heights whose centres lie in the square window of side
// `size` around cell (a, b)'s centre from their least-squares plane (0 with fewer than three
// cells or when they are collinear).
double roughness(const Grid& g, long a, long b, double size) {
  const long reach = static_cast<long>(std::floor(0.5 * size / g.r + 1e-9));
  std::vector<std::array<double, 3>> pts;
  for (long da = -reach; da <= reach; ++da)
    for (long db = -reach; db <= reach; ++db) {
      const long aa = a + da, bb = b + db;
      if (aa < 0 || bb < 0 || aa >= g.na || bb >= g.nb || !g.known(aa, bb)) continue;
      pts.push_back({static_cast<double>(da) * g.r, static_cast<double>(db) * g.r, g.h(aa, bb)});
    }
  if (pts.size() < 3) return 0.0;
  // Normal equations of z = p0 + p1 x + p2 y, solved by Cramer's rule (3 x 3).
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sz = 0, sxz = 0, syz = 0;
  for (const auto& p : pts) {
    n += 1;
    sx += p[0], sy += p[1], sxx += p[0] * p[0], sxy += p[0] * p[1], syy += p[1] * p[1];
    sz += p[2], sxz += p[0] * p[2], syz += p[1] * p[2];
  }
  auto det3 = [](double a11, double a12, double a13, double a21, double a22, double a23, double a31, double a32,
                 double a33) {
    return a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31) + a13 * (a21 * a32 - a22 * a31);
  };
  const double d = det3(n, sx, sy, sx, sxx, sxy, sy, sxy, syy);
  if (std::abs(d) <= 1e-12 * std::max(1.0, n * sxx * syy)) return 0.0;
  const double p0 = det3(sz, sx, sy, sxz, sxx, sxy, syz, sxy, syy) / d;
  const double p1 = det3(n, sz, sy, sx, sxz, sxy, sy, syz, syy) / d;
  const double p2 = det3(n, sx, sz, sx, sxx, sxz, sy, sxy, syz) / d;
  double worst = 0.0;
  for (const auto& p : pts) worst = std::max(worst, std::abs(p[2] - (p0 + p1 * p[0] + p2 * p[1])));
  return worst;
}

// The distance along the line from (x, y) in direction (c, s) to where it leaves the map's
// rectangle [x0, x1] x [y0, y1] (the point is inside).
double exitDistance(double x, double y, double c, double s, double x0, double x1, double y0, double y1) {
  double t = std::numeric_limits<double>::infinity();
  if (c > 1e-15) t = std::min(t, (x1 - x) / c);
  if (c < -1e-15) t = std::min(t, (x0 - x) / c);
  if (s > 1e-15) t = std::min(t, (y1 - y) / s);
  if (s < -1e-15) t = std::min(t, (y0 - y) / s);
  return std::max(t, 0.0);
}

}  // namespace

TerrainSpec sliceHeightMap(const HeightMap& map, const SliceOptions& o) {
  validate(map);
  const Grid g(map);
  if (!std::isfinite(o.from_x) || !std::isfinite(o.from_y) || !map.contains(o.from_x, o.from_y))
    throw FieldError("from", "must lie on the map: x in [" + common::formatNumber(g.x0) + ", " +
                                 common::formatNumber(g.x0 + map.lengthX()) + "] m, y in [" +
                                 common::formatNumber(g.y0) + ", " + common::formatNumber(g.y0 + map.lengthY()) + "] m");
  if (!std::isfinite(o.heading)) throw FieldError("heading", "must be finite");
  const double c = std::cos(o.heading), s = std::sin(o.heading);
  const double reach = exitDistance(o.from_x, o.from_y, c, s, g.x0, g.x0 + map.lengthX(), g.y0, g.y0 + map.lengthY());
  const double length = std::isinf(o.length) ? reach : o.length;
  if (!(length > 0.0) || std::isnan(length)) throw FieldError("length", "must be > 0 m");
  if (length > reach * (1 + 1e-12) + 1e-12)
    throw FieldError("length", "the line leaves the map after " + common::formatNumber(reach) + " m");
  if (length < 2 * g.r)
    throw FieldError("length", "the slice must be at least two cells (" + common::formatNumber(2 * g.r) +
                                   " m) long; it is " + common::formatNumber(length) + " m");
  const double threshold = std::isnan(o.step_threshold) ? g.r : o.step_threshold;
  if (!(threshold >= 0.0)) throw FieldError("step_threshold", "must be >= 0 m");
  const double foot = std::isnan(o.foot_size) ? 3 * g.r : o.foot_size;
  if (!(foot > 0.0) || std::isinf(foot)) throw FieldError("foot_size", "must be > 0 m and finite");

  // Breakpoints: crossings of cell boundaries (x0 + k r) and of centre lines (x0 + (k + 1/2) r),
  // counted first: each piece between two adds two or three profile points.
  const double pieces_estimate = 2 * length / g.r * (std::abs(c) + std::abs(s)) + 2;
  if (pieces_estimate > kMaxSlicePieces)
    throw FieldError("length", "a slice of " + common::formatNumber(length) + " m crosses about " +
                                   common::formatNumber(pieces_estimate, 3) + " cell boundaries and centre lines; at most " +
                                   common::formatNumber(kMaxSlicePieces, 3) + " (a shorter slice or a coarser map)");
  std::vector<double> cuts{0.0, length};
  auto crossings = [&](double origin, double start, double dir) {
    if (std::abs(dir) < 1e-15) return;
    const double end = start + dir * length;
    const double lo = std::min(start, end), hi = std::max(start, end);
    for (double k = std::ceil(2 * (lo - origin) / g.r); origin + 0.5 * k * g.r <= hi; k += 1) {
      const double t = (origin + 0.5 * k * g.r - start) / dir;
      if (t > 0.0 && t < length) cuts.push_back(t);
    }
  };
  crossings(g.x0, o.from_x, c);
  crossings(g.y0, o.from_y, s);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end(), [](double p, double q) { return q - p <= 1e-12; }), cuts.end());
  if (cuts.back() < length) cuts.back() = length;

  struct Piece {
    double from, to;
    long a, b;
  };
  std::vector<Piece> pieces;
  pieces.reserve(cuts.size());
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double m = 0.5 * (cuts[k] + cuts[k + 1]);
    pieces.push_back({cuts[k], cuts[k + 1], g.cellA(o.from_x + m * c), g.cellB(o.from_y + m * s)});
  }
  double held = std::numeric_limits<double>::quiet_NaN();  // the height an unknown stretch keeps
  for (const Piece& p : pieces)
    if (g.known(p.a, p.b)) {
      held = g.h(p.a, p.b);
      break;
    }
  if (std::isnan(held)) throw FieldError("from", "the line crosses no known cell of the map");

  TerrainSpec spec;
  spec.name = map.name.empty() ? "heightmap-slice" : map.name + "-slice";
  spec.rules = o.rules;
  std::map<std::pair<long, long>, std::string> verdicts;  // cell -> "" or the 2-D rule it breaks
  auto verdict = [&](long a, long b) -> const std::string& {
    const auto key = std::make_pair(a, b);
    auto it = verdicts.find(key);
    if (it != verdicts.end()) return it->second;
    std::string why;
    if (!g.known(a, b)) why = "unknown";
    else if (std::isfinite(o.max_cross_slope) && crossSlope(g, a, b, c, s) > o.max_cross_slope) why = "cross_slope";
    else if (std::isfinite(o.max_roughness) && roughness(g, a, b, foot) > o.max_roughness) why = "roughness";
    return verdicts.emplace(key, std::move(why)).first->second;
  };
  auto addForbidden = [&](double from, double to, const std::string& label) {
    if (!spec.forbidden.empty() && spec.forbidden.back().label == label && spec.forbidden.back().to >= from - 1e-12)
      spec.forbidden.back().to = to;
    else spec.forbidden.push_back({from, to, label});
  };
  auto push = [&](double x, double y) { spec.profile.push_back({x, y}); };

  double prev_end = 0.0;
  long prev_a = -1, prev_b = -1;
  for (const Piece& p : pieces) {
    const bool known = g.known(p.a, p.b);
    const double m = 0.5 * (p.from + p.to);
    const Stencil st = stencilAt(g, o.from_x + m * c, o.from_y + m * s);
    auto at = [&](double t) {
      return known ? groundAt(g, p.a, p.b, st, o.from_x + t * c, o.from_y + t * s, threshold) : held;
    };
    const double start = at(p.from), mid = at(m), end = at(p.to);
    if (spec.profile.empty()) {
      push(p.from, start);
    } else if (std::abs(start - prev_end) > 1e-12) {
      const bool new_cell = p.a != prev_a || p.b != prev_b;
      const double h_prev = g.h(prev_a, prev_b), h_this = g.h(p.a, p.b);
      const double a_prev = std::isnan(h_prev) ? prev_end : h_prev, a_this = known ? h_this : start;
      if (new_cell && std::abs(a_this - a_prev) > threshold) {  // a vertical step at the boundary
        push(p.from, start);
      } else {
        spec.profile.back().y = 0.5 * (prev_end + start);  // continuous: meet halfway
      }
    }
    push(m, mid);
    push(p.to, end);
    prev_end = end;
    prev_a = p.a, prev_b = p.b;
    if (known) held = end;
    if (const std::string& why = verdict(p.a, p.b); !why.empty()) addForbidden(p.from, p.to, why);
  }
  // A vertical step is two points at one x; a third at that x (a step right after a midpoint
  // that met halfway) cannot occur, since every piece adds its midpoint.
  return spec;
}

HeightMap rasteriseProfile(const Terrain& terrain, double resolution, std::size_t cols) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) throw FieldError("resolution", "must be > 0 m and finite");
  const double span = terrain.xMax() - terrain.xMin();
  HeightMap m;
  m.name = terrain.name();
  m.resolution = resolution;
  m.rows = static_cast<std::size_t>(std::ceil(span / resolution - 1e-9));
  m.cols = cols;
  if (m.rows < 2 || m.cols < 2 || m.rows > HeightMap::kMaxCells / m.cols)
    throw FieldError("resolution", "the map must have 2 x 2 to " + std::to_string(HeightMap::kMaxCells) + " cells");
  m.position_x = terrain.xMin() + 0.5 * m.lengthX();
  m.position_y = 0.0;
  m.elevation.resize(m.rows * m.cols);
  for (std::size_t i = 0; i < m.rows; ++i) {
    const double h = terrain.groundHeight(m.centreX(i));
    std::fill_n(m.elevation.begin() + static_cast<std::ptrdiff_t>(i * m.cols), m.cols, h);
  }
  return m;
}

}  // namespace slipstep::terrain
