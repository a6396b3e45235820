// The force law of eq (1) and the energy control of eqs (14)-(17), checked by hand and by
// finite differences of the energy.
#include <slipstep/bipedal_slip/bipedal_slip.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace slipstep::bipedal_slip {
namespace {

TEST(BipedalSlipForce, IsMinusTheGradientOfTheSpringEnergy) {
  const BipedalSlipParams p;
  const Eigen::Vector2d foot(0.3, 0.0);
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.0, 0.95), Eigen::Vector2d(0.5, 0.9), Eigen::Vector2d(-0.2, 1.1)}) {
    const double h = 1e-6;
    Eigen::Vector2d grad;
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d a = x, b = x;
      a[i] += h;
      b[i] -= h;
      grad[i] = (legSpringEnergy(p, a, foot) - legSpringEnergy(p, b, foot)) / (2 * h);
    }
    const Eigen::Vector2d f = legSpringForce(p, x, foot);
    EXPECT_NEAR(f.x(), -grad.x(), 1e-5);
    EXPECT_NEAR(f.y(), -grad.y(), 1e-5);
  }
}

TEST(BipedalSlipEnergyControl, PowerEqualsGainTimesEnergyError) {
  // eq (15): with the acceleration of eq (17), dE/dt = m v.a - (f_L + f_R).v - m g0.v = k_E (E_d - E).
  const BipedalSlipParams p;
  const Eigen::Vector2d x(0.1, 0.97), v(1.1, -0.2), fl(0.0, 0.0), fr(0.45, 0.0);
  const double k_E = 3.0, e_d = 900.0;
  const Eigen::Vector2d a = bipedalSlipAcceleration(p, x, v, &fl, &fr, k_E, e_d);
  const Eigen::Vector2d f = legSpringForce(p, x, fl) + legSpringForce(p, x, fr);
  const double power = v.dot(p.mass * a - f - p.mass * Eigen::Vector2d(0.0, -p.gravity));
  const double e = bipedalSlipEnergy(p, x, v, &fl, &fr);
  EXPECT_NEAR(power, k_E * (e_d - e), 1e-9 * std::abs(k_E * (e_d - e)));
}

}  // namespace
}  // namespace slipstep::bipedal_slip
