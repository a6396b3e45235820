// OMPL control planners (RRT, KPIECE1, SST) through searchOmpl: plans valid by
// World::check and continuous; the same seed gives the same plan in one process;
// cancellation and an unreachable goal answered within their budgets.
#include <atomic>
#include <chrono>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "planner/planner_support.hpp"

#include <slipstep/planner/planner.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::planner {
namespace {

using slipstep::planner::test::paperSlip;
using slipstep::planner::test::bundled;

using std::chrono::duration;
using std::chrono::duration_cast;

terrain::TerrainSpec flat(double length) {
  terrain::TerrainSpec t;
  t.name = "flat";
  t.profile = {{0.0, 0.0}, {length, 0.0}};
  return t;
}

Clock::time_point after(double seconds) {
  return Clock::now() + duration_cast<Clock::duration>(duration<double>(seconds));
}

double secondsSince(Clock::time_point t0) { return duration<double>(Clock::now() - t0).count(); }

Plan run(const World& world, const dynamics::ApexState& start, double goal_x,
         const PlannerOptions& o, StopToken stop = {}) {
  SearchProblem p;
  p.world = &world;
  p.start = start;
  p.goal_x = goal_x;
  p.options = &o;
  p.stop = stop;
  p.deadline = after(o.time_limit);
  return searchOmpl(p);
}

PlannerOptions options(Algorithm a, std::uint64_t seed = 1, double time_limit = 1.0) {
  PlannerOptions o;
  o.algorithm = a;
  o.seed = seed;
  o.time_limit = time_limit;
  return o;
}

/// Every step valid by the world's rules, the chain of apexes continuous from the start,
/// footholds strictly increasing.
void expectValidOmplChain(const World& world, const dynamics::ApexState& start, const Plan& plan) {
  double last_foot = -1e300;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const dynamics::Jump& j = plan.steps[i];
    SCOPED_TRACE("step " + std::to_string(i));
    EXPECT_EQ(world.check(j), StepFailure::none);
    const dynamics::ApexState& a = i == 0 ? start : plan.steps[i - 1].next_apex;
    EXPECT_EQ(j.apex.x, a.x);
    EXPECT_EQ(j.apex.y, a.y);
    EXPECT_EQ(j.apex.vx, a.vx);
    EXPECT_GT(j.touchdown.foothold.x, last_foot);
    EXPECT_GT(j.next_apex.vx, 0.0);
    last_foot = j.touchdown.foothold.x;
  }
}

bool sameSteps(const std::vector<dynamics::Jump>& a, const std::vector<dynamics::Jump>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const dynamics::Jump& x = a[i];
    const dynamics::Jump& y = b[i];
    if (x.alpha_td != y.alpha_td || x.alpha_to != y.alpha_to || x.l_to != y.l_to ||
        x.touchdown.foothold.x != y.touchdown.foothold.x ||
        x.touchdown.foothold.y != y.touchdown.foothold.y || x.next_apex.x != y.next_apex.x ||
        x.next_apex.y != y.next_apex.y || x.next_apex.vx != y.next_apex.vx)
      return false;
  }
  return true;
}

struct Case {
  const char* name;
  Algorithm algorithm;
  Gait gait;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class OmplPlanners : public ::testing::TestWithParam<Case> {};

TEST_P(OmplPlanners, ReachesOnFlatGroundWithValidSteps) {
  const World world(flat(10.0), paperSlip(), 0.1);
  const dynamics::ApexState start{0.5, 1.3, 2.5};
  PlannerOptions o = options(GetParam().algorithm);
  o.gait = GetParam().gait;
  const Plan plan = run(world, start, 9.0, o);
  EXPECT_EQ(plan.status, PlanStatus::reached) << plan.message;
  ASSERT_FALSE(plan.steps.empty()) << plan.message;
  EXPECT_GE(plan.steps.back().touchdown.foothold.x, 9.0);
  EXPECT_LE(plan.steps.back().touchdown.foothold.x, 10.0);
  expectValidOmplChain(world, start, plan);
  EXPECT_GT(plan.stats.expanded, 0u);
  EXPECT_EQ(plan.stats.expanded, plan.stats.evaluated);
  EXPECT_EQ(plan.stats.algorithm, toString(GetParam().algorithm));
  EXPECT_FALSE(plan.stats.cancelled);
}

TEST_P(OmplPlanners, CrossesTheWaterWithAllowedFootholds) {
  const World world(bundled("water.json"), paperSlip(), 0.1);
  const dynamics::ApexState start{0.5, 1.3, 2.5};
  PlannerOptions o = options(GetParam().algorithm);
  o.gait = GetParam().gait;
  const Plan plan = run(world, start, 19.0, o);
  ASSERT_FALSE(plan.steps.empty()) << plan.message;
  if (plan.status != PlanStatus::reached) {
    // At least real progress past the first pond.
    EXPECT_EQ(plan.status, PlanStatus::partial);
    EXPECT_GT(plan.steps.back().touchdown.foothold.x, 5.0) << plan.message;
  }
  expectValidOmplChain(world, start, plan);
  for (const dynamics::Jump& j : plan.steps)
    EXPECT_FALSE(world.terrain().inForbiddenInterval(j.touchdown.foothold.x))
        << "foothold x = " << j.touchdown.foothold.x;
}

TEST_P(OmplPlanners, SameSeedGivesTheSamePlan) {
  const World world(bundled("water.json"), paperSlip(), 0.1);
  const dynamics::ApexState start{0.5, 1.3, 2.5};
  PlannerOptions o = options(GetParam().algorithm, 7);
  o.gait = GetParam().gait;
  const Plan a = run(world, start, 19.0, o);
  const Plan b = run(world, start, 19.0, o);
  ASSERT_EQ(a.status, PlanStatus::reached) << a.message;  // else the time limit decides
  EXPECT_TRUE(sameSteps(a.steps, b.steps));
  EXPECT_EQ(a.stats.expanded, b.stats.expanded);
  // Other seeds explore differently: among three, some plan differs.
  std::vector<Plan> others;
  for (std::uint64_t seed : {8u, 9u, 10u}) {
    o.seed = seed;
    others.push_back(run(world, start, 19.0, o));
  }
  bool differs = false;
  for (const Plan& other : others) differs = differs || !sameSteps(a.steps, other.steps);
  EXPECT_TRUE(differs);
}

TEST_P(OmplPlanners, CancelledBeforeStartReturnsPromptly) {
  const World world(bundled("water.json"), paperSlip(), 0.1);
  const std::atomic<bool> flag{true};
  PlannerOptions o = options(GetParam().algorithm, 1, 5.0);
  o.gait = GetParam().gait;
  const Clock::time_point t0 = Clock::now();
  const Plan plan = run(world, {0.5, 1.3, 2.5}, 19.0, o, StopToken(&flag));
  EXPECT_LT(secondsSince(t0), 0.1);
  EXPECT_TRUE(plan.stats.cancelled);
  EXPECT_NE(plan.status, PlanStatus::reached);
  EXPECT_FALSE(plan.message.empty());
}

TEST_P(OmplPlanners, CancelledMidwayStopsPromptly) {
  terrain::TerrainSpec t = flat(30.0);
  t.forbidden.push_back({5.0, 25.0, "lava"});  // unreachable: it would search until the limit
  const World world(std::move(t), paperSlip(), 0.1);
  std::atomic<bool> flag{false};
  PlannerOptions o = options(GetParam().algorithm, 1, 5.0);
  o.gait = GetParam().gait;
  const Clock::time_point t0 = Clock::now();
  std::thread canceller([&flag] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    flag = true;
  });
  const Plan plan = run(world, {0.5, 1.3, 2.5}, 28.0, o, StopToken(&flag));
  canceller.join();
  EXPECT_LT(secondsSince(t0), 0.05 + 0.1);
  EXPECT_TRUE(plan.stats.cancelled);
  EXPECT_FALSE(plan.stats.time_limit_hit);
  EXPECT_NE(plan.status, PlanStatus::reached);
}

TEST_P(OmplPlanners, ReachesThePaperTerrain) {
  // Fig 6 of Piovan and Byl: 50 m of random steps, |y| >= 0.2 forbidden. The budget is a
  // propagation count, so the outcome does not depend on the machine.
  const World world(bundled("piovan_fig6.json"), paperSlip(), 0.1);
  const dynamics::ApexState start{1.3, 1.4, 3.0};
  PlannerOptions o = options(GetParam().algorithm, 1, 10.0);
  o.gait = GetParam().gait;
  o.max_expansions = 200'000;
  const Plan plan = run(world, start, 48.0, o);
  EXPECT_EQ(plan.status, PlanStatus::reached) << plan.message;
  expectValidOmplChain(world, start, plan);
}

TEST_P(OmplPlanners, UnreachableGoalStopsAtTheTimeLimit) {
  // A 20 m forbidden stretch: no jump can cross it.
  terrain::TerrainSpec t = flat(30.0);
  t.forbidden.push_back({5.0, 25.0, "lava"});
  const World world(std::move(t), paperSlip(), 0.1);
  const dynamics::ApexState start{0.5, 1.3, 2.5};
  PlannerOptions o = options(GetParam().algorithm, 1, 0.3);
  o.gait = GetParam().gait;
  const Clock::time_point t0 = Clock::now();
  const Plan plan = run(world, start, 28.0, o);
  EXPECT_LT(secondsSince(t0), 0.3 + 0.05 * SLIPSTEP_SLOWDOWN);
  EXPECT_NE(plan.status, PlanStatus::reached);
  EXPECT_TRUE(plan.stats.time_limit_hit);
  EXPECT_NE(plan.message.find("time limit"), std::string::npos) << plan.message;
  expectValidOmplChain(world, start, plan);
  for (const dynamics::Jump& j : plan.steps) EXPECT_LT(j.touchdown.foothold.x, 5.0);
}

TEST_P(OmplPlanners, PropagationBoundIsHonoured) {
  const World world(bundled("water.json"), paperSlip(), 0.1);
  PlannerOptions o = options(GetParam().algorithm);
  o.gait = GetParam().gait;
  o.max_expansions = 5;  // five jumps cannot cover 18.5 m
  const Plan plan = run(world, {0.5, 1.3, 2.5}, 19.0, o);
  EXPECT_TRUE(plan.stats.bound_hit);
  // The bound is checked between expansions; one RRT expansion tries a few controls.
  EXPECT_LE(plan.stats.expanded, o.max_expansions + 4);
  EXPECT_NE(plan.status, PlanStatus::reached);
}

INSTANTIATE_TEST_SUITE_P(
    Ompl, OmplPlanners,
    ::testing::Values(Case{"rrt", Algorithm::ompl_rrt, Gait::symmetric},
                      Case{"kpiece", Algorithm::ompl_kpiece, Gait::symmetric},
                      Case{"sst", Algorithm::ompl_sst, Gait::symmetric},
                      Case{"rrt_variable", Algorithm::ompl_rrt, Gait::variable}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.name); });

TEST(OmplSearch, InfeasibleStartIsReportedWithoutPlanning) {
  const World world(flat(10.0), paperSlip(), 0.1);
  const PlannerOptions o = options(Algorithm::ompl_rrt);
  const Plan plan = run(world, {0.5, 1.3, 0.0}, 9.0, o);
  EXPECT_EQ(plan.status, PlanStatus::infeasible);
  EXPECT_TRUE(plan.steps.empty());
  EXPECT_NE(plan.message.find("vx"), std::string::npos) << plan.message;
}

TEST(OmplSearch, FootholdsStayWithinTheHorizon) {
  const World world(flat(20.0), paperSlip(), 0.1);
  const dynamics::ApexState start{0.5, 1.3, 2.5};
  const PlannerOptions o = options(Algorithm::ompl_rrt);
  SearchProblem p;
  p.world = &world;
  p.start = start;
  p.x_limit = 6.0;
  p.goal_x = 6.0;  // clipped to the horizon, as the receding horizon does
  p.options = &o;
  p.deadline = after(1.0);
  const Plan plan = searchOmpl(p);
  ASSERT_FALSE(plan.steps.empty()) << plan.message;
  expectValidOmplChain(world, start, plan);
  for (const dynamics::Jump& j : plan.steps) EXPECT_LE(j.touchdown.foothold.x, 6.0);
  // It gets near the edge of what is seen (within l0), so the next round can go on.
  EXPECT_GE(plan.steps.back().touchdown.foothold.x, 6.0 - world.slip().l0()) << plan.message;
}

TEST(OmplSearch, ThroughPlanEntryPoint) {
  PlanRequest r;
  r.terrain = bundled("water.json");
  r.slip = paperSlip();
  r.start = {0.5, 1.3, 2.5};
  r.goal_x = 19.0;
  r.options.algorithm = Algorithm::ompl_kpiece;
  r.options.time_limit = 1.0;
  const Plan plan = planner::plan(r);
  EXPECT_EQ(plan.status, PlanStatus::reached) << plan.message;
  EXPECT_EQ(plan.stats.algorithm, "ompl:kpiece");
  EXPECT_GT(plan.cost, 0.0);
}

}  // namespace
}  // namespace slipstep::planner
