#pragma once
// Subcommands of the `slipstep` executable. Each registers its options on the app and runs
// after parsing; exit codes: 0 success, 1 a well-formed request with no feasible answer,
// 2 bad usage or bad input (the message names the field and the rule), 3 internal error.

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <memory>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <CLI/CLI.hpp>

namespace slipstep::app {

/// A subcommand: its make*Command factory (below) registers it on the parent app; `run`
/// executes it once CLI11 has parsed argv.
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

/// The same for a real number in [lo, hi] (finite, the whole argument read).
[[nodiscard]] inline CLI::Validator numberIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (!s.empty() && end == s.c_str() + s.size() && std::isfinite(v) && v >= lo && v <= hi) return {};
        std::ostringstream range;
        range << "must be a number in [" << lo << ", " << hi << "], got '" << s << "'";
        return range.str();
      },
      "");
}

/// The XMIN,XMAX of an x range flag (`flag` names it in the message): two finite numbers,
/// each read whole, with XMIN < XMAX; UsageError otherwise.
[[nodiscard]] inline std::pair<double, double> parseXRange(const std::string& flag, const std::string& text) {
  const auto fail = [&]() -> std::pair<double, double> {
    throw UsageError(flag + ": must be XMIN,XMAX, two finite numbers [m] with XMIN < XMAX, got '" + text + "'");
  };
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) return fail();
  const auto number = [](const std::string& s, double& v) {
    if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(v);
  };
  double lo = 0.0, hi = 0.0;
  if (!number(text.substr(0, comma), lo) || !number(text.substr(comma + 1), hi) || !(lo < hi)) return fail();
  return {lo, hi};
}

/// Writes `text` to `file` (truncating); std::runtime_error naming the file if that fails.
inline void writeTextFile(const std::string& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out || !(out << text) || !out.flush()) throw std::runtime_error(file + ": cannot write the file");
}

// ---- the subcommands, one factory each (cmd_NAME.cpp) ----

/// `slipstep campaign CAMPAIGN.json [--out DIR] [--jobs N] [--shard i/N] [--summary-only]`:
/// plan-then-execute runs on seeded terrains, resumable, with a summary (JSON, CSV, SVG).
std::unique_ptr<Command> makeCampaignCommand(CLI::App& parent);
/// `slipstep envelope SWEEP.json [-o FILE] [--jobs N]`: a robot's planning envelope measured in
/// the plant (slipstep.envelope/1).
std::unique_ptr<Command> makeEnvelopeCommand(CLI::App& parent);
/// `slipstep execute PLAN.json --model MODEL.json`: runs a plan on an articulated model in the
/// hybrid simulator and writes the execution report (slipstep.execution/1). Exit 0 tracked,
/// 1 degraded or failed, 2 bad input.
std::unique_ptr<Command> makeExecuteCommand(CLI::App& parent);

/// `slipstep experiment speed|height REQUEST.json [-o RESULT.json] [--csv FILE] [--svg FILE]`
/// (one blind regulation run, Piovan-Byl Figs 7-8) and
/// `slipstep experiment sweep SWEEP.json [-o SUMMARY.json] [--csv FILE] [--jobs N]`.
std::unique_ptr<Command> makeExperimentCommand(CLI::App& parent);

/// `slipstep jump`: one apex-to-apex map evaluation, printed as the contract's step object.
std::unique_ptr<Command> makeJumpCommand(CLI::App& parent);

/// `slipstep model`: a robot model's summary and its dynamics at one state, as JSON.
std::unique_ptr<Command> makeModelCommand(CLI::App& parent);

/// `slipstep plan REQUEST.json [-o PLAN.json] [--svg PLAN.svg]` and flags for common fields.
std::unique_ptr<Command> makePlanCommand(CLI::App& parent);

/// `slipstep serve`: the JSON-RPC 2.0 service on stdin/stdout (see service/rpc_service.hpp).
std::unique_ptr<Command> makeServeCommand(CLI::App& parent);

/// `slipstep terrain generate KIND ... -o FILE`: write a generated terrain document.
std::unique_ptr<Command> makeTerrainCommand(CLI::App& parent);

/// `slipstep segment TERRAIN.json`: allowed and forbidden footholds (and an SVG).
std::unique_ptr<Command> makeSegmentCommand(CLI::App& parent);

/// `slipstep view PLAN.json|REPORT.json -o view.html`: the browser viewer, one self-contained
/// page (render/view_html.hpp).
std::unique_ptr<Command> makeViewCommand(CLI::App& parent);

/// `slipstep walk REQUEST.json`: a walking run of the 5-DOF biped on the bipedal SLIP
/// (Garofalo-Ott), or of the SLIP template alone; writes slipstep.walk/1. Exit 0 walked,
/// 1 fault or fall, 2 bad input.
std::unique_ptr<Command> makeWalkCommand(CLI::App& parent);

}  // namespace slipstep::app
