#include "slipstep/execution/executor.hpp"

#include "loop/report.hpp"
#include "plants/home_plant.hpp"
#include "robots/tamaddoni3/tamaddoni3.hpp"

#include "slipstep/execution/robots/garofalo5_run.hpp"
#include "slipstep/execution/robots/guo4.hpp"

#include <stdexcept>

namespace slipstep::execution {

std::string_view toString(ExecutionStatus s) {
  switch (s) {
    case ExecutionStatus::tracked: return "tracked";
    case ExecutionStatus::degraded: return "degraded";
    case ExecutionStatus::failed: return "failed";
  }
  return "?";
}

std::string executorSupports(const multibody::Robot& robot) {
  if (isGuoHopper(robot)) return guoExecutorSupports(robot);
  if (bipedRunSupports(robot).empty()) return "";
  const std::string why = tamaddoni3Supports(robot);
  if (why.empty()) return "";
  return why + "; or the 4-link flat-foot hopper (Guo), or the 5-link biped (running)";
}

ExecutionResult executePlan(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                            const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options) {
  if (isGuoHopper(robot)) return executeGuoPlan(robot, terrain, slip, steps, options);
  if (bipedRunSupports(robot).empty()) return executeBipedRun(robot, terrain, slip, steps, options);
  const std::string why = executorSupports(robot);
  if (!why.empty()) throw std::invalid_argument("model: " + why);
  if (steps.empty()) throw std::invalid_argument("steps: the plan has no steps to execute");
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!steps[i].ok() || !steps[i].stance) throw std::invalid_argument("steps[" + std::to_string(i) + "]: not a feasible jump");
  HomePlant plant(HomePlantSetup{robot.model, phaseOptionsFor(options, 0.0)}, terrain);
  ExecutionResult r = executeTamaddoni3(robot, terrain, slip, steps, options, plant);
  r.executor = "slip_synchronisation";
  return r;
}

}  // namespace slipstep::execution
