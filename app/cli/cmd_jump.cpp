#include "commands.hpp"

#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::app {

using io::Json;
namespace {

class JumpCommand final : public Command {
 public:
  explicit JumpCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "jump",
        "Evaluate one apex-to-apex map of the active SLIP (closed form) and write the step "
        "object as JSON. Inputs come from REQUEST and/or flags (flags win).");
    app_->add_option("REQUEST", request_file_,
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
    slip->add_option("--alpha-td-min", atd_min_, "lower bound on the touch-down angle [rad]");
    slip->add_option("--alpha-td-max", atd_max_, "upper bound on the touch-down angle [rad]");
    slip->add_option("--t-stance-min", ts_min_, "lower bound on the stance time [s]");
    slip->add_option("--t-stance-max", ts_max_, "upper bound on the stance time [s]");
    slip->add_flag("--unbounded", unbounded_,
                   "leave every bound open (null) unless a bound flag sets it; absent bounds otherwise take "
                   "their physical defaults (docs/INTERFACE.md)");
    auto* state = app_->add_option_group("jump", "The jump: its apex, touch-down and take-off (flags win over REQUEST)");
    state->add_option("--x", x_, "apex x [m] (default 0)");
    state->add_option("--y", y_, "apex height [m]");
    state->add_option("--vx", vx_, "apex forward speed [m/s], > 0");
    state->add_option("--alpha-td", alpha_td_, "touch-down angle [rad], in (0, pi/2)");
    state->add_option("--foothold-height", h_, "ground height at the foothold [m] (default 0)");
    state->add_option("--alpha-to", alpha_to_, "take-off angle [rad] (variable gait; not with --l-to)");
    state->add_option("--l-to", l_to_, "take-off leg length [m] (variable gait; not with --alpha-to)");
    app_->add_option("-o,--output", output_, "write the result here (default: stdout)");
    app_->add_flag("--compact", compact_, "print JSON on one line");
    app_->footer(exitCodesFooter("the jump is feasible; the step object is written",
                                 "the jump is infeasible; the object with its status is still written and the "
                                 "reason is on stderr"));
    // Checked here rather than with CLI11's excludes(), whose message is CLI11's ("--alpha-to
    // excludes --l-to", or "At Most 1 required but received 2" for an option group).
    app_->callback([this] {
      if (alpha_to_ && l_to_)
        throw UsageError("--alpha-to and --l-to exclude each other (give one take-off choice)");
    });
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    // Flags are laid over the request document and the result goes through the same reader
    // as a file or a service request: one set of validation rules, one set of messages.
    Json j = request_file_.empty() ? Json::object() : io::readRequestFile(request_file_);
    auto put = [](Json& obj, const char* key, const std::optional<double>& v) {
      if (v) obj[key] = *v;
    };
    auto sub = [&](const char* key) -> Json& {
      if (!j.contains(key) || !j[key].is_object()) j[key] = Json::object();
      return j[key];
    };
    if (g_ || mass_ || k_over_m_ || l_k0_ || l_act0_ || act_min_ || act_max_ || lto_min_ || lto_max_ || atd_min_ ||
        atd_max_ || ts_min_ || ts_max_ || unbounded_) {
      Json& slip = sub("slip");
      if (unbounded_)
        for (dynamics::SlipBound b : dynamics::kSlipBounds)
          if (!slip.contains(toString(b))) slip[std::string(toString(b))] = nullptr;
      auto bound = [&](const char* key, const std::optional<double>& lo, const std::optional<double>& hi) {
        if (!lo && !hi) return;
        if (!slip.contains(key) || !slip[key].is_object()) slip[key] = Json::object();
        put(slip[key], "min", lo);
        put(slip[key], "max", hi);
        // --unbounded plus one end: the other end is open too, not its default.
        if (unbounded_) for (const char* e : {"min", "max"}) if (!slip[key].contains(e)) slip[key][e] = nullptr;
      };
      bound("alpha_td", atd_min_, atd_max_);
      bound("t_stance", ts_min_, ts_max_);
      put(slip, "g", g_);
      put(slip, "mass", mass_);
      put(slip, "k_over_m", k_over_m_);
      put(slip, "l_k0", l_k0_);
      put(slip, "l_act0", l_act0_);
      bound("actuator", act_min_, act_max_);
      bound("l_to", lto_min_, lto_max_);
    }
    if (x_ || y_ || vx_) {
      Json& apex = sub("apex");
      if (!apex.contains("x")) apex["x"] = 0.0;
      put(apex, "x", x_);
      put(apex, "y", y_);
      put(apex, "vx", vx_);
    }
    put(j, "alpha_td", alpha_td_);
    put(j, "foothold_height", h_);
    if (alpha_to_) { j.erase("l_to"); j["alpha_to"] = *alpha_to_; }
    if (l_to_) { j.erase("alpha_to"); j["l_to"] = *l_to_; }
    if (!j.contains("apex"))
      throw common::FieldError("apex", "is required: give it in the request or as --y and --vx");
    if (!j.contains("alpha_td"))
      throw common::FieldError("alpha_td", "is required: give it in the request or as --alpha-td");

    io::JumpRequest req;
    io::readJumpRequest(j, req);
    const dynamics::Jump jump = evaluate(req);
    const Json out = io::jumpResultToJson(dynamics::SlipParams(req.slip), jump);
    const std::string text = out.dump(compact_ ? -1 : 2) + "\n";
    if (output_.empty()) std::cout << text;
    else writeTextFile(output_, text);
    if (out.contains("message")) std::cerr << "slipstep jump: note: " << out["message"].get<std::string>() << "\n";
    if (!jump.ok()) {
      std::cerr << "slipstep jump: infeasible (" << toString(jump.status) << "): " << jump.reason << "\n";
      return kExitInfeasible;
    }
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string request_file_;
  std::optional<double> g_, mass_, k_over_m_, l_k0_, l_act0_, act_min_, act_max_, lto_min_,
      lto_max_, atd_min_, atd_max_, ts_min_, ts_max_, x_, y_, vx_, alpha_td_, h_, alpha_to_, l_to_;
  std::string output_;
  bool compact_ = false, unbounded_ = false;
};

}  // namespace

std::unique_ptr<Command> makeJumpCommand(CLI::App& parent) {
  return std::make_unique<JumpCommand>(parent);
}

}  // namespace slipstep::app
