#pragma once
/// \file
/// Running plans on the 5-DOF biped (data/models/garofalo5.json, issue 9 item 9): the planner's
/// hopping plans executed with alternating legs on the floating-base model, through the
/// event-driven hybrid simulator, one phase at a time, with the step-to-step correction and
/// the report of the hopper executor (executor.hpp).
///
/// Legs: step i lands on the left foot when i is even, on the right when odd. Per step:
/// - flight (no contact, floating base, 4 motor torques): correctTouchdown from the actual
///   ballistic CoM gives alpha_td. Four outputs are feedback-linearised through the full
///   dynamics (output_tracking.hpp): the landing foot relative to the CoM (2), following a
///   cubic Hermite in time from its take-off value and rate to l0 (cos alpha_td, -sin alpha_td)
///   with rate -v_CoM(T) at the planned touch-down time T (the foot then reaches the planned
///   posture at rest: Tamaddoni eq 33 for a foot point rather than joint cubics); and the other
///   leg's absolute thigh and shank angles, cubics to a tucked posture behind the hip. The
///   trunk is the unactuated coordinate: H about the CoM is conserved, and the trunk angle is
///   what the simulator makes of it (the outputs are relative to the CoM, so the landing
///   posture does not depend on it).
/// - touch-down: at an impact the simulator detects, or at T, where the foot's residual
///   velocity is removed by the impact map (as the hopper executor does);
/// - stance (the stance foot's contact held by the simulator, unilateral): correctTakeoff (and
///   the balanced take-off of the hopper executor) re-solves the active-SLIP closed form from
///   the actual touch-down; outputs the CoM polar coordinates about the foot (l, alpha:
///   Tamaddoni eqs 13-25, following ActiveSlipReference) and the swing leg's absolute thigh and
///   shank angles (cubics from their touch-down values to a forward, tucked take-off posture).
///   The trunk is again the unactuated coordinate: with the CoM prescribed, the moment of the
///   ground force about the CoM, hence H about the CoM, is fixed by the reference (the SLIP's
///   force is radial: H stays nearly constant), so the trunk can only be kept upright by what
///   the legs do to H. What is done about it: the legs scissor (stance leg sweeping back while
///   the swing leg sweeps forward, and the reverse in flight), which keeps the trunk's share of
///   H small; the swing leg's take-off angles can be biased by the trunk's pitch at touch-down
///   (trunk_feedback, off by default: its sign and gain are not tuned). The trunk pitch is in
///   the trace. Known limit: the touch-down impact (foot_rest_fraction < 1) leaves H about the
///   CoM of ~4 kg m^2/s that the stance cannot remove, the trunk pitches back, and late in the
///   first stance the leg nears its singular straight posture (the run stops there: failed).
/// The report (ExecutedStep, ExecutionResult) is filled as by executePlan; the executor name is
/// "biped_running". Faults of the simulator stop the run (status failed, fault and time).
/// Frames: W; units SI; angles of the model's absolute convention (segments CCW from the
/// downward vertical, trunk CCW from the upward vertical).

#include <slipstep/dynamics/tracking/executor.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace slipstep::dynamics {

/// Postures of the running biped (absolute angles, rad) and the trunk feedback.
struct BipedRunPostures {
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
  double omega_guess = 3.0;
  /// Re-aimed stance attempts per step (the goal shifted by the previous attempt's apex miss);
  /// 0: the closed form's take-off is used as it is.
  int apex_iterations = 3;         ///< rad/s, the search's second point (the first: 0)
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
struct BipedRunSample {
  int step = 0;
  bool stance = false;  ///< false: flight before step's touch-down
  int stance_leg = -1;  ///< 0 left, 1 right, -1 flight
  double t = 0.0;
  Eigen::VectorXd q, qd;
};

/// Checks the model is the floating 5-link biped with two point feet (links trunk, thigh_l,
/// shank_l, thigh_r, shank_r; contacts foot_l, foot_r; 4 actuated joints). "" or the reason.
[[nodiscard]] std::string bipedRunSupports(const LoadedModel& robot);

/// Executes \p steps (a plan's jumps made for \p slip) on the biped \p robot over \p terrain
/// with alternating legs. Throws std::invalid_argument when bipedRunSupports refuses the model
/// or steps is empty or infeasible; everything that happens in simulation is a status.
[[nodiscard]] ExecutionResult executeBipedRun(const LoadedModel& robot, const terrain::Terrain& terrain,
                                              const SlipParams& slip, const std::vector<Jump>& steps,
                                              const ExecutorOptions& options);

/// As above with the running postures and, when \p trace is not null, every recorded sample.
[[nodiscard]] ExecutionResult executeBipedRun(const LoadedModel& robot, const terrain::Terrain& terrain,
                                              const SlipParams& slip, const std::vector<Jump>& steps,
                                              const ExecutorOptions& options, const BipedRunPostures& postures,
                                              std::vector<BipedRunSample>* trace);

}  // namespace slipstep::dynamics
