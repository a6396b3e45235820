// Stance: the feedback-linearised CoM polar outputs obey e'' + Kd e' + Kp e = 0 (eq 24) along a
// full multibody simulation, and the CoM follows the SLIP references (the active closed form
// re-initialised at touch-down; the passive spring-mass of eq 10).
#include "hop_cycle.hpp"

#include <gtest/gtest.h>

using namespace trk;

namespace {

constexpr double kGravity = 9.81;

struct Stance {
  Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  Eigen::VectorXd q, qd;
  PolarState td;
  Stance() {
    tableState(Eigen::Vector3d(0.0, -kPi / 6, kPi / 8), Eigen::Vector3d(5.6, -3.0, -1.0), q, qd);
    Data d(pinned);
    td = polarAbout(Eigen::Vector2d::Zero(), centerOfMass(pinned, d, q), centerOfMassVelocity(pinned, d, q, qd));
  }
  SegmentResult run(const StanceController& c, double t_end) const {
    return integrate(pinned, 0.0, q, qd, t_end,
                     [&](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, Eigen::Ref<Eigen::VectorXd> u) {
                       ASSERT_TRUE(c.torques(t, x, xd, ContactSet{}, u));
                     });
  }
};

// Solution of e'' + kd e' + kp e = 0 with distinct real roots.
double analytic(const PdGains& g, double e0, double ed0, double t) {
  const double disc = std::sqrt(g.kd * g.kd - 4.0 * g.kp);
  const double r1 = (-g.kd + disc) / 2.0, r2 = (-g.kd - disc) / 2.0;
  const double a = (ed0 - r2 * e0) / (r1 - r2), b = e0 - a;
  return a * std::exp(r1 * t) + b * std::exp(r2 * t);
}

}  // namespace

TEST(Stance, LinearisedOutputsObeyTheClosedLoopErrorDynamics) {
  const Stance s;
  // The reference starts from a perturbed touch-down state, so the robot starts with an error.
  PolarState ref_td = s.td;
  ref_td.l -= 0.004;
  ref_td.alpha += 0.02;
  ref_td.ldot += 0.05;
  ref_td.alphadot -= 0.3;
  for (const PdGains gains : {PdGains{8.0, 6.0}, PdGains{400.0, 50.0}}) {
    const StanceController c(s.pinned, Eigen::Vector2d::Zero(), 0.0,
                             PassiveSlipReference(kGravity, 1000.0 / s.pinned.totalMass(), ref_td, 0.0), gains);
    const StanceOutputs o0 = c.outputs(0.0, s.q, s.qd);
    for (const double t : {0.02, 0.05, 0.1}) {
      const SegmentResult r = s.run(c, t);
      const StanceOutputs o = c.outputs(t, r.q, r.qd);
      for (int k = 0; k < 2; ++k)
        EXPECT_NEAR(o.e[k], analytic(gains, o0.e[k], o0.edot[k], t), 1e-8)
            << "kp " << gains.kp << " output " << k << " t " << t;
    }
  }
}

TEST(Stance, ComTracksTheActiveSlipClosedForm) {
  const Stance s;
  const double km = 1000.0 / s.pinned.totalMass();
  const ActiveStance closed(kGravity, km, s.td.l, s.td);
  const ActiveSlipReference ref(kGravity, closed, kPi - s.td.alpha);
  const StanceController c(s.pinned, Eigen::Vector2d::Zero(), 0.0, ref);
  ASSERT_TRUE(std::isfinite(ref.takeoffTime()));
  Data d(s.pinned);
  for (const double f : {0.25, 0.5, 0.75, 1.0}) {
    const double t = f * ref.takeoffTime();
    const SegmentResult r = s.run(c, t);
    // Independent of the controller's own polar map: the CoM by forward kinematics against
    // foot + l(-cos alpha, sin alpha) of the closed form at its alpha(t).
    const double a = closed.alphaAt(t), l = closed.legLength(a);
    const Eigen::Vector2d com = centerOfMass(s.pinned, d, r.q);
    EXPECT_NEAR(com.x(), -l * std::cos(a), 1e-9) << "t " << t;
    EXPECT_NEAR(com.y(), l * std::sin(a), 1e-9) << "t " << t;
  }
}

TEST(Stance, ComTracksThePassiveSpringMass) {
  const Stance s;
  const double km = 1000.0 / s.pinned.totalMass();
  const PassiveSlipReference ref(kGravity, km, s.td, 0.002);
  const StanceController c(s.pinned, Eigen::Vector2d::Zero(), 0.0, ref);
  // The spring-mass by Odeint (Cartesian, independent of the table), rest length switching at
  // mid-stance: compared at mid-stance and take-off.
  const double t_mid = ref.midstanceTime(), t_to = ref.takeoffTime();
  ASSERT_TRUE(std::isfinite(t_mid) && std::isfinite(t_to));
  auto cartesian = [&](double rest) {
    return [&, rest](const std::vector<double>& x, std::vector<double>& dx, double) {
      const double l = std::hypot(x[0], x[1]);
      const double f = km * (rest - l) / l;
      dx = {x[2], x[3], f * x[0], f * x[1] - kGravity};
    };
  };
  const double ca = std::cos(s.td.alpha), sn = std::sin(s.td.alpha);
  std::vector<double> x = {-s.td.l * ca, s.td.l * sn, s.td.ldot * -ca + s.td.l * s.td.alphadot * sn,
                           s.td.ldot * sn + s.td.l * s.td.alphadot * ca};
  odeint::integrate_adaptive(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<std::vector<double>>()),
                             cartesian(s.td.l), x, 0.0, t_mid, 1e-5);
  Data d(s.pinned);
  SegmentResult r = s.run(c, t_mid);
  Eigen::Vector2d com = centerOfMass(s.pinned, d, r.q);
  EXPECT_NEAR(com.x(), x[0], 1e-8);
  EXPECT_NEAR(com.y(), x[1], 1e-8);
  odeint::integrate_adaptive(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<std::vector<double>>()),
                             cartesian(s.td.l + 0.002), x, t_mid, t_to, 1e-5);
  r = s.run(c, t_to);
  com = centerOfMass(s.pinned, d, r.q);
  EXPECT_NEAR(com.x(), x[0], 1e-8);
  EXPECT_NEAR(com.y(), x[1], 1e-8);
  EXPECT_NEAR(std::hypot(x[0], x[1]), s.td.l + 0.002, 1e-8);  // take-off: the spring unloaded
}
