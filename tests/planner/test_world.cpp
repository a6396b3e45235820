// World's own pieces: the ground-only clearance scans that replace the AABB queries on
// terrains without obstacles (they must equal the CGAL answers of terrain::Clearance), and
// the evaluation memo of receding-horizon planning (it must return what evaluate returns).
#include <algorithm>
#include <bit>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "planner/planner_support.hpp"

#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/generators.hpp>

namespace slipstep::planner {
namespace {

using terrain::Point;

std::vector<std::pair<std::string, terrain::TerrainSpec>> groundOnlyTerrains() {
  std::vector<std::pair<std::string, terrain::TerrainSpec>> out;
  out.emplace_back("piovan_fig6", test::bundled("piovan_fig6.json"));
  out.emplace_back("stairs_up", test::bundled("stairs_up.json"));
  out.emplace_back("gaps", test::bundled("gaps.json"));
  for (std::string kind : {"gaussian-steps", "stairs", "gaps", "ramp", "mixed"}) {
    terrain::GeneratorParams g;
    g.seed = 5;
    g.length = 20.0;
    out.emplace_back(kind, terrain::generate(kind, g));
  }
  return out;
}

TEST(WorldGroundChecks, EqualTheAabbQueriesOnTerrainsWithoutObstacles) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& [name, spec] : groundOnlyTerrains()) {
    SCOPED_TRACE(name);
    const World w(spec, test::paperSlip(), 0.1);
    ASSERT_TRUE(w.terrain().obstacles().empty());
    const double x0 = w.terrain().xMin(), x1 = w.terrain().xMax();
    const auto& P = w.terrain().profile();
    int legs_clear = 0, legs_blocked = 0, flights_clear = 0, flights_blocked = 0;
    for (int i = 0; i < 4000; ++i) {
      // Feet on the ground: anywhere, or exactly at a vertex (the base or top of a step).
      Point foot;
      if (i % 4 == 0) {
        foot = P[static_cast<std::size_t>(unit(rng) * static_cast<double>(P.size() - 1))];
        foot.y = w.terrain().groundHeight(foot.x) == foot.y ? foot.y : w.terrain().groundHeight(foot.x);
      } else {
        foot.x = x0 + 1.0 + (x1 - x0 - 2.0) * unit(rng);
        foot.y = w.terrain().groundHeight(foot.x);
      }
      const double a = 0.2 + 2.7 * unit(rng), l = 0.2 + 1.3 * unit(rng);
      const Point body{foot.x - l * std::cos(a), foot.y + l * std::sin(a)};
      const bool exact = w.clearance().legClear(foot, body);
      ASSERT_EQ(w.legClearOfGround(foot, body), exact)
          << "leg foot (" << foot.x << ", " << foot.y << ") body (" << body.x << ", " << body.y << ")";
      (exact ? legs_clear : legs_blocked)++;

      const double sx = x0 + (x1 - x0 - 3.0) * unit(rng);
      const Point start{sx, w.terrain().groundHeight(sx) + 0.02 + 1.5 * unit(rng)};
      const double vx = 0.3 + 4.0 * unit(rng), vy = -2.0 + 4.0 * unit(rng);
      const double x_end = sx + 0.01 + 2.5 * unit(rng);
      const bool fexact = w.clearance().flightClearance(start, vx, vy, x_end, w.slip().g()).clear;
      ASSERT_EQ(w.flightClearOfGround(start, vx, vy, x_end), fexact)
          << "flight from (" << start.x << ", " << start.y << ") v (" << vx << ", " << vy << ") to x " << x_end;
      (fexact ? flights_clear : flights_blocked)++;
    }
    // Both answers occur often: the comparison is not vacuous on any terrain.
    EXPECT_GT(legs_clear, 400);
    EXPECT_GT(flights_clear, 400);
    EXPECT_GT(flights_blocked, 400);
    if (name == "piovan_fig6" || name == "stairs_up" || name == "gaussian-steps" || name == "stairs")
      EXPECT_GT(legs_blocked, 40);  // steps are where legs meet the ground
  }
}

TEST(WorldGroundChecks, ALegAlongAWallAtTheFootIsLeftToTheExactQuery) {
  // A step up 0.3 m at x = 2: a vertical leg from its base runs along the wall.
  terrain::TerrainSpec spec;
  spec.profile = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 0.3}, {6.0, 0.3}};
  const World w(spec, test::paperSlip(), 0.1);
  const Point foot{2.0, 0.0};
  for (const Point& body : {Point{2.0, 1.0}, Point{1.9, 1.0}, Point{2.1, 1.0}, Point{1.0, 0.2}, Point{3.0, 0.35},
                            Point{3.0, 0.25}}) {
    EXPECT_EQ(w.legClearOfGround(foot, body), w.clearance().legClear(foot, body))
        << "body (" << body.x << ", " << body.y << ")";
  }
  EXPECT_FALSE(w.legClearOfGround(foot, {2.1, 1.0}));  // through the step
  EXPECT_TRUE(w.legClearOfGround(foot, {1.9, 1.0}));   // leaning back, away from it
  // On top of the step at its edge: a leg leaning back over the drop is clear.
  EXPECT_TRUE(w.legClearOfGround({2.0, 0.3}, {1.5, 1.0}));
  EXPECT_EQ(w.legClearOfGround({2.0, 0.3}, {1.5, 1.0}), w.clearance().legClear({2.0, 0.3}, {1.5, 1.0}));
}

TEST(EvaluationMemo, ReturnsWhatEvaluateReturnsAndCountsReuse) {
  const World w(test::bundled("piovan_fig6.json"), test::paperSlip(), 0.1);
  EvaluationMemo memo(w);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> x(0.0, 44.0), y(1.2, 1.7), vx(2.0, 4.0);
  const std::vector<TakeOff> takeoffs = {TakeOff{}, {TakeOff::Kind::leg_length, 1.05}};
  std::size_t calls = 0, ok = 0;
  for (int i = 0; i < 200; ++i) {
    const dynamics::ApexState apex{x(rng), y(rng), vx(rng)};
    const auto [first, last] = w.candidatesIn(apex.x, apex.x + 3.0);
    for (std::size_t c = first; c < last; c += 3) {
      for (std::size_t t = 0; t < takeoffs.size(); ++t) {
        const StepResult direct = w.evaluate(apex, c, takeoffs[t]);
        for (int repeat = 0; repeat < 2; ++repeat) {
          const StepResult& m = memo.evaluate(apex, c, takeoffs[t], t);
          ++calls;
          ASSERT_EQ(m.failure, direct.failure);
          if (!direct.ok()) continue;
          EXPECT_EQ(std::bit_cast<std::uint64_t>(m.jump.next_apex.x), std::bit_cast<std::uint64_t>(direct.jump.next_apex.x));
          EXPECT_EQ(m.jump.alpha_td, direct.jump.alpha_td);
          EXPECT_EQ(m.jump.l_to, direct.jump.l_to);
          ok += repeat == 0;
        }
      }
    }
  }
  EXPECT_GT(ok, 100u);
  EXPECT_EQ(memo.hits(), calls / 2);  // every second call was a repeat
  EXPECT_EQ(memo.size(), calls / 2);
}

TEST(EvaluationMemo, RecedingHorizonRoundsReuseEarlierJudgements) {
  PlanRequest r;
  r.terrain = test::bundled("piovan_fig6.json");
  r.slip = test::paperSlip();
  r.start = {1.3, 1.4, 3.0};
  r.goal_x = 48.0;
  r.options.horizon = 10.0;
  r.options.time_limit = 5.0 * SLIPSTEP_SLOWDOWN;
  const Plan p = plan(r);
  ASSERT_EQ(p.status, PlanStatus::reached) << p.message;
  EXPECT_GT(p.stats.reused, p.stats.evaluated / 4) << "evaluated " << p.stats.evaluated;
  // A global search has no rounds to share.
  r.options.horizon.reset();
  EXPECT_EQ(plan(r).stats.reused, 0u);
}

}  // namespace
}  // namespace slipstep::planner

namespace slipstep::planner {

// PlannerOptions::foothold_margin: the World keeps exactly the candidates more than the margin
// inside their allowed stretch (the margin each candidate carries, recomputed here from the
// segmentation's intervals), and a plan made with it has every foothold that far inside.
TEST(WorldFootholdMargin, KeepsExactlyTheCandidatesThatFarInside) {
  const World all(test::bundled("piovan_fig6.json"), test::paperSlip(), 0.1);
  const double m = 0.15;
  const World inner(test::bundled("piovan_fig6.json"), test::paperSlip(), 0.1, m);
  auto inside = [&](double x) {  // distance to the nearest end of x's allowed interval
    for (const terrain::Interval& iv : all.segmentation().allowed)
      if (x > iv.from && x < iv.to) return std::min(x - iv.from, iv.to - x);
    return -1.0;
  };
  std::size_t kept = 0;
  for (const terrain::Candidate& c : all.candidates()) kept += inside(c.x) > m ? 1 : 0;
  ASSERT_EQ(inner.candidates().size(), kept);
  EXPECT_LT(kept, all.candidates().size());  // the margin removes some
  for (const terrain::Candidate& c : inner.candidates()) EXPECT_GT(inside(c.x), m) << c.x;

  PlanRequest r;
  r.terrain = test::bundled("piovan_fig6.json");
  r.slip = test::paperSlip();
  r.start = {0.0, 1.3, 3.0};
  r.goal_x = 20.0;
  r.options.foothold_margin = m;
  r.options.time_limit = 30.0;
  const Plan p = plan(r);
  ASSERT_FALSE(p.steps.empty()) << p.message;
  for (const dynamics::Jump& j : p.steps) EXPECT_GT(inside(j.touchdown.foothold.x), m) << j.touchdown.foothold.x;
}

}  // namespace slipstep::planner

namespace slipstep::planner {

// PlannerOptions::riser_clearance: up-steps of 5 mm at x = 0.35 m and 10 mm at x = 0.6 m and a
// 5 mm down-step at x = 0.8 m, candidates every 0.01 m. With a ratio of 2.5 a candidate is
// dropped when an up-step starts within 2.5 times its height ahead of it: 12.5 mm before the
// first (x = 0.34; the step's own x is not before it), 25 mm before the second (0.58, 0.59),
// nothing before the down-step; ratio 0 drops none.
TEST(WorldRiserClearance, DropsTheCandidatesJustBeforeAnUpStepByItsHeight) {
  terrain::TerrainSpec t;
  t.name = "risers";
  t.profile = {{0.0, 0.0}, {0.35, 0.0}, {0.35, 0.005}, {0.6, 0.005}, {0.6, 0.015}, {0.8, 0.015}, {0.8, 0.01}, {1.0, 0.01}};
  const World all(t, test::paperSlip(), 0.01);
  const World kept(t, test::paperSlip(), 0.01, 0.0, 2.5);
  std::vector<double> dropped;
  for (const terrain::Candidate& c : all.candidates()) {
    const bool in = std::any_of(kept.candidates().begin(), kept.candidates().end(),
                                [&](const terrain::Candidate& k) { return k.x == c.x; });
    if (!in) dropped.push_back(c.x);
  }
  ASSERT_EQ(dropped.size(), 3u);
  EXPECT_NEAR(dropped[0], 0.34, 1e-12);
  EXPECT_NEAR(dropped[1], 0.58, 1e-12);
  EXPECT_NEAR(dropped[2], 0.59, 1e-12);
  EXPECT_EQ(World(t, test::paperSlip(), 0.01, 0.0, 0.0).candidates().size(), all.candidates().size());
}

}  // namespace slipstep::planner

namespace slipstep::planner {
namespace {

// The candidates of `all` that `kept` lacks.
std::vector<double> droppedFrom(const World& all, const World& kept) {
  std::vector<double> out;
  for (const terrain::Candidate& c : all.candidates())
    if (std::none_of(kept.candidates().begin(), kept.candidates().end(),
                     [&](const terrain::Candidate& k) { return k.x == c.x; }))
      out.push_back(c.x);
  return out;
}

// Candidates (every 0.01 m) of `all` inside the closed ranges, by hand.
std::vector<double> candidatesIn(const World& all, const std::vector<std::pair<double, double>>& ranges) {
  std::vector<double> out;
  for (const terrain::Candidate& c : all.candidates())
    if (std::any_of(ranges.begin(), ranges.end(), [&](const auto& r) { return c.x >= r.first && c.x <= r.second; }))
      out.push_back(c.x);
  return out;
}

// A 1 mm riser up at 0.5 m, 10 mm up at 1.0 m, 10 mm down at 1.5 m, water on [1.7, 1.72].
terrain::TerrainSpec soleTerrain() {
  terrain::TerrainSpec t;
  t.name = "soles";
  t.profile = {{0.0, 0.0},   {0.5, 0.0},   {0.5, 0.001}, {1.0, 0.001},
               {1.0, 0.011}, {1.5, 0.011}, {1.5, 0.001}, {2.0, 0.001}};
  t.forbidden.push_back({.from = 1.7, .to = 1.72, .label = "water"});
  return t;
}

}  // namespace

// PlannerOptions::sole_back/front/rise on a sole 0.055 m behind and 0.155 m ahead of the ankle
// (every boundary 5 mm from a candidate). By hand: the toe over the 10 mm riser for
// x in [0.845, 1.0) (0.85-0.99); the heel over the higher piece behind the down-step for
// x in (1.5, 1.555] (1.51-1.55); the sole over the water for x in [1.545, 1.775] (1.55-1.77, the
// water's own candidates being none); the 1 mm riser is under the 2 mm rise. With rise 0 the
// toe over it drops x in [0.345, 0.5) (0.35-0.49) too. A point foot (0, 0) drops nothing.
TEST(WorldSoles, DropTheFootholdsWhoseSoleLiesOverHigherGroundOrWater) {
  const terrain::TerrainSpec t = soleTerrain();
  const World all(t, test::paperSlip(), 0.01);
  World kept(t, test::paperSlip(), 0.01);
  kept.keepSolesOnTheirGround(0.055, 0.155, 0.002);
  const std::vector<double> expected = candidatesIn(all, {{0.845, 0.995}, {1.505, 1.775}});
  ASSERT_EQ(expected.size(), 15u + 5u + 22u - 3u) << "premise: the water's 3 candidates are forbidden";
  EXPECT_EQ(droppedFrom(all, kept), expected);

  World level(t, test::paperSlip(), 0.01);
  level.keepSolesOnTheirGround(0.055, 0.155, 0.0);
  EXPECT_EQ(droppedFrom(all, level), candidatesIn(all, {{0.345, 0.495}, {0.845, 0.995}, {1.505, 1.775}}));

  World point(t, test::paperSlip(), 0.01);
  point.keepSolesOnTheirGround(0.0, 0.0, 0.002);
  EXPECT_EQ(point.candidates().size(), all.candidates().size());
}

// With a riser clearance (ratio 2.3) a flat foot's counts from its toe: 2.3 x 10 mm more before
// the 10 mm riser's toe range, x in [1.0 - 0.155 - 0.023, 0.845) (0.83, 0.84); the 1 mm riser,
// within the rise, adds none. A point foot's (the constructor's) counts from the ankle:
// x in [0.977, 1.0) and [0.4977, 0.5), i.e. 0.98 and 0.99 only.
TEST(WorldSoles, RiserClearanceCountsFromTheToe) {
  const terrain::TerrainSpec t = soleTerrain();
  const World all(t, test::paperSlip(), 0.01);
  const World ankle(t, test::paperSlip(), 0.01, 0.0, 2.3);
  EXPECT_EQ(droppedFrom(all, ankle), candidatesIn(all, {{0.975, 0.995}}));
  World toe(t, test::paperSlip(), 0.01, 0.0, 2.3);
  toe.keepSolesOnTheirGround(0.055, 0.155, 0.002);
  EXPECT_EQ(droppedFrom(all, toe), candidatesIn(all, {{0.825, 0.995}, {1.505, 1.775}}));
}

// PlannerOptions::drop_clearance: a 10 mm down-step at 0.5 m and a 20 mm one at 0.6 m, ratio
// 2.5. A sole 0.054 m behind its ankle (no boundary on a candidate): by hand, its heel within
// 25 mm after the first, x in [0.554, 0.579) (0.56, 0.57), and within 50 mm after the second,
// x in [0.654, 0.704) (0.66-0.70); a point foot: x in [0.5, 0.525) and [0.6, 0.65). With the
// 10 mm step under the rise (15 mm) only the second's. Ratio 0 drops none.
TEST(WorldSoles, DropClearanceCountsFromTheHeel) {
  terrain::TerrainSpec t;
  t.name = "drops";
  t.profile = {{0.0, 0.03}, {0.5, 0.03}, {0.5, 0.02}, {0.6, 0.02}, {0.6, 0.0}, {1.2, 0.0}};
  const World all(t, test::paperSlip(), 0.01);
  World heel(t, test::paperSlip(), 0.01);
  heel.keepClearOfDownSteps(0.054, 0.0, 2.5);
  const std::vector<double> expected = candidatesIn(all, {{0.554, 0.579}, {0.654, 0.704}});
  ASSERT_EQ(expected.size(), 2u + 5u);
  EXPECT_EQ(droppedFrom(all, heel), expected);
  World point(t, test::paperSlip(), 0.01);
  point.keepClearOfDownSteps(0.0, 0.0, 2.5);
  EXPECT_EQ(droppedFrom(all, point), candidatesIn(all, {{0.5, 0.5249}, {0.6, 0.6499}}));
  World deep_only(t, test::paperSlip(), 0.01);
  deep_only.keepClearOfDownSteps(0.054, 0.015, 2.5);
  EXPECT_EQ(droppedFrom(all, deep_only), candidatesIn(all, {{0.654, 0.704}}));
  World none(t, test::paperSlip(), 0.01);
  none.keepClearOfDownSteps(0.054, 0.0, 0.0);
  EXPECT_EQ(none.candidates().size(), all.candidates().size());
}

}  // namespace slipstep::planner
