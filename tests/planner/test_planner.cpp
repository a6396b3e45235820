// Whole-planner tests through plan(): every algorithm's plans on every bundled and generated
// terrain pass the independent validator (numerical re-simulation + contract rules);
// determinism; receding horizon; infeasible scenarios answered fast with a useful message.
#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planner/planner_support.hpp"

#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/generators.hpp>
#include <slipstep/io/terrain_json.hpp>

#include "planner/plan_validator.hpp"

namespace slipstep::planner {
namespace {

using slipstep::planner::test::paperSlip;
using slipstep::planner::test::bundled;

struct Scenario {
  std::string name;
  terrain::TerrainSpec terrain;
  dynamics::ApexState start;
  double goal_x;
};

std::vector<Scenario> scenarios() {
  std::vector<Scenario> out;
  out.push_back({"piovan_fig6", bundled("piovan_fig6.json"), {1.3, 1.4, 3.0}, 48.0});
  out.push_back({"stairs_up", bundled("stairs_up.json"), {0.8, 1.9, 2.5}, 8.0});
  out.push_back({"gaps", bundled("gaps.json"), {0.8, 1.4, 3.0}, 13.0});
  out.push_back({"water", bundled("water.json"), {0.8, 1.4, 3.0}, 19.0});
  out.push_back({"obstacle", bundled("obstacle.json"), {0.8, 1.4, 2.5}, 19.0});
  for (std::string kind : {"gaussian-steps", "stairs", "gaps", "ramp", "water", "mixed"}) {
    terrain::GeneratorParams g;
    g.seed = 11;
    g.length = 25.0;
    const terrain::TerrainSpec t = terrain::generate(kind, g);
    const terrain::Terrain tt(t);
    out.push_back({"generated " + kind, t, {0.8, tt.groundHeight(0.8) + 1.5, 2.8}, tt.xMax() - 1.0});
  }
  return out;
}

PlanRequest request(const Scenario& s, Algorithm a, Gait gait, std::optional<double> horizon) {
  PlanRequest r;
  r.terrain = s.terrain;
  r.slip = paperSlip();
  r.start = s.start;
  r.goal_x = s.goal_x;
  r.options.algorithm = a;
  r.options.gait = gait;
  r.options.horizon = horizon;
  r.options.time_limit = (a == Algorithm::graph) ? 2.0 * SLIPSTEP_SLOWDOWN : 0.4;
  r.options.max_expansions = 200000;
  return r;
}

TEST(PlannerValidity, EveryAlgorithmOnEveryTerrainPassesTheIndependentValidator) {
  int reached = 0, plans = 0;
  for (const Scenario& s : scenarios()) {
    for (Algorithm a : {Algorithm::graph, Algorithm::algorithm1, Algorithm::ompl_rrt,
                        Algorithm::ompl_kpiece, Algorithm::ompl_sst}) {
      // Algorithm 1 enumerates paths: give it the paper's perception range D = 10 m.
      const std::optional<double> horizon =
          a == Algorithm::algorithm1 ? std::optional<double>(10.0) : std::nullopt;
      for (Gait gait : {Gait::symmetric, Gait::variable}) {
        if (gait == Gait::variable && a != Algorithm::graph && a != Algorithm::ompl_sst) continue;
        const PlanRequest r = request(s, a, gait, horizon);
        const Plan p = plan(r);
        ++plans;
        reached += p.status == PlanStatus::reached;
        const terrain::Terrain t(s.terrain);
        const test::Verdict v = test::validatePlan(p, t, r.slip, r.goal_x);
        EXPECT_TRUE(v.ok) << s.name << " / " << toString(a) << " / " << toString(gait) << ": " << v.why;
      }
    }
  }
  std::printf("validated %d plans, %d reached the goal\n", plans, reached);
  EXPECT_GT(reached, plans / 3);
}

TEST(PlannerValidity, GraphReachesTheGoalOnTheBundledTerrains) {
  for (const Scenario& s : scenarios()) {
    if (s.name.rfind("generated", 0) == 0) continue;
    const Plan p = plan(request(s, Algorithm::graph, Gait::variable, std::nullopt));
    EXPECT_EQ(p.status, PlanStatus::reached) << s.name << ": " << p.message;
  }
}

TEST(PlannerDeterminism, SameRequestSamePlanForEveryAlgorithm) {
  const Scenario s = scenarios()[3];  // water
  for (Algorithm a : {Algorithm::graph, Algorithm::algorithm1, Algorithm::ompl_rrt,
                      Algorithm::ompl_kpiece, Algorithm::ompl_sst}) {
    const PlanRequest r = request(s, a, Gait::symmetric, a == Algorithm::algorithm1 ? std::optional<double>(10.0) : std::nullopt);
    const Plan p1 = plan(r), p2 = plan(r);
    ASSERT_EQ(p1.steps.size(), p2.steps.size()) << toString(a);
    for (std::size_t i = 0; i < p1.steps.size(); ++i) {
      EXPECT_EQ(p1.steps[i].touchdown.foothold.x, p2.steps[i].touchdown.foothold.x) << toString(a);
      EXPECT_EQ(p1.steps[i].alpha_to, p2.steps[i].alpha_to) << toString(a);
    }
    EXPECT_EQ(p1.status, p2.status);
  }
}

TEST(PlannerInfeasible, AGapLongerThanAnyJumpIsAnsweredFastWithTheReason) {
  terrain::TerrainSpec t;
  t.profile = {{0, 0}, {40, 0}};
  t.forbidden = {{3.0, 20.0, "lake"}};
  Scenario s{"lake", t, {0.5, 1.4, 3.0}, 30.0};
  for (Algorithm a : {Algorithm::graph, Algorithm::algorithm1, Algorithm::ompl_rrt}) {
    const auto t0 = std::chrono::steady_clock::now();
    const Plan p = plan(request(s, a, Gait::symmetric, std::nullopt));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(p.status, PlanStatus::reached) << toString(a);
    EXPECT_FALSE(p.message.empty());
    if (a != Algorithm::ompl_rrt) EXPECT_LT(ms, 200.0) << toString(a);  // OMPL uses its time budget
    EXPECT_LE(ms, 400.0 + 100.0) << toString(a);
  }
  const Plan g = plan(request(s, Algorithm::graph, Gait::symmetric, std::nullopt));
  // The message says where the robot is stuck (the apex) and why.
  EXPECT_NE(g.message.find("apex at x = 3.50 m"), std::string::npos) << g.message;
  EXPECT_NE(g.message.find("foothold"), std::string::npos) << g.message;
}

TEST(PlannerHorizon, RecedingHorizonCommitsStepsAndStaysValid) {
  const Scenario s = scenarios()[0];  // Fig 6
  PlanRequest r = request(s, Algorithm::graph, Gait::symmetric, 10.0);
  const Plan p = plan(r);
  EXPECT_EQ(p.status, PlanStatus::reached) << p.message;
  EXPECT_GT(p.stats.replans, 5);
  const terrain::Terrain t(s.terrain);
  const test::Verdict v = test::validatePlan(p, t, r.slip, r.goal_x);
  EXPECT_TRUE(v.ok) << v.why;
  // Global planning is at least as good in steps as committing one step at a time.
  const Plan global = plan(request(s, Algorithm::graph, Gait::symmetric, std::nullopt));
  ASSERT_EQ(global.status, PlanStatus::reached);
  EXPECT_LE(global.steps.size(), p.steps.size());
}

TEST(PlannerStop, ACancelledRequestReturnsAtOnce) {
  std::atomic<bool> flag{true};
  const Scenario s = scenarios()[0];
  for (Algorithm a : {Algorithm::graph, Algorithm::algorithm1, Algorithm::ompl_sst}) {
    const auto t0 = std::chrono::steady_clock::now();
    const Plan p = plan(request(s, a, Gait::symmetric, std::nullopt), StopToken(&flag));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(p.stats.cancelled) << toString(a);
    EXPECT_LT(ms, 100.0) << toString(a);
  }
}

}  // namespace
}  // namespace slipstep::planner
