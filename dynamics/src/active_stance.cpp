#include <slipstep/dynamics/active_stance.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "sparse_quintic.hpp"

namespace slipstep::dynamics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Below this |c4^2 z^2| the atanh/atan forms lose relative accuracy to cancellation of
// c4; the Taylor series of atanh(c4 z)/c4 in q = c4^2 z^2 is used instead (error < q^4/9).
constexpr double kSeriesThreshold = 1e-4;

// Widens r to v; a NaN poisons the range so that every later check on it fails.
void include(Range& r, double v) {
  if (std::isnan(v)) {
    r.min = r.max = v;
    return;
  }
  r.min = std::min(r.min, v);
  r.max = std::max(r.max, v);
}

}  // namespace

double ActiveStance::coefficientA(double g, const PolarState& td, double cos_td) {
  return -(2.0 * td.ldot * td.alphadot + g * cos_td) / (td.l * td.alphadot * cos_td);
}

bool ActiveStance::isDegenerate(double A, double alphadot_td) {
  // c2 and l(alpha) carry g/A terms that cancel to O(1); at |A| = 1e-7 w the rounding left
  // over is ~1e-9 m on a metre leg, below the 1e-8 accuracy the planner relies on.
  return !(std::fabs(A) > 1e-7 * std::fabs(alphadot_td));
}

ActiveStance::ActiveStance(double g, double k_over_m, double l0, const PolarState& touchdown)
    : ActiveStance(g, k_over_m, l0, touchdown, std::sin(touchdown.alpha),
                   std::cos(touchdown.alpha)) {}

ActiveStance::ActiveStance(double g, double k_over_m, double l0, const PolarState& touchdown,
                           double sin_td, double cos_td)
    : g_(g), k_(k_over_m), l0_(l0), td_(touchdown), sin_td_(sin_td), cos_td_(cos_td) {
  assert(touchdown.alphadot > 0.0 && touchdown.l > 0.0);
  A_ = coefficientA(g, td_, cos_td_);  // callers check isDegenerate(A()) before use
  c1_ = td_.alphadot - A_ * sin_td_;
  const double sw = std::sqrt(td_.alphadot);
  c2_ = td_.l * sw - g / (A_ * sw);
  finishCoefficientsFromTouchDown();
}

ActiveStance ActiveStance::fromCoefficients(double g, double k_over_m, double l0, double A,
                                            double c1, double c2, double alpha_td) {
  ActiveStance s;
  s.g_ = g;
  s.k_ = k_over_m;
  s.l0_ = l0;
  s.A_ = A;
  s.c1_ = c1;
  s.c2_ = c2;
  s.sin_td_ = std::sin(alpha_td);
  s.cos_td_ = std::cos(alpha_td);
  s.td_.alpha = alpha_td;
  s.td_.alphadot = A * s.sin_td_ + c1;
  s.c4sq_ = (A - c1) * (A + c1);  // the coefficients are the given data here
  s.td_.l = s.legLength(alpha_td);
  s.td_.ldot = s.legRate(alpha_td);
  return s;
}

void ActiveStance::finishCoefficientsFromTouchDown() {
  // c4^2 = (A - c1)(A + c1) with c1 = w_td - A s_td written out, so that neither factor
  // cancels: A + c1 = A (1 - s_td) + w_td = A cos^2/(1 + s_td) + w_td. Near alpha_td = pi/2,
  // where A ~ 1/cos(alpha_td), the naive form loses every digit.
  const double w = A_ * sin_td_ + c1_;  // == alphadot at touch-down
  c4sq_ = (A_ * (1.0 + sin_td_) - w) * (A_ * cos_td_ * cos_td_ / (1.0 + sin_td_) + w);
}

double ActiveStance::wAt(double s, double c) const {
  // w_td + A (s - s_td), with s - s_td = (c_td - c)(c_td + c)/(s + s_td): exact at s = 1 and
  // at the mirror angle, and free of the cancellation in c1 = w_td - A s_td.
  return td_.alphadot + A_ * ((cos_td_ - c) * (cos_td_ + c) / (s + sin_td_));
}

C4Branch ActiveStance::branch() const {
  if (std::fabs(c4sq_) <= 1e-8 * std::max(A_ * A_, c1_ * c1_)) return C4Branch::near_zero;
  return c4sq_ > 0.0 ? C4Branch::real : C4Branch::imaginary;
}

double ActiveStance::alphadot(double alpha) const {
  return wAt(std::sin(alpha), std::cos(alpha));
}

double ActiveStance::legLength(double alpha) const {
  const double w = alphadot(alpha);
  return g_ / (A_ * w) + c2_ / std::sqrt(w);
}

double ActiveStance::legRate(double alpha) const {
  const double w = alphadot(alpha);
  return -std::cos(alpha) * (g_ / w + A_ * c2_ / (2.0 * std::sqrt(w)));
}

double ActiveStance::legAccel(double alpha) const {
  const double s = std::sin(alpha), c = std::cos(alpha);
  const double w = wAt(s, c);
  const double sw = std::sqrt(w);
  return s * (g_ + 0.5 * A_ * c2_ * sw) + c * c * (g_ * A_ / w + 0.25 * A_ * A_ * c2_ / sw);
}

double ActiveStance::actuator(double alpha) const {
  const double w = alphadot(alpha);
  const double l = legLength(alpha);
  return (legAccel(alpha) + g_ * std::sin(alpha) - l * w * w) / k_ + l - l0_;
}

PolarState ActiveStance::stateAt(double alpha) const {
  return {alpha, legLength(alpha), legRate(alpha), alphadot(alpha)};
}

void ActiveStance::velocityAt(double alpha, double& vx, double& vy) const {
  const double s = std::sin(alpha), c = std::cos(alpha);
  const double w = wAt(s, c);
  const double sw = std::sqrt(w);
  const double l = g_ / (A_ * w) + c2_ / sw;
  const double ldot = -c * (g_ / w + A_ * c2_ / (2.0 * sw));
  vx = -ldot * c + l * w * s;
  vy = ldot * s + l * w * c;
}

double ActiveStance::timeTo(double alpha) const {
  const double h = 0.5 * (alpha - td_.alpha);
  return timeFromHalfAngle(std::sin(h), std::cos(h));
}

double ActiveStance::timeFromHalfAngle(double sh, double ch) const {
  if (sh == 0.0) return 0.0;
  const double den = td_.alphadot * ch + A_ * cos_td_ * sh;
  if (c4sq_ < 0.0) {
    // Imaginary c4 = i b: tanh -> tan, atanh -> atan; atan2 keeps the right quadrant for
    // stances longer than pi/b / 2 (den < 0).
    const double b = std::sqrt(-c4sq_);
    const double num = b * sh;
    if (den > 0.0 && num * num < kSeriesThreshold * den * den) {
      const double z = sh / den, q = c4sq_ * z * z;
      return 2.0 * z * (1.0 + q * (1.0 / 3.0 + q * (1.0 / 5.0 + q / 7.0)));
    }
    return 2.0 * std::atan2(num, den) / b;
  }
  if (den <= 0.0) return kInf;  // alphadot vanishes before alpha
  const double z = sh / den;
  const double q = c4sq_ * z * z;
  if (q < kSeriesThreshold) return 2.0 * z * (1.0 + q * (1.0 / 3.0 + q * (1.0 / 5.0 + q / 7.0)));
  if (q >= 1.0) return kInf;
  const double c4 = std::sqrt(c4sq_);
  return 2.0 * std::atanh(c4 * z) / c4;
}

double ActiveStance::alphaAt(double t) const {
  // Eq (6) rewritten: tan(h) = S w_td / (C - S A cos(alpha_td)), h = (alpha - alpha_td)/2,
  // S = sinh(c4 t/2)/c4, C = cosh(c4 t/2), both entire in c4^2 (sin/cos for imaginary c4).
  const double p = 0.25 * c4sq_ * t * t;
  double S, C;
  if (std::fabs(p) < kSeriesThreshold) {
    S = 0.5 * t * (1.0 + p * (1.0 / 6.0 + p * (1.0 / 120.0 + p / 5040.0)));
    C = 1.0 + p * (0.5 + p * (1.0 / 24.0 + p * (1.0 / 720.0 + p / 40320.0)));
  } else if (c4sq_ > 0.0) {
    const double c4 = std::sqrt(c4sq_);
    S = std::sinh(0.5 * c4 * t) / c4;
    C = std::cosh(0.5 * c4 * t);
  } else {
    const double b = std::sqrt(-c4sq_);
    S = std::sin(0.5 * b * t) / b;
    C = std::cos(0.5 * b * t);
  }
  return td_.alpha + 2.0 * std::atan2(S * td_.alphadot, C - S * A_ * cos_td_);
}

Range ActiveStance::eq8Interval() const {
  // alphadot = A sin(alpha) + c1 > 0. With s* = -c1/A the zero in sin(alpha):
  const double s_star = sin_td_ - td_.alphadot / A_;  // = -c1/A without its cancellation
  if (A_ > 0.0) {  // w grows with sin(alpha): positive for sin(alpha) > s*
    if (s_star <= 0.0) return {0.0, kPi};
    if (s_star >= 1.0) return {kPi / 2, kPi / 2};  // empty
    const double a = std::asin(s_star);
    return {a, kPi - a};
  }
  // A < 0: positive for sin(alpha) < s*; touch-down lies left of pi/2.
  if (s_star >= 1.0) return {0.0, kPi};
  if (s_star <= 0.0) return {0.0, 0.0};  // empty
  return {0.0, std::asin(s_star)};
}

StanceCheck ActiveStance::check(double alpha_to, bool with_actuator) const {
  const double h = 0.5 * (alpha_to - td_.alpha);
  return checkAt(alpha_to, std::sin(alpha_to), std::cos(alpha_to), std::sin(h), std::cos(h),
                 with_actuator);
}

StanceCheck ActiveStance::checkSymmetric(bool with_actuator) const {
  // alpha_to = pi - alpha_td: sin, -cos; h = pi/2 - alpha_td: sin h = cos, cos h = sin.
  return checkAt(kPi - td_.alpha, sin_td_, -cos_td_, cos_td_, sin_td_, with_actuator);
}

StanceCheck ActiveStance::checkAt(double alpha_to, double s_to, double c_to, double sin_h,
                                  double cos_h, bool with_actuator) const {
  StanceCheck out;
  if (!(alpha_to >= std::max(kPi / 2, td_.alpha) && alpha_to < kPi)) {
    out.status = JumpStatus::alpha_to_out_of_range;
    return out;
  }
  // Everything but ldot depends on alpha through s = sin(alpha) only; s sweeps
  // [s_lo, s_hi] over the stance (s_hi = 1 when the stance passes pi/2), and r = sqrt(w)
  // is monotone in s.
  const double s_td = sin_td_;
  const bool passes_top = td_.alpha <= kPi / 2 && alpha_to >= kPi / 2;
  const bool td_is_lo = s_td <= s_to;
  const double s_lo = td_is_lo ? s_td : s_to;
  const double s_hi = passes_top ? 1.0 : std::max(s_td, s_to);
  const double w_to = wAt(s_to, c_to);
  const double w_lo = td_is_lo ? td_.alphadot : w_to;
  const double w_hi = passes_top ? wAt(1.0, 0.0) : (td_is_lo ? w_to : td_.alphadot);
  out.alphadot = {std::min(w_lo, w_hi), std::max(w_lo, w_hi)};
  if (!(out.alphadot.min > 0.0)) {  // eq (8): the closed form leaves its domain
    out.status = JumpStatus::alphadot_vanishes;
    return out;
  }
  const double r_lo = std::sqrt(w_lo), r_hi = std::sqrt(w_hi);  // r at s_lo and s_hi
  const double q_lo = 1.0 / r_lo, q_hi = 1.0 / r_hi;              // their reciprocals
  const double r_min = std::min(r_lo, r_hi), r_max = std::max(r_lo, r_hi);
  const double gA = g_ / A_;

  // l r^2 = g/A + c2 r is linear in r: l > 0 on the stance iff at both ends.
  auto l_of_r = [&](double r, double q) { return (gA + c2_ * r) * q * q; };
  out.l = {kInf, -kInf};
  include(out.l, l_of_r(r_lo, q_lo));
  include(out.l, l_of_r(r_hi, q_hi));
  if (c2_ != 0.0) {
    const double r_crit = -2.0 * gA / c2_;  // dl/dr = 0
    if (r_crit > r_min && r_crit < r_max) include(out.l, l_of_r(r_crit, 1.0 / r_crit));
  }
  if (!(out.l.min > 0.0)) {
    out.status = JumpStatus::leg_length_nonpositive;
    return out;
  }

  // Forward speed. A^2 vx = g c1 + g c4^2/r^2 + (A c2/2)(c4^2/r + r^3); its critical points
  // are the roots of (3 A c2/2) r^5 - (A c2 c4^2/2) r - 2 g c4^2. Evaluated in the s form,
  // which does not cancel to O(A^2).
  const double half_Ac2 = 0.5 * A_ * c2_;
  auto vx_of_s = [&](double s, double r, double q) {
    return (1.0 - s * s) * (g_ * q + half_Ac2) * q + s * (gA + c2_ * r);
  };
  auto s_of_r = [&](double r) {
    return std::clamp(s_td + (r * r - td_.alphadot) / A_, -1.0, 1.0);
  };
  out.vx_min = std::min(vx_of_s(s_lo, r_lo, q_lo), vx_of_s(s_hi, r_hi, q_hi));
  double roots[2];
  int n = detail::sparseQuinticRoots(3.0 * half_Ac2, -half_Ac2 * c4sq_, -2.0 * g_ * c4sq_,
                                     r_min, r_max, roots);
  for (int i = 0; i < n; ++i)
    out.vx_min = std::min(out.vx_min, vx_of_s(s_of_r(roots[i]), roots[i], 1.0 / roots[i]));
  if (!(out.vx_min > 0.0)) {
    out.status = JumpStatus::backward_motion;
    return out;
  }

  // Take-off state, from the trigonometry already at hand.
  const bool to_at_lo = !td_is_lo || s_to == s_td;
  const double r_to = to_at_lo ? r_lo : std::sqrt(w_to);
  const double q_to = to_at_lo ? q_lo : 1.0 / r_to;
  const double l_to = l_of_r(r_to, q_to);
  const double ldot_to = -c_to * (g_ * q_to + half_Ac2) * q_to;
  out.takeoff = {alpha_to, l_to, ldot_to, w_to};
  out.vx_to = -ldot_to * c_to + l_to * w_to * s_to;
  out.vy_to = ldot_to * s_to + l_to * w_to * c_to;
  if (!(out.vy_to > 0.0)) {
    out.status = JumpStatus::takeoff_not_upward;
    return out;
  }
  out.t_stance = timeFromHalfAngle(sin_h, cos_h);
  if (!std::isfinite(out.t_stance)) {  // excluded by the alphadot check; a NaN barrier
    out.status = JumpStatus::alphadot_vanishes;
    return out;
  }

  if (with_actuator) {
    // (k/m) Dl = -(3c2/4) r^3 - (k/m) l0 + c2 (k/m + c4^2/4)/r + (g/A)(k/m + c4^2)/r^2;
    // d/dr * r^3 = -(9c2/4) r^5 - c2 (k/m + c4^2/4) r - 2 (g/A)(k/m + c4^2).
    // The ends of the r range are touch-down or take-off and, when passed, mid-stance.
    const double inv_k = 1.0 / k_;
    const double c_r1 = c2_ * (k_ + 0.25 * c4sq_), c_r2 = gA * (k_ + c4sq_);
    auto act_of_r = [&](double r, double q) {
      return (-0.75 * c2_ * r * r * r - k_ * l0_ + (c_r1 + c_r2 * q) * q) * inv_k;
    };
    out.actuator = {kInf, -kInf};
    include(out.actuator, act_of_r(r_lo, q_lo));
    include(out.actuator, act_of_r(r_hi, q_hi));
    n = detail::sparseQuinticRoots(-2.25 * c2_, -c_r1, -2.0 * c_r2, r_min, r_max, roots);
    for (int i = 0; i < n; ++i) include(out.actuator, act_of_r(roots[i], 1.0 / roots[i]));
    out.actuator_checked = true;
  }
  // A last barrier: overflow (e.g. subnormal or huge inputs) must never pass as ok.
  const double all[] = {out.l.min, out.l.max, out.vx_min, out.takeoff.l, out.takeoff.ldot,
                        out.vx_to, out.vy_to, out.t_stance, out.actuator.min, out.actuator.max};
  if (!std::all_of(std::begin(all), std::end(all), [](double v) { return std::isfinite(v); }))
    out.status = JumpStatus::numerical_failure;
  return out;
}

}  // namespace slipstep::dynamics
