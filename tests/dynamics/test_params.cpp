// SlipParams validation: every bad field is refused with its name and the rule.
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/dynamics/status.hpp>

namespace slipstep::dynamics {
namespace {

std::string errorOf(const SlipSpec& s) {
  try {
    SlipParams p(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SlipParams, DefaultsAreTheContractExample) {
  const SlipParams p;
  EXPECT_DOUBLE_EQ(p.g(), 9.81);
  EXPECT_DOUBLE_EQ(p.l0(), 1.0);
  EXPECT_DOUBLE_EQ(p.kOverM(), 100.0);
  EXPECT_FALSE(p.actuatorBounds().isBounded());
}

TEST(SlipParams, RefusesEachBadFieldByName) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  struct Case { void (*mutate)(SlipSpec&); const char* expect; };
  const Case cases[] = {
      {[](SlipSpec& s) { s.g = 0; }, "slip.g: must be > 0"},
      {[](SlipSpec& s) { s.mass = -1; }, "slip.mass: must be > 0"},
      {[](SlipSpec& s) { s.k_over_m = std::nan(""); }, "slip.k_over_m: must be a finite number"},
      {[](SlipSpec& s) { s.l_k0 = 0; }, "slip.l_k0: must be > 0"},
      {[](SlipSpec& s) { s.l_act0 = -0.1; }, "slip.l_act0: must be in [0, 100] m"},
      {[](SlipSpec& s) { s.actuator = {0.2, -0.2}; }, "slip.actuator: min must be <= max"},
      {[](SlipSpec& s) { s.l_to = {-1.0, -0.5}; }, "slip.l_to.max: must be > 0"},
      {[](SlipSpec& s) { s.alpha_td = {1.6, 2.0}; }, "slip.alpha_td: must overlap (0, pi/2)"},
      {[](SlipSpec& s) { s.g = 1e-300; }, "slip.g: must be in [0.1, 100] m/s^2"},
      {[](SlipSpec& s) { s.k_over_m = 1e7; }, "slip.k_over_m: must be in [0.1, 1e6] 1/s^2"},
      {[](SlipSpec& s) { s.t_stance = {-1.0, -0.5}; }, "slip.t_stance.max: must be > 0 s"},
  };
  for (const Case& c : cases) {
    SlipSpec s;
    c.mutate(s);
    EXPECT_NE(errorOf(s).find(c.expect), std::string::npos) << errorOf(s);
  }
  SlipSpec s;
  s.actuator.min = inf;
  EXPECT_NE(errorOf(s).find("slip.actuator.min"), std::string::npos);
  s = SlipSpec{};
  s.l_to.max = nan;
  EXPECT_NE(errorOf(s).find("slip.l_to"), std::string::npos);
}

TEST(JumpStatus, EveryStatusHasADistinctName) {
  std::set<std::string_view> names;
  for (int i = 0; i <= static_cast<int>(JumpStatus::numerical_failure); ++i)
    names.insert(toString(static_cast<JumpStatus>(i)));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(JumpStatus::numerical_failure) + 1);
  EXPECT_EQ(names.count("unknown"), 0u);
}

}  // namespace
}  // namespace slipstep::dynamics
