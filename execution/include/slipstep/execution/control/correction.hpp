#pragma once
/// \file
/// Step-to-step correction with the active-SLIP closed form (Piovan-Byl IV.B).
///
/// A plan step fixes alpha_td and l_to for the nominal apex. Execution never starts a step at
/// exactly that apex, so the executor re-solves the two choices from what actually happened:
/// - before touch-down, from the actual flight (the CoM's ballistic state after take-off gives
///   the actual apex), the touch-down angle that lands on the planned foothold
///   (alphaTdForFoothold);
/// - after touch-down, from the actual touch-down state, the take-off leg length l_to (the
///   variable take-off of IV.B) that reaches the planned next apex height or speed. This is
///   the correction that acts *after* the impact, so it also absorbs touch-down errors.

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/dynamics/states.hpp>

#include <Eigen/Core>

namespace slipstep::execution {

/// Which quantity of the planned next apex the take-off correction aims at.
enum class TakeoffGoal { apex_height, apex_speed };

/// What the corrections did at one step (planned vs applied and the predictions of the SLIP).
struct StepCorrection {
  // before touch-down
  bool touchdown_corrected = false;     ///< false: alphaTdForFoothold found no angle, planned kept
  dynamics::ApexState actual_apex;                ///< apex of the actual flight (m, m/s)
  double alpha_td_planned = 0.0, alpha_td_applied = 0.0;  ///< rad
  double foothold_planned = 0.0;        ///< planned foothold x (m)
  double foothold_uncorrected = 0.0;    ///< where alpha_td_planned would land from the actual flight (m)
  double foothold_predicted = 0.0;      ///< where alpha_td_applied lands (m)
  // after touch-down
  bool takeoff_corrected = false;       ///< false: no l_to reaches the goal, planned kept
  double l_to_planned = 0.0, l_to_applied = 0.0;          ///< m
  double alpha_to_planned = 0.0, alpha_to_applied = 0.0;  ///< rad (applied: from the actual touch-down)
  dynamics::ApexState next_apex_planned;          ///< the plan's next apex
  dynamics::ApexState next_apex_uncorrected;      ///< predicted with the planned l_to from the actual touch-down
  dynamics::ApexState next_apex_predicted;        ///< predicted with the applied l_to
  dynamics::Jump jump;                            ///< the closed-form jump re-solved from the actual touch-down
};

/// Apex of a ballistic CoM state (vy may have either sign).
[[nodiscard]] dynamics::ApexState apexOf(double g, const dynamics::FlightState& s);

/// Before touch-down: fills the first half of \p c from the actual flight state \p com (CoM
/// after take-off) and the planned step. Returns the touch-down angle to apply.
double correctTouchdown(const dynamics::SlipParams& p, const dynamics::FlightState& com, const dynamics::Jump& planned, StepCorrection& c);

/// After touch-down: from the actual CoM state at touch-down (\p com_td, after the impact) and
/// the actual foothold, chooses l_to within p's l_to bounds (or [0.5, 1.5] l0 if unbounded) so
/// that the closed-form stance re-initialised there reaches the planned next apex height (or
/// speed). Fills the second half of \p c; c.jump holds the re-solved jump (its stance is the
/// reference to track, its alpha_to the take-off). Returns false if no feasible jump exists
/// (c.jump then holds the planned l_to attempt).
bool correctTakeoff(const dynamics::SlipParams& p, const dynamics::FlightState& com_td, const dynamics::Foothold& foothold, const dynamics::Jump& planned,
                    TakeoffGoal goal, StepCorrection& c);

/// After touch-down without a take-off correction: the planned l_to applied from the actual
/// touch-down (c.jump, its alpha_to and next apex; next_apex_uncorrected is the same jump's,
/// as correctTakeoff records it). Returns whether that jump is feasible.
bool plannedTakeoff(const dynamics::SlipParams& p, const dynamics::FlightState& com_td, const dynamics::Foothold& foothold, const dynamics::Jump& planned,
                    StepCorrection& c);

/// After touch-down, the balanced goal: the take-off angle (within +-`alpha_to_reach` of the
/// planned one, its l_to within p's bounds or [0.5, 1.5] l0) minimising the next apex's height
/// and speed errors, each in units of its tolerance (`height_tol` m, `speed_tol` m/s): one knob,
/// two targets, so the energy error goes where it costs least. With `apex_floor` the next apex is
/// kept at or above the planned one (the 3-link's foot has only mm of clearance after take-off;
/// the biped's take-off length is capped at l0, where the floor can leave nothing). A 64-point scan
/// and a golden-section refinement. Replaces \p c's take-off part and returns true when it finds
/// a feasible jump; leaves \p c alone otherwise.
bool balancedTakeoff(const dynamics::SlipParams& p, const dynamics::FlightState& com_td, const dynamics::Foothold& foothold, const dynamics::Jump& planned,
                     double height_tol, double speed_tol, double alpha_to_reach, StepCorrection& c,
                     bool apex_floor = true);

}  // namespace slipstep::execution
