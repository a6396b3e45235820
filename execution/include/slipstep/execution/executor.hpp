#pragma once
/// \file
/// Plan execution on articulated robots: runs a plan's jumps on the articulated model on a
/// plant (plant.hpp: the internal hybrid simulator, or MuJoCo through a PlantFactory), one
/// phase at a time, and says where the robot differs from the plan. executePlan picks the executor of the robot from the registry (registry.hpp:
/// the 3-link point-foot hopper, the 4-link flat-foot hopper of Guo (robots/guo4.hpp), the
/// running 5-link biped (robots/garofalo5_run.hpp)); all run the one phase loop over a Plant
/// (plant.hpp) and fill the same report. What follows describes the 3-link executor.
///
/// Why phase by phase: each controller is fixed at the event that starts its phase (the flight
/// plan at take-off, the stance reference at the actual touch-down), and the hybrid
/// simulator's Controller must be a pure function. So every flight and every stance is its own
/// simulateHybrid run, restarted from the event state of the previous one:
/// - start: at the first planned apex, CoM there with velocity (vx, 0), the links in the
///   model's first nominal posture (absolute angles) with zero absolute rates (H = 0);
/// - flight: correctTouchdown from the actual (ballistic) CoM gives alpha_td; planFlight shapes
///   the leg to touch down at l0 and that angle with the foot at rest (eq 33), lifted
///   mid-flight where the foot would pass within foot_clearance of the ground between its
///   footholds (planFlightClear); the phase ends
///   at the touch-down the plant detects (its impact), near the planned time; past it the
///   touch-down posture is held so a foot short of the ground falls onto it. Nothing puts a
///   foot on the ground: no touch-down within half the flight's time more fails the step;
/// - stance: correctTakeoff from the actual CoM after the impact (variable take-off length,
///   Piovan-Byl IV.B) gives the re-solved closed-form jump, about a pivot shifted along the
///   ground to take out the angular momentum about the CoM (momentum_pivot); StanceController
///   tracks it with
///   the foot contact held by the simulator (unilateral); the phase ends at the reference's
///   take-off time; a foot still on the ground then (a soft contact) is released by holding
///   the posture until the plant lets it go (at most 20 ms, else the step fails).
/// The apex after a take-off is the CoM's ballistic apex (exact: nothing but gravity acts on
/// the CoM in flight); the flight after the last take-off is not simulated.
/// Faults of the simulator (friction cone, limits, body below ground...) stop the run: status
/// failed with the fault and its time. Frames: W; units SI.

#include <slipstep/common/stop_token.hpp>
#include <slipstep/common/format.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/multibody/robot.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/execution/control/correction.hpp>
#include <slipstep/execution/control/flight_control.hpp>
#include <slipstep/execution/control/output_tracking.hpp>
#include <slipstep/execution/plant.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::execution {

/// Tolerances of a tracked execution (the regression tests' absolute tolerances).
struct ExecutionTolerance {
  double foothold = 0.02;      ///< |foothold x error| / l0
  double apex_height = 0.02;   ///< |apex y error| / planned apex height above the next foothold's ground
  double apex_speed = 0.03;    ///< |apex vx error| / planned vx
};

namespace guo4 {
struct GaitLibrary;  // robots/guo4_gait_library.hpp

/// How the 4-link executes a plan (robots/guo4.hpp).
enum class Controller {
  gaits,  ///< each step as a gait optimised by direct shooting (Guo and Macnab's mechanism)
  slip,   ///< SLIP synchronisation about the ankle, the sole held level in flight (the 3-link's executor; default)
};

/// Settings of the 4-link flat-foot executor (robots/guo4.hpp); ignored by the other robots.
struct ExecutorSettings {
  /// Which executor runs the plan; the settings below up to trunk_time are the gaits' only.
  Controller controller = Controller::slip;
  /// Controller::slip: s over which each stance's momentum pivot turns the trunk back toward
  /// its nominal angle (slip_hopper::Layout::trunk_time); 0: angular momentum zero at every
  /// take-off instead, under which the trunk still turns a little every hop.
  double trunk_time = 0.5;
  /// Controller::slip: rad, the sole pitched toe-up as it leaves the ground, bounded so that the
  /// heel stays above it (FlightOptions::toe_pitch): a toe 1 cm before a riser up meets its face
  /// with the sole level (16 of the 4-link campaign's 120 runs ended so). 0: level throughout.
  double toe_pitch = 0.3;
  /// The run's stop (ExecutorOptions::stop, copied in by the executor) for the gait optimisation.
  common::StopToken stop;
  /// Gaits are optimised (and cached) per command rounded to these grids: step length (m),
  /// step height (m), speed (m/s).
  double step_length_grid = 0.01;
  double step_height_grid = 0.005;
  double speed_grid = 0.05;
  /// The gait problem (guo4.hpp, "Which gait"). Default: the real-sole gait: Theta at take-off
  /// (85, 105, 72) deg and touch-down (75, 115, 90) deg (trunk, thigh, shank, absolute), the
  /// robot's own sole, the centre of pressure kept zmp_margin inside it, no lift-off condition
  /// (28). Table II's postures (GaitParams' defaults) put the centre of pressure behind the heel;
  /// GaitProblem::paper and GaitProblem::relaxed (problemSettings) select the paper's problem and
  /// the lengthened-sole study.
  Eigen::Vector3d theta_to = Eigen::Vector3d(85.0, 105.0, 72.0) * (3.14159265358979323846 / 180.0);
  Eigen::Vector3d theta_td = Eigen::Vector3d(75.0, 115.0, 90.0) * (3.14159265358979323846 / 180.0);
  /// m kept between the gait's centre of pressure and the sole's ends (the plant's tracking
  /// error must not tip the foot: 1 cm of the 0.2 m sole).
  double zmp_margin = 0.01;
  /// The paper's lift-off condition F_y(T_st) = 0 (28). Off: the stance ends loaded and the
  /// flight's torques lift the foot (the plant detects the lift-off); on, no posture tried has
  /// a feasible stance on the real sole (guo4.hpp).
  bool liftoff_condition = false;
  /// The sole lengthened by sole_extension (m) at toe and heel for the gait optimisation only
  /// (GaitProblem::relaxed: 0.1); the plant runs the real sole, and the ZMP margin is reported
  /// against it. 0: the real sole.
  double sole_extension = 0.0;
  /// A study, not a check: the internal plant runs the lengthened sole too (the executor's
  /// machinery exercised on the problem its gaits solve; the report's relaxation says so). An
  /// engine plant (MuJoCo) always runs the robot's own sole.
  bool relaxed_plant = false;
  int flight_intervals = 10;
  int stance_intervals = 8;
  /// m: the stance's ankle torque is held where the gait's normal force puts the centre of
  /// pressure at least this far inside the real sole (the feedback must not tip the foot).
  double cop_margin = 0.005;
  /// Joint-space PD about the optimised trajectory (N m / rad, N m s / rad), added to the
  /// piecewise-constant torques; the sum is saturated at the torque limits.
  double kp = 150.0;
  double kd = 15.0;
  /// Use the process-wide gait cache (the gait depends only on the model, the rounded command
  /// and these settings).
  bool shared_cache = true;
  /// Stored gaits (data/gaits/, guo4_gait_library.hpp): a gait the cache lacks and the library
  /// holds (same model, settings and command: gaitKey) is rebuilt from its stored torques,
  /// identical to what the optimisation would return, instead of optimised. Null: none.
  std::shared_ptr<const GaitLibrary> gait_library;
};

/// The named gait problems of the 4-link executor.
enum class GaitProblem {
  real_sole,  ///< the default ExecutorSettings: the re-designed postures on the real sole
  paper,      ///< Table II's postures, the real sole, (28) on, ZMP margin 3 mm: its stance is infeasible
  relaxed,    ///< Table II's postures, the sole lengthened by 0.1 m at each end, no (28), margin 3 mm
};
/// The default settings with \p problem's postures, sole, margin and lift-off condition.
[[nodiscard]] ExecutorSettings problemSettings(GaitProblem problem);
/// "real_sole", "paper", "relaxed".
[[nodiscard]] std::string_view toString(GaitProblem problem);
}  // namespace guo4

/// Plan, execute, replan: the steps to make from step `step` on, planned from the apex the
/// robot is on (ballistic from its take-off, so exactly the apex it will reach); empty: none
/// found, the current plan is kept.
using Replanner = std::function<std::vector<dynamics::Jump>(std::size_t step, const dynamics::ApexState& apex)>;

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
  /// On a plant that holds each torque for a control period (MuJoCo), evaluate every law at
  /// the predicted middle of the period (control/sample_hold.hpp); false: at its start.
  bool midpoint_hold = true;
  PdGains stance_gains{2500.0, 100.0};  ///< CoM polar outputs (eq 24); fast: the stance is ~0.15 s
  PdGains flight_gains{2500.0, 100.0};
  double touchdown_lowering = 0.0;  ///< m, target ground lowered (the foot crosses it before the planned time)
  /// m: the 3-link's flight keeps its foot at least this far above the ground it swings over
  /// between its footholds (a mid-flight lift of the leg when the plain profiles would not:
  /// planFlightClear, control/flight_control.hpp), and the biped's stance its swing foot above
  /// the ground under it (the swing knee bent further mid-stance); 0: the plain profiles.
  double foot_clearance = 0.005;
  /// m: the biped's stance path may add up to this much leg length (either way) to the closed
  /// form's, chosen per stance with the take-off angle so that the next apex's height and speed
  /// can both be aimed at (control/shaped_stance.hpp); 0: the closed form's path, alpha_to the
  /// one knob.
  double stance_extension = 0.03;
  /// The 3-link's stance pivots its closed form about a point shifted along the ground so that
  /// the ground force's moment takes out the angular momentum about the CoM there is at the
  /// touch-down (a ball foot's rolling contact adds some every stance); false: about the foot.
  bool momentum_pivot = true;
  double mu = std::numeric_limits<double>::infinity();  ///< friction coefficient for the simulator's check
  double record_dt = 1e-3;           ///< s, sampling of the recorded CoM path and the force/torque peaks
  /// s; > 0: keep the executed motion (ExecutionResult::trajectory) every this long, taken from
  /// the plant's samples (so never denser than record_dt). 0: none.
  double trajectory_dt = 0.0;
  dynamics::ApexState start_offset{0.0, 0.0, 0.0};  ///< added to the first planned apex (perturbed starts)
  /// Foothold x intervals that must not be touched (the terrain's forbidden stretches).
  std::vector<dynamics::Range> forbidden;
  ExecutionTolerance tolerance;
  multibody::HybridOptions hybrid;  ///< integrator settings; t_end, contact_law, mu, record_dt are set per phase
  guo4::ExecutorSettings guo;  ///< the 4-link flat-foot executor only
  /// Set: closed loop. Called before the flight of every step but the first; the steps it
  /// returns replace the plan from that step on, and the step is judged against them.
  Replanner replan;
  /// Polled at every torque evaluation of the plant and in the 4-link's gait optimisation:
  /// once set, the run ends failed ("step i: cancelled") with the steps it finished.
  common::StopToken stop;
  /// Called after every executed step with (steps done, steps planned); from the executing thread.
  std::function<void(std::size_t done, std::size_t total)> progress;
};

enum class ExecutionStatus { tracked, degraded, failed };
[[nodiscard]] std::string_view toString(ExecutionStatus s);

/// Peak |torque| of one actuated joint over a step (flight before it and its stance).
struct JointTorquePeak {
  std::string joint;  ///< link name of the joint
  double peak = 0.0;  ///< N m
  double limit = std::numeric_limits<double>::infinity();  ///< max(|tau_min|, |tau_max|), inf: none
};

/// One call of ExecutorOptions::replan.
struct ReplanRecord {
  int step = 0;              ///< made before this step's flight
  dynamics::ApexState apex;  ///< the apex it planned from
  bool replaced = false;     ///< false: no plan found from there, the current one was kept
  int steps = 0;             ///< steps of the new plan (0: none)
  /// m, the new plan's foothold for this step minus the old plan's (0 when not replaced).
  double foothold_shift = 0.0;
};

/// What one planned step became.
/// How far an executed step got: a failed step stops at one of these, and the report writes
/// null for every quantity of what it did not reach (docs/INTERFACE.md, section 10).
enum class StepReached {
  start,       ///< failed before its apex was sensed (preparing the step, the start state)
  apex,        ///< the apex sensed; the flight (or its setup) failed before a touch-down
  touch_down,  ///< touched down; the stance (or the release) failed before the take-off
  take_off,    ///< took off: every quantity of the step, its next apex the ballistic one
};

[[nodiscard]] std::string_view toString(StepReached r);

struct ExecutedStep {
  int index = 0;
  StepReached reached = StepReached::start;
  dynamics::ApexState apex_planned, apex_achieved;  ///< the apex the step starts from
  dynamics::Foothold foothold_planned, foothold_achieved;
  double alpha_td_planned = 0.0, alpha_td_applied = 0.0, alpha_td_achieved = 0.0;  ///< rad
  double alpha_to_planned = 0.0, alpha_to_applied = 0.0, alpha_to_achieved = 0.0;  ///< rad
  double l_td_achieved = 0.0, l_to_achieved = 0.0;  ///< m, CoM to foot
  StepCorrection correction;
  dynamics::ApexState next_apex_planned, next_apex_achieved;
  /// The controller's own simulation of the stance it chose (the biped's stance search, on the
  /// internal model): the apex it predicted. NaN: no such prediction (the 3-link's closed-form
  /// prediction is correction.next_apex_predicted).
  dynamics::ApexState next_apex_model_predicted{std::numeric_limits<double>::quiet_NaN(),
                                                std::numeric_limits<double>::quiet_NaN(),
                                                std::numeric_limits<double>::quiet_NaN()};
  double t_touchdown = 0.0, t_takeoff = 0.0;  ///< s
  /// s, when the flight controller expected the touch-down (its prediction; the touch-down is
  /// the plant's: t_touchdown). NaN: no prediction.
  double t_touchdown_expected = std::numeric_limits<double>::quiet_NaN();
  /// s, when the stance controller planned the take-off (NaN: no plan); t_takeoff is the plant's.
  double t_takeoff_expected = std::numeric_limits<double>::quiet_NaN();
  /// m, the flight's lift of the foot toward the CoM at mid-flight (the 3-link's foot
  /// clearance; 0: none). NaN: no such flight (no flight planned, or another executor).
  double flight_lift = std::numeric_limits<double>::quiet_NaN();
  /// m, the 3-link's stance pivot ahead of its foot (ExecutorOptions::momentum_pivot; 0: none).
  double pivot_shift = 0.0;
  /// m, the biped's stance path extension at the symmetric take-off angle (its second stance
  /// knob, shaped_stance.hpp; 0: none or another executor).
  double stance_extension = 0.0;
  /// rad, the biped's swing knee bent further mid-stance so the swing foot clears the ground
  /// under it by foot_clearance (0: none or another executor).
  double swing_lift = 0.0;
  double impact_energy = 0.0;                 ///< J lost at the touch-down impact
  double early_liftoff = 0.0;                 ///< s the contact left before the planned take-off (0: none)
  std::vector<JointTorquePeak> torques;
  double min_normal_force = 0.0;   ///< N over the stance samples
  double peak_friction_use = 0.0;  ///< max |ft| / fn over the stance samples
  double max_stance_error = 0.0;   ///< max |l - l_ref| (m) over the stance samples
  /// Flat foot: minimum over the stance samples (normal force above 1% of the weight) of the
  /// distance from the centre of pressure (ZMP) to the nearest edge of the robot's sole (m;
  /// negative: outside). NaN for a point foot.
  double zmp_margin = std::numeric_limits<double>::quiet_NaN();
  /// 4-link: the gait's commands (rounded to the settings' grids): step length and height from
  /// the achieved previous foothold to the planned one (m), speed (m/s); NaN for the 3-link.
  double step_length_command = std::numeric_limits<double>::quiet_NaN();
  double step_height_command = std::numeric_limits<double>::quiet_NaN();
  double speed_command = std::numeric_limits<double>::quiet_NaN();
  double gait_cost = std::numeric_limits<double>::quiet_NaN();  ///< 4-link: (32) of the gait, flight + stance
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

/// One recorded stance sample of a flat foot (4-link executor): the state, the applied torques
/// (actuated order) and the ground reaction on the sole.
struct ContactSample {
  int step = 0;
  double t = 0.0;                 ///< s
  Eigen::VectorXd q, qd, u;
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< N, in W, on the robot
  double moment = 0.0;            ///< N m about the sole's reference point (the ankle), CCW
  double cop = std::numeric_limits<double>::quiet_NaN();  ///< m from the ankle toward the toe
};

/// Which phase a trajectory sample belongs to: the flight to a touch-down, the stance, or the
/// release (the foot still held after the planned take-off, until the plant lets it go).
enum class TrajectoryPhase { flight, stance, release };
[[nodiscard]] std::string_view toString(TrajectoryPhase p);

/// One instant of the executed motion, as the plant recorded it.
struct TrajectorySample {
  double t = 0.0;  ///< s
  int step = 0;    ///< the plan step under way
  TrajectoryPhase phase = TrajectoryPhase::flight;
  Eigen::VectorXd q, qd;  ///< the model's coordinates and rates (floating base: x, y, theta first)
  Eigen::VectorXd u;      ///< N m, the commanded joint torques (model.actuatedDofs() order)
  std::vector<multibody::ContactForce> forces;  ///< one per closed contact
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), com_velocity = Eigen::Vector2d::Zero();  ///< m, m/s in W
};

struct ExecutionResult {
  ExecutionStatus status = ExecutionStatus::tracked;
  std::string message;
  int first_bad_step = -1;             ///< degraded: first step out of tolerance
  multibody::FaultReason fault = multibody::FaultReason::none;
  double fault_time = std::numeric_limits<double>::quiet_NaN();  ///< s (failed)
  std::vector<ExecutedStep> steps;     ///< steps executed (a failed step is included when it got a touch-down)
  std::vector<Eigen::Vector3d> com_path;  ///< (t, x, y) of the robot's CoM
  std::vector<StickFigure> figures;
  std::vector<ContactSample> contact_path;  ///< 4-link: every recorded stance sample (empty for the 3-link)
  double duration = 0.0;  ///< s simulated
  // totals
  double max_foothold_error_rel = 0.0, max_apex_height_error_rel = 0.0, max_apex_speed_error_rel = 0.0;
  double energy_lost = 0.0;  ///< J, impacts
  double min_zmp_margin = std::numeric_limits<double>::quiet_NaN();  ///< m, over the steps (NaN: point foot)
  std::string executor;  ///< Executor::name(): "slip_synchronisation" (3-link), "guo_slip_synchronisation" (4-link; "guo_shooting" by its gaits), "biped_running"
  std::string relaxation;  ///< what the 4-link executor relaxed ("" when nothing)
  int gaits_optimised = 0;  ///< 4-link: gaits solved in this run (not taken from the cache or rebuilt from the gait library)
  PlantInfo engine;  ///< the plant that ran it (executePlan fills it)
  std::vector<ReplanRecord> replans;  ///< closed loop only (ExecutorOptions::replan)
  /// The motion every ExecutorOptions::trajectory_dt (empty when that is 0).
  std::vector<TrajectorySample> trajectory;
};

/// Why one field of a planning envelope has its value: `field` names it as the `slip` object of
/// a plan request does ("g", "l_to", "alpha_td"...), `why` is a sentence for a person.
struct EnvelopeReason {
  std::string field;
  std::string why;
};

/// The SLIP template and bounds plans for a model must keep so that its executor can run them,
/// with a reason per field it sets (the bounds it leaves open have none).
struct PlanningEnvelope {
  dynamics::SlipSpec spec;
  std::vector<EnvelopeReason> reasons;
};

/// The planning envelope of \p robot: its executor's (registry.hpp), or for a model no
/// executor drives the common one (the model's template; l_to up to just short of the straight
/// leg; alpha_td 80-88 deg, 84.4-85.3 deg for a flat foot as contact 0). When the robot carries
/// a measured envelope that is not empty (multibody::Robot::envelope, `slipstep envelope`), its
/// touch-down angles and take-off lengths replace those, with its file and how it was measured
/// as the reason.
[[nodiscard]] PlanningEnvelope planningEnvelope(const multibody::Robot& robot);

/// Checks that an executor can drive \p robot (the registry's executors, registry.hpp: the
/// 3-link point-foot hopper, the 4-link flat-foot hopper, the 5-link running biped). Returns ""
/// or the first executor's reason followed by what the others drive.
[[nodiscard]] std::string executorSupports(const multibody::Robot& robot);

/// Builds the plant an execution runs on, for \p robot over \p terrain (which outlives it).
/// The execution library knows only its home plant; an engine above it (slipstep::mujoco)
/// passes its own through executePlan.
using PlantFactory =
    std::function<std::unique_ptr<Plant>(const multibody::Robot& robot, const terrain::Terrain& terrain)>;

/// Executes \p steps (a plan's jumps, each ok, steps[i].next_apex == steps[i+1].apex) made for
/// \p slip on \p robot over \p terrain, with the registry's executor that supports \p robot,
/// on the plant \p plant builds (empty: the home hybrid simulator, set up by the executor).
/// The report's `engine` is the plant's info(). Throws std::invalid_argument when no executor
/// supports the model, steps is empty or infeasible, or the options are invalid for the
/// executor; everything that happens in simulation is a status.
[[nodiscard]] ExecutionResult executePlan(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                          const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                          const ExecutorOptions& options = {}, const PlantFactory& plant = {});

}  // namespace slipstep::execution
