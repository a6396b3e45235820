// The 5-DOF biped of Garofalo-Ott (issue 9 items 4-8). The pinned single-support model and the
// double-support reduced dynamics (eq 11) are checked against the floating model of
// data/models/garofalo5.json with point contacts (multibody's constrained forward
// dynamics and impact map); the controllers against their closed-loop claims, evaluated by the
// multibody forward dynamics and by Boost.Odeint integration; and the walks for faults and the
// energy law of eq (15).

#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/execution/robots/garofalo5_control.hpp>
#include <slipstep/execution/robots/garofalo5_model.hpp>
#include <slipstep/execution/robots/garofalo5_walk.hpp>

#include <gtest/gtest.h>

#include <deque>

#include <boost/numeric/odeint.hpp>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;

const slipstep::multibody::Robot& garofalo() {
  static const slipstep::multibody::Robot m = loadModelFile(std::string(SLIPSTEP_DATA_DIR) + "/models/garofalo5.json");
  return m;
}
const garofalo5::Model& biped() {
  static const garofalo5::Model b(garofalo().model);
  return b;
}

// Floating-model absolute accelerations of the links, in the order [trunk, thigh_l, shank_l,
// thigh_r, shank_r] (by name).
Eigen::Matrix<double, 5, 1> floatingAbsolute(const Eigen::VectorXd& qddf) {
  const Model& f = garofalo().model;
  const Eigen::VectorXd a = absoluteRates(f, qddf);
  const std::array<const char*, 5> names{"trunk", "thigh_l", "shank_l", "thigh_r", "shank_r"};
  Eigen::Matrix<double, 5, 1> out;
  for (int k = 0; k < 5; ++k) out[k] = a[f.linkIndex(names[k])];
  return out;
}

// Floating-model motor torques (actuated order of the file) from the canonical vector
// [ankle_l, ankle_r, hip_l, knee_l, hip_r, knee_r].
Eigen::VectorXd floatingMotorTorques(const Eigen::Matrix<double, 6, 1>& c) {
  const Model& f = garofalo().model;
  Eigen::VectorXd u(f.nu());
  const std::vector<int>& dofs = f.actuatedDofs();
  for (int k = 0; k < f.nu(); ++k) {
    for (int i = 1; i < f.numLinks(); ++i) {
      if (f.jointDof(i) != dofs[k]) continue;
      const std::string& n = f.link(i).name;
      u[k] = n == "thigh_l" ? c[2] : n == "shank_l" ? c[3] : n == "thigh_r" ? c[4] : c[5];
    }
  }
  return u;
}

// A plausible walking configuration of the pinned model plus a random perturbation.
Eigen::VectorXd randomPosture(int stance, std::mt19937& rng, double spread = 0.2) {
  std::uniform_real_distribution<double> u(-spread, spread);
  Eigen::Matrix<double, 5, 1> th;
  th << 0.0, 0.2, -0.1, -0.25, -0.6;  // trunk, thigh_l, shank_l, thigh_r, shank_r
  for (int k = 0; k < 5; ++k) th[k] += u(rng);
  return biped().pinnedFromAbsolute(stance, th);
}
Eigen::VectorXd randomVector(int n, std::mt19937& rng, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  Eigen::VectorXd v(n);
  for (int k = 0; k < n; ++k) v[k] = u(rng);
  return v;
}

TEST(BipedModel, PinnedSingleSupportMatchesFloatingWithOneContact) {
  std::mt19937 rng(11);
  for (int stance = 0; stance < 2; ++stance) {
    const Model& P = biped().pinned(stance);
    Data d(P);
    Data df(garofalo().model);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = randomPosture(stance, rng), qd = randomVector(5, rng, 2.0);
      Eigen::VectorXd tau = randomVector(5, rng, 80.0);
      tau[garofalo5::Model::kAnkle] = 0.0;  // a point foot on the floating model has no ankle
      ASSERT_EQ(forwardDynamics(P, d, q, qd, tau), DynamicsStatus::ok);
      const Eigen::VectorXd qdd = d.qdd;
      Eigen::VectorXd qf, qdf;
      biped().toFloating(stance, Eigen::Vector2d(0.3, 0.0), q, qd, qf, qdf);
      const int active[1] = {garofalo().model.contactIndex(stance == 0 ? "foot_l" : "foot_r")};
      const Eigen::VectorXd u = floatingMotorTorques(biped().canonicalTorques(stance, tau));
      const Eigen::VectorXd gen = garofalo().model.actuationMatrix() * u;
      ASSERT_EQ(constrainedForwardDynamics(garofalo().model, df, qf, qdf, gen, ContactSet(active, 1)),
                DynamicsStatus::ok);
      const Eigen::Matrix<double, 5, 1> a_pinned = biped().absoluteRates(stance, qdd);
      const Eigen::Matrix<double, 5, 1> a_float = floatingAbsolute(df.qdd);
      EXPECT_LT((a_pinned - a_float).lpNorm<Eigen::Infinity>(), 1e-8) << "stance " << stance;
      // Same CoM and energy in both descriptions.
      EXPECT_NEAR(kineticEnergy(P, d, q, qd) + potentialEnergy(P, d, q),
                  kineticEnergy(garofalo().model, df, qf, qdf) + potentialEnergy(garofalo().model, df, qf), 1e-9);
    }
  }
}

TEST(BipedModel, ReducedDoubleSupportDynamicsMatchesTwoPointContacts) {
  std::mt19937 rng(12);
  for (int stance = 0; stance < 2; ++stance) {
    const Model& P = biped().pinned(stance);
    Data d(P), d2(P);
    Data df(garofalo().model);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = randomPosture(stance, rng);
      garofalo5::ReducedDynamics rd0 = garofalo5::reducedDynamics(P, d, q, Eigen::VectorXd::Zero(5));
      ASSERT_TRUE(rd0.ok);
      // Velocities consistent with the held front foot: qd = Gamma qd_a (eq 10).
      const Eigen::VectorXd qd = rd0.Gamma * randomVector(3, rng, 1.5);
      const garofalo5::ReducedDynamics rd = garofalo5::reducedDynamics(P, d, q, qd);
      ASSERT_TRUE(rd.ok);
      EXPECT_LT((rd.Jc * qd).norm(), 1e-12);
      Eigen::VectorXd tau = randomVector(5, rng, 80.0);
      tau[garofalo5::Model::kAnkle] = 0.0;
      const Eigen::VectorXd qdd = garofalo5::reducedForwardDynamics(rd, tau);
      // (a) the pinned model's own KKT solve with the swing foot contact.
      const int c0[1] = {0};
      ASSERT_EQ(constrainedForwardDynamics(P, d2, q, qd, tau, ContactSet(c0, 1)), DynamicsStatus::ok);
      const double scale = std::max(1.0, qdd.lpNorm<Eigen::Infinity>());
      EXPECT_LT((qdd - d2.qdd).lpNorm<Eigen::Infinity>(), 1e-10 * scale) << "|qdd| " << scale;
      // (b) the floating model with both point feet held.
      Eigen::VectorXd qf, qdf;
      biped().toFloating(stance, Eigen::Vector2d(-0.2, 0.0), q, qd, qf, qdf);
      const int both[2] = {garofalo().model.contactIndex("foot_l"), garofalo().model.contactIndex("foot_r")};
      const Eigen::VectorXd gen =
          garofalo().model.actuationMatrix() * floatingMotorTorques(biped().canonicalTorques(stance, tau));
      ASSERT_EQ(constrainedForwardDynamics(garofalo().model, df, qf, qdf, gen, ContactSet(both, 2)),
                DynamicsStatus::ok);
      EXPECT_LT((biped().absoluteRates(stance, qdd) - floatingAbsolute(df.qdd)).lpNorm<Eigen::Infinity>(),
                1e-10 * scale);
      // Eq (11)'s structure: M_a = Gamma^T M Gamma symmetric positive definite.
      EXPECT_LT((rd.Ma - rd.Ma.transpose()).norm(), 1e-12 * std::max(1.0, rd.Ma.norm()));
      EXPECT_GT(rd.Ma.llt().info() == Eigen::Success ? 1 : 0, 0);
    }
  }
}

TEST(BipedModel, ImpactMapKillsFootVelocityAndLosesEq6Energy) {
  std::mt19937 rng(13);
  for (int stance = 0; stance < 2; ++stance) {
    const Model& P = biped().pinned(stance);
    Data d(P);
    Data df(garofalo().model);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = randomPosture(stance, rng), qd = randomVector(5, rng, 2.0);
      const garofalo5::ImpactMap im = garofalo5::swingImpact(P, d, q, qd);
      Eigen::MatrixXd Jc(2, 5);
      pointJacobian(P, d, q, garofalo5::Model::kFootSwing, Jc);
      EXPECT_LT((Jc * im.qd_plus).norm(), 1e-12);  // eq (4)
      const double loss = kineticEnergy(P, d, q, qd) - kineticEnergy(P, d, q, im.qd_plus);
      EXPECT_NEAR(im.energy_lost, loss, 1e-9 * std::max(1.0, loss));  // eq (6)
      EXPECT_GE(im.energy_lost, 0.0);
      // The floating model with both feet held at the impact: same post-impact motion.
      Eigen::VectorXd qf, qdf;
      biped().toFloating(stance, Eigen::Vector2d::Zero(), q, qd, qf, qdf);
      const int both[2] = {garofalo().model.contactIndex("foot_l"), garofalo().model.contactIndex("foot_r")};
      const ImpactResult fr = impactMap(garofalo().model, df, qf, qdf, ContactSet(both, 2));
      ASSERT_EQ(fr.status, DynamicsStatus::ok);
      EXPECT_LT((biped().absoluteRates(stance, im.qd_plus) - floatingAbsolute(fr.qd_plus)).lpNorm<Eigen::Infinity>(),
                1e-9);
      EXPECT_NEAR(im.energy_lost, fr.energy_lost, 1e-9 * std::max(1.0, loss));
    }
  }
}

TEST(BipedModel, StanceSwitchKeepsThePhysicalState) {
  std::mt19937 rng(14);
  const Model& L = biped().pinned(garofalo5::kLeft);
  const Model& R = biped().pinned(garofalo5::kRight);
  Data dl(L), dr(R);
  const Eigen::VectorXd q = randomPosture(garofalo5::kLeft, rng);
  const garofalo5::ReducedDynamics rd = garofalo5::reducedDynamics(L, dl, q, Eigen::VectorXd::Zero(5));
  ASSERT_TRUE(rd.ok);
  const Eigen::VectorXd qd = rd.Gamma * randomVector(3, rng, 1.0);  // the right foot at rest
  const Eigen::Vector2d foot_r = pointPosition(L, dl, q, garofalo5::Model::kFootSwing);
  const Eigen::VectorXd q2 = biped().pinnedFromAbsolute(garofalo5::kRight, biped().absoluteAngles(garofalo5::kLeft, q));
  const Eigen::VectorXd qd2 = biped().pinnedRatesFromAbsolute(garofalo5::kRight, biped().absoluteRates(garofalo5::kLeft, qd));
  EXPECT_LT((centerOfMass(L, dl, q) - (centerOfMass(R, dr, q2) + foot_r)).norm(), 1e-12);
  EXPECT_LT((pointPosition(R, dr, q2, garofalo5::Model::kFootSwing) + foot_r).norm(), 1e-12);  // left foot at (0,0)
  EXPECT_NEAR(kineticEnergy(L, dl, q, qd), kineticEnergy(R, dr, q2, qd2), 1e-10);
  EXPECT_LT((centerOfMassVelocity(L, dl, q, qd) - centerOfMassVelocity(R, dr, q2, qd2)).norm(), 1e-12);
  EXPECT_LT((biped().absoluteRates(garofalo5::kRight, qd2) - biped().absoluteRates(garofalo5::kLeft, qd)).norm(), 1e-12);
}

TEST(BipedModel, Eq27KeepsReducedTorquesAndIsWeightedMinimumNorm) {
  std::mt19937 rng(15);
  const Model& P = biped().pinned(0);
  Data d(P);
  const Eigen::VectorXd q = randomPosture(0, rng);
  const garofalo5::ReducedDynamics rd = garofalo5::reducedDynamics(P, d, q, Eigen::VectorXd::Zero(5));
  ASSERT_TRUE(rd.ok);
  Eigen::Matrix<double, 5, 1> w;
  w << 100.0, 1.0, 2.0, 1.0, 3.0;
  const Eigen::Vector3d tau_a = randomVector(3, rng, 100.0);
  const Eigen::Matrix<double, 5, 1> tau_d = randomVector(5, rng, 50.0);
  const Eigen::Matrix<double, 5, 1> t1 = garofalo5::redistributeTorques(rd.Gamma, tau_a, w, tau_d);
  EXPECT_LT((rd.Gamma.transpose() * t1 - tau_a).norm(), 1e-10);
  const Eigen::Matrix<double, 5, 1> t0 = garofalo5::redistributeTorques(rd.Gamma, tau_a, w, Eigen::Matrix<double, 5, 1>::Zero());
  EXPECT_LT((rd.Gamma.transpose() * t0 - tau_a).norm(), 1e-10);
  // Every other solution t0 + J_c^T mu (the null space of Gamma^T) has a larger W-norm.
  auto wnorm = [&](const Eigen::Matrix<double, 5, 1>& t) { return t.dot(w.asDiagonal() * t); };
  for (int k = 0; k < 20; ++k) {
    const Eigen::Matrix<double, 5, 1> other = t0 + rd.Jc.transpose() * randomVector(2, rng, 10.0);
    EXPECT_LT((rd.Gamma.transpose() * other - tau_a).norm(), 1e-9);
    EXPECT_GT(wnorm(other), wnorm(t0));
  }
}

TEST(BipedControl, ParseAndPrintControllerKind) {
  EXPECT_EQ(garofalo5::controllerKindFromString("multi_priority"), garofalo5::ControllerKind::multi_priority);
  EXPECT_EQ(toString(*garofalo5::controllerKindFromString("feedback_linearisation")), "feedback_linearisation");
  EXPECT_FALSE(garofalo5::controllerKindFromString("pid").has_value());
}

TEST(BipedControl, SwingSplineInterpolatesWithC2Continuity) {
  const garofalo5::SwingSpline s({-0.3, 0.0, 0.12}, {Eigen::Vector2d(-0.5, -0.9), Eigen::Vector2d(0.0, -0.85),
                                                 Eigen::Vector2d(0.36, -0.93)},
                           Eigen::Vector2d(1.0, -0.2), Eigen::Vector2d::Zero());
  Eigen::Vector2d p, dp, ddp, pa, dpa, ddpa, pb, dpb, ddpb;
  s.evaluate(-0.3, p, dp, ddp);
  EXPECT_LT((p - Eigen::Vector2d(-0.5, -0.9)).norm(), 1e-14);
  EXPECT_LT((dp - Eigen::Vector2d(1.0, -0.2)).norm(), 1e-12);
  s.evaluate(0.12 - 1e-12, p, dp, ddp);
  EXPECT_LT((p - Eigen::Vector2d(0.36, -0.93)).norm(), 1e-9);
  EXPECT_LT(dp.norm(), 1e-9);
  s.evaluate(-1e-9, pa, dpa, ddpa);
  s.evaluate(1e-9, pb, dpb, ddpb);
  EXPECT_LT((pa - pb).norm(), 1e-8);
  EXPECT_LT((dpa - dpb).norm(), 1e-7);
  EXPECT_LT((ddpa - ddpb).norm(), 1e-6);
  // Derivatives against central differences.
  const double b = 0.05, h = 1e-6;
  s.evaluate(b, p, dp, ddp);
  s.evaluate(b + h, pa, dpa, ddpa);
  s.evaluate(b - h, pb, dpb, ddpb);
  EXPECT_LT((dp - (pa - pb) / (2 * h)).norm(), 1e-7);
  EXPECT_LT((ddp - (dpa - dpb) / (2 * h)).norm(), 1e-6);
}

struct ClosedLoopCase {
  garofalo5::Phase phase;
  Eigen::VectorXd q, qd;
};

// A single-support state near the VLO start with perturbed swing foot and trunk.
ClosedLoopCase singleSupportCase(std::mt19937& rng) {
  const BipedalSlipParams slip;
  garofalo5::WalkOptions o;
  o.initial_height = 0.979;
  o.initial_velocity_angle = 0.0;
  const garofalo5::InitialState init = garofalo5::vloInitialState(biped(), slip, o);
  EXPECT_TRUE(init.ok);
  ClosedLoopCase c;
  c.phase.stance = garofalo5::kLeft;
  Data d(biped().pinned(0));
  c.phase.swing = garofalo5::makeSwingSpline(biped().pinned(0), d, slip, o.gains, init.q, init.qd);
  c.q = init.q + randomVector(5, rng, 0.03);
  c.qd = init.qd + randomVector(5, rng, 0.2);
  return c;
}

TEST(BipedControl, FeedbackLinearisationGivesTheSlipCoMAcceleration) {
  std::mt19937 rng(21);
  const BipedalSlipParams slip;
  const garofalo5::ControlGains gains;
  const Model& P = biped().pinned(0);
  Data d(P), dd(P);
  for (int trial = 0; trial < 10; ++trial) {
    const double k_E = 3.0, e_d = 830.0;
    // Single support.
    ClosedLoopCase c = singleSupportCase(rng);
    const garofalo5::ControlOutput out = garofalo5::computeControl(biped(), d, garofalo5::ControllerKind::feedback_linearisation, slip, gains,
                                                                   k_E, e_d, c.phase, c.q, c.qd);
    ASSERT_TRUE(out.ok);
    ASSERT_EQ(forwardDynamics(P, dd, c.q, c.qd, out.tau), DynamicsStatus::ok);
    Eigen::MatrixXd JG(2, 5);
    centerOfMassJacobian(P, dd, c.q, JG);
    const Eigen::Vector2d aG = JG * dd.qdd + centerOfMassJdotQd(P, dd, c.q, c.qd);
    const Eigen::Vector2d xG = centerOfMass(P, dd, c.q), vG = centerOfMassVelocity(P, dd, c.q, c.qd);
    const Eigen::Vector2d foot = c.phase.stance_foot_W;
    const Eigen::Vector2d a_slip = bipedalSlipAcceleration(slip, xG, vG, &foot, nullptr, k_E, e_d);
    EXPECT_LT((aG - a_slip).norm(), 1e-8);
    // Double support: the swing foot held where it is.
    garofalo5::Phase ds = c.phase;
    ds.double_support = true;
    ds.other_foot_W = pointPosition(P, dd, c.q, garofalo5::Model::kFootSwing);
    garofalo5::ReducedDynamics rd0 = garofalo5::reducedDynamics(P, d, c.q, Eigen::VectorXd::Zero(5));
    ASSERT_TRUE(rd0.ok);
    const Eigen::VectorXd qd_ds = rd0.Gamma * c.qd.head<3>();
    const garofalo5::ControlOutput o2 =
        garofalo5::computeControl(biped(), d, garofalo5::ControllerKind::feedback_linearisation, slip, gains, k_E, e_d, ds, c.q, qd_ds);
    ASSERT_TRUE(o2.ok);
    const int c0[1] = {0};
    ASSERT_EQ(constrainedForwardDynamics(P, dd, c.q, qd_ds, o2.tau, ContactSet(c0, 1)), DynamicsStatus::ok);
    const Eigen::Vector2d aG2 = JG * dd.qdd + centerOfMassJdotQd(P, dd, c.q, qd_ds);
    const Eigen::Vector2d vG2 = JG * qd_ds;
    // A leg acts in double support only while compressed (biped_control.cpp).
    const Eigen::Vector2d* fl = (xG - foot).norm() < slip.l0 ? &foot : nullptr;
    const Eigen::Vector2d* fr = (xG - ds.other_foot_W).norm() < slip.l0 ? &ds.other_foot_W : nullptr;
    const Eigen::Vector2d a_slip2 = bipedalSlipAcceleration(slip, xG, vG2, fl, fr, k_E, e_d);
    EXPECT_LT((aG2 - a_slip2).norm(), 1e-8);
    // Eq (27) kept the reduced torques.
    EXPECT_LT((rd0.Gamma.transpose() * o2.tau - o2.tau_a).norm(), 1e-8 * std::max(1.0, o2.tau_a.norm()));
  }
}

// Closed-loop integration (Boost.Odeint, adaptive Dormand-Prince) of the single support with a
// fixed phase: the swing-foot error xi and the trunk angle must follow e'' + kd e' + kp e = 0.
TEST(BipedControl, FeedbackLinearisationErrorsDecayAsDesigned) {
  std::mt19937 rng(22);
  const BipedalSlipParams slip;
  const garofalo5::ControlGains gains;
  const Model& P = biped().pinned(0);
  Data d(P), dd(P);
  ClosedLoopCase c = singleSupportCase(rng);
  using State = std::vector<double>;
  auto rhs = [&](const State& x, State& dx, double) {
    Eigen::VectorXd q(5), qd(5);
    for (int k = 0; k < 5; ++k) { q[k] = x[k]; qd[k] = x[5 + k]; }
    const garofalo5::ControlOutput o =
        garofalo5::computeControl(biped(), d, garofalo5::ControllerKind::feedback_linearisation, slip, gains, 0.0, 824.0, c.phase, q, qd);
    (void)forwardDynamics(P, dd, q, qd, o.tau);
    for (int k = 0; k < 5; ++k) { dx[k] = qd[k]; dx[5 + k] = dd.qdd[k]; }
  };
  State x(10);
  for (int k = 0; k < 5; ++k) { x[k] = c.q[k]; x[5 + k] = c.qd[k]; }
  const garofalo5::Tasks t0 = garofalo5::computeTasks(P, d, c.phase, c.q, c.qd);
  ASSERT_GT(t0.xi.norm(), 1e-3);
  ASSERT_GT(std::abs(t0.trunk), 1e-3);
  const double T = 0.1;
  namespace odeint = boost::numeric::odeint;
  odeint::integrate_adaptive(odeint::make_controlled<odeint::runge_kutta_dopri5<State>>(1e-11, 1e-11), rhs, x, 0.0,
                             T, 1e-4);
  Eigen::VectorXd q(5), qd(5);
  for (int k = 0; k < 5; ++k) { q[k] = x[k]; qd[k] = x[5 + k]; }
  const garofalo5::Tasks t1 = garofalo5::computeTasks(P, d, c.phase, q, qd);
  // Hand solution of e'' + kd e' + kp e = 0 (critically damped: kd^2 = 4 kp): e = (e0 + (e0' + w e0) t) e^{-w t}.
  auto crit = [&](double kp, double kd, double e0, double ed0) {
    const double w = kd / 2.0;
    EXPECT_NEAR(kd * kd, 4.0 * kp, 1e-9);
    return (e0 + (ed0 + w * e0) * T) * std::exp(-w * T);
  };
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(t1.xi[k], crit(gains.fl_kp_swing, gains.fl_kd_swing, t0.xi[k], t0.xi_rate[k]), 1e-7);
  EXPECT_NEAR(t1.trunk, crit(gains.fl_kp_trunk, gains.fl_kd_trunk, t0.trunk, t0.trunk_rate), 1e-7);
  EXPECT_LT(t1.xi.norm(), 0.5 * t0.xi.norm());
}

TEST(BipedControl, MultiPriorityNullSpaceTorquesProduceNoCoMAcceleration) {
  std::mt19937 rng(23);
  const BipedalSlipParams slip;
  const garofalo5::ControlGains gains;
  const Model& P = biped().pinned(0);
  Data d(P), dd(P);
  for (int trial = 0; trial < 10; ++trial) {
    ClosedLoopCase c = singleSupportCase(rng);
    const garofalo5::ControlOutput o =
        garofalo5::computeControl(biped(), d, garofalo5::ControllerKind::multi_priority, slip, gains, 2.0, 824.0, c.phase, c.q, c.qd);
    ASSERT_TRUE(o.ok);
    ASSERT_GT(o.tau_null.norm(), 1.0);  // the PD tasks do act
    Eigen::MatrixXd JG(2, 5);
    centerOfMassJacobian(P, dd, c.q, JG);
    ASSERT_EQ(forwardDynamics(P, dd, c.q, c.qd, o.tau), DynamicsStatus::ok);
    const Eigen::Vector2d a1 = JG * dd.qdd;
    const Eigen::VectorXd without = o.tau - o.tau_null;
    ASSERT_EQ(forwardDynamics(P, dd, c.q, c.qd, without), DynamicsStatus::ok);
    const Eigen::Vector2d a0 = JG * dd.qdd;
    EXPECT_LT((a1 - a0).norm(), 1e-9 * std::max(1.0, a1.norm()));
    // tau_G = J_G^T (f + m Delta g) (eq 22): the remainder without singularity torques.
    const Eigen::Vector2d xG = centerOfMass(P, dd, c.q), vG = centerOfMassVelocity(P, dd, c.q, c.qd);
    const Eigen::Vector2d foot = Eigen::Vector2d::Zero();
    const double e = bipedalSlipEnergy(slip, xG, vG, &foot, nullptr);
    const Eigen::Vector2d F = legSpringForce(slip, xG, foot) + slip.mass * virtualGravityTerm(slip, vG, 2.0, 824.0, e);
    const double ll = biped().thighLength() * biped().shankLength();
    const bool sa = ll * std::abs(std::sin(c.q[1])) <= gains.sa_m0 || ll * std::abs(std::sin(c.q[4])) <= gains.sa_m0;
    if (!sa) EXPECT_LT((without - JG.transpose() * F).norm(), 1e-9 * F.norm());
  }
}

TEST(BipedWalk, InvalidOptionsAreRejectedWithTheField) {
  const BipedalSlipParams slip;
  garofalo5::WalkOptions o;
  o.k_E = -1.0;
  try {
    (void)garofalo5::simulateWalk(garofalo().model, slip, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("k_E:", 0), 0u) << e.what();
  }
  o = garofalo5::WalkOptions{};
  o.steps = 0;
  EXPECT_THROW((void)garofalo5::simulateWalk(garofalo().model, slip, o), std::invalid_argument);
  o = garofalo5::WalkOptions{};
  o.dt = 0.0;
  EXPECT_THROW((void)garofalo5::simulateWalk(garofalo().model, slip, o), std::invalid_argument);
}

const garofalo5::WalkResult& walk(garofalo5::ControllerKind kind, double k_E, bool push, int steps = 30) {
  // A deque: references handed out stay valid when later runs are added.
  static std::deque<std::pair<std::string, garofalo5::WalkResult>> cache;
  const std::string key = std::string(toString(kind)) + std::to_string(k_E) + (push ? "p" : "") + std::to_string(steps);
  for (const auto& [k, r] : cache)
    if (k == key) return r;
  garofalo5::WalkOptions o;
  o.controller = kind;
  o.k_E = k_E;
  o.steps = steps;
  o.record_dt = 1e-3;
  if (push) o.pushes.push_back(garofalo5::Push{3.0, 0.1, Eigen::Vector2d(100.0, 0.0)});
  cache.emplace_back(key, garofalo5::simulateWalk(garofalo().model, BipedalSlipParams{}, o));
  return cache.back().second;
}

void expectWalked(const garofalo5::WalkResult& r, int steps) {
  EXPECT_TRUE(r.ok) << r.fault << " at " << r.fault_time;
  EXPECT_EQ(r.steps_completed, steps);
  EXPECT_GE(r.min_normal_force, -1e-6 * 80.0 * 9.81);
  EXPECT_LE(r.peak_friction_ratio, 1.0);
  EXPECT_TRUE(r.peak_torque.allFinite());
  for (const garofalo5::WalkSample& s : r.samples) ASSERT_TRUE(s.tau.allFinite() && s.com.allFinite());
}

TEST(BipedWalk, FeedbackLinearisationWalks30Steps) {
  const garofalo5::WalkResult& r = walk(garofalo5::ControllerKind::feedback_linearisation, 5.0, false);
  expectWalked(r, 30);
  const garofalo5::WalkResult& p = walk(garofalo5::ControllerKind::feedback_linearisation, 5.0, true);
  expectWalked(p, 30);
  std::printf("FL k_E=5: last VLO h = %.4f m, angle = %.4f rad; pushed: %.4f, %.4f\n", r.vlo.back().height,
              r.vlo.back().velocity_angle, p.vlo.back().height, p.vlo.back().velocity_angle);
}

TEST(BipedWalk, MultiPriorityWalks30Steps) {
  const garofalo5::WalkResult& r = walk(garofalo5::ControllerKind::multi_priority, 5.0, false);
  expectWalked(r, 30);
  const garofalo5::WalkResult& p = walk(garofalo5::ControllerKind::multi_priority, 5.0, true);
  expectWalked(p, 30);
  std::printf("MP k_E=5: last VLO h = %.4f m, angle = %.4f rad; pushed: %.4f, %.4f\n", r.vlo.back().height,
              r.vlo.back().velocity_angle, p.vlo.back().height, p.vlo.back().velocity_angle);
}

// Eq (15) with the exact closed loop of feedback linearisation: between impacts the SLIP energy
// error decays as exp(-k_E t); with k_E = 0 it stays, and the impacts lower it step by step.
TEST(BipedWalk, EnergyErrorDecaysWithTimeConstantOneOverKE) {
  const double k_E = 5.0, e_d = BipedalSlipParams{}.energy;
  const garofalo5::WalkResult& r = walk(garofalo5::ControllerKind::feedback_linearisation, k_E, false);
  ASSERT_TRUE(r.ok);
  ASSERT_GE(r.impacts.size(), 5u);
  int checked = 0;
  for (std::size_t i = 0; i + 1 < r.impacts.size(); ++i) {
    const double t0 = r.impacts[i].t, t1 = r.impacts[i + 1].t;
    const garofalo5::WalkSample* ref = nullptr;
    double worst = 0.0;
    for (const garofalo5::WalkSample& s : r.samples) {
      if (s.t <= t0 + 1e-9 || s.t >= t1 - 1e-9) continue;
      if (ref == nullptr) { ref = &s; continue; }
      const double predicted = (ref->slip_energy - e_d) * std::exp(-k_E * (s.t - ref->t));
      worst = std::max(worst, std::abs((s.slip_energy - e_d) - predicted));
    }
    ASSERT_NE(ref, nullptr);
    EXPECT_GT(std::abs(ref->slip_energy - e_d), 0.3) << "impact " << i;  // there is an error to recover
    // RK4 at dt = 5e-4 s integrates the closed loop to about 1e-5 J here.
    EXPECT_LT(worst, 5e-5) << "impact " << i;
    ++checked;
  }
  EXPECT_GE(checked, 5);
  const garofalo5::WalkResult& z = walk(garofalo5::ControllerKind::feedback_linearisation, 0.0, false, 8);
  ASSERT_TRUE(z.ok) << z.fault;
  // k_E = 0: constant between impacts, lower after each.
  for (std::size_t i = 0; i + 1 < z.impacts.size(); ++i) {
    double lo = 1e300, hi = -1e300;
    for (const garofalo5::WalkSample& s : z.samples)
      if (s.t > z.impacts[i].t + 1e-9 && s.t < z.impacts[i + 1].t - 1e-9) {
        lo = std::min(lo, s.slip_energy);
        hi = std::max(hi, s.slip_energy);
      }
    EXPECT_LT(hi - lo, 5e-5);
  }
  for (std::size_t i = 1; i < z.vlo.size(); ++i) EXPECT_LT(z.vlo[i].energy, z.vlo[i - 1].energy - 0.1);
  EXPECT_LT(z.vlo.back().energy, e_d - 10.0);
}

}  // namespace

namespace {

TEST(BipedWalk, FaultsAreReportedNotThrown) {
  garofalo5::WalkOptions o;
  o.steps = 5;
  o.k_E = 5.0;
  o.pushes.push_back(garofalo5::Push{0.05, 0.1, Eigen::Vector2d(-3000.0, 0.0)});  // 300 N s backwards
  const garofalo5::WalkResult r = garofalo5::simulateWalk(garofalo().model, BipedalSlipParams{}, o);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.fault.empty());
  EXPECT_GT(r.fault_time, 0.05);
  EXPECT_LT(r.fault_time, 2.0);
  // The plain W-weighted minimum-norm split of eq (27) pulls on the front foot after touch-down.
  garofalo5::WalkOptions m;
  m.steps = 2;
  m.k_E = 5.0;
  m.gains.ds_spring_split = false;
  const garofalo5::WalkResult q = garofalo5::simulateWalk(garofalo().model, BipedalSlipParams{}, m);
  EXPECT_FALSE(q.ok);
  EXPECT_EQ(q.fault, "normal_force_negative");
  EXPECT_LT(q.min_normal_force, 0.0);
}

}  // namespace
