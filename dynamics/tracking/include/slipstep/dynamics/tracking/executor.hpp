#pragma once
/// \file
/// Plan executor for a point-footed hopper (the Tamaddoni 3-link): runs a plan's jumps on the
/// articulated model through the event-driven hybrid simulator, one phase at a time, and
/// says where the robot differs from the plan.
///
/// Why phase by phase: each controller is fixed at the event that starts its phase (the flight
/// plan at take-off, the stance reference at the actual touch-down), and the hybrid
/// simulator's Controller must be a pure function. So every flight and every stance is its own
/// simulateHybrid run, restarted from the event state of the previous one:
/// - start: at the first planned apex, CoM there with velocity (vx, 0), the links in the
///   model's first nominal posture (absolute angles) with zero absolute rates (H = 0);
/// - flight: correctTouchdown from the actual (ballistic) CoM gives alpha_td; planFlight shapes
///   the leg to touch down at l0 and that angle with the foot at rest (eq 33); the phase ends
///   at the planned touch-down time (the foot's height has a double root there, so the
///   simulator's guard may not see it), where the foot contact is made by the impact map, or
///   earlier at a touch-down the simulator detects (then its impact);
/// - stance: correctTakeoff from the actual CoM after the impact (variable take-off length,
///   Piovan-Byl IV.B) gives the re-solved closed-form jump; StanceController tracks it with
///   the foot contact held by the simulator (unilateral); the phase ends at the reference's
///   take-off time, where the contact is switched off by starting the next flight without it.
/// The apex after a take-off is the CoM's ballistic apex (exact: nothing but gravity acts on
/// the CoM in flight); the flight after the last take-off is not simulated.
/// Faults of the simulator (friction cone, limits, body below ground...) stop the run: status
/// failed with the fault and its time. Frames: W; units SI.

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/multibody/hybrid.hpp>
#include <slipstep/dynamics/multibody/model_json.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/dynamics/tracking/correction.hpp>
#include <slipstep/dynamics/tracking/flight_control.hpp>
#include <slipstep/dynamics/tracking/output_tracking.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <Eigen/Core>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::dynamics {

/// Tolerances of a tracked execution (the regression tests' absolute tolerances).
struct ExecutionTolerance {
  double foothold = 0.02;      ///< |foothold x error| / l0
  double apex_height = 0.02;   ///< |apex y error| / planned apex height above the next foothold's ground
  double apex_speed = 0.03;    ///< |apex vx error| / planned vx
};

struct ExecutorOptions {
  bool correct_touchdown = true;   ///< false: fly to the planned alpha_td whatever the flight
  bool correct_takeoff = true;     ///< false: leave at the planned l_to from the actual touch-down
  /// Goal of correctTakeoff when balanced_takeoff is off.
  TakeoffGoal takeoff_goal = TakeoffGoal::apex_height;
  /// Choose l_to minimising the next apex's height and speed errors, each divided by its
  /// tolerance (sum of squares), instead of zeroing one of them. One knob cannot zero both:
  /// aiming at the speed alone dumps an energy excess into the height (a 10% speed excess
  /// costs ~1 cm of apex, and the 3-link's foot then scuffs the ground after take-off);
  /// aiming at the height alone keeps the whole speed error. The next apex is kept at or
  /// above its planned height (the foot's clearance after take-off is a few mm).
  bool balanced_takeoff = true;
  PdGains stance_gains{2500.0, 100.0};  ///< CoM polar outputs (eq 24); fast: the stance is ~0.15 s
  PdGains flight_gains{2500.0, 100.0};
  double touchdown_lowering = 0.0;  ///< m, target ground lowered (the foot crosses it before the planned time)
  double mu = std::numeric_limits<double>::infinity();  ///< friction coefficient for the simulator's check
  double record_dt = 1e-3;           ///< s, sampling of the recorded CoM path and the force/torque peaks
  ApexState start_offset{0.0, 0.0, 0.0};  ///< added to the first planned apex (perturbed starts)
  /// Foothold x intervals that must not be touched (the terrain's forbidden stretches).
  std::vector<Range> forbidden;
  ExecutionTolerance tolerance;
  HybridOptions hybrid;  ///< integrator settings; t_end, contact_law, mu, record_dt are set per phase
};

enum class ExecutionStatus { tracked, degraded, failed };
[[nodiscard]] std::string_view toString(ExecutionStatus s);

/// Peak |torque| of one actuated joint over a step (flight before it and its stance).
struct JointTorquePeak {
  std::string joint;  ///< link name of the joint
  double peak = 0.0;  ///< N m
  double limit = std::numeric_limits<double>::infinity();  ///< max(|tau_min|, |tau_max|), inf: none
};

/// What one planned step became.
struct ExecutedStep {
  int index = 0;
  ApexState apex_planned, apex_achieved;  ///< the apex the step starts from
  Foothold foothold_planned, foothold_achieved;
  double alpha_td_planned = 0.0, alpha_td_applied = 0.0, alpha_td_achieved = 0.0;  ///< rad
  double alpha_to_planned = 0.0, alpha_to_applied = 0.0, alpha_to_achieved = 0.0;  ///< rad
  double l_td_achieved = 0.0, l_to_achieved = 0.0;  ///< m, CoM to foot
  StepCorrection correction;
  ApexState next_apex_planned, next_apex_achieved;
  double t_touchdown = 0.0, t_takeoff = 0.0;  ///< s
  double impact_energy = 0.0;                 ///< J lost at the touch-down impact
  double early_liftoff = 0.0;                 ///< s the contact left before the planned take-off (0: none)
  std::vector<JointTorquePeak> torques;
  double min_normal_force = 0.0;   ///< N over the stance samples
  double peak_friction_use = 0.0;  ///< max |ft| / fn over the stance samples
  double max_stance_error = 0.0;   ///< max |l - l_ref| (m) over the stance samples
  // errors (absolute, then relative to the tolerance's reference)
  double foothold_error = 0.0;     ///< m, achieved - planned foothold x
  double apex_height_error = 0.0;  ///< m, next apex y achieved - planned
  double apex_speed_error = 0.0;   ///< m/s
  double foothold_error_rel = 0.0, apex_height_error_rel = 0.0, apex_speed_error_rel = 0.0;
  bool foothold_forbidden = false;
  bool within_tolerance = true;
  std::string note;  ///< why not within tolerance ("" when it is)
};

/// A stick figure: the links as segments (origin to end, in W).
struct StickFigure {
  double t = 0.0;
  std::string event;  ///< "touch_down", "take_off", "start"
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> links;
};

struct ExecutionResult {
  ExecutionStatus status = ExecutionStatus::tracked;
  std::string message;
  int first_bad_step = -1;             ///< degraded: first step out of tolerance
  FaultReason fault = FaultReason::none;
  double fault_time = std::numeric_limits<double>::quiet_NaN();  ///< s (failed)
  std::vector<ExecutedStep> steps;     ///< steps executed (a failed step is included when it got a touch-down)
  std::vector<Eigen::Vector3d> com_path;  ///< (t, x, y) of the robot's CoM
  std::vector<StickFigure> figures;
  double duration = 0.0;  ///< s simulated
  // totals
  double max_foothold_error_rel = 0.0, max_apex_height_error_rel = 0.0, max_apex_speed_error_rel = 0.0;
  double energy_lost = 0.0;  ///< J, impacts
};

/// Checks that the executor can drive \p robot: floating base, a point contact 0, two
/// actuated joints, three links (the 3-link hopper). Returns "" or the reason.
[[nodiscard]] std::string executorSupports(const LoadedModel& robot);

/// Executes \p steps (a plan's jumps, each ok, steps[i].next_apex == steps[i+1].apex) made for
/// \p slip on \p robot over \p terrain. Throws std::invalid_argument when executorSupports
/// refuses the model or steps is empty; everything that happens in simulation is a status.
[[nodiscard]] ExecutionResult executePlan(const LoadedModel& robot, const terrain::Terrain& terrain,
                                          const SlipParams& slip, const std::vector<Jump>& steps,
                                          const ExecutorOptions& options = {});

}  // namespace slipstep::dynamics
