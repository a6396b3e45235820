#include "slipstep/execution/control/shaped_stance.hpp"

#include "slipstep/execution/control/correction.hpp"

#include <boost/math/quadrature/gauss.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace slipstep::execution {

namespace {

using Gauss = boost::math::quadrature::gauss<double, 20>;

// b(alpha) = s^3 and its alpha-derivatives, s = (alpha - alpha_td) / span, 0 before alpha_td.
void extensionShape(double alpha, double alpha_td, double& b, double& db, double& ddb) {
  const double span = std::max(std::numbers::pi - 2.0 * alpha_td, 1e-3);
  const double s = std::max(alpha - alpha_td, 0.0) / span;
  b = s * s * s;
  db = 3.0 * s * s / span;
  ddb = 6.0 * s / (span * span);
}

// The path's leg length alone (no Taylor continuation: the quadratures stay inside the range).
double legLength(const ShapedPath& path, double alpha) {
  double b = 0.0, db = 0.0, ddb = 0.0;
  extensionShape(alpha, path.stance.touchdown().alpha, b, db, ddb);
  return path.stance.legLength(alpha) + path.extension * b;
}

// p^2 at alpha: p_td^2 - 2 g \int_{alpha_td}^{alpha} l^3 cos.
double momentumSquared(const ShapedPath& path, double alpha) {
  const dynamics::PolarState& td = path.stance.touchdown();
  const double p_td = td.l * td.l * td.alphadot;
  if (!(alpha > td.alpha)) return p_td * p_td;
  const double I = Gauss::integrate(
      [&](double a) {
        const double l = legLength(path, a);
        return l * l * l * std::cos(a);
      },
      td.alpha, alpha);
  return p_td * p_td - 2.0 * path.g * I;
}

}  // namespace

void ShapedPath::eval(double alpha, double& l, double& dl, double& ddl) const {
  const double a = std::clamp(alpha, alpha_lo, alpha_hi);
  const double sn = std::sin(a), cs = std::cos(a);
  const double A = stance.A(), c2 = stance.c2();
  const double w = stance.alphadot(a);
  const double sw = std::sqrt(w);
  // Eq (5): l = g / (A w) + c2 / sqrt(w), w = A sin + c1 (eq 4), dw/dalpha = A cos, so with
  // f = g / w^2 + (A c2 / 2) w^-3/2:  l' = -cos f,  l'' = sin f + cos^2 A (2 g / w^3 + (3/4) A c2 w^-5/2).
  const double f = g / (w * w) + 0.5 * A * c2 / (w * sw);
  l = stance.legLength(a);
  dl = -cs * f;
  ddl = sn * f + cs * cs * A * (2.0 * g / (w * w * w) + 0.75 * A * c2 / (w * w * sw));
  double b = 0.0, db = 0.0, ddb = 0.0;
  extensionShape(a, stance.touchdown().alpha, b, db, ddb);
  l += extension * b;
  dl += extension * db;
  ddl += extension * ddb;
  const double d = alpha - a;
  l += dl * d + 0.5 * ddl * d * d;
  dl += ddl * d;
}

ShapedTakeoff shapedTakeoffAt(const ShapedPath& path, const dynamics::Foothold& foot, double alpha_to, bool with_time) {
  ShapedTakeoff r;
  r.alpha_to = alpha_to;
  r.t_stance = std::numeric_limits<double>::quiet_NaN();
  const double a_td = path.stance.touchdown().alpha;
  const double half = 0.5 * std::numbers::pi;
  if (!std::isfinite(alpha_to) || !(alpha_to > a_td) || !(alpha_to >= half) || !(alpha_to < std::numbers::pi)) {
    r.fail = "alpha_to must be past the touch-down angle and pi/2, below pi";
    return r;
  }
  // alphadot of the closed form must stay positive for its l(alpha) to exist (eq 8).
  if (!(path.stance.alphadot(alpha_to) > 0.0) || !(path.stance.alphadot(half) > 0.0)) {
    r.fail = "the closed form's alphadot vanishes before alpha_to (eq 8)";
    return r;
  }
  // d(p^2)/dalpha = -2 g l^3 cos: p^2 falls to pi/2 and rises after, so its least value on the
  // way is at pi/2.
  const double p2_min = momentumSquared(path, half);
  const double p2_to = momentumSquared(path, alpha_to);
  if (!(p2_min > 0.0) || !(p2_to > 0.0)) {
    r.fail = "the leg angle stops before alpha_to (p^2 reaches zero)";
    return r;
  }
  double l = 0.0, dl = 0.0, ddl = 0.0;
  path.eval(alpha_to, l, dl, ddl);
  if (!(l > 0.0)) {
    r.fail = "the leg length is not positive at alpha_to";
    return r;
  }
  const double p = std::sqrt(p2_to);
  const double ad = p / (l * l);
  const double ld = dl * ad;
  const double sn = std::sin(alpha_to), cs = std::cos(alpha_to);
  r.l_to = l;
  r.takeoff = dynamics::FlightState{foot.x - l * cs, foot.y + l * sn, -ld * cs + l * sn * ad, ld * sn + l * cs * ad};
  if (!(r.takeoff.vy > 0.0) || !(r.takeoff.vx > 0.0)) {
    r.fail = "the take-off does not rise forward";
    return r;
  }
  r.next_apex = apexOf(path.g, r.takeoff);
  if (with_time) {
    // t = \int l^2 / p dalpha; p^2 > 0 on the whole way (its least value was checked).
    r.t_stance = Gauss::integrate(
        [&](double a) {
          const double la = legLength(path, a);
          return la * la / std::sqrt(std::max(momentumSquared(path, a), 1e-300));
        },
        a_td, alpha_to);
  }
  return r;
}

ShapedChoice chooseShapedTakeoff(const dynamics::ActiveStance& stance, double g, const dynamics::Foothold& foot,
                                 double alpha_to_start, const dynamics::ApexState& goal, double height_tol,
                                 double speed_tol, const ShapedBounds& bounds) {
  const double a_lo = std::max(0.5 * std::numbers::pi, alpha_to_start - bounds.alpha_to_reach);
  const double a_hi = std::min(std::numbers::pi - 1e-6, alpha_to_start + bounds.alpha_to_reach);
  struct Eval {
    bool ok = false;
    double r0 = 0.0, r1 = 0.0, cost = std::numeric_limits<double>::infinity();
    ShapedTakeoff t;
  };
  auto evaluate = [&](double alpha_to, double e) {
    Eval v;
    if (alpha_to < a_lo || alpha_to > a_hi || std::abs(e) > bounds.extension) return v;
    ShapedPath path{stance, g, e, stance.touchdown().alpha, alpha_to};
    v.t = shapedTakeoffAt(path, foot, alpha_to, /*with_time=*/false);
    if (!v.t.fail.empty() || v.t.l_to < bounds.l_to_min || v.t.l_to > bounds.l_to_max) return v;
    v.ok = true;
    v.r0 = (v.t.next_apex.y - goal.y) / height_tol;
    v.r1 = (v.t.next_apex.vx - goal.vx) / speed_tol;
    v.cost = v.r0 * v.r0 + v.r1 * v.r1;
    return v;
  };
  ShapedChoice out;
  double x0 = alpha_to_start, x1 = 0.0;
  Eval cur = evaluate(x0, x1);
  if (!cur.ok) return out;
  constexpr int kIterations = 30;
  constexpr double kStep = 1e-6;  // forward-difference steps (rad, m)
  for (int it = 0; it < kIterations && cur.cost > 1e-12; ++it) {
    // Forward differences (backward at a bound).
    const double ha = x0 + kStep <= a_hi ? kStep : -kStep;
    const double he = x1 + kStep <= bounds.extension ? kStep : -kStep;
    const Eval ea = evaluate(x0 + ha, x1), ee = evaluate(x0, x1 + he);
    if (!ea.ok || !ee.ok) break;
    const double j00 = (ea.r0 - cur.r0) / ha, j10 = (ea.r1 - cur.r1) / ha;
    const double j01 = (ee.r0 - cur.r0) / he, j11 = (ee.r1 - cur.r1) / he;
    // Gauss-Newton with a small Levenberg term, so a near-singular pair (the two knobs moving
    // the apex the same way) gives a short step instead of a wild one.
    const double lambda = 1e-9 * (j00 * j00 + j10 * j10 + j01 * j01 + j11 * j11);
    const double a00 = j00 * j00 + j10 * j10 + lambda, a01 = j00 * j01 + j10 * j11, a11 = j01 * j01 + j11 * j11 + lambda;
    const double b0 = -(j00 * cur.r0 + j10 * cur.r1), b1 = -(j01 * cur.r0 + j11 * cur.r1);
    const double det = a00 * a11 - a01 * a01;
    if (!(std::abs(det) > 0.0)) break;
    double d0 = (a11 * b0 - a01 * b1) / det, d1 = (a00 * b1 - a01 * b0) / det;
    bool moved = false;
    for (int h = 0; h < 30; ++h, d0 *= 0.5, d1 *= 0.5) {
      const double n0 = std::clamp(x0 + d0, a_lo, a_hi), n1 = std::clamp(x1 + d1, -bounds.extension, bounds.extension);
      Eval next = evaluate(n0, n1);
      if (next.ok && next.cost < cur.cost) {
        x0 = n0, x1 = n1, cur = std::move(next);
        moved = true;
        break;
      }
    }
    if (!moved) break;
  }
  ShapedPath path{stance, g, x1, stance.touchdown().alpha, x0};
  out.takeoff = shapedTakeoffAt(path, foot, x0, /*with_time=*/true);
  out.ok = out.takeoff.fail.empty();
  out.extension = x1;
  out.cost = cur.cost;
  return out;
}

}  // namespace slipstep::execution
