// Execution campaigns: the campaign reader, the runs and their terrains, the judgement of a run,
// the summary, and the runner's promises (the same lines for any --jobs and sharding, resuming,
// a torn last line, runs of another campaign refused).
#include "jobs/jobs.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include <slipstep/common/field_error.hpp>
#include <slipstep/render/campaign_svg.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace {

using slipstep::common::FieldError;
using slipstep::io::Json;
namespace io = slipstep::io;
namespace jobs = slipstep::app::jobs;
namespace execution = slipstep::execution;

const std::string kData = SLIPSTEP_DATA_DIR;

// A small 3-link campaign: two families (one with ponds), two roughness values, three seeds.
Json smallCampaign() {
  return Json::parse(R"({
    "format": "slipstep.campaign/1",
    "name": "test_small",
    "engine": "mujoco",
    "seeds": {"first": 101, "count": 3},
    "robots": [{
      "model": ")" + kData + R"(/models/tamaddoni3.json",
      "start": {"apex": {"x": 0.0, "y": 0.18, "vx": 0.3}},
      "goal": {"x": 0.5},
      "planner": {"algorithm": "graph", "resolution": 0.01, "time_limit": 60},
      "roughness": [0.001, 0.004],
      "families": [
        {"name": "steps", "generator": {"kind": "gaussian-steps", "length": 0.9, "step": 0.1, "lead_in": 0.25, "edge_margin": 0.005}},
        {"name": "ponds", "generator": {"kind": "gaussian-steps", "length": 0.9, "step": 0.1, "lead_in": 0.25, "edge_margin": 0.005},
         "water": {"count": 1, "width_min": 0.01, "width_max": 0.02, "min_gap": 0.1, "lead_in": 0.3, "lead_out": 0.3}}
      ],
      "targets": [{"roughness_at_most": 0.002, "rate_at_least": 0.5}]
    }]
  })");
}

void expectFieldError(const Json& j, const std::string& path, const std::string& rule_part) {
  try {
    (void)io::readCampaign(j, "");
    ADD_FAILURE() << "accepted; expected an error at " << path;
  } catch (const FieldError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_NE(e.rule().find(rule_part), std::string::npos) << e.what();
  }
}

std::filesystem::path scratch(const std::string& name) {
  // The process id keeps two test runs on one machine (a CI clone beside a working tree) apart.
  const auto d = std::filesystem::temp_directory_path() /
                 ("slipstep_test_campaign_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d;
}

// The lines of a folder by run id, without their timing (the one part that may differ).
std::map<std::string, Json> linesById(const io::Campaign& c, const std::string& dir) {
  std::map<std::string, Json> out;
  for (Json j : jobs::readCampaignRuns(dir, c)) {
    j.erase("timing");
    out[j["run"].get<std::string>()] = j;
  }
  return out;
}

TEST(CampaignReader, ReadsTheSmallCampaign) {
  const io::Campaign c = io::readCampaign(smallCampaign(), "");
  EXPECT_EQ(c.name, "test_small");
  ASSERT_EQ(c.robots.size(), 1u);
  EXPECT_EQ(c.robots[0].name, "tamaddoni3");
  EXPECT_EQ(c.robots[0].families.size(), 2u);
  EXPECT_TRUE(c.robots[0].families[1].water.has_value());
  EXPECT_EQ(c.success.foothold, 0.02);
  EXPECT_EQ(c.success.apex_height, 0.03);
  EXPECT_EQ(c.digest.size(), 16u);
}

TEST(CampaignReader, RefusesBadFieldsNamingThem) {
  Json j = smallCampaign();
  j["robotz"] = 1;
  expectFieldError(j, "robotz", "unknown field");
  j = smallCampaign();
  j["robots"][0]["families"][0]["generator"]["sigma"] = 0.1;
  expectFieldError(j, "robots[0].families[0].generator.sigma", "set per run");
  j = smallCampaign();
  j["robots"][0]["families"][0]["generator"]["kind"] = "stairs";
  j["robots"][0]["families"][0]["generator"].erase("length");
  j["robots"][0]["families"][0]["generator"].erase("step");
  expectFieldError(j, "robots[0].families[0].generator.kind", "must be gaussian-steps");
  j = smallCampaign();
  j["robots"][0]["families"][1]["name"] = "steps";
  expectFieldError(j, "robots[0].families[1].name", "repeats family");
  j = smallCampaign();
  j["robots"][0]["families"][0]["name"] = "a/b";
  expectFieldError(j, "robots[0].families[0].name", "may hold only");
  j = smallCampaign();
  j["robots"][0]["roughness"] = Json::array({0.001, 0.001});
  expectFieldError(j, "robots[0].roughness[1]", "repeats");
  j = smallCampaign();
  j["robots"][0]["goal"]["x"] = 5.0;  // beyond the 0.9 m terrain
  expectFieldError(j, "robots[0].goal.x", "beyond the terrain");
  j = smallCampaign();
  j["robots"][0]["planner"]["resolution"] = 0.001;
  expectFieldError(j, "robots[0].planner.resolution", "must be in");
  j = smallCampaign();
  j["robots"][0]["families"][1]["water"]["width_max"] = 0.005;  // below width_min
  expectFieldError(j, "robots[0].families[1].water.width_max", "width_min");
  j = smallCampaign();
  j["seeds"]["count"] = 100000;
  expectFieldError(j, "seeds.count", "integer in [1, 10000]");
  j = smallCampaign();
  j["engine"] = "bullet";
  expectFieldError(j, "engine", "mujoco or internal");
  j = smallCampaign();
  j["robots"][0]["targets"][0]["rate_at_least"] = 1.5;
  expectFieldError(j, "robots[0].targets[0].rate_at_least", "must be in");
  j = smallCampaign();
  j["robots"][0]["model"] = kData + "/models/none.json";
  expectFieldError(j, "robots[0].model", "none.json");
}

TEST(CampaignReader, RefusesACampaignOfTooManyRuns) {
  Json j = smallCampaign();
  j["seeds"]["count"] = 10000;
  Json r = Json::array();
  for (int i = 0; i < 100; ++i) r.push_back(0.0001 * i);
  j["robots"][0]["roughness"] = r;  // 2 families x 100 x 10000 = 2e6 runs
  expectFieldError(j, "robots[0]", "more than 100000 runs");
}

TEST(CampaignShard, ReadsIOverN) {
  const io::Shard s = io::readShard("2/5", "--shard");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  for (const char* bad : {"5/5", "-1/2", "1", "a/b", "1/0", "1/20000", "1/2/3", ""})
    EXPECT_THROW((void)io::readShard(bad, "--shard"), FieldError) << bad;
}

TEST(CampaignRuns, AreOrderedAndNamedStably) {
  const io::Campaign c = io::readCampaign(smallCampaign(), "");
  const std::vector<io::CampaignRunKey> runs = io::campaignRuns(c);
  ASSERT_EQ(runs.size(), 2u * 2u * 3u);
  EXPECT_EQ(runs[0].id, "tamaddoni3/steps/0.001/101");
  EXPECT_EQ(runs[2].id, "tamaddoni3/steps/0.001/103");
  EXPECT_EQ(runs[3].id, "tamaddoni3/steps/0.004/101");
  EXPECT_EQ(runs[11].id, "tamaddoni3/ponds/0.004/103");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, i);
    ids.insert(runs[i].id);
  }
  EXPECT_EQ(ids.size(), runs.size());
}

TEST(CampaignRuns, TerrainIsAFunctionOfTheKey) {
  const io::Campaign c = io::readCampaign(smallCampaign(), "");
  const std::vector<io::CampaignRunKey> runs = io::campaignRuns(c);
  const slipstep::terrain::TerrainSpec a = io::campaignTerrain(c, runs[9]), b = io::campaignTerrain(c, runs[9]);
  EXPECT_EQ(a.profile.size(), b.profile.size());
  for (std::size_t i = 0; i < a.profile.size(); ++i) {
    EXPECT_EQ(a.profile[i].x, b.profile[i].x);
    EXPECT_EQ(a.profile[i].y, b.profile[i].y);
  }
  // Another seed, other heights; the ponds family lays its water inside its lead-in and lead-out.
  const slipstep::terrain::TerrainSpec other = io::campaignTerrain(c, runs[10]);
  bool differ = false;
  for (std::size_t i = 0; i < std::min(a.profile.size(), other.profile.size()); ++i) differ |= a.profile[i].y != other.profile[i].y;
  EXPECT_TRUE(differ);
  ASSERT_EQ(a.forbidden.size(), 1u);
  EXPECT_GE(a.forbidden[0].from, 0.3);
  EXPECT_LE(a.forbidden[0].to, 0.9 - 0.3);
  const double w = a.forbidden[0].to - a.forbidden[0].from;
  EXPECT_GE(w, 0.01 - 1e-12);
  EXPECT_LE(w, 0.02 + 1e-12);
  EXPECT_EQ(a.forbidden[0].label, "water");
  EXPECT_TRUE(io::campaignTerrain(c, runs[0]).forbidden.empty());
  // Heights on the rough part: piecewise constant with sigma the run's roughness (12 pieces of
  // 0.1 m after a 0.25 m lead-in; the sample standard deviation of so few is only near sigma).
  (void)slipstep::terrain::Terrain(a);
}

execution::ExecutedStep step(int index, double t_takeoff) {
  execution::ExecutedStep s;
  s.index = index;
  s.t_touchdown = t_takeoff - 0.1;
  s.t_takeoff = t_takeoff;
  return s;
}

TEST(CampaignJudge, FindsWhatFailsFirst) {
  const io::CampaignSuccess rule;
  execution::ExecutionResult r;
  for (int i = 0; i < 5; ++i) r.steps.push_back(step(i, 0.3 * (i + 1)));
  jobs::CampaignVerdict v = jobs::judgeExecution(5, r, rule);
  EXPECT_TRUE(v.success);

  // A foothold 2.1 % of l0 off at step 3, an apex 3.5 % off at step 1: step 1 fails first.
  r.steps[3].foothold_error_rel = 0.021;
  r.steps[1].apex_height_error_rel = 0.035;
  v = jobs::judgeExecution(5, r, rule);
  EXPECT_FALSE(v.success);
  EXPECT_EQ(v.reason, "apex_height_error");
  EXPECT_EQ(v.step, 1);
  // Exactly at the rule is within it.
  r.steps[1].apex_height_error_rel = 0.03;
  v = jobs::judgeExecution(5, r, rule);
  EXPECT_EQ(v.reason, "foothold_error");
  EXPECT_EQ(v.step, 3);
  // A forbidden foothold earlier still.
  r.steps[2].foothold_forbidden = true;
  v = jobs::judgeExecution(5, r, rule);
  EXPECT_EQ(v.reason, "forbidden_foothold");
  EXPECT_EQ(v.step, 2);

  // A plant fault at t = 0.5 s: steps 0 (took off at 0.3 s) done, so it fell in step 1, before
  // the forbidden foothold of step 2.
  r.status = execution::ExecutionStatus::failed;
  r.fault = slipstep::multibody::FaultReason::friction_cone;
  r.fault_time = 0.5;
  v = jobs::judgeExecution(5, r, rule);
  EXPECT_EQ(v.reason, "fault:friction_cone");
  EXPECT_EQ(v.step, 1);
  EXPECT_EQ(v.stage, "execution");
  // A fault after the forbidden step: the foothold fails first.
  r.fault_time = 1.35;
  v = jobs::judgeExecution(5, r, rule);
  EXPECT_EQ(v.reason, "forbidden_foothold");
  // A controller that gives up (no plant fault) is named so.
  r.steps[2].foothold_forbidden = false;
  r.steps[3].foothold_error_rel = 0.0;
  r.fault = slipstep::multibody::FaultReason::none;
  v = jobs::judgeExecution(5, r, rule);
  EXPECT_EQ(v.reason, "controller");
  EXPECT_EQ(v.step, 4);

  // Every executed step fine but one missing.
  execution::ExecutionResult short_run;
  for (int i = 0; i < 4; ++i) short_run.steps.push_back(step(i, 0.3 * (i + 1)));
  v = jobs::judgeExecution(5, short_run, rule);
  EXPECT_EQ(v.reason, "steps_missing");
  EXPECT_EQ(v.step, 4);
}

Json runLine(const io::Campaign& c, const io::CampaignRunKey& k, bool success, const std::string& reason, double fh,
             double run_s) {
  Json j = {{"format", io::kCampaignRunFormat}, {"campaign", c.name}, {"digest", c.digest}, {"run", k.id},
            {"plan", {{"status", reason == "plan_partial" ? "partial" : "reached"}}}, {"success", success},
            {"timing", {{"run_s", run_s}, {"rss_mb", 10.0 + static_cast<double>(k.index)}}}};
  j["execution"] = {{"max_foothold_error_rel", fh}, {"max_apex_height_error_rel", 2 * fh}, {"max_apex_speed_error_rel", 3 * fh}};
  j["failure"] = success ? Json(nullptr) : Json{{"reason", reason}, {"step", 4}};
  return j;
}

TEST(CampaignSummary, CountsRatesReasonsAndPercentilesByHand) {
  const io::Campaign c = io::readCampaign(smallCampaign(), "");
  const std::vector<io::CampaignRunKey> runs = io::campaignRuns(c);
  std::vector<Json> lines;
  // steps / 0.001: seeds 101-103: success (fh 0.001), success (0.003), controller (0.002)
  lines.push_back(runLine(c, runs[0], true, "", 0.001, 1.0));
  lines.push_back(runLine(c, runs[1], true, "", 0.003, 2.0));
  lines.push_back(runLine(c, runs[2], false, "controller", 0.002, 3.0));
  // steps / 0.004: one partial plan, one missing run; a line of another campaign is ignored
  lines.push_back(runLine(c, runs[3], false, "plan_partial", 0.0, 6.0));
  Json alien = runLine(c, runs[4], true, "", 0.0, 1.0);
  alien["digest"] = "0000000000000000";
  lines.push_back(alien);
  // a run found twice counts once, the later line
  lines.push_back(runLine(c, runs[0], false, "controller", 0.001, 1.0));
  lines.push_back(runLine(c, runs[0], true, "", 0.001, 1.0));

  const Json s = io::campaignSummary(c, lines);
  EXPECT_EQ(s["runs"], 12);
  EXPECT_EQ(s["finished"], 4);
  EXPECT_EQ(s["successes"], 2);
  EXPECT_EQ(s["missing"].size(), 8u);
  const Json& robot = s["robots"][0];
  const Json& row0 = robot["rows"][0];
  EXPECT_EQ(row0["family"], "steps");
  EXPECT_EQ(row0["roughness"], 0.001);
  EXPECT_EQ(row0["runs"], 3);
  EXPECT_EQ(row0["successes"], 2);
  EXPECT_DOUBLE_EQ(row0["rate"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(row0["failures"]["controller"], 1);
  // nearest rank of {0.001, 0.002, 0.003}: p50 = the 2nd, p90 = the 3rd
  EXPECT_EQ(row0["errors"]["foothold"]["p50"], 0.002);
  EXPECT_EQ(row0["errors"]["foothold"]["p90"], 0.003);
  EXPECT_DOUBLE_EQ(row0["errors"]["apex_speed"]["max"].get<double>(), 3 * 0.003);
  const Json& row1 = robot["rows"][1];
  EXPECT_EQ(row1["runs"], 1);
  EXPECT_EQ(row1["plan"]["partial"], 1);
  EXPECT_EQ(row1["failures"]["plan_partial"], 1);
  EXPECT_TRUE(robot["rows"][2]["rate"].is_null());  // no run of ponds / 0.001 yet
  // mean run of the four: (1 + 2 + 3 + 6) / 4 = 3 s: 20 runs per minute on one thread
  EXPECT_DOUBLE_EQ(robot["mean_run_s"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(robot["runs_per_minute_per_thread"].get<double>(), 20.0);
  // target: rate >= 0.5 at roughness <= 2 mm: 2 of 3 runs, met
  EXPECT_EQ(robot["targets"][0]["runs"], 3);
  EXPECT_TRUE(robot["targets"][0]["met"].get<bool>());

  const std::string csv = io::campaignSummaryCsv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "robot,family,roughness_m,runs,successes,rate,fail_controller,fail_plan_partial,foothold_p50,foothold_p90,"
            "foothold_max,apex_height_p50,apex_height_p90,apex_height_max,apex_speed_p50,apex_speed_p90,apex_speed_max");
  EXPECT_NE(csv.find("\ntamaddoni3,steps,0.001,3,2,0.666667,1,0,0.002,0.003,0.003,0.004,0.006,0.006,0.006,0.009,0.009\n"),
            std::string::npos)
      << csv;
  const std::string svg = slipstep::render::campaignSvg(s);
  EXPECT_NE(svg.find("class=\"rate\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"target\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"failure-bar\""), std::string::npos);
}

// The runner: one thread, two threads and two shards give the same lines (but for timing).
TEST(CampaignRunner, SameLinesForAnyJobsAndSharding) {
  const io::Campaign c = io::readCampaign(smallCampaign(), "");
  const auto a = scratch("jobs1"), b = scratch("jobs2"), s = scratch("shards");
  jobs::CampaignOptions o;
  o.out_dir = a.string();
  const jobs::CampaignOutcome ra = jobs::runCampaign(c, o);
  EXPECT_EQ(ra.ran, 12u);
  EXPECT_FALSE(ra.stopped);
  o.out_dir = b.string();
  o.jobs = 2;
  (void)jobs::runCampaign(c, o);
  o.out_dir = s.string();
  o.shard = {0, 2};
  const jobs::CampaignOutcome r0 = jobs::runCampaign(c, o);
  EXPECT_EQ(r0.in_shard, 6u);
  o.shard = {1, 2};
  (void)jobs::runCampaign(c, o);
  EXPECT_TRUE(std::filesystem::exists(s / "runs.shard-0-of-2.jsonl"));
  EXPECT_TRUE(std::filesystem::exists(s / "runs.shard-1-of-2.jsonl"));
  const auto la = linesById(c, a.string()), lb = linesById(c, b.string()), ls = linesById(c, s.string());
  ASSERT_EQ(la.size(), 12u);
  EXPECT_EQ(la, lb);
  EXPECT_EQ(la, ls);
  // Every line is whole: a plan status, and an execution or a failure stage.
  for (const auto& [id, j] : la) {
    EXPECT_TRUE(j["plan"].is_object()) << id;
    EXPECT_TRUE(j["success"].get<bool>() || j["failure"]["reason"].is_string()) << id;
  }
  for (const auto& d : {a, b, s}) std::filesystem::remove_all(d);
}

TEST(CampaignRunner, ResumesSkippingFinishedRunsAndRedoesATornLine) {
  const io::Campaign c = io::readCampaign(smallCampaign(), "");
  const auto d = scratch("resume");
  jobs::CampaignOptions o;
  o.out_dir = d.string();
  o.shard = {0, 3};
  EXPECT_EQ(jobs::runCampaign(c, o).ran, 4u);
  // A run killed while writing: half a line at the end of the file.
  {
    std::ofstream f(d / "runs.shard-0-of-3.jsonl", std::ios::app);
    f << R"({"format":"slipstep.campaign_run/1","campaign":"test_sm)";
  }
  o.shard = {};
  const jobs::CampaignOutcome r = jobs::runCampaign(c, o);
  EXPECT_EQ(r.in_shard, 12u);
  EXPECT_EQ(r.skipped, 4u);
  EXPECT_EQ(r.ran, 8u);
  const auto lines = linesById(c, d.string());
  EXPECT_EQ(lines.size(), 12u);
  EXPECT_EQ(jobs::readCampaignRuns(d.string(), c).size(), 12u);  // the torn line is gone
  // A stop flag already set: nothing more runs, and it says so.
  std::filesystem::remove(d / "runs.jsonl");
  std::atomic<bool> stop{true};
  o.stop = &stop;
  const jobs::CampaignOutcome stopped = jobs::runCampaign(c, o);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_EQ(stopped.ran, 0u);
  // Runs of another version of the campaign are refused, naming both.
  Json changed = smallCampaign();
  changed["robots"][0]["goal"]["x"] = 0.55;
  const io::Campaign c2 = io::readCampaign(changed, "");
  EXPECT_NE(c2.digest, c.digest);
  try {
    (void)jobs::readCampaignRuns(d.string(), c2);
    ADD_FAILURE() << "runs of another campaign version accepted";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.path(), "--out");
    EXPECT_NE(e.rule().find(c.digest), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(d);
}

}  // namespace

// The held-out campaigns are statistical checks of the executors' behaviour, and run in the
// Release suite only (the README's test command): under the sanitizers (SLIPSTEP_SLOWDOWN 8)
// their runs took 100-200 s each (17 times their Release time; the biped's would take over 20
// minutes), while the campaign runner's code paths are what the sanitizers are for, and
// CampaignRunner.* exercise those there.
#if SLIPSTEP_SLOWDOWN == 1
namespace {

Json readJsonFile(const std::string& file) {
  std::ifstream in(file);
  return Json::parse(in);
}

// Out of sample: a held-out campaign (seeds nothing was tuned on) must succeed about as often
// as the same runs did in sample (the stored summary data/campaigns/results/IN.summary.json,
// written by scripts/run-campaigns.sh): at least the in-sample rate less two binomial standard
// deviations of the held-out count. The stored in-sample summary must be of the current
// campaign and models (its digest), or the test fails: rerun scripts/run-campaigns.sh. The
// floor must exceed `min_floor`, or the check says nothing.
void checkHeldOut(const std::string& in_sample_name, const std::string& held_name, double min_floor = 0.5) {
  const io::Campaign in_sample =
      io::readCampaign(readJsonFile(kData + "/campaigns/" + in_sample_name + ".json"), kData + "/campaigns");
  const Json stored = readJsonFile(kData + "/campaigns/results/" + in_sample_name + ".summary.json");
  ASSERT_EQ(stored["digest"], in_sample.digest)
      << "results/" << in_sample_name << ".summary.json is stale: rerun scripts/run-campaigns.sh";
  ASSERT_EQ(stored["finished"], stored["runs"]);
  const io::Campaign held = io::readCampaign(readJsonFile(kData + "/campaigns/" + held_name + ".json"), kData + "/campaigns");
  // Disjoint seeds, the same runs otherwise.
  EXPECT_GE(held.seed_first, in_sample.seed_first + static_cast<std::uint64_t>(in_sample.seed_count));
  ASSERT_EQ(held.robots.size(), 1u);
  EXPECT_EQ(held.robots[0].roughness, in_sample.robots[0].roughness);
  EXPECT_EQ(held.robots[0].goal_x, in_sample.robots[0].goal_x);
  EXPECT_EQ(held.engine, "mujoco");
  EXPECT_EQ(held.replan_horizon, in_sample.replan_horizon);

  const auto d = scratch(held_name);
  jobs::CampaignOptions o;
  o.out_dir = d.string();
  o.jobs = 2;
  (void)jobs::runCampaign(held, o);
  const Json s = io::campaignSummary(held, jobs::readCampaignRuns(d.string(), held));
  ASSERT_EQ(s["finished"], s["runs"]);
  const double n = s["finished"].get<double>();
  const double rate = s["successes"].get<double>() / n;
  const double p_in = stored["successes"].get<double>() / stored["finished"].get<double>();
  const double floor = p_in - 2.0 * std::sqrt(p_in * (1.0 - p_in) / n);
  for (const Json& row : s["robots"][0]["rows"])
    std::printf("  held out %s %.3g m: %d of %d\n", row["family"].get<std::string>().c_str(), row["roughness"].get<double>(),
                row["successes"].get<int>(), row["runs"].get<int>());
  std::printf("  %s: %.0f of %.0f runs succeed (%.1f %%); in sample (%s) %.1f %%; floor %.1f %%\n", held_name.c_str(), rate * n,
              n, 100 * rate, in_sample_name.c_str(), 100 * p_in, 100 * floor);
  EXPECT_GE(rate, floor);
  EXPECT_GT(floor, min_floor);  // the check means something only while the executor succeeds in sample
  std::filesystem::remove_all(d);
}

}  // namespace

// The 3-link's 7-hop runs (data/campaigns/heldout.json, seeds 1001-1010) against seeds 1-60.
// (The reference had 20 seeds until their 88 % proved lucky: seeds 21-40 and 41-60 gave 79 %
// each; data/campaigns/README.md.)
TEST(CampaignHeldOut, ThreeLinkSucceedsAsOftenAsInSample) { checkHeldOut("tamaddoni3_short", "heldout"); }

// The 3-link's 14-16 hop runs with a variable take-off, replanning at every apex
// (data/campaigns/heldout_variable.json, seeds 1001-1010) against seeds 1-20.
TEST(CampaignHeldOut, ThreeLinkVariableTakeoffReplanningSucceedsAsOftenAsInSample) {
  checkHeldOut("tamaddoni3_variable_replan", "heldout_variable");
}

// The biped's 23-step runs planned once (data/campaigns/heldout_garofalo5.json, seeds
// 1001-1010) against seeds 1-20 (80 s on 2 threads).
TEST(CampaignHeldOut, BipedSucceedsAsOftenAsInSample) { checkHeldOut("garofalo5", "heldout_garofalo5"); }

// The 4-link's 20-or-more-hop runs (data/campaigns/heldout_guo4.json, seeds 1001-1010) against
// seeds 1-20 (about 20 s on 2 threads). Far below its target in sample (28 of 120), so the floor
// only says the held-out seeds succeed about as often: above 5 %.
TEST(CampaignHeldOut, FourLinkSucceedsAsOftenAsInSample) { checkHeldOut("guo4", "heldout_guo4", 0.05); }
#endif  // SLIPSTEP_SLOWDOWN == 1

// Replanning campaigns: every run replans before every flight but the first, the line says how
// often and how far, and the summary gathers it; a replan horizon below the planner's 0.5 m is
// refused.
TEST(CampaignRunner, ReplanningRunsReplanBeforeEveryFlightButTheFirst) {
  Json j = smallCampaign();
  j["replan"] = {{"horizon", 0.5}};
  j["engine"] = "internal";
  j["seeds"]["count"] = 2;
  j["robots"][0]["families"].erase(1);
  j["robots"][0]["roughness"] = Json::array({0.001});
  const io::Campaign c = io::readCampaign(j, "");
  ASSERT_TRUE(c.replan_horizon.has_value());
  const auto d = scratch("replan");
  jobs::CampaignOptions o;
  o.out_dir = d.string();
  (void)jobs::runCampaign(c, o);
  const std::vector<Json> lines = jobs::readCampaignRuns(d.string(), c);
  ASSERT_EQ(lines.size(), 2u);
  for (const Json& l : lines) {
    ASSERT_TRUE(l["replans"].is_object()) << l.dump();
    const int steps = l["execution"]["steps"].get<int>();
    EXPECT_EQ(l["replans"]["count"].get<int>(), steps - 1) << l["run"];
    EXPECT_LE(l["replans"]["replaced"].get<int>(), steps - 1);
  }
  const Json s = io::campaignSummary(c, lines);
  EXPECT_EQ(s["mode"], "replan");
  EXPECT_EQ(s["robots"][0]["replanning"]["runs"], 2);
  j["replan"]["horizon"] = 0.3;
  expectFieldError(j, "replan.horizon", "must be in [0.5");
  std::filesystem::remove_all(d);
}
