// Graph search (planner/src/graph_search.cpp): optimal against an exhaustive dynamic program
// written here, on 100+ random terrains for both gaits and on the paper's Fig 6 scenario;
// deterministic; every step valid and joined to the next; honest about infeasible problems,
// cancellation and its work bound; receding-horizon rounds that reach the edge of what they
// see, and plans whose message agrees with their steps and statistics.

#include <slipstep/planner/planner.hpp>
#include <slipstep/planner/world.hpp>
#include <slipstep/terrain/generators.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <gtest/gtest.h>

#include "planner/planner_support.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace slipstep::planner {
namespace {

using slipstep::planner::test::paperSlip;

using dynamics::ApexState;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kNoFoothold = std::numeric_limits<std::size_t>::max();

// Uniform numbers from the raw mt19937_64 output: the std distributions are
// implementation-defined, and the scenarios must be the same everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform(double a, double b) {
    return a + (b - a) * static_cast<double>(g_() >> 11) * 0x1p-53;
  }
  int integer(int lo, int hi) {
    return lo + static_cast<int>(g_() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  std::mt19937_64 g_;
};

struct GraphScenario {
  terrain::TerrainSpec terrain;
  ApexState start;
  double goal_x = 0.0;
};

// 6-15 m: a flat start, then flat or stepped ground (pieces of 0.5-1.5 m at heights within
// +-0.15 m), with up to three forbidden stretches ("water") of 0.2-1.4 m.
GraphScenario randomScenario(std::uint64_t seed, double max_length = 15.0) {
  Rng rng(seed);
  GraphScenario s;
  const double length = rng.uniform(6.0, max_length);
  terrain::TerrainSpec& t = s.terrain;
  t.name = "random-" + std::to_string(seed);
  t.profile = {{0.0, 0.0}, {2.0, 0.0}};
  const bool stepped = rng.uniform(0.0, 1.0) < 0.7;
  double x = 2.0, y = 0.0;
  while (x < length) {
    const double next = std::min(length, x + rng.uniform(0.5, 1.5));
    if (stepped) {
      y = rng.uniform(-0.15, 0.15);
      t.profile.push_back({x, y});
    }
    t.profile.push_back({next, y});
    x = next;
  }
  for (int i = rng.integer(0, 3); i > 0; --i) {
    const double from = rng.uniform(2.5, length - 1.0);
    t.forbidden.push_back({from, std::min(from + rng.uniform(0.2, 1.4), length), "water"});
  }
  t.rules.edge_margin = 0.05;
  s.start = {rng.uniform(0.5, 1.5), rng.uniform(1.3, 1.5), rng.uniform(2.0, 3.5)};
  s.goal_x = length - rng.uniform(0.5, 2.0);
  return s;
}

// The paper's section VI.A scenario.
GraphScenario fig6() {
  const std::string file = std::string(SLIPSTEP_DATA_DIR) + "/terrains/piovan_fig6.json";
  return {slipstep::io::loadTerrainFile(file).spec(), {1.3, 1.4, 3.0}, 48.0};
}

SearchProblem problem(const World& w, const GraphScenario& s, const PlannerOptions& o) {
  SearchProblem p;
  p.world = &w;
  p.start = s.start;
  p.goal_x = s.goal_x;
  p.options = &o;
  return p;
}

struct Optimum {
  bool found = false;
  double cost = kInf;
  std::size_t entries = 0;  // apexes expanded
};

// The exhaustive answer, by dynamic programming over the jump graph, which is acyclic: every
// jump moves the apex forward, so apexes taken in increasing x are a topological order. A
// state is an apex together with the foothold it was reached from (distance, the one cost
// that looks back, needs it); apexes within `key_step` of each other are one. From each apex
// every candidate ahead of it is tried with every take-off (no reach pruning), and each valid
// jump relaxes every state at that apex, so the optimum is exact for every cost.
Optimum exhaustive(const World& w, const SearchProblem& p, double key_step) {
  struct Entry {
    ApexState apex;
    std::map<std::size_t, double> cost_by_previous_foothold;
  };
  using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t>;
  auto key = [&](const ApexState& a) {
    return Key{std::llround(a.x / key_step), std::llround(a.y / key_step),
               std::llround(a.vx / key_step)};
  };
  const std::vector<terrain::Candidate>& cands = w.candidates();
  const std::vector<TakeOff> takeoffs = takeOffChoices(w, *p.options);
  std::map<Key, Entry> open;
  open[key(p.start)] = Entry{p.start, {{kNoFoothold, 0.0}}};
  Optimum best;
  for (auto it = open.begin(); it != open.end(); it = open.erase(it)) {
    ++best.entries;
    const Entry& e = it->second;
    const auto [first, last] = w.candidatesIn(e.apex.x, p.x_limit);
    for (std::size_t c = first; c < last; ++c) {
      for (const TakeOff& t : takeoffs) {
        const StepResult r = w.evaluate(e.apex, c, t);
        if (!r.ok()) continue;
        EXPECT_GT(r.jump.next_apex.x, e.apex.x);  // the topological order relies on it
        for (const auto& [prev, cost] : e.cost_by_previous_foothold) {
          const double previous_x = prev == kNoFoothold ? p.start.x : cands[prev].x;
          const double total = cost + stepCost(p.options->cost, r, cands[c], previous_x);
          if (reachesGoal(cands[c].x, p.goal_x)) {
            best.found = true;
            best.cost = std::min(best.cost, total);
            continue;
          }
          Entry& next =
              open.try_emplace(key(r.jump.next_apex), Entry{r.jump.next_apex, {}}).first->second;
          auto [at, fresh] = next.cost_by_previous_foothold.try_emplace(c, total);
          if (!fresh) at->second = std::min(at->second, total);
        }
      }
    }
  }
  return best;
}

// Every step valid by World's own rules, joined exactly to the next, footholds within the
// limit, and the cost the plan claims.
void expectValidChain(const World& w, const Plan& plan, const SearchProblem& p) {
  ApexState apex = p.start;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const dynamics::Jump& j = plan.steps[i];
    EXPECT_EQ(w.check(j), StepFailure::none) << "step " << i;
    EXPECT_TRUE(j.apex.x == apex.x && j.apex.y == apex.y && j.apex.vx == apex.vx) << "step " << i;
    EXPECT_LE(j.touchdown.foothold.x, p.x_limit + 1e-9) << "step " << i;
    if (i + 1 < plan.steps.size())
      EXPECT_FALSE(reachesGoal(j.touchdown.foothold.x, p.goal_x)) << "step " << i;
    apex = j.next_apex;
  }
  if (plan.status == PlanStatus::reached) {
    ASSERT_FALSE(plan.steps.empty());
    EXPECT_TRUE(reachesGoal(plan.steps.back().touchdown.foothold.x, p.goal_x));
  }
  EXPECT_NEAR(plan.cost, planCost(w, plan.steps, p.options->cost), 1e-9 * std::max(1.0, plan.cost));
}

void compareWithExhaustive(const GraphScenario& s, PlannerOptions o, double key_step, int& reached) {
  const World w(s.terrain, paperSlip(), o.resolution);
  const SearchProblem p = problem(w, s, o);
  const Plan plan = searchGraph(p);
  const Optimum best = exhaustive(w, p, key_step);
  SCOPED_TRACE(s.terrain.name + " " + std::string(toString(o.gait)) + " " +
               std::string(toString(o.cost)) + ": " + plan.message);
  expectValidChain(w, plan, p);
  // Complete: a plan whenever one exists (and none claimed otherwise); optimal.
  ASSERT_EQ(plan.status == PlanStatus::reached, best.found);
  if (best.found) {
    EXPECT_NEAR(plan.cost, best.cost, 1e-9 * std::max(1.0, best.cost));
    ++reached;
  }
}

// --- optimality and completeness against the exhaustive program ---------------------------

TEST(GraphSearchOptimal, SymmetricGaitMatchesExhaustiveOnRandomTerrains) {
  int reached = 0, runs = 0;
  for (std::uint64_t seed = 1; seed <= 120; ++seed) {
    const GraphScenario s = randomScenario(seed);
    for (Cost cost : {Cost::steps, Cost::distance}) {
      PlannerOptions o;
      o.resolution = 0.2;
      o.cost = cost;
      compareWithExhaustive(s, o, 1e-6, reached);
      ++runs;
    }
  }
  // The generator must give both outcomes often, or the comparison proves little.
  EXPECT_GT(reached, runs / 3);
  EXPECT_LT(reached, runs);
}

TEST(GraphSearchOptimal, OtherCostsMatchExhaustive) {
  int reached = 0;
  for (std::uint64_t seed = 200; seed < 240; ++seed) {
    for (Cost cost : {Cost::effort, Cost::margin}) {
      PlannerOptions o;
      o.resolution = 0.2;
      o.cost = cost;
      compareWithExhaustive(randomScenario(seed), o, 1e-6, reached);
    }
  }
  EXPECT_GT(reached, 20);
}

TEST(GraphSearchOptimal, VariableGaitMatchesExhaustiveOnRandomTerrains) {
  // The exhaustive program merges only apexes equal to 1e-9, so it is the true optimum; the
  // search bins apexes at 0.01, which on these terrains never costs a step.
  int reached = 0, runs = 0;
  for (std::uint64_t seed = 1000; seed < 1100; ++seed) {
    const GraphScenario s = randomScenario(seed, 9.0);
    PlannerOptions o;
    o.resolution = 0.2;
    o.gait = Gait::variable;
    o.l_to_factors = {0.95, 1.0, 1.05};
    compareWithExhaustive(s, o, 1e-9, reached);
    ++runs;
  }
  EXPECT_GT(reached, runs / 3);
  EXPECT_LT(reached, runs);
}

TEST(GraphSearchOptimal, PaperFig6MatchesExhaustive) {
  const GraphScenario s = fig6();
  for (Cost cost : {Cost::steps, Cost::distance}) {
    PlannerOptions o;
    o.cost = cost;
    int reached = 0;
    compareWithExhaustive(s, o, 1e-6, reached);
    EXPECT_EQ(reached, 1);
  }
}

// --- determinism, validity, continuity --------------------------------------------------

TEST(GraphSearch, SameProblemGivesIdenticalPlan) {
  for (Gait gait : {Gait::symmetric, Gait::variable}) {
    GraphScenario s = fig6();
    s.goal_x = 15.0;
    PlannerOptions o;
    o.resolution = 0.2;
    o.gait = gait;
    o.l_to_factors = {0.95, 1.0, 1.05};
    const World w(s.terrain, paperSlip(), o.resolution);
    const Plan a = searchGraph(problem(w, s, o));
    const Plan b = searchGraph(problem(w, s, o));
    ASSERT_EQ(a.status, PlanStatus::reached);
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (std::size_t i = 0; i < a.steps.size(); ++i) {
      EXPECT_EQ(a.steps[i].touchdown.foothold.x, b.steps[i].touchdown.foothold.x);
      EXPECT_EQ(a.steps[i].alpha_td, b.steps[i].alpha_td);
      EXPECT_EQ(a.steps[i].l_to, b.steps[i].l_to);
      EXPECT_EQ(a.steps[i].next_apex.x, b.steps[i].next_apex.x);
      EXPECT_EQ(a.steps[i].next_apex.y, b.steps[i].next_apex.y);
      EXPECT_EQ(a.steps[i].next_apex.vx, b.steps[i].next_apex.vx);
    }
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.stats.expanded, b.stats.expanded);
    EXPECT_EQ(a.stats.evaluated, b.stats.evaluated);
    EXPECT_EQ(a.message, b.message);
  }
}

TEST(GraphSearch, PlansAreValidAndContinuousForEveryCostAndGait) {
  const GraphScenario paper = fig6();
  const World w(paper.terrain, paperSlip(), 0.1);
  for (Cost cost : {Cost::steps, Cost::distance, Cost::effort, Cost::margin}) {
    PlannerOptions o;
    o.cost = cost;
    const SearchProblem p = problem(w, paper, o);
    const Plan plan = searchGraph(p);
    SCOPED_TRACE(std::string(toString(cost)) + ": " + plan.message);
    ASSERT_EQ(plan.status, PlanStatus::reached);
    EXPECT_EQ(plan.stats.algorithm, "graph");
    EXPECT_GT(plan.stats.evaluated, plan.stats.expanded);
    EXPECT_NE(plan.message.find("reached x = "), std::string::npos);
    const std::string in_n_steps = " in " + std::to_string(plan.steps.size()) + " steps";
    EXPECT_NE(plan.message.find(in_n_steps), std::string::npos);
    expectValidChain(w, plan, p);
    // The symmetric key of the search: each jump keeps apex height and speed and mirrors the
    // apex about the foothold.
    for (const dynamics::Jump& j : plan.steps) {
      EXPECT_NEAR(j.next_apex.y, j.apex.y, 1e-9);
      EXPECT_NEAR(j.next_apex.vx, j.apex.vx, 1e-9);
      EXPECT_NEAR(j.next_apex.x - j.touchdown.foothold.x, j.touchdown.foothold.x - j.apex.x, 1e-6);
    }
  }
  // Variable gait, a few take-off lengths: each step one of them.
  PlannerOptions o;
  o.gait = Gait::variable;
  o.l_to_factors = {0.95, 1.0, 1.05};
  const GraphScenario shorter{paper.terrain, paper.start, 12.0};
  const SearchProblem p = problem(w, shorter, o);
  const Plan plan = searchGraph(p);
  ASSERT_EQ(plan.status, PlanStatus::reached) << plan.message;
  expectValidChain(w, plan, p);
  for (const dynamics::Jump& j : plan.steps) {
    const double f = j.l_to / w.slip().l0();
    const bool listed = std::fabs(f - 0.95) < 1e-9 || std::fabs(f - 1.0) < 1e-9 ||
                        std::fabs(f - 1.05) < 1e-9;
    EXPECT_TRUE(listed) << f;
  }
}

TEST(GraphSearch, FootholdsStayWithinTheHorizon) {
  GraphScenario s = fig6();
  s.goal_x = 11.3;
  const World w(s.terrain, paperSlip(), 0.1);
  PlannerOptions o;
  SearchProblem p = problem(w, s, o);
  p.x_limit = 11.3;  // what plan() asks in a receding-horizon round with D = 10 m
  const Plan plan = searchGraph(p);
  ASSERT_NE(plan.status, PlanStatus::infeasible) << plan.message;
  expectValidChain(w, plan, p);
}

// --- infeasible problems, bounds, stopping ----------------------------------------------

terrain::TerrainSpec flatWithGap(double from, double to) {
  terrain::TerrainSpec t;
  t.name = "gap";
  t.profile = {{0.0, 0.0}, {30.0, 0.0}};
  t.forbidden = {{from, to, "water"}};
  t.rules.edge_margin = 0.1;
  return t;
}

TEST(GraphSearchInfeasible, NoFootholdWithinReachOfTheStart) {
  // Water from just past the start to 12 m: longer than any jump.
  const GraphScenario s{flatWithGap(1.4, 12.0), {1.3, 1.4, 3.0}, 20.0};
  const World w(s.terrain, paperSlip(), 0.1);
  PlannerOptions o;
  const Plan plan = searchGraph(problem(w, s, o));
  EXPECT_EQ(plan.status, PlanStatus::infeasible);
  EXPECT_TRUE(plan.steps.empty());
  EXPECT_EQ(plan.stats.expanded, 1u);
  EXPECT_NE(plan.message.find("apex at x = 1.30 m"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("reach ["), std::string::npos) << plan.message;
}

TEST(GraphSearchInfeasible, GapLongerThanAnyJumpGivesBestPartialPlan) {
  // Symmetric gait: the apex energy is fixed, so 7 m of water cannot be crossed. (The
  // variable gait can pump energy and jump it.)
  const GraphScenario s{flatWithGap(6.0, 13.0), {1.3, 1.4, 3.0}, 20.0};
  const World w(s.terrain, paperSlip(), 0.1);
  PlannerOptions o;
  const SearchProblem p = problem(w, s, o);
  const Plan plan = searchGraph(p);
  SCOPED_TRACE(plan.message);
  EXPECT_EQ(plan.status, PlanStatus::partial);
  ASSERT_FALSE(plan.steps.empty());
  expectValidChain(w, plan, p);
  // Best progress: the last foothold before the water (edge margin 0.1 m), and the message
  // says where the robot is stuck and why the search ended.
  EXPECT_LT(plan.steps.back().touchdown.foothold.x, 6.0);
  EXPECT_GT(plan.steps.back().touchdown.foothold.x, 4.0);
  EXPECT_FALSE(plan.stats.bound_hit || plan.stats.time_limit_hit || plan.stats.cancelled);
  char where[64];
  std::snprintf(where, sizeof where, "apex at x = %.2f m", plan.steps.back().next_apex.x);
  EXPECT_NE(plan.message.find(where), std::string::npos);
  EXPECT_NE(plan.message.find("every reachable state expanded"), std::string::npos);
  EXPECT_LT(plan.stats.expanded, 100u);
}

TEST(GraphSearchBounds, ExpansionBoundGivesPartialPlan) {
  const GraphScenario s = fig6();
  const World w(s.terrain, paperSlip(), 0.1);
  PlannerOptions o;
  o.max_expansions = 5;
  const SearchProblem p = problem(w, s, o);
  const Plan plan = searchGraph(p);
  EXPECT_EQ(plan.status, PlanStatus::partial) << plan.message;
  EXPECT_TRUE(plan.stats.bound_hit);
  EXPECT_FALSE(plan.stats.time_limit_hit || plan.stats.cancelled);
  EXPECT_EQ(plan.stats.expanded, 5u);
  EXPECT_FALSE(plan.steps.empty());
  EXPECT_NE(plan.message.find("expansion bound"), std::string::npos) << plan.message;
  expectValidChain(w, plan, p);

  o.max_expansions = 0;
  const Plan none = searchGraph(p);
  EXPECT_EQ(none.status, PlanStatus::infeasible);
  EXPECT_TRUE(none.stats.bound_hit);
}

TEST(GraphSearchBounds, StopFlagAndDeadlineStopTheSearch) {
  const GraphScenario s = fig6();
  const World w(s.terrain, paperSlip(), 0.1);
  PlannerOptions o;
  SearchProblem p = problem(w, s, o);
  const std::atomic<bool> stop{true};
  p.stop = StopToken(&stop);
  const Plan cancelled = searchGraph(p);
  EXPECT_TRUE(cancelled.stats.cancelled);
  EXPECT_FALSE(cancelled.stats.time_limit_hit);
  EXPECT_EQ(cancelled.status, PlanStatus::infeasible);
  EXPECT_NE(cancelled.message.find("cancelled"), std::string::npos);

  p.stop = {};
  p.deadline = Clock::now();
  const Plan late = searchGraph(p);
  EXPECT_TRUE(late.stats.time_limit_hit);
  EXPECT_FALSE(late.stats.cancelled);
  EXPECT_NE(late.message.find("time limit"), std::string::npos);
}

// --- receding horizon ------------------------------------------------------------------

// `slipstep terrain generate mixed` with its defaults (seed 1, 50 m), the paper's start.
GraphScenario mixedTerrain() {
  return {terrain::generate("mixed", terrain::GeneratorParams{}), {1.3, 1.4, 3.0}, 48.0};
}

// Every "reach [a, b]" interval a message quotes is ordered.
void expectOrderedReach(const std::string& message) {
  for (std::size_t at = message.find("reach ["); at != std::string::npos;
       at = message.find("reach [", at + 1)) {
    double a = 0.0, b = 0.0;
    ASSERT_EQ(std::sscanf(message.c_str() + at, "reach [%lf, %lf]", &a, &b), 2) << message;
    EXPECT_LE(a, b) << message;
  }
}

TEST(GraphSearchHorizon, AClippedRoundReachesTheEdgeOfWhatItSees) {
  // A round from an apex off the foothold grid: its edge x_limit = apex x + D is too, so no
  // foothold lies exactly there. The round must still end at the edge (the last l0 of the
  // window), in a few expansions, not by expanding every state of the window.
  const GraphScenario s = mixedTerrain();
  const World w(s.terrain, paperSlip(), 0.1);
  for (Gait gait : {Gait::symmetric, Gait::variable}) {
    PlannerOptions o;
    o.gait = gait;
    o.max_expansions = 20000;  // the whole window, for the variable gait, is many times more
    SearchProblem p = problem(w, {s.terrain, {1.35, 1.4, 3.0}, 0.0}, o);
    p.x_limit = p.start.x + 10.0;
    p.goal_x = p.x_limit;  // as plan() sets a round's goal
    const Plan plan = searchGraph(p);
    SCOPED_TRACE(std::string(toString(gait)) + ": " + plan.message);
    EXPECT_FALSE(plan.stats.bound_hit);
    EXPECT_LT(plan.stats.expanded, 1000u);
    ASSERT_FALSE(plan.steps.empty());
    expectValidChain(w, plan, p);
    // At the edge, which is not the goal it was given (no foothold lies at x_limit).
    EXPECT_EQ(plan.status, PlanStatus::partial);
    EXPECT_GE(plan.steps.back().touchdown.foothold.x, p.x_limit - w.slip().l0());
    char edge[96];
    std::snprintf(edge, sizeof edge, "reached the horizon edge: foothold x = %.2f m of x <= %.2f m in %zu steps",
                  plan.steps.back().touchdown.foothold.x, p.x_limit, plan.steps.size());
    EXPECT_NE(plan.message.find(edge), std::string::npos);
  }
}

TEST(GraphSearchHorizon, AnApexPastTheHorizonIsNotReportedWithAnInvertedReach) {
  const GraphScenario s = mixedTerrain();
  const World w(s.terrain, paperSlip(), 0.1);
  PlannerOptions o;
  o.gait = Gait::variable;
  // The apex a jump onto the last foothold of a window can land on: beyond the window.
  const std::string m = describeBlock(w, {17.07, 5.0, 3.4}, o, 13.82);
  expectOrderedReach(m);
  EXPECT_NE(m.find("past the horizon x = 13.82 m"), std::string::npos) << m;
  EXPECT_EQ(m.find("no allowed foothold"), std::string::npos) << m;
}

TEST(GraphSearchHorizon, RecedingHorizonPlanAgreesWithItsMessageAndStatistics) {
  // Variable gait, D = 10 m, over the mixed terrain: every round reaches the edge it sees,
  // so the request ends in a bounded amount of work, far inside its budget, and what the
  // message says (progress, steps, expansions, reach) is what the plan holds. The symmetric
  // gait on the same request for comparison.
  const GraphScenario s = mixedTerrain();
  const World w(s.terrain, paperSlip(), 0.1);
  for (Gait gait : {Gait::symmetric, Gait::variable}) {
    PlanRequest r;
    r.terrain = s.terrain;
    r.slip = paperSlip();
    r.start = s.start;
    r.goal_x = s.goal_x;
    r.options.gait = gait;
    r.options.horizon = 10.0;
    r.options.time_limit = 5.0 * SLIPSTEP_SLOWDOWN;
    const Plan out = plan(r);
    SCOPED_TRACE(std::string(toString(gait)) + ": " + out.message);
    EXPECT_FALSE(out.stats.time_limit_hit || out.stats.cancelled);
    EXPECT_LT(out.stats.expanded, 20000u);
    EXPECT_GT(out.stats.replans, 3);
    ASSERT_FALSE(out.steps.empty());
    PlannerOptions o = r.options;
    expectValidChain(w, out, problem(w, s, o));
    expectOrderedReach(out.message);
    const std::string n_steps = " " + std::to_string(out.steps.size()) + " steps";
    EXPECT_NE(out.message.find(n_steps), std::string::npos);
    if (gait == Gait::symmetric) {
      EXPECT_EQ(out.status, PlanStatus::reached);
    }
    if (out.status != PlanStatus::reached) {
      char progress[96];
      std::snprintf(progress, sizeof progress, "best progress: foothold x = %.2f m after %zu steps",
                    out.steps.back().touchdown.foothold.x, out.steps.size());
      EXPECT_NE(out.message.find(progress), std::string::npos);
      const std::string work = "after " + std::to_string(out.stats.expanded) + " expansions";
      EXPECT_NE(out.message.find(work), std::string::npos);
    }
  }
  // A goal the variable gait's rounds reach.
  PlanRequest r;
  r.terrain = s.terrain;
  r.slip = paperSlip();
  r.start = s.start;
  r.goal_x = 47.0;
  r.options.gait = Gait::variable;
  r.options.horizon = 10.0;
  r.options.time_limit = 5.0 * SLIPSTEP_SLOWDOWN;
  const Plan out = plan(r);
  ASSERT_EQ(out.status, PlanStatus::reached) << out.message;
  EXPECT_LT(out.stats.expanded, 20000u);
  EXPECT_NE(out.message.find(" in " + std::to_string(out.steps.size()) + " steps"), std::string::npos)
      << out.message;
}

}  // namespace
}  // namespace slipstep::planner
