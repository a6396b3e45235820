// Passive motion integrated with Boost.Odeint (dopri5, tolerances 1e-13) over 2 s: energy is
// conserved to 1e-9 relative in flight and in pinned stance; in flight the CoM follows the
// parabola of -g exactly and the angular momentum about the CoM stays constant.
#include "test_models.hpp"

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

namespace mbtest {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;

// Integrates the passive (tau = 0) dynamics from (q0, qd0) for `duration`, calling observe(t, q, qd).
template <class Observer>
void integratePassive(const Model& m, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0, double duration,
                      Observer observe) {
  const int n = m.nv();
  Data d(m);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  auto rhs = [&](const State& x, State& dx, double) {
    const Eigen::Map<const Eigen::VectorXd> q(x.data(), n), qd(x.data() + n, n);
    const DynamicsStatus st = forwardDynamics(m, d, q, qd, zero);
    ASSERT_EQ(st, DynamicsStatus::ok);
    for (int i = 0; i < n; ++i) {
      dx[i] = x[n + i];
      dx[n + i] = d.qdd[i];
    }
  };
  State x(2 * n);
  for (int i = 0; i < n; ++i) {
    x[i] = q0[i];
    x[n + i] = qd0[i];
  }
  auto stepper = odeint::make_dense_output(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>());
  odeint::integrate_const(stepper, rhs, x, 0.0, duration, duration / 40.0, [&](const State& s, double t) {
    const Eigen::Map<const Eigen::VectorXd> q(s.data(), n), qd(s.data() + n, n);
    observe(t, Eigen::VectorXd(q), Eigen::VectorXd(qd));
  });
}

TEST(Energy, FlightConservesEnergyAndFollowsBallisticsAndMomentum) {
  std::mt19937 rng(30);
  for (const Model& m : {Model(tamaddoniSpec(BaseType::floating)), Model(garofaloFloatingSpec())}) {
    Data d(m);
    Eigen::VectorXd q0, qd0;
    randomState(m, rng, q0, qd0);
    const double E0 = kineticEnergy(m, d, q0, qd0) + potentialEnergy(m, d, q0);
    const double scale = kineticEnergy(m, d, q0, qd0) + std::abs(potentialEnergy(m, d, q0));
    const Eigen::Vector2d c0 = centerOfMass(m, d, q0), v0 = centerOfMassVelocity(m, d, q0, qd0);
    const double L0 = angularMomentumAboutCom(m, d, q0, qd0);
    int samples = 0;
    integratePassive(m, q0, qd0, 2.0, [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
      const double E = kineticEnergy(m, d, q, qd) + potentialEnergy(m, d, q);
      EXPECT_NEAR(E, E0, 1e-9 * scale) << m.name() << " t " << t;
      const Eigen::Vector2d c_expected = c0 + v0 * t + Eigen::Vector2d(0.0, -0.5 * m.gravity() * t * t);
      EXPECT_LT((centerOfMass(m, d, q) - c_expected).norm(), 1e-9) << m.name() << " t " << t;
      EXPECT_NEAR(angularMomentumAboutCom(m, d, q, qd), L0, 1e-9 * (1.0 + std::abs(L0))) << m.name() << " t " << t;
      ++samples;
    });
    EXPECT_EQ(samples, 41);
  }
}

// Pointwise, without integration: in flight the CoM acceleration J_com qdd + Jdot_com qd is -g.
TEST(Energy, FlightComAccelerationIsMinusG) {
  std::mt19937 rng(31);
  for (const Model& m : {Model(tamaddoniSpec(BaseType::floating)), Model(guoSpec()), Model(garofaloFloatingSpec())}) {
    Data d(m);
    Eigen::MatrixXd J(2, m.nv());
    for (int s = 0; s < 10; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      ASSERT_EQ(forwardDynamics(m, d, q, qd, Eigen::VectorXd::Zero(m.nv())), DynamicsStatus::ok);
      const Eigen::VectorXd qdd = d.qdd;
      centerOfMassJacobian(m, d, q, J);
      const Eigen::Vector2d a = J * qdd + centerOfMassJdotQd(m, d, q, qd);
      EXPECT_LT((a - Eigen::Vector2d(0.0, -m.gravity())).norm(), 1e-10 * (1.0 + qdd.norm())) << m.name();
    }
  }
}

TEST(Energy, PinnedStanceConservesEnergy) {
  std::mt19937 rng(32);
  for (const Model& m : {Model(tamaddoniSpec(BaseType::fixed)), Model(garofaloFixedSpec())}) {
    Data d(m);
    Eigen::VectorXd q0, qd0;
    randomState(m, rng, q0, qd0);
    const double E0 = kineticEnergy(m, d, q0, qd0) + potentialEnergy(m, d, q0);
    const double scale = kineticEnergy(m, d, q0, qd0) + std::abs(potentialEnergy(m, d, q0));
    integratePassive(m, q0, qd0, 2.0, [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
      EXPECT_NEAR(kineticEnergy(m, d, q, qd) + potentialEnergy(m, d, q), E0, 1e-9 * scale) << m.name() << " t " << t;
    });
  }
}

}  // namespace
}  // namespace mbtest
