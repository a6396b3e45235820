#pragma once
// Subcommands of the `slipstep` executable. Each registers its options on the app and runs
// after parsing; exit codes: 0 success, 1 a well-formed request with no feasible answer,
// 2 bad usage or bad input (the message names the field and the rule).

#include <CLI/CLI.hpp>

namespace slipstep::server {

/// A subcommand: `add` registers it; `run` executes it once CLI11 has parsed argv.
class Command {
 public:
  virtual ~Command() = default;
  [[nodiscard]] virtual CLI::App* app() const = 0;
  [[nodiscard]] virtual int run() = 0;
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitInfeasible = 1;
inline constexpr int kExitUsage = 2;

}  // namespace slipstep::server
