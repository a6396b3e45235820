#include "jobs/jobs.hpp"

#include <slipstep/mujoco/plant.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <mutex>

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

execution::ExecutionResult execute(const ExecuteInput& in) {
  const terrain::Terrain terrain(in.terrain);
  execution::ExecutorOptions o;
  o.correct_touchdown = o.correct_takeoff = in.corrections;
  o.guo.gait_library = in.gait_library;
  setForbidden(terrain, o);
  return execution::executePlan(in.robot, terrain, in.plan.slip, in.plan.steps, o, plantFactory(in.engine, o.record_dt));
}

}  // namespace slipstep::app::jobs
