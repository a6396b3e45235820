#include "commands.hpp"

#include <slipstep/io/execution_codec.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <slipstep/io/model_json.hpp>
#include <slipstep/render/execution_svg.hpp>
#include <slipstep/render/plan_svg.hpp>
#include "svg_view.hpp"
#include <slipstep/planner/planner.hpp>

#include <slipstep/io/plan_codec.hpp>

namespace slipstep::app {

using io::Json;
namespace {

class PlanCommand final : public Command {
 public:
  explicit PlanCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "plan", "Plan a sequence of jumps over a terrain and write the plan (slipstep.plan/1). "
                "Flags override the request's fields.");
    const planner::PlannerOptions defaults;
    app_->add_option("REQUEST", request_file_, "plan request JSON (docs/INTERFACE.md, the plan request)")
        ->check(CLI::ExistingFile);
    app_->add_option("-o,--output", output_, "write the plan here (default: stdout)");
    app_->add_option("--svg", svg_, "draw the plan on the terrain (SVG)");
    app_->add_flag("--svg-true-aspect", svg_true_aspect_, kSvgTrueAspectHelp);
    app_->add_option("--svg-x-range", svg_x_range_, kSvgXRangeHelp);
    app_->add_option("--trajectory", trajectory_,
                     "also write the SLIP's motion here: CSV (.csv) or JSON (.json): time, step, phase, CoM and its "
                     "velocity, leg length and angle, foot, actuator (docs/INTERFACE.md section 8)");
    app_->add_option("--trajectory-rate", trajectory_rate_, "samples per second of --trajectory, in (0, 10000]")
        ->capture_default_str();
    app_->add_option("--terrain", terrain_file_, "terrain document (replaces the request's terrain)");
    app_->add_option("--x", x_, "start apex x [m]");
    app_->add_option("--y", y_, "start apex height [m]");
    app_->add_option("--vx", vx_, "start apex forward speed [m/s]");
    app_->add_option("--goal", goal_, "goal x [m]: reached when a foothold lies at or beyond it");
    auto dflt = [](auto v) { return " (default " + std::string(v) + ")"; };
    app_->add_option("--algorithm", algorithm_,
                     "graph | algorithm1 | ompl:rrt | ompl:kpiece | ompl:sst" + dflt(toString(defaults.algorithm)));
    app_->add_option("--gait", gait_, "symmetric | variable" + dflt(toString(defaults.gait)));
    app_->add_option("--cost", cost_, "steps | distance | effort | margin" + dflt(toString(defaults.cost)));
    app_->add_option("--horizon", horizon_,
                     "perception range D [m], >= 0.5: plan with a receding horizon (default: plan globally)");
    app_->add_option("--time-limit", time_limit_,
                     "wall-clock limit [s], in (0, 3600]" + dflt(CLI::detail::to_string(defaults.time_limit)));
    app_->add_option("--seed", seed_, "random seed of the OMPL planners" + dflt(std::to_string(defaults.seed)));
    app_->add_option("--resolution", resolution_,
                     "candidate foothold spacing [m], in [0.01, 10]" + dflt(CLI::detail::to_string(defaults.resolution)));
    app_->add_option("--foothold-margin", foothold_margin_,
                     "keep footholds this far inside their allowed stretch beyond the terrain's rules [m], in [0, 1] "
                     "(room for the robot's foothold error; default 0)");
    app_->add_option("--riser-clearance", riser_clearance_,
                     "no foothold within this many times an up-step's height before the step, in [0, 100] (the foot "
                     "taking off there meets the riser; default 0)");
    app_->add_option("--drop-clearance", drop_clearance_,
                     "no foothold whose heel (a point foot: the foothold) lies within this many times a down-step's "
                     "height after the step, in [0, 100] (the foot landing there meets the upper piece's corner; "
                     "default 0)");
    app_->add_flag("--compact", compact_, "print JSON on one line");
    // Usage errors, reported as such (parse time, not run time).
    app_->callback([this] { view_ = svgView("--svg", svg_, svg_true_aspect_, svg_x_range_); });
    app_->footer(exitCodesFooter("the goal is reached; the plan is written",
                                 "the goal is not reached (status partial or infeasible); the plan, with what was "
                                 "found and why it stopped, is still written"));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    Json j = request_file_.empty() ? Json::object() : io::readRequestFile(request_file_);
    const std::string base_dir =
        request_file_.empty() ? "" : std::filesystem::path(request_file_).parent_path().string();
    if (terrain_file_) {
      j.erase("terrain");
      j["terrain_file"] = std::filesystem::absolute(*terrain_file_).string();
    }
    if (x_ || y_ || vx_) {
      if (!j.contains("start") || !j["start"].is_object()) j["start"] = Json::object();
      if (!j["start"].contains("apex") || !j["start"]["apex"].is_object())
        j["start"]["apex"] = {{"x", 0.0}};
      if (x_) j["start"]["apex"]["x"] = *x_;
      if (y_) j["start"]["apex"]["y"] = *y_;
      if (vx_) j["start"]["apex"]["vx"] = *vx_;
    }
    if (goal_) j["goal"] = {{"x", *goal_}};
    auto planner = [&]() -> Json& {
      if (!j.contains("planner") || !j["planner"].is_object()) j["planner"] = Json::object();
      return j["planner"];
    };
    if (algorithm_) planner()["algorithm"] = *algorithm_;
    if (gait_) planner()["gait"] = *gait_;
    if (cost_) planner()["cost"] = *cost_;
    if (horizon_) planner()["horizon"] = *horizon_;
    if (time_limit_) planner()["time_limit"] = *time_limit_;
    if (seed_) planner()["seed"] = *seed_;
    if (resolution_) planner()["resolution"] = *resolution_;
    if (foothold_margin_) planner()["foothold_margin"] = *foothold_margin_;
    if (riser_clearance_) planner()["riser_clearance"] = *riser_clearance_;
    if (drop_clearance_) planner()["drop_clearance"] = *drop_clearance_;

    std::optional<io::PlanModel> model;
    io::PlanModel m;
    const planner::PlanRequest req = io::readPlanRequest(j, base_dir, nullptr, &m);
    bool biped = false;  // the drawing's SLIP legs alternate left and right
    if (!m.name.empty() && !svg_.empty())
      biped = render::modelLegs(io::loadModelFile(m.file).model).names.size() == 2;
    if (!m.name.empty()) {
      // The plan names its model's file relative to the folder it is written to, so that
      // `slipstep execute PLAN` finds it without --model wherever the two are moved together;
      // on stdout the plan's folder is unknown, and the file is named by its absolute path.
      const std::filesystem::path abs = std::filesystem::absolute(m.file).lexically_normal();
      m.file = output_.empty() ? abs.string()
                               : abs.lexically_relative(std::filesystem::absolute(output_).parent_path()).string();
      model = m;
    }
    if (trajectory_) {  // checked before any work
      const std::string ext = std::filesystem::path(*trajectory_).extension().string();
      if (ext != ".csv" && ext != ".json")
        throw UsageError("--trajectory: must name a .csv or a .json file, not '" + *trajectory_ + "'");
    }
    if (!(trajectory_rate_ > 0.0 && trajectory_rate_ <= 1e4))
      throw UsageError("--trajectory-rate: must be in (0, 10000] samples per second");
    const planner::Plan plan = planner::plan(req);
    const Json doc = model ? io::planToJson(plan, req, *model) : io::planToJson(plan, req);
    const std::string text = doc.dump(compact_ ? -1 : 2) + "\n";
    if (output_.empty()) std::cout << text;
    else writeTextFile(output_, text);
    if (trajectory_) {
      const std::string ext = std::filesystem::path(*trajectory_).extension().string();
      const auto samples = io::planTrajectory(plan.steps, req.slip.g, 1.0 / trajectory_rate_);
      writeTextFile(*trajectory_, ext == ".csv" ? io::planTrajectoryToCsv(samples)
                                                : io::planTrajectoryToJson(samples, 1.0 / trajectory_rate_).dump() + "\n");
    }
    if (!svg_.empty()) {
      const planner::World world(req.terrain, req.slip, req.options.resolution, req.options.foothold_margin,
                                 req.options.riser_clearance);
      render::PlanPlotOptions po;
      po.terrain.view = view_;
      po.draw.alternate_legs = biped;
      writeTextFile(svg_, render::planSvg(world, plan, req.start, req.goal_x, po));
    }
    std::cerr << "slipstep plan: " << toString(plan.status) << ", " << plan.steps.size()
              << " steps, cost " << plan.cost << ", " << plan.stats.time_ms << " ms: "
              << doc["message"].get<std::string>() << "\n";
    return plan.status == planner::PlanStatus::reached ? kExitOk : kExitInfeasible;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string request_file_, output_, svg_;
  bool svg_true_aspect_ = false;
  std::optional<std::string> svg_x_range_;
  render::SvgView view_;
  std::optional<std::string> trajectory_;
  double trajectory_rate_ = 100.0;
  std::optional<std::string> terrain_file_, algorithm_, gait_, cost_;
  std::optional<double> x_, y_, vx_, goal_, horizon_, time_limit_, resolution_, foothold_margin_, riser_clearance_,
      drop_clearance_;
  std::optional<std::uint64_t> seed_;
  bool compact_ = false;
};

}  // namespace

std::unique_ptr<Command> makePlanCommand(CLI::App& parent) {
  return std::make_unique<PlanCommand>(parent);
}

}  // namespace slipstep::app
