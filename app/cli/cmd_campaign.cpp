#include "commands.hpp"
#include "jobs/jobs.hpp"
#include "progress.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <slipstep/render/execution_svg.hpp>


namespace slipstep::app {

using io::Json;
namespace {

// SIGINT / SIGTERM: start no new run, let the running ones finish and write their lines. A
// second signal ends the process at once (the default action is restored by the first).
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void onStopSignal(int sig) {
  g_stop.store(true);
  std::signal(sig, SIG_DFL);
}

class CampaignCommand final : public Command {
 public:
  explicit CampaignCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "campaign",
        "Run an execution campaign (slipstep.campaign/1, data/campaigns/README.md): for every robot x terrain family x "
        "roughness x seed, generate the terrain, plan for the model, execute the plan and append one JSON line "
        "(slipstep.campaign_run/1) to OUT/runs.jsonl; then write the summary OUT/summary.json, .csv and .svg. "
        "Resumable: runs already in OUT's runs files are skipped.");
    app_->add_option("CAMPAIGN", campaign_file_, "campaign JSON (slipstep.campaign/1)")->required()->check(CLI::ExistingFile);
    app_->add_option("--out", out_dir_, "folder of the runs files and the summary (default: out/campaigns/NAME)");
    app_->add_option("--jobs", jobs_, "threads, each running whole runs, 1 to 256 (default 1)")
        ->check(integerIn<unsigned>(1, 256));
    app_->add_option("--shard", shard_,
                     "run only shard i of N (0 <= i < N): the runs whose position in the campaign modulo N is i, "
                     "appended to OUT/runs.shard-i-of-N.jsonl (for job arrays; the summary reads every runs file)");
    app_->add_flag("--summary-only", summary_only_, "run nothing: summarise the runs files already in OUT");
    app_->add_option("--replay", replay_,
                     "run the one run RUN (an id such as tamaddoni3/steps/0.003/7) again and write its plan, "
                     "execution report and SVG to OUT/replay/ (the runs files and the summary are left alone)");
    app_->add_flag("--quiet", quiet_, "no progress on stderr");
    app_->callback([this] {
      if (!shard_) return;
      try {
        shard_value_ = io::readShard(*shard_, "--shard");
      } catch (const common::FieldError& e) {
        throw UsageError(e.what());
      }
    });
    app_->footer(exitCodesFooter("every run of the shard is in a runs file (each run's outcome is in the summary)",
                                 "stopped (SIGINT or SIGTERM) before every run was done: the finished runs are kept, a "
                                 "rerun goes on from there",
                                 "a runs file in OUT written by another campaign, or by another version of this one"));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const Json j = io::readRequestFile(campaign_file_);
    const io::Campaign c = io::readCampaign(j, std::filesystem::path(campaign_file_).parent_path().string());
    const std::string out = out_dir_.empty() ? jobs::defaultCampaignOut(c) : out_dir_;
    jobs::CampaignOptions o;
    o.out_dir = out;
    o.jobs = jobs_;
    o.shard = shard_value_;
    if (replay_) return replay(c, out);
    int code = kExitOk;
    if (!summary_only_) {
      ProgressReporter reporter("slipstep campaign", "runs", quiet_);
      o.progress = [&](const jobs::CampaignProgress& p) {
        reporter.update(p.done, p.total, std::to_string(p.successes) + " of this session's succeeded");
      };
      o.progress_interval_ms = reporter.tty() ? 200 : 1000;
      o.stop = &g_stop;
      std::signal(SIGINT, onStopSignal);
      std::signal(SIGTERM, onStopSignal);
      const jobs::CampaignOutcome r = jobs::runCampaign(c, o);
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
      reporter.finish();
      std::fprintf(stderr, "slipstep campaign: %s: %zu runs in this shard, %zu already done, %zu run now (%zu succeeded) in %.1f s on %u threads%s\n",
                   c.name.c_str(), r.in_shard, r.skipped, r.ran, r.successes, r.wall_s, jobs_,
                   r.stopped ? "; stopped: rerun to go on" : "");
      if (r.stopped) code = kExitInfeasible;
    }
    const Json summary = jobs::writeCampaignSummary(c, out);
    const std::filesystem::path dir(out);
    std::fprintf(stderr, "slipstep campaign: %s: %zu of %zu runs finished, %zu succeeded; summary in %s\n", c.name.c_str(),
                 summary["finished"].get<std::size_t>(), summary["runs"].get<std::size_t>(),
                 summary["successes"].get<std::size_t>(), (dir / "summary.json").string().c_str());
    for (const Json& robot : summary["robots"])
      for (const Json& t : robot["targets"])
        std::fprintf(stderr, "  %s target %s: %s (rate %s over %zu runs)\n", robot["robot"].get<std::string>().c_str(),
                     t["text"].get<std::string>().c_str(), t["met"].get<bool>() ? "met" : "MISSED",
                     t["rate"].is_number() ? (std::to_string(static_cast<int>(100 * t["rate"].get<double>() + 0.5)) + "%").c_str() : "n/a",
                     t["runs"].get<std::size_t>());
    return code;
  }

 private:
  int replay(const io::Campaign& c, const std::string& out) const {
    const std::vector<io::CampaignRunKey> runs = io::campaignRuns(c);
    const auto k = std::find_if(runs.begin(), runs.end(), [&](const io::CampaignRunKey& r) { return r.id == *replay_; });
    if (k == runs.end())
      throw common::FieldError("--replay", "no run '" + *replay_ + "' in campaign " + c.name + " (ids look like " +
                                               runs.front().id + ")");
    jobs::CampaignArtifacts keep;
    const Json line = jobs::runCampaignCase(c, *k, &keep);
    const std::filesystem::path dir = std::filesystem::path(out) / "replay";
    std::filesystem::create_directories(dir);
    std::string stem = k->id;
    std::replace(stem.begin(), stem.end(), '/', '_');
    writeTextFile((dir / (stem + ".run.json")).string(), line.dump(2) + "\n");
    if (!keep.plan.is_null()) writeTextFile((dir / (stem + ".plan.json")).string(), keep.plan.dump(2) + "\n");
    if (keep.execution) {
      const io::CampaignRobot& robot = c.robots[static_cast<std::size_t>(k->robot)];
      writeTextFile((dir / (stem + ".report.json")).string(), io::executionToJson(*keep.execution, robot.name).dump(2) + "\n");
      const io::PlanDocument plan = io::planFromJson(keep.plan);
      render::ExecutionSvgOptions so;  // campaign runs are judged with the default tolerance
      if (robot.robot) so.legs = render::modelLegs(robot.robot->model);
      render::writeExecutionSvg((dir / (stem + ".svg")).string(), *plan.terrain, plan, *keep.execution, robot.name, so);
    }
    std::fprintf(stderr, "slipstep campaign: %s: %s%s; files in %s\n", k->id.c_str(),
                 line["success"].get<bool>() ? "success" : "failed: ",
                 line["success"].get<bool>() ? "" : (line["failure"]["reason"].get<std::string>() + " at step " +
                                                    line["failure"]["step"].dump() + ": " + line["failure"]["detail"].get<std::string>()).c_str(),
                 dir.string().c_str());
    return line["success"].get<bool>() ? kExitOk : kExitInfeasible;
  }

  CLI::App* app_ = nullptr;
  std::optional<std::string> replay_;
  std::string campaign_file_, out_dir_;
  std::optional<std::string> shard_;
  io::Shard shard_value_;
  unsigned jobs_ = 1;
  bool summary_only_ = false, quiet_ = false;
};

}  // namespace

std::unique_ptr<Command> makeCampaignCommand(CLI::App& parent) { return std::make_unique<CampaignCommand>(parent); }

}  // namespace slipstep::app
