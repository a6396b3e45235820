#include "commands.hpp"

#include <iostream>

#include "service/rpc_service.hpp"

namespace slipstep::app {
namespace {

class ServeCommand final : public Command {
 public:
  explicit ServeCommand(CLI::App& parent) {
    // The methods as service/rpc_service.cpp dispatches them (RpcService::Impl::dispatch).
    app_ = parent.add_subcommand(
        "serve", "Run the JSON-RPC 2.0 service: one request per line on stdin, one response per "
                 "line on stdout, logs on stderr. Methods: plan, jump, segment, experiment, execute, "
                 "walk, campaign, version, shutdown; notification $/cancelRequest {\"id\"}.");
    app_->add_option("--max-line", options_.limits.max_line,
                     "longest accepted input line [bytes], 16 to 2^34 (16 GiB); a longer line is skipped and "
                     "answered -32600")
        ->capture_default_str()
        ->check(integerIn<std::size_t>(16, std::size_t{1} << 34));
    app_->add_option("--max-depth", options_.limits.max_depth, "deepest accepted JSON nesting, 2 to 10000")
        ->capture_default_str()
        ->check(integerIn(2, 10000));
    app_->add_option("--workers", options_.workers,
                     "worker threads for the slow methods (plan, experiment, execute, walk, campaign), 1 to 64")
        ->capture_default_str()
        ->check(integerIn(1, 64));
    app_->footer(
        "Methods (params -> result; relative file paths resolve against the working directory;\n"
        "docs/INTERFACE.md has the protocol):\n"
        "  plan        a plan request -> slipstep.plan/1, as 'slipstep plan'; on a worker, cancellable\n"
        "  jump        a jump request (apex and alpha_td required) -> the step object, as 'slipstep jump'\n"
        "  segment     {terrain, resolution?} -> {allowed, forbidden[, candidates]}, as 'slipstep segment'\n"
        "  experiment  an experiment request with \"regulate\": \"speed\" | \"height\" and at most 10000 steps\n"
        "              -> slipstep.experiment/1, as 'slipstep experiment speed|height'; on a worker\n"
        "  execute     {plan, model?, terrain?, corrections?} -> slipstep.execution/1, as 'slipstep execute';\n"
        "              on a worker\n"
        "  walk        a walk request -> slipstep.walk/1, as 'slipstep walk'; on a worker\n"
        "  campaign    {campaign | campaign_file, out?, jobs?, shard?} -> {outcome, summary}, as 'slipstep\n"
        "              campaign'; on a worker, cancellable, $/progress notifications {id, done, total, successes}\n"
        "  version     -> {name, version, methods}\n"
        "  shutdown    -> null; stops reading, cancels the plans and campaigns in flight (-32800), exits\n"
        "Notification:\n"
        "  $/cancelRequest {\"id\"}  stops the plan or campaign with that id; it answers -32800 with what it has\n"
        "Responses go to stdout: the service writes no file, so it has no -o,--output. Logs go to stderr.\n\n" +
        exitCodesFooter("end of input, or a shutdown request (a bad request is answered, never an exit)", ""));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    std::ios::sync_with_stdio(false);
    return runService(0, std::cout, std::cerr, options_);
  }

 private:
  CLI::App* app_ = nullptr;
  ServiceOptions options_;
};

}  // namespace

std::unique_ptr<Command> makeServeCommand(CLI::App& parent) {
  return std::make_unique<ServeCommand>(parent);
}

}  // namespace slipstep::app
