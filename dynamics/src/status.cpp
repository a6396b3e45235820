#include <slipstep/dynamics/status.hpp>

namespace slipstep::dynamics {

std::string_view toString(JumpStatus s) {
  switch (s) {
    case JumpStatus::ok: return "ok";
    case JumpStatus::invalid_input: return "invalid_input";
    case JumpStatus::alpha_td_out_of_range: return "alpha_td_out_of_range";
    case JumpStatus::apex_too_low: return "apex_too_low";
    case JumpStatus::no_stance: return "no_stance";
    case JumpStatus::degenerate: return "degenerate";
    case JumpStatus::alpha_to_out_of_range: return "alpha_to_out_of_range";
    case JumpStatus::alphadot_vanishes: return "alphadot_vanishes";
    case JumpStatus::leg_length_nonpositive: return "leg_length_nonpositive";
    case JumpStatus::backward_motion: return "backward_motion";
    case JumpStatus::takeoff_not_upward: return "takeoff_not_upward";
    case JumpStatus::actuator_out_of_bounds: return "actuator_out_of_bounds";
    case JumpStatus::l_to_out_of_bounds: return "l_to_out_of_bounds";
    case JumpStatus::l_to_unreachable: return "l_to_unreachable";
    case JumpStatus::stance_time_out_of_bounds: return "stance_time_out_of_bounds";
    case JumpStatus::numerical_failure: return "numerical_failure";
  }
  return "unknown";
}

}  // namespace slipstep::dynamics
