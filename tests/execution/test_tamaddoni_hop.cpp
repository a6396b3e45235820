// Reproduction of Tamaddoni et al. 2010, section 5: the periodic hop of the 3-link hopper of
// Table 1 started from the touch-down posture of Table 2, the SLIP of k = 1000 N/m, gains
// Kp = 8, Kd = 6; fixed point of the apex-to-apex return map and its strength of attraction
// (eq 12).
//
// Differences from the paper, on purpose (see the report printed by the test):
// - the flight lands without impact (eq 33 imposed), so no energy is lost at touch-down; the
//   paper lands with an impact and injects energy through the rebound rest length
//   l0 + delta_l0 (eq 34, delta_l0 = 2 mm). With eq 33 that injection would raise the energy
//   every hop and no fixed point exists, so here delta_l0 = 0: the CoM is a conservative
//   passive SLIP and the return map is taken at the energy of Table 2's state.
// - The resulting open-loop fixed point is unstable (eta about 3.5). The last test adds a
//   Raibert-style apex-height feedback on the touch-down angle (not in the paper) that makes
//   the same fixed point stable (deadbeat by design). The paper's own mechanism (impact on,
//   eq 34 on, eq 33 off) is test_tamaddoni_paper_hop.cpp: one hop gives the paper's numbers
//   within 3-4 %, and it does not repeat (the torso turns forward every hop).
// - Because the CoM tracks the SLIP exactly from a zero initial error (the reference starts at
//   the robot's own touch-down state), the robot's apex map *is* the spring-mass map; the test
//   checks that the full multibody simulation realises it.
#include "hop_cycle.hpp"

#include <boost/math/tools/roots.hpp>

#include <gtest/gtest.h>

#include <cstdio>

using namespace trk;

namespace {

constexpr double kG = 9.81;
const Eigen::Vector3d kTable2Angles(0.0, -kPi / 6, kPi / 8);
const Eigen::Vector3d kTable2Rates(5.6, -3.0, -1.0);

struct HopSetup {
  Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  Eigen::VectorXd q0, qd0;
  Eigen::Vector2d c0, v0;
  PolarState td0;
  double H0 = 0.0, e = 0.0, km = 0.0;
  Eigen::Matrix3d rate_map;  // absolute rates -> (CoM velocity, H) at the Table 2 posture
  HopSetup() {
    Data d(pinned);
    tableState(kTable2Angles, kTable2Rates, q0, qd0);
    c0 = centerOfMass(pinned, d, q0);
    v0 = centerOfMassVelocity(pinned, d, q0, qd0);
    td0 = polarAbout(Eigen::Vector2d::Zero(), c0, v0);
    H0 = angularMomentumAboutCom(pinned, d, q0, qd0);
    e = 0.5 * v0.squaredNorm() + kG * c0.y();
    km = 1000.0 / pinned.totalMass();
    for (int j = 0; j < 3; ++j) {
      const Eigen::VectorXd qd = velocityFromAbsolute(pinned, Eigen::Vector3d::Unit(j));
      rate_map.block<2, 1>(0, j) = centerOfMassVelocity(pinned, d, q0, qd);
      rate_map(2, j) = angularMomentumAboutCom(pinned, d, q0, qd);
    }
  }
  // CoM velocity at touch-down from the previous apex height h, at the energy of Table 2.
  [[nodiscard]] Eigen::Vector2d velocityFromApex(double h) const {
    return {std::sqrt(2.0 * (e - kG * h)), -std::sqrt(2.0 * kG * (h - c0.y()))};
  }
  // Touch-down state of the Table 2 posture with that CoM velocity and the angular momentum H0.
  void state(double h, Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
    const Eigen::Vector2d v = velocityFromApex(h);
    const Eigen::Vector3d thd = rate_map.lu().solve(Eigen::Vector3d(v.x(), v.y(), H0));
    q = q0;
    qd = velocityFromAbsolute(pinned, thd);
  }
  // Re-sets the energy so that the touch-down speed from apex h0 has horizontal part vx.
  void setTouchdownVx(double vx) { e = 0.5 * (vx * vx + v0.y() * v0.y()) + kG * c0.y(); }
  [[nodiscard]] double apex0() const { return c0.y() + v0.y() * v0.y() / (2.0 * kG); }  // Table 2's previous apex
  [[nodiscard]] std::function<StanceReference(const PolarState&)> reference() const {
    const double k = km;
    return [k](const PolarState& td) { return StanceReference(PassiveSlipReference(kG, k, td, 0.0)); };
  }
  [[nodiscard]] std::function<TouchdownTarget(const FlightState&)> target() const {
    const PolarState p = td0;
    return [p](const FlightState&) { return TouchdownTarget{p.l, p.alpha, 0.0}; };
  }
  // Raibert-style apex-height feedback on the touch-down angle (a deviation from the paper):
  // the flight after an apex of height h_apex lands at alpha_td + gain (h_apex - h_ref).
  [[nodiscard]] std::function<TouchdownTarget(const FlightState&)> feedbackTarget(double h_ref, double gain) const {
    const PolarState p = td0;
    return [p, h_ref, gain](const FlightState& to) {
      return TouchdownTarget{p.l, p.alpha + gain * (apexOf(kG, to).y - h_ref), 0.0};
    };
  }
  [[nodiscard]] HopCycle hop(double h) const {
    Eigen::VectorXd q, qd;
    state(h, q, qd);
    return hopCycle(Eigen::Vector2d::Zero(), q, qd, 0.0, reference(), target());
  }
  // The spring-mass return map alone (no robot): touch-down from apex h, stance, next apex.
  [[nodiscard]] double slipMap(double h) const { return slipMap(h, td0.alpha); }
  // ... with the leg at angle alpha (Piovan's convention) and Table 2's leg length at touch-down.
  [[nodiscard]] double slipMap(double h, double alpha) const {
    const Eigen::Vector2d c(-td0.l * std::cos(alpha), td0.l * std::sin(alpha));
    const Eigen::Vector2d v(std::sqrt(2.0 * (e - kG * h)), -std::sqrt(2.0 * kG * (h - c.y())));
    const PolarState td = polarAbout(Eigen::Vector2d::Zero(), c, v);
    const PassiveSlipReference r(kG, km, td, 0.0);
    const PolarState& to = r.takeoffState();
    const double vy = to.ldot * std::sin(to.alpha) + to.l * to.alphadot * std::cos(to.alpha);
    return to.l * std::sin(to.alpha) + vy * vy / (2.0 * kG);
  }
};

double brent(const std::function<double(double)>& f, double lo, double hi) {
  boost::math::tools::eps_tolerance<double> tol(50);
  std::uintmax_t it = 100;
  const auto r = boost::math::tools::toms748_solve(f, lo, hi, tol, it);
  return 0.5 * (r.first + r.second);
}

}  // namespace

TEST(TamaddoniHop, Table2StateTracksTheSlipThroughAStance) {
  const HopSetup s;
  Eigen::VectorXd q = s.q0, qd = s.qd0;
  const HopCycle h = hopCycle(Eigen::Vector2d::Zero(), q, qd, 0.0, s.reference(), s.target());
  ASSERT_TRUE(h.ok) << h.why;
  EXPECT_LT(h.max_tracking_error, 1e-8);
  EXPECT_GT(h.min_normal_force, -1e-6);  // unilateral all through the stance
  EXPECT_NEAR(h.normal_force_at_takeoff, 0.0, 1e-6);  // spring unloaded: the foot lifts off there
  EXPECT_NEAR(h.H_touchdown, h.H_takeoff, 1e-9);      // angular momentum about the CoM conserved in flight
  EXPECT_NEAR(h.H_takeoff, s.H0, 1e-7);  // ... and in stance (the SLIP force points through the CoM)
}

// With the posture, the vertical touch-down speed and the angular momentum of Table 2, the
// horizontal touch-down speed is re-adjusted (the paper's own remedy, section 3) so that apex
// height h0 is a fixed point of the spring-mass map: Brent on vx. Returns that speed (set in s).
double makeApexAFixedPoint(HopSetup& s, double h0) {
  const double vx_star = brent(
      [&](double vx) {
        s.setTouchdownVx(vx);
        return s.slipMap(h0) - h0;
      },
      0.30, 0.45);
  s.setTouchdownVx(vx_star);
  return vx_star;
}

TEST(TamaddoniHop, PeriodicHopFixedPointAndStrengthOfAttraction) {
  HopSetup s;
  // With the posture, the vertical touch-down speed and the angular momentum of Table 2, the
  // horizontal touch-down speed is re-adjusted (the paper's own remedy, section 3) so that the
  // apex height h0 that Table 2's state descends from is a fixed point: Brent on vx of the
  // spring-mass map, then the robot's simulated map is checked at it.
  const double h0 = s.apex0();
  const double vx_star = makeApexAFixedPoint(s, h0);
  const double h_slip = h0, h_star = h0;
  const HopCycle c = s.hop(h_star);
  ASSERT_TRUE(c.ok) << c.why;
  EXPECT_NEAR(c.apex.y, h_star, 1e-6);  // a fixed point of the simulated return map
  EXPECT_NEAR(c.apex.vx, vx_star, 1e-6);  // symmetric stance: the speed returns too

  // Strength of attraction (eq 12): slope of the robot's return map by central differences,
  // against the same slope of the spring-mass map (the template, no robot).
  const double dh = 1e-5;
  const double eta_robot = (s.hop(h_star + dh).apex.y - s.hop(h_star - dh).apex.y) / (2 * dh);
  const double eta_slip = (s.slipMap(h_slip + dh) - s.slipMap(h_slip - dh)) / (2 * dh);
  // The robot's map is the template's (exact tracking from a zero initial error).
  EXPECT_NEAR(eta_robot, eta_slip, 1e-3);
  // NOT the paper's claim: open loop, |eta| > 1. The conservative, impact-free spring-mass at
  // this angle of attack and energy is outside the SLIP's self-stable region (the test below
  // stabilises it with apex feedback on the touch-down angle, a deviation from the paper).
  EXPECT_GT(std::abs(eta_robot), 1.0);

  // The periodic orbit: two more hops from the fixed point keep the apex (internal state free).
  Eigen::VectorXd q = c.q_next, qd = c.qd_next;
  Eigen::Vector2d foot = c.next_foot;
  double t = c.t_next_td;
  for (int i = 0; i < 2; ++i) {
    const HopCycle n = hopCycle(foot, q, qd, t, s.reference(), s.target());
    ASSERT_TRUE(n.ok) << n.why;
    EXPECT_NEAR(n.apex.y, h_star, 1e-6) << "hop " << i + 2;
    q = n.q_next;
    qd = n.qd_next;
    foot = n.next_foot;
    t = n.t_next_td;
  }

  const double t_stance = c.t_to - c.t_td, t_flight = c.t_next_td - c.t_to, cycle = t_stance + t_flight;
  const double hop = c.next_foot.x() - c.foot.x(), speed = hop / cycle;
  std::printf("Tamaddoni 2010 periodic hop          paper      here\n");
  std::printf("  cycle time (s)                     0.22       %.4f\n", cycle);
  std::printf("  stance fraction                    0.75       %.3f\n", t_stance / cycle);
  std::printf("  hop length (m)                     0.06       %.4f\n", hop);
  std::printf("  speed (m/s)                        0.273      %.4f\n", speed);
  std::printf("  touch-down CoM speed (m/s)         -          vx %.5f (Table 2: %.5f), vy %.5f\n", vx_star, s.v0.x(), s.v0.y());
  std::printf("  apex height h* (m)                 -          %.6f (touch-down CoM %.6f)\n", h_star, s.c0.y());
  std::printf("  strength of attraction eq (12)     in (-1,1)  %.5f (spring-mass alone %.5f)\n", eta_robot, eta_slip);
  std::printf("  touch-down / take-off angle (deg)  -          %.3f / %.3f\n", s.td0.alpha * 180 / kPi,
              std::atan2(c.takeoff_com.y, c.foot.x() - c.takeoff_com.x) * 180 / kPi);
  std::printf("  min foot height in flight (m)      -          %.5f\n", c.min_foot_height);
  // Tolerances against the paper (its numbers are read off a simulation with impacts and the
  // 2 mm rebound extension; ours is impact-free and conservative, see the file comment).
  EXPECT_NEAR(cycle, 0.22, 0.05);
  EXPECT_NEAR(t_stance / cycle, 0.75, 0.15);  // shorter flight: no rebound extension, lower apex
  EXPECT_NEAR(hop, 0.06, 0.015);
  EXPECT_NEAR(speed, 0.273, 0.07);
  // The README's table, at the precision it prints.
  EXPECT_NEAR(cycle, 0.177, 5e-4);
  EXPECT_NEAR(t_stance / cycle, 0.89, 5e-3);
  EXPECT_NEAR(hop, 0.0609, 5e-5);
  EXPECT_NEAR(speed, 0.343, 5e-4);
  EXPECT_NEAR(eta_robot, 3.48, 5e-3);
  EXPECT_NEAR(vx_star, 0.364, 5e-4);
  EXPECT_NEAR(s.v0.x(), 0.309, 5e-4);  // Table 2's touch-down speed
}

// Deviation from the paper (documented): the open-loop fixed point above is unstable, so the
// flight's touch-down angle gets a Raibert-style apex-height feedback,
//   alpha_td = alpha_td* + K (h_apex - h*),
// with K chosen on the spring-mass template for a deadbeat return map (eta = dS/dh + dS/dalpha K
// = 0). The same h* stays a fixed point (alpha_td = alpha_td* there); the robot's return map
// h_i -> h_{i+1} (apex of one flight to the apex of the next, the feedback acting in between) is
// simulated in full and its slope is taken by central differences at two step sizes.
TEST(TamaddoniHop, ApexFeedbackOnTouchdownAngleMakesThePeriodicHopStable) {
  HopSetup s;
  const double h0 = s.apex0();
  (void)makeApexAFixedPoint(s, h0);
  const double h_star = h0, a_star = s.td0.alpha;
  const double d = 1e-6;
  const double S_h = (s.slipMap(h_star + d) - s.slipMap(h_star - d)) / (2 * d);
  const double S_a = (s.slipMap(h_star, a_star + d) - s.slipMap(h_star, a_star - d)) / (2 * d);
  const double eta_design = 0.0;
  const double gain = (eta_design - S_h) / S_a;  // rad/m
  const auto target = s.feedbackTarget(h_star, gain);
  const auto closedSlip = [&](double h) { return s.slipMap(h, a_star + gain * (h - h_star)); };
  const double eta_slip = (closedSlip(h_star + 1e-5) - closedSlip(h_star - 1e-5)) / 2e-5;

  // Two hops from Table 2's posture descending from apex h_prev: the first gives the apex h_i,
  // the flight after it lands under the feedback, the second gives h_{i+1}.
  struct Pair {
    bool ok = false;
    double h_i = 0.0, h_next = 0.0, alpha_td = 0.0;
  };
  const auto pairFrom = [&](double h_prev) {
    Pair r;
    Eigen::VectorXd q, qd;
    s.state(h_prev, q, qd);
    const HopCycle a = hopCycle(Eigen::Vector2d::Zero(), q, qd, 0.0, s.reference(), target);
    if (!a.ok) return r;
    const HopCycle b = hopCycle(a.next_foot, a.q_next, a.qd_next, a.t_next_td, s.reference(), target);
    if (!b.ok) return r;
    r.ok = true;
    r.h_i = a.apex.y;
    r.h_next = b.apex.y;
    r.alpha_td = b.td_polar.alpha;
    return r;
  };
  const Pair fp = pairFrom(h_star);
  ASSERT_TRUE(fp.ok);
  EXPECT_NEAR(fp.h_i, h_star, 1e-6);
  EXPECT_NEAR(fp.h_next, h_star, 1e-6);  // still a fixed point of the simulated map
  EXPECT_NEAR(fp.alpha_td, a_star, 1e-6);

  // Slope of the robot's map by central differences, two step sizes.
  double eta[2];
  const double steps[2] = {1e-6, 1e-5};  // on h_prev; the step on h_i is |S_h| times that
  for (int k = 0; k < 2; ++k) {
    const Pair p = pairFrom(h_star + steps[k]), m = pairFrom(h_star - steps[k]);
    ASSERT_TRUE(p.ok && m.ok);
    eta[k] = (p.h_next - m.h_next) / (p.h_i - m.h_i);
  }
  EXPECT_NEAR(eta[0], eta[1], 2e-3);   // the finite difference has converged
  EXPECT_NEAR(eta[1], eta_slip, 5e-3);  // the robot's map is the template's closed-loop map
  EXPECT_LT(std::abs(eta[1]), 1.0);     // stable (eq 12)

  // A perturbed apex decays hop by hop.
  const double dh0 = 5e-4;
  Eigen::VectorXd q, qd;
  // The first hop (Table 2's posture, descending from a perturbed apex) leaves a perturbed apex
  // of about h* + dh0; the feedback acts from its flight on.
  s.state(h_star + dh0 / std::abs(S_h), q, qd);
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  double t = 0.0;
  double errs[5];
  for (int i = 0; i < 5; ++i) {
    const HopCycle n = hopCycle(foot, q, qd, t, s.reference(), target);
    ASSERT_TRUE(n.ok) << n.why << " (hop " << i + 1 << ")";
    errs[i] = n.apex.y - h_star;
    q = n.q_next;
    qd = n.qd_next;
    foot = n.next_foot;
    t = n.t_next_td;
  }
  EXPECT_LT(std::abs(errs[4]), 0.1 * std::abs(errs[0]));
  // The README's figures: K = 26.95 rad/m, the slope below 1e-4 at both step sizes, a 0.47 mm
  // apex error 0.014 mm one hop later and below 1e-4 mm two hops later.
  EXPECT_NEAR(gain, 26.95, 5e-3);
  EXPECT_LT(std::abs(eta[0]), 1e-4);
  EXPECT_LT(std::abs(eta[1]), 1e-4);
  EXPECT_NEAR(errs[0] * 1e3, 0.47, 5e-3);
  EXPECT_NEAR(errs[1] * 1e3, 0.014, 5e-4);
  EXPECT_LT(std::abs(errs[2]) * 1e3, 1e-4);

  std::printf("Apex feedback on the touch-down angle (deviation from the paper)\n");
  std::printf("  open-loop slopes dS/dh %.5f, dS/dalpha %.5f 1/rad; gain K %.4f rad/m (%.3f deg/cm)\n", S_h, S_a,
              gain, gain * 180 / kPi / 100);
  std::printf("  strength of attraction eq (12)     in (-1,1)  %.6f (step 1e-6) / %.6f (step 1e-5); "
              "template %.6f, design %.1f\n", eta[0], eta[1], eta_slip, eta_design);
  std::printf("  apex error over 5 hops (mm):      ");
  for (const double e : errs) std::printf(" %+.5f", e * 1e3);
  std::printf("\n");
}
