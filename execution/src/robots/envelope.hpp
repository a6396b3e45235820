#pragma once
/// \file
/// The part of a planning envelope every executor shares (private to execution/): the model's
/// SLIP template, the take-off length short of the straight leg, the touch-down angles the
/// 3-link measured, and the flat-foot rule. Why shared: each executor's envelope starts from it
/// and narrows what its robot cannot do, with the reason next to the number.

#include <slipstep/execution/executor.hpp>

namespace slipstep::execution {

/// The common envelope of \p robot (every field with its reason).
[[nodiscard]] PlanningEnvelope commonEnvelope(const multibody::Robot& robot);

/// A flat foot as contact 0: alpha_td in [84.4, 85.3] deg (the Guo 4-link's gaits, with its reason).
void applyFlatFootRule(const multibody::Robot& robot, PlanningEnvelope& e);

/// The SLIP a point-foot executor corrects its steps with: the plan's, with the touch-down
/// angles and take-off lengths left open. The planner's bounds keep plans where the robot
/// tracks; a correction is a small departure from the plan, and clamping it at the bound would
/// leave a plan at the edge of its envelope uncorrected (the envelope sweeps measure with the
/// corrections free, so the two agree). The actuator and stance-time bounds stay.
[[nodiscard]] dynamics::SlipParams correctionSlip(const dynamics::SlipParams& planned);

/// Records why `field` has its value (replacing an earlier reason for the field).
void setReason(PlanningEnvelope& e, const std::string& field, const std::string& why);

}  // namespace slipstep::execution
