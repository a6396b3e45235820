#include <slipstep/dynamics/apex_map.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <boost/math/tools/roots.hpp>

namespace slipstep::dynamics {
namespace {

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// Marks a jump infeasible; returns false so that callers can `return fail(...)`.
bool fail(Jump& j, JumpStatus s, std::string reason) {
  j.status = s;
  j.reason = std::move(reason);
  return false;
}

// Why a check failed, in words, with the numbers that decided it.
std::string describe(JumpStatus s, const StanceCheck& c, const Jump& j, const SlipParams& p) {
  switch (s) {
    case JumpStatus::alpha_to_out_of_range:
      return fmt("alpha_to = %.6g rad is outside [max(pi/2, alpha_td), pi)", j.alpha_to);
    case JumpStatus::alphadot_vanishes:
      return fmt("alphadot falls to %.6g rad/s before alpha_to = %.6g rad (eq 8): the body "
                 "falls back before take-off", c.alphadot.min, j.alpha_to);
    case JumpStatus::leg_length_nonpositive:
      return fmt("the enforced leg length reaches %.6g m <= 0 during stance", c.l.min);
    case JumpStatus::backward_motion:
      return fmt("forward speed falls to %.6g m/s <= 0 during stance", c.vx_min);
    case JumpStatus::takeoff_not_upward:
      return fmt("vertical speed at take-off (alpha_to = %.6g rad) is not positive", j.alpha_to);
    case JumpStatus::actuator_out_of_bounds:
      return fmt("actuator displacement over the stance spans [%.6g, %.6g] m, outside "
                 "slip.actuator", c.actuator.min, c.actuator.max) +
             fmt(" [%.6g, %.6g] m", p.actuatorBounds().min, p.actuatorBounds().max);
    case JumpStatus::numerical_failure:
      return "the closed form overflowed or lost its precision for this input (extreme "
             "parameters or a touch-down angle too close to pi/2)";
    case JumpStatus::l_to_out_of_bounds:
      return fmt("take-off leg length %.6g m is outside slip.l_to [%.6g, %.6g] m", j.l_to,
                 p.lToBounds().min, p.lToBounds().max);
    case JumpStatus::stance_time_out_of_bounds:
      return fmt("the stance lasts %.6g s, outside slip.t_stance [%.6g, %.6g] s", j.t_stance,
                 p.stanceTimeBounds().min, p.stanceTimeBounds().max);
    default: return std::string(toString(s));
  }
}

// Touch-down and closed-form stance, in place (a Jump is large: no copies on the hot
// path). Returns false, with the status set, on failure.
bool beginJump(const SlipParams& p, const ApexState& apex, double alpha_td, double h, Jump& j) {
  const JumpStatus s = touchDown(p, apex, alpha_td, h, j.touchdown);
  if (s != JumpStatus::invalid_input) {  // never echo a non-finite input back
    j.apex = apex;
    j.alpha_td = alpha_td;
  } else {
    j.touchdown = TouchDown{};  // may hold the overflow that made the input invalid
  }
  if (s != JumpStatus::ok) {
    std::string why;
    if (s == JumpStatus::invalid_input)
      why = "apex, alpha_td and foothold height must be finite and apex vx > 0";
    else if (s == JumpStatus::alpha_td_out_of_range)
      why = (alpha_td > 0.0 && alpha_td < std::numbers::pi / 2)
                ? fmt("alpha_td = %.6g rad is outside slip.alpha_td [%.6g, %.6g] rad", alpha_td,
                      p.alphaTdBounds().min, p.alphaTdBounds().max)
                : fmt("alpha_td = %.6g rad is outside (0, pi/2) rad", alpha_td);
    else
      why = fmt("apex height %.6g m above the foothold is below l0 sin(alpha_td) = %.6g m",
                apex.y - h, p.l0() * std::sin(alpha_td));
    return fail(j, s, std::move(why));
  }
  j.t_descent = j.touchdown.t_descent;
  const PolarState& td = j.touchdown.polar;
  if (!(td.alphadot > 0.0))
    return fail(j, JumpStatus::no_stance,
                fmt("alphadot at touch-down is %.6g rad/s <= 0: the body does not vault over "
                    "the foot", td.alphadot));
  j.stance.emplace(p.g(), p.kOverM(), p.l0(), td, j.touchdown.sin_alpha, j.touchdown.cos_alpha);
  if (ActiveStance::isDegenerate(j.stance->A(), td.alphadot)) {
    j.stance.reset();
    return fail(j, JumpStatus::degenerate,
                "A is numerically zero for this touch-down: the closed form is singular; "
                "perturb alpha_td");
  }
  return true;
}

// Take-off, ascent and next apex from a stance check at alpha_to (kSymmetric: pi - alpha_td).
constexpr double kSymmetric = -1.0;
void finishJump(const SlipParams& p, Jump& j, double alpha_to, const JumpOptions& opt) {
  const ActiveStance& st = *j.stance;
  const bool symmetric = alpha_to == kSymmetric;
  j.alpha_to = symmetric ? std::numbers::pi - j.alpha_td : alpha_to;
  const StanceCheck c = symmetric ? st.checkSymmetric(opt.check_actuator)
                                  : st.check(alpha_to, opt.check_actuator);
  if (c.status != JumpStatus::ok) {
    fail(j, c.status, describe(c.status, c, j, p));
    return;
  }
  j.l_to = c.takeoff.l;
  // Position from the leg: body = foot + l (-cos a, sin a); for the symmetric gait the
  // mirror of the touch-down position, exactly.
  const double dx = symmetric ? j.touchdown.foothold.x - j.touchdown.state.x
                              : -j.l_to * std::cos(j.alpha_to);
  const double dy = symmetric ? j.touchdown.state.y - j.touchdown.foothold.y
                              : j.l_to * std::sin(j.alpha_to);
  j.takeoff = {j.touchdown.foothold.x + dx, j.touchdown.foothold.y + dy, c.vx_to, c.vy_to};
  j.t_stance = c.t_stance;
  j.t_ascent = j.takeoff.vy / p.g();
  j.next_apex = {j.takeoff.x + j.takeoff.vx * j.t_ascent,
                 j.takeoff.y + 0.5 * j.takeoff.vy * j.t_ascent, j.takeoff.vx};
  j.actuator = c.actuator;
  j.actuator_checked = c.actuator_checked;
  const double out[] = {j.takeoff.x, j.takeoff.y, j.t_ascent, j.next_apex.x, j.next_apex.y};
  if (!std::all_of(std::begin(out), std::end(out), [](double v) { return std::isfinite(v); })) {
    fail(j, JumpStatus::numerical_failure, describe(JumpStatus::numerical_failure, c, j, p));
    return;
  }
  // The take-off length is eq (5) evaluated at alpha_to, so a step that leaves at a bound (the
  // symmetric gait's l0, a variable gait's l0 * f) and is re-solved from its stored alpha_to lands
  // an ulp or two off it: within 1e-12 m of a bound counts inside (a plan read back from its file
  // was refused for l_to = 1 + 2.2e-16 m against a 1 m bound).
  constexpr double kLegRounding = 1e-12;  // m
  const Bounds& lb = p.lToBounds();
  if (!(j.l_to >= lb.min - kLegRounding && j.l_to <= lb.max + kLegRounding)) {
    fail(j, JumpStatus::l_to_out_of_bounds, describe(JumpStatus::l_to_out_of_bounds, c, j, p));
    return;
  }
  if (!p.stanceTimeBounds().contains(j.t_stance)) {
    fail(j, JumpStatus::stance_time_out_of_bounds, describe(JumpStatus::stance_time_out_of_bounds, c, j, p));
    return;
  }
  if (c.actuator_checked && !(p.actuatorBounds().contains(c.actuator.min) &&
                              p.actuatorBounds().contains(c.actuator.max)))
    fail(j, JumpStatus::actuator_out_of_bounds,
         describe(JumpStatus::actuator_out_of_bounds, c, j, p));
}

}  // namespace

JumpStatus touchDown(const SlipParams& p, const ApexState& apex, double alpha_td, double h,
                     TouchDown& out) {
  if (!(std::isfinite(apex.x) && std::isfinite(apex.y) && std::isfinite(apex.vx) &&
        std::isfinite(alpha_td) && std::isfinite(h) && apex.vx > 0.0))
    return JumpStatus::invalid_input;
  if (!(alpha_td > 0.0 && alpha_td < std::numbers::pi / 2 && p.alphaTdBounds().contains(alpha_td)))
    return JumpStatus::alpha_td_out_of_range;
  const double l0 = p.l0();
  const double sa = std::sin(alpha_td), ca = std::cos(alpha_td);  // fused into sincos by -O2
  const double drop = apex.y - h - l0 * sa;
  if (!(drop >= 0.0)) return JumpStatus::apex_too_low;
  const double td = std::sqrt(2.0 * drop / p.g());
  out.alpha = alpha_td;
  out.sin_alpha = sa;
  out.cos_alpha = ca;
  out.t_descent = td;
  out.state = {apex.x + apex.vx * td, h + l0 * sa, apex.vx, -p.g() * td};
  out.foothold = {out.state.x + l0 * ca, h};
  // Leg coordinates: body - foot = l (-cos a, sin a).
  out.polar.alpha = alpha_td;
  out.polar.l = l0;
  out.polar.ldot = -out.state.vx * ca + out.state.vy * sa;
  out.polar.alphadot = (out.state.vx * sa + out.state.vy * ca) / l0;
  // Finite inputs can still overflow here (|h| ~ 1e308, vx * t_descent huge).
  if (!(std::isfinite(out.foothold.x) && std::isfinite(out.state.vy) &&
        std::isfinite(out.polar.ldot) && std::isfinite(out.polar.alphadot)))
    return JumpStatus::invalid_input;
  return JumpStatus::ok;
}

Jump symmetricJump(const SlipParams& p, const ApexState& apex, double alpha_td, double h,
                   const JumpOptions& opt) {
  Jump j;
  if (beginJump(p, apex, alpha_td, h, j)) finishJump(p, j, kSymmetric, opt);
  return j;
}

Jump jumpWithAlphaTo(const SlipParams& p, const ApexState& apex, double alpha_td, double h,
                     double alpha_to, const JumpOptions& opt) {
  Jump j;
  if (!std::isfinite(alpha_to)) {
    fail(j, JumpStatus::invalid_input, "alpha_to must be finite");
    return j;
  }
  if (beginJump(p, apex, alpha_td, h, j)) finishJump(p, j, alpha_to, opt);
  return j;
}

Jump jumpWithLegLengthTo(const SlipParams& p, const ApexState& apex, double alpha_td, double h,
                         double l_to, const JumpOptions& opt) {
  Jump j;
  if (!beginJump(p, apex, alpha_td, h, j)) return j;
  if (!(std::isfinite(l_to) && l_to > 0.0)) {
    fail(j, JumpStatus::invalid_input, "l_to must be a finite length > 0");
    return j;
  }
  if (!p.lToBounds().contains(l_to)) {
    j.l_to = l_to;
    fail(j, JumpStatus::l_to_out_of_bounds,
         fmt("l_to = %.6g m is outside slip.l_to [%.6g, %.6g] m", l_to, p.lToBounds().min,
             p.lToBounds().max));
    return j;
  }
  const ActiveStance& st = *j.stance;
  // l = (g/A + c2 r)/r^2 with r = sqrt(alphadot): l_to r^2 - c2 r - g/A = 0.
  const double a = l_to, b = -st.c2(), c = -p.g() / st.A();
  const double disc = b * b - 4.0 * a * c;
  double alphas[2];
  int n = 0;
  if (disc >= 0.0) {
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    const double rs[2] = {q / a, q != 0.0 ? c / q : -1.0};
    for (double r : rs) {
      if (!(r > 0.0)) continue;
      // sin(alpha_to) = s_td + (r^2 - w_td)/A: no cancellation in c1 near alpha_td = pi/2.
      const double s = j.touchdown.sin_alpha + (r * r - j.touchdown.polar.alphadot) / st.A();
      if (!(s > 0.0 && s <= 1.0 + 1e-12)) continue;
      const double alpha = std::numbers::pi - std::asin(std::min(s, 1.0));  // the ascending half
      if (alpha >= j.alpha_td && alpha < std::numbers::pi) alphas[n++] = alpha;
    }
  }
  if (n == 0) {
    fail(j, JumpStatus::l_to_unreachable,
         fmt("no take-off angle in [pi/2, pi) gives leg length %.6g m on this stance "
             "(leg length at mid-stance is %.6g m)", l_to, st.legLength(std::numbers::pi / 2)));
    return j;
  }
  if (n == 2 && alphas[1] < alphas[0]) std::swap(alphas[0], alphas[1]);
  // The earliest feasible crossing of l_to is the one a controller would use; the later
  // one is tried only when the earlier fails.
  // The take-off must really be at the requested length (it is not, to rounding, only when
  // the closed form has lost precision, e.g. alpha_td within ~1e-8 of pi/2).
  auto finish = [&](Jump& jj, double alpha) {
    finishJump(p, jj, alpha, opt);
    if (jj.ok() && !(std::fabs(jj.l_to - l_to) <= 1e-9 * l_to))
      fail(jj, JumpStatus::numerical_failure,
           fmt("take-off leg length %.12g m misses the requested %.12g m: the closed form "
               "lost precision", jj.l_to, l_to));
  };
  if (n == 1) {
    finish(j, alphas[0]);
    return j;
  }
  Jump later = j;
  finish(j, alphas[0]);
  if (j.ok()) return j;
  finish(later, alphas[1]);
  return later.ok() ? later : j;
}

double apexToFootholdDistance(const SlipParams& p, const ApexState& apex, double alpha_td,
                              double h) {
  const double drop = apex.y - h - p.l0() * std::sin(alpha_td);
  if (!(drop >= 0.0)) return -1.0;
  return apex.vx * std::sqrt(2.0 * drop / p.g()) + p.l0() * std::cos(alpha_td);
}

TouchdownWindow touchdownWindow(const SlipParams& p, const ApexState& apex, double h,
                                const WindowOptions& opt) {
  TouchdownWindow win;
  const double tiny = 1e-9;
  const double lo = std::max(p.alphaTdBounds().min, tiny);
  const double hi = std::min(p.alphaTdBounds().max, std::numbers::pi / 2 - tiny);
  if (!(lo <= hi)) return win;
  auto feasible = [&](double a) { return symmetricJump(p, apex, a, h, opt.jump).ok(); };
  // Bisect between a feasible and an infeasible angle down to the tolerance.
  auto refine = [&](double in, double out) {
    for (int it = 0; it < 200 && std::fabs(out - in) > opt.tolerance; ++it) {
      const double mid = 0.5 * (in + out);
      (feasible(mid) ? in : out) = mid;
    }
    return in;
  };
  const int n = std::max(opt.samples, 2);
  double prev_a = lo;
  bool prev_ok = feasible(lo);
  double start = lo;
  for (int i = 1; i < n; ++i) {
    const double a = (i == n - 1) ? hi : lo + (hi - lo) * i / (n - 1);
    const bool ok = feasible(a);
    if (ok && !prev_ok) start = refine(a, prev_a);
    if (!ok && prev_ok) win.intervals.push_back({start, refine(prev_a, a)});
    prev_a = a;
    prev_ok = ok;
  }
  if (prev_ok) win.intervals.push_back({start, hi});
  if (win.intervals.empty()) return win;
  win.alpha_min = win.intervals.front().min;
  win.alpha_max = win.intervals.back().max;
  win.m = apexToFootholdDistance(p, apex, win.alpha_max, h);
  win.M = apexToFootholdDistance(p, apex, win.alpha_min, h);
  return win;
}

std::optional<double> alphaTdForFoothold(const SlipParams& p, const ApexState& apex, double h,
                                         double foothold_x) {
  if (!(std::isfinite(apex.x) && std::isfinite(apex.y) && std::isfinite(apex.vx) &&
        std::isfinite(h) && std::isfinite(foothold_x) && apex.vx > 0.0))
    return std::nullopt;
  const double height = apex.y - h;
  if (!(height > 0.0) || !std::isfinite(height)) return std::nullopt;
  double lo = std::max(p.alphaTdBounds().min, 0.0);
  double hi = std::min(p.alphaTdBounds().max, std::numbers::pi / 2);
  if (height < p.l0()) hi = std::min(hi, std::asin(height / p.l0()));
  if (!(lo < hi)) return std::nullopt;
  const double target = foothold_x - apex.x;
  // d(alpha) is strictly decreasing on (0, pi/2): d' = -l0 (vx cos a / (g t_d) + sin a) < 0.
  // The drop is clamped at 0 so that rounding at the upper end (where the apex is exactly
  // l0 sin(hi) above the ground) cannot fake a sign change.
  auto d = [&](double a) {
    const double drop = std::max(apex.y - h - p.l0() * std::sin(a), 0.0);
    return apex.vx * std::sqrt(2.0 * drop / p.g()) + p.l0() * std::cos(a);
  };
  auto f = [&](double a) { return d(a) - target; };
  const double f_lo = f(lo), f_hi = f(hi);
  if (!(f_lo >= 0.0 && f_hi <= 0.0)) return std::nullopt;
  double a;
  if (f_lo == 0.0) {
    a = lo;
  } else if (f_hi == 0.0) {
    a = hi;
  } else {
    // Newton from the regula-falsi point (safeguarded by the bracket in Boost's iteration):
    // d is smooth and monotone, so it converges in a few steps, about half the function
    // evaluations of the bracketing solver. d'(a) = -l0 (vx cos a / (g t) + sin a) with the
    // fall time t; where t vanishes (the top of the bracket) d' is unbounded and Newton may
    // stall, and the bracketing solver below takes over.
    auto fd = [&](double x) {
      const double s = std::sin(x), c = std::cos(x);
      const double drop = std::max(apex.y - h - p.l0() * s, 0.0);
      const double t = std::sqrt(2.0 * drop / p.g());
      const double value = apex.vx * t + p.l0() * c - target;
      const double slope = t > 0.0 ? -p.l0() * (apex.vx * c / (p.g() * t) + s) : -1e300;
      return std::make_pair(value, slope);
    };
    const double guess = lo + (hi - lo) * f_lo / (f_lo - f_hi);
    std::uintmax_t iters = 40;
    a = boost::math::tools::newton_raphson_iterate(fd, guess, lo, hi, 50, iters);
    if (!(a > 0.0 && a < std::numbers::pi / 2) || !(std::fabs(d(a) - target) <= 1e-12 * (1.0 + std::fabs(target)))) {
      iters = 200;
      const auto r = boost::math::tools::toms748_solve(
          f, lo, hi, f_lo, f_hi, boost::math::tools::eps_tolerance<double>(52), iters);
      a = 0.5 * (r.first + r.second);
    }
  }
  // The answer must be a touch-down angle that really lands there.
  if (!(a > 0.0 && a < std::numbers::pi / 2) || !(std::fabs(d(a) - target) <= 1e-9 * (1.0 + std::fabs(target))))
    return std::nullopt;
  return a;
}

}  // namespace slipstep::dynamics
