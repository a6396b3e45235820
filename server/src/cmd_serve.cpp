#include "cmd_serve.hpp"

#include <iostream>

#include "service/rpc_service.hpp"

namespace slipstep::server {
namespace {

class ServeCommand final : public Command {
 public:
  explicit ServeCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "serve", "Run the JSON-RPC 2.0 service: one request per line on stdin, one response per "
                 "line on stdout, logs on stderr. Methods: plan, jump, segment, version, shutdown; "
                 "notification $/cancelRequest {\"id\"}.");
    app_->add_option("--max-line", options_.limits.max_line, "longest accepted input line [bytes]")
        ->capture_default_str()
        ->check(CLI::Range(std::size_t{16}, std::size_t{1} << 34));
    app_->add_option("--max-depth", options_.limits.max_depth, "deepest accepted JSON nesting")
        ->capture_default_str()
        ->check(CLI::Range(2, 10000));
    app_->add_option("--workers", options_.workers, "threads for plan requests")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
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

}  // namespace slipstep::server
