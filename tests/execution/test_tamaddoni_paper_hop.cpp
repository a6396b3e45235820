// Tamaddoni et al. 2010, section 5, by the paper's own mechanism: from the touch-down state of
// Table 2 the stance tracks the spring-mass (k = 1000 N/m, the paper's gains Kp = 8, Kd = 6)
// whose rest length is 2 mm longer once the CoM has passed ahead of the foot (eq 34); the flight
// follows eq 28's cubics ending at Table 2's pre-impact rates of shank and thigh (eq 33 off, so
// the foot lands with a velocity), the torso from conserved angular momentum; the next
// touch-down is the plastic impact of eqs 5-7. Simulated in full (hop_sim.hpp: Boost.Odeint on
// the multibody model), checked against an independent point-mass spring-mass integration.
//
// What it shows (README, "The papers, reproduced", the Tamaddoni table): the first hop comes within
// 3-4 % of the paper's cycle, stance fraction and speed and matches its 6 cm per cycle; it does
// not repeat: under exact tracking the ground force passes through the CoM, so the
// angular momentum about the CoM is constant from touch-down to the next impact, and the
// impact's impulse, which does not pass through the CoM, changes it every hop; the torso, the
// only link neither tracked nor profiled, turns forward hop after hop and the hop slows.
#include "hop_cycle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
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

// The periodic hop. The paper finds it by choosing the initial conditions so that eq 32 holds
// (the torso's angle and rate return, the foot is on the ground; "the number of initial
// conditions (six) exceeds the number of periodicity conditions"); here the full robot's return
// map P (post-impact touch-down state to the next one, the whole hop simulated) is solved for a
// fixed point by Newton with a central-difference Jacobian. The touch-down posture is Table 2's
// (shank 0, thigh -pi/6, torso pi/8) and so is the shank's pre-impact rate (5.6 rad/s, the
// cubic's end rate); the unknowns are the three post-impact rates and the thigh's pre-impact rate
// (Table 2's -3.0 rad/s the start), and the equations are the torso angle's and the three rates'
// return (the shank and thigh angles return by the flight's posture target).
struct Gait {
  double shank_rate = kTable2Rates[0];  // rad/s, pre-impact (cubic end rate)
  double thigh_rate = kTable2Rates[1];
  bool joint_targets = false;  // eq 28 literally: the cubics end at Table 2's joint angles, not its CoM posture
  // An addition, not the paper's (TorsoFeedback below): the shank's end rate moved by
  // K (x - x_ref), x the sensed post-impact touch-down state of the hop, K of one row.
  Eigen::RowVectorXd K{};
  Eigen::VectorXd x_ref{};
};

Eigen::VectorXd postImpact(const HopCycle& c) {
  Eigen::VectorXd x(6);
  x << c.q_next, c.qd_next;
  return x;
}

// One hop from the pinned touch-down state x = (q, qd), foot at the origin.
HopCycle hopFrom(const Eigen::VectorXd& x, const Gait& g) {
  const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  Data d(pinned);
  Eigen::VectorXd q, qd;
  tableState(kTable2Angles, kTable2Rates, q, qd);
  const PolarState posture = polarAbout(Eigen::Vector2d::Zero(), centerOfMass(pinned, d, q), centerOfMassVelocity(pinned, d, q, qd));
  const double km = kK / pinned.totalMass();
  const auto reference = [km](const PolarState& td) { return StanceReference(PassiveSlipReference(kG, km, td, kDeltaL0)); };
  Eigen::Vector2d rates(g.shank_rate, g.thigh_rate);
  if (g.K.size() > 0) rates.x() += g.K.dot(x - g.x_ref);
  const auto target = [&](const FlightState&) {
    TouchdownTarget t{posture.l, posture.alpha, 0.0, rates};
    if (g.joint_targets) t.end_angles = Eigen::Vector2d(kTable2Angles[0], kTable2Angles[1]);
    return t;
  };
  return hopCycle(Eigen::Vector2d::Zero(), x.head(3), x.tail(3), 0.0, reference, target, PdGains{8.0, 6.0});
}

Eigen::VectorXd stateFrom(const Eigen::Vector3d& rates) {
  Eigen::VectorXd q, qd, x(6);
  tableState(kTable2Angles, rates, q, qd);
  x << q, qd;
  return x;
}

struct FixedPoint {
  bool ok = false;
  Eigen::Vector3d rates;  // post-impact absolute rates (rad/s)
  Gait gait;
  Eigen::VectorXd x;      // pinned state
  double residual = 0.0;  // |P(x) - x|
  int iterations = 0;
  HopCycle hop;
};

FixedPoint fixedPoint(bool joint_targets = false) {
  const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  const auto F = [&](const Eigen::Vector4d& z, bool& ok) {
    const HopCycle c = hopFrom(stateFrom(z.head<3>()), Gait{kTable2Rates[0], z[3], joint_targets});
    ok = c.ok;
    Eigen::Vector4d f = Eigen::Vector4d::Zero();
    if (!ok) return f;
    const Eigen::VectorXd th = absoluteAngles(pinned, c.q_next), thd = absoluteRates(pinned, c.qd_next);
    f << th[2] - kTable2Angles[2], thd[0] - z[0], thd[1] - z[1], thd[2] - z[2];
    return f;
  };
  FixedPoint fp;
  Eigen::Vector4d z(kTable2Rates[0], kTable2Rates[1], kTable2Rates[2], kTable2Rates[1]);
  bool ok = false;
  Eigen::Vector4d f = F(z, ok);
  for (; ok && fp.iterations < 20 && f.norm() > 1e-10; ++fp.iterations) {
    Eigen::Matrix4d J;
    for (int k = 0; k < 4; ++k) {
      const double h = 1e-6;
      Eigen::Vector4d zp = z, zm = z;
      zp[k] += h;
      zm[k] -= h;
      bool okp = false, okm = false;
      J.col(k) = (F(zp, okp) - F(zm, okm)) / (2 * h);
      if (!okp || !okm) return fp;
    }
    const Eigen::Vector4d dz = J.fullPivLu().solve(-f);
    double s = std::min(1.0, 0.5 / dz.norm());  // at most 0.5 rad/s a step, halved until |F| falls
    Eigen::Vector4d fn = F(z + s * dz, ok);
    while ((!ok || fn.norm() >= f.norm()) && s > 1e-6) {
      s *= 0.5;
      fn = F(z + s * dz, ok);
    }
    if (!ok || fn.norm() >= f.norm()) break;  // no descent: converged to the integrator's accuracy
    z += s * dz;
    f = fn;
  }
  fp.rates = z.head<3>();
  fp.gait = Gait{kTable2Rates[0], z[3], joint_targets};
  fp.x = stateFrom(fp.rates);
  fp.hop = hopFrom(fp.x, fp.gait);
  fp.ok = fp.hop.ok;
  if (fp.ok) fp.residual = (postImpact(fp.hop) - fp.x).norm();
  return fp;
}

// The monodromy: central differences of P at x with step h in each pinned coordinate.
Eigen::MatrixXd monodromy(const FixedPoint& fp, double h) {
  Eigen::MatrixXd J(6, 6);
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd xp = fp.x, xm = fp.x;
    xp[k] += h;
    xm[k] -= h;
    J.col(k) = (postImpact(hopFrom(xp, fp.gait)) - postImpact(hopFrom(xm, fp.gait))) / (2 * h);
  }
  return J;
}

// Eigenvalues sorted by decreasing modulus.
Eigen::VectorXcd sortedEigenvalues(const Eigen::MatrixXd& J) {
  Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(J).eigenvalues();
  std::sort(ev.data(), ev.data() + ev.size(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return std::abs(a) > std::abs(b);
  });
  return ev;
}

// Distance from the fixed point after each of n hops simulated from it with an error of d_rate
// in the torso's (relative) rate; shorter when a hop fails.
std::vector<double> torsoRateErrorSimulated(const FixedPoint& fp, double d_rate, int n) {
  Eigen::VectorXd x = fp.x;
  x[5] += d_rate;
  std::vector<double> err;
  for (int i = 0; i < n; ++i) {
    const HopCycle c = hopFrom(x, fp.gait);
    if (!c.ok) break;
    x = postImpact(c);
    err.push_back((x - fp.x).norm());
  }
  return err;
}

// The torso regulated (an addition, not the paper's): the shank's pre-impact end rate of each
// flight is 5.6 rad/s + K (x - x*), x the touch-down state sensed at the start of the hop (joint
// angles and rates), K a discrete LQR gain (Q = I, R = 0.01) on the robot's return map
// linearised at the fixed point (the monodromy and the end rate's column, central differences).
// The fixed point is unchanged (K (x* - x*) = 0); only its stability changes.
Eigen::RowVectorXd torsoFeedbackGain(const FixedPoint& fp, const Eigen::MatrixXd& A) {
  Gait a = fp.gait, b = fp.gait;
  a.shank_rate += 1e-6;
  b.shank_rate -= 1e-6;
  const Eigen::VectorXd B = (postImpact(hopFrom(fp.x, a)) - postImpact(hopFrom(fp.x, b))) / 2e-6;
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(6, 6);
  const double R = 0.01;
  Eigen::MatrixXd P = Q;
  for (int it = 0; it < 5000; ++it) {  // the Riccati recursion to its fixed point
    const double S = R + B.dot(P * B);
    const Eigen::MatrixXd Pn = Q + A.transpose() * P * A - (A.transpose() * P * B) * (B.transpose() * P * A) / S;
    const double change = (Pn - P).norm();
    P = Pn;
    if (change < 1e-12 * P.norm()) break;
  }
  return -(B.transpose() * P * A) / (R + B.dot(P * B));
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


TEST(TamaddoniPaperHop, FixedPointByNewtonOnTheFullRobotsReturnMap) {
  const paper_hop::FixedPoint fp = paper_hop::fixedPoint();
  ASSERT_TRUE(fp.ok) << fp.hop.why;
  // A periodic hop exists, as the paper says: the return map closes to the integrator's accuracy.
  EXPECT_LT(fp.residual, 1e-9);
  EXPECT_LE(fp.iterations, 10);
  // The fixed point (README): post-impact rates and the thigh's pre-impact rate, beside Table 2's
  // 5.6, -3.0, -1.0 (Table 2 lists one set of rates; the shank's 5.6 is kept as the cubic's end).
  EXPECT_NEAR(fp.rates[0], 5.723, 5e-4);
  EXPECT_NEAR(fp.rates[1], -1.914, 5e-4);
  EXPECT_NEAR(fp.rates[2], -0.782, 5e-4);
  EXPECT_NEAR(fp.gait.thigh_rate, -1.731, 5e-4);
  // It repeats when simulated on: three more hops stay on it (an unstable orbit: errors grow by
  // about 1.17 per hop from the residual, so 1e-8 holds).
  Eigen::VectorXd x = fp.x;
  for (int i = 0; i < 3; ++i) {
    const HopCycle c = paper_hop::hopFrom(x, fp.gait);
    ASSERT_TRUE(c.ok) << c.why;
    x = paper_hop::postImpact(c);
  }
  EXPECT_LT((x - fp.x).norm(), 1e-8);

  const HopCycle& c = fp.hop;
  const double t_stance = c.t_to - c.t_td, cycle = c.t_next_td - c.t_td, advance = c.next_foot.x() - c.foot.x();
  // The gait at the fixed point (README table, at its precision).
  EXPECT_NEAR(cycle, 0.194, 5e-4);
  EXPECT_NEAR(100 * t_stance / cycle, 78.45, 0.005);
  EXPECT_NEAR(100 * advance, 7.47, 0.005);
  EXPECT_NEAR(100 * advance / cycle, 38.45, 0.005);
  EXPECT_NEAR(c.impact_energy, 0.01565, 5e-6);
  EXPECT_NEAR(c.apex.y, 0.1650, 5e-5);

  std::printf("Tamaddoni 2010, the periodic hop (Newton, %d iterations, |P(x) - x| = %.1e)\n", fp.iterations, fp.residual);
  std::printf("  post-impact rates %.4f %.4f %.4f rad/s, thigh's pre-impact rate %.4f (Table 2: 5.6 -3.0 -1.0)\n", fp.rates[0],
              fp.rates[1], fp.rates[2], fp.gait.thigh_rate);
  std::printf("  cycle %.6f s, stance %.6f, advance %.6f m, speed %.6f m/s, impact %.6f J, apex %.6f m\n", cycle,
              t_stance / cycle, advance, advance / cycle, c.impact_energy, c.apex.y);
}

TEST(TamaddoniPaperHop, TheCoMIsSelfStableTheTorsoIsNot) {
  const paper_hop::FixedPoint fp = paper_hop::fixedPoint();
  ASSERT_TRUE(fp.ok) << fp.hop.why;
  // Eigenvalues of the full robot's return map at two difference steps (they agree: the
  // Jacobian is resolved, not noise).
  const Eigen::VectorXcd e5 = paper_hop::sortedEigenvalues(paper_hop::monodromy(fp, 1e-5));
  const Eigen::VectorXcd e6 = paper_hop::sortedEigenvalues(paper_hop::monodromy(fp, 1e-6));
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(std::abs(e5[k]), std::abs(e6[k]), 1e-3) << k;
  // Two are zero: the controller's outputs (the flight lands shank and thigh on the posture and
  // the rates whatever the state, the stance's reference restarts at the robot's state).
  EXPECT_LT(std::abs(e6[4]), 1e-5);
  EXPECT_LT(std::abs(e6[5]), 1e-5);
  // The CoM's modes are stable, as the paper says (the plastic impact with prescribed joint
  // rates and eq 34's injection): a pair at 0.766 and one at 0.020.
  EXPECT_NEAR(e6[1].real(), 0.765, 5e-4);
  EXPECT_NEAR(std::abs(e6[1].imag()), 0.040, 1e-3);  // a slow spiral
  EXPECT_NEAR(std::abs(e6[2]), std::abs(e6[1]), 1e-12);
  EXPECT_NEAR(std::abs(e6[3]), 0.020, 1e-3);
  // One is not: 1.166, the torso (its eigenvector is mostly the torso's angle and rate).
  EXPECT_NEAR(e6[0].real(), 1.166, 5e-4);
  EXPECT_EQ(e6[0].imag(), 0.0);
  {
    const Eigen::MatrixXd J = paper_hop::monodromy(fp, 1e-6);
    const Eigen::EigenSolver<Eigen::MatrixXd> es(J);
    int k = 0;
    for (int i = 1; i < 6; ++i)
      if (std::abs(es.eigenvalues()[i]) > std::abs(es.eigenvalues()[k])) k = i;
    const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
    const Eigen::VectorXd v = es.eigenvectors().col(k).real();
    const Eigen::VectorXd dth = absoluteAngles(pinned, Eigen::VectorXd(fp.x.head(3) + v.head(3))) - absoluteAngles(pinned, fp.x.head(3));
    const Eigen::VectorXd dthd = absoluteRates(pinned, Eigen::VectorXd(v.tail(3)));
    EXPECT_GT(std::abs(dth[2]), 2.0 * std::max(std::abs(dth[0]), std::abs(dth[1])));
    EXPECT_GT(std::abs(dthd[2]), 2.0 * std::max(std::abs(dthd[0]), std::abs(dthd[1])));
  }
  // Independent of the Jacobian: a 1e-6 rad/s error in the torso's rate, simulated on, grows by
  // the unstable eigenvalue per hop once the stable modes have died out.
  const std::vector<double> err = paper_hop::torsoRateErrorSimulated(fp, 1e-6, 8);
  ASSERT_EQ(err.size(), 8u);
  EXPECT_NEAR(err[6] / err[5], 1.16, 0.005);
  EXPECT_NEAR(err[7] / err[6], 1.17, 0.005);

  // Read literally (eq 28's cubics end at Table 2's joint angles instead of its CoM posture),
  // the same fixed point (the two targets agree on it) has a worse torso mode.
  const paper_hop::FixedPoint lit = paper_hop::fixedPoint(true);
  ASSERT_TRUE(lit.ok) << lit.hop.why;
  EXPECT_LT(lit.residual, 1e-9);
  EXPECT_NEAR(lit.gait.thigh_rate, fp.gait.thigh_rate, 1e-6);
  {  // the flight of TouchdownTarget::end_angles: both ends of each cubic as given, the foot on the ground at T
    const FlightPlan& f = lit.hop.flight;
    for (int k = 0; k < 2; ++k) {
      const auto& cu = f.cubic[static_cast<std::size_t>(k)];
      const double T = f.T;
      EXPECT_NEAR(cu[0] + cu[1] * T + cu[2] * T * T + cu[3] * T * T * T, paper_hop::kTable2Angles[k], 1e-12);
      EXPECT_NEAR(cu[1] + 2 * cu[2] * T + 3 * cu[3] * T * T, k == 0 ? lit.gait.shank_rate : lit.gait.thigh_rate, 1e-9);
    }
    EXPECT_NEAR(lit.hop.foot_height_td, 0.0, 1e-8);  // the full simulation's foot, not the planner's
  }
  const Eigen::VectorXcd el = paper_hop::sortedEigenvalues(paper_hop::monodromy(lit, 1e-6));
  EXPECT_NEAR(std::abs(el[0]), 1.91, 0.005);

  std::printf("  eigenvalues of the robot's return map:");
  for (int k = 0; k < 6; ++k) std::printf(" (%.4f%+.4fi)", e6[k].real(), e6[k].imag());
  std::printf("\n  an error in the torso rate grows by %.4f, %.4f per hop; joint-angle targets: largest |eig| %.4f\n",
              err[6] / err[5], err[7] / err[6], std::abs(el[0]));
}


TEST(TamaddoniPaperHop, AnAddedStateFeedbackOnTheShanksEndRateStabilisesTheTorso) {
  const paper_hop::FixedPoint fp = paper_hop::fixedPoint();
  ASSERT_TRUE(fp.ok) << fp.hop.why;
  const Eigen::MatrixXd A = paper_hop::monodromy(fp, 1e-6);
  paper_hop::FixedPoint g = fp;
  g.gait.K = paper_hop::torsoFeedbackGain(fp, A);
  g.gait.x_ref = fp.x;
  // Still the same periodic hop.
  const HopCycle c = paper_hop::hopFrom(g.x, g.gait);
  ASSERT_TRUE(c.ok) << c.why;
  EXPECT_LT((paper_hop::postImpact(c) - g.x).norm(), 1e-9);
  // The closed loop's eigenvalues, by central differences of the full robot's map with the law
  // in it (not from the design's linearisation): all inside the unit circle, the largest 0.831.
  const Eigen::VectorXcd ev = paper_hop::sortedEigenvalues(paper_hop::monodromy(g, 1e-6));
  EXPECT_NEAR(std::abs(ev[0]), 0.831, 5e-4);
  EXPECT_LT(std::abs(ev[0]), 1.0);
  // Independently of the Jacobians: a 1e-3 rad/s error in the torso's rate, simulated on,
  // shrinks (12 hops: below 0.3 of where the first hop put it), where the paper's loop grows it.
  const std::vector<double> err = paper_hop::torsoRateErrorSimulated(g, 1e-3, 12);
  ASSERT_EQ(err.size(), 12u);
  EXPECT_LT(err[11], 0.3 * err[0]);
  std::printf("  torso regulated (an addition): K =");
  for (int k = 0; k < 6; ++k) std::printf(" %.3f", g.gait.K[k]);
  std::printf("; |eigenvalues|");
  for (int k = 0; k < 6; ++k) std::printf(" %.4f", std::abs(ev[k]));
  std::printf("; a torso-rate error %.1e after one hop, %.1e after twelve\n", err[0], err[11]);
}
