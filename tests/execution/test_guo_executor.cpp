// The 4-link executor (issue 8): a plan's steps executed on the Guo hopper with one optimised
// gait per command. Checked against independent computations: the step re-simulated with the
// gait's own controller alone (open-loop piecewise-constant torques, no executor, no PD), the
// shooting's fixed-step RK4 trajectory, the ground reaction rebuilt from the recorded states by
// a dense KKT solve, and the ZMP margin from the recorded GRF and the sole's lengths typed in
// from the paper's lf1 = 0.15 m, lf2 = 0.05 m.

#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/terrain/ground.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "guo_gaits.hpp"

namespace {

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;
namespace terrain = slipstep::terrain;

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kToe = 0.15, kHeel = 0.05;  // Guo's lf1, lf2 (m), by hand

SlipParams templateParams() {
  const SlipTemplate& t = guo_gaits::robot().slip;
  SlipSpec s;
  s.g = guo_gaits::robot().model.gravity();
  s.mass = t.mass;
  s.k_over_m = t.k / t.mass;
  s.l_k0 = 0.5 * t.l0;
  s.l_act0 = 0.5 * t.l0;
  return SlipParams(s);
}

terrain::Terrain flat() {
  terrain::TerrainSpec s;
  s.name = "flat";
  s.profile = {{-2.0, 0.0}, {4.0, 0.0}};
  return terrain::Terrain(s);
}

// The apex of the nominal gait's take-off (so the SLIP plan starts where the robot does).
double nominalApexHeight() {
  const guo4::FlightBoundary b = guo4::flightBoundary(guo4::executionModel(guo_gaits::robot().model, guo4::ExecutorSettings{}), guo4::GaitParams{});
  return b.com_to[1] + b.vcom_to[1] * b.vcom_to[1] / (2.0 * guo_gaits::robot().model.gravity());
}

// n symmetric jumps; at 85 deg from the nominal apex the SLIP steps 0.249 m, so every command
// rounds to the nominal gait (Ls 0.25 m): one gait for the whole suite, rebuilt from data/gaits.
std::vector<Jump> chain(const SlipParams& p, ApexState a, double alpha_td, int n) {
  std::vector<Jump> v;
  for (int i = 0; i < n; ++i) {
    v.push_back(symmetricJump(p, a, alpha_td, 0.0));
    EXPECT_TRUE(v.back().ok()) << v.back().reason;
    a = v.back().next_apex;
  }
  return v;
}

struct PlanRun {
  std::vector<Jump> steps;
  ExecutionResult r;
};
const PlanRun& flatRun() {
  static const PlanRun run = [] {
    PlanRun x;
    x.steps = chain(templateParams(), ApexState{0.0, nominalApexHeight(), 0.5}, 85.0 * kDegree, 2);
    ExecutorOptions o;
    o.guo.controller = guo4::Controller::gaits;
    o.guo.gait_library = guo_gaits::library();
    // The home plant with the robot's real sole, the gaits' own problem (the real-sole gait).
    x.r = executePlan(guo_gaits::robot(), flat(), templateParams(), x.steps, o);
    return x;
  }();
  return run;
}

}  // namespace

TEST(GuoExecutor, DetectsTheModelAndRefusesBadInput) {
  EXPECT_TRUE(guo4::isHopper(guo_gaits::robot()));
  EXPECT_EQ(executorSupports(guo_gaits::robot()), "");
  const slipstep::multibody::Robot t3 = loadModelFile(std::string(SLIPSTEP_DATA_DIR) + "/models/tamaddoni3.json");
  EXPECT_FALSE(guo4::isHopper(t3));
  EXPECT_EQ(executorSupports(t3), "");
  EXPECT_THROW((void)executePlan(guo_gaits::robot(), flat(), templateParams(), {}), std::invalid_argument);
  ExecutorOptions o;
  o.guo.sole_extension = -0.1;
  const auto steps = chain(templateParams(), ApexState{0.0, nominalApexHeight(), 0.5}, 85.0 * kDegree, 1);
  EXPECT_THROW((void)executePlan(guo_gaits::robot(), flat(), templateParams(), steps, o), std::invalid_argument);
}

namespace {
void firstStepAgreesWithTheGaitAloneAndTheShooting();
void groundReactionAndZmpMarginByHand();
}  // namespace

// One test for the three checks of the same run (ctest runs each test in its own process: the
// run, with its gait optimisation, is made once).
TEST(GuoExecutor, FlatPlanIsExecutedStepByStep) {
  const PlanRun& run = flatRun();
  const ExecutionResult& r = run.r;
  ASSERT_NE(r.status, ExecutionStatus::failed) << r.message;
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.executor, "guo_shooting");
  EXPECT_FALSE(r.relaxation.empty());
  EXPECT_EQ(r.gaits_optimised, 0) << "a gait of this plan is not in data/gaits: run scripts/regenerate-gaits.sh";
  for (const ExecutedStep& s : r.steps) {
    SCOPED_TRACE("step " + std::to_string(s.index));
    EXPECT_LT(s.foothold_error_rel, 0.02) << s.note;
    EXPECT_GT(s.t_takeoff, s.t_touchdown);
    EXPECT_GT(s.min_normal_force, 0.0);
    EXPECT_LE(s.peak_friction_use, guo4::GaitParams{}.mu + 1e-9);
    for (const JointTorquePeak& jp : s.torques) EXPECT_LE(jp.peak, jp.limit + 1e-9) << jp.joint;
    EXPECT_TRUE(std::isfinite(s.zmp_margin));
    // The commands: from the achieved previous foothold (step 0: the start) to the planned one.
    EXPECT_NEAR(s.speed_command, 0.5, 1e-12);
    if (s.index > 0) {
      const double ls = s.foothold_planned.x - r.steps[static_cast<std::size_t>(s.index - 1)].foothold_achieved.x;
      EXPECT_NEAR(s.step_length_command, std::round(ls / 0.01) * 0.01, 1e-12);
    }
  }
  // Report consistency: negative real-sole ZMP margins put the run out of tolerance.
  bool negative = false;
  for (const ExecutedStep& s : r.steps) negative = negative || s.zmp_margin < 0.0;
  if (negative) EXPECT_EQ(r.status, ExecutionStatus::degraded);
  {
    SCOPED_TRACE("first step against the gait alone and the shooting");
    firstStepAgreesWithTheGaitAloneAndTheShooting();
  }
  {
    SCOPED_TRACE("ground reaction and ZMP margin by hand");
    groundReactionAndZmpMarginByHand();
  }
}

namespace {

// Step 0 starts exactly in its gait's take-off state: the gait's controller alone (guo4::gaitController:
// open-loop torques, no PD, one simulateHybrid run through the touch-down) and the shooting's
// own RK4 trajectory must land where the executor did.
void firstStepAgreesWithTheGaitAloneAndTheShooting() {
  const PlanRun& run = flatRun();
  ASSERT_FALSE(run.r.steps.empty());
  const ExecutedStep& s0 = run.r.steps.front();
  ASSERT_GT(s0.t_touchdown, 0.0) << run.r.message;
  guo4::ExecutorSettings gs;
  gs.gait_library = guo_gaits::library();
  const Model sim = guo4::executionModel(guo_gaits::robot().model, gs);
  guo4::Command c;
  c.step_length = s0.step_length_command;
  c.step_height = s0.step_height_command;
  c.speed = s0.speed_command;
  const auto gait = guo4::gaitFor(sim, c, gs);
  ASSERT_TRUE(gait->ok());
  const double x_start = s0.foothold_planned.x - c.step_length;
  HybridInitialState x0;
  x0.q = gait->boundary.q_to;
  x0.q[0] += x_start;
  x0.q[1] += 1e-7;
  x0.qd = gait->boundary.qd_to;
  HybridOptions ho;
  ho.t_end = gait->flight.duration + 0.03;
  ho.abs_tol = ho.rel_tol = 1e-10;
  ho.max_dt = 1e-3;
  ho.record_dt = 0.0;
  ho.contact_law = ContactLaw::held;
  const HybridResult hr = simulateHybrid(sim, slipstep::terrain::TerrainGround(flat()), x0, guo4::gaitController(sim, *gait, guo4::executorShooting(gs)), ho);
  double t_td = NAN, x_td = NAN;
  for (const HybridEvent& e : hr.events)
    if (e.type == HybridEventType::impact) {
      t_td = e.t;
      x_td = e.q[0];
      break;
    }
  ASSERT_FALSE(std::isnan(t_td)) << hr.message;
  EXPECT_NEAR(s0.foothold_achieved.x, x_td, 2e-3);
  EXPECT_NEAR(s0.t_touchdown, t_td, 2e-3);
  EXPECT_NEAR(s0.foothold_achieved.x, x_start + gait->flight.q_end[0], 3e-3);  // the shooting's RK4
  EXPECT_NEAR(s0.t_touchdown, gait->flight.duration, 3e-3);
  // The gait's step length is the command.
  EXPECT_NEAR(gait->boundary.q_td[0] - gait->boundary.q_to[0], c.step_length, 1e-12);
}

// The ground reaction rebuilt from each recorded stance state and torque by a dense KKT solve
// ([M -J'; J 0] [qdd; lambda] = [B u - h; -Jdot qd], J the ankle and foot-angle rows), and the
// ZMP margin from that GRF and the sole's lengths.
void groundReactionAndZmpMarginByHand() {
  const PlanRun& run = flatRun();
  const ExecutionResult& r = run.r;
  ASSERT_FALSE(r.contact_path.empty());
  const Model sim = guo4::executionModel(guo_gaits::robot().model, guo4::ExecutorSettings{});
  Data d(sim);
  const int nv = sim.nv();
  const int ankle = sim.pointIndex("ankle");
  const Eigen::MatrixXd B = sim.actuationMatrix();
  const double weight = sim.totalMass() * sim.gravity();
  std::vector<double> margin(r.steps.size(), INFINITY), min_fy(r.steps.size(), INFINITY);
  int checked = 0;
  for (std::size_t k = 0; k < r.contact_path.size(); ++k) {
    const ContactSample& cs = r.contact_path[k];
    const auto si = static_cast<std::size_t>(cs.step);
    ASSERT_LT(si, r.steps.size());
    min_fy[si] = std::min(min_fy[si], cs.force.y());
    if (cs.force.y() > 0.01 * weight) {
      const double cop = cs.moment / cs.force.y();  // flat ground, the ankle on the sole
      EXPECT_NEAR(cop, cs.cop, 1e-9);
      margin[si] = std::min(margin[si], std::min(kToe - cop, cop + kHeel));
    }
    if (k % 25 != 0) continue;
    ++checked;
    const Eigen::MatrixXd M = crba(sim, d, cs.q);
    const Eigen::VectorXd h = nonLinearEffects(sim, d, cs.q, cs.qd);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, nv), Jp(2, nv), Ja(1, nv);
    pointJacobian(sim, d, cs.q, ankle, Jp);
    linkAngularJacobian(sim, sim.linkIndex("foot"), Ja);
    J.topRows(2) = Jp;
    J.row(2) = Ja;
    Eigen::Vector3d jdqd = Eigen::Vector3d::Zero();
    jdqd.head<2>() = pointJdotQd(sim, d, cs.q, cs.qd, ankle);
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + 3, nv + 3);
    K.topLeftCorner(nv, nv) = M;
    K.topRightCorner(nv, 3) = -J.transpose();
    K.bottomLeftCorner(3, nv) = J;
    Eigen::VectorXd rhs(nv + 3);
    rhs.head(nv) = B * cs.u - h;
    rhs.tail<3>() = -jdqd;
    const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    EXPECT_NEAR(sol[nv], cs.force.x(), 1e-6 * weight);
    EXPECT_NEAR(sol[nv + 1], cs.force.y(), 1e-6 * weight);
    EXPECT_NEAR(sol[nv + 2], cs.moment, 1e-6 * weight);
  }
  EXPECT_GT(checked, 5);
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    if (!std::isfinite(margin[i])) continue;
    EXPECT_NEAR(r.steps[i].zmp_margin, margin[i], 1e-12) << "step " << i;
    EXPECT_NEAR(r.steps[i].min_normal_force, min_fy[i], 1e-9) << "step " << i;
  }
}

}  // namespace
