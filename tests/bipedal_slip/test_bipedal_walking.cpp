// The bipedal SLIP walking simulation, the VLO return map, its fixed point and monodromy, the
// energy control (eqs 14-17) and the basin, against an independent computation: a hand-written
// fixed-step RK4 of eq (1) with its own hybrid rules and bisection event location (no Odeint, no
// library force law), the closed-form exponential of eq (15), and the event conditions themselves.
#include <slipstep/bipedal_slip/bipedal_slip_sim.hpp>
#include <slipstep/bipedal_slip/vlo_map.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <iostream>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace slipstep::bipedal_slip {
namespace {

// ---------- independent hybrid integrator (RK4, fixed step, bisection events) ----------
struct RkState {
  std::array<double, 4> s{};  // x, y, vx, vy
  std::array<double, 2> foot_x{};
  std::array<bool, 2> on{true, false};
};

// Energy control and touch-down loss for the independent integrator (k_E = 0: plain eq (1)).
struct RkControl {
  double k_E = 0.0, e_d = 0.0, loss = 0.0;
};

double rkEnergy(const BipedalSlipParams& p, const RkState& h, const std::array<double, 4>& s) {
  double e = 0.5 * p.mass * (s[2] * s[2] + s[3] * s[3]) + p.mass * p.gravity * s[1];
  for (int i = 0; i < 2; ++i)
    if (h.on[i]) {
      const double dl = p.l0 - std::hypot(s[0] - h.foot_x[i], s[1]);
      e += 0.5 * p.k * dl * dl;
    }
  return e;
}

std::array<double, 4> rkRhs(const BipedalSlipParams& p, const RkState& h, const std::array<double, 4>& s,
                            const RkControl& c = {}) {
  double ax = 0.0, ay = -p.gravity;
  for (int i = 0; i < 2; ++i) {
    if (!h.on[i]) continue;
    const double dx = s[0] - h.foot_x[i], dy = s[1];
    const double l = std::sqrt(dx * dx + dy * dy);
    const double f = p.k * (p.l0 - l) / (l * p.mass);
    ax += f * dx;
    ay += f * dy;
  }
  if (c.k_E != 0.0) {  // eq (16) written out: v k_E (E_d - E) / (m |v|^2)
    const double w = c.k_E * (c.e_d - rkEnergy(p, h, s)) / (p.mass * (s[2] * s[2] + s[3] * s[3]));
    ax += w * s[2];
    ay += w * s[3];
  }
  return {s[2], s[3], ax, ay};
}

std::array<double, 4> rk4(const BipedalSlipParams& p, const RkState& h, const std::array<double, 4>& s, double dt,
                          const RkControl& c = {}) {
  auto add = [](const std::array<double, 4>& a, const std::array<double, 4>& b, double w) {
    return std::array<double, 4>{a[0] + w * b[0], a[1] + w * b[1], a[2] + w * b[2], a[3] + w * b[3]};
  };
  const auto k1 = rkRhs(p, h, s, c);
  const auto k2 = rkRhs(p, h, add(s, k1, dt / 2), c);
  const auto k3 = rkRhs(p, h, add(s, k2, dt / 2), c);
  const auto k4 = rkRhs(p, h, add(s, k3, dt), c);
  std::array<double, 4> o{};
  for (int i = 0; i < 4; ++i) o[i] = s[i] + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return o;
}

struct RkStep {
  bool ok = false;
  VloPoint next;
  double t_touchdown = 0.0, t_takeoff = 0.0, t_vlo = 0.0;
  double foot_x = 0.0;
  double energy = 0.0;  // at the next VLO
};

// One VLO-to-VLO step of eq (1) from section point z (speed from the energy, by hand).
RkStep rkReturnMap(const BipedalSlipParams& p, const VloPoint& z, double dt = 5e-5, const RkControl& c = {}) {
  const double ke = p.energy - p.mass * p.gravity * z.height - 0.5 * p.k * (p.l0 - z.height) * (p.l0 - z.height);
  const double speed = std::sqrt(2 * ke / p.mass);
  RkState h;
  h.s = {0.0, z.height, speed * std::cos(z.velocity_angle), speed * std::sin(z.velocity_angle)};
  h.foot_x = {0.0, 0.0};
  h.on = {true, false};
  const double y_td = p.l0 * std::sin(p.angle_of_attack);
  RkStep out;
  int phase = 0;  // 0: single on left, 1: double, 2: single on right
  // g >= 0 past the event (g < 0 before).
  auto g = [&](const std::array<double, 4>& s) {
    if (phase == 0) return y_td - s[1];
    if (phase == 1) return std::hypot(s[0] - h.foot_x[0], s[1]) - p.l0;  // rear leg take-off
    return s[0] - h.foot_x[1];                                             // VLO over the new foot
  };
  double t = 0.0;
  while (t < 3.0) {
    const auto s1 = rk4(p, h, h.s, dt, c);
    if (s1[1] <= 0.0 || s1[2] <= 0.0) return out;
    if (phase == 0 && std::hypot(s1[0], s1[1]) > p.l0) return out;  // stance take-off: flight
    if (g(h.s) < 0.0 && g(s1) >= 0.0) {
      double a = 0.0, b = dt;
      for (int it = 0; it < 200 && b - a > 1e-15; ++it) {
        const double m = 0.5 * (a + b);
        (g(rk4(p, h, h.s, m, c)) < 0.0 ? a : b) = m;
      }
      h.s = rk4(p, h, h.s, b, c);
      t += b;
      if (phase == 0) {
        h.foot_x[1] = h.s[0] + std::sqrt(p.l0 * p.l0 - h.s[1] * h.s[1]);
        h.on[1] = true;
        out.t_touchdown = t;
        // Loss: scale the velocity component along the new leg by (1 - loss).
        const double ux = h.s[0] - h.foot_x[1], uy = h.s[1];
        const double n = std::hypot(ux, uy);
        const double vn = (h.s[2] * ux + h.s[3] * uy) / n;
        h.s[2] -= c.loss * vn * ux / n;
        h.s[3] -= c.loss * vn * uy / n;
      } else if (phase == 1) {
        h.on[0] = false;
        out.t_takeoff = t;
      } else {
        out.ok = true;
        out.t_vlo = t;
        out.next = {h.s[1], std::atan2(h.s[3], h.s[2])};
        out.foot_x = h.foot_x[1];
        out.energy = rkEnergy(p, h, h.s);
        return out;
      }
      ++phase;
      continue;
    }
    h.s = s1;
    t += dt;
  }
  return out;
}

// Forward-difference Jacobian of the RK4 map (a different scheme, step and integrator than
// the library's central differences on the dopri5 map).
Eigen::Matrix2d rkJacobianForward(const BipedalSlipParams& p, const VloPoint& z, double h) {
  const RkStep c = rkReturnMap(p, z);
  EXPECT_TRUE(c.ok);
  Eigen::Matrix2d J;
  for (int j = 0; j < 2; ++j) {
    VloPoint a = z;
    (j == 0 ? a.height : a.velocity_angle) += h;
    const RkStep s = rkReturnMap(p, a);
    EXPECT_TRUE(s.ok);
    J(0, j) = (s.next.height - c.next.height) / h;
    J(1, j) = (s.next.velocity_angle - c.next.velocity_angle) / h;
  }
  return J;
}

const VloFixedPoint& walkingFixedPoint() {
  static const VloFixedPoint fp = findVloFixedPoint(BipedalSlipParams{}, VloPoint{0.975, 0.0});
  return fp;
}

// ---------------------------------- tests ----------------------------------

TEST(BipedalSlipWalking, FixedPointIsAFixedPointOfAnIndependentIntegration) {
  const BipedalSlipParams p;  // Table I
  const VloFixedPoint& fp = walkingFixedPoint();
  ASSERT_TRUE(fp.converged) << "residual " << fp.residual;
  EXPECT_LT(fp.residual, 1e-10);
  // The Rummel/Geyer walking gait: CoM height near 0.96-1.0 m, symmetric (theta = 0 at VLO).
  EXPECT_GT(fp.point.height, 0.96);
  EXPECT_LT(fp.point.height, 1.0);
  EXPECT_LT(std::abs(fp.point.velocity_angle), 1e-6);

  const RkStep rk = rkReturnMap(p, fp.point);
  ASSERT_TRUE(rk.ok);
  EXPECT_NEAR(rk.next.height, fp.point.height, 1e-9);
  EXPECT_NEAR(rk.next.velocity_angle, fp.point.velocity_angle, 1e-9);
  // It is a walking gait: touch-down of the swing leg before the rear leg leaves (double support).
  EXPECT_GT(rk.t_takeoff - rk.t_touchdown, 0.05);
  EXPECT_NEAR(fp.step.step_time, rk.t_vlo, 1e-9);
  EXPECT_NEAR(fp.step.step_length, rk.foot_x, 1e-9);
  EXPECT_NEAR(fp.step.double_support_time, rk.t_takeoff - rk.t_touchdown, 1e-9);
  std::cout << "[ rk4 check   ] |P_rk4(z*) - z*| = " << std::abs(rk.next.height - fp.point.height) << " m, "
            << std::abs(rk.next.velocity_angle - fp.point.velocity_angle) << " rad; step time diff "
            << std::abs(fp.step.step_time - rk.t_vlo) << " s\n";
  std::cout << "[ fixed point ] height " << fp.point.height << " m, angle " << fp.point.velocity_angle
            << " rad, step time " << fp.step.step_time << " s, step length " << fp.step.step_length
            << " m, double support " << fp.step.double_support_time << " s ("
            << fp.step.double_support_time / fp.step.step_time << " of the step), eigenvalues "
            << fp.eigenvalues[0] << " " << fp.eigenvalues[1] << " |lambda| " << std::abs(fp.eigenvalues[0]) << "\n";
}

TEST(BipedalSlipWalking, EigenvaluesAgreeWithAnIndependentJacobianAndAreStable) {
  const BipedalSlipParams p;
  const VloFixedPoint& fp = walkingFixedPoint();
  ASSERT_TRUE(fp.converged);
  const Eigen::Matrix2d J = rkJacobianForward(p, fp.point, 2e-6);
  EXPECT_LT((J - fp.jacobian).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + J.cwiseAbs().maxCoeff()))
      << "independent\n" << J << "\nlibrary\n" << fp.jacobian;
  const Eigen::Vector2cd ev = Eigen::EigenSolver<Eigen::Matrix2d>(J, false).eigenvalues();
  std::cout << "[ jacobian    ] max |J_rk4,fwd - J_lib,central| = " << (J - fp.jacobian).cwiseAbs().maxCoeff()
            << ", eigenvalues (independent) " << ev[0] << " " << ev[1] << "\n";
  // Compare as unordered pairs.
  const double d1 = std::abs(ev[0] - fp.eigenvalues[0]) + std::abs(ev[1] - fp.eigenvalues[1]);
  const double d2 = std::abs(ev[0] - fp.eigenvalues[1]) + std::abs(ev[1] - fp.eigenvalues[0]);
  EXPECT_LT(std::min(d1, d2), 5e-4);
  // What is found: a complex pair inside the unit circle (open-loop stable, slowly spiralling).
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::abs(fp.eigenvalues[i]), 1.0);
    EXPECT_LT(std::abs(ev[i]), 1.0);
  }
  EXPECT_GT(std::abs(fp.eigenvalues[0].imag()), 0.1);
  // The multipliers' product is det J, their sum trace J.
  EXPECT_NEAR((fp.eigenvalues[0] * fp.eigenvalues[1]).real(), fp.jacobian.determinant(), 1e-9);
  EXPECT_NEAR((fp.eigenvalues[0] + fp.eigenvalues[1]).real(), fp.jacobian.trace(), 1e-9);
}

TEST(BipedalSlipWalking, PerturbationsDecayUnderTheMap) {
  // Stability without the Jacobian: iterate the (library) map from a perturbed VLO point. The
  // distance oscillates (complex multipliers, non-normal J), so compare windows.
  const BipedalSlipParams p;
  const VloFixedPoint& fp = walkingFixedPoint();
  VloPoint z{fp.point.height + 2e-3, fp.point.velocity_angle};
  double early = 0.0, late = 0.0;
  for (int n = 1; n <= 120; ++n) {
    const auto next = vloReturn(p, z);
    ASSERT_TRUE(next.has_value()) << "step " << n;
    z = *next;
    const double d = std::abs(z.height - fp.point.height) + 0.05 * std::abs(z.velocity_angle - fp.point.velocity_angle);
    if (n <= 20) early = std::max(early, d);
    if (n > 100) late = std::max(late, d);
  }
  EXPECT_LT(late, 0.1 * early);
}

TEST(BipedalSlipSimulation, EnergyIsConservedWithoutControlOrLoss) {
  const BipedalSlipParams p;
  SlipSimOptions o;
  o.t_max = 3.0;
  o.record_dt = 0.005;
  const SlipSimulation s = simulateBipedalSlip(p, vloHybridState(p, walkingFixedPoint().point, p.energy), o);
  EXPECT_EQ(s.status, SlipSimStatus::time_limit) << s.reason;
  EXPECT_GE(s.touchdowns, 6);
  ASSERT_GT(s.samples.size(), 500u);
  bool saw_double = false;
  for (const SlipSample& smp : s.samples) {
    EXPECT_NEAR(smp.energy, p.energy, 1e-9 * p.energy) << "t " << smp.t;
    if (smp.support == SlipSupport::double_support) saw_double = true;
    if (smp.support == SlipSupport::left || smp.support == SlipSupport::right) {
      EXPECT_EQ(smp.support == SlipSupport::left ? smp.f_right.norm() : smp.f_left.norm(), 0.0);
    }
  }
  EXPECT_TRUE(saw_double);
  // The VLO crossings of a fixed-point start all return to the fixed point.
  ASSERT_GE(s.vlo.size(), 5u);
  for (const SlipVloCrossing& v : s.vlo) {
    EXPECT_NEAR(v.height, walkingFixedPoint().point.height, 1e-8);
    EXPECT_NEAR(v.velocity_angle, walkingFixedPoint().point.velocity_angle, 1e-8);
  }
}

TEST(BipedalSlipSimulation, EnergyErrorDecaysWithTheTimeConstantOfEq15) {
  const BipedalSlipParams p;
  const double k_E = 5.0;
  SlipSimOptions o;
  o.k_E = k_E;
  o.touchdown_loss = 0.2;
  o.t_max = 2.5;
  o.record_dt = 0.002;
  const SlipSimulation s = simulateBipedalSlip(p, vloHybridState(p, walkingFixedPoint().point, p.energy), o);
  EXPECT_EQ(s.status, SlipSimStatus::time_limit) << s.reason;
  ASSERT_GE(s.touchdowns, 4);
  // E(t) = E_d + (E(t_td+) - E_d) exp(-k_E (t - t_td)) after each touch-down loss.
  std::size_t checked = 0, slopes = 0;
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const SlipSample& smp = s.samples[i];
    const SlipEvent* last = nullptr;
    for (const SlipEvent& e : s.events)
      if (e.kind == SlipEventKind::touchdown && e.after.t < smp.t) last = &e;
    if (last == nullptr) {
      EXPECT_NEAR(smp.energy, p.energy, 1e-9 * p.energy);
      continue;
    }
    EXPECT_LT(last->energy_after, last->energy_before - 1.0);  // the loss is real (> 1 J)
    const double predicted = p.energy + (last->energy_after - p.energy) * std::exp(-k_E * (smp.t - last->after.t));
    EXPECT_NEAR(smp.energy, predicted, 2e-6) << "t " << smp.t;
    ++checked;
    // ln|E - E_d| slope between consecutive samples of one interval.
    if (i + 1 < s.samples.size()) {
      const SlipSample& nx = s.samples[i + 1];
      bool same_interval = true;
      for (const SlipEvent& e : s.events)
        if (e.kind == SlipEventKind::touchdown && e.after.t >= smp.t && e.after.t <= nx.t) same_interval = false;
      const double e1 = std::abs(smp.energy - p.energy), e2 = std::abs(nx.energy - p.energy);
      if (same_interval && e1 > 0.1 && e2 > 0.1) {
        EXPECT_NEAR((std::log(e2) - std::log(e1)) / (nx.t - smp.t), -k_E, 1e-3 * k_E);
        ++slopes;
      }
    }
  }
  EXPECT_GT(checked, 500u);
  EXPECT_GT(slopes, 100u);
}

TEST(BipedalSlipSimulation, ControlledStepWithLossMatchesAnIndependentIntegration) {
  // Eq (17) with a touch-down loss over one step, against the RK4 integration with eq (16)
  // written out by hand.
  const BipedalSlipParams p;
  const VloPoint z{0.975, 0.05};
  SlipSimOptions o;
  o.k_E = 3.0;
  o.energy_desired = 830.0;  // also away from params.energy, to exercise E_d
  o.touchdown_loss = 0.2;
  o.stop_after_vlo = 1;
  const SlipSimulation s = simulateBipedalSlip(p, vloHybridState(p, z, p.energy), o);
  ASSERT_EQ(s.status, SlipSimStatus::vlo_reached) << s.reason;
  const RkStep rk = rkReturnMap(p, z, 5e-5, RkControl{3.0, 830.0, 0.2});
  ASSERT_TRUE(rk.ok);
  EXPECT_NEAR(s.vlo[0].t, rk.t_vlo, 1e-9);
  EXPECT_NEAR(s.vlo[0].height, rk.next.height, 1e-9);
  EXPECT_NEAR(s.vlo[0].velocity_angle, rk.next.velocity_angle, 1e-9);
  EXPECT_NEAR(s.vlo[0].energy, rk.energy, 1e-7);
  // And eq (15) across the step: E - E_d decays with exp(-k_E t) apart from the one jump.
  ASSERT_GE(s.events.size(), 1u);
  const SlipEvent& td = s.events[0];
  ASSERT_EQ(td.kind, SlipEventKind::touchdown);
  EXPECT_NEAR(td.energy_before - 830.0, (p.energy - 830.0) * std::exp(-3.0 * td.before.t), 1e-7);
  EXPECT_NEAR(s.vlo[0].energy - 830.0, (td.energy_after - 830.0) * std::exp(-3.0 * (s.vlo[0].t - td.after.t)), 1e-7);
}

TEST(BipedalSlipSimulation, WithoutEnergyControlTheLossIsNeverRecovered) {
  const BipedalSlipParams p;
  SlipSimOptions o;
  o.touchdown_loss = 0.2;
  o.t_max = 2.0;
  o.record_dt = 0.002;
  const SlipSimulation s = simulateBipedalSlip(p, vloHybridState(p, walkingFixedPoint().point, p.energy), o);
  ASSERT_GE(s.touchdowns, 2);
  double loss_total = 0.0;
  for (const SlipEvent& e : s.events) {
    if (e.kind != SlipEventKind::touchdown) EXPECT_NEAR(e.energy_after, e.energy_before, 1e-12);
    if (e.kind == SlipEventKind::touchdown) {
      // The loss model: m/2 |v_n|^2 (1 - 0.8^2), v_n along the new leg (by hand).
      const Eigen::Vector2d d = e.before.x - e.after.foot[e.leg];
      const double vn = e.before.v.dot(d.normalized());
      EXPECT_NEAR(e.energy_before - e.energy_after, 0.5 * p.mass * vn * vn * (1.0 - 0.64), 1e-9);
      loss_total += e.energy_before - e.energy_after;
    }
  }
  for (std::size_t i = 1; i < s.samples.size(); ++i)
    EXPECT_LE(s.samples[i].energy, s.samples[i - 1].energy + 1e-9 * p.energy) << "t " << s.samples[i].t;
  EXPECT_NEAR(s.samples.back().energy, p.energy - loss_total, 1e-8 * p.energy);
  EXPECT_LT(s.samples.back().energy, p.energy - 5.0);
}

TEST(BipedalSlipSimulation, EventsSatisfyTheirConditionsAndMatchAnIndependentIntegration) {
  const BipedalSlipParams p;
  const VloPoint z{0.975, 0.05};  // off the fixed point: an asymmetric step
  SlipSimOptions o;
  o.t_max = 2.0;
  const SlipSimulation s = simulateBipedalSlip(p, vloHybridState(p, z, p.energy), o);
  const double y_td = p.l0 * std::sin(p.angle_of_attack);
  int n_td = 0, n_to = 0, n_vlo = 0;
  for (const SlipEvent& e : s.events) {
    const Eigen::Vector2d& f = e.before.foot[e.leg];
    switch (e.kind) {
      case SlipEventKind::touchdown:
        ++n_td;
        EXPECT_NEAR(e.before.x.y(), y_td, 1e-10);
        EXPECT_LT(e.before.v.y(), 0.0);
        EXPECT_NEAR(e.after.foot[e.leg].x(), e.before.x.x() + p.l0 * std::cos(p.angle_of_attack), 1e-10);
        EXPECT_EQ(e.after.foot[e.leg].y(), 0.0);
        EXPECT_NEAR((e.after.x - e.after.foot[e.leg]).norm(), p.l0, 1e-12);
        EXPECT_TRUE(e.after.contact[0] && e.after.contact[1]);
        break;
      case SlipEventKind::takeoff:
        ++n_to;
        EXPECT_NEAR((e.before.x - f).norm(), p.l0, 1e-10);
        EXPECT_GT((e.before.x - f).dot(e.before.v), 0.0);  // lengthening
        EXPECT_FALSE(e.after.contact[e.leg]);
        break;
      case SlipEventKind::vlo:
        ++n_vlo;
        EXPECT_NEAR(e.before.x.x(), f.x(), 1e-10);
        EXPECT_GT(e.before.v.x(), 0.0);
        break;
    }
  }
  EXPECT_GE(n_td, 3);
  EXPECT_GE(n_to, 3);
  EXPECT_GE(n_vlo, 3);
  // First step against the RK4 integration with bisection events.
  const RkStep rk = rkReturnMap(p, z);
  ASSERT_TRUE(rk.ok);
  ASSERT_GE(s.events.size(), 3u);
  EXPECT_EQ(s.events[0].kind, SlipEventKind::touchdown);
  EXPECT_EQ(s.events[1].kind, SlipEventKind::takeoff);
  EXPECT_EQ(s.events[2].kind, SlipEventKind::vlo);
  EXPECT_NEAR(s.events[0].before.t, rk.t_touchdown, 1e-9);
  EXPECT_NEAR(s.events[1].before.t, rk.t_takeoff, 1e-9);
  EXPECT_NEAR(s.events[2].before.t, rk.t_vlo, 1e-9);
  EXPECT_NEAR(s.vlo[0].height, rk.next.height, 1e-9);
  EXPECT_NEAR(s.vlo[0].velocity_angle, rk.next.velocity_angle, 1e-9);
}

TEST(BipedalSlipSimulation, FailuresAreStatuses) {
  const BipedalSlipParams p;
  // Too low at VLO: the compressed stance leg throws the CoM up; it ends with both legs off.
  const SlipSimulation fl = simulateBipedalSlip(p, vloHybridState(p, {0.92, 0.0}, p.energy));
  EXPECT_EQ(fl.status, SlipSimStatus::flight) << fl.reason;
  EXPECT_FALSE(fl.final_state.contact[0] || fl.final_state.contact[1]);
  for (int i = 0; i < 2; ++i)
    if (fl.events.back().before.contact[i]) EXPECT_NEAR((fl.final_state.x - fl.final_state.foot[i]).norm(), p.l0, 1e-10);
  // Behind the foot and slow: falls back.
  BipedalSlipState b;
  b.x = {-0.3, 0.9};
  b.v = {0.1, 0.0};
  const SlipSimulation bw = simulateBipedalSlip(p, b);
  EXPECT_EQ(bw.status, SlipSimStatus::backwards) << bw.reason;
  EXPECT_LT(bw.final_state.v.x(), 1e-9);
  // Driven into the ground faster than the spring can stop it.
  BipedalSlipState d;
  d.x = {0.0, 0.9};
  d.v = {0.5, -20.0};
  const SlipSimulation fe = simulateBipedalSlip(p, d);
  EXPECT_EQ(fe.status, SlipSimStatus::fell) << fe.reason;
  EXPECT_NEAR(fe.final_state.x.y(), 0.0, 1e-9);
  // Step limit.
  SlipSimOptions o;
  o.max_touchdowns = 2;
  const SlipSimulation sl = simulateBipedalSlip(p, vloHybridState(p, walkingFixedPoint().point, p.energy), o);
  EXPECT_EQ(sl.status, SlipSimStatus::step_limit);
  EXPECT_EQ(sl.touchdowns, 3);
  // The map reports the failure instead of a point.
  EXPECT_FALSE(vloReturn(p, {0.92, 0.0}).has_value());
  EXPECT_EQ(vloReturnMap(p, {0.92, 0.0}).status, SlipSimStatus::flight);
}

TEST(BipedalSlipVlo, StateHasTheSectionEnergy) {
  const BipedalSlipParams p;
  const VloPoint z{0.97, 0.1};
  const SlipCoMState s = vloState(p, z, p.energy);
  EXPECT_EQ(s.stance_foot, Eigen::Vector2d::Zero());
  EXPECT_EQ(s.x, Eigen::Vector2d(0.0, 0.97));
  EXPECT_NEAR(std::atan2(s.v.y(), s.v.x()), 0.1, 1e-15);
  const double e = 0.5 * p.mass * s.v.squaredNorm() + p.mass * p.gravity * 0.97 + 0.5 * p.k * 0.03 * 0.03;
  EXPECT_NEAR(e, p.energy, 1e-12 * p.energy);
}

TEST(BipedalSlipBasin, FixedPointNeighbourhoodConvergesFarCellsDoNot) {
  const BipedalSlipParams p;
  const VloFixedPoint& fp = walkingFixedPoint();
  VloBasinOptions o;
  o.max_steps = 200;
  o.tolerance = 1e-3;
  VloBasinGrid near;  // one cell, off the fixed point by 4 mm and 0.05 rad
  near.n_height = near.n_angle = 1;
  near.height_min = near.height_max = fp.point.height + 0.004;
  near.angle_min = near.angle_max = 0.05;
  const VloBasin bn = vloBasin(p, fp.point, near, o);
  ASSERT_EQ(bn.cells.size(), 1u);
  EXPECT_EQ(bn.cells[0].outcome, VloBasinOutcome::converged) << toString(bn.cells[0].outcome);
  EXPECT_GT(bn.cells[0].steps, 10);
  EXPECT_EQ(bn.converged, 1);

  VloBasinGrid far;  // heights 0.80 (no energy for it) and 0.92 (runs), angle 0
  far.n_height = 2;
  far.n_angle = 1;
  far.height_min = 0.80;
  far.height_max = 0.92;
  far.angle_min = far.angle_max = 0.0;
  const VloBasin bf = vloBasin(p, fp.point, far, o);
  ASSERT_EQ(bf.cells.size(), 2u);
  EXPECT_EQ(bf.cells[0].outcome, VloBasinOutcome::not_on_section);
  EXPECT_EQ(bf.cells[1].outcome, VloBasinOutcome::flight);
  EXPECT_EQ(bf.converged, 0);
}

TEST(BipedalSlipBasin, ThreadedGridEqualsSerial) {
  const BipedalSlipParams p;
  const VloFixedPoint& fp = walkingFixedPoint();
  VloBasinGrid g;
  g.height_min = 0.95;
  g.height_max = 0.99;
  g.n_height = 3;
  g.angle_min = -0.1;
  g.angle_max = 0.1;
  g.n_angle = 3;
  VloBasinOptions o;
  o.max_steps = 15;
  o.tolerance = 5e-3;
  const VloBasin a = vloBasin(p, fp.point, g, o);
  o.threads = 2;
  const VloBasin b = vloBasin(p, fp.point, g, o);
  ASSERT_EQ(a.cells.size(), 9u);
  ASSERT_EQ(b.cells.size(), 9u);
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    EXPECT_EQ(a.cells[i].outcome, b.cells[i].outcome);
    EXPECT_EQ(a.cells[i].steps, b.cells[i].steps);
    EXPECT_DOUBLE_EQ(a.cells[i].start.height, g.height_min + 0.02 * static_cast<double>(i / 3));
  }
  EXPECT_EQ(a.converged, b.converged);
}

void expectThrowsNaming(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0u) << e.what();
  }
}

TEST(BipedalSlipValidation, BadParametersThrowNamingTheField) {
  const VloPoint z{0.97, 0.0};
  BipedalSlipParams p;
  p.k = 0.0;
  expectThrowsNaming([&] { (void)vloState(p, z, 824.0); }, "k");
  p.k = -5.0;
  expectThrowsNaming([&] { (void)findVloFixedPoint(p, z); }, "k");
  p = {};
  for (double a : {0.0, -0.1, 0.5 * std::numbers::pi, 2.0}) {
    p.angle_of_attack = a;
    expectThrowsNaming([&] { (void)simulateBipedalSlip(p, vloHybridState(BipedalSlipParams{}, z, 824.0)); },
                       "angle_of_attack");
  }
  p = {};
  expectThrowsNaming([&] { (void)vloState(p, z, 700.0); }, "energy");  // m g y alone is 761 J
  p.energy = 700.0;
  expectThrowsNaming([&] { (void)findVloFixedPoint(p, z); }, "energy");
  p = {};
  expectThrowsNaming([&] { (void)vloState(p, {1.2, 0.0}, 824.0); }, "height");
  p.mass = 0.0;
  expectThrowsNaming([&] { validateBipedalSlipParams(p); }, "mass");
  p = {};
  SlipSimOptions o;
  o.k_E = -1.0;
  expectThrowsNaming([&] { (void)simulateBipedalSlip(p, vloHybridState(p, z, 824.0), o); }, "k_E");
  o = {};
  o.touchdown_loss = 1.5;
  expectThrowsNaming([&] { (void)simulateBipedalSlip(p, vloHybridState(p, z, 824.0), o); }, "touchdown_loss");
  BipedalSlipState longleg;
  longleg.x = {0.0, 1.1};
  expectThrowsNaming([&] { (void)simulateBipedalSlip(p, longleg); }, "initial.foot[left]");
}

}  // namespace
}  // namespace slipstep::bipedal_slip
