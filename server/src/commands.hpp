#pragma once
// Subcommands of the `slipstep` executable. Each registers its options on the app and runs
// after parsing; exit codes: 0 success, 1 a well-formed request with no feasible answer,
// 2 bad usage or bad input (the message names the field and the rule).

#include <fstream>
#include <stdexcept>
#include <string>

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

/// Writes `text` to `file` (truncating); std::runtime_error naming the file if that fails.
inline void writeTextFile(const std::string& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out || !(out << text) || !out.flush()) throw std::runtime_error(file + ": cannot write the file");
}

}  // namespace slipstep::server
