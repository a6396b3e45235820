#pragma once
// Subcommands of the `slipstep` executable. Each registers its options on the app and runs
// after parsing; exit codes: 0 success, 1 a well-formed request with no feasible answer,
// 2 bad usage or bad input (the message names the field and the rule), 3 internal error.

#include <charconv>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include <CLI/CLI.hpp>

namespace slipstep::server {

/// A subcommand: `add` registers it; `run` executes it once CLI11 has parsed argv.
class Command {
 public:
  virtual ~Command() = default;
  [[nodiscard]] virtual CLI::App* app() const = 0;
  [[nodiscard]] virtual int run() = 0;
  /// This command's own one-line message for a word that CLI11 could not place in `where`
  /// (this command's app or one under it): an unknown subcommand or option `word`, or, with
  /// `word` empty, a missing subcommand. Empty: main.cpp's generic message. Lets a command
  /// speak its own terms ("unknown terrain kind") where the generic text would say
  /// "subcommand".
  [[nodiscard]] virtual std::string explainUnplaced(const CLI::App& /*where*/, std::string_view /*word*/) const {
    return {};
  }
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitInfeasible = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInternal = 3;

/// A usage error found by our own checks during parsing (options that exclude each other, a
/// flag another terrain kind reads): main.cpp reports it like CLI11's own, as one line
/// `slipstep SUB: MESSAGE` and a pointer to --help, exit 2. `what()` is the whole message.
class UsageError : public CLI::ParseError {
 public:
  explicit UsageError(std::string message)
      : CLI::ParseError("UsageError", std::move(message), CLI::ExitCodes::ValidationError) {}
};

/// The "Exit codes" paragraph that ends every subcommand's --help, in one style: what 0 and 1
/// mean for this command (`infeasible` empty: it never exits 1); 2 and 3 mean the same
/// everywhere, `bad_input_also` names a case of 2 particular to the command.
[[nodiscard]] inline std::string exitCodesFooter(std::string_view ok, std::string_view infeasible,
                                                 std::string_view bad_input_also = {}) {
  std::string s = "Exit codes:\n  0  " + std::string(ok) + "\n";
  if (!infeasible.empty()) s += "  1  " + std::string(infeasible) + "\n";
  s += "  2  bad usage or bad input (the message names the flag or field and the rule)";
  if (!bad_input_also.empty()) s += "; also " + std::string(bad_input_also);
  s += "\n  3  internal error (a bug: please report it)\n";
  return s;
}

/// A CLI11 check that the value is an integer in [lo, hi]. Why not CLI::Range: it prints its
/// bounds into --help as CLI11 jargon ("INT:INT in [1 - 64]", and a 300-digit number for a
/// bound of std::numeric_limits<double>::max()) and says "Value 1.5 not in range 1 to 64" of
/// a non-integer. This one stays out of the help line (state the range in the option's text)
/// and says "--workers: must be an integer in [1, 64], got '1.5'".
template <class T>
[[nodiscard]] CLI::Validator integerIn(T lo, T hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        T v{};
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec == std::errc() && end == s.data() + s.size() && v >= lo && v <= hi) return {};
        return "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + s + "'";
      },
      "");
}

/// Writes `text` to `file` (truncating); std::runtime_error naming the file if that fails.
inline void writeTextFile(const std::string& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out || !(out << text) || !out.flush()) throw std::runtime_error(file + ": cannot write the file");
}

}  // namespace slipstep::server
