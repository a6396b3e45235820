// `slipstep serve` bounded: every method's work limited before it starts, stoppable by
// $/cancelRequest, shutdown and the server's time cap, off the reading thread; overload
// answered "busy"; progress reported on request; files confined to the data roots
// (docs/INTERFACE.md, service section). Each test talks to the real process through its
// pipes. Latency allowances are the contract's (10 ms for a jump behind other work, 50 ms
// for a stop, 1 s for an exit), scaled by SLIPSTEP_SLOWDOWN under the sanitizers.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "service_session.hpp"

namespace {

using namespace slipstep::test::service;
namespace fs = std::filesystem;

constexpr double kStopMs = 50.0 * SLIPSTEP_SLOWDOWN;   // a stop reaches running work
constexpr double kJumpMs = 10.0 * SLIPSTEP_SLOWDOWN;   // a jump behind other work
constexpr double kExitMs = 1000.0 * SLIPSTEP_SLOWDOWN; // shutdown to exit

/// A walk of the 5-DOF biped long enough to outlast any test (10 minutes of walking, about a
/// minute of computing).
json longRobotWalk() {
  return {{"model", dataPath("models/garofalo5.json")}, {"k_E", 5.0}, {"t_max", 600.0}, {"steps", 1000}, {"record_dt", 0.01}};
}

/// The running biped's plan, executed in the home simulator: seconds of work.
json slowExecute() {
  return {{"plan", loadJson(dataPath("regression/garofalo5_flat.plan.json"))},
          {"model", dataPath("models/garofalo5.json")},
          {"engine", "internal"}};
}

/// Sends `req`, waits `settle_ms` so the work is running, cancels it and returns the answer
/// and the milliseconds from the cancel to the answer.
std::pair<json, double> cancelWhileRunning(Service& s, const std::string& method, const json& params, const json& id,
                                           int settle_ms) {
  s.send(request(method, params, id));
  std::this_thread::sleep_for(std::chrono::milliseconds(settle_ms));
  const auto t0 = Clock::now();
  s.send(cancel(id));
  const auto r = s.waitFor(id, 20000);
  const double ms = msSince(t0);
  if (!r) {
    ADD_FAILURE() << method << " did not answer after its cancel; stderr: " << s.child().stderrText();
    return {nullptr, ms};
  }
  return {*r, ms};
}

/// Shuts the service down and checks it answers and exits 0 within the contract's second.
void expectPromptExit(Service& s) {
  const auto t0 = Clock::now();
  s.send(request("shutdown", nullptr, "bye"));
  const auto r = s.waitFor("bye", static_cast<int>(kExitMs) + 2000);
  ASSERT_TRUE(r) << "no answer to shutdown; stderr: " << s.child().stderrText();
  EXPECT_TRUE(r->contains("result")) << r->dump();
  const std::optional<int> rc = s.child().waitExit(static_cast<int>(kExitMs) + 3000);
  EXPECT_EQ(rc, std::optional<int>(0)) << s.child().stderrText();
  EXPECT_LT(msSince(t0), kExitMs) << "shutdown to exit";
}

// =========================================================================== walk bounded ==

// Defect: dt = 1e-300 was accepted and `t += h` then never advances: the walk never ended.
TEST(ServiceBounds, WalkStepTooSmallIsRefused) {
  Service s;
  json w = longRobotWalk();
  w["dt"] = 1e-300;
  const json r = s.call("walk", w, 1, 5000);
  expectInvalidParams(r, "dt", "dt 1e-300");
  s.expectAlive();
}

// Defect: dt = 1e-9 with t_max = 600 is 6e11 RK4 steps; the estimate refuses it before work,
// naming the limit.
TEST(ServiceBounds, WalkIntegratorStepsAreEstimatedAndRefused) {
  Service s;
  json w = longRobotWalk();
  w["dt"] = 1e-5;  // 6e7 steps
  const json r = s.call("walk", w, 1, 5000);
  expectInvalidParams(r, "dt", "6e7 integrator steps");
  EXPECT_NE(errorText(r).find("integrator steps"), std::string::npos) << r.dump();
  // The template's basin: 200 x 200 cells x 1000 map iterations.
  const json basin = {{"controller", "slip"},
                      {"basin",
                       {{"height_min", 0.9}, {"height_max", 1.0}, {"angle_min", -0.3}, {"angle_max", 0.3},
                        {"n_height", 200}, {"n_angle", 200}, {"max_steps", 1000}}}};
  const json rb = s.call("walk", basin, 2, 5000);
  expectInvalidParams(rb, "basin", "4e7 basin iterations");
  s.expectAlive();
}

// Defect: a walk took no stop token; $/cancelRequest now stops it within 50 ms.
TEST(ServiceBounds, WalkIsCancelledPromptly) {
  Service s;
  const auto [r, ms] = cancelWhileRunning(s, "walk", longRobotWalk(), "w1", 300);
  EXPECT_EQ(errorCode(r), -32800) << r.dump().substr(0, 300);
  EXPECT_LT(ms, kStopMs) << "cancel to answer";
  s.expectAlive();
}

// Defect: shutdown joined a worker running a walk, so the process never exited.
TEST(ServiceBounds, ShutdownStopsAWalkAndExitsWithinASecond) {
  Service s;
  s.send(request("walk", longRobotWalk(), "w2"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  expectPromptExit(s);
}

// ======================================================================= execute bounded ==

TEST(ServiceBounds, ExecuteIsCancelledPromptlyWithItsPartialReport) {
  Service s;
  const auto [r, ms] = cancelWhileRunning(s, "execute", slowExecute(), "e1", 400);
  ASSERT_EQ(errorCode(r), -32800) << r.dump().substr(0, 300);
  EXPECT_LT(ms, kStopMs) << "cancel to answer";
  const json& rep = r["error"]["data"]["execution"];
  EXPECT_EQ(rep.value("format", ""), "slipstep.execution/1") << r.dump().substr(0, 300);
  EXPECT_EQ(rep.value("status", ""), "failed");
  EXPECT_NE(rep.value("message", "").find("cancelled"), std::string::npos) << rep.value("message", "");
  s.expectAlive();
}

TEST(ServiceBounds, ExecuteRefusesAPlanBeyondItsStepLimit) {
  Service s;
  json p = slowExecute();
  json& steps = p["plan"]["steps"];
  const json one = steps[0];
  while (steps.size() <= 1000) steps.push_back(one);
  const json r = s.call("execute", p, 1, 20000);
  expectInvalidParams(r, "plan.steps", "1001 steps");
  s.expectAlive();
}

// ================================================================= reading thread is free ==

// A terrain whose segmentation is costly: a fine profile under many obstacles that span it.
json heavySegmentParams(int obstacles, int vertices) {
  json obs = json::array();
  for (int k = 0; k < obstacles; ++k) {
    json poly = json::array();
    for (int v = 0; v < vertices; ++v) {
      const double a = 2.0 * kPi * v / vertices;
      poly.push_back({50.0 + 49.0 * std::cos(a), 0.5 + 0.001 * k + 0.2 * std::sin(a)});
    }
    obs.push_back(poly);
  }
  json profile = json::array();
  for (int i = 0; i <= 20000; ++i) profile.push_back({0.005 * i, 0.0});
  return {{"terrain", {{"format", "slipstep.terrain/1"}, {"profile", profile}, {"obstacles", obs}}}};
}

// Defect: segment ran on the reading thread; a jump sent behind it waited for it.
TEST(ServiceBounds, JumpIsAnsweredWhileASegmentRuns) {
  Service s;
  s.send(request("segment", heavySegmentParams(90, 100), "seg"));  // 7e8 of the 1e9 allowed: about a second
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto t0 = Clock::now();
  const json r = s.call("jump", jumpParams(), "j1");
  EXPECT_TRUE(r.contains("result")) << r.dump().substr(0, 200);
  EXPECT_LT(msSince(t0), kJumpMs) << "a jump behind a segment";
  const auto seg = s.waitFor("seg", 60000);
  ASSERT_TRUE(seg);
  EXPECT_TRUE(seg->contains("result")) << seg->dump().substr(0, 300);
}

// The segmentation's cost (profile segments x obstacle vertices) is estimated and refused
// past its limit before any work.
TEST(ServiceBounds, SegmentBeyondItsCostIsRefused) {
  Service s;
  const json r = s.call("segment", heavySegmentParams(400, 500), 1, 20000);
  expectInvalidParams(r, "terrain.obstacles", "2e5 obstacle vertices over 2e4 segments: 1.6e10");
  // Candidates are counted before they are built: 100 km at 1 cm.
  const json big = {{"terrain", {{"format", "slipstep.terrain/1"}, {"profile", {{0.0, 0.0}, {1e5, 0.0}}}}},
                    {"resolution", 0.01}};
  expectInvalidParams(s.call("segment", big, 2), "resolution", "1e7 candidates");
  s.expectAlive();
}

// Defect: a 32 MiB line was parsed on the reading thread; a jump behind it waited.
TEST(ServiceBounds, JumpIsAnsweredWhileAHugeLineIsParsed) {
  Service s;
  std::string big = R"({"jsonrpc":"2.0","id":"big","method":"segment","params":{"terrain":{"profile":[)";
  for (int i = 0; big.size() < (32u << 20); ++i) big += (i ? ",[" : "[") + std::to_string(i * 1e-3) + ",0.0]";
  big += "]}}}";
  s.sendLine(big);
  const auto t0 = Clock::now();
  const json r = s.call("jump", jumpParams(), "j2");
  EXPECT_TRUE(r.contains("result")) << r.dump().substr(0, 200);
  EXPECT_LT(msSince(t0), kJumpMs) << "a jump behind a 32 MiB line";
  ASSERT_TRUE(s.waitFor("big", 60000));
}

// ========================================================================= work stoppable ==

// Defect: a plan sent as a notification had a stop flag nobody could reach, so shutdown
// waited for its whole time limit.
TEST(ServiceBounds, ShutdownStopsAPlanSentAsANotification) {
  Service s;
  s.send(notification("plan", slowPlanParams(60.0)));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  expectPromptExit(s);
}

// Defect: the same with "id": null (a request, answered with id null).
TEST(ServiceBounds, ShutdownStopsAPlanWithANullId) {
  Service s;
  s.send(request("plan", slowPlanParams(60.0), nullptr));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  expectPromptExit(s);
}

// A shutdown inside a batch that runs on a worker: the reader, waiting for input, sees it
// within its 20 ms poll, and the walk after it in the batch is stopped.
TEST(ServiceBounds, ShutdownInsideASlowBatchEndsTheService) {
  Service s;
  const auto t0 = Clock::now();
  s.send(json::array({request("shutdown", nullptr, "bye"), request("walk", longRobotWalk(), "w")}));
  const auto r = s.next(static_cast<int>(kExitMs) + 3000);
  ASSERT_TRUE(r && r->is_array()) << (r ? r->dump().substr(0, 300) : "no answer");
  ASSERT_EQ(r->size(), 2u);
  EXPECT_TRUE((*r)[0].contains("result")) << r->dump().substr(0, 300);
  EXPECT_EQ(errorCode((*r)[1]), -32800) << r->dump().substr(0, 300);
  EXPECT_EQ(s.child().waitExit(static_cast<int>(kExitMs) + 3000), std::optional<int>(0)) << s.child().stderrText();
  EXPECT_LT(msSince(t0), kExitMs) << "shutdown to exit";
}

// Defect: the worker loop ran its whole queue when stopping (walks queued behind a plan).
TEST(ServiceBounds, ShutdownDoesNotRunTheQueue) {
  Service s({"--workers", "1"});
  s.send(request("plan", slowPlanParams(30.0), 100));
  for (int i = 1; i < 4; ++i) s.send(request("walk", longRobotWalk(), 100 + i));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  expectPromptExit(s);
}

// Defect: a time_limit of 3600 s could not be capped by the server.
TEST(ServiceBounds, MaxTimeCapsEveryMethod) {
  Service s({"--max-time", "0.5"});
  auto t0 = Clock::now();
  const json p = s.call("plan", slowPlanParams(3600.0), "p", 10000);
  EXPECT_TRUE(isCancelledAnswer(p) || (p.contains("result") && p["result"]["stats"].value("time_limit_hit", false)))
      << p.dump().substr(0, 300);
  EXPECT_LT(msSince(t0), 500.0 + 300.0 * SLIPSTEP_SLOWDOWN) << "plan under --max-time 0.5";
  t0 = Clock::now();
  const json w = s.call("walk", longRobotWalk(), "w", 10000);
  EXPECT_EQ(errorCode(w), -32800) << w.dump().substr(0, 300);
  EXPECT_NE(errorText(w).find("max-time"), std::string::npos) << w.dump().substr(0, 300);
  EXPECT_LT(msSince(t0), 500.0 + 300.0 * SLIPSTEP_SLOWDOWN) << "walk under --max-time 0.5";
  s.expectAlive();
}

// Defect: two requests with one id overwrote each other's stop flag.
TEST(ServiceBounds, DuplicateIdInFlightIsRefused) {
  Service s;
  s.send(request("plan", slowPlanParams(30.0), "same"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  s.send(request("plan", slowPlanParams(30.0), "same"));
  const auto dup = s.waitFor("same", 5000);
  ASSERT_TRUE(dup);
  EXPECT_EQ(errorCode(*dup), -32600) << dup->dump().substr(0, 300);
  EXPECT_NE(errorText(*dup).find("in flight"), std::string::npos) << dup->dump().substr(0, 300);
  // A jump with that id is refused too, though jumps take the fast path (plain_jump.hpp).
  s.send(request("jump", jumpParams(), "same"));
  const auto dup_jump = s.waitFor("same", 5000);
  ASSERT_TRUE(dup_jump);
  EXPECT_EQ(errorCode(*dup_jump), -32600) << dup_jump->dump().substr(0, 300);
  s.send(cancel("same"));
  const auto first = s.waitFor("same", 5000);
  ASSERT_TRUE(first);
  EXPECT_TRUE(isCancelledAnswer(*first)) << first->dump().substr(0, 300);
}

// ============================================================================== overload ==

TEST(ServiceBounds, OverloadIsAnsweredBusy) {
  Service s({"--workers", "1", "--queue", "2"});
  s.send(request("plan", slowPlanParams(30.0), 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the worker has taken it
  for (int i = 1; i < 6; ++i) s.send(request("plan", slowPlanParams(30.0), i));
  // One runs and two wait: the last three are answered busy at once.
  int busy = 0;
  while (busy < 3) {
    const auto r = s.next(5000);
    ASSERT_TRUE(r) << "busy answers so far: " << busy;
    const int code = errorCode(*r);
    ASSERT_TRUE(code <= -32000 && code >= -32099) << r->dump();
    EXPECT_GT((*r)["error"]["data"].value("retry_after_ms", 0), 0) << r->dump();
    EXPECT_GE((*r)["id"].get<int>(), 3) << "the first runs and the next two wait";
    ++busy;
  }
  s.expectSilence(200);  // the other three are running or queued, not refused
  // A jump is never queued, so overload does not reach it.
  const auto t0 = Clock::now();
  EXPECT_TRUE(s.call("jump", jumpParams(), "j").contains("result"));
  EXPECT_LT(msSince(t0), kJumpMs);
  expectPromptExit(s);
}

// ============================================================================== progress ==

TEST(ServiceBounds, ExecuteReportsProgressWhenAskedAtMostTenPerSecond) {
  Service s;
  json p = slowExecute();
  p["progress_token"] = "tok";
  s.send(request("execute", p, "e"));
  std::vector<std::pair<double, json>> progress;
  const auto t0 = Clock::now();
  std::optional<json> answer;
  while (!answer) {
    auto j = s.next(60000);
    ASSERT_TRUE(j) << s.child().stderrText();
    if (j->contains("method")) progress.emplace_back(msSince(t0), *j);
    else answer = j;
  }
  ASSERT_TRUE(answer->contains("result")) << answer->dump().substr(0, 300);
  const int total = static_cast<int>(p["plan"]["steps"].size());
  ASSERT_GE(progress.size(), 2u);
  for (std::size_t k = 0; k < progress.size(); ++k) {
    const json& m = progress[k].second;
    EXPECT_EQ(m["method"], "$/progress");
    EXPECT_EQ(m["params"]["token"], "tok");
    const json& v = m["params"]["value"];
    EXPECT_EQ(v["total"], total);
    EXPECT_LE(v["done"].get<int>(), total);
    EXPECT_TRUE(v["message"].is_string());
    if (k > 0) {
      EXPECT_GE(v["done"].get<int>(), progress[k - 1].second["params"]["value"]["done"].get<int>());
      // At most 10 per second: 100 ms apart (the pipe may bunch them; the service spaces them).
      EXPECT_GE(progress[k].first - progress[k - 1].first, 100.0 - 30.0) << "progress " << k;
    }
  }
  // Without a token: no progress.
  s.send(request("execute", slowExecute(), "e2"));
  const auto r = s.next(60000);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->contains("method")) << r->dump().substr(0, 200);
}

// =========================================================================== data roots ==

class ServiceRoots : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path base = fs::temp_directory_path() / ("slipstep_roots_" + std::to_string(::getpid()));
    root_ = base / "root";
    outside_ = base / "outside";
    fs::remove_all(root_.parent_path());
    fs::create_directories(root_);
    fs::create_directories(outside_);
    fs::copy_file(dataPath("terrains/water.json"), root_ / "water.json");
    fs::copy_file(dataPath("terrains/water.json"), outside_ / "water.json");
    std::ofstream(outside_ / "secret.txt") << kSecret << "\n";
    std::ofstream(root_ / "secret.txt") << kSecret << "\n";
    std::ofstream(root_ / "quoted.json") << "\"" << kSecret << " unterminated\n";
    fs::create_symlink(outside_ / "water.json", root_ / "link.json");
  }
  json planWith(const std::string& file) const {
    json p = waterPlanParams();
    p["terrain_file"] = file;
    return p;
  }
  static constexpr const char* kSecret = "TOPSECRET-sk-7f3a9b";
  fs::path root_, outside_;
};

TEST_F(ServiceRoots, PathsResolveOnlyInsideTheRoots) {
  Service s({"--data-root", root_.string()});
  const json in = s.call("plan", planWith((root_ / "water.json").string()), 1);
  EXPECT_TRUE(in.contains("result")) << in.dump().substr(0, 300);
  int id = 2;
  for (const std::string& f : {(outside_ / "water.json").string(), (root_ / ".." / "outside" / "water.json").string(),
                               (root_ / "link.json").string(), std::string("/etc/passwd"),
                               (outside_ / "nope.json").string()}) {
    SCOPED_TRACE(f);
    const json r = s.call("plan", planWith(f), id++);
    expectInvalidParams(r, "terrain_file", "outside the roots");
    EXPECT_NE(errorText(r).find("data root"), std::string::npos) << r.dump();
  }
  // The same rule for the model of an execute and the file of a campaign.
  json e = slowExecute();
  const json re = s.call("execute", e, id++);
  expectInvalidParams(re, "model", "a model outside the roots");
  const json rc = s.call("campaign", {{"campaign_file", (outside_ / "water.json").string()}}, id++);
  expectInvalidParams(rc, "campaign_file", "a campaign outside the roots");
}

TEST_F(ServiceRoots, NoAnswerQuotesAFile) {
  Service s({"--data-root", root_.string()});
  int id = 1;
  for (const fs::path& f : {root_ / "secret.txt", root_ / "quoted.json", outside_ / "secret.txt"}) {
    SCOPED_TRACE(f.string());
    const json r = s.call("plan", planWith(f.string()), id++);
    ASSERT_TRUE(r.contains("error")) << r.dump();
    EXPECT_EQ(r.dump().find("TOPSECRET"), std::string::npos) << r.dump();
    EXPECT_EQ(r.dump().find("7f3a9b"), std::string::npos) << r.dump();
  }
  EXPECT_EQ(s.child().stderrText().find("TOPSECRET"), std::string::npos);
}

}  // namespace
