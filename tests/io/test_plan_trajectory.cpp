// A plan's SLIP motion (io::planTrajectory, `slipstep plan --trajectory`): it starts at the
// first apex and ends at the last next apex, passes through every touch-down and take-off state
// of the closed form, never jumps between samples, and its velocity is its position's
// derivative: central differences of the sampled CoM converge to the reported velocity at
// second order (the error falls about fourfold when the step halves), inside every phase. The
// stance part is evaluated through the closed form's time law (alpha(t)), a different path from
// the touch-down and take-off states the planner computed.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/planner/planner.hpp>

namespace slipstep::io {
namespace {

std::vector<dynamics::Jump> fig6Plan(double& g) {
  const planner::PlanRequest r = readPlanRequest(readRequestFile(std::string(SLIPSTEP_DATA_DIR) + "/requests/piovan_fig6.json"),
                                                 std::string(SLIPSTEP_DATA_DIR) + "/requests");
  g = r.slip.g;
  const planner::Plan p = planner::plan(r);
  EXPECT_EQ(p.status, planner::PlanStatus::reached);
  return p.steps;
}

// The largest |central difference of the position - reported velocity| inside phases.
double derivativeError(const std::vector<SlipSample>& s) {
  double worst = 0.0;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    if (std::string(s[k - 1].phase) != s[k].phase || std::string(s[k + 1].phase) != s[k].phase) continue;
    if (s[k - 1].step != s[k].step || s[k + 1].step != s[k].step) continue;
    // Evenly spaced only (the closing apex sample is nearer): an uneven difference is first order.
    if (std::abs((s[k + 1].t - s[k].t) - (s[k].t - s[k - 1].t)) > 1e-9) continue;
    const double h = s[k + 1].t - s[k - 1].t;
    worst = std::max({worst, std::abs((s[k + 1].x - s[k - 1].x) / h - s[k].vx),
                      std::abs((s[k + 1].y - s[k - 1].y) / h - s[k].vy)});
  }
  return worst;
}

TEST(PlanTrajectory, RunsFromApexToApexThroughEveryTouchDownAndTakeOff) {
  double g = 0.0;
  const std::vector<dynamics::Jump> steps = fig6Plan(g);
  ASSERT_GE(steps.size(), 10u);
  const double dt = 1e-3;
  const std::vector<SlipSample> s = planTrajectory(steps, g, dt);
  EXPECT_DOUBLE_EQ(s.front().x, steps.front().apex.x);
  EXPECT_DOUBLE_EQ(s.front().y, steps.front().apex.y);
  EXPECT_NEAR(s.back().x, steps.back().next_apex.x, 1e-9);
  EXPECT_NEAR(s.back().y, steps.back().next_apex.y, 1e-9);
  EXPECT_NEAR(s.back().vy, 0.0, 1e-9);
  double t_total = 0.0;
  for (const dynamics::Jump& j : steps) t_total += j.t_descent + j.t_stance + j.t_ascent;
  EXPECT_NEAR(s.back().t, t_total, 1e-9);
  // No jump between samples: each moves at most its speed times the step (plus curvature).
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double moved = std::hypot(s[k].x - s[k - 1].x, s[k].y - s[k - 1].y);
    const double speed = std::max(std::hypot(s[k].vx, s[k].vy), std::hypot(s[k - 1].vx, s[k - 1].vy));
    EXPECT_LE(moved, speed * (s[k].t - s[k - 1].t) * 1.05 + 1e-6) << "t = " << s[k].t;
  }
  // The samples next to each touch-down and take-off are those states, within a step's travel.
  double t0 = 0.0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const dynamics::Jump& j = steps[i];
    const double t_td = t0 + j.t_descent, t_to = t_td + j.t_stance;
    for (const SlipSample& x : s) {
      if (x.step != static_cast<int>(i)) continue;
      if (std::abs(x.t - t_td) <= 0.5 * dt) {
        EXPECT_NEAR(x.x, j.touchdown.state.x, 0.01) << i;
        EXPECT_NEAR(x.y, j.touchdown.state.y, 0.01) << i;
      }
      if (std::abs(x.t - t_to) <= 0.5 * dt) {
        EXPECT_NEAR(x.x, j.takeoff.x, 0.01) << i;
        EXPECT_NEAR(x.y, j.takeoff.y, 0.01) << i;
      }
      if (std::string(x.phase) == "stance") {
        EXPECT_GE(x.t, t_td - 1e-12);
        EXPECT_LE(x.t, t_to + 1e-12);
        EXPECT_DOUBLE_EQ(x.foot_x, j.touchdown.foothold.x);
        EXPECT_NEAR(std::hypot(x.x - x.foot_x, x.y - x.foot_y), x.leg_length, 1e-12);
        EXPECT_TRUE(std::isfinite(x.actuator));
      } else {
        EXPECT_TRUE(std::isnan(x.actuator));
      }
    }
    t0 = t_to + j.t_ascent;
  }
  // The stance's end, evaluated by the time law, is the closed form's take-off state.
  for (const dynamics::Jump& j : steps) {
    const double alpha = j.stance->alphaAt(j.t_stance);
    EXPECT_NEAR(alpha, j.alpha_to, 1e-9);
    const dynamics::PolarState p = j.stance->stateAt(alpha);
    EXPECT_NEAR(j.touchdown.foothold.x - p.l * std::cos(alpha), j.takeoff.x, 1e-9);
    EXPECT_NEAR(j.touchdown.foothold.y + p.l * std::sin(alpha), j.takeoff.y, 1e-9);
  }
}

TEST(PlanTrajectory, ItsVelocityIsItsPositionsDerivativeAtSecondOrder) {
  double g = 0.0;
  const std::vector<dynamics::Jump> steps = fig6Plan(g);
  // Central differences err by h^2/6 times the jerk: halving h divides the error by 4, whatever
  // the jerk is; a velocity that were not the position's derivative would not converge to it.
  const double e1 = derivativeError(planTrajectory(steps, g, 2e-3));
  const double e2 = derivativeError(planTrajectory(steps, g, 1e-3));
  const double e3 = derivativeError(planTrajectory(steps, g, 5e-4));
  for (const double ratio : {e1 / e2, e2 / e3}) {
    EXPECT_GT(ratio, 3.0) << e1 << " " << e2 << " " << e3;
    EXPECT_LT(ratio, 5.0) << e1 << " " << e2 << " " << e3;
  }
}

TEST(PlanTrajectory, CsvAndJsonHoldTheSameNumbers) {
  double g = 0.0;
  const std::vector<SlipSample> s = planTrajectory(fig6Plan(g), g, 0.05);
  const Json j = planTrajectoryToJson(s, 0.05);
  EXPECT_EQ(j["format"], "slipstep.plan_trajectory/1");
  ASSERT_EQ(j["rows"].size(), s.size());
  std::istringstream csv(planTrajectoryToCsv(s));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,step,phase,com.x,com.y,com.vx,com.vy,leg.length,leg.angle,foot.x,foot.y,actuator");
  for (std::size_t r = 0; std::getline(csv, line); ++r) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 12u);
    EXPECT_EQ(cells[2], j["rows"][r][2].get<std::string>());
    for (std::size_t c = 3; c < 12; ++c) {
      if (cells[c] == "nan") EXPECT_TRUE(j["rows"][r][c].is_null());
      else EXPECT_EQ(std::stod(cells[c]), j["rows"][r][c].get<double>());
    }
  }
  EXPECT_TRUE(planTrajectory({}, 9.81, 0.01).empty());
}

}  // namespace
}  // namespace slipstep::io
