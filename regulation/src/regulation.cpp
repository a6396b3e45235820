#include <slipstep/regulation/regulation.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include <boost/math/tools/roots.hpp>

namespace slipstep::regulation {
namespace {

using dynamics::ActiveStance;
using dynamics::JumpStatus;
using dynamics::SlipParams;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[320];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// ---- polynomials (ascending coefficients) ----------------------------------------------

double horner(const std::vector<double>& c, double x) {
  double v = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) v = v * x + *it;
  return v;
}

std::vector<double> trimmed(std::vector<double> c) {
  while (!c.empty() && c.back() == 0.0) c.pop_back();
  return c;
}

std::vector<double> derivative(const std::vector<double>& c) {
  std::vector<double> d;
  for (std::size_t k = 1; k < c.size(); ++k) d.push_back(static_cast<double>(k) * c[k]);
  return d;
}

// Root of a continuous f on [a, b] with f(a), f(b) of opposite signs (or zero), TOMS 748.
template <class F>
double bracketedRoot(F f, double a, double b, double fa, double fb) {
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  std::uintmax_t iters = 200;
  const auto r = boost::math::tools::toms748_solve(
      f, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(53), iters);
  // Of the final bracket, the end with the smaller residual.
  return std::fabs(f(r.first)) <= std::fabs(f(r.second)) ? r.first : r.second;
}

// All real roots of a polynomial in [lo, hi], ascending: the roots of its derivative split
// [lo, hi] into monotone pieces, each holding at most one root (recursion on the degree).
std::vector<double> realRootsIn(const std::vector<double>& coeffs, double lo, double hi) {
  const std::vector<double> c = trimmed(coeffs);
  std::vector<double> out;
  if (c.size() < 2 || !(lo < hi)) return out;
  std::vector<double> pts{lo};
  for (double x : realRootsIn(derivative(c), lo, hi)) pts.push_back(x);
  pts.push_back(hi);
  auto f = [&](double x) { return horner(c, x); };
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double a = pts[i], b = pts[i + 1];
    const double fa = f(a), fb = f(b);
    if (fa == 0.0) {
      if (out.empty() || out.back() != a) out.push_back(a);
      continue;
    }
    if (fb == 0.0 || (fa < 0.0) != (fb < 0.0)) {
      const double r = bracketedRoot(f, a, b, fa, fb);
      if (out.empty() || out.back() != r) out.push_back(r);
    }
  }
  return out;
}

// ---- one stance --------------------------------------------------------------------------

bool lToOk(const dynamics::SlipParams& p, double l) { return p.lToBounds().contains(l); }

// Every condition of a feasible take-off at alpha: the stance check (eq 8, l > 0, vx > 0,
// vy_to > 0, actuator when bounded) and slip.l_to.
bool feasibleAt(const dynamics::SlipParams& p, const dynamics::ActiveStance& st, double alpha) {
  const bool act = p.actuatorBounds().isBounded();
  const dynamics::StanceCheck c = st.check(alpha, act);
  if (c.status != dynamics::JumpStatus::ok) return false;
  if (!lToOk(p, c.takeoff.l)) return false;
  if (act && !(p.actuatorBounds().contains(c.actuator.min) &&
               p.actuatorBounds().contains(c.actuator.max)))
    return false;
  return std::isfinite(c.vx_to) && std::isfinite(c.vy_to);
}

// The conditions that, once broken, stay broken as alpha_to grows (the stance range only
// widens): eq 8, l > 0 and vx > 0 over the stance, the actuator range. Meaningful where
// vy_to > 0 (otherwise the check stops before the actuator).
bool prefixOk(const dynamics::SlipParams& p, const dynamics::ActiveStance& st, double alpha) {
  const bool act = p.actuatorBounds().isBounded();
  const dynamics::StanceCheck c = st.check(alpha, act);
  switch (c.status) {
    case dynamics::JumpStatus::ok: break;
    case dynamics::JumpStatus::takeoff_not_upward: return true;
    default: return false;
  }
  if (act && !(p.actuatorBounds().contains(c.actuator.min) &&
               p.actuatorBounds().contains(c.actuator.max)))
    return false;
  return true;
}

// Value as P0(z) / (K z^m): the polynomial with target 0 and the power m.
int valuePower(RegulationTarget kind) { return kind == RegulationTarget::speed ? 2 : 4; }

struct Piece {
  double a0, a1;  // feasible, closed (ends nudged inside where the limit is open)
  double v0, v1;  // values there (monotone in between)
  std::string lim0, lim1;
};

std::vector<Piece> feasiblePieces(const dynamics::SlipParams& p, const dynamics::ActiveStance& st,
                                  RegulationTarget kind) {
  const double g = p.g();
  const double A = st.A(), c1 = st.c1(), c2 = st.c2();
  const double a_lo = std::max(kPi / 2, st.touchdown().alpha);
  const dynamics::Range e8 = st.eq8Interval();
  // Largest angle below pi (and inside eq 8's interval).
  double a_hi = std::min(std::nextafter(kPi, 0.0), e8.max);
  std::vector<Piece> pieces;
  if (!(a_hi > a_lo) || !(st.alphadot(a_lo) > 0.0)) return pieces;
  if (!(st.alphadot(a_hi) > 0.0)) {  // eq 8's end, from the inside
    double in = a_lo, out = a_hi;
    for (int i = 0; i < 200 && out - in > 1e-15; ++i) {
      const double mid = 0.5 * (in + out);
      (st.alphadot(mid) > 0.0 ? in : out) = mid;
    }
    a_hi = in;
  }
  // Breakpoints, as z roots mapped to angles.
  const double z_a = std::sqrt(st.alphadot(a_lo)), z_b = std::sqrt(st.alphadot(a_hi));
  const double z_lo = std::min(z_a, z_b), z_hi = std::max(z_a, z_b);
  std::vector<std::pair<double, std::string>> bps{{a_lo, a_lo == kPi / 2 ? "vy_to > 0 (alpha_to -> pi/2)" : "alpha_td"},
                                                  {a_hi, a_hi < e8.max ? "alpha_to < pi" : "eq 8"}};
  if (a_hi < e8.max && a_hi < std::nextafter(kPi, 0.0)) bps.back().second = "eq 8";
  auto addZ = [&](const std::vector<double>& poly, const std::string& why) {
    for (double z : realRootsIn(poly, z_lo, z_hi)) {
      const double a = alphaToFromZ(st, z);
      if (std::isfinite(a) && a > a_lo && a < a_hi) bps.emplace_back(a, why);
    }
  };
  // l = L: L z^2 - c2 z - g/A = 0.
  const dynamics::Bounds& lb = p.lToBounds();
  if (std::isfinite(lb.max)) addZ({-g / A, -c2, lb.max}, "l_to.max");
  if (std::isfinite(lb.min)) addZ({-g / A, -c2, lb.min}, "l_to.min");
  // vy_to = 0 (besides cos = 0): A c2 z^3 + A c1 c2 z + 2 g c1 = 0.
  addZ({2 * g * c1, A * c1 * c2, 0.0, A * c2}, "vy_to > 0");
  // Extrema of the value: z P0'(z) - m P0(z) = 0.
  {
    const std::vector<double> P0 = regulationPolynomial(g, A, c1, c2, kind, 0.0);
    const std::vector<double> dP = derivative(P0);
    std::vector<double> crit(P0.size() + 1, 0.0);
    const int m = valuePower(kind);
    for (std::size_t k = 0; k < dP.size(); ++k) crit[k + 1] += dP[k];
    for (std::size_t k = 0; k < P0.size(); ++k) crit[k] -= m * P0[k];
    addZ(crit, "interior extremum");
  }
  std::sort(bps.begin(), bps.end());
  auto value = [&](double a) { return regulatedValue(st, g, kind, a); };
  // Largest prefix-feasible angle in [in, out] given prefixOk(in) and !prefixOk(out).
  auto prefixEnd = [&](double in, double out) {
    for (int i = 0; i < 200 && out - in > 1e-14; ++i) {
      const double mid = 0.5 * (in + out);
      (prefixOk(p, st, mid) ? in : out) = mid;
    }
    return in;
  };
  // Move an end inwards until the take-off is feasible (open limits, rounding at l = L).
  auto nudge = [&](double a, double toward) -> std::optional<double> {
    if (feasibleAt(p, st, a)) return a;
    const double span = toward - a;
    for (double f = 1e-15; f <= 1e-3; f *= 4.0) {
      const double b = a + f * std::max(std::fabs(span), 1e-3) * (span > 0 ? 1.0 : -1.0);
      if ((span > 0 && b >= toward) || (span < 0 && b <= toward)) break;
      if (feasibleAt(p, st, b)) return b;
    }
    return std::nullopt;
  };
  for (std::size_t i = 0; i + 1 < bps.size(); ++i) {
    double lo = bps[i].first, hi = bps[i + 1].first;
    std::string lim_lo = bps[i].second, lim_hi = bps[i + 1].second;
    if (!(hi > lo)) continue;
    const double mid = 0.5 * (lo + hi);
    // The explicit conditions are constant between breakpoints: test them at the middle.
    {
      double vx, vy;
      st.velocityAt(mid, vx, vy);
      if (!(vy > 0.0) || !lToOk(p, st.legLength(mid))) continue;
    }
    if (!prefixOk(p, st, mid)) {
      const double lo_in = lo + 1e-9 * (hi - lo);
      if (!prefixOk(p, st, lo_in)) continue;
      hi = prefixEnd(lo_in, mid);
      lim_hi = p.actuatorBounds().isBounded() ? "actuator or stance (eq 8, l > 0, vx > 0)"
                                              : "stance (eq 8, l > 0, vx > 0)";
    } else {
      const double hi_in = hi - 1e-12 * (hi - lo);
      if (!prefixOk(p, st, hi_in)) {
        hi = prefixEnd(mid, hi_in);
        lim_hi = p.actuatorBounds().isBounded() ? "actuator or stance (eq 8, l > 0, vx > 0)"
                                                : "stance (eq 8, l > 0, vx > 0)";
      }
    }
    const auto a0 = nudge(lo, mid), a1 = nudge(hi, mid);
    if (!a0 || !a1 || !(*a1 >= *a0)) continue;
    // Adjacent pieces (split only at an extremum) are merged into one angle interval by
    // reachableRange.
    pieces.push_back({*a0, *a1, value(*a0), value(*a1), lim_lo, lim_hi});
  }
  return pieces;
}

}  // namespace

std::string_view toString(RegulationTarget t) {
  return t == RegulationTarget::speed ? "speed" : "height";
}

std::optional<RegulationTarget> regulationTargetFromString(std::string_view s) {
  if (s == "speed") return RegulationTarget::speed;
  if (s == "height") return RegulationTarget::height;
  return std::nullopt;
}

double takeoffSpeed(const dynamics::ActiveStance& st, double alpha_to) {
  double vx, vy;
  st.velocityAt(alpha_to, vx, vy);
  return vx;
}

double apexHeightAboveFoothold(const dynamics::ActiveStance& st, double g, double alpha_to) {
  double vx, vy;
  st.velocityAt(alpha_to, vx, vy);
  return st.legLength(alpha_to) * std::sin(alpha_to) + vy * vy / (2.0 * g);
}

double regulatedValue(const dynamics::ActiveStance& st, double g, RegulationTarget kind, double alpha_to) {
  return kind == RegulationTarget::speed ? takeoffSpeed(st, alpha_to)
                                         : apexHeightAboveFoothold(st, g, alpha_to);
}

std::vector<double> regulationPolynomial(double g, double A, double c1, double c2,
                                         RegulationTarget kind, double target) {
  const double c4sq = A * A - c1 * c1;
  if (kind == RegulationTarget::speed) {
    // 2 A^2 z^2 (vx(z) - vx_d); scripts/derivations/regulation_polynomials.py.
    return {2 * g * c4sq, A * c2 * c4sq, 2 * (c1 * g - A * A * target), 0.0, 0.0, A * c2};
  }
  // 8 g A^4 z^4 (dy(z) - dy_d).
  const double A2 = A * A, A3 = A2 * A, A4 = A2 * A2, c12 = c1 * c1, c22 = c2 * c2, g2 = g * g;
  return {4 * g2 * c12 * c4sq,
          4 * A * c12 * c2 * g * c4sq,
          A2 * c12 * c22 * c4sq - 8 * c1 * g2 * c4sq,
          -4 * A * c1 * c2 * g * c4sq,
          2 * A4 * c1 * c22 - 8 * A4 * target * g + 8 * A2 * g2 - 4 * c12 * g2,
          8 * A3 * c2 * g + 4 * A * c12 * c2 * g,
          A4 * c22 + 2 * A2 * c12 * c22,
          -4 * A * c1 * c2 * g,
          0.0,
          0.0,
          -A2 * c22};
}

double alphaToFromZ(const dynamics::ActiveStance& st, double z) {
  // sin(alpha) = s_td + (z^2 - w_td)/A: no cancellation in c1.
  const double s_td = std::sin(st.touchdown().alpha);
  const double s = s_td + (z * z - st.touchdown().alphadot) / st.A();
  if (!(s >= 0.0 && s <= 1.0 + 1e-12)) return kNaN;
  return kPi - std::asin(std::min(s, 1.0));
}

ReachableRange reachableRange(const dynamics::SlipParams& p, const dynamics::ActiveStance& st,
                              RegulationTarget kind) {
  ReachableRange r;
  const std::vector<Piece> pieces = feasiblePieces(p, st, kind);
  if (pieces.empty()) return r;
  r.empty = false;
  r.min = kInf;
  r.max = -kInf;
  for (const Piece& pc : pieces) {
    if (!r.alpha_to.empty() && pc.a0 <= r.alpha_to.back().max + 1e-12)
      r.alpha_to.back().max = pc.a1;
    else
      r.alpha_to.push_back({pc.a0, pc.a1});
    const std::pair<double, double> ends[2] = {{pc.a0, pc.v0}, {pc.a1, pc.v1}};
    for (int e = 0; e < 2; ++e) {
      const auto [a, v] = ends[e];
      const std::string& lim = e == 0 ? pc.lim0 : pc.lim1;
      if (v < r.min) { r.min = v; r.alpha_to_at_min = a; r.min_limited_by = lim; }
      if (v > r.max) { r.max = v; r.alpha_to_at_max = a; r.max_limited_by = lim; }
    }
  }
  r.l_to_at_min = st.legLength(r.alpha_to_at_min);
  r.l_to_at_max = st.legLength(r.alpha_to_at_max);
  // Gaps: the union of the piece images is not one interval.
  std::vector<dynamics::Range> imgs;
  for (const Piece& pc : pieces) imgs.push_back({std::min(pc.v0, pc.v1), std::max(pc.v0, pc.v1)});
  std::sort(imgs.begin(), imgs.end(), [](auto& a, auto& b) { return a.min < b.min; });
  double reach = imgs.front().max;
  for (const auto& im : imgs) {
    if (im.min > reach + 1e-12 * (1.0 + std::fabs(reach))) r.has_gaps = true;
    reach = std::max(reach, im.max);
  }
  return r;
}

TakeoffChoice chooseTakeoff(const dynamics::SlipParams& p, const dynamics::ActiveStance& st, RegulationTarget kind,
                            double target) {
  if (!std::isfinite(target)) throw std::invalid_argument("target: must be finite");
  TakeoffChoice out;
  out.target = target;
  const std::vector<Piece> pieces = feasiblePieces(p, st, kind);
  out.range = reachableRange(p, st, kind);
  if (pieces.empty()) return out;
  const double g = p.g();
  auto f = [&](double a) { return regulatedValue(st, g, kind, a) - target; };
  double best_d = kInf, best_a = 0.0;
  for (const Piece& pc : pieces) {
    const double f0 = pc.v0 - target, f1 = pc.v1 - target;
    if (f0 == 0.0 || f1 == 0.0 || (f0 < 0.0) != (f1 < 0.0)) {
      double a = bracketedRoot(f, pc.a0, pc.a1, f0, f1);
      if (!feasibleAt(p, st, a)) a = std::fabs(f0) <= std::fabs(f1) ? pc.a0 : pc.a1;
      best_a = a;
      best_d = std::fabs(f(a));
      out.reachable = true;
      break;  // the earliest take-off that reaches the target
    }
    if (std::fabs(f0) < best_d) { best_d = std::fabs(f0); best_a = pc.a0; }
    if (std::fabs(f1) < best_d) { best_d = std::fabs(f1); best_a = pc.a1; }
  }
  out.found = true;
  out.alpha_to = best_a;
  out.l_to = st.legLength(best_a);
  out.value = regulatedValue(st, g, kind, best_a);
  return out;
}

BlindContact blindContact(const terrain::Clearance& ground, const dynamics::SlipParams& p,
                          const dynamics::ApexState& apex, double alpha_td,
                          double max_distance) {
  BlindContact out;
  const double l0 = p.l0();
  const terrain::Point foot{apex.x + l0 * std::cos(alpha_td), apex.y - l0 * std::sin(alpha_td)};
  if (!(foot.y > ground.groundHeight(foot.x))) {
    out.status = ContactStatus::foot_below_ground;
    out.foothold = {foot.x, foot.y};
    return out;
  }
  const auto c = ground.firstGroundContact(foot, apex.vx, 0.0, foot.x + max_distance, p.g());
  if (!c) {
    out.status = ContactStatus::no_contact;
    return out;
  }
  out.status = ContactStatus::ok;
  out.foothold = {c->x, c->y};
  out.t_descent = (c->x - foot.x) / apex.vx;
  out.on_riser = c->y < ground.groundHeight(c->x) - 1e-12 * (1.0 + std::fabs(c->y));
  return out;
}

std::string_view toString(ExperimentFailure f) {
  switch (f) {
    case ExperimentFailure::none: return "none";
    case ExperimentFailure::foot_below_ground: return "foot_below_ground";
    case ExperimentFailure::no_contact: return "no_contact";
    case ExperimentFailure::jump_infeasible: return "jump_infeasible";
    case ExperimentFailure::no_feasible_takeoff: return "no_feasible_takeoff";
    case ExperimentFailure::body_hits_ground: return "body_hits_ground";
    case ExperimentFailure::leg_hits_ground: return "leg_hits_ground";
    case ExperimentFailure::cancelled: return "cancelled";
  }
  return "unknown";
}

std::string_view toString(ExperimentStatus s) {
  return s == ExperimentStatus::completed ? "completed" : "failed";
}

dynamics::SlipSpec paperRegulationSlip() {
  dynamics::SlipSpec s;
  s.k_over_m = 100.0;
  s.l_k0 = 0.5;
  s.l_act0 = 0.5;
  const double l0 = s.l_k0 + s.l_act0;
  s.l_to = {0.8 * l0, 1.2 * l0};
  return s;
}

namespace {

void validate(const ExperimentSpec& s) {
  auto bad = [](const std::string& field, const std::string& rule) {
    throw std::invalid_argument(field + ": " + rule);
  };
  if (!std::isfinite(s.start.x)) bad("start.x", fmt("must be finite, got %g", s.start.x));
  if (!std::isfinite(s.start.y)) bad("start.y", fmt("must be finite, got %g", s.start.y));
  if (!(std::isfinite(s.start.vx) && s.start.vx > 0.0))
    bad("start.vx", fmt("must be finite and > 0, got %g", s.start.vx));
  if (!(s.alpha_td > 0.0 && s.alpha_td < kPi / 2))
    bad("alpha_td", fmt("must be in (0, pi/2) rad, got %g", s.alpha_td));
  if (!(std::isfinite(s.target) && s.target > 0.0))
    bad("target", fmt("must be finite and > 0, got %g", s.target));
  if (!(s.steps >= 1 && s.steps <= kMaxExperimentSteps))
    bad("steps", fmt("must be in [1, %g], got %g", kMaxExperimentSteps, s.steps));
  if (!(std::isfinite(s.tolerance) && s.tolerance > 0.0))
    bad("tolerance", fmt("must be finite and > 0, got %g", s.tolerance));
  if (!(s.stance_samples >= 2 && s.stance_samples <= 100000))
    bad("stance_samples", fmt("must be in [2, 100000], got %g", s.stance_samples));
  if (!(std::isfinite(s.max_contact_distance) && s.max_contact_distance > 0.0))
    bad("max_contact_distance", fmt("must be finite and > 0, got %g", s.max_contact_distance));
  if (s.initial_sensed_ground && !std::isfinite(*s.initial_sensed_ground))
    bad("initial_sensed_ground", "must be finite");
}

}  // namespace

ExperimentResult runExperiment(const dynamics::SlipParams& p, const terrain::Clearance& ground,
                               const ExperimentSpec& spec) {
  validate(spec);
  ExperimentResult res;
  const double g = p.g();
  dynamics::ApexState apex = spec.start;
  double sensed = spec.initial_sensed_ground ? *spec.initial_sensed_ground
                                             : ground.groundHeight(spec.start.x);
  auto stop = [&](ExperimentStep&& st, ExperimentFailure f, std::string msg) {
    res.status = ExperimentStatus::failed;
    res.failure = f;
    res.message = fmt("step %g: ", st.index) + msg;
    res.failed_step = std::move(st);
  };
  auto run = [&]() {
  for (int i = 0; i < spec.steps; ++i) {
    ExperimentStep step;
    step.index = i;
    if (spec.stop.cancelled()) {  // before the step: there is no failed step to report
      res.status = ExperimentStatus::failed;
      res.failure = ExperimentFailure::cancelled;
      res.message = fmt("step %g: cancelled", step.index);
      return;
    }
    step.target = spec.target;
    step.sensed_ground = sensed;
    step.jump.apex = apex;
    step.jump.alpha_td = spec.alpha_td;
    const double d = dynamics::apexToFootholdDistance(p, apex, spec.alpha_td, sensed);
    step.predicted_foothold_x = d >= 0.0 ? apex.x + d : kNaN;
    const BlindContact bc =
        blindContact(ground, p, apex, spec.alpha_td, spec.max_contact_distance);
    if (bc.status == ContactStatus::foot_below_ground) {
      stop(std::move(step), ExperimentFailure::foot_below_ground,
           fmt("the apex (y = %.6g m) is too low: the foot at alpha_td is already in the "
               "ground at x = %.6g m", apex.y, bc.foothold.x));
      return;
    }
    if (bc.status == ContactStatus::no_contact) {
      stop(std::move(step), ExperimentFailure::no_contact,
           fmt("the foot meets no ground within %.6g m of x = %.6g m (end of the terrain?)",
               spec.max_contact_distance, apex.x));
      return;
    }
    step.foot_on_riser = bc.on_riser;
    step.ground_error = bc.foothold.y - sensed;
    const double h = bc.foothold.y;
    // Stance on the real foothold.
    dynamics::TouchDown td;
    const dynamics::JumpStatus ts = dynamics::touchDown(p, apex, spec.alpha_td, h, td);
    if (ts != dynamics::JumpStatus::ok || !(td.polar.alphadot > 0.0)) {
      step.jump = dynamics::symmetricJump(p, apex, spec.alpha_td, h);  // for its reason
      res.jump_status = step.jump.status;
      const std::string why = step.jump.reason;
      stop(std::move(step), ExperimentFailure::jump_infeasible, "touch-down: " + why);
      return;
    }
    const dynamics::ActiveStance st(g, p.kOverM(), p.l0(), td.polar, td.sin_alpha, td.cos_alpha);
    if (dynamics::ActiveStance::isDegenerate(st.A(), td.polar.alphadot)) {
      res.jump_status = dynamics::JumpStatus::degenerate;
      stop(std::move(step), ExperimentFailure::jump_infeasible,
           "the closed form is singular for this touch-down (A numerically zero)");
      return;
    }
    const TakeoffChoice ch = chooseTakeoff(p, st, spec.kind, spec.target);
    step.range = ch.range;
    step.reachable = ch.reachable;
    if (!ch.found) {
      stop(std::move(step), ExperimentFailure::no_feasible_takeoff,
           "no take-off angle in [pi/2, pi) satisfies the stance and slip.l_to limits");
      return;
    }
    step.jump = dynamics::jumpWithAlphaTo(p, apex, spec.alpha_td, h, ch.alpha_to);
    if (!step.jump.ok()) {
      res.jump_status = step.jump.status;
      const std::string why = step.jump.reason;
      stop(std::move(step), ExperimentFailure::jump_infeasible, why);
      return;
    }
    const dynamics::Jump& j = step.jump;
    step.achieved = spec.kind == RegulationTarget::speed ? j.next_apex.vx
                                                         : j.next_apex.y - j.touchdown.foothold.y;
    step.error = step.achieved - spec.target;
    step.on_target = std::fabs(step.error) <= spec.tolerance;
    if (spec.check_body_clearance) {
      const auto desc = ground.flightClearance({apex.x, apex.y}, apex.vx, 0.0,
                                               j.touchdown.state.x, g);
      if (!desc.clear) {
        stop(std::move(step), ExperimentFailure::body_hits_ground,
             fmt("the body meets the ground in the descent near x = %.6g m", desc.x_at_min));
        return;
      }
    }
    if (spec.check_leg_clearance) {
      const terrain::Point foot{j.touchdown.foothold.x, j.touchdown.foothold.y};
      const int n = spec.stance_samples;
      for (int k = 0; k < n; ++k) {
        const double a = j.alpha_td + (j.alpha_to - j.alpha_td) * k / (n - 1);
        const double l = st.legLength(a);
        const terrain::Point body{foot.x - l * std::cos(a), foot.y + l * std::sin(a)};
        if (ground.legClear(foot, body)) continue;
        const bool body_in = !(body.y > ground.groundHeight(body.x));
        stop(std::move(step), body_in ? ExperimentFailure::body_hits_ground : ExperimentFailure::leg_hits_ground,
             fmt(body_in ? "the body meets the ground during stance at alpha = %.6g rad"
                         : "the stance leg crosses the ground at alpha = %.6g rad", a));
        return;
      }
    }
    if (spec.check_body_clearance) {
      const auto asc = ground.flightClearance({j.takeoff.x, j.takeoff.y}, j.takeoff.vx,
                                              j.takeoff.vy, j.next_apex.x, g);
      if (!asc.clear) {
        stop(std::move(step), ExperimentFailure::body_hits_ground,
             fmt("the body meets the ground in the ascent near x = %.6g m", asc.x_at_min));
        return;
      }
    }
    apex = j.next_apex;
    sensed = h;  // the controller knows the landing height a posteriori
    res.steps.push_back(std::move(step));
  }
  };
  run();
  for (std::size_t i = 0; i < res.steps.size(); ++i)
    if (res.steps[i].on_target) {
      res.steps_to_target = static_cast<int>(i) + 1;
      res.held = true;
      for (std::size_t k = i; k < res.steps.size(); ++k) {
        res.held = res.held && res.steps[k].on_target;
        res.worst_error_after_reach =
            std::max(res.worst_error_after_reach, std::fabs(res.steps[k].error));
      }
      break;
    }
  return res;
}

ExperimentResult runExperiment(const dynamics::SlipParams& p, const terrain::Terrain& terrain,
                               const ExperimentSpec& spec) {
  validate(spec);  // before building the index
  const terrain::Clearance ground(terrain);
  return runExperiment(p, ground, spec);
}

}  // namespace slipstep::regulation
