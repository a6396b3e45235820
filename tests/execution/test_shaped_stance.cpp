// The shaped stance (control/shaped_stance.hpp): a path l(alpha) = closed form + e s^3 whose
// take-off is a quadrature in alpha. Checked against independent computations: with e = 0 the
// closed form's own take-off (eq 4-6, which the quadrature never calls); with e != 0 a time
// integration (Boost.Odeint) of the point mass held on the path; the path's derivatives against
// finite differences; and the two-knob choice against a brute-force grid.
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/execution/control/correction.hpp>
#include <slipstep/execution/control/shaped_stance.hpp>

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

using namespace slipstep::dynamics;
using namespace slipstep::execution;

namespace {

// The biped's template (data/models/garofalo5.json: 80 kg, k = 15696 N/m) with its leg 3 cm
// short of l0 = 1 m, as its executor touches down.
SlipParams bipedTemplate() {
  SlipSpec s;
  s.mass = 80.0;
  s.k_over_m = 15696.0 / 80.0;
  s.l_k0 = 0.5;
  s.l_act0 = 0.47;
  return SlipParams(s);
}

constexpr double kDeg = std::numbers::pi / 180.0;

// A stance from the campaigns' start apex (1.1 m, 1 m/s) at alpha_td on flat ground.
Jump stanceAt(double alpha_td) {
  const SlipParams p = bipedTemplate();
  return symmetricJump(p, ApexState{0.0, 1.1, 1.0}, alpha_td, 0.0);
}

// The point mass on the path l(alpha), integrated in time: state (alpha, p = l^2 alphadot),
// alphadot = p / l^2, pdot = -g l cos(alpha), until alpha reaches alpha_to (dense output, then
// the crossing by bisection on the stepper's interpolant).
struct TimeIntegrated {
  double t = 0.0, alpha = 0.0, p = 0.0;
};
TimeIntegrated integrateOnPath(const ShapedPath& path, double alpha_to) {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, 2>;
  const PolarState& td = path.stance.touchdown();
  auto rhs = [&](const State& x, State& dx, double) {
    double l = 0.0, dl = 0.0, ddl = 0.0;
    path.eval(x[0], l, dl, ddl);
    dx[0] = x[1] / (l * l);
    dx[1] = -path.g * l * std::cos(x[0]);
  };
  auto stepper = odeint::make_dense_output(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>());
  stepper.initialize(State{td.alpha, td.l * td.l * td.alphadot}, 0.0, 1e-4);
  while (stepper.current_state()[0] < alpha_to) stepper.do_step(rhs);
  double a = stepper.previous_time(), b = stepper.current_time();
  State x{};
  for (int it = 0; it < 200 && b - a > 1e-15; ++it) {
    const double m = 0.5 * (a + b);
    stepper.calc_state(m, x);
    (x[0] < alpha_to ? a : b) = m;
  }
  stepper.calc_state(0.5 * (a + b), x);
  return TimeIntegrated{0.5 * (a + b), x[0], x[1]};
}

}  // namespace

// Extension 0: the quadrature's take-off is the closed form's (position, velocity, stance time
// and next apex), over touch-down angles and take-off angles either side of the symmetric one.
TEST(ShapedStance, WithoutExtensionIsTheClosedForm) {
  const SlipParams p = bipedTemplate();
  for (const double a_td : {80.0 * kDeg, 83.0 * kDeg, 86.0 * kDeg}) {
    const Jump j = stanceAt(a_td);
    ASSERT_TRUE(j.ok()) << j.reason;
    const ActiveStance& st = *j.stance;
    for (const double d : {-0.05, 0.0, 0.04}) {
      const double alpha_to = std::numbers::pi - a_td + d;
      const ShapedPath path{st, p.g(), 0.0, a_td, alpha_to};
      const ShapedTakeoff t = shapedTakeoffAt(path, j.touchdown.foothold, alpha_to);
      ASSERT_TRUE(t.fail.empty()) << t.fail;
      const PolarState ps = st.stateAt(alpha_to);
      double vx = 0.0, vy = 0.0;
      st.velocityAt(alpha_to, vx, vy);
      EXPECT_NEAR(t.l_to, ps.l, 1e-12);
      EXPECT_NEAR(t.takeoff.vx, vx, 1e-9) << a_td << " " << d;
      EXPECT_NEAR(t.takeoff.vy, vy, 1e-9) << a_td << " " << d;
      EXPECT_NEAR(t.t_stance, st.timeTo(alpha_to), 1e-9) << a_td << " " << d;
      const Jump cf = jumpWithAlphaTo(p, j.apex, a_td, 0.0, alpha_to);
      ASSERT_TRUE(cf.ok()) << cf.reason;
      EXPECT_NEAR(t.next_apex.y, cf.next_apex.y, 1e-9);
      EXPECT_NEAR(t.next_apex.vx, cf.next_apex.vx, 1e-9);
      EXPECT_NEAR(t.next_apex.x, cf.next_apex.x, 1e-9);
    }
  }
}

// Extension != 0: the quadrature against the point mass integrated in time on the same path
// (Odeint, 1e-13): the angular momentum at take-off and the stance time.
TEST(ShapedStance, TakeoffMatchesTheTimeIntegrationOnTheExtendedPath) {
  const SlipParams p = bipedTemplate();
  const Jump j = stanceAt(82.0 * kDeg);
  ASSERT_TRUE(j.ok()) << j.reason;
  const double a_td = j.alpha_td;
  for (const double e : {-0.02, -0.005, 0.01, 0.03}) {
    for (const double alpha_to : {std::numbers::pi - a_td - 0.03, std::numbers::pi - a_td + 0.03}) {
      const ShapedPath path{*j.stance, p.g(), e, a_td, alpha_to};
      const ShapedTakeoff t = shapedTakeoffAt(path, j.touchdown.foothold, alpha_to);
      ASSERT_TRUE(t.fail.empty()) << t.fail;
      const TimeIntegrated ti = integrateOnPath(path, alpha_to);
      double l = 0.0, dl = 0.0, ddl = 0.0;
      path.eval(alpha_to, l, dl, ddl);
      const double p_quad = t.l_to * t.l_to * (t.takeoff.vx * std::sin(alpha_to) + t.takeoff.vy * std::cos(alpha_to)) / l;
      EXPECT_NEAR(p_quad, ti.p, 1e-9) << "e " << e << " alpha_to " << alpha_to;
      EXPECT_NEAR(t.t_stance, ti.t, 1e-9) << "e " << e << " alpha_to " << alpha_to;
      EXPECT_NEAR(t.l_to, std::hypot(t.takeoff.x - j.touchdown.foothold.x, t.takeoff.y - j.touchdown.foothold.y), 1e-12);
    }
  }
}

// The path's first two alpha-derivatives against central differences of its length, inside the
// range and on its Taylor continuation past take-off; C^2 through the touch-down angle.
TEST(ShapedStance, PathDerivativesMatchFiniteDifferences) {
  const SlipParams p = bipedTemplate();
  const Jump j = stanceAt(82.0 * kDeg);
  ASSERT_TRUE(j.ok()) << j.reason;
  const double a_td = j.alpha_td, a_to = std::numbers::pi - a_td;
  const ShapedPath path{*j.stance, p.g(), 0.02, a_td, a_to};
  auto length = [&](double a) {
    double l = 0.0, dl = 0.0, ddl = 0.0;
    path.eval(a, l, dl, ddl);
    return l;
  };
  // Steps: truncation O(h^2) against round-off O(eps / h) and O(eps / h^2).
  const double h1 = 1e-5, h2 = 1e-4;
  for (const double a : {a_td + 0.01, 0.5 * (a_td + a_to), a_to - 0.01, a_to + 0.02}) {
    double l = 0.0, dl = 0.0, ddl = 0.0;
    path.eval(a, l, dl, ddl);
    EXPECT_NEAR(dl, (length(a + h1) - length(a - h1)) / (2 * h1), 1e-8 * std::max(1.0, std::abs(dl))) << a;
    EXPECT_NEAR(ddl, (length(a + h2) - 2 * l + length(a - h2)) / (h2 * h2), 1e-5 * std::max(1.0, std::abs(ddl))) << a;
  }
  // At the touch-down angle the extension adds nothing to the length, rate or curvature.
  const ShapedPath plain{*j.stance, p.g(), 0.0, a_td, a_to};
  double l1 = 0.0, d1 = 0.0, dd1 = 0.0, l0 = 0.0, d0 = 0.0, dd0 = 0.0;
  path.eval(a_td, l1, d1, dd1);
  plain.eval(a_td, l0, d0, dd0);
  EXPECT_EQ(l1, l0);
  EXPECT_EQ(d1, d0);
  EXPECT_EQ(dd1, dd0);
}

// The second knob reaches apexes off the one-knob curve: goals made by another (alpha_to, e)
// pair are met by the two-knob choice (cost < 1e-12 in units of the tolerances, the pair
// recovered), while with the extension fixed at 0 (the closed form, one knob) the best of 4001
// take-off angles stays off: its authority across the curve is about a tolerance per 2.5 cm of
// extension, ample for the per-stance misses of mm/s it is there for.
TEST(ShapedStance, TwoKnobsReachAGoalTheClosedFormCannot) {
  const SlipParams p = bipedTemplate();
  const Jump j = stanceAt(82.0 * kDeg);
  ASSERT_TRUE(j.ok()) << j.reason;
  const double a_td = j.alpha_td, a_sym = std::numbers::pi - a_td;
  const double height_tol = 0.03 * 0.1, speed_tol = 0.03 * 1.0;  // 3 % of 0.1 m above l0, of 1 m/s
  const ShapedBounds bounds{0.03, 0.9, 1.0, 0.2};
  // Goals with their take-off length inside [0.9, 1.0] m (at alpha_to 0.04 rad early the
  // closed form's leg is already near 0.9 m, and past the symmetric angle near 1.0 m).
  for (const double da : {-0.02, -0.01, 0.0})
  for (const double e : {-0.025, -0.01, 0.01, 0.025}) {
    const ShapedPath gp{*j.stance, p.g(), e, a_td, a_sym + da};
    const ShapedTakeoff gt = shapedTakeoffAt(gp, j.touchdown.foothold, a_sym + da);
    ASSERT_TRUE(gt.fail.empty()) << gt.fail;
    const ApexState goal = gt.next_apex;
    const ShapedChoice c = chooseShapedTakeoff(*j.stance, p.g(), j.touchdown.foothold, a_sym, goal, height_tol, speed_tol, bounds);
    ASSERT_TRUE(c.ok);
    EXPECT_LT(c.cost, 1e-12) << "da " << da << " e " << e;
    EXPECT_NEAR(c.extension, e, 1e-5);
    EXPECT_NEAR(c.takeoff.alpha_to, a_sym + da, 1e-5);
    // One knob: the best take-off angle on the closed form's own path.
    double best_one = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 4000; ++k) {
      const double a = a_sym - 0.2 + 0.4 * k / 4000.0;
      const Jump cf = jumpWithAlphaTo(p, j.apex, a_td, 0.0, a);
      if (!cf.ok() || cf.l_to > 1.0) continue;
      const double dy = (cf.next_apex.y - goal.y) / height_tol, dv = (cf.next_apex.vx - goal.vx) / speed_tol;
      best_one = std::min(best_one, dy * dy + dv * dv);
    }
    std::printf("  goal (alpha_to %+.3f, e %+.3f): two knobs cost %.2e, the best single alpha_to %.2f tolerances^2\n", da,
                e, c.cost, best_one);
    // Measured: 0.17-0.22 tolerances^2 at |e| = 1 cm, 1.02-1.39 at 2.5 cm.
    EXPECT_GT(best_one, std::abs(e) > 0.02 ? 1.0 : 0.1);
  }
}

// A goal out of reach (an apex 0.3 m higher): the choice stays inside its bounds and is no
// worse than its start.
TEST(ShapedStance, UnreachableGoalStaysInsideTheBounds) {
  const SlipParams p = bipedTemplate();
  const Jump j = stanceAt(82.0 * kDeg);
  ASSERT_TRUE(j.ok()) << j.reason;
  const double a_sym = std::numbers::pi - j.alpha_td;
  const ShapedBounds bounds{0.03, 0.9, 1.0, 0.2};
  const ApexState goal{0.0, 1.4, 1.0};
  const ShapedChoice c = chooseShapedTakeoff(*j.stance, p.g(), j.touchdown.foothold, a_sym, goal, 0.003, 0.03, bounds);
  ASSERT_TRUE(c.ok);
  EXPECT_LE(std::abs(c.extension), bounds.extension);
  EXPECT_LE(c.takeoff.l_to, bounds.l_to_max + 1e-12);
  EXPECT_GE(c.takeoff.l_to, bounds.l_to_min - 1e-12);
  EXPECT_LE(std::abs(c.takeoff.alpha_to - a_sym), bounds.alpha_to_reach + 1e-12);
  const ShapedTakeoff start = shapedTakeoffAt(ShapedPath{*j.stance, p.g(), 0.0, j.alpha_td, a_sym}, j.touchdown.foothold, a_sym);
  const double dy = (start.next_apex.y - goal.y) / 0.003, dv = (start.next_apex.vx - goal.vx) / 0.03;
  EXPECT_LE(c.cost, dy * dy + dv * dv);
  EXPECT_TRUE(std::isfinite(c.takeoff.t_stance));
}
