#pragma once
/// \file
/// JSON for execution: reading a `slipstep.plan/1` document back into jumps, the execution
/// report `slipstep.execution/1`, and its SVG (the robot's CoM path over the planned SLIP path).

#include <optional>

#include <slipstep/planner/problem.hpp>
#include <string>
#include <vector>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/plan_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kExecutionFormat = "slipstep.execution/1";

/// A plan read back: its slip, its steps re-evaluated by the apex map, and the terrain when
/// the document carries one (plans made for a robot model do).
struct PlanDocument {
  dynamics::SlipParams slip;
  std::string status;
  std::vector<dynamics::Jump> steps;
  std::optional<terrain::TerrainSpec> terrain;
  std::optional<PlanModel> model;  ///< the robot model the plan was made for, if any
  std::optional<double> goal_x;    ///< m, the plan's `goal.x` (plans written by slipstep plan have it)
  std::optional<planner::PlannerOptions> planner;  ///< the plan's `planner` (likewise)
};

/// Reads a `slipstep.plan/1` document. Each step is re-evaluated from its apex, alpha_td,
/// foothold height and alpha_to (jumpWithAlphaTo) and must agree with the stored foothold,
/// touch-down, take-off, l_to and next apex to 1e-9 (absolute, or relative for large values),
/// else a common::FieldError naming steps[i].<field>.
/// Unknown fields (at the top level and in each step) are errors.
PlanDocument planFromJson(const Json& j);

/// The robot to execute `plan` on. `model_file` (a path as the user gave it) when given,
/// else the plan's own model (its file resolved against `plan_dir`). Refuses, naming both, a
/// model whose name differs from the plan's model or whose SLIP template (slipForModel: g,
/// mass, k/m, l_k0, l_act0) differs from the plan's `slip`, and a model the executors do not
/// support. `field` names the option or parameter in errors ("--model" or "model"), and
/// `plan_field` prefixes the plan's own fields ("" for a plan file, "plan." in the service).
/// `file_out`, when given, receives the model file read (where gaitLibraryFor looks).
multibody::Robot modelForPlan(const PlanDocument& plan, const std::string& plan_dir,
                                   const std::optional<std::string>& model_file, const std::string& field,
                                   const std::string& plan_field = "", std::string* file_out = nullptr);

/// The SLIP of a robot model's template for planning: mass, l_k0 = l_act0 = l0 / 2,
/// k_over_m = k / mass, l_to bounds [0.9 l0, min(1.1 l0, 0.97 l_straight)] with l_straight
/// the foot-to-CoM distance of the straight posture (all joint angles zero; the decoupling
/// matrix is singular at full extension), alpha_td bounds [80 deg, 88 deg]: measured on the
/// Tamaddoni 3-link, whose foot scuffs the ground just after take-off (and the simulator
/// stops on the pulling impulse) when the stance sweeps from below 80 deg (tests/execution);
/// [84.4 deg, 85.3 deg] for a flat-foot model (the Guo 4-link: its real-sole gait optimisation
/// solves the step lengths these give, 0.24-0.27 m, and not 0.23 m or less nor 0.28 m). A model
/// that names a `planning_envelope` measured in the plant plans with its touch-down angles and
/// take-off lengths instead (execution::planningEnvelope; docs/INTERFACE.md section 15).
dynamics::SlipSpec slipForModel(const multibody::Robot& robot);


/// The report: format, status, message, model, executor, relaxation, engine, steps[] (with
/// zmp_margin, null for a point foot, and the 4-link's gait commands), totals.
Json executionToJson(const execution::ExecutionResult& r, const std::string& model_name);
/// The columns of an executed trajectory (docs/INTERFACE.md section 10): t, step, phase, then
/// q.NAME and qd.NAME per coordinate (a floating base's base_x, base_y, base_theta, then each
/// joint by its link's name), u.NAME per actuated joint, f.CONTACT.x, .y, .moment per contact (0
/// while it is open), com.x, com.y, com.vx, com.vy.
[[nodiscard]] std::vector<std::string> trajectoryColumns(const multibody::Model& m);
/// The trajectory as CSV: a header of trajectoryColumns, one line per sample (%.17g numbers).
[[nodiscard]] std::string trajectoryToCsv(const execution::ExecutionResult& r, const multibody::Model& m);
/// The trajectory as `slipstep.trajectory/1`: {format, model, dt, columns, rows} (rows in the
/// columns' order; phase as its name).
[[nodiscard]] Json trajectoryToJson(const execution::ExecutionResult& r, const multibody::Model& m, double dt);

/// One instant of a plan's SLIP motion (planTrajectory).
struct SlipSample {
  double t = 0.0;  ///< s from the first apex
  int step = 0;
  const char* phase = "descent";  ///< "descent", "stance", "ascent"
  double x = 0.0, y = 0.0, vx = 0.0, vy = 0.0;  ///< CoM, m and m/s
  double leg_length = 0.0, leg_angle = 0.0;     ///< m; rad, the contract's alpha (from the foot, clockwise from -x)
  double foot_x = 0.0, foot_y = 0.0;            ///< m: the foothold in stance, the leg's end in flight
  double actuator = 0.0;                        ///< m, eq (3) displacement in stance; NaN in flight
};
/// The SLIP's motion through every phase of \p steps, every \p dt seconds from the first apex
/// (and at the last step's next apex): ballistic descent with the leg held at its touch-down
/// angle and length, the closed-form stance (ActiveStance: alpha(t), l(alpha), their rates), the
/// ballistic ascent with the leg at its take-off angle and length.
[[nodiscard]] std::vector<SlipSample> planTrajectory(const std::vector<dynamics::Jump>& steps, double g, double dt);
/// As CSV (header t,step,phase,com.x,com.y,com.vx,com.vy,leg.length,leg.angle,foot.x,foot.y,
/// actuator; nan where undefined) and as `slipstep.plan_trajectory/1` JSON {format, dt,
/// columns, rows} (null where undefined).
[[nodiscard]] std::string planTrajectoryToCsv(const std::vector<SlipSample>& samples);
[[nodiscard]] Json planTrajectoryToJson(const std::vector<SlipSample>& samples, double dt);

/// The report's `engine`: {name, version, time_step (s; null for a variable step), parameters
/// {name: number, [numbers] or text}}.
Json engineJson(const execution::PlantInfo& engine);

}  // namespace slipstep::io
