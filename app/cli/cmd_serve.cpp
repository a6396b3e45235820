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
                     "worker threads for the slow methods (plan, segment, experiment, execute, walk, campaign), 1 to 64")
        ->capture_default_str()
        ->check(integerIn(1, 64));
    app_->add_option("--queue", options_.queue,
                     "requests that may wait for a worker, 1 to 100000; one more is answered busy (-32001 with "
                     "data.retry_after_ms)")
        ->capture_default_str()
        ->check(integerIn<std::size_t>(1, 100000));
    app_->add_option("--max-time", options_.max_time,
                     "seconds after its arrival that any request's work is stopped (-32800; a plan answers its best "
                     "plan), 0.01 to 86400")
        ->capture_default_str()
        ->check(numberIn(0.01, 86400.0));
    app_->add_option("--data-root", options_.data_roots,
                     "a directory requests may name files in (repeatable); a path outside every root, after resolving "
                     "\"..\" and symlinks, is refused (-32602) before it is opened. Default: the working directory");
    app_->footer(
        "Methods (params -> result; relative file paths resolve against the working directory and must lie\n"
        "under a --data-root; docs/INTERFACE.md has the protocol and every limit):\n"
        "  plan        a plan request -> slipstep.plan/1, as 'slipstep plan'\n"
        "  jump        a jump request (apex and alpha_td required) -> the step object, as 'slipstep jump'\n"
        "  segment     {terrain, resolution?} -> {allowed, forbidden[, candidates]}, as 'slipstep segment'\n"
        "  experiment  an experiment request with \"regulate\": \"speed\" | \"height\" and at most 10000 steps\n"
        "              -> slipstep.experiment/1, as 'slipstep experiment speed|height'\n"
        "  execute     {plan (at most 1000 steps), model?, terrain?, corrections?, gaits?, engine?, replan?, foot_clearance?}\n"
        "              -> slipstep.execution/1, as 'slipstep execute'\n"
        "  walk        a walk request -> slipstep.walk/1, as 'slipstep walk'\n"
        "  campaign    {campaign | campaign_file, out?, jobs?, shard?} -> {outcome, summary}, as 'slipstep campaign'\n"
        "  version     -> {name, version, methods}\n"
        "  shutdown    -> null; stops reading, stops all work (-32800), exits\n"
        "Every method but jump, version and shutdown runs on a worker, stoppable by $/cancelRequest, shutdown\n"
        "and --max-time; params.progress_token (a string or an integer) asks execute, walk and campaign for\n"
        "$/progress notifications {token, value: {done, total, message}}, at most 10 per second.\n"
        "Notification:\n"
        "  $/cancelRequest {\"id\"}  stops the request with that id; it answers -32800 with what it had done\n"
        "Responses go to stdout, so the service has no -o,--output; it writes files only where a campaign's\n"
        "out says (under a data root). Logs go to stderr.\n\n" +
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
