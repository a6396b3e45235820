#pragma once
/// \file
/// Apex-to-apex maps of the active SLIP on ground of foothold height h (Piovan and Byl,
/// sections III-V): apex -> ballistic descent -> touch-down at l0 and alpha_td -> closed-form
/// stance -> take-off at (alpha_to, l_to) -> ballistic ascent -> next apex.
///
/// All maps are pure functions; the result carries a status, and on success every field of
/// the contract's plan step object. A Jump that is not ok holds only the fields computed
/// before the failing check (the rest are zero) and a human-readable reason.

#include <optional>
#include <string>
#include <vector>

#include <slipstep/dynamics/active_stance.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/dynamics/status.hpp>

namespace slipstep::dynamics {

/// The touch-down event reached from an apex.
struct TouchDown {
  double alpha = 0.0;      ///< touch-down angle [rad]
  double sin_alpha = 0.0, cos_alpha = 1.0;  ///< its sine and cosine (shared downstream)
  Foothold foothold;       ///< where the foot lands [m]
  FlightState state;       ///< body state at touch-down [m, m/s]
  PolarState polar;        ///< the same in leg coordinates
  double t_descent = 0.0;  ///< time from apex to touch-down [s]
};

/// One apex-to-apex jump: everything the plan step object of the contract holds.
struct Jump {
  JumpStatus status = JumpStatus::ok;
  std::string reason;  ///< empty when ok; otherwise a sentence for a person
  ApexState apex;
  double alpha_td = 0.0;
  TouchDown touchdown;
  std::optional<ActiveStance> stance;  ///< the closed form (set once the stance exists)
  double alpha_to = 0.0;
  double l_to = 0.0;
  FlightState takeoff;
  double t_descent = 0.0, t_stance = 0.0, t_ascent = 0.0;  ///< [s]
  Range actuator;                 ///< eq (3) displacement range over the stance [m]
  bool actuator_checked = false;  ///< false when JumpOptions::check_actuator was off
  ApexState next_apex;

  [[nodiscard]] bool ok() const { return status == JumpStatus::ok; }
};

struct JumpOptions {
  /// Compute the exact actuator range and check it against slip.actuator. Off only for
  /// callers that do not need it (it is the most expensive part of a jump).
  bool check_actuator = true;
};

/// Descent from an apex to touch-down at alpha_td on ground of height h. Returns a status
/// other than ok for non-finite input, vx <= 0, alpha_td outside (0, pi/2) or the params'
/// bounds, or an apex too low for the leg.
[[nodiscard]] JumpStatus touchDown(const SlipParams& p, const ApexState& apex, double alpha_td,
                                   double h, TouchDown& out);

/// Symmetric gait: alpha_to = pi - alpha_td, l_to = l0; preserves apex height and speed.
[[nodiscard]] Jump symmetricJump(const SlipParams& p, const ApexState& apex, double alpha_td,
                                 double h, const JumpOptions& opt = {});
/// Variable take-off at a given alpha_to (the leg leaves at l(alpha_to), spring unloaded).
[[nodiscard]] Jump jumpWithAlphaTo(const SlipParams& p, const ApexState& apex, double alpha_td,
                                   double h, double alpha_to, const JumpOptions& opt = {});
/// Variable take-off at a given leg length: solves l(alpha_to) = l_to for the earliest
/// feasible alpha_to in [pi/2, pi) (a quadratic in sqrt(alphadot)).
[[nodiscard]] Jump jumpWithLegLengthTo(const SlipParams& p, const ApexState& apex,
                                       double alpha_td, double h, double l_to,
                                       const JumpOptions& opt = {});

/// Horizontal distance from an apex to the foothold reached with alpha_td on ground h
/// (the summand of eq 9): vx sqrt(2 (y - h - l0 sin a)/g) + l0 cos a [m]; NaN-free:
/// returns -1 when the apex is too low for that angle.
[[nodiscard]] double apexToFootholdDistance(const SlipParams& p, const ApexState& apex,
                                            double alpha_td, double h);

/// The touch-down angles that give a feasible symmetric jump from an apex onto ground h.
struct TouchdownWindow {
  std::vector<Range> intervals;  ///< disjoint feasible alpha_td intervals, ascending [rad]
  double alpha_min = 0.0, alpha_max = 0.0;  ///< hull of the intervals (eq 9's alpha_min/max)
  double m = 0.0, M = 0.0;  ///< eq (9) half-step range: apex-to-foothold distance [m]
  [[nodiscard]] bool empty() const { return intervals.empty(); }
};

struct WindowOptions {
  int samples = 96;        ///< scan points over the alpha_td search range
  double tolerance = 1e-12;  ///< bisection tolerance on interval ends [rad]
  JumpOptions jump;        ///< what counts as feasible (actuator check on by default)
};

/// Feasible touch-down angles within slip.alpha_td (or (0, pi/2) when unbounded): a scan
/// at `samples` angles, interval ends refined by bisection. A feasible sliver narrower than
/// the scan spacing can be missed; the planner treats the window as a conservative subset.
[[nodiscard]] TouchdownWindow touchdownWindow(const SlipParams& p, const ApexState& apex,
                                              double h, const WindowOptions& opt = {});

/// Inverse map: the touch-down angle that puts the foot at foothold_x on ground h, if one
/// exists in (0, pi/2) within the params' bounds (the distance is strictly decreasing in
/// alpha_td, so it is unique). Feasibility of the resulting jump is not checked here.
[[nodiscard]] std::optional<double> alphaTdForFoothold(const SlipParams& p,
                                                       const ApexState& apex, double h,
                                                       double foothold_x);

}  // namespace slipstep::dynamics
