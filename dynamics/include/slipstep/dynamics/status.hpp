#pragma once
/// \file
/// Outcome of evaluating a jump. An infeasible jump is a status, never an exception.

#include <string_view>

namespace slipstep::dynamics {

enum class JumpStatus {
  ok,                      ///< the jump is feasible
  invalid_input,           ///< a non-finite number, or apex speed vx <= 0
  alpha_td_out_of_range,   ///< alpha_td outside (0, pi/2) or outside slip.alpha_td
  apex_too_low,            ///< the foot would reach the ground before the leg is at alpha_td
  no_stance,               ///< alphadot <= 0 at touch-down: the body does not vault over the foot
  degenerate,              ///< A numerically zero: the closed form (c2 = ... - g/A) is singular
  alpha_to_out_of_range,   ///< alpha_to outside [max(pi/2, alpha_td), pi)
  alphadot_vanishes,       ///< alphadot reaches zero before alpha_to (eq 8 violated)
  leg_length_nonpositive,  ///< l <= 0 somewhere in the stance
  backward_motion,         ///< forward speed <= 0 somewhere in the stance
  takeoff_not_upward,      ///< vertical speed at take-off <= 0: no ascent, no apex
  actuator_out_of_bounds,  ///< the eq (3) displacement leaves slip.actuator
  l_to_out_of_bounds,      ///< leg length at take-off outside slip.l_to
  l_to_unreachable,        ///< no take-off angle in [pi/2, pi) gives the requested l_to
  stance_time_out_of_bounds,  ///< the stance lasts a time outside slip.t_stance
  numerical_failure,       ///< the closed form overflowed or lost its precision for this input
};

/// Stable snake_case name used in JSON (`"status": "apex_too_low"`).
[[nodiscard]] std::string_view toString(JumpStatus s);

}  // namespace slipstep::dynamics
