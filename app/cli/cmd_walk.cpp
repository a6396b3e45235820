#include "commands.hpp"
#include "jobs/jobs.hpp"

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <slipstep/render/walk_svg.hpp>
#include <slipstep/io/walk_codec.hpp>

namespace slipstep::app {

using io::Json;
namespace {

class WalkCommand final : public Command {
 public:
  explicit WalkCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "walk",
        "Walk the 5-DOF biped on the bipedal SLIP with energy control (Garofalo-Ott: feedback "
        "linearisation or multi-priority control), or run the SLIP template alone; writes "
        "slipstep.walk/1 (data/walks/README.md).");
    app_->add_option("REQUEST", request_, "walk request JSON (slipstep.walk_request/1)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("-o,--output", output_, "write the result JSON here (default: stdout)");
    app_->add_option("--svg", svg_, "draw CoM height, virtual spring forces, energy and the VLO section (SVG)");
    app_->add_option("--csv", csv_, "write the trajectory samples (one row per record_dt) here");
    app_->add_option("--controller", controller_, "override: feedback_linearisation | multi_priority | slip");
    app_->add_option("--k-e", k_e_, "override the energy gain k_E [1/s]");
    app_->add_option("--steps", steps_, "override the number of steps");
    app_->add_flag("--compact", compact_, "print JSON on one line");
    app_->footer(exitCodesFooter("the walk completed its steps",
                                 "a fault or a fall stopped the walk; the result, with the fault, is still written"));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    Json j = io::readRequestFile(request_);
    if (controller_) j["controller"] = *controller_;
    if (k_e_) j["k_E"] = *k_e_;
    if (steps_) j["steps"] = *steps_;
    const io::WalkRequest req = io::readWalkRequest(j, std::filesystem::path(request_).parent_path().string());
    const io::WalkRun run = jobs::walk(req);
    const Json summary = io::walkToJson(run);
    const std::string text = summary.dump(compact_ ? -1 : 2) + "\n";
    if (output_.empty()) std::cout << text;
    else writeTextFile(output_, text);
    if (!csv_.empty()) writeTextFile(csv_, io::walkToCsv(run));
    if (!svg_.empty()) writeTextFile(svg_, render::walkSvg(run));
    std::cerr << "slipstep walk: " << summary["status"].get<std::string>() << ", "
              << summary["steps_completed"].dump() << " of " << summary["steps_requested"].dump() << " steps";
    if (!summary["fault"].is_null()) std::cerr << " (" << summary["fault"].get<std::string>() << ")";
    std::cerr << "\n";
    return io::walkSucceeded(run) ? kExitOk : kExitInfeasible;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string request_, output_, svg_, csv_;
  std::optional<std::string> controller_;
  std::optional<double> k_e_;
  std::optional<int> steps_;
  bool compact_ = false;
};

}  // namespace

std::unique_ptr<Command> makeWalkCommand(CLI::App& parent) {
  return std::make_unique<WalkCommand>(parent);
}

}  // namespace slipstep::app
