// Tamaddoni et al. 2010, section 5, by the paper's own mechanism: from the touch-down state of
// Table 2 the stance tracks the spring-mass (k = 1000 N/m, the paper's gains Kp = 8, Kd = 6)
// whose rest length is 2 mm longer once the CoM has passed ahead of the foot (eq 34); the flight
// follows eq 28's cubics ending at Table 2's pre-impact rates of shank and thigh (eq 33 off, so
// the foot lands with a velocity), the torso from conserved angular momentum; the next
// touch-down is the plastic impact of eqs 5-7. Simulated in full (hop_sim.hpp: Boost.Odeint on
// the multibody model), checked against an independent point-mass spring-mass integration.
//
// What it shows (README, "Full-body tracking", the Tamaddoni table): the first hop comes within
// 3-4 % of the paper's cycle, stance fraction and speed and matches its 6 cm per cycle; it does
// not repeat: under exact tracking the ground force passes through the CoM, so the
// angular momentum about the CoM is constant from touch-down to the next impact, and the
// impact's impulse, which does not pass through the CoM, changes it every hop; the torso, the
// only link neither tracked nor profiled, turns forward hop after hop and the hop slows.
#include "hop_cycle.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace trk;

namespace paper_hop {

constexpr double kG = 9.81;
constexpr double kK = 1000.0;        // N/m, section 5
constexpr double kDeltaL0 = 0.002;   // m, eq 34
const Eigen::Vector3d kTable2Angles(0.0, -kPi / 6, kPi / 8);  // shank, thigh, torso (absolute)
const Eigen::Vector3d kTable2Rates(5.6, -3.0, -1.0);          // rad/s, before the impact

// The spring-mass of eq 34 alone, written here from its equations (not the controller's
// reference): point mass m, leg from the foot at the origin, rest length l_r while the CoM is
// behind the foot, l_r + delta once ahead; take-off when the spring is unloaded while extending.
struct SpringMassStance {
  double t = 0.0;
  Eigen::Vector2d c, v;  // CoM position and velocity at take-off
};
SpringMassStance springMass(double m, const Eigen::Vector2d& c0, const Eigen::Vector2d& v0, double l_rest) {
  const auto acc = [&](const Eigen::Vector2d& c) {
    const double l = c.norm();
    const double rest = c.x() < 0.0 ? l_rest : l_rest + kDeltaL0;
    return Eigen::Vector2d(kK / m * (rest - l) * c / l - Eigen::Vector2d(0.0, kG));
  };
  Eigen::Vector2d c = c0, v = v0;
  const double h = 1e-6;
  double t = 0.0;
  for (int i = 0; i < 2000000; ++i) {
    // RK4 on (c, v)
    const Eigen::Vector2d k1c = v, k1v = acc(c);
    const Eigen::Vector2d k2c = v + 0.5 * h * k1v, k2v = acc(c + 0.5 * h * k1c);
    const Eigen::Vector2d k3c = v + 0.5 * h * k2v, k3v = acc(c + 0.5 * h * k2c);
    const Eigen::Vector2d k4c = v + h * k3v, k4v = acc(c + h * k3c);
    const Eigen::Vector2d cn = c + h / 6.0 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c);
    const Eigen::Vector2d vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    const double rest = cn.x() < 0.0 ? l_rest : l_rest + kDeltaL0;
    if (cn.x() > 0.0 && cn.norm() >= rest && cn.dot(vn) > 0.0) {
      // unloaded within this step: interpolate linearly on the spring's stretch
      const double s0 = (l_rest + kDeltaL0) - c.norm(), s1 = cn.norm() - rest;
      const double f = s0 / (s0 + s1);
      return {t + f * h, c + f * (cn - c), v + f * (vn - v)};
    }
    c = cn;
    v = vn;
    t += h;
  }
  return {NAN, c, v};
}

struct Run {
  std::vector<HopCycle> hops;
  double H_td0 = 0.0;  // angular momentum about the CoM at the first touch-down
  double torso0 = 0.0;
};

Run run(int n) {
  Run r;
  const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  Data d(pinned);
  Eigen::VectorXd q, qd;
  tableState(kTable2Angles, kTable2Rates, q, qd);
  r.H_td0 = angularMomentumAboutCom(pinned, d, q, qd);
  r.torso0 = kTable2Angles[2];
  const PolarState td0 = polarAbout(Eigen::Vector2d::Zero(), centerOfMass(pinned, d, q), centerOfMassVelocity(pinned, d, q, qd));
  const double km = kK / pinned.totalMass();
  const auto reference = [km](const PolarState& td) { return StanceReference(PassiveSlipReference(kG, km, td, kDeltaL0)); };
  const auto target = [td0](const FlightState&) {
    TouchdownTarget t{td0.l, td0.alpha, 0.0};
    t.end_rates = Eigen::Vector2d(kTable2Rates[0], kTable2Rates[1]);  // eq 28 to the pre-impact rates; eq 33 off
    return t;
  };
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    HopCycle c = hopCycle(foot, q, qd, t, reference, target, PdGains{8.0, 6.0});
    if (!c.ok) break;
    q = c.q_next;
    qd = c.qd_next;
    foot = c.next_foot;
    t = c.t_next_td;
    r.hops.push_back(std::move(c));
  }
  return r;
}

}  // namespace paper_hop

TEST(TamaddoniPaperHop, OneHopFromTable2ByThePapersMechanismGivesTable2) {
  const paper_hop::Run r = paper_hop::run(2);
  ASSERT_EQ(r.hops.size(), 2u);
  const HopCycle& c = r.hops[0];
  const double t_stance = c.t_to - c.t_td, t_flight = c.t_next_td - c.t_to, cycle = t_stance + t_flight;
  const double advance = c.next_foot.x() - c.foot.x(), speed = advance / cycle;

  // Eq 33 off: the cubics end at the given rates, and the foot meets the ground moving.
  for (int k = 0; k < 2; ++k) {
    const auto& cu = c.flight.cubic[static_cast<std::size_t>(k)];
    const double T = c.flight.T;
    EXPECT_NEAR(cu[1] + 2 * cu[2] * T + 3 * cu[3] * T * T, paper_hop::kTable2Rates[k], 1e-9);
  }
  EXPECT_LT(c.foot_vel_td.y(), -0.1);
  EXPECT_NEAR(c.foot_height_td, 0.0, 1e-6);
  EXPECT_GT(c.impact_energy, 0.0);

  // Independent: the spring-mass of eq 34 from the same CoM state, then a ballistic flight to
  // the touch-down posture's CoM height; its stance time, take-off and the next foothold.
  const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  Data d(pinned);
  Eigen::VectorXd q, qd;
  tableState(paper_hop::kTable2Angles, paper_hop::kTable2Rates, q, qd);
  const Eigen::Vector2d c0 = centerOfMass(pinned, d, q), v0 = centerOfMassVelocity(pinned, d, q, qd);
  const paper_hop::SpringMassStance sm = paper_hop::springMass(pinned.totalMass(), c0, v0, c0.norm());
  ASSERT_TRUE(std::isfinite(sm.t));
  EXPECT_NEAR(t_stance, sm.t, 1e-5);  // the reference's own step (2e-5 s) bounds the take-off time
  EXPECT_NEAR(c.takeoff_com.x, sm.c.x(), 1e-6);
  EXPECT_NEAR(c.takeoff_com.y, sm.c.y(), 1e-6);
  EXPECT_NEAR(c.takeoff_com.vx, sm.v.x(), 1e-5);
  EXPECT_NEAR(c.takeoff_com.vy, sm.v.y(), 1e-5);
  const double y_td = c0.y();  // the flight lands in Table 2's leg (CoM height above the foot)
  const double t_fl = ballisticTimeTo(paper_hop::kG, sm.c.y(), sm.v.y(), y_td);
  EXPECT_NEAR(t_flight, t_fl, 2e-5);
  EXPECT_NEAR(advance, sm.c.x() + sm.v.x() * t_fl - c0.x(), 1e-5);

  // Against section 5 at the precision the paper prints: "6 cm" per cycle (one figure: 5.5 to
  // 6.5 cm) holds. Its 0.22 s, ~75 % stance and 27.3 cm/s (= 6 / 0.22) are 3-4 % off here: the
  // README's table gives the differences and the likely reason (the paper's own simulation did
  // not track its reference exactly).
  EXPECT_NEAR(advance, 0.06, 0.005);
  // The README's numbers, at the precision it prints them.
  EXPECT_NEAR(cycle, 0.213, 5e-4);
  EXPECT_NEAR(100 * t_stance / cycle, 73.7, 0.05);
  EXPECT_NEAR(100 * advance, 5.58, 0.005);
  EXPECT_NEAR(100 * speed, 26.2, 0.05);
  EXPECT_NEAR(c.impact_energy, 0.0224, 5e-5);

  std::printf("Tamaddoni 2010, one hop by the paper's mechanism   paper      here\n");
  std::printf("  cycle time (s)                                  0.22       %.4f (stance %.4f, flight %.4f)\n", cycle,
              t_stance, t_flight);
  std::printf("  stance fraction                                 0.75       %.4f\n", t_stance / cycle);
  std::printf("  advance per cycle (m)                           0.06       %.4f\n", advance);
  std::printf("  speed (m/s)                                     0.273      %.4f\n", speed);
  std::printf("  impact energy (J)                               -          %.4f\n", c.impact_energy);
}

TEST(TamaddoniPaperHop, ItDoesNotRepeatTheTorsoTurnsForwardEveryHop) {
  const paper_hop::Run r = paper_hop::run(2);
  ASSERT_EQ(r.hops.size(), 2u);
  const HopCycle& a = r.hops[0];
  const HopCycle& b = r.hops[1];
  const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  // Exact tracking of a central-force spring: the ground force passes through the CoM, so the
  // angular momentum about the CoM is the same at take-off as at touch-down, and the flight
  // conserves it to the next impact.
  EXPECT_NEAR(a.H_takeoff, r.H_td0, 1e-6);
  EXPECT_NEAR(a.H_touchdown, a.H_takeoff, 1e-9);
  // The impact changes it (its impulse does not pass through the CoM): no periodic orbit with
  // the torso free.
  Data d(pinned);
  const double H_after = angularMomentumAboutCom(pinned, d, a.q_next, a.qd_next);
  EXPECT_GT(std::abs(H_after - a.H_touchdown), 1e-3);
  EXPECT_NEAR(r.H_td0, 0.0495, 5e-5);  // the README's figures
  EXPECT_NEAR(H_after, 0.0586, 5e-5);
  const double torso1 = absoluteAngles(pinned, a.q_next)[2], torso2 = absoluteAngles(pinned, b.q_next)[2];
  // Torso at the next touch-downs: 22.5 deg at Table 2, then 16.4, then 9.1 (README).
  EXPECT_NEAR(torso1 * 180 / kPi, 16.4, 0.05);
  EXPECT_NEAR(torso2 * 180 / kPi, 9.1, 0.05);
  // and the hop slows: 26.2 then 21.2 cm/s.
  const double v1 = (a.next_foot.x() - a.foot.x()) / (a.t_next_td - a.t_td);
  const double v2 = (b.next_foot.x() - b.foot.x()) / (b.t_next_td - b.t_td);
  EXPECT_NEAR(100 * v2, 21.2, 0.05);
  EXPECT_LT(v2, 0.9 * v1);
  std::printf("  angular momentum about the CoM (kg m^2/s): touch-down %.5f, take-off %.5f, before impact %.5f, after %.5f\n",
              r.H_td0, a.H_takeoff, a.H_touchdown, H_after);
  std::printf("  torso at touch-down (deg): %.2f (Table 2), %.2f, %.2f; speed %.4f then %.4f m/s\n",
              r.torso0 * 180 / kPi, torso1 * 180 / kPi, torso2 * 180 / kPi, v1, v2);
}
