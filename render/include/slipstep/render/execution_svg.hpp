#pragma once
/// \file
/// The drawing of an execution: the terrain, the planned SLIP path (sampled closed form and
/// ballistic flights), the robot's CoM path and stick figures at touch-downs and take-offs.

#include <slipstep/execution/executor.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <string>

namespace slipstep::render {

/// Writes the SVG: terrain, the planned SLIP path (sampled closed form and ballistic flights),
/// the robot's CoM path and stick figures at touch-downs and take-offs.
void writeExecutionSvg(const std::string& file, const terrain::TerrainSpec& terrain, const io::PlanDocument& plan,
                       const execution::ExecutionResult& r, const std::string& model_name);

}  // namespace slipstep::render
