#include "jobs/method_params.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>

#include <slipstep/common/field_error.hpp>
#include <slipstep/common/format.hpp>
#include <slipstep/io/campaign_codec.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/file_access.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/strict_json.hpp>
#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/segmentation.hpp>

namespace slipstep::app::jobs {

using common::FieldError;
using io::Json;

Json segmentParams(const Json& params, const MethodLimits& limits, common::StopToken stop) {
  io::checkFields(params, "", {"terrain", "resolution"});
  if (!params.contains("terrain")) throw FieldError("terrain", "is required");
  const terrain::Terrain t = io::terrainFromJson(params["terrain"], "terrain");
  std::optional<double> r;
  if (params.contains("resolution")) {
    r = io::numberAt(params, "resolution", "");
    // The candidates are the answer, built as a document: their number is bounded first.
    const double n = (t.xMax() - t.xMin()) / *r;
    if (*r > 0.0 && n > limits.max_candidates)
      throw FieldError("resolution", "would give ~" + common::formatNumber(n, 3) + " candidate footholds; at most " +
                                            common::formatNumber(limits.max_candidates, 3) +
                                            " in the service (a coarser resolution or a shorter terrain)");
  }
  return io::segmentToJson(t, r, "resolution", stop);
}

// An experiment request: the CLI's request document plus "regulate": "speed" | "height"
// (the subcommand's part). Relative terrain files resolve against the working directory.
io::ExperimentRequest readExperimentParams(const Json& params, const MethodLimits& limits, const std::string& base_dir) {
  if (!params.contains("regulate")) throw FieldError("regulate", "is required: \"speed\" or \"height\"");
  const Json& r = params["regulate"];
  const auto kind = r.is_string() ? regulation::regulationTargetFromString(r.get<std::string>()) : std::nullopt;
  if (!kind) throw FieldError("regulate", "must be \"speed\" or \"height\"");
  io::ExperimentRequest er = io::readExperimentRequest(params, *kind, base_dir);
  if (er.spec.steps > limits.max_experiment_steps)
    throw FieldError("steps", "at most " + std::to_string(limits.max_experiment_steps) + " in the service");
  return er;
}

// An execute request: {plan: <slipstep.plan/1 document>, model: <path>, terrain (optional,
// default the plan's own), corrections (optional bool, default true), gaits, engine ("mujoco",
// the default, or "internal"), replan, trajectory, foot_clearance, guo_controller ("slip", the
// default, or "gaits")}. Relative model paths resolve against the working
// directory.
ExecuteInput readExecuteParams(const Json& params, const MethodLimits& limits, const std::string& base_dir) {
  io::checkFields(params, "", {"plan", "model", "terrain", "corrections", "gaits", "engine", "replan", "trajectory", "foot_clearance",
                                "guo_controller"});
  if (!params.contains("plan") || !params["plan"].is_object())
    throw FieldError("plan", "is required: a slipstep.plan/1 document");
  if (params.contains("model") && !params["model"].is_string())
    throw FieldError("model", "must be the path of a slipstep.model/1 file");
  // Counted before any step is evaluated: the plan's length bounds the execution.
  if (const Json& p = params["plan"]; p.contains("steps") && p["steps"].is_array() &&
                                      p["steps"].size() > limits.max_execute_steps)
    throw FieldError("plan.steps", "has " + std::to_string(p["steps"].size()) + " steps; at most " +
                                          std::to_string(limits.max_execute_steps) + " in the service");
  io::PlanDocument plan = [&] {
    try {
      return io::planFromJson(params["plan"]);
    } catch (const common::FieldError& e) {
      throw FieldError("plan." + e.path(), e.rule());
    }
  }();
  if (plan.steps.empty()) throw FieldError("plan.steps", "the plan has no steps to execute");
  const std::optional<std::string> file =
      params.contains("model") ? std::optional<std::string>(params["model"].get<std::string>()) : std::nullopt;
  std::string model_file;
  multibody::Robot robot = [&] {
    try {
      return io::modelForPlan(plan, base_dir, file, "model", "plan.", &model_file);
    } catch (const common::FieldError& e) {
      throw FieldError(e.path(), e.rule());
    }
  }();
  // The CLI's --gaits / --no-gaits: a file, false for none; absent: the model's conventional file.
  io::GaitLibraryChoice choice;
  if (params.contains("gaits")) {
    const Json& g = params["gaits"];
    if (g.is_string()) choice = {io::GaitLibraryChoice::Mode::file, g.get<std::string>()};
    else if (g.is_boolean() && !g.get<bool>()) choice.mode = io::GaitLibraryChoice::Mode::none;
    else throw FieldError("gaits", "must be the path of a slipstep.gaits/1 file, or false for none");
  }
  std::shared_ptr<const execution::guo4::GaitLibrary> gaits = [&] {
    try {
      return io::gaitLibraryFor(robot, model_file, choice, "gaits");
    } catch (const common::FieldError& e) {
      throw FieldError(e.path(), e.rule());
    }
  }();
  terrain::TerrainSpec ts;
  if (params.contains("terrain")) ts = io::terrainFromJson(params["terrain"], "terrain").spec();
  else if (plan.terrain) ts = *plan.terrain;
  else throw FieldError("terrain", "is required when the plan carries no terrain");
  bool corrections = true;
  if (params.contains("corrections")) {
    if (!params["corrections"].is_boolean()) throw FieldError("corrections", "must be true or false");
    corrections = params["corrections"].get<bool>();
  }
  Engine engine = Engine::mujoco;
  if (params.contains("engine")) {
    const std::optional<Engine> e =
        params["engine"].is_string() ? engineFromString(params["engine"].get<std::string>()) : std::nullopt;
    if (!e) throw FieldError("engine", "must be \"mujoco\" or \"internal\"");
    engine = *e;
  }
  std::optional<double> replan;
  if (params.contains("replan")) {  // {"horizon": m or null}: plan, execute, replan
    const Json& r = params["replan"];
    if (!r.is_object()) throw FieldError("replan", "must be an object {horizon}");
    io::checkFields(r, "replan", {"horizon"});
    if (!r.contains("horizon")) throw FieldError("replan.horizon", "is required (null: the whole terrain)");
    replan = r["horizon"].is_null() ? std::numeric_limits<double>::infinity()
                                    : io::readInRange(r["horizon"], "replan.horizon", {0.5, 1e6, "[0.5, 1e6] m"});
    if (!plan.goal_x || !plan.planner) throw FieldError("plan", "replanning needs the plan's goal and planner");
  }
  ExecuteInput job{std::move(plan), std::move(robot), std::move(ts), corrections, nullptr, Engine::mujoco, std::nullopt};
  job.gait_library = std::move(gaits);
  job.engine = engine;
  job.replan_horizon = replan;
  if (params.contains("foot_clearance"))
    job.foot_clearance = io::readInRange(params["foot_clearance"], "foot_clearance", {0.0, 0.05, "[0, 0.05] m"});
  if (params.contains("guo_controller")) {  // the CLI's --guo-controller
    const Json& g = params["guo_controller"];
    const std::string v = g.is_string() ? g.get<std::string>() : "";
    if (v != "slip" && v != "gaits") throw FieldError("guo_controller", "must be \"slip\" or \"gaits\"");
    job.guo_controller = v == "slip" ? execution::guo4::Controller::slip : execution::guo4::Controller::gaits;
  }
  if (params.contains("trajectory")) {  // {"rate": Hz}: the report keeps the executed motion
    const Json& t = params["trajectory"];
    if (!t.is_object()) throw FieldError("trajectory", "must be an object {rate}");
    io::checkFields(t, "trajectory", {"rate"});
    if (!t.contains("rate")) throw FieldError("trajectory.rate", "is required (samples per second)");
    job.trajectory_dt = 1.0 / io::readInRange(t["rate"], "trajectory.rate", {1e-3, kMaxTrajectoryRate, "[0.001, 1000] Hz"});
  }
  return job;
}

PlanJob readPlanParams(const Json& params, const MethodLimits& limits, io::TerrainFileCache* terrain_files,
                       const std::string& base_dir) {
  io::PlanModel m;
  planner::PlanRequest r = io::readPlanRequest(params, base_dir, terrain_files, &m);
  if (limits.max_plan_time > 0.0) r.options.time_limit = std::min(r.options.time_limit, limits.max_plan_time);
  return PlanJob{std::move(r), m.name.empty() ? std::nullopt : std::optional<io::PlanModel>(m)};
}

// A campaign request: {campaign: <slipstep.campaign/1 document> or campaign_file: <path>,
// out (default out/campaigns/NAME), jobs (1 to 64, default 1), shard ("i/N")}. Relative
// paths resolve against the working directory (a campaign file's models: against its folder).
CampaignJob readCampaignParams(const Json& params) {
  io::checkFields(params, "", {"campaign", "campaign_file", "out", "jobs", "shard"});
  const bool inline_doc = params.contains("campaign"), file = params.contains("campaign_file");
  if (inline_doc == file)
    throw FieldError("campaign", inline_doc ? "give campaign or campaign_file, not both" : "is required (or campaign_file)");
  CampaignJob job{[&] {
    if (inline_doc) return io::readCampaign(params["campaign"], "");
    const std::string f = io::readString(params["campaign_file"], "campaign_file", true);
    const Json doc = [&] {
      try {
        return io::readRequestFile(f);
      } catch (const common::FieldError& e) {
        throw FieldError("campaign_file", f + ": " + e.rule());
      }
    }();
    return io::readCampaign(doc, std::filesystem::path(f).parent_path().string());
  }(), {}};
  job.options.out_dir = params.contains("out") ? io::readString(params["out"], "out", true)
                                               : defaultCampaignOut(job.campaign);
  if (params.contains("jobs")) job.options.jobs = static_cast<unsigned>(io::readInteger(params["jobs"], "jobs", 1, 64));
  if (params.contains("shard")) job.options.shard = io::readShard(io::readString(params["shard"], "shard"), "shard");
  try {  // the service writes there: the same roots as for reading
    io::checkFileAccess(job.options.out_dir);
  } catch (const common::FieldError& e) {
    throw FieldError("out", e.path() + ": " + e.rule());
  }
  return job;
}


}  // namespace slipstep::app::jobs
