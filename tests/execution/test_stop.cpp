// Cooperative cancellation and progress (common/stop_token.hpp) of the long computations: plan
// executions (ExecutorOptions::stop and ::progress, through the use case app::jobs::execute as the
// CLI and the service call it, on the MuJoCo plant and the internal one), the 4-link's gait
// optimisation (ShootingOptions::stop), the 5-DOF biped's walk (WalkOptions::stop, ::progress and
// the work bounds of its validation), the bipedal SLIP's simulation and basin, and the regulation
// experiment. The executions are the stored regression plans of data/regression, checked against
// their stored reports.
// Why: a stop must end the work soon, keep exactly the steps finished before it and say it was
// cancelled; an unset stop must change nothing; progress must count the steps as they finish.
#include "jobs/jobs.hpp"

#include <gtest/gtest.h>

#include <slipstep/bipedal_slip/bipedal_slip_sim.hpp>
#include <slipstep/bipedal_slip/vlo_map.hpp>
#include <slipstep/common/stop_token.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/robots/garofalo5_walk.hpp>
#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/execution/robots/guo4_gait.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace slipstep::stop_test {
namespace {

using app::jobs::Engine;
using execution::ExecutionResult;
using execution::ExecutionStatus;
using io::Json;

const std::string kData = SLIPSTEP_DATA_DIR;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ---- StopToken ----------------------------------------------------------------------------------

TEST(StopToken, DefaultNeverStops) {
  const common::StopToken none;
  EXPECT_FALSE(none.active());
  EXPECT_FALSE(none.cancelled());
  EXPECT_NO_THROW(none.throwIfCancelled());
}

TEST(StopToken, FollowsItsFlag) {
  std::atomic<bool> flag{false};
  const common::StopToken t(&flag);
  EXPECT_TRUE(t.active());
  EXPECT_FALSE(t.cancelled());
  EXPECT_NO_THROW(t.throwIfCancelled());
  flag = true;
  EXPECT_TRUE(t.cancelled());
  try {
    t.throwIfCancelled();
    FAIL() << "no Cancelled";
  } catch (const common::Cancelled& e) {
    EXPECT_STREQ(e.what(), "cancelled");
  }
  const common::StopToken copy = t;  // a copy views the same flag
  flag = false;
  EXPECT_FALSE(copy.cancelled());
}

// ---- plan executions ------------------------------------------------------------------------

std::string reportFile(const std::string& name, Engine e) {
  return kData + "/regression/" + name + (e == Engine::mujoco ? ".report.json" : ".internal.report.json");
}

// The regression plan `name` on the model `model` (data/models), as `slipstep execute` reads it
// (the plan's own terrain, the model's stored gaits beside it).
app::jobs::ExecuteInput input(const std::string& name, const std::string& model, Engine engine) {
  const io::PlanDocument plan = io::planFromJson(io::readRequestFile(kData + "/regression/" + name + ".plan.json"));
  EXPECT_TRUE(plan.terrain.has_value());
  const std::string model_file = kData + "/models/" + model + ".json";
  multibody::Robot robot = io::loadModelFile(model_file);
  app::jobs::ExecuteInput in{plan, robot, *plan.terrain, true, nullptr, engine, std::nullopt};
  in.gait_library = io::gaitLibraryFor(robot, model_file, io::GaitLibraryChoice{}, "gaits");
  return in;
}

// An execution with a stop flag and a record of the progress calls; `stop_after` > 0 sets the
// flag from the progress call of that step, `preset` before the run.
struct StoppableRun {
  ExecutionResult result;
  std::vector<std::pair<std::size_t, std::size_t>> progress;
};
StoppableRun execute(const app::jobs::ExecuteInput& in, bool preset, std::size_t stop_after) {
  std::atomic<bool> flag{preset};
  StoppableRun run;
  app::jobs::JobControl control;
  control.stop = common::StopToken(&flag);
  control.progress = [&](std::size_t done, std::size_t total, std::string_view) {
    run.progress.emplace_back(done, total);
    if (done == stop_after) flag = true;
  };
  run.result = app::jobs::execute(in, control);
  return run;
}

bool isCancelled(const ExecutionResult& r) { return r.message.find("cancelled") != std::string::npos; }

// A run stopped with k steps finished: failed at the take-off of its last step (0 with none),
// "step k: cancelled (t = ... s)", no plant fault.
void expectCancelledAfter(const ExecutionResult& r, std::size_t k) {
  EXPECT_EQ(r.status, ExecutionStatus::failed);
  EXPECT_TRUE(isCancelled(r)) << r.message;
  EXPECT_EQ(r.message.rfind("step " + std::to_string(k) + ": cancelled (t = ", 0), 0u) << r.message;
  EXPECT_EQ(r.fault, multibody::FaultReason::none);
  ASSERT_EQ(r.steps.size(), k);
  EXPECT_EQ(r.fault_time, k == 0 ? 0.0 : r.steps.back().t_takeoff);
}

// The stored report's status, step count and per-step tolerance verdicts, and its achieved
// footholds within 1e-6 m.
void expectStoredReport(const ExecutionResult& r, const std::string& name, Engine e) {
  const Json stored = io::readRequestFile(reportFile(name, e));
  EXPECT_EQ(std::string(toString(r.status)), stored["status"].get<std::string>()) << r.message;
  ASSERT_EQ(r.steps.size(), stored["steps"].size()) << r.message;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const Json& s = stored["steps"][i];
    EXPECT_EQ(r.steps[i].within_tolerance, s["within_tolerance"].get<bool>()) << "step " << i;
    EXPECT_NEAR(r.steps[i].foothold_achieved.x, s["foothold"]["achieved"]["x"].get<double>(), 1e-6) << "step " << i;
  }
}

// Two runs of the same steps, to the bit.
void expectSameStep(const execution::ExecutedStep& a, const execution::ExecutedStep& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.foothold_achieved.x, b.foothold_achieved.x);
  EXPECT_EQ(a.foothold_achieved.y, b.foothold_achieved.y);
  EXPECT_EQ(a.next_apex_achieved.x, b.next_apex_achieved.x);
  EXPECT_EQ(a.next_apex_achieved.y, b.next_apex_achieved.y);
  EXPECT_EQ(a.next_apex_achieved.vx, b.next_apex_achieved.vx);
  EXPECT_EQ(a.t_touchdown, b.t_touchdown);
  EXPECT_EQ(a.t_takeoff, b.t_takeoff);
  EXPECT_EQ(a.within_tolerance, b.within_tolerance);
}

std::vector<std::pair<std::size_t, std::size_t>> counted(std::size_t upto, std::size_t total) {
  std::vector<std::pair<std::size_t, std::size_t>> v;
  for (std::size_t i = 1; i <= upto; ++i) v.emplace_back(i, total);
  return v;
}

class ExecutionStop : public ::testing::TestWithParam<Engine> {
 protected:
  [[nodiscard]] Engine engine() const { return GetParam(); }
  // The stored status of tamaddoni3_rough on this plant (its report, data/regression/).
  [[nodiscard]] std::string roughStatus() const {
    return io::readRequestFile(reportFile("tamaddoni3_rough", engine()))["status"].get<std::string>();
  }
};

// The 3-link hopper's 9-step plan over 1 mm risers (every step run on both plants, with the
// status its stored report has): an unset flag changes nothing (the stored
// report, and the run without a token to the bit), and progress counts 1..9 of 9.
TEST_P(ExecutionStop, Tamaddoni3UnsetFlagGivesTheStoredReport) {
  const app::jobs::ExecuteInput in = input("tamaddoni3_rough", "tamaddoni3", engine());
  const ExecutionResult plain = app::jobs::execute(in);
  const StoppableRun run = execute(in, false, 0);
  expectStoredReport(run.result, "tamaddoni3_rough", engine());
  EXPECT_EQ(std::string(toString(run.result.status)), roughStatus());
  EXPECT_EQ(run.result.message, plain.message);
  EXPECT_FALSE(isCancelled(run.result));
  ASSERT_EQ(run.result.steps.size(), plain.steps.size());
  for (std::size_t i = 0; i < plain.steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    expectSameStep(run.result.steps[i], plain.steps[i]);
  }
  EXPECT_EQ(run.result.duration, plain.duration);
  EXPECT_EQ(run.progress, counted(9, 9));
}

TEST_P(ExecutionStop, FlagSetBeforeTheRunKeepsNoStep) {
  for (const auto& [name, model] : {std::pair{"tamaddoni3_flat", "tamaddoni3"}, std::pair{"guo4_flat", "guo4"},
                                    std::pair{"garofalo5_flat", "garofalo5"}}) {
    SCOPED_TRACE(name);
    const StoppableRun run = execute(input(name, model, engine()), true, 0);
    expectCancelledAfter(run.result, 0);
    EXPECT_TRUE(run.progress.empty());
    EXPECT_EQ(run.result.gaits_optimised, 0);
  }
}

// Stopped from the progress call of step k: exactly the k steps finished, as in the whole run.
TEST_P(ExecutionStop, Tamaddoni3FlagSetAfterStepKKeepsKSteps) {
  const app::jobs::ExecuteInput in = input("tamaddoni3_rough", "tamaddoni3", engine());
  const ExecutionResult whole = app::jobs::execute(in);
  ASSERT_EQ(whole.steps.size(), 9u);
  for (const std::size_t k : {std::size_t{1}, std::size_t{3}}) {
    SCOPED_TRACE("stopped after step " + std::to_string(k));
    const StoppableRun run = execute(in, false, k);
    const ExecutionResult& r = run.result;
    expectCancelledAfter(r, k);
    ASSERT_EQ(r.steps.size(), k);
    for (std::size_t i = 0; i < k; ++i) {
      SCOPED_TRACE("step " + std::to_string(i));
      expectSameStep(r.steps[i], whole.steps[i]);
    }
    EXPECT_EQ(run.progress, counted(k, 9));
  }
  // Set after the last step: nothing is left to stop, the run is the whole one.
  const StoppableRun last = execute(in, false, 9);
  EXPECT_EQ(std::string(toString(last.result.status)), roughStatus()) << last.result.message;
  EXPECT_EQ(last.result.steps.size(), 9u);
}

// The 4-link on its stored gaits: the same, over its 3-step flat plan.
TEST_P(ExecutionStop, Guo4FlagSetAfterStepOneKeepsOneStep) {
  const app::jobs::ExecuteInput in = input("guo4_flat", "guo4", engine());
  ASSERT_NE(in.gait_library, nullptr);
  const StoppableRun whole = execute(in, false, 0);
  expectStoredReport(whole.result, "guo4_flat", engine());
  EXPECT_EQ(whole.progress, counted(3, 3));
  const StoppableRun run = execute(in, false, 1);
  expectCancelledAfter(run.result, 1);
  ASSERT_EQ(run.result.steps.size(), 1u);
  expectSameStep(run.result.steps[0], whole.result.steps[0]);
  EXPECT_EQ(run.progress, counted(1, 3));
}

// The running biped: stopped after its first step (of 4) on both plants; MuJoCo's whole run
// gives its stored report (degraded from step 1).
TEST_P(ExecutionStop, Garofalo5FlagSetAfterStepOneKeepsOneStep) {
  const app::jobs::ExecuteInput in = input("garofalo5_flat", "garofalo5", engine());
  const StoppableRun run = execute(in, false, 1);
  expectCancelledAfter(run.result, 1);
  ASSERT_EQ(run.result.steps.size(), 1u);
  const Json stored = io::readRequestFile(reportFile("garofalo5_flat", engine()));
  EXPECT_EQ(run.result.steps[0].within_tolerance, stored["steps"][0]["within_tolerance"].get<bool>());
  EXPECT_NEAR(run.result.steps[0].foothold_achieved.x, stored["steps"][0]["foothold"]["achieved"]["x"].get<double>(), 1e-6);
  EXPECT_EQ(run.progress, counted(1, 4));
  if (engine() == Engine::mujoco) {  // the internal plant's whole run is the slowest here (1.6 s)
    const StoppableRun whole = execute(in, false, 0);
    expectStoredReport(whole.result, "garofalo5_flat", engine());
    EXPECT_EQ(whole.progress, counted(4, 4));
    expectSameStep(run.result.steps[0], whole.result.steps[0]);
  }
}

INSTANTIATE_TEST_SUITE_P(Engines, ExecutionStop, ::testing::Values(Engine::mujoco, Engine::internal),
                         [](const ::testing::TestParamInfo<Engine>& i) { return std::string(app::jobs::toString(i.param)); });

// ---- the 4-link's gait optimisation ---------------------------------------------------------

// Sets the flag after `delay` from another thread (joined on destruction).
class DelayedStop {
 public:
  DelayedStop(std::atomic<bool>& flag, std::chrono::milliseconds delay)
      : thread_([&flag, delay] {
          std::this_thread::sleep_for(delay);
          flag = true;
        }) {}
  ~DelayedStop() { thread_.join(); }
  DelayedStop(const DelayedStop&) = delete;
  DelayedStop& operator=(const DelayedStop&) = delete;

 private:
  std::thread thread_;
};

// A cold solve of the nominal gait takes seconds in Release (test_guo_library); a stop ends it
// within one shooting evaluation's Jacobian.
constexpr double kStopLatency = 1.0 * SLIPSTEP_SLOWDOWN;  // s

TEST(GaitOptimisationStop, ASetFlagThrowsCancelled) {
  const multibody::Robot robot = io::loadModelFile(kData + "/models/guo4.json");
  const execution::guo4::ExecutorSettings settings;
  const multibody::Model model = execution::guo4::executionModel(robot.model, settings);
  const execution::guo4::GaitParams params = execution::guo4::gaitParams(execution::guo4::Command{}, settings);
  execution::guo4::ShootingOptions options = execution::guo4::executorShooting(settings);
  std::atomic<bool> flag{true};
  options.stop = common::StopToken(&flag);
  EXPECT_THROW((void)execution::guo4::optimiseGait(model, params, options), common::Cancelled);

  flag = false;  // set while it optimises
  const Clock::time_point t0 = Clock::now();
  {
    const DelayedStop later(flag, std::chrono::milliseconds(100));
    EXPECT_THROW((void)execution::guo4::optimiseGait(model, params, options), common::Cancelled);
  }
  EXPECT_LT(secondsSince(t0), 0.1 + kStopLatency);
}

// An execution that has to optimise its first gait (no stored gaits, no shared cache) stops in
// the optimisation: failed, no step, cancelled, no gait counted.
TEST(GaitOptimisationStop, AnExecutionStopsInItsGaitOptimisation) {
  const io::PlanDocument plan = io::planFromJson(io::readRequestFile(kData + "/regression/guo4_flat.plan.json"));
  const multibody::Robot robot = io::loadModelFile(kData + "/models/guo4.json");
  const terrain::Terrain terrain(*plan.terrain);
  execution::ExecutorOptions o;
  o.guo.controller = execution::guo4::Controller::gaits;
  o.guo.gait_library = nullptr;
  o.guo.shared_cache = false;
  std::atomic<bool> flag{false};
  o.stop = common::StopToken(&flag);
  std::size_t progressed = 0;
  o.progress = [&](std::size_t, std::size_t) { ++progressed; };
  const Clock::time_point t0 = Clock::now();
  ExecutionResult r;
  {
    const DelayedStop later(flag, std::chrono::milliseconds(100));
    r = execution::executePlan(robot, terrain, plan.slip, plan.steps, o, {});
  }
  EXPECT_LT(secondsSince(t0), 0.1 + kStopLatency);
  expectCancelledAfter(r, 0);
  EXPECT_EQ(r.gaits_optimised, 0);
  EXPECT_EQ(progressed, 0u);
}

// ---- the 5-DOF biped's walk -------------------------------------------------------------------

const multibody::Robot& garofalo() {
  static const multibody::Robot r = io::loadModelFile(kData + "/models/garofalo5.json");
  return r;
}

TEST(WalkStop, ProgressSettingTheFlagAtStepThreeEndsTheWalkThere) {
  const bipedal_slip::BipedalSlipParams slip;
  execution::garofalo5::WalkOptions o;
  o.steps = 10;
  o.record_dt = 1e-2;
  std::atomic<bool> flag{false};
  std::vector<std::pair<int, int>> calls;
  o.stop = common::StopToken(&flag);
  o.progress = [&](int done, int total) {
    calls.emplace_back(done, total);
    if (done == 3) flag = true;
  };
  const execution::garofalo5::WalkResult r = execution::garofalo5::simulateWalk(garofalo().model, slip, o);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.fault, "cancelled");
  EXPECT_EQ(r.steps_completed, 3);
  ASSERT_EQ(r.impacts.size(), 3u);
  EXPECT_EQ(calls, (std::vector<std::pair<int, int>>{{1, 10}, {2, 10}, {3, 10}}));
  EXPECT_EQ(r.fault_time, r.impacts.back().t);  // the walk stopped at the touch-down it had reached
  EXPECT_FALSE(r.samples.empty());

  // The same three steps as a walk of three steps without a stop (to the bit).
  execution::garofalo5::WalkOptions three = o;
  three.steps = 3;
  three.stop = {};
  three.progress = {};
  const execution::garofalo5::WalkResult w = execution::garofalo5::simulateWalk(garofalo().model, slip, three);
  ASSERT_TRUE(w.ok) << w.fault;
  EXPECT_EQ(w.steps_completed, 3);
  ASSERT_EQ(w.impacts.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.impacts[i].t, w.impacts[i].t) << i;
    EXPECT_EQ(r.impacts[i].leg, w.impacts[i].leg) << i;
    EXPECT_EQ(r.impacts[i].energy_lost, w.impacts[i].energy_lost) << i;
  }
}

TEST(WalkStop, AFlagSetBeforeTheWalkStopsItAtTheStart) {
  execution::garofalo5::WalkOptions o;
  std::atomic<bool> flag{true};
  o.stop = common::StopToken(&flag);
  const execution::garofalo5::WalkResult r =
      execution::garofalo5::simulateWalk(garofalo().model, bipedal_slip::BipedalSlipParams{}, o);
  EXPECT_EQ(r.fault, "cancelled");
  EXPECT_EQ(r.steps_completed, 0);
  EXPECT_EQ(r.fault_time, 0.0);
  EXPECT_TRUE(r.impacts.empty());
}

// The work bounds: dt >= 1e-6 s, t_max / dt <= 2e6 RK4 steps and t_max / record_dt <= 1e6
// samples, refused naming the field before anything runs; at the bounds a walk is accepted
// (stopped at once by a set flag, so that none is run).
TEST(WalkStop, ValidationBoundsTheWork) {
  const bipedal_slip::BipedalSlipParams slip;
  auto refusal = [&](double dt, double t_max, double record_dt) -> std::string {
    execution::garofalo5::WalkOptions o;
    o.dt = dt;
    o.t_max = t_max;
    o.record_dt = record_dt;
    std::atomic<bool> flag{true};
    o.stop = common::StopToken(&flag);
    try {
      const execution::garofalo5::WalkResult r = execution::garofalo5::simulateWalk(garofalo().model, slip, o);
      EXPECT_EQ(r.fault, "cancelled");
      return "";
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
  };
  auto field = [](const std::string& what) { return what.substr(0, what.find(':')); };
  EXPECT_EQ(field(refusal(9.99e-7, 1.0, 0.0)), "dt");          // below 1e-6 s
  EXPECT_EQ(field(refusal(5e-7, 0.5, 0.0)), "dt");             // below 1e-6 s, however short the walk
  EXPECT_EQ(refusal(1e-6, 2.0, 0.0), "");                      // 2e6 steps: at the bound
  EXPECT_EQ(field(refusal(1e-6, 2.01, 0.0)), "dt");            // 2.01e6 steps
  EXPECT_EQ(field(refusal(1e-3, 3600.0, 0.0)), "dt");          // 3.6e6 steps
  EXPECT_EQ(refusal(5e-4, 1000.0, 0.0), "");                   // 2e6 steps
  EXPECT_EQ(field(refusal(5e-4, 1000.5, 0.0)), "dt");
  EXPECT_EQ(refusal(5e-4, 100.0, 1e-4), "");                   // 1e6 samples: at the bound
  EXPECT_EQ(field(refusal(5e-4, 200.0, 1e-4)), "record_dt");   // 2e6 samples
  EXPECT_NE(refusal(5e-4, 200.0, 1e-4).find("1e6"), std::string::npos);
  EXPECT_NE(refusal(1e-3, 3600.0, 0.0).find("2e6"), std::string::npos);
}

// ---- the bipedal SLIP ---------------------------------------------------------------------------

const bipedal_slip::VloFixedPoint& fixedPoint() {
  static const bipedal_slip::VloFixedPoint fp =
      bipedal_slip::findVloFixedPoint(bipedal_slip::BipedalSlipParams{}, bipedal_slip::VloPoint{0.975, 0.0});
  return fp;
}

TEST(BipedalSlipStop, ASetFlagEndsTheSimulationCancelled) {
  const bipedal_slip::BipedalSlipParams p;
  ASSERT_TRUE(fixedPoint().converged);
  const bipedal_slip::BipedalSlipState start = bipedal_slip::vloHybridState(p, fixedPoint().point, p.energy);
  bipedal_slip::SlipSimOptions o;
  o.t_max = 2.0;
  const bipedal_slip::SlipSimulation plain = bipedal_slip::simulateBipedalSlip(p, start, o);
  EXPECT_EQ(plain.status, bipedal_slip::SlipSimStatus::time_limit) << plain.reason;
  ASSERT_GT(plain.touchdowns, 2);

  std::atomic<bool> flag{false};
  o.stop = common::StopToken(&flag);
  const bipedal_slip::SlipSimulation unset = bipedal_slip::simulateBipedalSlip(p, start, o);
  EXPECT_EQ(unset.status, plain.status);
  EXPECT_EQ(unset.touchdowns, plain.touchdowns);
  EXPECT_EQ(unset.integrator_steps, plain.integrator_steps);
  EXPECT_EQ(unset.final_state.t, plain.final_state.t);

  flag = true;
  const bipedal_slip::SlipSimulation stopped = bipedal_slip::simulateBipedalSlip(p, start, o);
  EXPECT_EQ(stopped.status, bipedal_slip::SlipSimStatus::cancelled);
  EXPECT_EQ(toString(stopped.status), "cancelled");
  EXPECT_EQ(stopped.integrator_steps, 0u);
  EXPECT_EQ(stopped.touchdowns, 0);
  EXPECT_EQ(stopped.final_state.t, start.t);
}

// A basin stopped before it starts: every cell that needs an iteration is not_converged after 0
// iterations; the cells decided without iterating keep their outcome (off the section: a height
// above l0 or without the energy for it; converged: the fixed point itself). Expected outcomes
// from the section's energy balance at the vertical leg, computed here.
TEST(BipedalSlipStop, ABasinStoppedBeforeItStartsIteratesNoCell) {
  const bipedal_slip::BipedalSlipParams p;
  const bipedal_slip::VloFixedPoint& fp = fixedPoint();
  ASSERT_TRUE(fp.converged);
  bipedal_slip::VloBasinGrid g;  // heights fp, fp + 0.04, fp + 0.08 (above l0 = 1); three angles
  g.n_height = 3;
  g.height_min = fp.point.height;
  g.height_max = fp.point.height + 0.08;
  g.n_angle = 3;
  g.angle_min = fp.point.velocity_angle;
  g.angle_max = fp.point.velocity_angle + 0.2;
  bipedal_slip::VloBasinOptions o;
  o.max_steps = 5;
  o.tolerance = 1e-3;
  const bipedal_slip::VloBasin plain = bipedal_slip::vloBasin(p, fp.point, g, o);

  for (const int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    std::atomic<bool> flag{true};
    o.stop = common::StopToken(&flag);
    o.threads = threads;
    const bipedal_slip::VloBasin b = bipedal_slip::vloBasin(p, fp.point, g, o);
    ASSERT_EQ(b.cells.size(), 9u);
    int converged = 0;
    for (int ih = 0; ih < 3; ++ih)
      for (int ia = 0; ia < 3; ++ia) {
        SCOPED_TRACE("cell " + std::to_string(ih) + ", " + std::to_string(ia));
        const bipedal_slip::VloBasinCell& c = b.cells[static_cast<std::size_t>(ih * 3 + ia)];
        const double h = g.height_min + (g.height_max - g.height_min) * ih / 2.0;
        const double a = g.angle_min + (g.angle_max - g.angle_min) * ia / 2.0;
        EXPECT_NEAR(c.start.height, h, 1e-15);
        EXPECT_NEAR(c.start.velocity_angle, a, 1e-15);
        const double kinetic = p.energy - p.mass * p.gravity * h - 0.5 * p.k * (p.l0 - h) * (p.l0 - h);
        const bool on_section = h > 0.0 && h <= p.l0 && std::abs(a) < 0.5 * std::numbers::pi && kinetic > 0.0;
        const bool at_fixed_point =
            std::max(std::abs(h - fp.point.height), std::abs(a - fp.point.velocity_angle)) < o.tolerance;
        const bipedal_slip::VloBasinOutcome want = !on_section       ? bipedal_slip::VloBasinOutcome::not_on_section
                                                   : at_fixed_point ? bipedal_slip::VloBasinOutcome::converged
                                                                    : bipedal_slip::VloBasinOutcome::not_converged;
        EXPECT_EQ(c.outcome, want) << toString(c.outcome);
        EXPECT_EQ(c.steps, 0);
        converged += want == bipedal_slip::VloBasinOutcome::converged ? 1 : 0;
      }
    EXPECT_EQ(b.converged, converged);
    EXPECT_EQ(converged, 1);  // the fixed point's own cell
  }
  // The same grid without a stop iterates the on-section cells off the fixed point.
  int iterated = 0;
  for (const bipedal_slip::VloBasinCell& c : plain.cells) iterated += c.steps > 0 ? 1 : 0;
  EXPECT_EQ(iterated, 2);  // (fp, fp + 0.1 rad) and (fp, fp + 0.2 rad)
}

// ---- the regulation experiment -----------------------------------------------------------------

TEST(ExperimentStop, ASetFlagFailsTheRunCancelledWithNoStep) {
  const dynamics::SlipParams p(regulation::paperRegulationSlip());
  terrain::TerrainSpec flat;
  flat.profile = {{-5.0, 0.0}, {500.0, 0.0}};
  const terrain::Terrain t(flat);
  regulation::ExperimentSpec e;
  e.start = {0.0, 1.3, 2.0};
  e.target = 2.5;
  e.steps = 6;
  e.check_leg_clearance = false;
  const regulation::ExperimentResult plain = regulation::runExperiment(p, t, e);
  ASSERT_EQ(plain.status, regulation::ExperimentStatus::completed) << plain.message;
  ASSERT_EQ(plain.steps.size(), 6u);

  std::atomic<bool> flag{false};
  e.stop = common::StopToken(&flag);
  const regulation::ExperimentResult unset = regulation::runExperiment(p, t, e);
  EXPECT_EQ(unset.status, regulation::ExperimentStatus::completed);
  ASSERT_EQ(unset.steps.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(unset.steps[i].achieved, plain.steps[i].achieved) << i;

  flag = true;
  const regulation::ExperimentResult r = regulation::runExperiment(p, t, e);
  EXPECT_EQ(r.status, regulation::ExperimentStatus::failed);
  EXPECT_EQ(r.failure, regulation::ExperimentFailure::cancelled);
  EXPECT_EQ(toString(r.failure), "cancelled");
  EXPECT_TRUE(r.steps.empty());
  EXPECT_EQ(r.message.rfind("step 0:", 0), 0u) << r.message;
  EXPECT_EQ(r.steps_to_target, -1);
}

}  // namespace
}  // namespace slipstep::stop_test
