// The README's first command plans the paper's Fig 6 scenario into out/ (scripts/run-default.sh).
// This reads that plan back as `slipstep execute` would (every step re-evaluated by the apex map),
// hands it to the independent validator (numerical re-simulation, geometry written in the test)
// and checks each step against the physical default bounds of docs/INTERFACE.md, computed here
// from their definitions, not by the library's physicalDefault (issue 14).

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include "planner/plan_validator.hpp"

namespace slipstep::app {

using namespace slipstep::io;  // the documents the default job writes
namespace {

TEST(DefaultJob, Fig6PlanInOutIsValidAndInsideTheDefaultBounds) {
  const Json doc = readRequestFile(SLIPSTEP_DEFAULT_PLAN);
  const PlanDocument plan = planFromJson(doc);
  ASSERT_EQ(doc["status"], "reached") << doc["message"];
  ASSERT_GE(plan.steps.size(), 10u);

  // The chain a robot flies: each step from the previous step's next apex, with the stored
  // touch-down angle, foothold height and take-off angle. The document's apexes agree with it to
  // 1e-9 (planFromJson checks that); the validator wants the chain exact.
  planner::Plan p;
  p.status = planner::PlanStatus::reached;
  p.message = doc["message"].get<std::string>();
  for (const dynamics::Jump& s : plan.steps) {
    const dynamics::ApexState apex = p.steps.empty() ? s.apex : p.steps.back().next_apex;
    p.steps.push_back(dynamics::jumpWithAlphaTo(plan.slip, apex, s.alpha_td, s.touchdown.foothold.y, s.alpha_to));
    EXPECT_NEAR(p.steps.back().touchdown.foothold.x, s.touchdown.foothold.x, 1e-9);
  }
  const terrain::Terrain t = slipstep::io::loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/piovan_fig6.json");
  const planner::test::Verdict v = planner::test::validatePlan(p, t, plan.slip.spec(), 48.0);
  EXPECT_TRUE(v.ok) << v.why;

  // The defaults by their definitions, for the paper's SLIP (k/m = 100, l_k0 = l_act0 = 0.5 m).
  const double deg = std::numbers::pi / 180.0, l_act0 = 0.5, l0 = 1.0;
  const double half_period = std::numbers::pi / std::sqrt(100.0);  // passive spring-mass half period
  ASSERT_DOUBLE_EQ(plan.slip.kOverM(), 100.0);
  ASSERT_DOUBLE_EQ(plan.slip.lAct0(), l_act0);
  ASSERT_DOUBLE_EQ(plan.slip.l0(), l0);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    const dynamics::Jump& j = plan.steps[i];
    EXPECT_GE(j.alpha_td, 45.0 * deg);
    EXPECT_LE(j.alpha_td, 85.0 * deg);
    ASSERT_TRUE(j.actuator_checked);
    EXPECT_GE(j.actuator.min, -l_act0);
    EXPECT_LE(j.actuator.max, l_act0);
    EXPECT_GE(j.l_to, l0 - l_act0);
    EXPECT_LE(j.l_to, l0 + l_act0);
    EXPECT_GE(j.t_stance, 0.25 * half_period);
    EXPECT_LE(j.t_stance, 2.0 * half_period);
  }
  // Every bound is closed, so the message reports none open.
  EXPECT_EQ(doc["message"].get<std::string>().find("no physical bound"), std::string::npos);
}

}  // namespace
}  // namespace slipstep::app

#include <slipstep/planner/planner.hpp>

namespace slipstep::app {
namespace {

// The README's "Fig 6 under the default bounds" table and the claims beside it, at the
// precision printed there (scripts/fig6-bounds.sh prints the same table). A snapshot of the
// planner's answers, so that the README cannot drift from them; their validity is checked by
// the validator test above and the planner suites, not here.
TEST(DefaultJob, Fig6TableOfTheReadme) {
  struct Row {
    const char* name;
    Json bounds;
    const char* status;
    std::size_t steps;
    double a_lo, a_hi, act_lo, act_hi, t_lo, t_hi;  // as printed: 0.1 deg, 0.01 m, 0.001 s
  };
  const Json open = nullptr;
  const std::vector<Row> rows = {
      {"defaults", Json::object(), "reached", 19, 62.1, 76.2, -0.39, 0.49, 0.179, 0.611},
      {"open", {{"actuator", open}, {"l_to", open}, {"alpha_td", open}, {"t_stance", open}}, "reached", 17, 56.2, 84.5,
       -0.83, 0.94, 0.066, 1.123},
      {"paper's stroke", {{"actuator", {{"min", -0.2}, {"max", 0.2}}}, {"l_to", open}, {"alpha_td", open}, {"t_stance", open}},
       "infeasible", 0, 0, 0, 0, 0, 0, 0},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(row.name);
    Json req = readRequestFile(std::string(SLIPSTEP_DATA_DIR) + "/requests/piovan_fig6.json");
    for (const auto& [k, v] : row.bounds.items()) req["slip"][k] = v;
    const planner::Plan plan = planner::plan(readPlanRequest(req, std::string(SLIPSTEP_DATA_DIR) + "/requests"));
    EXPECT_EQ(toString(plan.status), row.status) << plan.message;
    ASSERT_EQ(plan.steps.size(), row.steps);
    if (plan.steps.empty()) continue;
    double a_lo = 1e9, a_hi = -1e9, act_lo = 1e9, act_hi = -1e9, t_lo = 1e9, t_hi = -1e9;
    for (const dynamics::Jump& j : plan.steps) {
      a_lo = std::min(a_lo, j.alpha_td * 180.0 / std::numbers::pi), a_hi = std::max(a_hi, j.alpha_td * 180.0 / std::numbers::pi);
      act_lo = std::min(act_lo, j.actuator.min), act_hi = std::max(act_hi, j.actuator.max);
      t_lo = std::min(t_lo, j.t_stance), t_hi = std::max(t_hi, j.t_stance);
    }
    EXPECT_NEAR(a_lo, row.a_lo, 0.05);
    EXPECT_NEAR(a_hi, row.a_hi, 0.05);
    EXPECT_NEAR(act_lo, row.act_lo, 0.005);
    EXPECT_NEAR(act_hi, row.act_hi, 0.005);
    EXPECT_NEAR(t_lo, row.t_lo, 0.0005);
    EXPECT_NEAR(t_hi, row.t_hi, 0.0005);
  }

  // "The smallest stroke any touch-down angle needs is 0.34 m (at 61.5 deg, [-0.32, +0.34] m), and
  // at 55 deg and flatter the body falls back before mid-stance": on a 0.5 deg grid from 30 to
  // 89.5 deg, no symmetric jump from the start apex keeps the actuator within +-0.2 m.
  dynamics::SlipSpec s;
  s.k_over_m = 100.0;
  s.l_k0 = s.l_act0 = 0.5;
  const dynamics::SlipParams p(s);
  double best_span = 1e9, best_deg = 0.0;
  dynamics::Range best{};
  for (double deg = 30.0; deg < 89.75; deg += 0.5) {
    const dynamics::Jump j = dynamics::symmetricJump(p, {1.3, 1.4, 3.0}, deg * std::numbers::pi / 180.0, 0.0);
    if (deg <= 55.0)  // no vault at all, or alphadot reaches 0 before pi/2
      EXPECT_TRUE(j.status == dynamics::JumpStatus::no_stance || j.status == dynamics::JumpStatus::alphadot_vanishes)
          << deg << ": " << toString(j.status);
    if (!j.ok()) continue;
    EXPECT_FALSE(j.actuator.min >= -0.2 && j.actuator.max <= 0.2) << deg;
    const double span = std::max(-j.actuator.min, j.actuator.max);  // the stroke this jump needs
    if (span < best_span) best_span = span, best_deg = deg, best = j.actuator;
  }
  EXPECT_NEAR(best_deg, 61.5, 0.25);
  EXPECT_NEAR(best_span, 0.34, 0.005);
  EXPECT_NEAR(best.min, -0.32, 0.005);
  EXPECT_NEAR(best.max, 0.34, 0.005);
}

}  // namespace
}  // namespace slipstep::app
