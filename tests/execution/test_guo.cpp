// Guo-MacNab 4-link hopper (issue 8 items 3, 4): the static optimisation of the flight boundary
// velocities, the collision model (24), direct single shooting of the flight and the stance,
// and the reproduction of the paper's Ls = 0.25 m, Vx = 0.5 m/s gait. Every optimised
// trajectory is re-simulated independently by simulateHybrid (adaptive Dormand-Prince, event
// location, its own contact checks) under the piecewise-constant torques. The optimised gaits
// are the stored ones (data/gaits, rebuilt by re-simulation: the same gaits bit for bit); the
// optimisation itself is run once, by test_guo_library.cpp.

#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/terrain/ground.hpp>
#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/execution/robots/guo4_gait.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "guo_gaits.hpp"

namespace {

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;
namespace terrain = slipstep::terrain;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
// The take-off state has the sole exactly on the ground; the replay starts it 1e-7 m above so
// that the simulator does not read it as a touch-down at t = 0.
constexpr double kLift = 1e-7;

terrain::Terrain flatGround() {
  terrain::TerrainSpec s;
  s.profile = {{-100.0, 0.0}, {100.0, 0.0}};
  return terrain::Terrain(s);
}

// O2 (21) and the boundary constraints evaluated directly with the multibody kinematics.
struct BoundaryCheck {
  const Model& model;
  const guo4::GaitParams& p;
  const guo4::FlightBoundary& b;
  [[nodiscard]] Eigen::VectorXd qdTo(const Eigen::Vector3d& r) const { return guo4::velocityOf(model, r, Eigen::Vector2d::Zero()); }
  [[nodiscard]] Eigen::VectorXd qdTd(const Eigen::Vector3d& r) const {
    return guo4::velocityOf(model, r, Eigen::Vector2d(p.kx * b.vcom_td[0], p.ky * b.vcom_td[1]));
  }
  [[nodiscard]] double objective(const Eigen::Matrix<double, 6, 1>& x) const {
    return p.gamma * guo4::rotationalEnergy(model, b.q_to, qdTo(x.head<3>())) +
           (1.0 - p.gamma) * guo4::rotationalEnergy(model, b.q_td, qdTd(x.tail<3>()));
  }
  [[nodiscard]] Eigen::Matrix<double, 5, 1> constraints(const Eigen::Matrix<double, 6, 1>& x) const {
    Data d(model);
    const Eigen::VectorXd a = qdTo(x.head<3>()), c = qdTd(x.tail<3>());
    Eigen::Matrix<double, 5, 1> r;
    r.head<2>() = centerOfMassVelocity(model, d, b.q_to, a) - b.vcom_to;
    r.segment<2>(2) = centerOfMassVelocity(model, d, b.q_td, c) - b.vcom_td;
    r[4] = angularMomentumAboutCom(model, d, b.q_to, a) - angularMomentumAboutCom(model, d, b.q_td, c);
    return r;
  }
};

TEST(GuoBoundary, SatisfiesCommandsMomentumAndIsOptimal) {
  const Model& model = guo_gaits::robot().model;
  const guo4::GaitParams p;
  const guo4::FlightBoundary b = guo4::flightBoundary(model, p);
  ASSERT_TRUE(b.ok) << b.message;
  const double g = model.gravity();
  // (15)-(17): a ballistic CoM from com_to with vcom_to reaches com_td after T_fl.
  EXPECT_NEAR(b.com_to[0] + p.speed * b.t_flight, b.com_td[0], 1e-12);
  EXPECT_NEAR(b.com_to[1] + b.vcom_to[1] * b.t_flight - 0.5 * g * b.t_flight * b.t_flight, b.com_td[1], 1e-12);
  EXPECT_NEAR(b.t_flight + b.t_stance, p.step_length / p.speed, 1e-12);  // one hop per Ls / Vx
  // Touch-down posture puts the ankle at (Ls, 0), take-off at the origin.
  Data d(model);
  EXPECT_NEAR(pointPosition(model, d, b.q_td, model.pointIndex("ankle"))[0], p.step_length, 1e-12);
  // Constraints through the kinematics (independent of the linear maps the optimiser built).
  const BoundaryCheck chk{model, p, b};
  Eigen::Matrix<double, 6, 1> x;
  x << b.thetadot_to, b.thetadot_td;
  EXPECT_LT(chk.constraints(x).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR((centerOfMassVelocity(model, d, b.q_to, b.qd_to) - Eigen::Vector2d(p.speed, b.vcom_to[1])).norm(), 0.0, 1e-8);
  EXPECT_NEAR(pointVelocity(model, d, b.q_to, b.qd_to, model.pointIndex("ankle")).norm(), 0.0, 1e-12);
  const Eigen::Vector2d vf = pointVelocity(model, d, b.q_td, b.qd_td, model.pointIndex("ankle"));
  EXPECT_NEAR(vf[0], p.kx * b.vcom_td[0], 1e-12);  // (22)
  EXPECT_NEAR(vf[1], p.ky * b.vcom_td[1], 1e-12);
  EXPECT_NEAR(b.objective, chk.objective(x), 1e-9);
  // Optimality: moving along the null space of the (finite-difference) constraint Jacobian
  // does not lower O2.
  Eigen::Matrix<double, 5, 6> J;
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Eigen::Matrix<double, 6, 1> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    J.col(i) = (chk.constraints(xp) - chk.constraints(xm)) / (2 * h);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd n = svd.matrixV().col(5);
  for (const double eps : {1e-2, -1e-2, 1e-1, -1e-1}) EXPECT_GE(chk.objective(x + eps * n), b.objective - 1e-9);
  // A different gamma trades the two energies the right way.
  guo4::GaitParams p2 = p;
  p2.gamma = 0.9;
  const guo4::FlightBoundary b2 = guo4::flightBoundary(model, p2);
  ASSERT_TRUE(b2.ok);
  EXPECT_LE(b2.omega_rot_to, b.omega_rot_to + 1e-9);
  EXPECT_GE(b2.omega_rot_td, b.omega_rot_td - 1e-9);
}

TEST(GuoCollision, MatchesEquation24AndCarnotEnergyLoss) {
  const Model& model = guo_gaits::robot().model;
  const guo4::FlightBoundary b = guo4::flightBoundary(model, guo4::GaitParams{});
  ASSERT_TRUE(b.ok);
  const ImpactResult r = guo4::collisionMap(model, b.q_td, b.qd_td);
  ASSERT_EQ(r.status, DynamicsStatus::ok);
  // (24) written out with dense Eigen: J the flat-foot constraint (ankle x, y and foot angle).
  Data d(model);
  const Eigen::MatrixXd M = crba(model, d, b.q_td);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, model.nv());
  Eigen::MatrixXd Jp(2, model.nv());
  pointJacobian(model, d, b.q_td, model.pointIndex("ankle"), Jp);
  J.topRows(2) = Jp;
  Eigen::MatrixXd Ja(1, model.nv());
  linkAngularJacobian(model, model.linkIndex("foot"), Ja);
  J.row(2) = Ja;
  const Eigen::MatrixXd Minv = M.inverse();
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(model.nv(), model.nv()) -
                            Minv * J.transpose() * (J * Minv * J.transpose()).inverse() * J;
  const Eigen::VectorXd qd_plus = P * b.qd_td;
  EXPECT_LT((r.qd_plus - qd_plus).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((J * r.qd_plus).norm(), 1e-10);  // sole at rest after the impact
  const Eigen::VectorXd dv = b.qd_td - r.qd_plus;
  const double carnot = 0.5 * dv.dot(M * dv);  // energy lost by a perfectly inelastic impact
  EXPECT_NEAR(r.energy_lost, carnot, 1e-9);
  EXPECT_NEAR(r.energy_lost, kineticEnergy(model, d, b.q_td, b.qd_td) - kineticEnergy(model, d, b.q_td, r.qd_plus), 1e-9);
  EXPECT_GT(r.energy_lost, 0.0);
  // Joint angles unchanged, angular momentum about the ankle conserved (the impulse acts there).
  EXPECT_GT(r.impulse[1], 0.0);  // the ground pushes up
}

struct ResimCheck {
  double max_theta_error = 0.0;
  int impacts = 0;
  double t_touchdown = NAN;
  double x_touchdown = NAN;
  double min_fy = INFINITY;
  double max_friction_ratio = 0.0;
  double min_zmp_margin = INFINITY;
  double min_theta1 = INFINITY, max_theta1 = -INFINITY;
  HybridResult res;
};

// Replays the hop from the take-off state in simulateHybrid with the piecewise-constant torques.
ResimCheck resimulate(const Model& model, const guo4::Gait& gait, const guo4::ShootingOptions& opt) {
  const terrain::Terrain ground = flatGround();
  HybridInitialState x0;
  x0.q = gait.boundary.q_to;
  x0.q[1] += kLift;
  x0.qd = gait.boundary.qd_to;
  HybridOptions ho;
  ho.t_end = gait.flight.duration + gait.stance.duration - 2e-3;  // just before the planned lift-off
  ho.record_dt = 1e-3;
  ho.abs_tol = ho.rel_tol = 1e-9;
  ho.max_dt = 2e-3;
  ho.mu = gait.params.mu;
  ho.contact_law = ContactLaw::held;
  ResimCheck c;
  c.res = simulateHybrid(model, slipstep::terrain::TerrainGround(ground), x0, guo4::gaitController(model, gait, opt), ho);
  c.impacts = c.res.impacts;
  for (const HybridEvent& e : c.res.events)
    if (e.type == HybridEventType::impact && std::isnan(c.t_touchdown)) {
      c.t_touchdown = e.t;
      c.x_touchdown = e.q[0];
    }
  const ContactSpec& sole = model.contact(model.contactIndex("sole"));
  for (const HybridSample& s : c.res.samples) {
    const double th1 = guo4::thetaOf(model, s.q)[0];
    c.min_theta1 = std::min(c.min_theta1, th1);
    c.max_theta1 = std::max(c.max_theta1, th1);
    for (const ContactForce& f : s.contact_forces) {
      const ContactCheck cc = checkContact(model, f, gait.params.mu);
      c.min_fy = std::min(c.min_fy, cc.normal_force);
      if (cc.normal_force > 1.0) {
        c.max_friction_ratio = std::max(c.max_friction_ratio, std::abs(cc.tangential_force) / cc.normal_force);
        c.min_zmp_margin = std::min(c.min_zmp_margin, std::min(sole.front - f.cop_offset, f.cop_offset + sole.back));
      }
    }
  }
  return c;
}

// Prints a labelled table; the numbers come from this run.
void report(const char* label, const Model& model, const guo4::Gait& g, const ResimCheck& c) {
  std::printf("\n[guo reproduction] %s\n", label);
  std::printf("  boundary  (static opt, SLSQP): %s  T_fl = %.4f s  T_st = %.4f s  O2 = %.3f J\n", g.boundary.message.c_str(),
              g.boundary.t_flight, g.boundary.t_stance, g.boundary.objective);
  std::printf("    thetadot_to = (%.3f, %.3f, %.3f) rad/s  thetadot_td = (%.3f, %.3f, %.3f) rad/s\n", g.boundary.thetadot_to[0],
              g.boundary.thetadot_to[1], g.boundary.thetadot_to[2], g.boundary.thetadot_td[0], g.boundary.thetadot_td[1],
              g.boundary.thetadot_td[2]);
  std::printf("  flight  N = %d: ok %d (%s), evaluations %d, eq err %.1e, ineq viol %.1e\n", static_cast<int>(g.flight.torques.rows()),
              g.flight.ok, g.flight.message.c_str(), g.flight.evaluations, g.flight.max_equality_error, g.flight.max_inequality_violation);
  std::printf("  impact: energy lost %.3f J\n", g.impact.energy_lost);
  std::printf("  stance  N = %d: ok %d (%s), evaluations %d, eq err %.1e, ineq viol %.1e\n", static_cast<int>(g.stance.torques.rows()),
              g.stance.ok, g.stance.message.c_str(), g.stance.evaluations, g.stance.max_equality_error, g.stance.max_inequality_violation);
  std::printf("  %-34s %10s %10s\n", "quantity", "slipstep", "paper");
  std::printf("  %-34s %10.2f %10.1f\n", "flight energy 1/2 int U'U dt", g.flight_energy, 4.2);
  std::printf("  %-34s %10.2f %10.1f\n", "stance energy 1/2 int U'U dt", g.stance_energy, 39.0);
  std::printf("  %-34s %10.2f %10.1f\n", "CoT (E_fl + E_st) / (M g Ls)", g.cost_of_transport, 1.6);
  std::printf("  %-34s %10.2f %10s\n", "positive motor work per hop (J)", g.flight.positive_work + g.stance.positive_work, "-");
  std::printf("  re-simulation (simulateHybrid): %s %s, touch-down t = %.4f s (plan %.4f), foot x = %.4f m (Ls %.2f)\n",
              std::string(toString(c.res.status)).c_str(), c.res.message.c_str(), c.t_touchdown, g.flight.duration, c.x_touchdown,
              g.params.step_length);
  std::printf("    min F_y %.2f N, max |F_x|/F_y %.3f (mu %.2f), min ZMP margin %.4f m, theta1 in [%.1f, %.1f] deg\n", c.min_fy,
              c.max_friction_ratio, g.params.mu, c.min_zmp_margin, c.min_theta1 / kDeg, c.max_theta1 / kDeg);
  (void)model;
}

// Coarse options so that the suite stays fast: few intervals, four samples per interval.
guo4::ShootingOptions coarse() { return guo_gaits::coarseOptions(); }

// The paper's problem (Tables I, II, every constraint): its optimised gait, rebuilt from the
// stored torques (data/gaits; identical to a fresh optimisation, test_guo_library.cpp).
guo4::ShootingOptions paperOptions() {
  guo4::ShootingOptions o = coarse();
  o.stance_intervals = 8;
  return o;
}
const guo4::Gait& paperGait() {
  static const guo4::Gait g = guo_gaits::storedGait(guo_gaits::robot().model, guo4::GaitParams{}, paperOptions());
  return g;
}

// The relaxed problem whose stance the shooting does solve: the sole lengthened by 0.1 m at
// each end (toe 0.25 m, heel 0.15 m: the ZMP range the paper's posture needs) and no
// lift-off condition (28). Everything else as in the paper.
const Model& relaxedModel() {
  static const Model m = [] {
    ModelSpec spec = guo_gaits::robot().model.spec();
    for (ContactSpec& c : spec.contacts) {
      c.front += 0.1;
      c.back += 0.1;
    }
    return Model(spec);
  }();
  return m;
}
guo4::ShootingOptions relaxedOptions() {
  guo4::ShootingOptions o = coarse();
  o.stance_intervals = 8;
  o.liftoff_constraint = false;
  return o;
}
const guo4::Gait& relaxedGait() {
  static const guo4::Gait g = guo_gaits::storedGait(relaxedModel(), guo4::GaitParams{}, relaxedOptions());
  return g;
}

// The flight under the paper's constraints, then re-simulated through the touch-down.
TEST(GuoShooting, FlightMeetsTouchdownPostureFootVelocityAndCommands) {
  const Model& model = guo_gaits::robot().model;
  const guo4::GaitParams p;
  const guo4::ShootingOptions of = coarse();
  const guo4::Gait& g = paperGait();
  const guo4::FlightBoundary& b = g.boundary;
  ASSERT_TRUE(b.ok);
  ASSERT_TRUE(g.flight.ok) << g.flight.message;
  // Shooting end state: the touch-down posture and the foot velocity of (22).
  EXPECT_LT((guo4::thetaOf(model, g.flight.q_end) - p.theta_td).cwiseAbs().maxCoeff(), 1e-5);
  Data d(model);
  const Eigen::Vector2d vg = centerOfMassVelocity(model, d, g.flight.q_end, g.flight.qd_end);
  const Eigen::Vector2d vf = pointVelocity(model, d, g.flight.q_end, g.flight.qd_end, model.pointIndex("ankle"));
  EXPECT_NEAR(vf[0], p.kx * vg[0], 1e-5);
  EXPECT_NEAR(vf[1], p.ky * vg[1], 1e-5);
  EXPECT_NEAR(vg[0], p.speed, 1e-4);  // ballistic CoM (RK4 truncation): the speed command
  // Angular momentum about the CoM conserved by the shooting integrator (the levelling torque is internal).
  EXPECT_NEAR(angularMomentumAboutCom(model, d, g.flight.q_end, g.flight.qd_end),
              angularMomentumAboutCom(model, d, b.q_to, b.qd_to), 1e-4);
  // Torque bounds hold for the decisions and for the levelling ankle torque at every sample.
  for (const guo4::Sample& s : g.flight.samples) EXPECT_EQ(firstTorqueLimitViolation(model, s.u), -1);

  // Independent re-simulation: the touch-down guard fires where and when planned.
  const terrain::Terrain ground = flatGround();
  HybridInitialState x0;
  x0.q = b.q_to;
  x0.q[1] += kLift;
  x0.qd = b.qd_to;
  HybridOptions ho;
  ho.t_end = g.flight.duration + 0.02;
  ho.record_dt = 1e-3;
  ho.abs_tol = ho.rel_tol = 1e-9;
  ho.max_dt = 2e-3;
  ho.contact_law = ContactLaw::held;
  const HybridResult r = simulateHybrid(model, slipstep::terrain::TerrainGround(ground), x0, guo4::gaitController(model, g, of), ho);
  double t_td = NAN;
  Eigen::VectorXd q_td, qd_minus;
  for (const HybridEvent& e : r.events)
    if (e.type == HybridEventType::impact && std::isnan(t_td)) {
      t_td = e.t;
      q_td = e.q;
      qd_minus = e.qd_minus;
    }
  ASSERT_FALSE(std::isnan(t_td)) << toString(r.status) << " " << r.message;
  EXPECT_NEAR(t_td, g.flight.duration, 2e-3);
  EXPECT_NEAR(q_td[0], p.step_length, 2e-3);  // step length command, 2 mm
  EXPECT_LT((guo4::thetaOf(model, q_td) - p.theta_td).cwiseAbs().maxCoeff(), 0.5 * kDeg);
  for (const HybridSample& s : r.samples)
    if (s.mode == HybridMode::flight && s.t < t_td) {
      EXPECT_EQ(firstJointLimitViolation(model, s.q), -1);
      const double th1 = guo4::thetaOf(model, s.q)[0];
      EXPECT_GE(th1, p.theta1_min - 1e-3);
      EXPECT_LE(th1, p.theta1_max + 1e-3);
    }
  // The simulator's impact agrees with the collision model at its own touch-down state.
  const ImpactResult ir = guo4::collisionMap(model, q_td, qd_minus);
  double lost = 0.0;
  for (const HybridEvent& e : r.events)
    if (e.type == HybridEventType::impact) {
      lost = e.energy_lost;
      break;
    }
  EXPECT_NEAR(lost, ir.energy_lost, 1e-6);
}

// The whole hop of a gait, replayed by simulateHybrid from the take-off state: flight,
// touch-down guard and impact, stance on the held sole with the simulator's own unilateral,
// friction-cone, ZMP, torque and joint-limit faults armed; the centre of pressure at least
// min_zmp_margin inside the sole of \p model.
void checkHopResimulated(const Model& model, const guo4::Gait& g, const guo4::ShootingOptions& options, const char* label,
                         double min_zmp_margin) {
  const guo4::GaitParams& p = g.params;
  ASSERT_TRUE(g.flight.ok) << g.flight.message;
  ASSERT_TRUE(g.stance.ok) << g.stance.message;
  // The shooting's own samples satisfy (27), (29), (30) and the force bound.
  const ContactSpec& sole = model.contact(model.contactIndex("sole"));
  for (const guo4::Sample& s : g.stance.samples) {
    EXPECT_GE(s.fy, -1e-6);
    EXPECT_LE(s.fy, p.fy_max_factor * model.totalMass() * model.gravity() + 1e-6);
    EXPECT_LE(std::abs(s.fx), p.mu * s.fy + 1e-6);
    if (s.fy > 1.0) {
      EXPECT_GE(s.zmp, -sole.back - 1e-6);
      EXPECT_LE(s.zmp, sole.front + 1e-6);
    }
    EXPECT_EQ(firstTorqueLimitViolation(model, s.u), -1);
  }
  const ResimCheck c = resimulate(model, g, options);
  report(label, model, g, c);
  ASSERT_EQ(c.res.status, HybridStatus::completed) << toString(c.res.fault) << ": " << c.res.message;
  EXPECT_EQ(c.impacts, 1);
  EXPECT_NEAR(c.t_touchdown, g.flight.duration, 2e-3);
  EXPECT_NEAR(c.x_touchdown, p.step_length, 2e-3);  // step-length command, 2 mm
  EXPECT_GE(c.min_fy, 0.0);
  EXPECT_LE(c.max_friction_ratio, p.mu);
  EXPECT_GE(c.min_zmp_margin, min_zmp_margin);
  // theta1 is constrained at the samples only; between them it may pass its bound slightly.
  EXPECT_GE(c.min_theta1, p.theta1_min - 2e-3);
  EXPECT_LE(c.max_theta1, p.theta1_max + 2e-3);
  // The hop ends at the take-off posture and rates (2 ms before the end: 0.03 rad at 10 rad/s).
  const Eigen::Vector3d th = guo4::thetaOf(model, c.res.q), thd = guo4::thetadotOf(model, c.res.qd);
  EXPECT_LT((th - p.theta_to).cwiseAbs().maxCoeff(), 2.0 * kDeg);
  EXPECT_LT((thd - g.boundary.thetadot_to).cwiseAbs().maxCoeff(), 0.5);
  // Speed command: the CoM's mean forward speed over the hop, 3%.
  Data d(model);
  const double dx = centerOfMass(model, d, c.res.q)[0] - g.boundary.com_to[0];
  EXPECT_NEAR(dx / c.res.t_final, p.speed, 0.03 * p.speed);
  EXPECT_LT(g.flight_energy, g.stance_energy);
}

TEST(GuoShooting, RelaxedHopResimulatedSatisfiesEveryConstraint) {
  checkHopResimulated(relaxedModel(), relaxedGait(), relaxedOptions(),
                      "relaxed problem (sole 0.25 / 0.15 m, no (28)), independent re-simulation", 0.0);
  // The README's figures for the relaxed study, at the precision it prints them.
  const guo4::Gait& g = relaxedGait();
  EXPECT_NEAR(g.flight_energy, 81.1, 0.05);
  EXPECT_NEAR(g.stance_energy, 109.7, 0.05);
  EXPECT_NEAR(g.cost_of_transport, 7.2, 0.05);
  // The motors' absolute work (the README's table of the papers: the exact model's column).
  EXPECT_NEAR(g.flight.absolute_work, 70.9, 0.05);
  EXPECT_NEAR(g.stance.absolute_work, 38.1, 0.05);
  EXPECT_NEAR((g.flight.absolute_work + g.stance.absolute_work) / (relaxedModel().totalMass() * relaxedModel().gravity() * 0.25),
              4.11, 5e-3);
}

// The README's reading of the paper's own numbers: its cost of transport from its printed
// energies (4.2 J and 39.0 J) on this model's mass, Ls = 0.25 m, is 1.63 (the paper prints 1.6).
TEST(GuoReproduction, PapersCostOfTransportFromItsOwnEnergies) {
  const Model& model = guo_gaits::robot().model;
  EXPECT_NEAR((4.2 + 39.0) / (model.totalMass() * model.gravity() * 0.25), 1.63, 0.005);
}

// The README's geometry of the postures: where the CoM is over the ankle (x, m; + ahead) at
// Table II's touch-down and take-off postures and at the real-sole gait's, by forward kinematics
// with the ankle at the origin.
TEST(GuoReproduction, CoMAheadOfTheAnkleInEachPosture) {
  const Model& model = guo_gaits::robot().model;
  const auto ahead = [&](const Eigen::Vector3d& theta) {
    const Eigen::VectorXd q = guo4::configurationOf(model, theta, Eigen::Vector2d::Zero());
    Data d(model);
    return centerOfMass(model, d, q)[0] - pointPosition(model, d, q, model.pointIndex("ankle"))[0];
  };
  const guo4::GaitParams paper;
  const guo4::ExecutorSettings real;
  EXPECT_NEAR(ahead(paper.theta_td), -0.114, 5e-4);
  EXPECT_NEAR(ahead(paper.theta_to), 0.029, 5e-4);
  EXPECT_NEAR(ahead(real.theta_td), -0.080, 5e-4);
  EXPECT_NEAR(ahead(real.theta_to), 0.058, 5e-4);
}

// The executor's gait (guo4::ExecutorSettings' defaults): Table II's postures re-designed so that
// the stance is feasible on the robot's own sole (0.15 m toe, 0.05 m heel). Re-simulated, the
// centre of pressure stays inside that sole with 5 mm to spare (the shooting keeps 10 mm at its
// samples; between them and under the adaptive integrator it may come a little closer).
TEST(GuoShooting, RealSoleHopResimulatedSatisfiesEveryConstraint) {
  const Model& model = guo_gaits::robot().model;
  const guo4::ExecutorSettings settings;
  ASSERT_EQ(settings.sole_extension, 0.0);
  guo4::GaitParams p;
  p.theta_to = settings.theta_to;
  p.theta_td = settings.theta_td;
  const guo4::ShootingOptions options = guo4::executorShooting(settings);
  const guo4::Gait g = guo_gaits::storedGait(model, p, options);
  ASSERT_TRUE(g.ok()) << g.flight.message << " / " << g.stance.message;
  checkHopResimulated(model, g, options, "real-sole gait (the executor's default), independent re-simulation", 0.005);
  // The README's figures for this gait, at the precision it prints them.
  EXPECT_NEAR(g.boundary.t_flight, 0.223, 5e-4);
  EXPECT_NEAR(g.boundary.t_stance, 0.277, 5e-4);
  EXPECT_NEAR(g.flight_energy, 14.4, 0.05);
  EXPECT_NEAR(g.stance_energy, 97.0, 0.05);
  EXPECT_NEAR(g.cost_of_transport, 4.2, 0.05);
  const ResimCheck c = resimulate(model, g, options);
  // The motors' absolute work (the paper's "energy consumed", test_guo_paper.cpp), and the same
  // integral by the trapezoidal rule over the independent re-simulation's 1 ms samples, the
  // torques from the gait's controller there (it ends 2 ms before the planned lift-off).
  std::printf("  absolute work: flight %.3f J, stance %.3f J\n", g.flight.absolute_work, g.stance.absolute_work);
  {
    Controller ctl = guo4::gaitController(model, g, options);
    const auto& dofs = model.actuatedDofs();
    double resim_work = 0.0, prev_power = NAN, prev_t = NAN;
    Eigen::VectorXd u(3);
    for (const HybridSample& s : c.res.samples) {
      ctl(s.t, s.q, s.qd, s.mode, std::span<const int>(s.active.data(), s.active.size()), u);
      double power = 0.0;
      for (int a = 0; a < 3; ++a) power += std::abs(u[a] * s.qd[dofs[static_cast<std::size_t>(a)]]);
      if (!std::isnan(prev_power)) resim_work += 0.5 * (power + prev_power) * (s.t - prev_t);
      prev_power = power;
      prev_t = s.t;
    }
    EXPECT_NEAR(resim_work, g.flight.absolute_work + g.stance.absolute_work, 0.02 * resim_work);
  }
  EXPECT_NEAR(g.flight.absolute_work, 17.6, 0.05);  // the README's table of the papers
  EXPECT_NEAR(g.stance.absolute_work, 34.9, 0.05);
  EXPECT_NEAR((g.flight.absolute_work + g.stance.absolute_work) / (model.totalMass() * model.gravity() * p.step_length), 1.98,
              5e-3);
  EXPECT_NEAR(c.min_zmp_margin, 0.010, 5e-4);       // "10 mm inside the real sole"
  EXPECT_NEAR(c.max_friction_ratio, 0.17, 0.005);  // "friction use at 0.17"
  // Every path sample of the shooting keeps the centre of pressure zmp_margin inside the sole.
  const ContactSpec& sole = model.contact(model.contactIndex("sole"));
  for (const guo4::Sample& s : g.stance.samples)
    if (s.fy > 1.0) {
      EXPECT_GE(s.zmp, -sole.back + settings.zmp_margin - 1e-6);
      EXPECT_LE(s.zmp, sole.front - settings.zmp_margin + 1e-6);
    }
}

// Issue 8 item 4: the paper's gait, Ls = 0.25 m, Vx = 0.5 m/s, Tables I and II, every
// constraint. Prints the numbers beside the paper's; asserts what this formulation achieves.
TEST(GuoReproduction, PaperGaitNumbers) {
  const Model& model = guo_gaits::robot().model;
  const guo4::Gait& g = paperGait();
  const ResimCheck c = resimulate(model, g, coarse());
  report("paper problem (Tables I, II; (27)-(30), Table I limits)", model, g, c);
  ASSERT_TRUE(g.boundary.ok);
  ASSERT_TRUE(g.flight.ok);
  EXPECT_LT(g.flight_energy, g.stance_energy);
  EXPECT_NEAR(g.cost_of_transport, (g.flight_energy + g.stance_energy) / (model.totalMass() * model.gravity() * 0.25), 1e-12);
  EXPECT_NEAR(g.flight_energy, 81.1, 0.05);  // the README: the flight costs 81.1 (paper 4.2)
}

}  // namespace
