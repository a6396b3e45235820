#include "jobs/jobs.hpp"

#include <slipstep/io/file_access.hpp>

#include <slipstep/common/field_error.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/render/campaign_svg.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <system_error>
#include <thread>
#include <unistd.h>

namespace slipstep::app::jobs {

using io::Json;

namespace {

double residentMegabytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0.0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

CampaignVerdict judgeExecution(std::size_t planned_steps, const execution::ExecutionResult& r,
                               const io::CampaignSuccess& rule, double goal_x) {
  CampaignVerdict v;
  int bad = -1;
  std::string bad_reason, bad_detail;
  for (const execution::ExecutedStep& s : r.steps) {
    std::string reason;
    char buf[160] = "";
    if (s.foothold_forbidden) {
      reason = "forbidden_foothold";
      std::snprintf(buf, sizeof buf, "foothold x = %.4f m is forbidden", s.foothold_achieved.x);
    } else if (s.foothold_error_rel > rule.foothold) {
      reason = "foothold_error";
      std::snprintf(buf, sizeof buf, "foothold off by %.3g%% of l0 (rule %.3g%%)", 100 * s.foothold_error_rel, 100 * rule.foothold);
    } else if (s.t_takeoff > 0.0 && s.apex_height_error_rel > rule.apex_height) {
      reason = "apex_height_error";
      std::snprintf(buf, sizeof buf, "apex height off by %.3g%% (rule %.3g%%)", 100 * s.apex_height_error_rel,
                    100 * rule.apex_height);
    }
    if (!reason.empty()) {
      bad = s.index;
      bad_reason = reason;
      bad_detail = buf;
      break;
    }
  }
  if (r.status == execution::ExecutionStatus::failed) {
    // The step the fault fell in: the steps before it completed (took off before the fault).
    int fault_step = 0;
    for (const execution::ExecutedStep& s : r.steps)
      if (s.t_takeoff > 0.0 && s.t_takeoff <= r.fault_time) fault_step = s.index + 1;
    if (bad < 0 || fault_step <= bad) {
      v.stage = "execution";
      // A plant fault names its reason; a controller that gives up (no stance from the
      // touch-down it met, say) leaves the fault at none.
      v.reason = r.fault == multibody::FaultReason::none ? "controller" : "fault:" + std::string(multibody::toString(r.fault));
      v.step = fault_step;
      v.detail = r.message;
      return v;
    }
  }
  if (bad >= 0) {
    v.stage = "execution";
    v.reason = bad_reason;
    v.step = bad;
    v.detail = bad_detail;
    return v;
  }
  if (r.steps.size() < planned_steps) {
    v.stage = "execution";
    v.reason = "steps_missing";
    v.step = static_cast<int>(r.steps.size());
    v.detail = r.message;
    return v;
  }
  if (std::isfinite(goal_x) && (r.steps.empty() || r.steps.back().foothold_achieved.x < goal_x - planner::kGoalTolerance)) {
    v.stage = "execution";
    v.reason = "goal_not_reached";
    v.step = static_cast<int>(r.steps.size());
    v.detail = "the last foothold falls short of the goal";
    return v;
  }
  v.success = true;
  return v;
}

namespace {

Json executionSummary(const execution::ExecutionResult& r) {
  double torque_ratio = 0.0;
  for (const execution::ExecutedStep& s : r.steps)
    for (const execution::JointTorquePeak& t : s.torques)
      if (std::isfinite(t.limit) && t.limit > 0.0) torque_ratio = std::max(torque_ratio, t.peak / t.limit);
  return {{"status", std::string(execution::toString(r.status))},
          {"message", r.message},
          {"steps", r.steps.size()},
          {"first_bad_step", r.first_bad_step},
          {"fault", std::string(multibody::toString(r.fault))},
          {"fault_time", io::finiteOrNull(r.fault_time)},
          {"max_foothold_error_rel", io::finiteOrNull(r.max_foothold_error_rel)},
          {"max_apex_height_error_rel", io::finiteOrNull(r.max_apex_height_error_rel)},
          {"max_apex_speed_error_rel", io::finiteOrNull(r.max_apex_speed_error_rel)},
          {"peak_torque_ratio", io::finiteOrNull(torque_ratio)},
          {"energy_lost", io::finiteOrNull(r.energy_lost)},
          {"min_zmp_margin", io::finiteOrNull(r.min_zmp_margin)},
          {"duration", io::finiteOrNull(r.duration)},
          {"gaits_optimised", r.gaits_optimised}};
}

}  // namespace

namespace {

// The fields every run line starts with: the run's identity, then nulls for what the run fills.
Json runLineHead(const io::Campaign& c, const io::CampaignRunKey& k) {
  const io::CampaignRobot& robot = c.robots.at(static_cast<std::size_t>(k.robot));
  return {{"format", io::kCampaignRunFormat},
          {"campaign", c.name},
          {"digest", c.digest},
          {"run", k.id},
          {"index", k.index},
          {"robot", robot.name},
          {"family", robot.families.at(static_cast<std::size_t>(k.family)).name},
          {"roughness", k.roughness},
          {"seed", k.seed},
          {"engine", c.engine},
          {"terrain", nullptr},
          {"start", nullptr},
          {"goal", nullptr},
          {"plan", nullptr},
          {"execution", nullptr},
          {"success", false},
          {"failure", nullptr}};
}

}  // namespace

Json campaignErrorLine(const io::Campaign& c, const io::CampaignRunKey& k, const std::string& detail) {
  Json line = runLineHead(c, k);
  line["failure"] = {{"stage", "error"}, {"reason", "error"}, {"step", nullptr}, {"detail", detail}};
  line["timing"] = {{"plan_s", 0.0}, {"execute_s", 0.0}, {"run_s", 0.0}, {"rss_mb", residentMegabytes()}};
  return line;
}

Json runCampaignCase(const io::Campaign& c, const io::CampaignRunKey& k, CampaignArtifacts* keep, common::StopToken stop) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::CampaignRobot& robot = c.robots.at(static_cast<std::size_t>(k.robot));
  Json line = runLineHead(c, k);
  double plan_s = 0.0, execute_s = 0.0;
  CampaignVerdict v;
  try {
    const terrain::TerrainSpec spec = io::campaignTerrain(c, k);
    line["terrain"] = {{"name", spec.name}, {"forbidden", spec.forbidden.size()}};
    const planner::PlanRequest req = io::readPlanRequest(io::campaignPlanRequest(c, k, spec), "");
    line["start"] = {{"apex", io::toJson(req.start)}};
    line["goal"] = {{"x", req.goal_x}};
    const auto tp = std::chrono::steady_clock::now();
    const planner::Plan plan = planner::plan(req, stop);
    const auto te = std::chrono::steady_clock::now();
    plan_s = seconds(tp, te);
    line["plan"] = {{"status", std::string(planner::toString(plan.status))},
                    {"steps", plan.steps.size()},
                    {"message", plan.message},
                    {"expanded", plan.stats.expanded},
                    {"time_limit_hit", plan.stats.time_limit_hit}};
    execution::ExecutionResult r;
    if (!plan.steps.empty()) {
      // Through the plan document, as `slipstep plan` then `slipstep execute` would: planFromJson
      // re-evaluates every step, so the executed plan is one the validator accepts.
      const Json plan_json = io::planToJson(plan, req, io::PlanModel{robot.name, robot.model_file});
      if (keep) keep->plan = plan_json;
      const io::PlanDocument doc = io::planFromJson(plan_json);
      ExecuteInput in{doc, *robot.robot, spec, c.corrections, robot.gaits, *engineFromString(c.engine), c.replan_horizon};
      r = execute(in, JobControl{stop, {}, 0});
      execute_s = seconds(te, std::chrono::steady_clock::now());
      line["execution"] = executionSummary(r);
      if (c.replan_horizon) {
        int replaced = 0;
        double shift = 0.0;
        for (const execution::ReplanRecord& rp : r.replans) {
          replaced += rp.replaced ? 1 : 0;
          shift = std::max(shift, std::abs(rp.foothold_shift));
        }
        line["replans"] = {{"count", r.replans.size()}, {"replaced", replaced}, {"max_foothold_shift", shift}};
      }
      if (keep) keep->execution = r;
    }
    // Planning once, the plan must reach the goal; replanning, the first plan is only where the
    // robot starts (it may see no farther than its horizon), and the goal is judged at the end.
    if (plan.steps.empty() || (!c.replan_horizon && plan.status != planner::PlanStatus::reached)) {
      v.stage = "plan";
      v.reason = "plan_" + std::string(planner::toString(plan.status));
      v.step = static_cast<int>(plan.steps.size());
      v.detail = plan.message;
    } else {
      v = c.replan_horizon ? judgeExecution(r.steps.size(), r, c.success, req.goal_x)
                           : judgeExecution(plan.steps.size(), r, c.success);
    }
  } catch (const std::exception& e) {
    v = CampaignVerdict{};
    v.stage = "error";
    v.reason = "error";
    v.detail = e.what();
  }
  line["success"] = v.success;
  if (!v.success)
    line["failure"] = {{"stage", v.stage}, {"reason", v.reason}, {"step", v.step >= 0 ? Json(v.step) : Json(nullptr)},
                       {"detail", v.detail}};
  line["timing"] = {{"plan_s", plan_s},
                    {"execute_s", execute_s},
                    {"run_s", seconds(t0, std::chrono::steady_clock::now())},
                    {"rss_mb", residentMegabytes()}};
  return line;
}

std::string defaultCampaignOut(const io::Campaign& c) {
  return (std::filesystem::path("out") / "campaigns" / c.name).string();
}

std::string campaignRunsFile(const std::string& out_dir, const io::Shard& shard) {
  const std::string name = shard.count == 1 ? "runs.jsonl"
                                            : "runs.shard-" + std::to_string(shard.index) + "-of-" +
                                                  std::to_string(shard.count) + ".jsonl";
  return (std::filesystem::path(out_dir) / name).string();
}

std::vector<Json> readCampaignRuns(const std::string& out_dir, const io::Campaign& c) {
  std::vector<Json> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(out_dir, ec)) return out;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(out_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("runs", 0) == 0 && e.path().extension() == ".jsonl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // A run killed mid-write leaves a last line without its newline: it is dropped (and cut
    // from the file, so the next append starts on a line of its own); the run is redone.
    const std::size_t end = text.rfind('\n');
    const std::size_t keep = end == std::string::npos ? 0 : end + 1;
    if (keep < text.size()) {
      in.close();
      std::filesystem::resize_file(f, keep);
      text.resize(keep);
    }
    std::size_t pos = 0, line_no = 0;
    while (pos < text.size()) {
      const std::size_t nl = text.find('\n', pos);
      const std::string s = text.substr(pos, nl - pos);
      pos = nl + 1;
      ++line_no;
      if (s.empty()) continue;
      Json j = Json::parse(s, nullptr, false);
      const std::string where = f.string() + " line " + std::to_string(line_no);
      if (j.is_discarded() || !j.is_object() || !j.contains("run"))
        throw common::FieldError("--out", where + " is not a campaign run line: remove the file or name another --out");
      if (j.value("campaign", "") != c.name || j.value("digest", "") != c.digest)
        throw common::FieldError("--out", where + " was written by another campaign or another version of it (campaign '" +
                                              j.value("campaign", "") + "', digest " + j.value("digest", "") +
                                              "; this one '" + c.name + "', " + c.digest +
                                              "): remove the old runs or name another --out");
      out.push_back(std::move(j));
    }
  }
  return out;
}

CampaignTodo campaignTodo(const io::Campaign& c, const std::string& out_dir, const io::Shard& shard) {
  std::set<std::string> done_ids;
  for (const Json& j : readCampaignRuns(out_dir, c)) done_ids.insert(j["run"].get<std::string>());
  CampaignTodo t;
  for (const io::CampaignRunKey& k : io::campaignRuns(c)) {
    if (static_cast<int>(k.index % static_cast<std::size_t>(shard.count)) != shard.index) continue;
    ++t.in_shard;
    if (done_ids.count(k.id)) ++t.skipped;
    else t.runs.push_back(k);
  }
  return t;
}

CampaignOutcome runCampaign(const io::Campaign& c, const CampaignOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(o.out_dir);
  const CampaignTodo plan = campaignTodo(c, o.out_dir, o.shard);
  std::vector<const io::CampaignRunKey*> todo;
  for (const io::CampaignRunKey& k : plan.runs) todo.push_back(&k);
  CampaignOutcome out;
  out.in_shard = plan.in_shard;
  out.skipped = plan.skipped;
  const std::string file = campaignRunsFile(o.out_dir, o.shard);
  std::FILE* f = std::fopen(file.c_str(), "ab");
  if (!f) throw std::runtime_error(file + ": cannot open the runs file for appending");
  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<std::size_t> next{0}, finished{0}, successes{0};
  std::exception_ptr error;
  auto stopped = [&] { return o.stop && o.stop->load(); };
  const io::FileRoots* roots = io::fileRoots();  // the caller's confinement holds on the run threads too
  auto worker = [&] {
    const io::ScopedFileRoots confined(roots);
    for (std::size_t i = next.fetch_add(1); i < todo.size() && !stopped(); i = next.fetch_add(1)) {
      try {
        const Json line = runCampaignCase(c, *todo[i], nullptr, common::StopToken(o.stop));
        if (stopped()) break;  // interrupted: its line would describe the stop, not the run
        const std::string text = line.dump() + "\n";
        std::lock_guard<std::mutex> lock(mutex);
        if (error) break;  // after a failed write nothing more is appended to the file
        // One whole line per write, flushed: a kill loses at most the run in progress.
        if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0)
          throw std::runtime_error(file + ": cannot append a run line");
        if (line["success"].get<bool>()) ++successes;
        ++finished;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next.store(todo.size());
      }
      cv.notify_one();
    }
  };
  const unsigned jobs =
      static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(o.jobs == 0 ? 1 : o.jobs, todo.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < jobs && !todo.empty(); ++t) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error&) {  // no more threads: the ones started do the runs
      if (pool.empty()) throw;
      break;
    }
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    const auto interval = std::chrono::milliseconds(std::max(1, o.progress_interval_ms));
    auto last = std::chrono::steady_clock::now();
    while (finished.load() < todo.size() && !error && !stopped() && !pool.empty()) {
      // Short waits, so a stop is seen within 10 ms; progress once per interval.
      cv.wait_for(lock, std::min(interval, std::chrono::milliseconds(10)));
      const auto now = std::chrono::steady_clock::now();
      if (o.progress && now - last >= interval) {
        last = now;
        CampaignProgress p{out.skipped + finished.load(), out.in_shard, successes.load(), out.skipped,
                           seconds(t0, std::chrono::steady_clock::now())};
        lock.unlock();
        o.progress(p);
        lock.lock();
      }
    }
  }
  for (std::thread& t : pool) t.join();
  std::fclose(f);
  if (error) std::rethrow_exception(error);
  out.ran = finished.load();
  out.successes = successes.load();
  out.stopped = out.skipped + out.ran < out.in_shard;
  out.wall_s = seconds(t0, std::chrono::steady_clock::now());
  if (o.progress) o.progress({out.skipped + out.ran, out.in_shard, out.successes, out.skipped, out.wall_s});
  return out;
}

Json writeCampaignSummary(const io::Campaign& c, const std::string& out_dir) {
  const Json summary = io::campaignSummary(c, readCampaignRuns(out_dir, c));
  const std::filesystem::path dir(out_dir);
  std::filesystem::create_directories(dir);
  auto write = [](const std::filesystem::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out || !(out << text) || !out.flush()) throw std::runtime_error(file.string() + ": cannot write the file");
  };
  write(dir / "summary.json", summary.dump(2) + "\n");
  write(dir / "summary.csv", io::campaignSummaryCsv(summary));
  write(dir / "summary.svg", render::campaignSvg(summary));
  return summary;
}

Json toJson(const CampaignOutcome& o) {
  return {{"in_shard", o.in_shard}, {"skipped", o.skipped}, {"ran", o.ran},
          {"successes", o.successes}, {"stopped", o.stopped}, {"wall_s", o.wall_s}};
}

}  // namespace slipstep::app::jobs
