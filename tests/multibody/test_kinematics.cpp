// Kinematics against independent computations: hand-written chain geometry and central
// finite differences of forward kinematics (Jacobians, Jdot qd, CoM, angular momentum).
#include "test_models.hpp"

#include <gtest/gtest.h>

namespace mbtest {
namespace {

constexpr int kStates = 20;

TEST(Kinematics, PinnedChainPositionsMatchHandGeometry) {
  // Tamaddoni pinned at the ankle (origin): phi1 = q0, phi2 = q0 + q1, phi3 = q0 + q1 + q2;
  // knee = l1 u(phi1), hip = knee + l2 u(phi2), head = hip + l3 u(phi3).
  const Model m(tamaddoniSpec(BaseType::fixed));
  Data d(m);
  std::mt19937 rng(1);
  for (int s = 0; s < kStates; ++s) {
    Eigen::VectorXd q, qd;
    randomState(m, rng, q, qd);
    const double p1 = q[0], p2 = q[0] + q[1], p3 = q[0] + q[1] + q[2];
    const Eigen::Vector2d knee(0.1 * std::cos(p1), 0.1 * std::sin(p1));
    const Eigen::Vector2d hip = knee + Eigen::Vector2d(0.1 * std::cos(p2), 0.1 * std::sin(p2));
    const Eigen::Vector2d head = hip + Eigen::Vector2d(0.1 * std::cos(p3), 0.1 * std::sin(p3));
    EXPECT_LT((pointPosition(m, d, q, m.pointIndex("knee")) - knee).norm(), 1e-15);
    EXPECT_LT((pointPosition(m, d, q, m.pointIndex("hip")) - hip).norm(), 1e-15);
    EXPECT_LT((pointPosition(m, d, q, m.pointIndex("head")) - head).norm(), 1e-15);
    const Eigen::Vector2d com = (0.2 * 0.05 / 0.1 * knee + 0.2 * (knee + 0.5 * (hip - knee)) +
                                 0.5 * (hip + 0.3 * (head - hip))) / 0.9;
    EXPECT_LT((centerOfMass(m, d, q) - com).norm(), 1e-15);
  }
}

// For every model, point and random state: J, Jdot qd, velocity against central differences.
TEST(Kinematics, PointJacobiansAndJdotQdMatchFiniteDifferences) {
  std::mt19937 rng(2);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m);
    Eigen::MatrixXd J(2, m.nv()), Jp(2, m.nv()), Jm(2, m.nv());
    for (int s = 0; s < kStates; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      for (int k = 0; k < m.numPoints(); ++k) {
        pointJacobian(m, d, q, k, J);
        for (int j = 0; j < m.nv(); ++j) {
          const Eigen::VectorXd e = Eigen::VectorXd::Unit(m.nv(), j);
          Data dd(m);
          const Eigen::VectorXd fd = centralDiff(
              [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return pointPosition(m, dd, x, k); }, q, e);
          EXPECT_LT((J.col(j) - fd).norm(), 1e-7) << name << " point " << k << " col " << j;
        }
        EXPECT_LT((pointVelocity(m, d, q, qd, k) - J * qd).norm(), 1e-12) << name;
        // Jdot qd = d/dt (J) qd along q(t) = q + t qd.
        const double e = 1e-5;
        pointJacobian(m, d, q + e * qd, k, Jp);
        pointJacobian(m, d, q - e * qd, k, Jm);
        const Eigen::Vector2d fd = (Jp - Jm) / (2 * e) * qd;
        EXPECT_LT((pointJdotQd(m, d, q, qd, k) - fd).norm(), 1e-7) << name << " point " << k;
      }
    }
  }
}

TEST(Kinematics, CenterOfMassJacobianAndJdotQdMatchFiniteDifferences) {
  std::mt19937 rng(3);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m), dd(m);
    Eigen::MatrixXd J(2, m.nv()), Jp(2, m.nv()), Jm(2, m.nv());
    for (int s = 0; s < kStates; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      centerOfMassJacobian(m, d, q, J);
      auto com = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return centerOfMass(m, dd, x); };
      for (int j = 0; j < m.nv(); ++j)
        EXPECT_LT((J.col(j) - centralDiff(com, q, Eigen::VectorXd::Unit(m.nv(), j))).norm(), 1e-7) << name;
      EXPECT_LT((centerOfMassVelocity(m, d, q, qd) - centralDiff(com, q, qd)).norm(), 1e-7) << name;
      const double e = 1e-5;
      centerOfMassJacobian(m, d, q + e * qd, Jp);
      centerOfMassJacobian(m, d, q - e * qd, Jm);
      EXPECT_LT((centerOfMassJdotQd(m, d, q, qd) - (Jp - Jm) / (2 * e) * qd).norm(), 1e-7) << name;
    }
  }
}

TEST(Kinematics, LinkAngularJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Eigen::MatrixXd Jw(1, m.nv());
    Eigen::VectorXd q, qd;
    randomState(m, rng, q, qd);
    for (int i = 0; i < m.numLinks(); ++i) {
      linkAngularJacobian(m, i, Jw);
      const Eigen::VectorXd fd = centralDiff(
          [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return linkAngles(m, x).segment<1>(i); }, q, qd);
      EXPECT_NEAR((Jw * qd)(0), fd[0], 1e-9) << name << " link " << i;
    }
  }
}

TEST(Kinematics, AngularMomentumAboutComMatchesFiniteDifferenceVelocities) {
  // L = sum I_i omega_i + m_i (c_i - c) x (v_i - v_c), velocities by differences of FK.
  std::mt19937 rng(5);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m);
    for (int s = 0; s < 5; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const int n = m.numLinks();
      const Eigen::VectorXd x = comsAndAngles(m, q);
      const Eigen::VectorXd v = centralDiff([&](const Eigen::VectorXd& y) { return comsAndAngles(m, y); }, q, qd);
      Eigen::Vector2d c = Eigen::Vector2d::Zero(), vc = Eigen::Vector2d::Zero();
      for (int i = 0; i < n; ++i) {
        c += m.link(i).mass * x.segment<2>(2 * i) / m.totalMass();
        vc += m.link(i).mass * v.segment<2>(2 * i) / m.totalMass();
      }
      double L = 0.0;
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d r = x.segment<2>(2 * i) - c, u = v.segment<2>(2 * i) - vc;
        L += m.link(i).inertia * v[2 * n + i] + m.link(i).mass * (r.x() * u.y() - r.y() * u.x());
      }
      EXPECT_NEAR(angularMomentumAboutCom(m, d, q, qd), L, 1e-8 * (1.0 + std::abs(L))) << name;
      // The momentum row from positions alone gives the same L for these rates (to the
      // differences' accuracy), and the velocity kinematics' L to rounding.
      const double La = angularMomentumMatrixAboutCom(m, d, q).dot(qd);
      EXPECT_NEAR(La, L, 1e-8 * (1.0 + std::abs(L))) << name;
      EXPECT_NEAR(La, angularMomentumAboutCom(m, d, q, qd), 1e-12 * (1.0 + std::abs(L))) << name;
    }
  }
}

TEST(Kinematics, AbsoluteAngleMapsRoundTripAndFollowTheConvention) {
  const Model m(tamaddoniSpec(BaseType::fixed));
  // Convention: theta = -(phi - pi/2), clockwise from the upward vertical. All links upright
  // (phi = pi/2 for each): q = (pi/2, 0, 0) gives theta = 0.
  const Eigen::VectorXd up = Eigen::Vector3d(kPi / 2, 0.0, 0.0);
  EXPECT_LT(absoluteAngles(m, up).norm(), 1e-15);
  // Tamaddoni Table 2 initial posture (shank 0, thigh -pi/6, torso pi/8): the knee joint
  // angle is the difference of the absolute link angles with the sign flipped back.
  const Eigen::VectorXd theta = Eigen::Vector3d(0.0, -kPi / 6, kPi / 8);
  const Eigen::VectorXd q = configurationFromAbsolute(m, theta);
  EXPECT_NEAR(q[0], kPi / 2, 1e-15);
  EXPECT_NEAR(q[1], kPi / 6, 1e-15);
  EXPECT_NEAR(q[2], -kPi / 8 - kPi / 6, 1e-15);
  EXPECT_LT((absoluteAngles(m, q) - theta).norm(), 1e-15);
  const Eigen::VectorXd thetadot = Eigen::Vector3d(5.6, -3.0, -1.0);
  const Eigen::VectorXd qd = velocityFromAbsolute(m, thetadot);
  EXPECT_LT((absoluteRates(m, qd) - thetadot).norm(), 1e-14);
  EXPECT_LT((absoluteAngleMap(m) * qd - thetadot).norm(), 1e-14);
  // theta = A q + b with constant b.
  const Eigen::MatrixXd A = absoluteAngleMap(m);
  const Eigen::VectorXd b = absoluteAngles(m, q) - A * q;
  const Eigen::VectorXd q2 = q + Eigen::Vector3d(0.3, -0.1, 0.7);
  EXPECT_LT((absoluteAngles(m, q2) - (A * q2 + b)).norm(), 1e-14);

  // Floating base: the root origin and its velocity round-trip too.
  const Model f(garofaloFloatingSpec());
  std::mt19937 rng(6);
  Eigen::VectorXd qf, qdf;
  randomState(f, rng, qf, qdf);
  const Eigen::VectorXd back = configurationFromAbsolute(f, absoluteAngles(f, qf), qf.head<2>());
  EXPECT_LT((back - qf).norm(), 1e-14);
  EXPECT_LT((velocityFromAbsolute(f, absoluteRates(f, qdf), qdf.head<2>()) - qdf).norm(), 1e-14);
}

TEST(Kinematics, JointAndTorqueLimitChecks) {
  ModelSpec s = tamaddoniSpec(BaseType::fixed);
  s.links[1].q_min = -0.5;
  s.links[1].q_max = 0.5;
  s.links[2].tau_min = -2.0;
  s.links[2].tau_max = 3.0;
  const Model m(s);
  EXPECT_EQ(firstJointLimitViolation(m, Eigen::Vector3d(10.0, 0.4, -9.0)), -1);
  EXPECT_EQ(firstJointLimitViolation(m, Eigen::Vector3d(0.0, 0.6, 0.0)), 1);
  EXPECT_EQ(firstJointLimitViolation(m, Eigen::Vector3d(0.0, 0.6, 0.0), 0.2), -1);
  EXPECT_EQ(firstJointLimitViolation(m, Eigen::Vector3d(0.0, std::nan(""), 0.0)), 1);
  EXPECT_EQ(firstTorqueLimitViolation(m, Eigen::Vector2d(100.0, 2.9)), -1);
  EXPECT_EQ(firstTorqueLimitViolation(m, Eigen::Vector2d(0.0, -2.5)), 1);
}

}  // namespace
}  // namespace mbtest
