// The closed form against numerical integration of the actuated equations (1)-(2), with
// the eq (3) actuator fed back as a function of the measured leg angle.
#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/slip_integrator.hpp>

#include "test_support.hpp"

namespace slipstep::dynamics {
namespace {

using test::kPi;
using test::nearRel;

// The numerical twin of a closed-form jump: same apex, touch-down angle and take-off
// angle; the actuator displacement is the closed form's eq (3) at the measured angle.
NumericalJump twin(const SlipParams& p, const Jump& j, double h) {
  const ActiveStance st = *j.stance;
  IntegratorOptions opt;
  opt.abs_tol = opt.rel_tol = 1e-13;
  return integrateJump(p, j.apex, j.alpha_td, h,
                       [st](const StanceSample& s) { return st.actuator(s.alpha); },
                       {StanceEnd::Kind::angle, j.alpha_to}, opt);
}

void expectAgree(const Jump& j, const NumericalJump& n, double rel, double t_tol) {
  ASSERT_EQ(n.status, IntegrationStatus::ok) << n.reason;
  EXPECT_TRUE(nearRel(n.touchdown.x, j.touchdown.state.x, rel));
  EXPECT_TRUE(nearRel(n.touchdown.vy, j.touchdown.state.vy, rel));
  EXPECT_TRUE(nearRel(n.takeoff.x, j.takeoff.x, rel));
  EXPECT_TRUE(nearRel(n.takeoff.y, j.takeoff.y, rel));
  EXPECT_TRUE(nearRel(n.takeoff.vx, j.takeoff.vx, rel));
  EXPECT_TRUE(nearRel(n.takeoff.vy, j.takeoff.vy, rel));
  EXPECT_TRUE(nearRel(n.l_to, j.l_to, rel));
  EXPECT_TRUE(nearRel(n.next_apex.x, j.next_apex.x, rel));
  EXPECT_TRUE(nearRel(n.next_apex.y, j.next_apex.y, rel));
  EXPECT_TRUE(nearRel(n.next_apex.vx, j.next_apex.vx, rel));
  EXPECT_NEAR(n.t_stance, j.t_stance, t_tol);
  EXPECT_NEAR(n.t_descent, j.t_descent, t_tol);
  EXPECT_NEAR(n.t_ascent, j.t_ascent, t_tol);
}

TEST(Oracle, ClosedFormMatchesIntegrationOnRandomTouchDowns) {
  // 1000 random feasible touch-downs, half symmetric and half variable take-off. Imaginary
  // c4 is rare among ordinary jumps (about 1%, mostly low, slow apexes), so every fourth
  // case is drawn from that corner and must be imaginary: both branches are well covered.
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int n = 0, real = 0, imag = 0, sym = 0, var = 0, tried = 0;
  double worst_rel = 0.0, worst_t = 0.0;
  while (n < 1000) {
    ++tried;
    ASSERT_LT(tried, 2000000);
    const bool want_imag = (n % 4) == 0;
    const SlipParams p = test::makeParams(50 + 550 * U(rng), 0.5, 0.3 + 0.4 * U(rng));
    const double a_td = 0.8 + 0.7 * U(rng), h = 0.4 * (U(rng) - 0.5);
    const double drop = want_imag ? 0.001 + 0.2 * U(rng) : 0.01 + 0.8 * U(rng);
    const double vx = want_imag ? 0.8 + 2.2 * U(rng) : 0.5 + 4.5 * U(rng);
    const ApexState apex{3 * U(rng), h + p.l0() * std::sin(a_td) + drop, vx};
    const bool variable = (n % 2) == 1;
    const double a_to = variable ? std::max(kPi / 2, kPi - a_td + 0.3 * (U(rng) - 0.5)) : kPi - a_td;
    const Jump j = jumpWithAlphaTo(p, apex, a_td, h, a_to);
    // Long, slow stances make the fed-back actuator law unstable in integration (NOTES.md);
    // they are checked against the enforced law in LongStancesAgreeWithTheEnforcedLaw.
    if (!j.ok() || j.t_stance > 1.0) continue;
    if (want_imag != (j.stance->c4Squared() < 0)) continue;
    ++n;
    (want_imag ? imag : real)++;
    (variable ? var : sym)++;
    SCOPED_TRACE(testing::Message() << "case " << n << " k/m " << p.kOverM() << " apex "
                                    << apex.y << "," << apex.vx << " a_td " << a_td
                                    << " a_to " << a_to);
    const NumericalJump num = twin(p, j, h);
    expectAgree(j, num, 1e-8, 1e-9);
    if (HasFailure()) return;
    worst_rel = std::max({worst_rel, std::fabs(num.next_apex.x - j.next_apex.x) / std::max(1.0, std::fabs(j.next_apex.x)),
                          std::fabs(num.next_apex.y - j.next_apex.y) / std::max(1.0, j.next_apex.y)});
    worst_t = std::max(worst_t, std::fabs(num.t_stance - j.t_stance));
  }
  EXPECT_EQ(imag, 250);
  EXPECT_EQ(real, 750);
  EXPECT_EQ(sym, 500);
  EXPECT_EQ(var, 500);
  std::printf("oracle: 1000 jumps, worst next-apex rel. error %.2e, worst stance-time error %.2e s\n",
              worst_rel, worst_t);
}

TEST(Oracle, PiovanFigure3Case) {
  // Fig 3: k/m = 500, l0 = 1, l_k0 = 0.5, apex {0, 1.4, 2}, alpha_td = 80 deg, flat ground.
  // Found here: c4 real (c4^2 ~ 110.7), stance 0.198 s, actuator displacement over the
  // stance in [-0.0778, +0.0900] m (it jumps from 0 at touch-down as the paper notes;
  // Fig 3(d) shows a curve of this shape and size). Asserted against the oracle below.
  const SlipParams p = test::makeParams(500, 0.5, 0.5);
  const ApexState apex{0.0, 1.4, 2.0};
  const double a_td = 80.0 * kPi / 180.0;
  const Jump j = symmetricJump(p, apex, a_td, 0.0);
  ASSERT_TRUE(j.ok()) << j.reason;
  EXPECT_EQ(j.stance->branch(), C4Branch::real);
  expectAgree(j, twin(p, j, 0.0), 1e-9, 1e-10);
  // Actuator range: the extremes the integrated stance asks of the actuator, recorded by
  // the law as the integrator calls it (it samples the whole stance densely).
  const ActiveStance st = *j.stance;
  double lo = 1e9, hi = -1e9;
  IntegratorOptions opt;
  opt.abs_tol = opt.rel_tol = 1e-13;
  const NumericalJump n = integrateJump(
      p, apex, a_td, 0.0,
      [&](const StanceSample& s) {
        const double d = st.actuator(s.alpha);
        if (s.alpha >= a_td && s.alpha <= j.alpha_to) {  // stage points may overshoot take-off
          lo = std::min(lo, d);
          hi = std::max(hi, d);
        }
        return d;
      },
      {StanceEnd::Kind::angle, j.alpha_to}, opt);
  ASSERT_EQ(n.status, IntegrationStatus::ok);
  // The integrator's stage points are a subset of the stance: the closed-form range must
  // contain them, and be tight to about the step size.
  EXPECT_LE(j.actuator.min, lo + 1e-12);
  EXPECT_GE(j.actuator.max, hi - 1e-12);
  EXPECT_NEAR(j.actuator.min, lo, 1e-3);
  EXPECT_NEAR(j.actuator.max, hi, 1e-3);
}

TEST(Oracle, VariableTakeOffByLegLengthMatchesIntegration) {
  const SlipParams p = test::makeParams(500, 0.5, 0.5);
  for (double l_to : {0.9, 0.95, 1.05, 1.2}) {
    const Jump j = jumpWithLegLengthTo(p, {0, 1.4, 2.0}, 80.0 * kPi / 180.0, 0.0, l_to);
    ASSERT_TRUE(j.ok()) << l_to << ": " << j.reason;
    const ActiveStance st = *j.stance;
    // Here the integrator ends the stance on leg length, not angle: a different event.
    const NumericalJump n = integrateJump(
        p, j.apex, j.alpha_td, 0.0, [st](const StanceSample& s) { return st.actuator(s.alpha); },
        {StanceEnd::Kind::leg_length, l_to});
    expectAgree(j, n, 1e-8, 1e-9);
    EXPECT_NEAR(n.alpha_to, j.alpha_to, 1e-8);
    EXPECT_NEAR(n.l_to, l_to, 1e-8);
  }
}

TEST(Oracle, LongStancesAgreeWithTheEnforcedLaw) {
  // Soft spring and slow stance: integrate alphadot = A sin(alpha) + c1 with ldot from eq (2)
  // (ldot = -(l alphaddot + g cos alpha) / (2 alphadot)), independent of l(alpha) of eq (5).
  namespace odeint = boost::numeric::odeint;
  using S = std::array<double, 3>;  // alpha, l, t  (integrated in alpha)
  int checked = 0, long_ones = 0;
  for (double k : {10.0, 20.0, 50.0})
  for (double vx : {0.4, 0.6, 0.8, 1.0, 1.5})
    for (double a_td : {1.2, 1.35, 1.45}) {
      const SlipParams p = test::makeParams(k, 0.5, 0.5);
      const Jump j = symmetricJump(p, {0, std::sin(a_td) + 0.05, vx}, a_td, 0.0);
      if (!j.ok()) continue;
      long_ones += j.t_stance > 1.0;
      const ActiveStance& st = *j.stance;
      const double A = st.A(), c1 = st.c1(), g = 9.81;
      auto rhs = [&](const S& x, S& dx, double) {  // d/dalpha
        const double a = x[0], w = A * std::sin(a) + c1;
        const double ldot = -(x[1] * A * std::cos(a) * w + g * std::cos(a)) / (2 * w);
        dx = {1.0, ldot / w, 1.0 / w};
      };
      S x{a_td, p.l0(), 0.0};
      odeint::integrate_adaptive(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<S>()),
                                 rhs, x, a_td, j.alpha_to, 1e-4);
      EXPECT_NEAR(x[1], j.l_to, 1e-9);
      EXPECT_NEAR(x[2], j.t_stance, 1e-9);
      ++checked;
    }
  EXPECT_GE(checked, 10);
  EXPECT_GE(long_ones, 3);
}

TEST(Oracle, PassiveSlipConservesEnergyAndIsSymmetric) {
  // The integrator alone, on the passive SLIP: energy is conserved apex to apex and the
  // leg leaves at rest length. (Gravity is not central: the passive stance is in general
  // not symmetric about pi/2, which is why Piovan and Byl enforce symmetry.)
  const SlipParams p = test::makeParams(200, 0.5, 0.5);
  for (double a_td : {1.1, 1.2, 1.3}) {
    const ApexState apex{0, 1.2, 3.0};
    const NumericalJump n = integratePassiveJump(p, apex, a_td, 0.0);
    ASSERT_EQ(n.status, IntegrationStatus::ok) << n.reason;
    const double e0 = 9.81 * apex.y + 0.5 * apex.vx * apex.vx;
    const double e1 = 9.81 * n.next_apex.y + 0.5 * n.next_apex.vx * n.next_apex.vx;
    EXPECT_NEAR(e1, e0, 1e-9 * e0);
    EXPECT_GT(n.alpha_to, kPi / 2 - 0.6);
    EXPECT_NEAR(n.l_to, p.l0(), 1e-10);
  }
}

TEST(Oracle, ReportsAnApexBelowTouchDown) {
  const SlipParams p = test::makeParams(200, 0.5, 0.5);
  EXPECT_EQ(integratePassiveJump(p, {0, 0.5, 2.0}, 1.2, 0.0).status, IntegrationStatus::apex_too_low);
}

}  // namespace
}  // namespace slipstep::dynamics
