// Apex-to-apex maps: symmetry, the variable take-off maps against each other, every
// infeasibility status (and never a NaN), the touch-down window against eq (9), and the
// foothold inverse map.
#include <cmath>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include <slipstep/dynamics/apex_map.hpp>

#include "test_support.hpp"

namespace slipstep::dynamics {
namespace {

using test::allFinite;
using test::kPi;
using test::makeParams;

TEST(SymmetricJump, PreservesApexHeightAndSpeedAndMirrorsTheStance) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int ok = 0;
  for (int i = 0; i < 3000 && ok < 500; ++i) {
    const SlipParams p = makeParams(50 + 500 * U(rng), 0.5, 0.5);
    const double a = 0.9 + 0.6 * U(rng), h = 0.3 * (U(rng) - 0.5);
    const ApexState apex{10 * U(rng), h + std::sin(a) + 0.6 * U(rng), 0.5 + 4 * U(rng)};
    const Jump j = symmetricJump(p, apex, a, h);
    ASSERT_TRUE(allFinite(j));
    if (!j.ok()) continue;
    ++ok;
    EXPECT_NEAR(j.next_apex.y, apex.y, 1e-12);
    EXPECT_NEAR(j.next_apex.vx, apex.vx, 1e-12);
    // The closed-form leg length and velocity at pi - alpha_td mirror touch-down (these
    // come from l(alpha) and the velocity formulas, not from the mirror construction).
    EXPECT_NEAR(j.l_to, p.l0(), 1e-12);
    EXPECT_NEAR(j.takeoff.vy, -j.touchdown.state.vy, 1e-12);
    EXPECT_NEAR(j.t_ascent, j.t_descent, 1e-12);
    EXPECT_NEAR(j.t_stance, j.stance->timeTo(kPi - a), 1e-12);
  }
  EXPECT_GT(ok, 400);
}

TEST(VariableJump, TakeOffAtTheMirrorAngleIsTheSymmetricJump) {
  const SlipParams p = makeParams(100, 0.5, 0.5);
  const ApexState apex{0.0, 1.3, 2.0};
  const Jump s = symmetricJump(p, apex, 1.3, 0.0);
  const Jump v = jumpWithAlphaTo(p, apex, 1.3, 0.0, kPi - 1.3);
  ASSERT_TRUE(s.ok() && v.ok());
  // Same jump by two routes (mirror identities vs trigonometry at alpha_to): rounding only.
  EXPECT_NEAR(s.next_apex.x, v.next_apex.x, 1e-13);
  EXPECT_NEAR(s.next_apex.y, v.next_apex.y, 1e-13);
  EXPECT_NEAR(s.t_stance, v.t_stance, 1e-14);
  EXPECT_NEAR(s.actuator.max, v.actuator.max, 1e-13);
}

// A step that leaves at a take-off bound, re-solved from its stored alpha_to (as a plan file is
// read back), is not refused for rounding: step 22 of the biped's held-out campaign run
// garofalo5/steps-ponds/0.02/1004 (a symmetric step, l_to = l0 = the 1 m bound), whose eq (5)
// at alpha_to gives one ulp over 1 m; a take-off a micrometre past the bound is still refused.
TEST(VariableJump, TakeOffAtABoundReSolvedFromItsAngleIsNotRefusedForRounding) {
  SlipSpec spec;
  spec.mass = 80.0;
  spec.k_over_m = 196.2;
  spec.l_k0 = 0.5;
  spec.l_act0 = 0.5;
  spec.l_to = Bounds{0.98, 1.0};
  const SlipParams p(spec);
  const ApexState apex{13.62, 1.1000000000000003, 0.9999999999999982};
  const double alpha_td = 1.466889772938753, alpha_to = 1.6747028806510402, h = -0.030225620733992528;
  const Jump j = jumpWithAlphaTo(p, apex, alpha_td, h, alpha_to);
  ASSERT_TRUE(j.ok()) << j.reason;
  EXPECT_GT(j.l_to, 1.0);  // the premise: eq (5) lands past the bound by rounding
  EXPECT_LT(j.l_to - 1.0, 1e-14);
  // A real excess: the bound a micrometre lower refuses the same step.
  spec.l_to = Bounds{0.98, 1.0 - 1e-6};
  const Jump k = jumpWithAlphaTo(SlipParams(spec), apex, alpha_td, h, alpha_to);
  EXPECT_EQ(k.status, JumpStatus::l_to_out_of_bounds);
}

TEST(VariableJump, LegLengthMapInvertsTheAngleMap) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int ok = 0;
  for (int i = 0; i < 4000 && ok < 300; ++i) {
    const SlipParams p = makeParams(80 + 400 * U(rng), 0.5, 0.5);
    const double a = 1.0 + 0.5 * U(rng);
    const ApexState apex{0.0, std::sin(a) + 0.05 + 0.5 * U(rng), 1 + 3 * U(rng)};
    const double a_to = std::max(kPi / 2, kPi - a + 0.3 * (U(rng) - 0.5));
    const Jump by_angle = jumpWithAlphaTo(p, apex, a, 0.0, a_to);
    if (!by_angle.ok()) continue;
    const Jump by_length = jumpWithLegLengthTo(p, apex, a, 0.0, by_angle.l_to);
    ASSERT_TRUE(allFinite(by_length));
    ASSERT_TRUE(by_length.ok()) << by_length.reason;
    ++ok;
    EXPECT_NEAR(by_length.l_to, by_angle.l_to, 1e-10);
    // The leg-length map takes the earliest crossing; where that is the same angle, the
    // whole jump matches.
    EXPECT_LE(by_length.alpha_to, by_angle.alpha_to + 1e-9);
    if (std::fabs(by_length.alpha_to - by_angle.alpha_to) < 1e-6) {
      EXPECT_NEAR(by_length.next_apex.x, by_angle.next_apex.x, 1e-8);
      EXPECT_NEAR(by_length.next_apex.y, by_angle.next_apex.y, 1e-8);
    }
  }
  EXPECT_GT(ok, 250);
}

TEST(VariableJump, LongerTakeOffLegAddsEnergy) {
  // With the spring unloaded at take-off, releasing later at a longer leg adds energy
  // (Piovan Fig 5): the next apex is higher and the jump still lands on its feet.
  const SlipParams p = makeParams(500, 0.5, 0.5);
  const ApexState apex{0.0, 1.4, 2.0};
  double prev_energy = -1.0;
  for (double l_to : {0.95, 1.0, 1.05, 1.1, 1.15}) {
    const Jump j = jumpWithLegLengthTo(p, apex, 80.0 * kPi / 180.0, 0.0, l_to);
    ASSERT_TRUE(j.ok()) << l_to << ": " << j.reason;
    const double e = 9.81 * j.next_apex.y + 0.5 * j.next_apex.vx * j.next_apex.vx;
    EXPECT_GT(e, prev_energy);
    prev_energy = e;
  }
}

TEST(Infeasible, EveryStatusIsReachableAndNothingIsNaN) {
  std::map<JumpStatus, int> seen;
  const double nan = std::nan("");
  auto record = [&](const Jump& j) {
    EXPECT_TRUE(allFinite(j)) << toString(j.status);
    ++seen[j.status];
  };
  SlipSpec bounded;
  bounded.actuator = {-0.05, 0.05};
  bounded.l_to = {0.9, 1.1};
  bounded.alpha_td = {1.0, 1.45};
  bounded.t_stance = {0.12, 0.4};
  const SlipParams plain = makeParams(100, 0.5, 0.5), tight(bounded);
  // A grid over apex states, angles and take-off choices, on both parameter sets.
  for (const SlipParams* p : {&plain, &tight})
    for (double y : {0.5, 0.9, 1.0, 1.2, 2.0, 6.0})
      for (double vx : {0.05, 0.3, 1.0, 3.0, 8.0})
        for (double a : {0.2, 0.9, 1.2, 1.45, 1.56}) {
          record(symmetricJump(*p, {0, y, vx}, a, 0.0));
          for (double a_to : {1.0, 1.7, 2.4, 3.1}) record(jumpWithAlphaTo(*p, {0, y, vx}, a, 0.0, a_to));
          for (double l_to : {0.5, 1.0, 1.1, 3.0}) record(jumpWithLegLengthTo(*p, {0, y, vx}, a, 0.0, l_to));
        }
  // Direct constructions.
  record(symmetricJump(plain, {0, nan, 2}, 1.2, 0));
  record(symmetricJump(plain, {0, 1.2, 0.0}, 1.2, 0));
  record(symmetricJump(plain, {0, 1.2, 2}, nan, 0));
  record(symmetricJump(plain, {0, 1.2, 2}, 0.0, 0));
  record(symmetricJump(plain, {0, 1.2, 2}, kPi / 2, 0));
  record(jumpWithAlphaTo(plain, {0, 1.2, 2}, 1.2, 0, nan));
  record(jumpWithLegLengthTo(plain, {0, 1.2, 2}, 1.2, 0, -1.0));
  // A = 0 exactly: choose the touch-down vertical speed with 2 ldot w + g cos(a) = 0.
  {
    const double a = 1.2, vx = 2.0, s = std::sin(a), c = std::cos(a), g = 9.81;
    // (-vx c + vy s)(vx s + vy c) * 2 + g c = 0 -> s c vy^2 + vx (s^2 - c^2) vy + (g c/2 - vx^2 s c) = 0
    const double qa = s * c, qb = vx * (s * s - c * c), qc = 0.5 * g * c - vx * vx * s * c;
    const double vy = (-qb - std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    ASSERT_LT(vy, 0.0);
    const Jump j = symmetricJump(plain, {0, s + vy * vy / (2 * g), vx}, a, 0.0);
    EXPECT_EQ(j.status, JumpStatus::degenerate) << toString(j.status);
    record(j);
  }
  for (int i = 0; i < static_cast<int>(JumpStatus::numerical_failure); ++i) {
    const auto st = static_cast<JumpStatus>(i);
    EXPECT_GT(seen[st], 0) << "status never produced: " << toString(st);
  }
}

TEST(NearVertical, TouchDownCloseToPiOver2KeepsTheSymmetricInvariants) {
  // A ~ 1/cos(alpha_td) there and c1 = w_td - A sin(alpha_td) cancels; the maps avoid c1.
  const SlipParams p = makeParams(100, 0.5, 0.5);
  const ApexState apex{0, 1.8, 0.1};
  for (double eps : {1e-4, 1e-6, 1e-8, 1e-9, 1e-10, 1e-12}) {
    const Jump j = symmetricJump(p, apex, kPi / 2 - eps, 0.0);
    ASSERT_TRUE(allFinite(j)) << eps;
    if (!j.ok()) continue;
    EXPECT_NEAR(j.next_apex.vx, apex.vx, 1e-12) << eps;
    EXPECT_NEAR(j.next_apex.y, apex.y, 1e-12) << eps;
    EXPECT_NEAR(j.l_to, p.l0(), 1e-12) << eps;
  }
  for (double eps : {1e-6, 1e-8, 1e-10}) {
    const Jump j = jumpWithLegLengthTo(p, apex, kPi / 2 - eps, 0.0, 1.05);
    ASSERT_TRUE(allFinite(j));
    if (j.ok()) EXPECT_NEAR(j.l_to, 1.05, 1e-9) << eps;
  }
}

TEST(Overflow, ExtremeButFiniteInputsNeverPassWithNonFiniteNumbers) {
  const SlipParams p = makeParams(100, 0.5, 0.5);
  const double big = 1e300, tiny = 1e-300;
  const ApexState apexes[] = {{0, big, big}, {0, 1.2, tiny}, {big, 1.2, 2}, {0, 1.2, big}, {-big, big, 1}};
  for (const ApexState& a : apexes)
    for (double alpha : {tiny, 0.5, 1.2, 1.5, kPi / 2 - 1e-15})
      for (double h : {0.0, -big, 1e-300}) {
        for (const Jump& j : {symmetricJump(p, a, alpha, h), jumpWithAlphaTo(p, a, alpha, h, 2.0),
                              jumpWithLegLengthTo(p, a, alpha, h, 1.05)}) {
          EXPECT_TRUE(allFinite(j)) << toString(j.status);
        }
        (void)touchdownWindow(p, a, h);  // must terminate
      }
}

TEST(Infeasible, ReasonsNameTheNumbers) {
  const SlipParams p = makeParams(100, 0.5, 0.5);
  const Jump low = symmetricJump(p, {0, 0.5, 2}, 1.2, 0.0);
  EXPECT_EQ(low.status, JumpStatus::apex_too_low);
  EXPECT_NE(low.reason.find("0.932039"), std::string::npos) << low.reason;  // l0 sin(1.2)
}

TEST(TouchdownWindow, IntervalsAreFeasibleInsideAndMatchEq9) {
  const SlipParams p = makeParams(100, 0.5, 0.5);
  for (const ApexState apex : {ApexState{0, 1.3, 2.0}, ApexState{0, 1.1, 3.0},
                               ApexState{0, 1.6, 1.0}, ApexState{0, 2.5, 2.3}}) {
    for (double h : {-0.1, 0.0, 0.15}) {
      const TouchdownWindow w = touchdownWindow(p, apex, h);
      ASSERT_FALSE(w.empty()) << apex.y << " " << h;
      for (const Range& r : w.intervals) {
        ASSERT_LE(r.min, r.max);
        EXPECT_TRUE(symmetricJump(p, apex, 0.5 * (r.min + r.max), h).ok());
        EXPECT_TRUE(symmetricJump(p, apex, r.min + 1e-10, h).ok());
        EXPECT_TRUE(symmetricJump(p, apex, r.max - 1e-10, h).ok());
        if (r.min > 1e-6) {
          EXPECT_FALSE(symmetricJump(p, apex, r.min - 1e-8, h).ok());
        }
        if (r.max < kPi / 2 - 1e-6) {
          EXPECT_FALSE(symmetricJump(p, apex, r.max + 1e-8, h).ok());
        }
      }
      // Eq (9), evaluated here from its printed form.
      auto eq9 = [&](double a) {
        return apex.vx * std::sqrt(2.0 / 9.81 * (apex.y - h - 1.0 * std::sin(a))) + std::cos(a);
      };
      EXPECT_NEAR(w.m, eq9(w.alpha_max), 1e-12);
      EXPECT_NEAR(w.M, eq9(w.alpha_min), 1e-12);
      EXPECT_LT(w.m, w.M);
      // Every jump in the window lands within [m, M] of the apex.
      const Jump mid = symmetricJump(p, apex, 0.5 * (w.alpha_min + w.alpha_max), h);
      if (mid.ok()) {
        const double d = mid.touchdown.foothold.x - apex.x;
        EXPECT_GE(d, w.m);
        EXPECT_LE(d, w.M);
      }
    }
  }
}

TEST(TouchdownWindow, RespectsTheParamsBoundsAndAnUnreachableApex) {
  SlipSpec s;
  s.alpha_td = {1.1, 1.3};
  const SlipParams p(s);
  const TouchdownWindow w = touchdownWindow(p, {0, 1.3, 2.0}, 0.0);
  ASSERT_FALSE(w.empty());
  EXPECT_GE(w.alpha_min, 1.1);
  EXPECT_LE(w.alpha_max, 1.3);
  EXPECT_TRUE(touchdownWindow(p, {0, 0.4, 2.0}, 0.0).empty());  // apex below the leg
}

TEST(FootholdInverse, RecoversTheTouchDownAngle) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const SlipParams p = makeParams(100, 0.5, 0.5);
  for (int i = 0; i < 500; ++i) {
    const double a = 0.2 + 1.3 * U(rng), h = 0.2 * (U(rng) - 0.5);
    const ApexState apex{5 * U(rng), h + std::sin(a) + 0.01 + U(rng), 0.3 + 5 * U(rng)};
    TouchDown td;
    ASSERT_EQ(touchDown(p, apex, a, h, td), JumpStatus::ok);
    const auto back = alphaTdForFoothold(p, apex, h, td.foothold.x);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(*back, a, 1e-10);
  }
  // Out of reach: farther than any angle allows, or behind the apex.
  EXPECT_FALSE(alphaTdForFoothold(p, {0, 1.2, 2.0}, 0.0, 50.0).has_value());
  EXPECT_FALSE(alphaTdForFoothold(p, {0, 1.2, 2.0}, 0.0, -5.0).has_value());
  EXPECT_FALSE(alphaTdForFoothold(p, {0, 1.2, 2.0}, 2.0, 1.0).has_value());
  // Apex less than l0 above the ground: the largest angle has zero drop; rounding there must
  // not produce a false solution (found by review). Every answer must really land there.
  std::mt19937_64 rng2(24);
  int answered = 0;
  for (int i = 0; i < 20000; ++i) {
    const ApexState apex{0, 0.2 + 0.79 * U(rng2), 0.2 + 3 * U(rng2)};
    const double target = -0.5 + 2.0 * U(rng2);
    const auto a = alphaTdForFoothold(p, apex, 0.0, target);
    if (!a) continue;
    ++answered;
    ASSERT_GT(*a, 0.0);
    ASSERT_LT(*a, kPi / 2);
    EXPECT_NEAR(apexToFootholdDistance(p, apex, *a, 0.0), target, 1e-9);
  }
  EXPECT_GT(answered, 1000);
}

}  // namespace
}  // namespace slipstep::dynamics
