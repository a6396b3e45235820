#include "commands.hpp"

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/render/view_html.hpp>

namespace slipstep::app {

using io::Json;
namespace {

class ViewCommand final : public Command {
 public:
  explicit ViewCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "view", "Write one self-contained HTML page (nothing fetched: open it from the file) that draws a plan or an "
                "execution on its terrain: allowed and forbidden stretches, the planned CoM path and footholds, the robot "
                "(or, for a plan, the SLIP) animated with play, pause, a time slider and step jumps, the per-step table "
                "and, for an execution, its errors per step against their tolerances. Pan and zoom; 1:1 by default.");
    app_->add_option("INPUT", input_,
                     "a plan (slipstep.plan/1) or an execution report (slipstep.execution/1; then --plan too)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("-o,--output", output_, "the page to write (.html)")->required();
    app_->add_option("--plan", plan_file_, "with a report: the plan it executed (slipstep.plan/1)")->check(CLI::ExistingFile);
    app_->add_option("--trajectory", trajectory_file_,
                     "with a report: its motion (slipstep.trajectory/1, `execute --trajectory FILE.json`); not needed "
                     "when the report carries its own `trajectory` (the service's and Python's reports on request)")
        ->check(CLI::ExistingFile);
    app_->add_option("--model", model_file_,
                     "the robot model (slipstep.model/1); default: the plan's own model")->check(CLI::ExistingFile);
    app_->add_option("--terrain", terrain_file_, "terrain document (default: the plan's own `terrain`)")
        ->check(CLI::ExistingFile);
    app_->add_option("--rate", rate_, "a plan's animation: frames per second of the SLIP's motion, in [1, 1000]")
        ->capture_default_str();
    app_->add_option("--title", title_, "the page's title (default: made from the inputs)");
    app_->callback([this] {
      if (!(rate_ >= 1.0 && rate_ <= 1000.0)) throw UsageError("--rate: must be in [1, 1000] frames per second");
      if (std::filesystem::path(output_).extension() != ".html")
        throw UsageError("--output: must name a .html file, not '" + output_ + "'");
    });
    app_->footer(exitCodesFooter("the page is written", "(not used)"));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const Json in = io::readRequestFile(input_);
    const std::string format = in.is_object() && in.contains("format") && in["format"].is_string() ? in["format"].get<std::string>() : "";
    render::ViewSources src;
    std::string plan_path;
    Json plan_json;
    if (format == io::kExecutionFormat) {
      if (!plan_file_) throw UsageError("--plan: an execution report carries no plan or terrain; give the plan it executed");
      plan_path = *plan_file_;
      plan_json = io::readRequestFile(plan_path);
      src.report = in;
    } else if (format == "slipstep.plan/1") {
      if (plan_file_) throw UsageError("--plan: INPUT is a plan already");
      if (trajectory_file_) throw UsageError("--trajectory: a plan is animated from its own SLIP motion (see --rate)");
      plan_path = input_;
      plan_json = in;
    } else {
      throw common::FieldError("format", "INPUT must be a slipstep.plan/1 or a slipstep.execution/1 document, not " +
                                             (format.empty() ? std::string("one without a format") : "'" + format + "'"));
    }
    src.plan = io::planFromJson(plan_json);
    if (terrain_file_) src.terrain = io::loadTerrainFile(*terrain_file_).spec();
    else if (src.plan.terrain) src.terrain = *src.plan.terrain;
    else throw common::FieldError("terrain", "the plan carries no terrain (plans made with `model` do); give --terrain");
    std::optional<multibody::Robot> robot;
    if (src.report) {
      robot = io::modelForPlan(src.plan, std::filesystem::path(plan_path).parent_path().string(), model_file_, "--model", "");
      src.robot = &*robot;
      if (trajectory_file_) src.trajectory = io::readRequestFile(*trajectory_file_);
    }
    src.plan_rate = rate_;
    src.title = title_;
    const Json data = render::viewData(src);
    writeTextFile(output_, render::viewHtml(data));
    std::cerr << "slipstep view: wrote " << output_ << " (" << data["kind"].get<std::string>() << ", "
              << data["frames"]["t"].size() << " frames)\n";
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string input_, output_, title_;
  std::optional<std::string> plan_file_, trajectory_file_, model_file_, terrain_file_;
  double rate_ = 100.0;
};

}  // namespace

std::unique_ptr<Command> makeViewCommand(CLI::App& parent) {
  return std::make_unique<ViewCommand>(parent);
}

}  // namespace slipstep::app
