// slipstep_bench_execution: the two plants an execution runs on, side by side (issue 16).
// - Plant stepping: each bundled model held in the air by a joint PD for 0.5 s of simulated
//   time, on MuJoCo (fixed step, the model's `mujoco.timestep`) and on the internal hybrid
//   simulator (adaptive Runge-Kutta with events). Printed: MuJoCo steps per second and, for
//   both, simulated seconds per wall second. Target: MuJoCo >= 50k steps/s per model.
// - Plan execution: a 20-step plan per robot on flat ground (planned for the model by the
//   graph planner), executed on each plant, controllers' own predictions included (the biped's
//   stance search, the 4-link's stored gaits). Printed: wall time per plan and per step.
//   Targets: <= 1 s per plan for the 3-link and the biped, <= 5 s for the 4-link.
// One run, one thread. Usage: slipstep_bench_execution [Google Benchmark flags].
#include "bench_support.hpp"

#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/plant.hpp>
#include <slipstep/execution/registry.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/mujoco/plant.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>

namespace {

namespace ex = slipstep::execution;
namespace mb = slipstep::multibody;
namespace io = slipstep::io;
using slipstep::terrain::Terrain;

const char* const kRobots[] = {"tamaddoni3", "guo4", "garofalo5"};
const char* const kRequests[] = {"tamaddoni_flat", "guo4_flat", "garofalo5_flat"};
constexpr int kPlanSteps = 20;

std::map<std::string, double> g_seconds;  // wall seconds per iteration, by "Plant/k/engine" or "Execute/k/engine"

std::string dataPath(const std::string& rel) { return std::string(SLIPSTEP_DATA_DIR) + "/" + rel; }

const mb::Robot& robot(int k) {
  static std::map<int, mb::Robot> cache;
  auto it = cache.find(k);
  if (it == cache.end()) it = cache.emplace(k, io::loadModelFile(dataPath(std::string("models/") + kRobots[k] + ".json"))).first;
  return it->second;
}

Terrain flatGround(double length) {
  slipstep::terrain::TerrainSpec s;
  s.name = "flat";
  s.profile = {{-2.0, 0.0}, {length, 0.0}};
  return Terrain(s);
}

// A home plant is private to execution/: reach it through the executor that owns it.
std::unique_ptr<ex::Plant> plantOf(int k, bool mujoco, const Terrain& t) {
  if (mujoco) return std::make_unique<slipstep::mujoco::MujocoPlant>(robot(k), t);
  return ex::executorFor(robot(k))->homePlant(robot(k), t, ex::ExecutorOptions{});
}

// Joint PD about the first posture: the robot keeps its shape in free fall.
ex::TorqueLaw holdLaw(const mb::Robot& r) {
  const std::vector<int> dofs = r.model.actuatedDofs();
  const Eigen::VectorXd q0 = r.postures.front().q;
  return [dofs, q0](const ex::SensorView& v, Eigen::Ref<Eigen::VectorXd> u) {
    for (std::size_t i = 0; i < dofs.size(); ++i) {
      const int d = dofs[i];
      u[static_cast<Eigen::Index>(i)] = 50.0 * (q0[d] - v.q[d]) - 2.0 * v.qd[d];
    }
  };
}

constexpr double kHold = 0.5;  // s simulated per iteration

void BM_Plant(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const bool mujoco = state.range(1) != 0;
  const Terrain t = flatGround(10.0);
  const std::unique_ptr<ex::Plant> plant = plantOf(k, mujoco, t);
  const mb::Robot& r = robot(k);
  Eigen::VectorXd q = r.postures.front().q, qd = Eigen::VectorXd::Zero(r.model.nv());
  q[1] += 5.0;  // high above the ground: the whole 0.5 s is a flight
  qd[0] = 1.0;
  qd[1] = 2.0;
  const ex::TorqueLaw law = holdLaw(r);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    plant->reset(0.0, q, qd);
    ex::PhaseRequest req;
    req.t_end = kHold;
    const ex::PhaseReport rep = plant->run(law, req);
    benchmark::DoNotOptimize(rep.t);
  }
  g_seconds["Plant/" + std::to_string(k) + (mujoco ? "/mujoco" : "/internal")] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(state.iterations());
  const double step = mujoco ? robot(k).mujoco.timestep : 0.0;
  if (mujoco) state.counters["steps_per_s"] = benchmark::Counter(kHold / step * static_cast<double>(state.iterations()),
                                                                 benchmark::Counter::kIsRate);
  state.counters["sim_s_per_s"] = benchmark::Counter(kHold * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(kRobots[k]) + (mujoco ? " mujoco" : " internal"));
}

struct PlanCase {
  Terrain terrain;
  slipstep::dynamics::SlipParams slip;
  std::vector<slipstep::dynamics::Jump> steps;
  ex::ExecutorOptions options;
};

// The bundled flat request of robot k, its goal moved so that the plan has at least 20 steps,
// over a flat ground long enough; the first 20 steps are kept.
// The execution variants: the three robots' executors (the 4-link's by its gaits,
// guo4::Controller::gaits), then the 4-link's SLIP executor (guo4::Controller::slip, its
// default) on the 4-link's plan.
const char* const kVariants[] = {"tamaddoni3", "guo4", "garofalo5", "guo4-slip"};
constexpr int kNumVariants = 4;
int robotOf(int v) { return v == 3 ? 1 : v; }

const PlanCase& planCase(int v) {
  static std::map<int, std::unique_ptr<PlanCase>> cache;
  auto it = cache.find(v);
  if (it != cache.end()) return *it->second;
  const int k = robotOf(v);
  const std::string file = dataPath(std::string("requests/") + kRequests[k] + ".json");
  slipstep::planner::PlanRequest req = io::readPlanRequest(io::readRequestFile(file), dataPath("requests"));
  const double reach = 40.0 * robot(k).slip.l0;  // about 20 steps of half a leg or more
  req.terrain = flatGround(reach + 5.0).spec();
  req.goal_x = reach;
  req.options.time_limit = 60.0;
  const slipstep::planner::Plan plan = slipstep::planner::plan(req);
  auto c = std::make_unique<PlanCase>(PlanCase{Terrain(req.terrain), slipstep::dynamics::SlipParams(req.slip), plan.steps, {}});
  if (c->steps.size() > static_cast<std::size_t>(kPlanSteps)) c->steps.resize(kPlanSteps);
  c->options.guo.gait_library =
      io::gaitLibraryFor(robot(k), dataPath(std::string("models/") + kRobots[k] + ".json"), io::GaitLibraryChoice{}, "gaits");
  c->options.guo.controller = v == 3 ? ex::guo4::Controller::slip : ex::guo4::Controller::gaits;
  return *cache.emplace(v, std::move(c)).first->second;
}

std::map<std::string, std::string> g_outcome;  // per robot and engine: status, steps run
std::map<std::string, double> g_steps_run;

void BM_Execute(benchmark::State& state) {
  const int v = static_cast<int>(state.range(0)), k = robotOf(v);
  const bool mujoco = state.range(1) != 0;
  const PlanCase& c = planCase(v);
  if (c.steps.size() < static_cast<std::size_t>(kPlanSteps)) {
    state.SkipWithError("the planner gave fewer than 20 steps");
    return;
  }
  ex::PlantFactory factory;
  if (mujoco)
    factory = [](const mb::Robot& rb, const Terrain& t) { return std::make_unique<slipstep::mujoco::MujocoPlant>(rb, t); };
  ex::ExecutionResult r;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    r = ex::executePlan(robot(k), c.terrain, c.slip, c.steps, c.options, factory);
    benchmark::DoNotOptimize(r.duration);
  }
  g_seconds["Execute/" + std::to_string(v) + (mujoco ? "/mujoco" : "/internal")] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(state.iterations());
  state.counters["steps_run"] = static_cast<double>(r.steps.size());
  state.SetLabel(std::string(kVariants[v]) + (mujoco ? " mujoco " : " internal ") + std::string(ex::toString(r.status)));
  g_steps_run[std::string(kVariants[v]) + (mujoco ? "/mujoco" : "/internal")] = static_cast<double>(r.steps.size());
  g_outcome[std::string(kVariants[v]) + (mujoco ? "/mujoco" : "/internal")] =
      std::string(ex::toString(r.status)) + ", " + std::to_string(r.steps.size()) + " of " + std::to_string(c.steps.size()) +
      " steps: " + r.message;
}

}  // namespace

BENCHMARK(BM_Plant)->ArgsProduct({{0, 1, 2}, {1, 0}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Execute)->ArgsProduct({{0, 1, 2, 3}, {1, 0}})->Unit(benchmark::kMillisecond)->Iterations(1);

double secondsOf(const std::string& key) {
  const auto it = g_seconds.find(key);
  return it == g_seconds.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  slipstep::bench::SummaryReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  std::printf("\nSummary (one thread):\n");
  for (int k = 0; k < 3; ++k) {
    const double dt = robot(k).mujoco.timestep;
    const double s_mj = secondsOf("Plant/" + std::to_string(k) + "/mujoco");
    const double s_in = secondsOf("Plant/" + std::to_string(k) + "/internal");
    const double mj_steps = kHold / dt / s_mj;
    std::printf("  %-10s MuJoCo %8.0f steps/s at dt %g s (target >= 50000: %s); simulated s per wall s: MuJoCo %.0f, "
                "internal %.0f\n",
                kRobots[k], mj_steps, dt, mj_steps >= 50000 ? "met" : "NOT met", kHold / s_mj, kHold / s_in);
  }
  std::printf("  (a plan that fails stops early: its time is of the steps it ran)\n");
  for (int v = 0; v < kNumVariants; ++v) {
    const double target = robotOf(v) == 1 ? 5.0 : 1.0;
    for (const char* engine : {"mujoco", "internal"}) {
      const std::string key = std::string(kVariants[v]) + "/" + engine;
      const double s = secondsOf("Execute/" + std::to_string(v) + "/" + engine);
      const auto o = g_outcome.find(key);
      const bool whole = g_steps_run[key] == kPlanSteps;
      std::printf("  %-19s 20-step plan %7.3f s, %6.1f ms per step run (target <= %.0f s: %s); %s\n", key.c_str(), s,
                  o == g_outcome.end() ? 0.0 : 1e3 * s / std::max<double>(1.0, g_steps_run[key]), target,
                  !whole ? "not measured, the plan did not run to its end" : s <= target ? "met" : "NOT met",
                  o == g_outcome.end() ? "not run" : o->second.c_str());
    }
  }
  benchmark::Shutdown();
  return 0;
}
