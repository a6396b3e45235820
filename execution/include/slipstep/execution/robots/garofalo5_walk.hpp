#pragma once
/// \file
/// Walking runs of the 5-DOF biped under the bipedal-SLIP controllers of Garofalo, Ott and
/// Albu-Schaeffer (section V): from the VLO condition, N steps, with optional pushes.
///
/// Simulation. The plant is the pinned model of the current stance leg (biped_model.hpp):
/// single support M qdd + h = tau (+ push), double support the same model with the front foot
/// held (constrained forward dynamics of multibody). Fixed-step classical RK4
/// (WalkOptions::dt); the controller is continuous (evaluated at every stage) and its
/// discrete state (stance leg, feet, swing spline) changes only at events, which are located
/// inside a step by bisection on the step length to 1e-12 s:
///  - touch-down: the swing foot reaches the ground (y = 0) descending, after it has been
///    lifted above 5 mm -> impact map eq (5) on the pinned model, double support;
///  - take-off: the rear leg's virtual spring reaches its rest length, |x_G - x_rear| = l0 (the
///    SLIP's take-off) -> the front leg becomes the pinned stance leg (exact state map through the
///    absolute angles), a new swing spline;
///  - VLO: the CoM passes over the stance foot in single support (recorded, the Poincare section).
/// Initial condition: the SLIP's VLO state (CoM (0, h), velocity at the section's angle, |v| from
/// the energy) at the fixed point of bipedal_slip's return map (findVloFixedPoint from 0.97 m,
/// 0 rad; that guess if it does not converge) unless given in the options; the posture by a Newton solve of (CoM = (0, h), trunk upright,
/// swing foot at the mid-swing offset under the CoM) on the left-stance pinned model, the rates
/// from the same task Jacobian (swing foot moving with the CoM, trunk at rest).
/// Faults (status, not exceptions; ok = false, fault names the rule, fault_time the time):
/// "normal_force_negative", "friction_cone" (|f_t| > mu f_n), "torque_non_finite" (or a singular
/// task Jacobian), "body_below_ground" (hip, head, knees, or the swing foot before it is armed),
/// "fall" (CoM below fall_height above the stance foot, trunk beyond 1.2 rad, or no touch-down
/// within 3 s). Reaching t_max is not a fault (steps_completed says how far it got).
/// Ground: flat, y = 0. The pushes act at the trunk's CoM, world axes.

#include <slipstep/multibody/model.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/common/stop_token.hpp>
#include <slipstep/execution/robots/garofalo5_control.hpp>

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace slipstep::execution::garofalo5 {

/// A push on the trunk CoM (N, world axes) during [t_start, t_start + duration).
struct Push {
  double t_start = 0;
  double duration = 0.1;
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
};

/// Bounds on one walk's work, checked before it starts: the RK4 steps t_max / dt (each about
/// 15 us on the 5-DOF model, so about half a minute of computing) and the recorded samples
/// t_max / record_dt (about 300 bytes each).
inline constexpr double kMaxWalkIntegratorSteps = 2e6;
inline constexpr double kMaxWalkSamples = 1e6;
inline constexpr double kMinWalkDt = 1e-6;  ///< s: below it t += dt stalls in double precision

struct WalkOptions {
  ControllerKind controller = ControllerKind::feedback_linearisation;
  double k_E = 0.0;  ///< 1/s, energy gain of eq (15), >= 0
  double energy_desired = std::numeric_limits<double>::quiet_NaN();  ///< J; NaN -> slip.energy
  int steps = 30;        ///< touch-downs; the run ends at the VLO after the last one
  double t_max = 60.0;   ///< s, (0, 3600]
  std::vector<Push> pushes;
  double record_dt = 1e-3;  ///< s, sampling of `samples` at the integrator steps (>= 1e-4; <= 0: none)
  ControlGains gains;
  double dt = 5e-4;          ///< s, RK4 step (> 0, <= 0.01)
  double mu = 1.0;           ///< friction coefficient (>= 0; inf: no check)
  double fall_height = 0.6;  ///< m
  /// false: negative normal forces and friction-cone exits are only reported (min_normal_force,
  /// peak_friction_ratio), not faults.
  bool contact_faults = true;
  /// VLO initial condition (m above the foot, rad); NaN -> the SLIP's fixed point.
  double initial_height = std::numeric_limits<double>::quiet_NaN();
  double initial_velocity_angle = std::numeric_limits<double>::quiet_NaN();
  /// Polled at every RK4 step: once set the walk ends with fault "cancelled" (the run so far kept).
  common::StopToken stop;
  /// Called at every touch-down with (steps completed, steps asked); from the walking thread.
  std::function<void(int done, int total)> progress;
};

struct WalkSample {
  double t = 0;
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), com_velocity = Eigen::Vector2d::Zero();  ///< world
  double energy = 0;       ///< robot total energy T + V (J)
  double slip_energy = 0;  ///< SLIP energy at the robot CoM state, what eq (15) regulates (J)
  Eigen::Vector2d spring_left = Eigen::Vector2d::Zero(), spring_right = Eigen::Vector2d::Zero();  ///< virtual springs, 0 off contact
  Eigen::Vector2d grf_left = Eigen::Vector2d::Zero(), grf_right = Eigen::Vector2d::Zero();  ///< ground on robot, N
  /// Joint torques [ankle_l, ankle_r, hip_l, knee_l, hip_r, knee_r] (N m; the floating file's
  /// joint conventions, biped_model.hpp; the ankle of the swing leg is 0).
  Eigen::VectorXd tau;
  int support = 1;  ///< 0 double, 1 left stance, 2 right stance
  double trunk = 0;  ///< trunk angle (rad, CCW from vertical)
  Eigen::Vector2d swing_error = Eigen::Vector2d::Zero();  ///< xi of eq (13), SS (m)
};
struct VloCrossing {
  double t;
  int step;
  double height;          ///< CoM above the stance foot (m)
  double velocity_angle;  ///< atan2(vy, vx) (rad)
  double energy;          ///< SLIP energy at the crossing (J)
};
struct Impact {
  double t;
  int leg;              ///< 0 left, 1 right: the leg touching down
  double energy_lost;   ///< eq (6), J
};
/// A state on the take-off section, the Poincare section of the robot's own return map: just
/// after the rear leg left the ground, in the pinned coordinates of the new stance leg (its foot
/// at the origin of that model's frame). The controller keeps no memory across it (the swing
/// spline is made there, from this state), so a walk started here continues as it would have.
struct TakeoffState {
  double t = 0.0;
  int stance = 0;  ///< 0 left, 1 right (the two pinned models share coordinates)
  Eigen::VectorXd q, qd;
};
struct WalkResult {
  bool ok = false;
  std::string fault;
  double fault_time = 0.0;
  int steps_completed = 0;
  std::vector<WalkSample> samples;
  std::vector<VloCrossing> vlo;
  std::vector<Impact> impacts;
  std::vector<TakeoffState> takeoffs;  ///< every take-off, after the switch of stance leg
  Eigen::VectorXd peak_torque;  ///< |tau| max per joint, order of WalkSample::tau
  double min_normal_force = 0.0;
  double peak_friction_ratio = 0.0;
  double t_final = 0.0;
};

/// Simulates a walk of the floating 5-link biped \p model (data/models/garofalo5.json) under the
/// SLIP \p slip. Throws std::invalid_argument("field: rule") on invalid options or model.
[[nodiscard]] WalkResult simulateWalk(const multibody::Model& model, const bipedal_slip::BipedalSlipParams& slip,
                                      const WalkOptions& options);

/// The same walk started on the take-off section at \p start (start.t is the walk's t = 0) instead
/// of the VLO: the robot's return map is start -> result.takeoffs[0] (Newton on it for the
/// fixed points: tests/execution/test_biped_fixed_points.cpp). The initial-condition options
/// are not used; the first VLO entry is the first crossing.
[[nodiscard]] WalkResult simulateWalkFrom(const multibody::Model& model, const bipedal_slip::BipedalSlipParams& slip,
                                          const WalkOptions& options, const TakeoffState& start);

/// The VLO initial state used by simulateWalk: left-stance pinned q, qd (foot at the origin).
struct InitialState {
  bool ok = false;
  Eigen::VectorXd q, qd;
  double height = 0.0, velocity_angle = 0.0;
};
[[nodiscard]] InitialState vloInitialState(const Model& biped, const bipedal_slip::BipedalSlipParams& slip,
                                           const WalkOptions& options);

}  // namespace slipstep::execution::garofalo5
