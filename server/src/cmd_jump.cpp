#include "cmd_jump.hpp"

#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "json_codec.hpp"

namespace slipstep::server {
namespace {

class JumpCommand final : public Command {
 public:
  explicit JumpCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "jump",
        "Evaluate one apex-to-apex map of the active SLIP (closed form) and print the step "
        "object as JSON. Inputs come from REQUEST.json and/or flags (flags win).");
    app_->add_option("request", request_file_,
                     "JSON request: {slip, apex, alpha_td, foothold_height, [alpha_to | l_to]}")
        ->check(CLI::ExistingFile);
    auto* slip = app_->add_option_group("slip", "SLIP parameters (SI units)");
    slip->add_option("--g", g_, "gravity [m/s^2] (default 9.81)");
    slip->add_option("--mass", mass_, "body mass [kg] (default 80)");
    slip->add_option("--k-over-m", k_over_m_, "spring stiffness / mass [1/s^2] (default 100)");
    slip->add_option("--l-k0", l_k0_, "spring rest length [m] (default 0.5)");
    slip->add_option("--l-act0", l_act0_, "actuator rest length [m] (default 0.5)");
    slip->add_option("--actuator-min", act_min_, "lower bound on the eq (3) displacement [m]");
    slip->add_option("--actuator-max", act_max_, "upper bound on the eq (3) displacement [m]");
    slip->add_option("--l-to-min", lto_min_, "lower bound on the take-off leg length [m]");
    slip->add_option("--l-to-max", lto_max_, "upper bound on the take-off leg length [m]");
    auto* state = app_->add_option_group("jump", "The jump");
    state->add_option("--x", x_, "apex x [m] (default 0)");
    state->add_option("--y", y_, "apex height [m]");
    state->add_option("--vx", vx_, "apex forward speed [m/s], > 0");
    state->add_option("--alpha-td", alpha_td_, "touch-down angle [rad], in (0, pi/2)");
    state->add_option("--foothold-height", h_, "ground height at the foothold [m] (default 0)");
    auto* ato = state->add_option("--alpha-to", alpha_to_, "take-off angle [rad] (variable gait)");
    auto* lto = state->add_option("--l-to", l_to_, "take-off leg length [m] (variable gait)");
    ato->excludes(lto);
    app_->add_flag("--compact", compact_, "print JSON on one line");
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    JumpRequest req;
    bool have_apex = false, have_alpha = false;
    if (!request_file_.empty()) {
      std::ifstream in(request_file_);
      if (!in) {
        std::cerr << "slipstep jump: cannot open " << request_file_ << "\n";
        return kExitUsage;
      }
      Json j = Json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded()) {
        std::cerr << "slipstep jump: " << request_file_ << " is not valid JSON\n";
        return kExitUsage;
      }
      readJumpRequest(j, req);
      have_apex = j.is_object() && j.contains("apex");
      have_alpha = j.contains("alpha_td");
    }
    auto set = [](const std::optional<double>& v, double& dst) { if (v) dst = *v; };
    set(g_, req.slip.g);
    set(mass_, req.slip.mass);
    set(k_over_m_, req.slip.k_over_m);
    set(l_k0_, req.slip.l_k0);
    set(l_act0_, req.slip.l_act0);
    set(act_min_, req.slip.actuator.min);
    set(act_max_, req.slip.actuator.max);
    set(lto_min_, req.slip.l_to.min);
    set(lto_max_, req.slip.l_to.max);
    set(x_, req.apex.x);
    set(y_, req.apex.y);
    set(vx_, req.apex.vx);
    set(alpha_td_, req.alpha_td);
    set(h_, req.foothold_height);
    if (alpha_to_) { req.alpha_to = *alpha_to_; req.has_alpha_to = true; req.has_l_to = false; }
    if (l_to_) { req.l_to = *l_to_; req.has_l_to = true; req.has_alpha_to = false; }
    have_apex = have_apex || (y_ && vx_);
    have_alpha = have_alpha || alpha_td_.has_value();
    if (!have_apex) throw InputError("apex", "is required: give it in the request or as --y and --vx");
    if (!have_alpha) throw InputError("alpha_td", "is required: give it in the request or as --alpha-td");
    // Re-validate everything that flags may have changed, through the same readers.
    Json check = {{"apex", toJson(req.apex)}};
    readApex(check["apex"], "apex");
    readSlip(toJson(dynamics::SlipParams(req.slip)), "slip");

    const dynamics::Jump jump = evaluate(req);
    const int indent = compact_ ? -1 : 2;
    if (!jump.ok()) {
      Json out = {{"status", toString(jump.status)}, {"reason", jump.reason}};
      std::cout << out.dump(indent) << "\n";
      std::cerr << "slipstep jump: infeasible (" << toString(jump.status) << "): " << jump.reason
                << "\n";
      return kExitInfeasible;
    }
    std::cout << stepToJson(jump).dump(indent) << "\n";
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string request_file_;
  std::optional<double> g_, mass_, k_over_m_, l_k0_, l_act0_, act_min_, act_max_, lto_min_,
      lto_max_, x_, y_, vx_, alpha_td_, h_, alpha_to_, l_to_;
  bool compact_ = false;
};

}  // namespace

std::unique_ptr<Command> makeJumpCommand(CLI::App& parent) {
  return std::make_unique<JumpCommand>(parent);
}

}  // namespace slipstep::server
