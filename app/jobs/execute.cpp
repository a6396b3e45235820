#include "jobs/jobs.hpp"

#include <slipstep/terrain/segmentation.hpp>

namespace slipstep::app::jobs {

void setForbidden(const terrain::Terrain& t, execution::ExecutorOptions& o) {
  const terrain::Segmentation seg = terrain::segment(t);
  for (const auto& f : seg.forbidden) o.forbidden.push_back(dynamics::Range{f.from, f.to});
}

execution::ExecutionResult execute(const ExecuteInput& in) {
  const terrain::Terrain terrain(in.terrain);
  execution::ExecutorOptions o;
  o.correct_touchdown = o.correct_takeoff = in.corrections;
  setForbidden(terrain, o);
  return execution::executePlan(in.robot, terrain, in.plan.slip, in.plan.steps, o);
}

}  // namespace slipstep::app::jobs
