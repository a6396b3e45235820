#pragma once
/// \file
/// The Tamaddoni 3-link point-foot hopper's executor ("slip_synchronisation", executor.hpp
/// describes its phases): its hooks of the phase loop (loop/phase_loop.hpp) and its run on a
/// home plant. Private to execution/: callers go through executePlan.

#include <slipstep/execution/executor.hpp>

#include <string>
#include <vector>

namespace slipstep::execution {

class Plant;

/// "" when the 3-link executor can drive \p robot (floating base, three links, two actuated
/// joints, a point foot as contact 0, a nominal posture), else the reason.
[[nodiscard]] std::string tamaddoni3Supports(const multibody::Robot& robot);

/// Runs \p steps on \p plant (the robot's model, contact 0 the foot) with the 3-link hooks.
[[nodiscard]] ExecutionResult executeTamaddoni3(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                                const ExecutorOptions& options, Plant& plant);

}  // namespace slipstep::execution
