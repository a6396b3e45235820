#include "jobs/jobs.hpp"

#include <slipstep/mujoco/plant.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <chrono>
#include <memory>
#include <mutex>

#include <slipstep/common/field_error.hpp>

namespace slipstep::app::jobs {

std::optional<Engine> engineFromString(std::string_view name) {
  if (name == "mujoco") return Engine::mujoco;
  if (name == "internal") return Engine::internal;
  return std::nullopt;
}

std::string_view toString(Engine e) { return e == Engine::mujoco ? "mujoco" : "internal"; }

execution::PlantFactory plantFactory(Engine engine, double record_dt) {
  if (engine == Engine::internal) return {};
  return [record_dt](const multibody::Robot& robot, const terrain::Terrain& terrain) {
    mujoco::PlantOptions o;
    o.record_dt = record_dt;
    // MuJoCo 2.2.2 documents no thread safety for its XML compiler: campaigns build plants on
    // several threads, so the compile (a few ms against seconds of simulation) is serialised.
    static std::mutex compile;
    std::lock_guard<std::mutex> lock(compile);
    return std::make_unique<mujoco::MujocoPlant>(robot, terrain, o);
  };
}

void setForbidden(const terrain::Terrain& t, execution::ExecutorOptions& o) {
  const terrain::Segmentation seg = terrain::segment(t);
  for (const auto& f : seg.forbidden) o.forbidden.push_back(dynamics::Range{f.from, f.to});
}

execution::Replanner makeReplanner(const terrain::TerrainSpec& terrain, const dynamics::SlipParams& slip, double goal_x,
                                   const planner::PlannerOptions& options, double horizon, common::StopToken stop) {
  auto built = std::make_shared<planner::World>(terrain, slip.spec(), options.resolution, options.foothold_margin,
                                                options.riser_clearance, stop);
  built->keepSolesOnTheirGround(options.sole_back, options.sole_front, options.sole_rise);
  built->keepClearOfDownSteps(options.sole_back, options.sole_rise, options.drop_clearance);
  std::shared_ptr<const planner::World> world = std::move(built);
  auto opts = std::make_shared<planner::PlannerOptions>(options);
  opts->horizon.reset();  // one round, within what the robot sees
  return [world, opts, goal_x, horizon, stop](std::size_t, const dynamics::ApexState& apex) {
    planner::SearchProblem p;
    p.stop = stop;  // a stopped run stops its replanning too
    p.world = world.get();
    p.start = apex;
    p.x_limit = apex.x + horizon;
    p.goal_x = std::min(goal_x, p.x_limit);
    p.options = opts.get();
    p.deadline = planner::Clock::now() + std::chrono::duration_cast<planner::Clock::duration>(
                                            std::chrono::duration<double>(opts->time_limit));
    return planner::planRound(p).steps;
  };
}

execution::ExecutionResult execute(const ExecuteInput& in, const JobControl& control) {
  const terrain::Terrain terrain(in.terrain);
  execution::ExecutorOptions o;
  o.stop = control.stop;
  if (control.progress)
    o.progress = [&control](std::size_t done, std::size_t total) { control.progress(done, total, "steps executed"); };
  o.correct_touchdown = o.correct_takeoff = in.corrections;
  o.tolerance = in.tolerance;
  o.foot_clearance = in.foot_clearance;
  o.guo.gait_library = in.gait_library;
  o.guo.controller = in.guo_controller;
  setForbidden(terrain, o);
  if (in.replan_horizon) {
    if (!in.plan.goal_x || !in.plan.planner)
      throw common::FieldError("plan", "replanning needs the plan's goal and planner (plans written by slipstep plan have both)");
    o.replan = makeReplanner(in.terrain, in.plan.slip, *in.plan.goal_x, *in.plan.planner, *in.replan_horizon, control.stop);
  }
  o.trajectory_dt = in.trajectory_dt;
  return execution::executePlan(in.robot, terrain, in.plan.slip, in.plan.steps, o, plantFactory(in.engine, o.record_dt));
}

io::Json executionReport(const ExecuteInput& in, const execution::ExecutionResult& r) {
  io::Json doc = io::executionToJson(r, in.robot.name);
  if (in.trajectory_dt > 0.0) doc["trajectory"] = io::trajectoryToJson(r, in.robot.model, in.trajectory_dt);
  return doc;
}

}  // namespace slipstep::app::jobs
