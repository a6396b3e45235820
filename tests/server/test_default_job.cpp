// The README's first command plans the paper's Fig 6 scenario into out/ (scripts/run-default.sh).
// This reads that plan back as `slipstep execute` would (every step re-evaluated by the apex map),
// hands it to the independent validator (numerical re-simulation, geometry written in the test)
// and checks each step against the physical default bounds of docs/INTERFACE.md, computed here
// from their definitions, not by the library's physicalDefault (issue 14).

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/terrain/terrain_json.hpp>

#include "execution_codec.hpp"
#include "json_codec.hpp"
#include "planner/plan_validator.hpp"

namespace slipstep::server {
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
  const terrain::Terrain t = terrain::loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/piovan_fig6.json");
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
}  // namespace slipstep::server
