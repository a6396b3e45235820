// Step-to-step correction with the closed form: after a 5% speed error at an apex, the
// corrected touch-down angle lands on the planned foothold and the corrected take-off length
// reaches the planned next apex, where the planned choices miss both.
#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/execution/execution.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;

namespace {
SlipParams templateParams() {
  SlipSpec s;  // the 3-link's template: m = 0.9 kg, k = 1000 N/m, l0 = 0.164 m
  s.mass = 0.9;
  s.k_over_m = 1000.0 / 0.9;
  s.l_k0 = 0.082;
  s.l_act0 = 0.082;
  return SlipParams(s);
}
}  // namespace

TEST(Correction, ReducesFootholdAndApexErrorsAfterASpeedError) {
  const SlipParams p = templateParams();
  const ApexState apex{0.0, 0.17, 0.35};
  const double alpha_td = 80.0 * std::numbers::pi / 180.0;
  const Jump planned = symmetricJump(p, apex, alpha_td, 0.0);
  ASSERT_TRUE(planned.ok()) << planned.reason;

  const FlightState actual{apex.x, apex.y, 1.05 * apex.vx, 0.0};  // 5% fast at the apex
  StepCorrection c;
  const double a = correctTouchdown(p, actual, planned, c);
  ASSERT_TRUE(c.touchdown_corrected);
  const double err_unc = std::abs(c.foothold_uncorrected - c.foothold_planned);
  const double err_cor = std::abs(c.foothold_predicted - c.foothold_planned);
  EXPECT_GT(err_unc, 5e-4);  // 0.7 mm on a 0.164 m leg
  EXPECT_LT(err_cor, 1e-9);

  // The touch-down that actually happens with the applied angle (closed-form descent).
  TouchDown td;
  ASSERT_EQ(touchDown(p, c.actual_apex, a, 0.0, td), JumpStatus::ok);
  // A symmetric take-off keeps the apex height but also the 5% excess speed: aim at the speed.
  ASSERT_TRUE(correctTakeoff(p, td.state, td.foothold, planned, TakeoffGoal::apex_speed, c));
  ASSERT_TRUE(c.takeoff_corrected);
  const double v_unc = std::abs(c.next_apex_uncorrected.vx - planned.next_apex.vx);
  const double v_cor = std::abs(c.next_apex_predicted.vx - planned.next_apex.vx);
  EXPECT_GT(v_unc, 0.04 * apex.vx);
  EXPECT_LT(v_cor, 1e-9);
  EXPECT_LT(c.l_to_applied, c.l_to_planned);  // energy removed: the leg leaves shorter
  // The re-solved jump is the stance reference to execute: it starts at the actual touch-down.
  ASSERT_TRUE(c.jump.stance.has_value());
  EXPECT_NEAR(c.jump.touchdown.state.vx, td.state.vx, 1e-9);
  EXPECT_NEAR(c.jump.touchdown.state.vy, td.state.vy, 1e-9);

  // Height goal after a height error: the apex 2% low.
  const FlightState low{apex.x, 0.98 * apex.y, apex.vx, 0.0};
  StepCorrection ch;
  const double ah = correctTouchdown(p, low, planned, ch);
  EXPECT_LT(std::abs(ch.foothold_predicted - ch.foothold_planned), 1e-9);
  TouchDown tdh;
  ASSERT_EQ(touchDown(p, ch.actual_apex, ah, 0.0, tdh), JumpStatus::ok);
  ASSERT_TRUE(correctTakeoff(p, tdh.state, tdh.foothold, planned, TakeoffGoal::apex_height, ch));
  EXPECT_TRUE(ch.takeoff_corrected);
  EXPECT_GT(std::abs(ch.next_apex_uncorrected.y - planned.next_apex.y), 1e-3);
  EXPECT_LT(std::abs(ch.next_apex_predicted.y - planned.next_apex.y), 1e-9);
}

// The balanced take-off after a touch-down 1-5 % fast: along its one knob (alpha_to) the next
// apex's height and speed both grow, so with the apex floor the best take-off is the one that
// reaches the planned height exactly (the least speed the floor allows). Checked against a
// brute-force scan of the same cost over 20001 angles, and the floor held to 1e-7 m, over 17
// speed errors and three apex heights (the 64-point scan's own step is worth about 1 cm of apex
// here: a search that fell back to its scan point when its last bracket's midpoint fell below
// the floor missed the floor by that much, in about half of these cases).
TEST(Correction, BalancedTakeoffFindsTheFloorWhenHeightAndSpeedGrowTogether) {
  const SlipParams p = templateParams();
  const double alpha_td = 84.0 * std::numbers::pi / 180.0, reach = 0.2;
  int cases = 0;
  for (double y0 : {0.18, 0.20, 0.22}) {
    const ApexState apex{0.0, y0, 0.33};
    const Jump planned = symmetricJump(p, apex, alpha_td, 0.0);
    ASSERT_TRUE(planned.ok()) << planned.reason;
    const double h_tol = 0.03 * planned.next_apex.y, v_tol = 0.03 * planned.next_apex.vx;
    for (int k = 0; k <= 16; ++k) {
      const ApexState fast{apex.x, apex.y, (1.01 + 0.0025 * k) * apex.vx};
      TouchDown td;
      ASSERT_EQ(touchDown(p, fast, alpha_td, 0.0, td), JumpStatus::ok);
      StepCorrection c;
      ASSERT_TRUE(balancedTakeoff(p, td.state, td.foothold, planned, h_tol, v_tol, reach, c));
      auto cost = [&](double a_to) {
        const Jump j = jumpWithAlphaTo(p, fast, alpha_td, 0.0, a_to);
        if (!j.ok() || j.next_apex.y < planned.next_apex.y - 1e-9) return std::numeric_limits<double>::infinity();
        const double dy = (j.next_apex.y - planned.next_apex.y) / h_tol, dv = (j.next_apex.vx - planned.next_apex.vx) / v_tol;
        return dy * dy + dv * dv;
      };
      double brute = std::numeric_limits<double>::infinity();
      const double lo = std::max(0.5 * std::numbers::pi + 1e-6, planned.alpha_to - reach), hi = planned.alpha_to + reach;
      for (int n = 0; n <= 20000; ++n) brute = std::min(brute, cost(lo + (hi - lo) * n / 20000));
      ASSERT_TRUE(std::isfinite(brute));
      const double dy = (c.next_apex_predicted.y - planned.next_apex.y) / h_tol;
      const double dv = (c.next_apex_predicted.vx - planned.next_apex.vx) / v_tol;
      EXPECT_LE(dy * dy + dv * dv, brute + 1e-6) << "apex " << y0 << ", speed case " << k;
      EXPECT_NEAR(c.next_apex_predicted.y, planned.next_apex.y, 1e-7) << "apex " << y0 << ", speed case " << k;
      EXPECT_GT(c.next_apex_predicted.vx, planned.next_apex.vx);  // the speed excess the floor leaves
      ++cases;
    }
  }
  EXPECT_EQ(cases, 51);
}
