// The 4-link's SLIP executor (robots/guo4/guo4_slip.cpp): the point-foot hopper's SLIP
// synchronisation about the ankle, the sole level in flight and flat in stance. Its parts are
// checked against independent computations: the flight with a held (levelled) link on the full
// floating-base dynamics by Odeint (not the reduced model it is planned on), the idle ankle's
// centre of pressure from the constrained dynamics' own contact moment, the joint-limit lift on
// the simulated knee, the late profile by hand; then whole plans in both plants, judged by the
// reports' own per-step errors.
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/execution/control/flight_control.hpp>
#include <slipstep/execution/control/stance_control.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/mujoco/plant.hpp>
#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
namespace terrain = slipstep::terrain;

namespace {

constexpr double kGuoDegree = std::numbers::pi / 180.0;

const Robot& guoRobot() {
  static const Robot r = slipstep::io::loadModelFile(SLIPSTEP_DATA_DIR "/models/guo4.json");
  return r;
}

terrain::Terrain guoFlat(double length = 8.0) {
  terrain::TerrainSpec s;
  s.name = "flat";
  s.profile = {{-2.0, 0.0}, {length, 0.0}};
  return terrain::Terrain(s);
}

// The full floating-base dynamics under a torque law, by Odeint (dopri5, tight tolerances).
struct GuoSimulated {
  Eigen::VectorXd q, qd;
};
GuoSimulated simulateGuo(const Model& m, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0, double t0, double t1,
                   const std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::Ref<Eigen::VectorXd>)>& law,
                   double* min_knee = nullptr) {
  using State = std::vector<double>;
  const int nv = m.nv();
  State x(2 * static_cast<std::size_t>(nv));
  for (int i = 0; i < nv; ++i) {
    x[static_cast<std::size_t>(i)] = q0[i];
    x[static_cast<std::size_t>(nv + i)] = qd0[i];
  }
  Data d(m);
  const int knee = m.jointDof(m.linkIndex("thigh"));
  auto rhs = [&](const State& s, State& ds, double t) {
    const Eigen::Map<const Eigen::VectorXd> q(s.data(), nv), qd(s.data() + nv, nv);
    Eigen::VectorXd u(m.nu());
    law(t, q, qd, u);
    (void)forwardDynamics(m, d, q, qd, m.actuationMatrix() * u);
    for (int i = 0; i < nv; ++i) {
      ds[static_cast<std::size_t>(i)] = qd[i];
      ds[static_cast<std::size_t>(nv + i)] = d.qdd[i];
    }
  };
  namespace ode = boost::numeric::odeint;
  auto stepper = ode::make_dense_output(1e-12, 1e-12, ode::runge_kutta_dopri5<State>());
  if (min_knee) {
    *min_knee = q0[knee];
    ode::integrate_const(stepper, rhs, x, t0, t1, (t1 - t0) / 400.0,
                         [&](const State& s, double) { *min_knee = std::min(*min_knee, s[static_cast<std::size_t>(knee)]); });
  } else {
    ode::integrate_adaptive(stepper, rhs, x, t0, t1, 1e-4);
  }
  GuoSimulated out;
  out.q = Eigen::Map<const Eigen::VectorXd>(x.data(), nv);
  out.qd = Eigen::Map<const Eigen::VectorXd>(x.data() + nv, nv);
  return out;
}

// A take-off state of the 4-link: the take-off posture with its sole level at the origin, the
// CoM leaving at (vx, vy), the given joint rates (ankle, knee, hip), the foot tilted by tilt.
void guoTakeoffState(double vx, double vy, const Eigen::Vector3d& joint_rates, double tilt, Eigen::VectorXd& q,
                  Eigen::VectorXd& qd) {
  const Model& m = guoRobot().model;
  Data d(m);
  q = guoRobot().postures.front().q;
  q[2] = tilt;
  q[0] = q[1] = 0.0;
  qd = Eigen::VectorXd::Zero(m.nv());
  for (int k = 0; k < 3; ++k) qd[3 + k] = joint_rates[k];
  // The base's velocity so that the CoM moves at (vx, vy): the CoM velocity is affine in it.
  Eigen::MatrixXd Jc(2, m.nv());
  centerOfMassJacobian(m, d, q, Jc);
  const Eigen::Vector2d v0 = Jc * qd;
  qd[0] += vx - v0.x();
  qd[1] += vy - v0.y();
}

FlightOptions heldFootOptions() {
  const Model& m = guoRobot().model;
  FlightOptions fo;
  fo.foot_point = m.pointIndex("ankle");
  fo.profiled_links = {m.linkIndex("shank"), m.linkIndex("thigh")};
  fo.held_link = 0;
  fo.held_angle = 0.0;
  return fo;
}

}  // namespace

// A held link in flight: the foot, at its held angle, adds nothing to the angular momentum, so
// the reduced model with it fixed is the floating robot's; the flight then reaches the
// touch-down posture with the ankle at rest and the sole level, on the full dynamics.
TEST(FlatFootFlight, HeldFootLandsLevelAndAtRestOnTheFullDynamics) {
  const Model& m = guoRobot().model;
  for (const double alpha_td : {84.6 * kGuoDegree, 85.0 * kGuoDegree, 85.3 * kGuoDegree}) {
    for (const double tilt : {0.0, 0.01}) {
      SCOPED_TRACE("alpha_td " + std::to_string(alpha_td) + ", tilt " + std::to_string(tilt));
      Eigen::VectorXd q, qd;
      guoTakeoffState(0.5, 1.0, Eigen::Vector3d::Zero(), tilt, q, qd);
      const TouchdownTarget target{guoRobot().slip.l0, alpha_td, 0.0};
      const FlightPlan plan = planFlight(m, q, qd, 0.0, target, heldFootOptions());
      ASSERT_TRUE(plan.ok()) << static_cast<int>(plan.status) << " residual " << plan.residual << " T " << plan.T;
      EXPECT_EQ(plan.free_link, m.linkIndex("trunk"));
      const FlightController fc(m, plan);
      const GuoSimulated s = simulateGuo(m, q, qd, 0.0, plan.T, [&](double t, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd,
                                                              Eigen::Ref<Eigen::VectorXd> u) { (void)fc.torques(t, qq, qqd, u); });
      Data d(m);
      const int ankle = m.pointIndex("ankle");
      const Eigen::Vector2d rel = centerOfMass(m, d, s.q) - pointPosition(m, d, s.q, ankle);
      // Started level the reduced prediction is exact; started tilted the foot is brought level
      // within the flight (50 rad/s, critically damped), the tolerance its residue.
      const double tol = tilt == 0.0 ? 1e-6 : 1e-4;
      EXPECT_NEAR(rel.x(), -target.l_td * std::cos(alpha_td), tol);
      EXPECT_NEAR(rel.y(), target.l_td * std::sin(alpha_td), tol);
      EXPECT_LT(pointVelocity(m, d, s.q, s.qd, ankle).norm(), tilt == 0.0 ? 1e-6 : 1e-3);
      EXPECT_LT(std::abs(s.q[2]), tilt == 0.0 ? 1e-9 : 1e-4);  // the sole's angle
      EXPECT_LT(std::abs(s.qd[2]), tilt == 0.0 ? 1e-9 : 1e-2);
      EXPECT_NEAR(pointPosition(m, d, s.q, ankle).y(), 0.0, tol);
    }
  }
}

// A toe pitched up as the foot leaves (FlightOptions::toe_pitch): on the full dynamics the heel
// stays above the ground the foot left, the toe rises ahead of the ankle (with the sole level it
// rises with it: toe height = ankle height), and the sole is level again at the touch-down, in
// the posture the plan asked. The foot is massless, so the pitch leaves the reduced prediction
// exact to the foot's 1e-4 kg m^2 of regularising inertia.
TEST(FlatFootFlight, PitchedToeRisesAheadOfTheAnkleAndLandsLevel) {
  const Model& m = guoRobot().model;
  const double back = 0.05, front = 0.15, alpha_td = 85.0 * kGuoDegree;
  Eigen::VectorXd q, qd;
  guoTakeoffState(0.5, 1.0, Eigen::Vector3d::Zero(), 0.0, q, qd);
  const TouchdownTarget target{guoRobot().slip.l0, alpha_td, 0.0};
  FlightOptions fo = heldFootOptions();
  fo.toe_pitch = 0.3;
  fo.pitch_heel = back;
  const FlightPlan plan = planFlight(m, q, qd, 0.0, target, fo);
  ASSERT_TRUE(plan.ok());
  const FlightController fc(m, plan);
  auto law = [&](double t, const Eigen::VectorXd& qq, const Eigen::VectorXd& qqd, Eigen::Ref<Eigen::VectorXd> u) {
    (void)fc.torques(t, qq, qqd, u);
  };
  Data d(m);
  const int ankle = m.pointIndex("ankle");
  const double y0 = pointPosition(m, d, q, ankle).y();
  GuoSimulated s{q, qd};
  double min_heel = 1.0, best_lead = 0.0, max_pitch = 0.0;
  constexpr int kSlices = 200;
  for (int k = 0; k < kSlices; ++k) {
    s = simulateGuo(m, s.q, s.qd, plan.T * k / kSlices, plan.T * (k + 1) / kSlices, law);
    const double ya = pointPosition(m, d, s.q, ankle).y() - y0, phi = s.q[2];
    min_heel = std::min(min_heel, ya - back * std::sin(phi));
    if (ya > 1e-3) best_lead = std::max(best_lead, (ya + front * std::sin(phi)) / ya);
    max_pitch = std::max(max_pitch, phi);
  }
  EXPECT_GT(min_heel, -2e-4);      // the heel kept above the ground it left (1 mm asked, PD lag)
  EXPECT_GT(best_lead, 3.0);       // the toe at up to 1 + front / back = 4 times the ankle's height
  EXPECT_GT(max_pitch, 0.29);      // the pitch reached its bound
  EXPECT_LT(max_pitch, 0.31);
  const Eigen::Vector2d rel = centerOfMass(m, d, s.q) - pointPosition(m, d, s.q, ankle);
  EXPECT_NEAR(rel.x(), -target.l_td * std::cos(alpha_td), 1e-4);
  EXPECT_NEAR(rel.y(), target.l_td * std::sin(alpha_td), 1e-4);
  EXPECT_LT(std::abs(s.q[2]), 1e-4);  // level at the touch-down
  EXPECT_NEAR(pointPosition(m, d, s.q, ankle).y(), y0, 1e-4);
}

// The stance with the ankle idle: its torque is zero, the two CoM outputs are linearised by the
// knee and the hip, and with a massless foot held flat the ground's moment about the ankle is
// zero: the centre of pressure is under the ankle (the constrained dynamics' own contact force).
TEST(FlatFootStance, IdleAnkleKeepsTheCentreOfPressureUnderTheAnkle) {
  const Model& m = guoRobot().model;
  const int sole = m.contactIndex("sole");
  const ContactSet active(&sole, 1);
  Data d(m);
  Eigen::VectorXd q = guoRobot().postures.back().q;  // touch-down posture, sole flat at the origin
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(m.nv());
  qd[3] = -0.8;
  qd[4] = 1.5;
  qd[5] = -0.5;
  const Eigen::Vector2d ankle = pointPosition(m, d, q, m.pointIndex("ankle"));
  const PolarState td = polarAbout(ankle, centerOfMass(m, d, q), Eigen::Vector2d(0.5, -1.0));
  const ActiveStance stance(9.81, guoRobot().slip.k / guoRobot().slip.mass, guoRobot().slip.l0, td);
  int idle = -1;
  for (std::size_t k = 0; k < m.actuatedDofs().size(); ++k)
    if (m.actuatedDofs()[k] == m.jointDof(m.linkIndex("shank"))) idle = static_cast<int>(k);
  ASSERT_GE(idle, 0);
  const StanceController sc(m, ankle, 0.0, ActiveSlipReference(9.81, stance, std::numbers::pi - td.alpha), PdGains{2500.0, 100.0},
                            0.0, idle);
  for (const double t : {0.0, 0.02, 0.05}) {
    Eigen::VectorXd u(m.nu());
    ASSERT_TRUE(sc.torques(t, q, qd, active, u));
    EXPECT_EQ(u[idle], 0.0);
    ASSERT_EQ(constrainedForwardDynamics(m, d, q, qd, m.actuationMatrix() * u, active), DynamicsStatus::ok);
    ASSERT_EQ(d.contact_forces.size(), 1u);
    EXPECT_LT(std::abs(d.contact_forces[0].cop_offset), 1e-9) << "t " << t;
    // The outputs obey e'' + kd e' + kp e = 0: their accelerations from the solved qdd.
    const Eigen::VectorXd qdd = d.qdd;
    const StanceOutputs o = sc.outputs(t, q, qd);
    const Eigen::Vector2d ydd = o.y.J * qdd + o.y.drift;
    EXPECT_NEAR(ydd.x(), o.ref.lddot - 100.0 * o.edot.x() - 2500.0 * o.e.x(), 1e-8);
    EXPECT_NEAR(ydd.y(), o.ref.alphaddot - 100.0 * o.edot.y() - 2500.0 * o.e.y(), 1e-8);
  }
}

// A spring-mass take-off leaves the leg extending fast (the knee at -10 rad/s here), and the
// plain cubics carry the knee onto its stop (0 rad) mid-flight; with a joint margin the lift
// bends it, and the simulated knee stays off the stop.
TEST(FlightClearance, JointMarginKeepsTheKneeOffItsStop) {
  const Model& m = guoRobot().model;
  Eigen::VectorXd q, qd;
  guoTakeoffState(0.5, 1.0, Eigen::Vector3d(3.4, -10.3, 9.3), 0.0, q, qd);
  q[4] = 0.53;  // the knee at the measured take-off
  const TouchdownTarget target{guoRobot().slip.l0, 85.0 * kGuoDegree, 0.0};
  const FlightOptions fo = heldFootOptions();
  const FlightPlan plain = planFlight(m, q, qd, 0.0, target, fo);
  ASSERT_TRUE(plain.ok());
  const FlightController plain_fc(m, plain);
  double knee_plain = 0.0;
  (void)simulateGuo(m, q, qd, 0.0, plain.T,
                 [&](double t, const Eigen::VectorXd& a, const Eigen::VectorXd& b, Eigen::Ref<Eigen::VectorXd> u) {
                   (void)plain_fc.torques(t, a, b, u);
                 },
                 &knee_plain);
  EXPECT_LT(knee_plain, 0.0) << "premise: the plain flight straightens the knee past its stop";
  ClearanceSpec spec;
  spec.margin = 0.005;
  spec.joint_margin = 0.1;
  spec.max_lift = 0.1;
  EXPECT_GT(flightClearance(m, plain, guoFlat(), 0.0, spec).shortfall, 0.0);
  const FlightPlan lifted = planFlightClear(m, q, qd, 0.0, target, fo, guoFlat(), spec);
  ASSERT_TRUE(lifted.ok());
  EXPECT_GT(lifted.lift, 0.0);
  const FlightController fc(m, lifted);
  double knee = 0.0;
  const GuoSimulated s = simulateGuo(m, q, qd, 0.0, lifted.T,
                               [&](double t, const Eigen::VectorXd& a, const Eigen::VectorXd& b, Eigen::Ref<Eigen::VectorXd> u) {
                                 (void)fc.torques(t, a, b, u);
                               },
                               &knee);
  EXPECT_GT(knee, 0.05) << "the lifted knee stays at least half the margin off its stop";
  Data d(m);
  const Eigen::Vector2d rel = centerOfMass(m, d, s.q) - pointPosition(m, d, s.q, m.pointIndex("ankle"));
  EXPECT_NEAR(rel.x(), -target.l_td * std::cos(target.alpha_td), 1e-6);  // the touch-down unchanged
  EXPECT_NEAR(rel.y(), target.l_td * std::sin(target.alpha_td), 1e-6);
}

// Past the touch-down time with late_decay the rates run down linearly: continuous at T, zero
// after the decay, the angle then advanced by rate x decay / 2 (by hand); without it, held.
TEST(FlightPlanProfile, LateRatesRunDownToRest) {
  FlightPlan p;
  p.t0 = 1.0;
  p.T = 0.2;
  p.cubic = {{{0.3, 0.5, -1.0, 2.0}, {1.2, -0.4, 0.7, 0.9}}};
  Eigen::Vector2d th_T, thd_T, thdd_T, th, thd, thdd;
  p.profile(p.t0 + p.T, th_T, thd_T, thdd_T);
  p.profile(p.t0 + p.T + 0.05, th, thd, thdd);  // late_decay 0: held at rest
  EXPECT_EQ(thd, Eigen::Vector2d::Zero());
  EXPECT_EQ(th, th_T);
  p.late_decay = 0.03;
  p.profile(p.t0 + p.T + 1e-9, th, thd, thdd);
  EXPECT_LT((thd - thd_T).norm(), 1e-6);
  p.profile(p.t0 + p.T + 0.015, th, thd, thdd);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(thd[k], 0.5 * thd_T[k], 1e-12);
    EXPECT_NEAR(thdd[k], -thd_T[k] / 0.03, 1e-9);
    EXPECT_NEAR(th[k], th_T[k] + thd_T[k] * (0.015 - 0.5 * 0.015 * 0.015 / 0.03), 1e-12);
  }
  p.profile(p.t0 + p.T + 0.05, th, thd, thdd);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(thd[k], 0.0);
    EXPECT_NEAR(th[k], th_T[k] + 0.5 * thd_T[k] * 0.03, 1e-12);
  }
}

namespace {

// The planner's plan from the bundled guo4_flat request (the campaigns' start, 0.885 m and
// 0.5 m/s) over \p length m of flat ground, goal 2 m before its end: what `slipstep plan` gives.
struct GuoFlatPlan {
  slipstep::planner::PlanRequest req;
  slipstep::planner::Plan plan;
};
GuoFlatPlan guoFlatPlan(double length) {
  const std::string file = SLIPSTEP_DATA_DIR "/requests/guo4_flat.json";
  GuoFlatPlan g;
  g.req = slipstep::io::readPlanRequest(slipstep::io::readRequestFile(file), std::filesystem::path(file).parent_path().string());
  g.req.terrain.profile = {{-1.0, 0.0}, {length, 0.0}};
  g.req.goal_x = length - 2.0;
  g.plan = slipstep::planner::plan(g.req);
  return g;
}

PlantFactory guoMujocoFactory() {
  return [](const Robot& rb, const terrain::Terrain& t) { return std::make_unique<slipstep::mujoco::MujocoPlant>(rb, t); };
}

}  // namespace

// The planner's 22-hop flat plan, in MuJoCo and in the internal simulator: every step within
// the executor's tolerances, the centre of pressure under the ankle (the sole's 5 cm behind it,
// less the soft contact's tilt), every torque inside Table I.
TEST(GuoSlip, TracksATwentyTwoHopFlatPlanInBothPlants) {
  const GuoFlatPlan g = guoFlatPlan(7.5);
  ASSERT_EQ(g.plan.status, slipstep::planner::PlanStatus::reached) << g.plan.message;
  ASSERT_EQ(g.plan.steps.size(), 22u);
  for (const bool mujoco : {true, false}) {
    SCOPED_TRACE(mujoco ? "MuJoCo" : "internal");
    ExecutorOptions o;
    o.guo.controller = guo4::Controller::slip;
    const ExecutionResult r = executePlan(guoRobot(), terrain::Terrain(g.req.terrain), SlipParams(g.req.slip), g.plan.steps, o,
                                          mujoco ? guoMujocoFactory() : PlantFactory{});
    EXPECT_EQ(r.executor, "guo_slip_synchronisation");
    ASSERT_EQ(r.status, ExecutionStatus::tracked) << r.message;
    ASSERT_EQ(r.steps.size(), g.plan.steps.size());
    double worst_speed = 0.0, worst_height = 0.0;
    for (const ExecutedStep& s : r.steps) {
      SCOPED_TRACE("step " + std::to_string(s.index));
      EXPECT_GT(s.zmp_margin, 0.045);
      for (const JointTorquePeak& jp : s.torques) EXPECT_LT(jp.peak, jp.limit) << jp.joint;
      worst_speed = std::max(worst_speed, std::abs(s.apex_speed_error_rel));
      worst_height = std::max(worst_height, std::abs(s.apex_height_error_rel));
    }
    // Measured: MuJoCo 0.2 % and 0.05 %, internal below 1e-5: a tenth of the tolerances.
    EXPECT_LT(worst_speed, 0.003);
    EXPECT_LT(worst_height, 0.002);
  }
}

// A take-off foothold whose toe is 1 cm before a 25 mm riser up (the planner keeps the sole off
// the riser, not the swing of the toe after it): with the sole level the toe meets the riser's
// face just after the take-off and the sole lands again at once, the leg behind the vertical;
// pitched toe-up as it leaves (the default), the same plan passes that step in MuJoCo.
TEST(GuoSlip, PitchedToeClearsARiserUpJustAheadOfTheTakeoff) {
  const Robot& robot = guoRobot();
  slipstep::planner::PlanRequest req = slipstep::io::readPlanRequest(
      slipstep::io::readRequestFile(SLIPSTEP_DATA_DIR "/requests/guo4_flat.json"), SLIPSTEP_DATA_DIR "/requests");
  terrain::TerrainSpec t;
  t.name = "riser";
  t.profile = {{-2.0, 0.0}, {1.0, 0.0}, {1.0, 0.025}, {4.0, 0.025}};
  req.terrain = t;
  req.start = ApexState{0.0, 0.885, 0.55};
  req.goal_x = 1.8;
  req.options.gait = slipstep::planner::Gait::variable;
  req.options.l_to_factors = {0.98, 0.99, 1.0};
  req.options.time_limit = 30.0;
  const slipstep::planner::Plan plan = slipstep::planner::plan(req);
  ASSERT_EQ(plan.status, slipstep::planner::PlanStatus::reached) << plan.message;
  // Premise: a take-off foothold with its toe within 2 cm before the riser.
  std::size_t k = plan.steps.size();
  for (std::size_t i = 0; i + 1 < plan.steps.size(); ++i) {
    const double gap = 1.0 - (plan.steps[i].touchdown.foothold.x + 0.15);
    if (gap > 0.0 && gap <= 0.02) k = i;
  }
  ASSERT_LT(k, plan.steps.size()) << "no take-off foothold just before the riser";
  const terrain::Terrain ground(req.terrain);
  const SlipParams slip(req.slip);
  ExecutorOptions level;
  level.guo.toe_pitch = 0.0;
  const ExecutionResult flat = executePlan(robot, ground, slip, plan.steps, level, guoMujocoFactory());
  ASSERT_EQ(flat.status, ExecutionStatus::failed) << flat.message;
  EXPECT_EQ(flat.steps.size(), k + 2) << flat.message;  // the next step's touch-down is the early one
  EXPECT_NE(flat.message.find("outside (0, pi/2)"), std::string::npos) << flat.message;
  const ExecutionResult pitched = executePlan(robot, ground, slip, plan.steps, ExecutorOptions{}, guoMujocoFactory());
  ASSERT_GE(pitched.steps.size(), k + 2) << pitched.message;
  EXPECT_EQ(pitched.steps[k + 1].reached, StepReached::take_off) << pitched.message;
  EXPECT_GT(pitched.steps[k + 1].t_touchdown, pitched.steps[k].t_takeoff + 0.1);  // a whole flight
}

// A 3 cm drop with a touch-down foothold whose heel lies 1-3 cm past it (the sole rule keeps the
// heel off the higher piece at touch-down, not on the way down): the landing foot comes down on
// a slanting path, its heel meets the upper piece's corner first and the foothold lands 3-4 cm
// short, out of tolerance (8 of the campaign's 20 runs at 10 mm ended so, 2.2-3 cm drops). With
// planner.drop_clearance 1.5 no heel lies within 4.5 cm after the drop, and in MuJoCo every
// foothold of the same request is then within tolerance.
TEST(GuoSlip, HeelPlannedClearOfADropLandsOnItsFoothold) {
  const Robot& robot = guoRobot();
  slipstep::planner::PlanRequest req = slipstep::io::readPlanRequest(
      slipstep::io::readRequestFile(SLIPSTEP_DATA_DIR "/requests/guo4_flat.json"), SLIPSTEP_DATA_DIR "/requests");
  req.start = ApexState{0.0, 0.885, 0.55};
  req.goal_x = 1.8;
  req.options.gait = slipstep::planner::Gait::variable;
  req.options.l_to_factors = {0.98, 0.99, 1.0};
  req.options.time_limit = 30.0;
  constexpr double kDrop = 0.03, kBack = 0.05;
  // The first drop position (1 cm apart) whose plan puts a heel 1-3 cm past it.
  std::size_t k = 0;
  slipstep::planner::Plan plan;
  double x_drop = 0.0;
  for (int j = 0; j < 25 && k == 0; ++j) {
    x_drop = 1.0 + 0.01 * j;
    req.terrain.name = "drop";
    req.terrain.profile = {{-2.0, 0.0}, {x_drop, 0.0}, {x_drop, -kDrop}, {4.0, -kDrop}};
    plan = slipstep::planner::plan(req);
    if (plan.status != slipstep::planner::PlanStatus::reached) continue;
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      const double gap = plan.steps[i].touchdown.foothold.x - kBack - x_drop;
      if (gap >= 0.01 && gap <= 0.03) k = i;
    }
  }
  ASSERT_GT(k, 0u) << "no plan with a heel 1-3 cm past the drop";
  const terrain::Terrain ground(req.terrain);
  const SlipParams slip(req.slip);
  const ExecutionResult caught = executePlan(robot, ground, slip, plan.steps, ExecutorOptions{}, guoMujocoFactory());
  ASSERT_GT(caught.steps.size(), k) << caught.message;
  const double l0 = slip.l0();
  std::printf("  drop at %.2f m, step %zu's heel %.3f m past it: foothold off by %+.4f m (%s)\n", x_drop, k,
              plan.steps[k].touchdown.foothold.x - kBack - x_drop, caught.steps[k].foothold_error, caught.message.c_str());
  // Short of the plan by more than the tolerance: caught behind.
  EXPECT_LT(caught.steps[k].foothold_error, -0.02 * l0) << "drop at " << x_drop << ": " << caught.message;

  req.options.drop_clearance = 1.5;
  const slipstep::planner::Plan clear = slipstep::planner::plan(req);
  ASSERT_EQ(clear.status, slipstep::planner::PlanStatus::reached) << clear.message;
  for (const auto& s : clear.steps) {
    const double gap = s.touchdown.foothold.x - kBack - x_drop;
    EXPECT_FALSE(gap >= 0.0 && gap < 1.5 * kDrop) << "heel " << gap << " m past the drop";
  }
  const ExecutionResult r = executePlan(robot, ground, slip, clear.steps, ExecutorOptions{}, guoMujocoFactory());
  EXPECT_EQ(r.steps.size(), clear.steps.size()) << r.message;
  std::printf("  with drop_clearance 1.5: %s, %zu of %zu steps: %s\n", std::string(toString(r.status)).c_str(), r.steps.size(),
              clear.steps.size(), r.message.c_str());
  for (const ExecutedStep& s : r.steps)
    if (std::isfinite(s.foothold_error)) EXPECT_LT(std::abs(s.foothold_error), 0.02 * l0) << "step " << s.index;
}

// Without a trunk target (angular momentum zero at every take-off) the leg's cyclic motion turns
// the trunk a little every hop and the torques grow until one reaches its limit: the internal
// plant faults within the 22 hops; with it, the same plan tracks (the test above).
TEST(GuoSlip, WithoutATrunkTargetTheTrunkTurnsUntilATorqueLimit) {
  const GuoFlatPlan g = guoFlatPlan(7.5);
  ASSERT_EQ(g.plan.status, slipstep::planner::PlanStatus::reached) << g.plan.message;
  ExecutorOptions o;
  o.guo.controller = guo4::Controller::slip;
  o.guo.trunk_time = 0.0;
  const ExecutionResult r =
      executePlan(guoRobot(), terrain::Terrain(g.req.terrain), SlipParams(g.req.slip), g.plan.steps, o, PlantFactory{});
  EXPECT_EQ(r.status, ExecutionStatus::failed) << r.message;
  EXPECT_LT(r.steps.size(), g.plan.steps.size());
  EXPECT_NE(r.message.find("torque"), std::string::npos) << r.message;
}
