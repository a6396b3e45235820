#include "commands.hpp"
#include "jobs/jobs.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>

#include <slipstep/render/execution_svg.hpp>
#include "svg_view.hpp"
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>

namespace slipstep::app {

using io::Json;
namespace {

class ExecuteCommand final : public Command {
 public:
  explicit ExecuteCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "execute", "Execute a plan (slipstep.plan/1) on a robot model (the Tamaddoni 3-link point-foot hopper, the "
                   "Guo 4-link flat-foot hopper or the Garofalo 5-DOF biped, running) in MuJoCo (or the internal hybrid "
                   "simulator) and write the execution report (slipstep.execution/1).");
    app_->add_option("PLAN", plan_file_, "plan JSON (slipstep.plan/1)")->required()->check(CLI::ExistingFile);
    app_->add_option("--model", model_file_,
                     "robot model (slipstep.model/1); default: the plan's own model. Must be the model the plan "
                     "was made for")->check(CLI::ExistingFile);
    app_->add_option("--terrain", terrain_file_, "terrain document (default: the plan's own `terrain`)");
    app_->add_option("-o,--output", output_, "write the report here (default: stdout)");
    app_->add_option("--svg", svg_,
                     "draw the execution (SVG): the robot's CoM path over the planned path, stick figures (a biped's "
                     "legs in two colours), step numbers and bad footholds; under it each step's errors against the "
                     "tolerances");
    app_->add_flag("--svg-true-aspect", svg_true_aspect_, kSvgTrueAspectHelp);
    app_->add_option("--svg-x-range", svg_x_range_, kSvgXRangeHelp);
    app_->add_flag("--no-correction", no_correction_,
                   "fly the planned angles and lengths (no step-to-step correction; 4-link: step lengths from the "
                   "planned, not the achieved, previous foothold)");
    app_->add_option("--foot-clearance", foot_clearance_,
                     "3-link: keep the flight's foot at least this far above the ground it swings over between "
                     "its footholds, lifting the leg mid-flight where needed; biped: keep the swing foot this far "
                     "above the ground under it in stance, bending the swing knee further where needed [m], in "
                     "[0, 0.05]; 0: the plain profiles")
        ->capture_default_str();
    app_->add_option("--gaits", gaits_file_,
                     "4-link: stored gaits (slipstep.gaits/1), rebuilt instead of optimised (a gait it lacks is "
                     "optimised); default: ../gaits/NAME.gaits.json from the folder of the model file NAME.json, "
                     "when it exists (data/models/guo4.json: data/gaits/guo4.gaits.json)")
        ->check(CLI::ExistingFile);
    app_->add_flag("--no-gaits", no_gaits_, "4-link: optimise every gait, read no stored gaits");
    app_->add_option("--guo-controller", guo_controller_,
                     "4-link: slip (SLIP synchronisation about the ankle, the sole held level in flight, as the "
                     "3-link's executor; its envelope is data/envelopes/guo4.envelope.json) or gaits (each step a "
                     "gait optimised by direct shooting, Guo and Macnab's mechanism; no measured envelope)")
        ->capture_default_str();
    app_->add_option("--engine", engine_,
                     "the plant that runs the plan: mujoco (MuJoCo, an engine independent of the controllers; "
                     "default) or internal (the slipstep hybrid simulator)")
        ->default_str("mujoco");
    app_->add_flag("--replan", replan_,
                   "plan, execute, replan: before every flight but the first the robot replans from the apex it "
                   "is on toward the plan's goal, with the plan's planner options (the report lists the replans)");
    app_->add_option("--horizon", horizon_,
                     "with --replan: footholds the robot sees ahead of its apex [m], >= 0.5 (default: the whole "
                     "terrain)");
    app_->add_option("--trajectory", trajectory_,
                     "also write the executed motion here: CSV (.csv) or slipstep.trajectory/1 JSON (.json): time, "
                     "step, phase, coordinates, rates, torques, contact forces, CoM (docs/INTERFACE.md section 10)");
    app_->add_option("--trajectory-rate", trajectory_rate_, "samples per second of --trajectory, in (0, 1000]")
        ->capture_default_str();
    app_->add_flag("--compact", compact_, "print JSON on one line");
    // Checked here rather than with CLI11's excludes(), whose message is CLI11's.
    app_->callback([this] {
      if (gaits_file_ && no_gaits_) throw UsageError("--gaits and --no-gaits exclude each other");
      if (guo_controller_ != "slip" && guo_controller_ != "gaits")
        throw UsageError("--guo-controller: must be slip or gaits, not '" + guo_controller_ + "'");
      if (!jobs::engineFromString(engine_)) throw UsageError("--engine: must be mujoco or internal, not '" + engine_ + "'");
      view_ = svgView("--svg", svg_, svg_true_aspect_, svg_x_range_);
      if (!(foot_clearance_ >= 0.0 && foot_clearance_ <= 0.05))
        throw UsageError("--foot-clearance: must be in [0, 0.05] m");
      if (horizon_ && !replan_) throw UsageError("--horizon: needs --replan");
      if (horizon_ && !(*horizon_ >= 0.5)) throw UsageError("--horizon: must be >= 0.5 m (the perception range D)");
      if (!(trajectory_rate_ > 0.0 && trajectory_rate_ <= jobs::kMaxTrajectoryRate))
        throw UsageError("--trajectory-rate: must be in (0, 1000] samples per second");
      if (trajectory_) {
        const std::string ext = std::filesystem::path(*trajectory_).extension().string();
        if (ext != ".csv" && ext != ".json")
          throw UsageError("--trajectory: must name a .csv or a .json file, not '" + *trajectory_ + "'");
      }
    });
    app_->footer(exitCodesFooter("the plan is tracked",
                                 "the execution is degraded or failed; the report, with the reason, is still written",
                                 "a model other than the one the plan was made for"));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const Json pj = io::readRequestFile(plan_file_);
    const io::PlanDocument plan = io::planFromJson(pj);
    if (plan.steps.empty()) throw common::FieldError("steps", "the plan has no steps to execute");
    terrain::TerrainSpec ts;
    if (terrain_file_) {
      ts = io::loadTerrainFile(*terrain_file_).spec();
    } else if (plan.terrain) {
      ts = *plan.terrain;
    } else {
      throw common::FieldError("terrain", "the plan carries no terrain (plans made with `model` do); give --terrain");
    }
    std::string model_file;
    const multibody::Robot robot = io::modelForPlan(plan, std::filesystem::path(plan_file_).parent_path().string(),
                                                    model_file_, "--model", "", &model_file);
    io::GaitLibraryChoice gaits;
    if (no_gaits_) gaits.mode = io::GaitLibraryChoice::Mode::none;
    else if (gaits_file_) gaits = {io::GaitLibraryChoice::Mode::file, *gaits_file_};
    jobs::ExecuteInput input{plan, robot, ts, !no_correction_, nullptr, jobs::Engine::mujoco, std::nullopt};
    input.gait_library = io::gaitLibraryFor(robot, model_file, gaits, "--gaits");
    input.engine = *jobs::engineFromString(engine_);
    if (replan_) input.replan_horizon = horizon_ ? *horizon_ : std::numeric_limits<double>::infinity();
    if (trajectory_) input.trajectory_dt = 1.0 / trajectory_rate_;
    input.foot_clearance = foot_clearance_;
    input.guo_controller = guo_controller_ == "slip" ? execution::guo4::Controller::slip : execution::guo4::Controller::gaits;
    const execution::ExecutionResult r = jobs::execute(input);
    if (trajectory_) {
      writeTextFile(*trajectory_, std::filesystem::path(*trajectory_).extension() == ".csv"
                                      ? io::trajectoryToCsv(r, robot.model)
                                      : io::trajectoryToJson(r, robot.model, input.trajectory_dt).dump() + "\n");
    }
    const std::string text = io::executionToJson(r, robot.name).dump(compact_ ? -1 : 2) + "\n";
    if (output_.empty()) std::cout << text;
    else writeTextFile(output_, text);
    if (!svg_.empty()) {
      render::ExecutionSvgOptions so;
      so.tolerance = input.tolerance;  // what the run was judged by
      so.view = view_;
      so.legs = render::modelLegs(robot.model);
      render::writeExecutionSvg(svg_, ts, plan, r, robot.name, so);
    }
    std::cerr << "slipstep execute: " << toString(r.status) << ", " << r.steps.size() << " of " << plan.steps.size()
              << " steps: " << r.message << "\n";
    return r.status == execution::ExecutionStatus::tracked ? kExitOk : kExitInfeasible;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string plan_file_, output_, svg_, engine_ = "mujoco", guo_controller_ = "slip";
  bool svg_true_aspect_ = false;
  std::optional<std::string> svg_x_range_;
  render::SvgView view_;
  std::optional<std::string> model_file_, terrain_file_, gaits_file_, trajectory_;
  double trajectory_rate_ = 100.0;
  std::optional<double> horizon_;
  bool no_correction_ = false, compact_ = false, no_gaits_ = false, replan_ = false;
  double foot_clearance_ = execution::ExecutorOptions{}.foot_clearance;
};

}  // namespace

std::unique_ptr<Command> makeExecuteCommand(CLI::App& parent) {
  return std::make_unique<ExecuteCommand>(parent);
}

}  // namespace slipstep::app
