// Flight: the cubic profiles over the reduced dynamics bring the foot to the touch-down posture
// at the planned time with zero velocity (eq 33), checked on the full floating-base dynamics.
#include "hop_cycle.hpp"

#include <gtest/gtest.h>

using namespace trk;

namespace {

// One hop of the 3-link from Table 2's touch-down state (the foot at the origin): stance, then
// the flight planned to the touch-down leg of the same posture, its angle moved by dalpha.
HopCycle tableHop(double dalpha) {
  Eigen::VectorXd q, qd;
  tableState(Eigen::Vector3d(0.0, -kPi / 6, kPi / 8), Eigen::Vector3d(5.6, -3.0, -1.0), q, qd);
  const double km = 1000.0 / 0.9;
  return hopCycle(
      Eigen::Vector2d::Zero(), q, qd, 0.0,
      [km](const PolarState& td) { return StanceReference(PassiveSlipReference(9.81, km, td, 0.0)); },
      [&](const FlightState&) {
        Data d(pinnedModel(Eigen::Vector2d::Zero()));
        const Model m = pinnedModel(Eigen::Vector2d::Zero());
        const PolarState p = polarAbout(Eigen::Vector2d::Zero(), centerOfMass(m, d, q), centerOfMassVelocity(m, d, q, qd));
        return TouchdownTarget{p.l, p.alpha + dalpha, 0.0};
      });
}

}  // namespace

TEST(Flight, ReachesTheTouchdownPostureAtThePlannedTimeWithTheFootAtRest) {
  // Several touch-down legs from the same take-off: the posture of Table 2 and steeper/flatter.
  for (const double dalpha : {0.0, -0.05, 0.05}) {
    const HopCycle h = tableHop(dalpha);
    ASSERT_TRUE(h.ok) << h.why;
    const TouchdownTarget& tg = h.flight.target;
    EXPECT_LT(h.flight.residual, 1e-10);
    EXPECT_NEAR(h.t_next_td - h.t_to, h.flight.T, 1e-12);
    // Full dynamics at the planned time: posture, foot on the ground, foot at rest (eq 33).
    EXPECT_NEAR(h.com_minus_foot_td.x(), -tg.l_td * std::cos(tg.alpha_td), 1e-6) << dalpha;
    EXPECT_NEAR(h.com_minus_foot_td.y(), tg.l_td * std::sin(tg.alpha_td), 1e-6) << dalpha;
    EXPECT_NEAR(h.foot_height_td, 0.0, 1e-6) << dalpha;
    EXPECT_LT(h.foot_vel_td.norm(), 1e-6) << dalpha;
    EXPECT_LT(h.impact_energy, 1e-9) << dalpha;  // so the touch-down is impact-free
    EXPECT_LT(h.free_angle_error, 1e-7) << dalpha;  // reduced ODE (eqs 29-31) vs full dynamics
    EXPECT_NEAR(h.H_touchdown, h.H_takeoff, 1e-9);
  }
}

namespace {

// The take-off of the hop of the test above (Table 2's posture, no change of angle) and its
// touch-down target.
struct Takeoff {
  HopCycle h;
  TouchdownTarget target;
};

Takeoff tableTakeoff() {
  Takeoff t;
  t.h = tableHop(0.0);
  t.target = t.h.flight.target;
  return t;
}

// The flight of \p plan on the full floating-base dynamics (Odeint, not the reduced model the
// plan was made on): the foot's path sampled every T / n, and the state at T.
struct SimulatedFlight {
  std::vector<Eigen::Vector2d> foot;
  Eigen::Vector2d foot_T, foot_vel_T, com_minus_foot_T;
};

SimulatedFlight simulateFlight(const Model& fm, const FlightPlan& plan, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                               int n = 80) {
  const FlightController fc(fm, plan);
  const Torques u = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> tau) {
    fc.torques(t, q, qd, tau);
  };
  Data d(fm);
  SimulatedFlight out;
  Eigen::VectorXd q = q0, qd = qd0;
  double t = plan.t0;
  for (int i = 1; i <= n; ++i) {
    const double t_next = plan.t0 + plan.T * i / n;
    const SegmentResult seg = integrate(fm, t, q, qd, t_next, u);
    t = t_next;
    q = seg.q;
    qd = seg.qd;
    out.foot.push_back(pointPosition(fm, d, q, plan.foot_point));
  }
  out.foot_T = out.foot.back();
  out.foot_vel_T = pointVelocity(fm, d, q, qd, plan.foot_point);
  out.com_minus_foot_T = centerOfMass(fm, d, q) - out.foot_T;
  return out;
}

slipstep::terrain::Terrain kerbTerrain(double x_mid, double width, double height) {
  slipstep::terrain::TerrainSpec s;
  s.name = "kerb";
  s.profile = {{-1.0, 0.0}, {x_mid - width / 2, 0.0}, {x_mid - width / 2, height}, {x_mid + width / 2, height},
               {x_mid + width / 2, 0.0}, {1.0, 0.0}};
  return slipstep::terrain::Terrain(s);
}

}  // namespace

// The lift's bump is zero with zero rate at both ends, so the flight still ends in the target
// posture with the foot at rest; in between it raises the foot. Judged on the full dynamics.
TEST(FlightLift, KeepsTheTouchdownAndRaisesTheFootInBetween) {
  const Takeoff to = tableTakeoff();
  ASSERT_TRUE(to.h.ok) << to.h.why;
  const Model fm = floatingModel();
  FlightOptions o;
  const FlightPlan plain = planFlight(fm, to.h.qf_to, to.h.qdf_to, to.h.t_to, to.target, o);
  ASSERT_TRUE(plain.ok());
  const SimulatedFlight s0 = simulateFlight(fm, plain, to.h.qf_to, to.h.qdf_to);
  for (const double lift : {0.001, 0.005, 0.01, 0.02}) {
    o.lift = lift;
    const FlightPlan p = planFlight(fm, to.h.qf_to, to.h.qdf_to, to.h.t_to, to.target, o);
    ASSERT_TRUE(p.ok()) << lift;
    EXPECT_LT(p.residual, 1e-10);
    EXPECT_DOUBLE_EQ(p.T, plain.T);  // the ballistic CoM's descent: the bump does not move it
    const SimulatedFlight s = simulateFlight(fm, p, to.h.qf_to, to.h.qdf_to);
    EXPECT_NEAR(s.com_minus_foot_T.x(), -to.target.l_td * std::cos(to.target.alpha_td), 1e-6) << lift;
    EXPECT_NEAR(s.com_minus_foot_T.y(), to.target.l_td * std::sin(to.target.alpha_td), 1e-6) << lift;
    EXPECT_NEAR(s.foot_T.y(), 0.0, 1e-6) << lift;
    EXPECT_LT(s.foot_vel_T.norm(), 1e-6) << lift;
    // Mid-flight (sample 40 of 80): the foot higher than the plain flight's. The bump's
    // direction is the take-off posture's first-order one with the torso held, so the rise is
    // only of the lift's order (measured: 0.87, 0.99, 1.14, 1.42 of it at 1, 5, 10, 20 mm: the
    // mid-flight posture is not the take-off's, the Newton re-solves the ends around the bump
    // and the torso turns against the leg, H fixed); planFlightClear therefore checks the path.
    const double rise = s.foot[39].y() - s0.foot[39].y();
    std::printf("  lift %.3f m: mid-flight foot %.4f m higher (%.3f of the lift)\n", lift, rise, rise / lift);
    EXPECT_GT(rise, 0.8 * lift) << lift;
    EXPECT_LT(rise, 1.6 * lift) << lift;
  }
}

// planFlightClear over a kerb the plain flight's foot runs into: the chosen lift takes the
// foot over it by the margin (the full dynamics' path, checked against the terrain here, not
// by flightClearance), and over flat ground it lifts nothing when the plain flight clears.
TEST(FlightLift, ClearsAKerbThePlainFlightHits) {
  const Takeoff to = tableTakeoff();
  ASSERT_TRUE(to.h.ok) << to.h.why;
  const Model fm = floatingModel();
  const FlightOptions o;
  const FlightPlan plain = planFlight(fm, to.h.qf_to, to.h.qdf_to, to.h.t_to, to.target, o);
  ASSERT_TRUE(plain.ok());
  const SimulatedFlight s0 = simulateFlight(fm, plain, to.h.qf_to, to.h.qdf_to);
  // A kerb 1 cm wide where the plain foot is at half its path, 3 mm above that foot.
  const Eigen::Vector2d mid = s0.foot[39];
  const double x0 = 0.0, x1 = s0.foot_T.x();
  ASSERT_GT(mid.x() - x0, 0.02);
  ASSERT_GT(x1 - mid.x(), 0.02);
  const auto kerb = kerbTerrain(mid.x(), 0.01, mid.y() + 0.003);
  double plain_below = 0.0;
  for (const Eigen::Vector2d& f : s0.foot) plain_below = std::max(plain_below, kerb.groundHeight(f.x()) - f.y());
  ASSERT_GT(plain_below, 0.002);  // the plain flight's foot goes into the kerb

  ClearanceSpec spec;  // 5 mm margin
  const FlightPlan p = planFlightClear(fm, to.h.qf_to, to.h.qdf_to, to.h.t_to, to.target, o, kerb, spec);
  ASSERT_TRUE(p.ok());
  EXPECT_GT(p.lift, 0.0);
  const SimulatedFlight s = simulateFlight(fm, p, to.h.qf_to, to.h.qdf_to, 400);
  double worst = 1e9;  // least (height above the highest ground passed since the last sample) - asked margin
  Eigen::Vector2d prev(x0, 0.0);
  for (const Eigen::Vector2d& f : s.foot) {
    const double w = std::min(1.0, std::min(std::abs(f.x() - x0), std::abs(f.x() - x1)) / spec.ramp);
    worst = std::min(worst, f.y() - kerb.maxHeight(prev.x(), f.x()) - spec.margin * w);
    prev = f;
  }
  std::printf("  kerb %.4f m high: lift %.4f m, least clearance beyond the margin %.2e m\n", mid.y() + 0.003, p.lift, worst);
  EXPECT_GT(worst, -spec.tolerance * spec.margin - 1e-5);  // clear, to the tolerance (and the sampling)
  EXPECT_NEAR(s.foot_T.y(), 0.0, 1e-6);
  EXPECT_LT(s.foot_vel_T.norm(), 1e-6);

  // Flat ground with a margin the plain flight already keeps: nothing lifted, the plain plan.
  const auto flat = kerbTerrain(mid.x(), 0.01, 0.0);
  ClearanceSpec low;
  low.margin = 0.2 * mid.y();
  low.ramp = 0.05;
  const FlightPlan q = planFlightClear(fm, to.h.qf_to, to.h.qdf_to, to.h.t_to, to.target, o, flat, low);
  EXPECT_EQ(q.lift, 0.0);
  EXPECT_EQ(q.cubic, plain.cubic);
}
