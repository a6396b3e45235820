#pragma once
// Helpers shared by the dynamics suites.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include <slipstep/dynamics/apex_map.hpp>

namespace slipstep::dynamics::test {

inline constexpr double kPi = std::numbers::pi;

inline SlipParams makeParams(double k_over_m, double l_k0, double l_act0) {
  SlipSpec s;
  s.k_over_m = k_over_m;
  s.l_k0 = l_k0;
  s.l_act0 = l_act0;
  return SlipParams(s);
}

/// Every number a Jump carries is finite, whatever its status: no NaN leaks out.
inline ::testing::AssertionResult allFinite(const Jump& j) {
  const double v[] = {j.apex.x, j.apex.y, j.apex.vx, j.alpha_td, j.touchdown.alpha,
                      j.touchdown.foothold.x, j.touchdown.foothold.y, j.touchdown.state.x,
                      j.touchdown.state.y, j.touchdown.state.vx, j.touchdown.state.vy,
                      j.touchdown.polar.l, j.touchdown.polar.ldot, j.touchdown.polar.alphadot,
                      j.alpha_to, j.l_to, j.takeoff.x, j.takeoff.y, j.takeoff.vx, j.takeoff.vy,
                      j.t_descent, j.t_stance, j.t_ascent, j.actuator.min, j.actuator.max,
                      j.next_apex.x, j.next_apex.y, j.next_apex.vx};
  for (double d : v)
    if (!std::isfinite(d)) return ::testing::AssertionFailure() << "non-finite field in Jump";
  if (j.ok() == !j.reason.empty())
    return ::testing::AssertionFailure() << "reason must be empty exactly when ok: " << j.reason;
  return ::testing::AssertionSuccess();
}

/// |a - b| <= tol * max(1, |b|): relative, with a unit floor for components near zero.
inline ::testing::AssertionResult nearRel(double a, double b, double tol) {
  const double err = std::fabs(a - b);
  if (err <= tol * std::max(1.0, std::fabs(b))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " differ by " << err;
}

}  // namespace slipstep::dynamics::test
