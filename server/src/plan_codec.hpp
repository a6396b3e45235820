#pragma once
/// \file
/// JSON for planning: the plan request (contract: "Plan request") and `slipstep.plan/1`.

#include <string>

#include <slipstep/planner/problem.hpp>

#include "json_codec.hpp"

namespace slipstep::server {

inline constexpr const char* kPlanFormat = "slipstep.plan/1";

/// Reads a plan request. `base_dir` resolves a relative `terrain_file` (the request file's
/// folder; "" for the working directory). Throws InputError / terrain::TerrainError naming
/// the field and the rule.
planner::PlanRequest readPlanRequest(const Json& j, const std::string& base_dir);

/// The plan document: format, status, message, slip, start, goal, planner, steps, cost, stats.
Json planToJson(const planner::Plan& plan, const planner::PlanRequest& request);

}  // namespace slipstep::server
