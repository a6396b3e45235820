#pragma once
/// \file
/// Running plans on the 5-DOF biped (data/models/garofalo5.json, issue 9 item 9): the planner's
/// hopping plans executed with alternating legs on the floating-base model, on a plant (MuJoCo
/// or the internal hybrid simulator), one phase at a time, with the step-to-step correction and
/// the report of the hopper executor (executor.hpp). The stance search predicts on the internal
/// model, never on the plant.
///
/// Legs: step i lands on the left foot when i is even, on the right when odd. Per step:
/// - flight (no contact, floating base, 4 motor torques): correctTouchdown from the actual
///   ballistic CoM gives alpha_td for a touch-down leg touchdown_shortening (3 cm) shorter than
///   the template's l0 (the plan's jumps touch down at l0 and their take-off is capped at l0 by
///   the nearly straight leg, so they could only keep or remove energy; a shorter touch-down
///   lets the take-off restore what the impact and the legs take). Four outputs are
///   feedback-linearised through the full dynamics (output_tracking.hpp): the landing foot
///   relative to the CoM (2), a cubic Hermite in time to l_td (cos alpha_td, -sin alpha_td)
///   with rate -(v_x, foot_rest_fraction v_y) of the CoM at the planned touch-down time T; and
///   the other leg's absolute thigh and shank angles, cubics to a tucked posture. The trunk is
///   the unactuated coordinate (H about the CoM is conserved). A foot still short of the
///   ground at T may land up to T/4 later.
/// - touch-down: at an impact the simulator detects, or at the flight's end, where the foot's
///   residual velocity is removed by the impact map.
/// - stance (the contact held by the simulator, unilateral): the hybrid zero dynamics of the
///   SLIP path. Outputs: l - l_ref(alpha), the CoM's distance from the foot on the active-SLIP
///   closed form's path (eq 5, a function of the leg angle; the closed form re-solved from the
///   actual touch-down by correctTakeoff / balancedTakeoff with rest length l_td, then given a
///   leg extension chosen with alpha_to so that both the next apex's height and speed are aimed
///   at: ExecutorOptions::stance_extension, control/shaped_stance.hpp); the trunk's
///   absolute angle (a cubic to trunk_pitch); the swing leg's absolute thigh and shank angles
///   (cubics to the take-off posture, arriving at a common rate omega). The leg angle alpha is
///   left free: with a point foot the angular momentum about the foot changes only by
///   gravity's moment, so commanding alpha(t) too (as the hopper executor does) could only be
///   paid for by rotating the trunk (it turned 0.65 rad in the first stance when tried). Free,
///   alpha obeys the point-mass SLIP's own angular equation on the path, perturbed only by the
///   links' momentum about the CoM. The stance ends when alpha reaches alpha_to (the
///   simulator's stop condition), so l_to is the closed form's exactly.
/// - the swing rate omega is searched per stance (secant on whole simulated stances) for zero
///   angular momentum about the CoM at take-off: otherwise the stance leg, still while the
///   body passes over it, leaves ~ -9 kg m^2/s that the flight turns into a forward spin and a
///   fall (measured on the flat plan).
/// - the closed form ignores the legs' mass, so its predicted next apex misses by 3-5 %; the
///   take-off is re-aimed up to apex_iterations times with the goal shifted by the miss, the
///   best attempt kept. With the extension as a second knob each re-aim can take out the miss
///   in both height and speed (with alpha_to alone, only along the curve on which the two rise
///   together: the misses then walked on over long runs).
/// - the swing foot's clearance over the ground under it is read off the search's own stance;
///   where it passes within ExecutorOptions::foot_clearance (a stance foot just past a step
///   down, the swing foot over the higher ground behind), the swing knee bends further
///   mid-stance (its shank angle lowered by lift 16 u^2 (1 - u)^2; a secant on the lift), and
///   the rate search runs again with it (report: swing_lift).
/// Plans for this model keep alpha_td <= 86 deg (slipForModel) and the correction may go 2 deg
/// steeper, which the shortened leg's later landing needs.
/// The report (ExecutedStep, ExecutionResult) is filled as by executePlan; the executor name is
/// "biped_running". Faults of the simulator stop the run (status failed, fault and time).
/// Frames: W; units SI; angles of the model's absolute convention (segments CCW from the
/// downward vertical, trunk CCW from the upward vertical).

#include <slipstep/execution/executor.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace slipstep::execution::garofalo5 {

/// Postures of the running biped (absolute angles, rad) and the trunk feedback.
struct RunPostures {
  double tuck_thigh = -0.15;        ///< other leg in flight, thigh (behind the hip)
  double tuck_shank = -1.3;         ///< other leg in flight, shank (knee bent ~1.15 rad)
  double swing_thigh = 0.25;        ///< swing leg at take-off, thigh (ahead of the hip)
  double swing_shank = -1.5;        ///< swing leg at take-off, shank
  /// Search the swing leg's take-off rate so the angular momentum about the CoM at take-off
  /// is zero (false: the swing leg arrives at rest).
  bool cancel_takeoff_momentum = true;
  /// Touch-down with the leg this much shorter than the template's l0 (m): the take-off, at
  /// most the plan's l_to bound, can then add energy (the closed form is used with l0 minus
  /// this as its rest length).
  double touchdown_shortening = 0.03;
  double omega_guess = 3.0;         ///< rad/s, the rate search's second point (the first: 0)
  /// Re-aimed stance attempts per step (the goal shifted by the previous attempt's apex miss);
  /// 0: the closed form's take-off is used as it is.
  int apex_iterations = 3;
  /// Odeint's absolute and relative tolerance (on q, qd) of the stance search's simulations on
  /// the controller's own model (the plant's own tolerances are ExecutorOptions::hybrid's). Its
  /// predictions feed a secant that stops at 0.05 kg m^2/s and re-aims that stop at a quarter of
  /// the apex tolerances, and they miss MuJoCo's stances by 1-3 mm/s through the model alone:
  /// at 1e-7 the integration's share of a predicted apex stays below 2e-6 m and 2e-6 m/s
  /// (measured 6e-7 against the internal plant, which integrates the same model at 1e-10:
  /// BipedRun.StanceSearchPredictsTheInternalPlantsApexToItsTolerance), and the search takes
  /// half the time it took at the plant's 1e-10 (slipstep_bench_execution, the biped's rows).
  double prediction_tolerance = 1e-7;
  double trunk_feedback = 0.0;      ///< rad of take-off thigh per rad of trunk pitch at touch-down
  double trunk_pitch = 0.0;         ///< stance: trunk angle at take-off (0 upright)
  /// Stance outputs (path, trunk, swing leg): e'' + kd e' + kp e = 0.
  PdGains stance_gains{400.0, 40.0};
  double start_thigh = 0.35;        ///< landing leg at the first apex, thigh
  double start_shank = -0.35;      ///< landing leg at the first apex, shank
  /// Share of the CoM's vertical velocity the landing foot's velocity relative to the CoM
  /// cancels at touch-down (1: foot at rest in W, eq 33; 0: the foot descends with the CoM and
  /// only its horizontal velocity is zero). Below 1 because the leg is almost straight at l0
  /// (hip to foot 0.96 m at most, l0 = 1 m from the CoM): a foot rising toward the CoM at
  /// touch-down has to come from beyond the leg's reach.
  double foot_rest_fraction = 0.3;
};

/// One recorded sample of a run (every record_dt): the full state and the phase.
struct RunSample {
  int step = 0;
  bool stance = false;  ///< false: flight before step's touch-down
  int stance_leg = -1;  ///< 0 left, 1 right, -1 flight
  double t = 0.0;
  Eigen::VectorXd q, qd;
};

/// Checks the model is the floating 5-link biped with two point feet (links trunk, thigh_l,
/// shank_l, thigh_r, shank_r; contacts foot_l, foot_r; 4 actuated joints). "" or the reason.
[[nodiscard]] std::string runSupports(const multibody::Robot& robot);

/// Executes \p steps (a plan's jumps made for \p slip) on the biped \p robot over \p terrain
/// with alternating legs. Throws std::invalid_argument when runSupports refuses the model
/// or steps is empty or infeasible; everything that happens in simulation is a status.
[[nodiscard]] ExecutionResult executeRun(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                         const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                         const ExecutorOptions& options);

/// As above with the running postures and, when \p trace is not null, every recorded sample.
[[nodiscard]] ExecutionResult executeRun(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                         const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                         const ExecutorOptions& options, const RunPostures& postures,
                                         std::vector<RunSample>* trace);

}  // namespace slipstep::execution::garofalo5
