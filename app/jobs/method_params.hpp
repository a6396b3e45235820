#pragma once
/// \file
/// The params documents of the contract's methods (docs/INTERFACE.md section 14), read into the
/// use cases' inputs: one reader per method, shared by the JSON-RPC service and the Python
/// package, so that both take the same documents with the same rules and messages. Every error
/// is a common::FieldError naming the field and the rule (the service answers it -32602).
/// Relative paths inside a document (terrain_file, model, gaits) resolve against `base_dir`
/// ("": the working directory, as the service has it; Python passes a request file's folder).

#include <cstddef>
#include <optional>
#include <string>

#include <slipstep/common/stop_token.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/terrain_json.hpp>

#include "jobs/jobs.hpp"

namespace slipstep::app::jobs {

/// What a front end bounds before any work starts.
struct MethodLimits {
  double max_candidates = 2e5;           ///< candidate footholds a `segment` answer may list
  std::size_t max_execute_steps = 1000;  ///< steps of a plan `execute` runs
  int max_experiment_steps = 10000;      ///< steps of an `experiment`
  double max_plan_time = 0.0;            ///< > 0: a cap on a plan's time_limit [s]
};

/// `segment`: {terrain, resolution?} -> the segmentation document (io::segmentToJson).
[[nodiscard]] io::Json segmentParams(const io::Json& params, const MethodLimits& limits, common::StopToken stop = {});

/// `plan`: a plan request, and the robot model it names, if any (the plan document records it).
struct PlanJob {
  planner::PlanRequest request;
  std::optional<io::PlanModel> model;
};
[[nodiscard]] PlanJob readPlanParams(const io::Json& params, const MethodLimits& limits,
                                     io::TerrainFileCache* terrain_files = nullptr, const std::string& base_dir = "");

/// `experiment`: the CLI's request document plus "regulate": "speed" | "height".
[[nodiscard]] io::ExperimentRequest readExperimentParams(const io::Json& params, const MethodLimits& limits,
                                                         const std::string& base_dir = "");

/// `execute`: {plan, model?, terrain?, corrections?, gaits?, engine?, replan?}.
[[nodiscard]] ExecuteInput readExecuteParams(const io::Json& params, const MethodLimits& limits,
                                             const std::string& base_dir = "");

/// `campaign`: {campaign | campaign_file, out?, jobs?, shard?}; `out` is checked against the
/// file roots in force (io::checkFileAccess), as it is written.
struct CampaignJob {
  io::Campaign campaign;
  CampaignOptions options;
};
[[nodiscard]] CampaignJob readCampaignParams(const io::Json& params);

}  // namespace slipstep::app::jobs
