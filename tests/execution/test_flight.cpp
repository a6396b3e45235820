// Flight: the cubic profiles over the reduced dynamics bring the foot to the touch-down posture
// at the planned time with zero velocity (eq 33), checked on the full floating-base dynamics.
#include "hop_cycle.hpp"

#include <gtest/gtest.h>

using namespace trk;

TEST(Flight, ReachesTheTouchdownPostureAtThePlannedTimeWithTheFootAtRest) {
  Eigen::VectorXd q, qd;
  tableState(Eigen::Vector3d(0.0, -kPi / 6, kPi / 8), Eigen::Vector3d(5.6, -3.0, -1.0), q, qd);
  const double km = 1000.0 / 0.9;
  // Several touch-down legs from the same take-off: the posture of Table 2 and steeper/flatter.
  for (const double dalpha : {0.0, -0.05, 0.05}) {
    const HopCycle h = hopCycle(
        Eigen::Vector2d::Zero(), q, qd, 0.0,
        [km](const PolarState& td) { return StanceReference(PassiveSlipReference(9.81, km, td, 0.0)); },
        [&](const FlightState&) {
          Data d(pinnedModel(Eigen::Vector2d::Zero()));
          const Model m = pinnedModel(Eigen::Vector2d::Zero());
          const PolarState p = polarAbout(Eigen::Vector2d::Zero(), centerOfMass(m, d, q), centerOfMassVelocity(m, d, q, qd));
          return TouchdownTarget{p.l, p.alpha + dalpha, 0.0};
        });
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
