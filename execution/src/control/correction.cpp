#include "slipstep/execution/control/correction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace slipstep::execution {

dynamics::ApexState apexOf(double g, const dynamics::FlightState& s) {
  const double t = s.vy / g;  // to the apex; negative when already descending
  return dynamics::ApexState{s.x + s.vx * t, s.y + s.vy * t - 0.5 * g * t * t, s.vx};
}

double correctTouchdown(const dynamics::SlipParams& p, const dynamics::FlightState& com, const dynamics::Jump& planned, StepCorrection& c) {
  c.actual_apex = apexOf(p.g(), com);
  c.alpha_td_planned = planned.alpha_td;
  c.foothold_planned = planned.touchdown.foothold.x;
  const double h = planned.touchdown.foothold.y;
  const double d_unc = apexToFootholdDistance(p, c.actual_apex, planned.alpha_td, h);
  c.foothold_uncorrected = d_unc >= 0.0 ? c.actual_apex.x + d_unc : std::numeric_limits<double>::quiet_NaN();
  const std::optional<double> a = alphaTdForFoothold(p, c.actual_apex, h, c.foothold_planned);
  c.touchdown_corrected = a.has_value();
  c.alpha_td_applied = a ? *a : planned.alpha_td;
  const double d = apexToFootholdDistance(p, c.actual_apex, c.alpha_td_applied, h);
  c.foothold_predicted = d >= 0.0 ? c.actual_apex.x + d : std::numeric_limits<double>::quiet_NaN();
  return c.alpha_td_applied;
}

bool plannedTakeoff(const dynamics::SlipParams& p, const dynamics::FlightState& com_td, const dynamics::Foothold& foothold, const dynamics::Jump& planned,
                    StepCorrection& c) {
  const dynamics::ApexState apex = apexOf(p.g(), com_td);
  const double alpha_td = std::atan2(com_td.y - foothold.y, foothold.x - com_td.x);
  c.l_to_planned = planned.l_to;
  c.alpha_to_planned = planned.alpha_to;
  c.next_apex_planned = planned.next_apex;
  c.takeoff_corrected = false;
  c.l_to_applied = planned.l_to;
  // The jump correctTakeoff calls "uncorrected" is exactly this one.
  c.jump = jumpWithLegLengthTo(p, apex, alpha_td, foothold.y, planned.l_to);
  c.alpha_to_applied = c.jump.alpha_to;
  c.next_apex_predicted = c.jump.ok() ? c.jump.next_apex : dynamics::ApexState{};
  c.next_apex_uncorrected = c.next_apex_predicted;
  return c.jump.ok();
}

bool correctTakeoff(const dynamics::SlipParams& p, const dynamics::FlightState& com_td, const dynamics::Foothold& foothold, const dynamics::Jump& planned,
                    TakeoffGoal goal, StepCorrection& c) {
  const double g = p.g();
  c.l_to_planned = planned.l_to;
  c.alpha_to_planned = planned.alpha_to;
  c.next_apex_planned = planned.next_apex;
  // The actual touch-down as a virtual apex of the closed form: the ballistic state that
  // descends onto it (exact when the leg touched down at l0, which the flight ensures).
  const dynamics::ApexState apex = apexOf(g, com_td);
  const double alpha_td = std::atan2(com_td.y - foothold.y, foothold.x - com_td.x);
  const double h = foothold.y;
  const dynamics::Jump unc = jumpWithLegLengthTo(p, apex, alpha_td, h, planned.l_to);
  c.next_apex_uncorrected = unc.ok() ? unc.next_apex : dynamics::ApexState{};
  const double target = goal == TakeoffGoal::apex_height ? planned.next_apex.y : planned.next_apex.vx;
  auto value = [&](const dynamics::Jump& j) { return goal == TakeoffGoal::apex_height ? j.next_apex.y : j.next_apex.vx; };

  const dynamics::Bounds& b = p.lToBounds();
  const double lo = std::isfinite(b.min) ? b.min : 0.5 * p.l0(), hi = std::isfinite(b.max) ? b.max : 1.5 * p.l0();
  // Scan l_to, then bisect the first bracket nearest the planned l_to: the goal is monotone in
  // l_to only piecewise (feasibility can cut the range).
  constexpr int kScan = 48;
  std::vector<double> ls, fs;
  for (int i = 0; i <= kScan; ++i) {
    const double l = lo + (hi - lo) * i / kScan;
    const dynamics::Jump j = jumpWithLegLengthTo(p, apex, alpha_td, h, l);
    if (!j.ok()) continue;
    ls.push_back(l);
    fs.push_back(value(j) - target);
  }
  double best = std::numeric_limits<double>::quiet_NaN(), best_dist = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < ls.size(); ++i) {
    if ((fs[i] > 0.0) == (fs[i + 1] > 0.0)) continue;
    double a = ls[i], bb = ls[i + 1], fa = fs[i];
    bool ok = true;
    for (int it = 0; it < 60 && ok; ++it) {
      const double m = 0.5 * (a + bb);
      const dynamics::Jump j = jumpWithLegLengthTo(p, apex, alpha_td, h, m);
      if (!j.ok()) {
        ok = false;
        break;
      }
      const double fm = value(j) - target;
      if ((fm > 0.0) == (fa > 0.0)) {
        a = m;
        fa = fm;
      } else {
        bb = m;
      }
    }
    const double root = 0.5 * (a + bb);
    if (ok && std::abs(root - planned.l_to) < best_dist) {
      best = root;
      best_dist = std::abs(root - planned.l_to);
    }
  }
  c.takeoff_corrected = std::isfinite(best);
  c.l_to_applied = c.takeoff_corrected ? best : planned.l_to;
  c.jump = jumpWithLegLengthTo(p, apex, alpha_td, h, c.l_to_applied);
  c.alpha_to_applied = c.jump.alpha_to;
  c.next_apex_predicted = c.jump.ok() ? c.jump.next_apex : dynamics::ApexState{};
  return c.jump.ok();
}

bool balancedTakeoff(const dynamics::SlipParams& p, const dynamics::FlightState& com_td, const dynamics::Foothold& fh, const dynamics::Jump& planned,
                   double height_tol, double speed_tol, double alpha_to_reach, StepCorrection& c,
                     bool apex_floor) {
  const dynamics::ApexState apex = apexOf(p.g(), com_td);
  const double a_td = std::atan2(com_td.y - fh.y, fh.x - com_td.x);
  const dynamics::Bounds& b = p.lToBounds();
  const double lo_l = std::isfinite(b.min) ? b.min : 0.5 * p.l0(), hi_l = std::isfinite(b.max) ? b.max : 1.5 * p.l0();
  // Parametrised by alpha_to (jumpWithAlphaTo: one take-off per angle, continuous), the
  // leg length there kept within the l_to bounds.
  auto cost = [&](double alpha_to, dynamics::Jump* out) {
    dynamics::Jump j = jumpWithAlphaTo(p, apex, a_td, fh.y, alpha_to);
    if (!j.ok() || j.l_to < lo_l || j.l_to > hi_l) return std::numeric_limits<double>::infinity();
    // Never below the planned apex: the 3-link's foot has a few mm of clearance after
    // take-off, and a lower apex makes it scuff the ground (measured: 1.9 mm lower does).
    if (apex_floor && j.next_apex.y < planned.next_apex.y - 1e-9) return std::numeric_limits<double>::infinity();
    const double dy = (j.next_apex.y - planned.next_apex.y) / height_tol;
    const double dv = (j.next_apex.vx - planned.next_apex.vx) / speed_tol;
    if (out) *out = std::move(j);
    return dy * dy + dv * dv;
  };
  const double lo = std::max(0.5 * std::numbers::pi + 1e-6, planned.alpha_to - alpha_to_reach),
               hi = std::min(std::numbers::pi - 1e-6, planned.alpha_to + alpha_to_reach);
  constexpr int kScan = 64;
  double best_l = std::numeric_limits<double>::quiet_NaN(), best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kScan; ++k) {
    const double l = lo + (hi - lo) * k / kScan;
    const double f = cost(l, nullptr);
    if (f < best) {
      best = f;
      best_l = l;
    }
  }
  if (!std::isfinite(best)) return false;
  // Golden section on the bracket around the best scan point, keeping the best point it
  // evaluates: where the optimum is the floor (the planned apex height; the cost is infinite
  // below it), the section closes on the boundary from both sides and its last midpoint may
  // fall on the infeasible side, while the points it evaluated on the feasible side are up to a
  // scan step closer to the floor than the scan's point (measured on the 3-link: a 3.5 % higher
  // apex than planned where 0 was feasible).
  const double step = (hi - lo) / kScan;
  const auto consider = [&](double x, double f) {
    if (f < best) {
      best = f;
      best_l = x;
    }
    return f;
  };
  double a = std::max(lo, best_l - step), d = std::min(hi, best_l + step);
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = d - gr * (d - a), x2 = a + gr * (d - a);
  double f1 = consider(x1, cost(x1, nullptr)), f2 = consider(x2, cost(x2, nullptr));
  for (int it = 0; it < 60 && d - a > 1e-13; ++it) {
    if (f1 < f2) {
      d = x2;
      x2 = x1;
      f2 = f1;
      x1 = d - gr * (d - a);
      f1 = consider(x1, cost(x1, nullptr));
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + gr * (d - a);
      f2 = consider(x2, cost(x2, nullptr));
    }
  }
  (void)consider(0.5 * (a + d), cost(0.5 * (a + d), nullptr));
  dynamics::Jump j;
  (void)cost(best_l, &j);
  c.takeoff_corrected = true;
  c.l_to_applied = j.l_to;
  c.jump = std::move(j);
  c.alpha_to_applied = c.jump.alpha_to;
  c.next_apex_predicted = c.jump.next_apex;
  return true;
}

}  // namespace slipstep::execution
