#include "commands.hpp"
#include "jobs/jobs.hpp"
#include "progress.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include <slipstep/regulation/regulation.hpp>

#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/render/experiment_svg.hpp>

namespace slipstep::app {

using io::Json;
namespace {

using regulation::RegulationTarget;

std::string baseDir(const std::string& file) {
  return std::filesystem::path(file).parent_path().string();
}

class ExperimentCommand final : public Command {
 public:
  explicit ExperimentCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "experiment",
        "Speed and apex-height regulation of the active SLIP on unknown rough terrain "
        "(Piovan-Byl V.B, VI.B, Figs 7-8): one blind run (speed, height) or a grid of runs (sweep).");
    app_->require_subcommand(1);
    app_->footer(exitCodesFooter("speed, height: the target is reached and held; sweep: every cell ran",
                                 "speed, height: the run stopped, or the target was not reached or not held (the "
                                 "result is still written); sweep never exits 1"));
    for (regulation::RegulationTarget k : {regulation::RegulationTarget::speed, regulation::RegulationTarget::height}) {
      const bool speed = k == regulation::RegulationTarget::speed;
      Run& r = speed ? speed_ : height_;
      r.kind = k;
      r.app = app_->add_subcommand(
          std::string(toString(k)),
          speed ? "Regulate the forward speed at each apex to `target` vx_d [m/s] (eq 10), blind on "
                  "the request's terrain; write the slipstep.experiment/1 result"
                : "Regulate each apex's height above the previous landing point to `target` "
                  "delta_y_d [m] (eq 13), blind on the request's terrain; write the "
                  "slipstep.experiment/1 result");
      r.app->add_option("REQUEST", r.request, "experiment request JSON (data/experiments/README.md)")
          ->required()
          ->check(CLI::ExistingFile);
      r.app->add_option("-o,--output", r.output, "write the result JSON here (default: stdout)");
      r.app->add_option("--csv", r.csv, "write one CSV row per step here");
      r.app->add_option("--svg", r.svg, "draw the run (terrain, sensed ground, body path; value per step)");
      r.app->add_option("--target", r.target, speed ? "override the request's target vx_d [m/s]"
                                                     : "override the request's target delta_y_d [m]");
      r.app->add_option("--steps", r.steps, "override the number of jumps");
      r.app->add_option("--l-to-max", r.l_to_max, "override slip.l_to.max, the take-off leg length limit [m]");
      r.app->add_flag("--compact", r.compact, "print JSON on one line");
      r.app->footer(exitCodesFooter("the target is reached and held",
                                    "the run stopped, or the target was not reached or not held; the result is "
                                    "still written"));
    }
    sweep_ = app_->add_subcommand(
        "sweep",
        "Run a grid of experiments (targets x terrain seeds x roughness sigmas) in parallel and "
        "write the summary table (slipstep.sweep_summary/1) as JSON and CSV");
    sweep_->add_option("SWEEP", sweep_file_, "sweep request JSON (data/experiments/README.md)")
        ->required()
        ->check(CLI::ExistingFile);
    sweep_->add_option("-o,--output", sweep_output_, "write the summary JSON here (default: stdout)");
    sweep_->add_option("--csv", sweep_csv_, "write the summary table (one row per target x sigma) here");
    sweep_->add_option("--jobs", jobs_, "worker threads, 1 to 1024 (default: all cores)")
        ->check(integerIn(1u, 1024u));
    sweep_->add_flag("--quiet", quiet_, "no progress on stderr");
    sweep_->add_flag("--compact", sweep_compact_, "print JSON on one line");
    sweep_->footer(exitCodesFooter("every cell ran (each cell's outcome is in the summary)", ""));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    if (speed_.app->parsed()) return runOne(speed_);
    if (height_.app->parsed()) return runOne(height_);
    return runSweepCommand();
  }

 private:
  struct Run {
    regulation::RegulationTarget kind = regulation::RegulationTarget::speed;
    CLI::App* app = nullptr;
    std::string request, output, csv, svg;
    std::optional<double> target, l_to_max;
    std::optional<int> steps;
    bool compact = false;
  };

  static int runOne(const Run& r) {
    Json j = io::readRequestFile(r.request);
    if (r.target) j["target"] = *r.target;
    if (r.steps) j["steps"] = *r.steps;
    io::ExperimentRequest req = io::readExperimentRequest(j, r.kind, baseDir(r.request));
    if (r.l_to_max) {
      req.slip.l_to.max = *r.l_to_max;
      (void)dynamics::SlipParams(req.slip);  // the same rules as a request's slip.l_to
    }
    const dynamics::SlipParams params(req.slip);
    const terrain::Terrain terrain(req.terrain);
    const auto t0 = std::chrono::steady_clock::now();
    const regulation::ExperimentResult res = regulation::runExperiment(params, terrain, req.spec);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    const std::string text = io::experimentToJson(req, res).dump(r.compact ? -1 : 2) + "\n";
    if (r.output.empty()) std::cout << text;
    else writeTextFile(r.output, text);
    if (!r.csv.empty()) writeTextFile(r.csv, io::experimentToCsv(req, res));
    if (!r.svg.empty()) writeTextFile(r.svg, render::experimentSvg(terrain, req, res));

    std::cerr << "slipstep experiment " << toString(r.kind) << ": " << toString(res.status) << ", "
              << res.steps.size() << " of " << req.spec.steps << " steps";
    if (res.steps_to_target >= 1)
      std::cerr << ", target " << req.spec.target << " met after " << res.steps_to_target
                << (res.steps_to_target == 1 ? " step" : " steps") << (res.held ? " and held" : ", not held")
                << " (worst error after " << res.worst_error_after_reach << ")";
    else
      std::cerr << ", target " << req.spec.target << " not met";
    std::cerr << ", " << ms << " ms";
    if (!res.message.empty()) std::cerr << ": " << res.message;
    std::cerr << "\n";
    return io::experimentSucceeded(res) ? kExitOk : kExitInfeasible;
  }

  int runSweepCommand() const {
    const Json j = io::readRequestFile(sweep_file_);
    const io::SweepRequest req = io::readSweepRequest(j, baseDir(sweep_file_));
    const unsigned jobs = jobs_ ? *jobs_ : std::max(1u, std::thread::hardware_concurrency());
    const auto t0 = std::chrono::steady_clock::now();
    ProgressReporter reporter("slipstep experiment sweep", "cells", quiet_);
    auto progress = [&](std::size_t done, std::size_t total) { reporter.update(done, total); };
    const std::vector<io::SweepRun> runs = app::jobs::sweep(req, jobs, progress, reporter.tty() ? 100 : 250);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    reporter.finish();

    const std::string text = io::sweepToJson(req, runs).dump(sweep_compact_ ? -1 : 2) + "\n";
    if (sweep_output_.empty()) std::cout << text;
    else writeTextFile(sweep_output_, text);
    if (!sweep_csv_.empty()) writeTextFile(sweep_csv_, io::sweepToCsv(req, runs));
    std::size_t ok = 0;
    for (const io::SweepRun& r : runs) ok += r.success();
    std::fprintf(stderr, "slipstep experiment sweep: %zu cells on %u threads in %.2f s; %zu reached and held the target\n",
                 runs.size(), std::min<unsigned>(jobs, static_cast<unsigned>(runs.size())), s, ok);
    return kExitOk;
  }

  CLI::App* app_ = nullptr;
  Run speed_, height_;
  CLI::App* sweep_ = nullptr;
  std::string sweep_file_, sweep_output_, sweep_csv_;
  std::optional<unsigned> jobs_;
  bool quiet_ = false, sweep_compact_ = false;
};

}  // namespace

std::unique_ptr<Command> makeExperimentCommand(CLI::App& parent) {
  return std::make_unique<ExperimentCommand>(parent);
}

}  // namespace slipstep::app
