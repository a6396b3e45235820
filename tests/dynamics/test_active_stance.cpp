// The closed-form stance against independent computations: eq (2) residual, finite
// differences, quadrature of dt = dalpha/alphadot, integration of the enforced angular law,
// the paper's own eq (8), and dense scans of the actuator displacement and forward speed.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <slipstep/dynamics/active_stance.hpp>
#include <slipstep/dynamics/apex_map.hpp>

#include "test_support.hpp"

namespace slipstep::dynamics {
namespace {

using test::kPi;

constexpr double kG = 9.81;

struct Case {
  ActiveStance stance;
  double alpha_to;
};

// Random feasible stances from apex states, symmetric and variable take-off, with a
// quota of each c4 branch so that both are exercised.
std::vector<Case> randomStances(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Case> out;
  int real = 0, imag = 0;
  while (static_cast<int>(out.size()) < n) {
    const SlipParams p = test::makeParams(50.0 + 550.0 * U(rng), 0.5, 0.3 + 0.4 * U(rng));
    const double a_td = 0.9 + 0.6 * U(rng);
    const double h = -0.2 + 0.4 * U(rng);
    const ApexState apex{0.0, h + p.l0() * std::sin(a_td) + 0.01 + 0.8 * U(rng), 0.5 + 4.5 * U(rng)};
    const bool variable = U(rng) < 0.5;
    const double a_to = variable ? std::max(kPi / 2, kPi - a_td + 0.3 * (U(rng) - 0.5)) : kPi - a_td;
    const Jump j = jumpWithAlphaTo(p, apex, a_td, h, a_to);
    if (!j.ok()) continue;
    const bool is_real = j.stance->c4Squared() > 0.0;
    // Keep the mix balanced: at most 70% of either branch.
    if (is_real && real > 0.7 * n) continue;
    if (!is_real && imag > 0.7 * n) continue;
    (is_real ? real : imag)++;
    out.push_back({*j.stance, a_to});
  }
  EXPECT_GT(real, n / 5);
  EXPECT_GT(imag, n / 5);
  return out;
}

TEST(ActiveStance, SatisfiesAngularEquation2ToRounding) {
  for (const Case& c : randomStances(300, 11)) {
    const ActiveStance& s = c.stance;
    for (int i = 0; i <= 50; ++i) {
      const double a = s.touchdown().alpha + (c.alpha_to - s.touchdown().alpha) * i / 50.0;
      const double w = s.alphadot(a), l = s.legLength(a), ld = s.legRate(a);
      const double alphaddot = s.A() * std::cos(a) * w;  // time derivative of eq (4)
      const double rhs = -2.0 * ld * w / l - kG * std::cos(a) / l;
      const double scale = std::fabs(2.0 * ld * w / l) + std::fabs(kG * std::cos(a) / l) + 1.0;
      ASSERT_LE(std::fabs(alphaddot - rhs), 1e-12 * scale) << "alpha " << a;
    }
  }
}

TEST(ActiveStance, RatesMatchFiniteDifferences) {
  const double h = 1e-5;
  for (const Case& c : randomStances(200, 12)) {
    const ActiveStance& s = c.stance;
    for (int i = 1; i < 20; ++i) {
      const double a = s.touchdown().alpha + (c.alpha_to - s.touchdown().alpha) * i / 20.0;
      const double w = s.alphadot(a);
      const double dl = (s.legLength(a + h) - s.legLength(a - h)) / (2 * h) * w;
      const double ddl = (s.legRate(a + h) - s.legRate(a - h)) / (2 * h) * w;
      EXPECT_NEAR(s.legRate(a), dl, 1e-6 * (1.0 + std::fabs(dl)));
      EXPECT_NEAR(s.legAccel(a), ddl, 1e-6 * (1.0 + std::fabs(ddl)));
      double vx, vy;
      s.velocityAt(a, vx, vy);
      // Body velocity from differentiating position foot + l(-cos a, sin a) along the stance.
      auto pos = [&](double b, int k) {
        return k == 0 ? -s.legLength(b) * std::cos(b) : s.legLength(b) * std::sin(b);
      };
      EXPECT_NEAR(vx, (pos(a + h, 0) - pos(a - h, 0)) / (2 * h) * w, 1e-6 * (1 + std::fabs(vx)));
      EXPECT_NEAR(vy, (pos(a + h, 1) - pos(a - h, 1)) / (2 * h) * w, 1e-6 * (1 + std::fabs(vy)));
    }
  }
}

double quadratureTime(const ActiveStance& s, double a0, double a1) {
  // Adaptive Gauss-Kronrod, split at pi/2 where 1/alphadot peaks for A < 0.
  auto f = [&](double a) { return 1.0 / s.alphadot(a); };
  using GK = boost::math::quadrature::gauss_kronrod<double, 61>;
  if (a0 < kPi / 2 && a1 > kPi / 2)
    return GK::integrate(f, a0, kPi / 2, 12, 1e-14) + GK::integrate(f, kPi / 2, a1, 12, 1e-14);
  return GK::integrate(f, a0, a1, 12, 1e-14);
}

TEST(ActiveStance, StanceTimeMatchesQuadratureOnEveryBranch) {
  int checked = 0;
  for (const Case& c : randomStances(300, 13)) {
    const double t = c.stance.timeTo(c.alpha_to);
    const double tq = quadratureTime(c.stance, c.stance.touchdown().alpha, c.alpha_to);
    EXPECT_NEAR(t, tq, 1e-12 * (1.0 + tq));
    ++checked;
  }
  EXPECT_EQ(checked, 300);
  // Coefficient-level cases: near-zero c4 on both sides, exact zero, and long imaginary
  // stances whose time exceeds pi/(2b) (the atan2 quadrant matters there).
  const double a_td = 1.1;
  struct Co { double A, c1; };
  const Co cos_[] = {{4.0, 4.0}, {4.0, 4.0 * (1 + 1e-9)}, {4.0, 4.0 * (1 - 1e-9)},
                     {4.0, 4.0 * (1 + 1e-5)}, {4.0, 4.0 * (1 - 1e-3)}, {-9.0, 9.5},
                     {-9.0, 9.05}, {-20.0, 20.2}, {0.7, 5.0}, {3.0, 0.0}, {3.0, -0.5}};
  for (const Co& co : cos_) {
    const ActiveStance s = ActiveStance::fromCoefficients(kG, 100.0, 1.0, co.A, co.c1, 0.3, a_td);
    for (double a_to : {kPi / 2, 2.0, kPi - a_td, 2.9}) {
      const double tq = quadratureTime(s, a_td, a_to);
      EXPECT_NEAR(s.timeTo(a_to), tq, 1e-11 * (1.0 + tq)) << co.A << " " << co.c1 << " " << a_to;
      EXPECT_NEAR(s.alphaAt(s.timeTo(a_to)), a_to, 1e-11) << co.A << " " << co.c1;
    }
  }
  // The quadrant case is really exercised: a stance longer than pi/(2b).
  const ActiveStance slow = ActiveStance::fromCoefficients(kG, 100.0, 1.0, -9.0, 9.05, 0.3, a_td);
  EXPECT_GT(slow.timeTo(kPi - a_td), kPi / (2.0 * std::sqrt(-slow.c4Squared())));
}

TEST(ActiveStance, AlphaOfTimeMatchesIntegratedEnforcedLaw) {
  namespace odeint = boost::numeric::odeint;
  using S = std::array<double, 1>;
  for (const Case& c : randomStances(100, 14)) {
    const ActiveStance& st = c.stance;
    const double T = st.timeTo(c.alpha_to);
    S x{st.touchdown().alpha};
    auto rhs = [&](const S& a, S& da, double) { da[0] = st.A() * std::sin(a[0]) + st.c1(); };
    auto stepper = odeint::make_controlled(1e-14, 1e-14, odeint::runge_kutta_dopri5<S>());
    double t = 0.0;
    for (int k = 1; k <= 5; ++k) {
      const double t_next = T * k / 5.0;
      odeint::integrate_adaptive(stepper, rhs, x, t, t_next, 1e-5);
      t = t_next;
      EXPECT_NEAR(st.alphaAt(t), x[0], 1e-10);
    }
    EXPECT_NEAR(x[0], c.alpha_to, 1e-10);
  }
}

TEST(ActiveStance, Eq8IntervalMatchesThePapersFormula) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const double A = 30.0 * U(rng), c1 = 30.0 * U(rng), a_td = 1.0 + 0.5 * U(rng);
    if (A * std::sin(a_td) + c1 <= 0.0 || std::fabs(A) < 1e-3) continue;
    const ActiveStance s = ActiveStance::fromCoefficients(kG, 100.0, 1.0, A, c1, 0.5, a_td);
    const Range iv = s.eq8Interval();
    EXPECT_LE(iv.min, a_td);
    EXPECT_GE(iv.max, a_td);
    if (s.c4Squared() <= 0.0) {
      EXPECT_EQ(iv.min, 0.0);
      EXPECT_NEAR(iv.max, kPi, 1e-15);
      continue;
    }
    // Eq (8): the zeros of alphadot are alpha = 2 atan((-A -+ c4)/c1), i.e. u = tan(alpha/2)
    // roots in (0, inf) of c1 u^2 + 2 A u + c1.
    const double c4 = std::sqrt(s.c4Squared());
    for (double u : {(-c4 - A) / c1, (c4 - A) / c1}) {
      if (!(u > 0.0)) continue;
      const double a_zero = 2.0 * std::atan(u);
      const bool is_end = std::fabs(a_zero - iv.min) < 1e-9 || std::fabs(a_zero - iv.max) < 1e-9;
      const bool outside = a_zero < iv.min - 1e-9 || a_zero > iv.max + 1e-9;
      EXPECT_TRUE(is_end || outside) << A << " " << c1;
      ++compared;
    }
    // The other direction: every end of the interval inside (0, pi) is a paper root.
    for (double end : {iv.min, iv.max}) {
      if (end <= 1e-12 || end >= kPi - 1e-12) continue;
      bool found = false;
      for (double u : {(-c4 - A) / c1, (c4 - A) / c1})
        found = found || (u > 0.0 && std::fabs(2.0 * std::atan(u) - end) < 1e-9);
      EXPECT_TRUE(found) << "interval end " << end << " is not a zero of alphadot";
    }
    // check() agrees: just inside the upper end alphadot is positive, just past it not.
    if (iv.max < kPi - 1e-6 && iv.max > kPi / 2 + 1e-6) {
      EXPECT_NE(s.check(iv.max + 1e-7, false).status, JumpStatus::ok);
      EXPECT_EQ(s.check(iv.max + 1e-7, false).status, JumpStatus::alphadot_vanishes);
    }
  }
  EXPECT_GT(compared, 300);
}

// The oracle for the range: scan the direct eq (3) expression densely, then polish the best
// grid points with Brent's method (the grid error alone would be ~1e-9).
Range scanRange(const std::function<double(double)>& f, double a0, double a1) {
  const int n = 20000;
  int i_min = 0, i_max = 0;
  std::vector<double> v(n + 1);
  for (int i = 0; i <= n; ++i) {
    v[i] = f(a0 + (a1 - a0) * i / n);
    if (v[i] < v[i_min]) i_min = i;
    if (v[i] > v[i_max]) i_max = i;
  }
  auto polish = [&](int i, double sign) {
    const double lo = a0 + (a1 - a0) * std::max(i - 1, 0) / n;
    const double hi = a0 + (a1 - a0) * std::min(i + 1, n) / n;
    auto r = boost::math::tools::brent_find_minima([&](double a) { return sign * f(a); }, lo, hi, 50);
    return sign * std::min(r.second, sign * v[i]);  // never worse than the grid point
  };
  return {polish(i_min, 1.0), polish(i_max, -1.0)};
}

// Stances straight from coefficients, kept when check() finds them feasible. Physical
// jumps almost always have their actuator extremes at the ends or at pi/2 (A > 0 leaves
// the derivative polynomial no positive root); these reach the interior-root code path.
std::vector<Case> coefficientStances(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Case> out;
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 1000000; ++tries) {
    const double A = 25.0 * U(rng), c1 = 25.0 * U(rng), c2 = 1.5 * U(rng);
    const double a_td = 1.2 + 0.35 * U(rng), a_to = kPi - a_td + 0.3 * U(rng);
    if (std::fabs(A) < 0.1 || A * std::sin(a_td) + c1 <= 0.0 || a_to < kPi / 2) continue;
    const ActiveStance s = ActiveStance::fromCoefficients(kG, 100.0 + 400.0 * (U(rng) + 1.0),
                                                          1.0, A, c1, c2, a_td);
    if (s.check(a_to, true).status == JumpStatus::ok) out.push_back({s, a_to});
  }
  EXPECT_EQ(static_cast<int>(out.size()), n);
  return out;
}

TEST(ActiveStance, ActuatorRangeAndMinimumSpeedMatchDenseScan) {
  int interior = 0;
  std::vector<Case> cases = randomStances(200, 16);
  for (const Case& c : coefficientStances(1000, 17)) cases.push_back(c);
  for (const Case& c : cases) {
    const ActiveStance& s = c.stance;
    const double a0 = s.touchdown().alpha;
    const StanceCheck chk = s.check(c.alpha_to, true);
    ASSERT_EQ(chk.status, JumpStatus::ok);
    ASSERT_TRUE(chk.actuator_checked);
    const Range scan = scanRange([&](double a) { return s.actuator(a); }, a0, c.alpha_to);
    EXPECT_NEAR(chk.actuator.min, scan.min, 1e-9);
    EXPECT_NEAR(chk.actuator.max, scan.max, 1e-9);
    const Range vx = scanRange([&](double a) { double x, y; s.velocityAt(a, x, y); return x; },
                               a0, c.alpha_to);
    EXPECT_NEAR(chk.vx_min, vx.min, 1e-9);
    // Count stances whose actuator extremum is strictly inside (not at an end or pi/2):
    // those exercise the root finding rather than the endpoint evaluation.
    const double ends[] = {s.actuator(a0), s.actuator(c.alpha_to), s.actuator(kPi / 2)};
    const bool min_at_end = std::any_of(std::begin(ends), std::end(ends),
                                        [&](double e) { return std::fabs(e - chk.actuator.min) < 1e-12; });
    const bool max_at_end = std::any_of(std::begin(ends), std::end(ends),
                                        [&](double e) { return std::fabs(e - chk.actuator.max) < 1e-12; });
    interior += (!min_at_end) + (!max_at_end);
  }
  EXPECT_GE(interior, 10);
}

TEST(ActiveStance, C4ExactlyZeroIsHandled) {
  const ActiveStance s = ActiveStance::fromCoefficients(kG, 100.0, 1.0, 4.0, 4.0, 0.4, 1.2);
  EXPECT_EQ(s.c4Squared(), 0.0);
  EXPECT_EQ(s.branch(), C4Branch::near_zero);
  const double a_to = kPi - 1.2;
  const double t = s.timeTo(a_to);
  EXPECT_TRUE(std::isfinite(t));
  EXPECT_NEAR(t, quadratureTime(s, 1.2, a_to), 1e-13);
  EXPECT_NEAR(s.alphaAt(t), a_to, 1e-13);
  const StanceCheck chk = s.check(a_to, true);
  EXPECT_TRUE(std::isfinite(chk.actuator.min) && std::isfinite(chk.actuator.max));
  EXPECT_TRUE(std::isfinite(chk.vx_min));
}

TEST(ActiveStance, NegativeLegLengthIsDetectedExactly) {
  // c2 < 0 large: l = g/(A w) + c2/sqrt(w) dips below zero inside the stance.
  const ActiveStance s = ActiveStance::fromCoefficients(kG, 100.0, 1.0, 20.0, 1.0, -3.0, 1.0);
  EXPECT_EQ(s.check(kPi - 1.0, true).status, JumpStatus::leg_length_nonpositive);
  double l_min = 1e9;
  for (int i = 0; i <= 1000; ++i) l_min = std::min(l_min, s.legLength(1.0 + (kPi - 2.0) * i / 1000));
  EXPECT_LT(l_min, 0.0);  // the scan agrees it is a real violation
}

}  // namespace
}  // namespace slipstep::dynamics
