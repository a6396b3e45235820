// Algorithm 1 (Piovan and Byl, section V.A): the enumeration against an independent brute
// force and hand-worked paths, the validity of what it returns, its work bound, stop
// handling and messages, and the paper's Fig 6 scenario.

#include <gtest/gtest.h>

#include "planner/planner_support.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include <slipstep/planner/planner.hpp>
#include <slipstep/io/terrain_json.hpp>


namespace {

using slipstep::planner::test::paperSlip;

using slipstep::dynamics::ApexState;
using slipstep::dynamics::Jump;
using slipstep::dynamics::SlipSpec;
using namespace slipstep::planner;
namespace terrain = slipstep::terrain;
namespace dynamics = slipstep::dynamics;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

terrain::TerrainSpec flat(double length, std::vector<terrain::ForbiddenInterval> forbidden) {
  terrain::TerrainSpec t;
  t.name = "flat";
  t.profile = {{0.0, 0.0}, {length, 0.0}};
  t.forbidden = std::move(forbidden);
  return t;
}

// Piecewise-constant heights every `run` metres (vertical steps between).
terrain::TerrainSpec steps(const std::vector<double>& heights, double run) {
  terrain::TerrainSpec t;
  t.name = "steps";
  for (std::size_t i = 0; i < heights.size(); ++i) {
    t.profile.push_back({run * static_cast<double>(i), heights[i]});
    t.profile.push_back({run * static_cast<double>(i + 1), heights[i]});
  }
  t.rules.edge_margin = 0.1;
  return t;
}

// A complete path as the sequence of (foothold grid index, take-off leg length in mm).
using PathKey = std::vector<std::pair<long, long>>;

PathKey keyOf(const std::vector<Jump>& steps, double resolution) {
  PathKey k;
  for (const Jump& j : steps)
    k.emplace_back(std::lround(j.touchdown.foothold.x / resolution), std::lround(j.l_to * 1000.0));
  return k;
}

struct Enumerated {
  std::vector<PathKey> paths;
  std::vector<double> costs;
};

// The independent brute force: every sequence of forward candidates (all of them, not only
// those in the eq (9) window or the reach) whose jumps World::evaluate accepts, ended at the
// first foothold in the goal set; depth first, footholds ascending, then take-offs.
void bruteForce(const World& w, const PlannerOptions& o, const ApexState& apex, double prev_x,
                double goal_x, double x_limit, std::vector<Jump>& path, double cost,
                Enumerated& out) {
  const std::vector<TakeOff> takeoffs = takeOffChoices(w, o);
  for (std::size_t c = 0; c < w.candidates().size(); ++c) {
    const terrain::Candidate& cand = w.candidates()[c];
    if (cand.x <= apex.x || cand.x > x_limit) continue;
    for (const TakeOff& t : takeoffs) {
      const StepResult r = w.evaluate(apex, c, t);
      if (!r.ok()) continue;
      path.push_back(r.jump);
      const double next_cost = cost + stepCost(o.cost, r, cand, prev_x);
      if (cand.x >= goal_x) {
        out.paths.push_back(keyOf(path, w.resolution()));
        out.costs.push_back(next_cost);
      } else {
        bruteForce(w, o, r.jump.next_apex, cand.x, goal_x, x_limit, path, next_cost, out);
      }
      path.pop_back();
    }
  }
}

// Lowest cost, then fewer steps, then first in enumeration order.
std::size_t bestIndex(const Enumerated& e) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < e.paths.size(); ++i) {
    const double tol = 1e-9 * std::max(1.0, std::fabs(e.costs[best]));
    if (e.costs[i] < e.costs[best] - tol ||
        (e.costs[i] <= e.costs[best] + tol && e.paths[i].size() < e.paths[best].size()))
      best = i;
  }
  return best;
}

struct EnumerationRun {
  Plan plan;
  Enumerated enumerated;
  std::vector<std::vector<double>> weights;
  std::vector<std::vector<Jump>> steps;
};

EnumerationRun runAlgorithm1(const SearchProblem& p) {
  EnumerationRun r;
  r.plan = enumerateAlgorithm1(
      p, [&](const std::vector<Jump>& s, const std::vector<double>& ws, double cost) {
        r.enumerated.paths.push_back(keyOf(s, p.world->resolution()));
        r.enumerated.costs.push_back(cost);
        r.weights.push_back(ws);
        r.steps.push_back(s);
      });
  return r;
}

// Every step valid by the World's rules, apexes continuous from the start.
void expectValid(const World& w, const Plan& plan, const ApexState& start) {
  ApexState apex = start;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const Jump& j = plan.steps[i];
    EXPECT_EQ(w.check(j), StepFailure::none) << "step " << i;
    EXPECT_EQ(j.apex.x, apex.x) << "step " << i;
    EXPECT_EQ(j.apex.y, apex.y) << "step " << i;
    EXPECT_EQ(j.apex.vx, apex.vx) << "step " << i;
    apex = j.next_apex;
  }
}

std::string pathText(const PathKey& k, double resolution) {
  std::string s;
  for (const auto& [i, l] : k) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.2f(l_to %.3f)", static_cast<double>(i) * resolution,
                  static_cast<double>(l) / 1000.0);
    s += buf;
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// By hand. Flat 6 m, water on [2.2, 2.8], footholds every 0.5 m: candidates 0.5 .. 5.5
// without 2.5. Apex {0.5, 1.4, 3}: on flat ground eq (9) gives m = vx sqrt(2 (y - l0) / g)
// = 3 sqrt(0.8 / 9.81) = 0.857 m (alpha_max = pi/2), and M = 1.55 m (alpha_min = 1.0 rad,
// where the stance stops vaulting). The symmetric gait keeps y and vx, the next apex is
// the foothold mirrored: x' = 2 f - x.
//   apex 0.5 -> f in [1.36, 2.05] = {1.5, 2.0}
//     1.5 -> apex 2.5 -> f in [3.36, 4.05] = {3.5, 4.0}
//       3.5 -> apex 4.5 -> {5.5}: goal (>= 5)      path 1.5 3.5 5.5
//       4.0 -> apex 5.5 -> nothing beyond 5.5: dead end
//     2.0 -> apex 3.5 -> f in [4.36, 5.05] = {4.5, 5.0}
//       4.5 -> apex 5.5: dead end
//       5.0 -> goal                                 path 2.0 5.0
// Seven extensions in all (1.5, 3.5, 5.5, 4.0, 2.0, 4.5, 5.0).
class Algorithm1Hand : public ::testing::Test {
 protected:
  Algorithm1Hand() : world_(flat(6.0, {{2.2, 2.8, "water"}}), paperSlip(), 0.5) {
    options_.algorithm = Algorithm::algorithm1;
    options_.resolution = 0.5;
  }
  SearchProblem problem() const {
    SearchProblem p;
    p.world = &world_;
    p.start = start_;
    p.goal_x = 5.0;
    p.options = &options_;
    return p;
  }
  World world_;
  PlannerOptions options_;
  ApexState start_{0.5, 1.4, 3.0};
};

TEST_F(Algorithm1Hand, WindowMatchesEquationNine) {
  const auto win = dynamics::touchdownWindow(world_.slip(), start_, 0.0);
  ASSERT_FALSE(win.empty());
  EXPECT_NEAR(win.m, 3.0 * std::sqrt(2.0 * 0.4 / 9.81), 1e-6);
  EXPECT_GT(win.M, 1.5);  // 2.0 is reachable from the apex at 0.5
  EXPECT_LT(win.M, 2.0);  // 2.5 would not be (it is forbidden anyway)
}

TEST_F(Algorithm1Hand, EnumeratesTheHandPaths) {
  const EnumerationRun r = runAlgorithm1(problem());
  const PathKey a{{3, 1000}, {7, 1000}, {11, 1000}};
  const PathKey b{{4, 1000}, {10, 1000}};
  ASSERT_EQ(r.enumerated.paths.size(), 2u);
  EXPECT_EQ(r.enumerated.paths[0], a);
  EXPECT_EQ(r.enumerated.paths[1], b);
  EXPECT_EQ(r.plan.stats.expanded, 7u);
  EXPECT_EQ(r.plan.status, PlanStatus::reached);
  EXPECT_EQ(keyOf(r.plan.steps, 0.5), b);  // two steps beat three
  EXPECT_DOUBLE_EQ(r.plan.cost, 2.0);
  EXPECT_FALSE(r.plan.stats.bound_hit);
  EXPECT_NE(r.plan.message.find("2 complete paths"), std::string::npos) << r.plan.message;
  expectValid(world_, r.plan, start_);
}

TEST_F(Algorithm1Hand, EdgeWeightsAreApexToFootholdDistances) {
  const EnumerationRun r = runAlgorithm1(problem());
  ASSERT_EQ(r.weights.size(), 2u);
  // Path 2.0, 5.0: d_1 = 2.0 - 0.5, then d0 = 1.5 and d(v, v_2) = 3.0, so d_2 = 3.0 - 1.5.
  ASSERT_EQ(r.weights[1].size(), 2u);
  EXPECT_NEAR(r.weights[1][0], 1.5, 1e-12);
  EXPECT_NEAR(r.weights[1][1], 1.5, 1e-9);
  // Path 1.5, 3.5, 5.5: 1.0, then 2.0 - 1.0, then 2.0 - 1.0.
  ASSERT_EQ(r.weights[0].size(), 3u);
  for (double wgt : r.weights[0]) EXPECT_NEAR(wgt, 1.0, 1e-9);
  // Symmetric gait: the next d0 (foothold to next apex) is the edge weight.
  for (const Jump& j : r.plan.steps)
    EXPECT_NEAR(j.next_apex.x - j.touchdown.foothold.x, j.touchdown.foothold.x - j.apex.x, 1e-9);
}

TEST_F(Algorithm1Hand, CostChoosesAmongTheSamePaths) {
  // Distance: both cover 0.5 -> 5.0 or 5.5; the shorter total wins (2.0, 5.0: 4.5 m).
  options_.cost = Cost::distance;
  const EnumerationRun r = runAlgorithm1(problem());
  ASSERT_EQ(r.enumerated.paths.size(), 2u);
  EXPECT_NEAR(r.enumerated.costs[0], 5.0, 1e-9);
  EXPECT_NEAR(r.enumerated.costs[1], 4.5, 1e-9);
  EXPECT_EQ(keyOf(r.plan.steps, 0.5), (PathKey{{4, 1000}, {10, 1000}}));
  EXPECT_NEAR(r.plan.cost, planCost(world_, r.plan.steps, Cost::distance), 1e-9);
}

TEST_F(Algorithm1Hand, BoundStopsTheEnumeration) {
  options_.max_expansions = 3;  // 1.5, 3.5, 5.5: one complete path, then stop
  const Plan plan = searchAlgorithm1(problem());
  EXPECT_TRUE(plan.stats.bound_hit);
  EXPECT_EQ(plan.stats.expanded, 3u);
  EXPECT_EQ(plan.status, PlanStatus::reached);
  EXPECT_EQ(keyOf(plan.steps, 0.5), (PathKey{{3, 1000}, {7, 1000}, {11, 1000}}));
  EXPECT_NE(plan.message.find("stopped after 3 extensions"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("best of 1 complete paths found so far"), std::string::npos)
      << plan.message;
  expectValid(world_, plan, start_);

  options_.max_expansions = 7;  // exactly enough: the enumeration completes
  EXPECT_FALSE(searchAlgorithm1(problem()).stats.bound_hit);

  options_.max_expansions = 2;  // no complete path yet: the furthest one, partial
  const Plan partial = searchAlgorithm1(problem());
  EXPECT_TRUE(partial.stats.bound_hit);
  EXPECT_EQ(partial.status, PlanStatus::partial);
  EXPECT_EQ(keyOf(partial.steps, 0.5), (PathKey{{3, 1000}, {7, 1000}}));
  EXPECT_NE(partial.message.find("stopped after 2 extensions"), std::string::npos);

  options_.max_expansions = 0;
  const Plan none = searchAlgorithm1(problem());
  EXPECT_TRUE(none.stats.bound_hit);
  EXPECT_EQ(none.status, PlanStatus::infeasible);
  EXPECT_TRUE(none.steps.empty());
}

TEST_F(Algorithm1Hand, HorizonLimitsTheFootholds) {
  SearchProblem p = problem();
  p.x_limit = 4.2;
  p.goal_x = 4.2;  // as a receding-horizon round sets it: nothing reaches it
  const EnumerationRun r = runAlgorithm1(p);
  EXPECT_TRUE(r.enumerated.paths.empty());
  EXPECT_EQ(r.plan.status, PlanStatus::partial);
  for (const Jump& j : r.plan.steps) EXPECT_LE(j.touchdown.foothold.x, 4.2 + 1e-9);
  // Furthest: 1.5, 4.0 (and 2.0 is cut at 4.5): 4.0 m.
  EXPECT_EQ(keyOf(r.plan.steps, 0.5), (PathKey{{3, 1000}, {8, 1000}}));
  EXPECT_NE(r.plan.message.find("0 complete paths"), std::string::npos) << r.plan.message;
  expectValid(world_, r.plan, start_);
}

TEST_F(Algorithm1Hand, StopFlagAndDeadline) {
  std::atomic<bool> flag{true};
  SearchProblem p = problem();
  p.stop = StopToken(&flag);
  const Plan cancelled = searchAlgorithm1(p);
  EXPECT_TRUE(cancelled.stats.cancelled);
  EXPECT_FALSE(cancelled.stats.time_limit_hit);
  EXPECT_NE(cancelled.message.find("cancel"), std::string::npos) << cancelled.message;

  SearchProblem q = problem();
  q.deadline = Clock::now() - std::chrono::seconds(1);
  const Plan late = searchAlgorithm1(q);
  EXPECT_TRUE(late.stats.time_limit_hit);
  EXPECT_FALSE(late.stats.cancelled);
  EXPECT_NE(late.message.find("time limit"), std::string::npos) << late.message;
}

// ---------------------------------------------------------------------------------------
// Against the brute force, on terrains small enough to enumerate completely.
struct BruteCase {
  const char* name;
  std::function<terrain::TerrainSpec()> terrain;
  double resolution;
  ApexState start;
  double goal_x;
  double x_limit;
};

std::vector<BruteCase> bruteCases() {
  return {
      {"flat6_water", [] { return flat(6.0, {{2.2, 2.8, "water"}}); }, 0.5, {0.5, 1.4, 3.0}, 5.0, kInfinity},
      {"flat8_ponds", [] { return flat(8.0, {{1.6, 2.1, "a"}, {4.4, 5.2, "b"}}); }, 0.25,
       {0.5, 1.4, 3.0}, 7.0, kInfinity},
      {"steps7", [] { return steps({0.0, 0.1, -0.1, 0.15, 0.05, -0.12, 0.0}, 1.0); }, 0.25,
       {0.5, 1.4, 3.0}, 6.0, kInfinity},
      {"flat8_limit", [] { return flat(8.0, {{3.3, 3.9, "a"}}); }, 0.25, {0.5, 1.4, 3.0}, 4.5, 4.8},
  };
}

class Algorithm1Brute : public ::testing::TestWithParam<std::tuple<int, Cost, Gait>> {};

TEST_P(Algorithm1Brute, SameCompletePathsAndBest) {
  const auto [index, cost, gait] = GetParam();
  const BruteCase bc = bruteCases()[static_cast<std::size_t>(index)];
  const World world(bc.terrain(), paperSlip(), bc.resolution);
  PlannerOptions o;
  o.algorithm = Algorithm::algorithm1;
  o.resolution = bc.resolution;
  o.cost = cost;
  o.gait = gait;
  o.l_to_factors = {0.95, 1.0, 1.05};
  SearchProblem p;
  p.world = &world;
  p.start = bc.start;
  p.goal_x = bc.goal_x;
  p.x_limit = bc.x_limit;
  p.options = &o;

  Enumerated brute;
  std::vector<Jump> scratch;
  bruteForce(world, o, bc.start, bc.start.x, bc.goal_x, bc.x_limit, scratch, 0.0, brute);
  ASSERT_FALSE(brute.paths.empty()) << bc.name << ": the case should have complete paths";

  const EnumerationRun r = runAlgorithm1(p);
  ASSERT_EQ(r.enumerated.paths.size(), brute.paths.size()) << bc.name;
  for (std::size_t i = 0; i < brute.paths.size(); ++i) {
    EXPECT_EQ(r.enumerated.paths[i], brute.paths[i])
        << bc.name << " path " << i << ":" << pathText(r.enumerated.paths[i], bc.resolution)
        << " vs" << pathText(brute.paths[i], bc.resolution);
    EXPECT_NEAR(r.enumerated.costs[i], brute.costs[i], 1e-9) << bc.name << " path " << i;
  }
  const std::size_t best = bestIndex(brute);
  EXPECT_EQ(r.plan.status, PlanStatus::reached);
  EXPECT_EQ(keyOf(r.plan.steps, bc.resolution), brute.paths[best]) << bc.name;
  EXPECT_NEAR(r.plan.cost, brute.costs[best], 1e-9);
  EXPECT_NEAR(r.plan.cost, planCost(world, r.plan.steps, cost), 1e-9);
  for (double c : brute.costs) EXPECT_GE(c, r.plan.cost - 1e-9);
  EXPECT_NE(r.plan.message.find(std::to_string(brute.paths.size()) + " complete paths"),
            std::string::npos)
      << r.plan.message;
  expectValid(world, r.plan, bc.start);
  for (const Jump& j : r.plan.steps) EXPECT_LE(j.touchdown.foothold.x, bc.x_limit + 1e-9);
  // The paper's edge weights: each d_i is the apex-to-foothold distance, inside eq (9)'s
  // window [m, M] for the foothold height in the symmetric gait.
  for (std::size_t i = 0; i < r.weights.size(); ++i) {
    ASSERT_EQ(r.weights[i].size(), r.steps[i].size());
    for (std::size_t k = 0; k < r.steps[i].size(); ++k) {
      const Jump& j = r.steps[i][k];
      EXPECT_NEAR(r.weights[i][k], j.touchdown.foothold.x - j.apex.x, 1e-9);
      if (gait != Gait::symmetric) continue;
      const auto win = dynamics::touchdownWindow(world.slip(), j.apex, j.touchdown.foothold.y);
      EXPECT_GE(r.weights[i][k], win.m - 1e-9) << bc.name << " path " << i << " step " << k;
      EXPECT_LE(r.weights[i][k], win.M + 1e-9) << bc.name << " path " << i << " step " << k;
    }
  }
}

std::string bruteName(const ::testing::TestParamInfo<std::tuple<int, Cost, Gait>>& info) {
  const auto [index, cost, gait] = info.param;
  return std::string(bruteCases()[static_cast<std::size_t>(index)].name) + "_" +
         std::string(toString(cost)) + "_" + std::string(toString(gait));
}

INSTANTIATE_TEST_SUITE_P(Algorithm1Symmetric, Algorithm1Brute,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3),
                                            ::testing::Values(Cost::steps, Cost::distance,
                                                              Cost::effort, Cost::margin),
                                            ::testing::Values(Gait::symmetric)),
                         bruteName);
INSTANTIATE_TEST_SUITE_P(Algorithm1Variable, Algorithm1Brute,
                         ::testing::Combine(::testing::Values(0, 2),
                                            ::testing::Values(Cost::steps, Cost::effort),
                                            ::testing::Values(Gait::variable)),
                         bruteName);

// ---------------------------------------------------------------------------------------
TEST(Algorithm1Determinism, SameRequestSameAnswer) {
  const World world(flat(8.0, {{1.6, 2.1, "a"}, {4.4, 5.2, "b"}}), paperSlip(), 0.25);
  PlannerOptions o;
  o.algorithm = Algorithm::algorithm1;
  o.resolution = 0.25;
  o.cost = Cost::distance;
  SearchProblem p;
  p.world = &world;
  p.start = {0.5, 1.4, 3.0};
  p.goal_x = 7.0;
  p.options = &o;
  const Plan a = searchAlgorithm1(p);
  const Plan b = searchAlgorithm1(p);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].touchdown.foothold.x, b.steps[i].touchdown.foothold.x);
    EXPECT_EQ(a.steps[i].alpha_td, b.steps[i].alpha_td);
    EXPECT_EQ(a.steps[i].next_apex.x, b.steps[i].next_apex.x);
  }
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.stats.expanded, b.stats.expanded);
  EXPECT_EQ(a.stats.evaluated, b.stats.evaluated);
}

TEST(Algorithm1Infeasible, LongForbiddenGap) {
  // Water from 0 to 9 m: no foothold within reach of the start apex (reach < 3 m).
  const World world(flat(12.0, {{0.0, 9.0, "water"}}), paperSlip(), 0.1);
  PlannerOptions o;
  o.algorithm = Algorithm::algorithm1;
  SearchProblem p;
  p.world = &world;
  p.start = {0.5, 1.4, 3.0};
  p.goal_x = 11.0;
  p.options = &o;
  const Plan plan = searchAlgorithm1(p);
  EXPECT_EQ(plan.status, PlanStatus::infeasible);
  EXPECT_TRUE(plan.steps.empty());
  EXPECT_EQ(plan.stats.expanded, 0u);
  EXPECT_NE(plan.message.find("no allowed foothold within reach"), std::string::npos)
      << plan.message;
}

TEST(Algorithm1Infeasible, GapAfterSomeStepsIsPartial) {
  const World world(flat(14.0, {{4.0, 12.0, "water"}}), paperSlip(), 0.1);
  PlannerOptions o;
  o.algorithm = Algorithm::algorithm1;
  SearchProblem p;
  p.world = &world;
  p.start = {0.5, 1.4, 3.0};
  p.goal_x = 13.0;
  p.options = &o;
  const Plan plan = searchAlgorithm1(p);
  EXPECT_EQ(plan.status, PlanStatus::partial);
  ASSERT_FALSE(plan.steps.empty());
  EXPECT_LT(plan.steps.back().touchdown.foothold.x, 4.0);
  EXPECT_GT(plan.steps.back().touchdown.foothold.x, 3.5);  // the furthest allowed foothold
  EXPECT_NE(plan.message.find("0 complete paths"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("furthest foothold"), std::string::npos) << plan.message;
  expectValid(world, plan, p.start);
}

// ---------------------------------------------------------------------------------------
// The paper's Fig 6 scenario (section VI.A): 50 m of gaussian steps, apex {1.3, 1.4, 3},
// goal 48 m, footholds every 0.1 m, D = 10 m.
class Algorithm1Fig6 : public ::testing::Test {
 protected:
  static terrain::TerrainSpec fig6() {
    return slipstep::io::loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/piovan_fig6.json")
        .spec();
  }
  ApexState start_{1.3, 1.4, 3.0};
};

TEST_F(Algorithm1Fig6, OneHorizonRound) {
  const World world(fig6(), paperSlip(), 0.1);
  PlannerOptions o;
  o.algorithm = Algorithm::algorithm1;
  o.cost = Cost::distance;
  o.horizon = 10.0;
  SearchProblem p;
  p.world = &world;
  p.start = start_;
  p.x_limit = start_.x + 10.0;
  p.goal_x = p.x_limit;  // as plan() sets a round's goal: the edge of what is seen
  p.options = &o;
  const auto t0 = Clock::now();
  const Plan plan = searchAlgorithm1(p);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::printf("[fig6 one round] %.1f ms, status %s, %zu steps, cost %.3f, expanded %zu, "
              "evaluated %zu, bound_hit %d\n  %s\n",
              ms, std::string(toString(plan.status)).c_str(), plan.steps.size(), plan.cost,
              plan.stats.expanded, plan.stats.evaluated, plan.stats.bound_hit ? 1 : 0,
              plan.message.c_str());
  ASSERT_NE(plan.status, PlanStatus::infeasible) << plan.message;
  ASSERT_FALSE(plan.steps.empty());
  expectValid(world, plan, start_);
  for (const Jump& j : plan.steps) EXPECT_LE(j.touchdown.foothold.x, p.x_limit + 1e-9);
}

TEST_F(Algorithm1Fig6, RecedingHorizonThroughPlan) {
  PlanRequest req;
  req.terrain = fig6();
  req.slip = paperSlip();
  req.start = start_;
  req.goal_x = 48.0;
  req.options.algorithm = Algorithm::algorithm1;
  req.options.cost = Cost::distance;
  req.options.resolution = 0.1;
  req.options.horizon = 10.0;
  req.options.time_limit = 30.0;
  const Plan out = plan(req);
  std::printf("[fig6 plan()] %.1f ms, status %s, %zu steps, cost %.3f, rounds %d, expanded %zu, "
              "evaluated %zu, bound_hit %d\n  %s\n",
              out.stats.time_ms, std::string(toString(out.status)).c_str(), out.steps.size(),
              out.cost, out.stats.replans, out.stats.expanded, out.stats.evaluated,
              out.stats.bound_hit ? 1 : 0, out.message.c_str());
  EXPECT_EQ(out.status, PlanStatus::reached) << out.message;
  const World world(fig6(), paperSlip(), 0.1);
  expectValid(world, out, start_);
  if (!out.steps.empty()) EXPECT_GE(out.steps.back().touchdown.foothold.x, 48.0);
}

}  // namespace
