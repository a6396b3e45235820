// M, h, g, C against independent computations: the Hessian of a kinetic energy built from
// finite-difference link velocities, a hand derivation for the pinned 3-link chain, Lagrange's
// equations by finite differences, and the Mdot - 2C skew-symmetry.
#include "test_models.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace mbtest {
namespace {

constexpr int kRandomStates = 10;

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(10);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m);
    for (int s = 0; s < kRandomStates; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const Eigen::MatrixXd M = crba(m, d, q);
      EXPECT_LT((M - M.transpose()).norm(), 1e-14 * M.norm()) << name;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << name;
    }
  }
}

// T(qd) = 1/2 qd^T M qd is quadratic in qd, so polarisation gives M exactly from T values:
// M_ii = 2 T(e_i), M_ij = T(e_i + e_j) - T(e_i) - T(e_j).
TEST(Dynamics, MassMatrixIsTheHessianOfFiniteDifferenceKineticEnergy) {
  std::mt19937 rng(11);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m);
    for (int s = 0; s < 3; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const Eigen::MatrixXd M = crba(m, d, q);
      const int n = m.nv();
      Eigen::VectorXd Ti(n);
      for (int i = 0; i < n; ++i) Ti[i] = kineticEnergyFd(m, q, Eigen::VectorXd::Unit(n, i));
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const double Mij = i == j ? 2.0 * Ti[i]
                                    : kineticEnergyFd(m, q, Eigen::VectorXd::Unit(n, i) + Eigen::VectorXd::Unit(n, j)) -
                                          Ti[i] - Ti[j];
          EXPECT_NEAR(M(i, j), Mij, 1e-7 * (1.0 + M.diagonal().maxCoeff())) << name << " (" << i << "," << j << ")";
        }
      EXPECT_NEAR(kineticEnergy(m, d, q, qd), 0.5 * qd.dot(M * qd), 1e-12 * (1.0 + qd.dot(M * qd))) << name;
    }
  }
}

// Hand derivation, pinned 3-link chain (Tamaddoni Table 1) in absolute angles phi_i (from +x):
//   c_k = sum_{i<k} l_i u(phi_i) + d_k u(phi_k),    u(phi) = (cos phi, sin phi),
//   dc_k/dphi_i = l_i u'(phi_i) (i < k),  d_k u'(phi_k) (i = k),  0 (i > k),
//   u'(a) . u'(b) = cos(a - b), and T = sum 1/2 m_k |c_k'|^2 + 1/2 I_k phidot_k^2, so
//   D_ii = I_i + m_i d_i^2 + (sum_{k>i} m_k) l_i^2,
//   D_ij = D_ji = l_i (m_j d_j + (sum_{k>j} m_k) l_j) cos(phi_i - phi_j)   (i < j),
// (Tamaddoni eq 2 with the inertias restored, NOTES.md erratum). The relative coordinates are
// phi = A q with A lower-triangular ones, so M(q) = A^T D(phi) A.
TEST(Dynamics, PinnedThreeLinkMassMatrixMatchesHandDerivation) {
  const Model m(tamaddoniSpec(BaseType::fixed));
  Data d(m);
  const double ms[3] = {0.2, 0.2, 0.5}, I[3] = {0.02, 0.02, 0.1}, l[3] = {0.1, 0.1, 0.1}, dc[3] = {0.05, 0.05, 0.03};
  Eigen::Matrix3d A;
  A << 1, 0, 0, 1, 1, 0, 1, 1, 1;
  std::mt19937 rng(12);
  for (int s = 0; s < kRandomStates; ++s) {
    Eigen::VectorXd q, qd;
    randomState(m, rng, q, qd);
    const Eigen::Vector3d phi = A * q;
    Eigen::Matrix3d D;
    for (int i = 0; i < 3; ++i) {
      double above_i = 0.0;
      for (int k = i + 1; k < 3; ++k) above_i += ms[k];
      D(i, i) = I[i] + ms[i] * dc[i] * dc[i] + above_i * l[i] * l[i];
      for (int j = i + 1; j < 3; ++j) {
        double above_j = 0.0;
        for (int k = j + 1; k < 3; ++k) above_j += ms[k];
        D(i, j) = D(j, i) = l[i] * (ms[j] * dc[j] + above_j * l[j]) * std::cos(phi[i] - phi[j]);
      }
    }
    const Eigen::Matrix3d expected = A.transpose() * D * A;
    EXPECT_LT((crba(m, d, q) - expected).norm(), 1e-15) << "state " << s;
    // Gravity by hand: V = g sum m_k c_k.y, dV/dphi_i = g cos(phi_i) (m_i d_i + (sum_{k>i} m_k) l_i).
    Eigen::Vector3d G;
    for (int i = 0; i < 3; ++i) {
      double above = 0.0;
      for (int k = i + 1; k < 3; ++k) above += ms[k];
      G[i] = 9.81 * std::cos(phi[i]) * (ms[i] * dc[i] + above * l[i]);
    }
    EXPECT_LT((gravityForces(m, d, q) - A.transpose() * G).norm(), 1e-14) << "state " << s;
  }
}

TEST(Dynamics, GravityIsTheGradientOfPotentialEnergy) {
  std::mt19937 rng(13);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m), dd(m);
    for (int s = 0; s < kRandomStates; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const Eigen::VectorXd g = gravityForces(m, d, q);
      for (int j = 0; j < m.nv(); ++j) {
        const Eigen::VectorXd fd = centralDiff(
            [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, potentialEnergy(m, dd, x)); }, q,
            Eigen::VectorXd::Unit(m.nv(), j));
        EXPECT_NEAR(g[j], fd[0], 1e-7 * (1.0 + g.norm())) << name << " dof " << j;
      }
      // h at rest is gravity.
      EXPECT_LT((nonLinearEffects(m, d, q, Eigen::VectorXd::Zero(m.nv())) - g).norm(), 1e-12 * (1.0 + g.norm()));
    }
  }
}

// Mdot by central differences along qd; (Mdot - 2C) must be skew-symmetric, so in particular
// qd^T (Mdot - 2C) qd = 0.
TEST(Dynamics, MdotMinusTwoCIsSkewSymmetric) {
  std::mt19937 rng(14);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m);
    for (int s = 0; s < kRandomStates; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const double e = 1e-6;
      const Eigen::MatrixXd Mp = crba(m, d, q + e * qd);
      const Eigen::MatrixXd Mm = crba(m, d, q - e * qd);
      const Eigen::MatrixXd Mdot = (Mp - Mm) / (2 * e);
      const Eigen::MatrixXd C = coriolisMatrix(m, d, q, qd);
      const Eigen::MatrixXd S = Mdot - 2.0 * C;
      const double scale = 1.0 + Mdot.norm();
      EXPECT_NEAR(qd.dot(S * qd), 0.0, 1e-7 * scale * qd.squaredNorm()) << name;
      EXPECT_LT((S + S.transpose()).norm(), 1e-7 * scale) << name;
    }
  }
}

// Lagrange: h = Mdot qd - dT/dq + dV/dq, every term by finite differences with T from
// finite-difference link velocities; and the library's own h = C qd + g.
TEST(Dynamics, BiasForcesMatchLagrangeEquationsAndCoriolisPlusGravity) {
  std::mt19937 rng(15);
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m), dd(m);
    for (int s = 0; s < 4; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const int n = m.nv();
      const double e = 1e-5;
      // Copies: crba returns a reference to dd.M, overwritten by the next call.
      const Eigen::MatrixXd Mp = crba(m, dd, q + e * qd);
      const Eigen::MatrixXd Mm = crba(m, dd, q - e * qd);
      const Eigen::VectorXd Mdot_qd = (Mp - Mm) / (2 * e) * qd;
      Eigen::VectorXd dTdq(n), dVdq(n);
      for (int j = 0; j < n; ++j) {
        const Eigen::VectorXd ej = Eigen::VectorXd::Unit(n, j);
        dTdq[j] = (kineticEnergyFd(m, q + 1e-4 * ej, qd) - kineticEnergyFd(m, q - 1e-4 * ej, qd)) / 2e-4;
        dVdq[j] = (potentialEnergy(m, dd, q + e * ej) - potentialEnergy(m, dd, q - e * ej)) / (2 * e);
      }
      const Eigen::VectorXd expected = Mdot_qd - dTdq + dVdq;
      const Eigen::VectorXd h = nonLinearEffects(m, d, q, qd);
      EXPECT_LT((h - expected).norm(), 1e-5 * (1.0 + expected.norm())) << name;
      const Eigen::VectorXd Cqd_g = coriolisMatrix(m, d, q, qd) * qd + gravityForces(m, d, q);
      EXPECT_LT((nonLinearEffects(m, d, q, qd) - Cqd_g).norm(), 1e-12 * (1.0 + h.norm())) << name;
    }
  }
}

TEST(Dynamics, InverseAndForwardDynamicsAreConsistent) {
  std::mt19937 rng(16);
  std::normal_distribution<double> nd;
  for (const auto& named : allModels()) {  // not a structured binding: lambdas capture m (clang 14)
    const auto& name = named.name;
    const auto& m = named.model;
    Data d(m);
    for (int s = 0; s < kRandomStates; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      Eigen::VectorXd qdd(m.nv());
      for (auto& x : qdd) x = nd(rng);
      const Eigen::VectorXd M_qdd_h = crba(m, d, q) * qdd + nonLinearEffects(m, d, q, qd);
      const Eigen::VectorXd tau = rnea(m, d, q, qd, qdd);
      EXPECT_LT((tau - M_qdd_h).norm(), 1e-11 * (1.0 + tau.norm())) << name;
      ASSERT_EQ(forwardDynamics(m, d, q, qd, tau), DynamicsStatus::ok);
      EXPECT_LT((d.qdd - qdd).norm(), 1e-9 * (1.0 + qdd.norm())) << name;
    }
  }
}

// Far from the W origin (1 km along a terrain) the root-centred algorithms keep full precision.
TEST(Dynamics, TranslationInvariantFarFromOrigin) {
  const Model m(garofaloFloatingSpec());
  Data d(m);
  std::mt19937 rng(17);
  Eigen::VectorXd q, qd;
  randomState(m, rng, q, qd);
  const Eigen::MatrixXd M0 = crba(m, d, q);
  const Eigen::VectorXd h0 = nonLinearEffects(m, d, q, qd);
  Eigen::VectorXd far = q;
  far[0] += 1000.0;
  EXPECT_LT((crba(m, d, far) - M0).norm(), 1e-12 * M0.norm());
  EXPECT_LT((nonLinearEffects(m, d, far, qd) - h0).norm(), 1e-12 * h0.norm());
}

}  // namespace
}  // namespace mbtest
