// Guo, Macnab and Pieper's 4-link hopper by the paper's own models: the flight with the foot
// held level and the ankle torque acting on the shank alone (section III.A: the coordinates
// (P_g, Theta) have no foot angle), the stance model (25) with its Coriolis term saturated
// (section IV.A), and the reading of the paper's "energy consumed" that its numbers support.
// Checked against independent computations: the stance model against the constrained dynamics
// and against inverse dynamics, the held foot's flight against the angular-momentum balance
// (the ankle torque is the only external moment), the work accumulators against quadrature of
// the sampled power. These tests optimise their gaits (a few seconds in all): the paper's model
// is a study whose gaits no plant runs, so none is stored in data/gaits.
#include <slipstep/execution/robots/guo4_gait.hpp>
#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "guo_gaits.hpp"

namespace guo_paper {
using namespace slipstep::multibody;
using namespace slipstep::execution;

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// The coarse discretisation of test_guo.cpp's paper problem (10 flight, 8 stance intervals), on
// the paper's flight model. The stance drops (30) and (28): with them the paper's postures have
// no feasible stance on the real sole under any Coriolis limit (PaperModelZmpStillInfeasible).
guo4::ShootingOptions paperModelOptions() {
  guo4::ShootingOptions o = guo_gaits::coarseOptions();
  o.stance_intervals = 8;
  o.flight_model = guo4::FlightModel::paper_foot_held_level;
  o.zmp_constraint = false;
  o.liftoff_constraint = false;
  return o;
}

const guo4::Gait& paperModelGait() {
  static const guo4::Gait g = guo4::optimiseGait(guo_gaits::robot().model, guo4::GaitParams{}, paperModelOptions());
  return g;
}

// The same problem with \p change applied to the options (ctest runs each test in its own
// process, so a variant optimises its own flight rather than wait for paperModelGait's).
template <class Change>
guo4::Gait paperModelVariant(Change&& change) {
  guo4::ShootingOptions o = paperModelOptions();
  change(o);
  return guo4::optimiseGait(guo_gaits::robot().model, guo4::GaitParams{}, o);
}

// Stance states near Table II's postures: the sole flat at the origin and at rest.
struct StanceState {
  Eigen::VectorXd q, qd;
  Eigen::Vector3d u;
};
std::vector<StanceState> stanceStates(const Model& model) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> angle(-10.0 * kDegree, 10.0 * kDegree), rate(-6.0, 6.0), torque(-25.0, 25.0);
  std::vector<StanceState> out;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d theta = Eigen::Vector3d(80.0, 112.0, 85.0) * kDegree + Eigen::Vector3d(angle(rng), angle(rng), angle(rng));
    const Eigen::Vector3d rates(rate(rng), rate(rng), rate(rng));
    out.push_back({guo4::configurationOf(model, theta, Eigen::Vector2d::Zero()),
                   guo4::velocityOf(model, rates, Eigen::Vector2d::Zero()), Eigen::Vector3d(torque(rng), torque(rng), torque(rng))});
  }
  return out;
}

// qd_joints = T Theta' with the sole at rest, by central differences of configurationOf
// (independent of velocityOf, which paperStanceDynamics uses; the map is linear, so exact to
// rounding).
Eigen::Matrix3d thetaToJoints(const Model& model) {
  const Eigen::Vector3d theta0 = Eigen::Vector3d(80.0, 112.0, 85.0) * kDegree;
  Eigen::Matrix3d T;
  for (int i = 0; i < 3; ++i) {
    const double h = 1e-6;
    const Eigen::VectorXd qp = guo4::configurationOf(model, theta0 + h * Eigen::Vector3d::Unit(i), Eigen::Vector2d::Zero());
    const Eigen::VectorXd qm = guo4::configurationOf(model, theta0 - h * Eigen::Vector3d::Unit(i), Eigen::Vector2d::Zero());
    T.col(i) = ((qp - qm) / (2.0 * h)).tail<3>();
  }
  return T;
}

// The work accumulators of the shooting against the trapezoidal rule on its own samples of the
// power (the power has kinks where a joint's rate changes sign: 2 % is the quadrature's error
// at 4 samples per interval, not the accumulator's).
void checkWorkAccumulators(const Model& model, const guo4::Gait& g) {
  const auto& dofs = model.actuatedDofs();
  for (const guo4::OptimisedPhase* ph : {&g.flight, &g.stance}) {
    double absolute = 0.0, positive = 0.0, effort = 0.0;
    for (std::size_t i = 0; i + 1 < ph->samples.size(); ++i) {
      const guo4::Sample& a = ph->samples[i];
      const guo4::Sample& b = ph->samples[i + 1];
      if (b.t <= a.t) continue;  // an interval's end sample and the next one's start
      for (int j = 0; j < 3; ++j) {
        const double pa = a.u[j] * a.qd[dofs[static_cast<std::size_t>(j)]];
        const double pb = b.u[j] * b.qd[dofs[static_cast<std::size_t>(j)]];
        absolute += 0.5 * (std::abs(pa) + std::abs(pb)) * (b.t - a.t);
        positive += 0.5 * (std::max(0.0, pa) + std::max(0.0, pb)) * (b.t - a.t);
        effort += 0.25 * (a.u[j] * a.u[j] + b.u[j] * b.u[j]) * (b.t - a.t);
      }
    }
    EXPECT_NEAR(ph->absolute_work, absolute, 0.02 * absolute);
    EXPECT_NEAR(ph->positive_work, positive, 0.02 * positive);
    EXPECT_NEAR(ph->energy, effort, 1e-9 * effort);  // piecewise-constant torques: exact
  }
}

// Without a limit the paper's stance model is the robot's constrained dynamics (KKT, the sole
// as a holonomic constraint): the same accelerations and the same ground force and moment.
TEST(GuoPaperModel, UnsaturatedStanceModelIsTheConstrainedDynamics) {
  const Model& model = guo_gaits::robot().model;
  Data data(model), ref(model);
  const std::array<int, 1> sole{model.contactIndex("sole")};
  for (const StanceState& s : stanceStates(model)) {
    const guo4::StanceDynamics sd =
        guo4::paperStanceDynamics(model, data, s.q, s.qd, s.u, std::numeric_limits<double>::infinity());
    ASSERT_EQ(constrainedForwardDynamics(model, ref, s.q, s.qd, model.actuationMatrix() * s.u, sole), DynamicsStatus::ok);
    EXPECT_FALSE(sd.saturated);
    EXPECT_LT((sd.qdd - ref.qdd).norm(), 1e-9 * (1.0 + ref.qdd.norm()));
    const ContactForce& f = ref.contact_forces.front();
    EXPECT_NEAR(sd.force_W[0], f.force_W[0], 1e-9);
    EXPECT_NEAR(sd.force_W[1], f.force_W[1], 1e-9);
    EXPECT_NEAR(sd.moment, f.moment, 1e-9);
  }
}

// With a limit, D Theta'' + clip(C Theta', limit) + G = B tau in the paper's coordinates, each
// term from inverse dynamics: D from rnea of unit accelerations, C Theta' = rnea(q, qd, 0) -
// rnea(q, 0, 0), G = rnea(q, 0, 0), mapped by the finite-difference T. The ground force is the
// whole robot's Newton-Euler on that motion: the root rows of rnea(q, qd, qdd).
TEST(GuoPaperModel, SaturatedStanceModelClipsOnlyTheCoriolisTorques) {
  const Model& model = guo_gaits::robot().model;
  Data data(model), id(model);
  const Eigen::Matrix3d T = thetaToJoints(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
  int clipped = 0;
  for (const StanceState& s : stanceStates(model))
    for (const double limit : {0.0, 0.5, 2.0}) {
      const guo4::StanceDynamics sd = guo4::paperStanceDynamics(model, data, s.q, s.qd, s.u, limit);
      const Eigen::VectorXd g = rnea(model, id, s.q, zero, zero);
      const Eigen::Vector3d G = T.transpose() * g.tail<3>();
      const Eigen::Vector3d C = T.transpose() * (rnea(model, id, s.q, s.qd, zero) - g).tail<3>();
      const Eigen::Vector3d Bu = T.transpose() * (model.actuationMatrix() * s.u).tail<3>();
      EXPECT_LT(sd.qdd.head<3>().norm(), 1e-15);  // the sole does not move
      const Eigen::Vector3d D_thdd = T.transpose() * (rnea(model, id, s.q, zero, sd.qdd) - g).tail<3>();
      const Eigen::Vector3d clipC = C.cwiseMax(-limit).cwiseMin(limit);
      EXPECT_LT((D_thdd + clipC + G - Bu).norm(), 1e-7) << "limit " << limit;
      EXPECT_EQ(sd.saturated, (C - clipC).norm() > 0.0);
      clipped += sd.saturated ? 1 : 0;
      const Eigen::VectorXd root = rnea(model, id, s.q, s.qd, sd.qdd).head<3>();
      EXPECT_NEAR(sd.force_W[0], root[0], 1e-9);
      EXPECT_NEAR(sd.force_W[1], root[1], 1e-9);
      EXPECT_NEAR(sd.moment, root[2], 1e-9);
    }
  EXPECT_GT(clipped, 6);  // the limits bite on most of these states
}

// The paper's flight: the foot stays level, the CoM flies ballistically, and the angular
// momentum about the CoM changes by the integral of the ankle torque alone (the foot is
// massless with its centre at the ankle, so the torque holding it level equals the ankle
// torque; the physical flight conserves it). Then the costs, beside the paper's 4.2 J.
TEST(GuoPaperModel, FlightWithTheFootHeldLevelIsNearlyPassive) {
  const Model& model = guo_gaits::robot().model;
  const guo4::Gait& g = paperModelGait();
  ASSERT_TRUE(g.boundary.ok);
  ASSERT_TRUE(g.flight.ok) << g.flight.message;
  Data d(model);
  const double H0 = angularMomentumAboutCom(model, d, g.boundary.q_to, g.boundary.qd_to);
  double max_foot_angle = 0.0, max_vx_error = 0.0, max_momentum_error = 0.0;
  for (const guo4::Sample& s : g.flight.samples) {
    max_foot_angle = std::max(max_foot_angle, std::abs(s.q[2]));
    max_vx_error = std::max(max_vx_error, std::abs(centerOfMassVelocity(model, d, s.q, s.qd)[0] - g.params.speed));
    // The integral of the piecewise-constant ankle torque up to s.t.
    double impulse = 0.0;
    for (int k = 0; k < g.flight.torques.rows(); ++k)
      impulse += g.flight.torques(k, 0) * std::clamp(s.t - k * g.flight.dt, 0.0, g.flight.dt);
    max_momentum_error = std::max(max_momentum_error, std::abs(angularMomentumAboutCom(model, d, s.q, s.qd) - H0 - impulse));
  }
  EXPECT_LT(max_foot_angle, 1e-12);
  EXPECT_LT(max_vx_error, 1e-6);   // the fixed-step RK4 of the shooting (8 steps per interval)
  EXPECT_LT(max_momentum_error, 1e-6);
  const double H1 = angularMomentumAboutCom(model, d, g.flight.q_end, g.flight.qd_end);
  EXPECT_NEAR(H0, -0.125, 5e-4);  // the README: -0.125 -> -0.030 kg m^2/s
  EXPECT_NEAR(H1, -0.030, 5e-4);
  // The README's figures: the cost (32) 3.62 and the motors' absolute work 5.09 (paper 4.2).
  EXPECT_NEAR(g.flight_energy, 3.62, 5e-3);
  EXPECT_NEAR(g.flight.absolute_work, 5.09, 5e-3);
  std::printf("[guo paper model] flight: cost (32) %.3f, absolute work %.3f J, positive work %.3f J (paper 4.2)\n",
              g.flight_energy, g.flight.absolute_work, g.flight.positive_work);
}

// The stance from the paper-model flight's impact, exact dynamics: its cost (32) is 112.4, three
// times the paper's 39.0 J, but its motors' absolute work is 38.6 J. The stance's absolute work
// barely depends on which constraints are imposed (the relaxed problem's, 38.1: test_guo.cpp),
// so "energy consumed" read as absolute work reproduces the paper's stance; the cost of
// transport (E_fl + E_st) / (M g Ls) by the same reading is 1.65 (paper 1.6).
TEST(GuoPaperModel, StanceAbsoluteWorkIsThePapersEnergy) {
  const Model& model = guo_gaits::robot().model;
  const guo4::Gait& g = paperModelGait();
  ASSERT_TRUE(g.stance.ok) << g.stance.message;
  checkWorkAccumulators(model, g);
  EXPECT_NEAR(g.impact.energy_lost, 0.615, 5e-4);
  EXPECT_NEAR(g.stance_energy, 112.4, 0.05);
  EXPECT_NEAR(g.stance.absolute_work, 38.6, 0.05);
  const double weight_step = model.totalMass() * model.gravity() * g.params.step_length;
  EXPECT_NEAR((g.flight.absolute_work + g.stance.absolute_work) / weight_step, 1.65, 5e-3);
  EXPECT_NEAR(g.cost_of_transport, 4.38, 5e-3);  // by the cost (32)
  // Where its centre of pressure goes: from 0.123 m behind the ankle (7.3 cm beyond the heel).
  double zmp_min = INFINITY;
  for (const guo4::Sample& s : g.stance.samples)
    if (s.fy > 1.0) zmp_min = std::min(zmp_min, s.zmp);
  EXPECT_NEAR(zmp_min, -0.123, 5e-4);
  std::printf("[guo paper model] stance: cost (32) %.2f, absolute work %.2f J (paper 39.0); CoT by work %.3f (paper 1.6)\n",
              g.stance_energy, g.stance.absolute_work, (g.flight.absolute_work + g.stance.absolute_work) / weight_step);
}

// The paper's saturation of H(q, qd) qd is not what makes its stance cheap: at every limit tried
// (none: 112.4 above; 10 N m; 0, the term dropped) the cheapest stance by (32) costs 109 J or
// more, even without (28) and (30).
TEST(GuoPaperModel, NoCoriolisSaturationBringsTheStanceCostTo39J) {
  for (const double limit : {10.0, 0.0}) {
    const guo4::Gait g = paperModelVariant([&](guo4::ShootingOptions& o) { o.stance_coriolis_limit = limit; });
    ASSERT_TRUE(g.stance.ok) << "limit " << limit << ": " << g.stance.message;
    EXPECT_GT(g.stance_energy, 109.0) << "limit " << limit;
    EXPECT_NEAR(g.stance_energy, limit > 0.0 ? 109.7 : 132.3, 0.05) << "limit " << limit;  // the README's
    std::printf("[guo paper model] Coriolis limit %4.1f N m: stance cost (32) %.2f, absolute work %.2f J\n", limit,
                g.stance_energy, g.stance.absolute_work);
  }
}

// With the ZMP constraint (30) on the real sole the paper's postures still have no stance, with
// the paper's flight and with the Coriolis term dropped (the restoration and SLSQP end with the
// centre of pressure centimetres outside the sole; fewer evaluations than the others, since
// neither gets closer with more).
TEST(GuoPaperModel, PaperModelZmpStillInfeasible) {
  for (const double limit : {std::numeric_limits<double>::infinity(), 0.0}) {
    const guo4::Gait g = paperModelVariant([&](guo4::ShootingOptions& o) {
      o.zmp_constraint = true;
      o.stance_coriolis_limit = limit;
      o.restoration_iterations = 60;
      o.max_evaluations = 60;
    });
    EXPECT_FALSE(g.stance.ok) << "limit " << limit;
    EXPECT_GT(g.stance.max_inequality_violation, 0.01) << "limit " << limit;
    std::printf("[guo paper model] with (30), Coriolis limit %g: stance %s\n", limit, g.stance.message.c_str());
  }
}

// A gait of the paper's flight model cannot be replayed on a plant.
TEST(GuoPaperModel, ControllerRefusesThePapersFlightModel) {
  guo4::Gait g;
  g.flight_model = guo4::FlightModel::paper_foot_held_level;
  EXPECT_THROW((void)guo4::gaitController(guo_gaits::robot().model, g, paperModelOptions()), std::invalid_argument);
  g.flight_model = guo4::FlightModel::physical;
  EXPECT_NO_THROW((void)guo4::gaitController(guo_gaits::robot().model, g, paperModelOptions()));
}

}  // namespace guo_paper
