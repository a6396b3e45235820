#include "commands.hpp"
#include "jobs/jobs.hpp"
#include "progress.hpp"

#include <slipstep/mujoco/engine.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

namespace slipstep::app {

using io::Json;
namespace {

// SIGINT / SIGTERM: start no new cell; the envelope is then not written (it is made of all its
// cells), the finished cells stay in the cells file. A second signal ends the process at once.
std::atomic<bool> g_envelope_stop{false};
extern "C" void onEnvelopeStopSignal(int sig) {
  g_envelope_stop.store(true);
  std::signal(sig, SIG_DFL);
}

std::string boundText(const Json& pair, double scale, const char* unit) {
  if (pair.is_null()) return "none";
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.4g, %.4g] %s", scale * pair[0].get<double>(), scale * pair[1].get<double>(), unit);
  return buf;
}

class EnvelopeCommand final : public Command {
 public:
  explicit EnvelopeCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "envelope",
        "Measure a robot's planning envelope (slipstep.envelope_sweep/1, data/envelopes/README.md): for every cell of "
        "the sweep's grid (touch-down angle x apex height x speed x step height x take-off length), plan a few jumps "
        "with the closed form onto a riser of that height, execute them in the plant and judge them by the "
        "campaigns' rule; write every outcome, the share of successes per grid value and the bounds they give "
        "(slipstep.envelope/1). A model file names its envelope as `planning_envelope`; plans for it then keep the "
        "measured touch-down angles and take-off lengths.");
    app_->add_option("SWEEP", sweep_file_, "sweep JSON (slipstep.envelope_sweep/1)")->required()->check(CLI::ExistingFile);
    app_->add_option("-o,--output", out_file_, "the envelope file to write (default: out/envelopes/NAME.envelope.json)");
    app_->add_option("--jobs", jobs_, "threads, each running whole cells, 1 to 256 (default 1)")->check(integerIn<unsigned>(1, 256));
    app_->add_flag("--quiet", quiet_, "no progress on stderr");
    app_->footer(exitCodesFooter("the envelope was written and holds touch-down angles to plan with",
                                 "the envelope was written but is empty (no touch-down angle met the rule), or the "
                                 "sweep was stopped (SIGINT or SIGTERM): the finished cells are kept in "
                                 "OUTPUT.cells.jsonl and a rerun goes on from there"));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const Json j = io::readRequestFile(sweep_file_);
    const io::EnvelopeSweep s = io::readEnvelopeSweep(j, std::filesystem::path(sweep_file_).parent_path().string());
    const std::string out = out_file_.empty() ? (std::filesystem::path("out") / "envelopes" / (s.name + ".envelope.json")).string()
                                              : out_file_;
    const std::filesystem::path parent = std::filesystem::path(out).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    ProgressReporter reporter("slipstep envelope", "cells", quiet_);
    jobs::EnvelopeOptions o;
    o.jobs = jobs_;
    o.cells_file = out + ".cells.jsonl";
    o.progress = [&](std::size_t done, std::size_t total) { reporter.update(done, total, ""); };
    o.progress_interval_ms = reporter.tty() ? 200 : 1000;
    o.stop = &g_envelope_stop;
    std::signal(SIGINT, onEnvelopeStopSignal);
    std::signal(SIGTERM, onEnvelopeStopSignal);
    const std::vector<io::EnvelopeCellResult> cells = jobs::runEnvelopeSweep(s, o);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    reporter.finish();
    if (cells.empty()) {
      std::fprintf(stderr, "slipstep envelope: stopped before every cell was run; the finished cells are in %s, a rerun "
                   "goes on from there\n", o.cells_file.c_str());
      return kExitInfeasible;
    }
    const Json env = io::envelopeToJson(s, s.engine == "mujoco" ? mujoco::engineVersion() : std::string("internal"), cells);
    writeTextFile(out, env.dump(1) + "\n");
    std::filesystem::remove(o.cells_file);  // every cell is in the envelope now
    const Json& m = env["measured"];
    const double deg = 180.0 / std::numbers::pi;
    std::fprintf(stderr,
                 "slipstep envelope: %s: %zu cells; alpha_td %s, take-off length %s, apex height %s, speed %s, step "
                 "height %s, step length %s; written to %s\n",
                 s.name.c_str(), cells.size(), boundText(m["alpha_td"], deg, "deg").c_str(), boundText(m["l_to"], 1.0, "m").c_str(),
                 boundText(m["apex_height"], 1.0, "m").c_str(), boundText(m["speed"], 1.0, "m/s").c_str(),
                 boundText(m["step_height"], 1.0, "m").c_str(), boundText(m["step_length"], 1.0, "m").c_str(), out.c_str());
    return env["planning"].is_null() ? kExitInfeasible : kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string sweep_file_, out_file_;
  unsigned jobs_ = 1;
  bool quiet_ = false;
};

}  // namespace

std::unique_ptr<Command> makeEnvelopeCommand(CLI::App& parent) { return std::make_unique<EnvelopeCommand>(parent); }

}  // namespace slipstep::app
