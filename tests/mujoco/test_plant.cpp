// MuJoCo as an execution::Plant (mujoco/plant.hpp), against independent expectations: a drop's
// first touch-down at the closed-form fall time, ballistic flight of the CoM with constant
// angular momentum about it, a robot held still by a joint servo standing on a total ground
// force equal to its weight (Newton: the CoM does not accelerate), and a landing's energy loss
// against the home model's plastic impact map.

#include <slipstep/mujoco/plant.hpp>
#include <Eigen/Geometry>

#include <slipstep/io/model_json.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <limits>
#include <cmath>
#include <string>
#include <utility>

namespace {

namespace mb = slipstep::multibody;
namespace ex = slipstep::execution;
using slipstep::mujoco::MujocoPlant;

const char* const kRobots[] = {"tamaddoni3", "guo4", "garofalo5"};

mb::Robot bundledRobot(const std::string& name) {
  return slipstep::io::loadModelFile(std::string(SLIPSTEP_DATA_DIR) + "/models/" + name + ".json");
}

const slipstep::terrain::Terrain& flatGround() {
  static const slipstep::terrain::Terrain t = slipstep::io::terrainFromJson(
      slipstep::io::Json::parse(R"({"format": "slipstep.terrain/1", "profile": [[-5, 0], [5, 0]]})"), "terrain");
  return t;
}

const ex::TorqueLaw kZero = [](const ex::SensorView&, Eigen::Ref<Eigen::VectorXd>) {};

class MujocoPlantOn : public ::testing::TestWithParam<const char*> {};

// Released 0.2 m above its first posture with zero torques: the posture is kept in free fall
// (uniform gravity makes no internal force), so the lowest foot point reaches the ground at
// sqrt(2 h / g). The contact geometry's size is accounted for: a point foot's sphere (radius r)
// lies inside its link, tangent at the point p on the line toward the link's CoM (unit u from
// that CoM to p, in W), so its lowest point is p_y - r u_y - r.
TEST_P(MujocoPlantOn, FirstTouchdownOfADropIsAtTheClosedFormFallTime) {
  const mb::Robot robot = bundledRobot(GetParam());
  MujocoPlant plant(robot, flatGround());
  const mb::NominalPosture& p = robot.postures.front();
  Eigen::VectorXd q = p.q;
  q[1] += 0.2;
  plant.reset(0.0, q, Eigen::VectorXd::Zero(robot.model.nv()));
  // Height of the lowest contact point above its touching height.
  mb::Data data(robot.model);
  double h = 1e9;
  int lowest = -1;
  std::vector<double> heights;
  for (int c = 0; c < robot.model.numContacts(); ++c) {
    const mb::ContactSpec& cs = robot.model.contact(c);
    double y = mb::pointPosition(robot.model, data, q, cs.point).y();
    if (cs.type == mb::ContactType::point) {
      const mb::PointSpec& ps = robot.model.point(cs.point);
      const double a = mb::linkAngles(robot.model, q)[ps.link];
      const Eigen::Vector2d u = Eigen::Rotation2Dd(a) * (ps.position - robot.model.link(ps.link).com).normalized();
      y -= robot.mujoco.foot_radius * (u.y() + 1.0);
    }
    heights.push_back(y);
    if (y < h) {
      h = y;
      lowest = c;
    }
  }
  ASSERT_GT(h, 0.0);
  ex::PhaseRequest req;
  req.t_end = 2.0;
  req.end_on = ex::EndOn::first_touchdown;
  const ex::PhaseReport rep = plant.run(kZero, req);
  ASSERT_EQ(rep.end, ex::PhaseEnd::touchdown);
  ASSERT_TRUE(rep.touchdown.has_value());
  // The contact that lands is one whose fall ends within the step of the lowest one's (the
  // biped's feet are 0.28 mm apart in height: 0.14 ms of fall, both found in the same step).
  ASSERT_GE(rep.touchdown->contact, 0);
  const double g = robot.model.gravity();
  EXPECT_LE(std::sqrt(2.0 * heights[static_cast<std::size_t>(rep.touchdown->contact)] / g) - std::sqrt(2.0 * h / g),
            plant.controlPeriod())
      << "contact " << rep.touchdown->contact << " landed, contact " << lowest << " is the lowest";
  const double dt = plant.controlPeriod();
  // Found at the first step whose state penetrates: within one step after the exact time, and
  // semi-implicit Euler runs g t dt / 2 ahead of the exact fall (under half a step of time).
  EXPECT_NEAR(rep.touchdown->t, std::sqrt(2.0 * h / robot.model.gravity()), dt);
  const std::vector<int> touching = plant.read().contacts;  // the biped lands on both feet at once
  EXPECT_NE(std::find(touching.begin(), touching.end(), lowest), touching.end());
}

// High above the ground with joint rates and a spin: the CoM's path is the parabola of its
// initial state and the angular momentum about it stays constant, both by the home model's own
// CoM and momentum of MuJoCo's states. Tolerances: semi-implicit Euler's O(dt) drift over 0.3 s
// (each step keeps the momentum of the state it starts from, the next state's Jacobian moves
// it by O(dt); measured at most 1.1e-5 m along x, on the 4-link, and 1e-5 relative in the
// momentum: the bounds are ten times that).
// 3 m above the first posture, moving at (1, 2) m/s, the base spinning at 1.5 rad/s and the
// joints at 1 and -0.5 rad/s in turn.
std::pair<Eigen::VectorXd, Eigen::VectorXd> spinningFlightStart(const mb::Robot& robot) {
  Eigen::VectorXd q = robot.postures.front().q, qd = Eigen::VectorXd::Zero(robot.model.nv());
  q[1] += 3.0;
  qd[0] = 1.0;
  qd[1] = 2.0;
  qd[2] = 1.5;
  for (int i = 3; i < robot.model.nv(); ++i) qd[i] = (i % 2 ? 1.0 : -0.5);
  return {q, qd};
}

TEST_P(MujocoPlantOn, FlightIsBallisticWithConstantAngularMomentum) {
  const mb::Robot robot = bundledRobot(GetParam());
  MujocoPlant plant(robot, flatGround());
  const mb::Model& model = robot.model;
  const auto [q, qd] = spinningFlightStart(robot);
  plant.reset(0.0, q, qd);
  mb::Data data(model);
  const Eigen::Vector2d c0 = mb::centerOfMass(model, data, q);
  const Eigen::Vector2d v0 = mb::centerOfMassVelocity(model, data, q, qd);
  const double L0 = mb::angularMomentumAboutCom(model, data, q, qd);
  ex::PhaseRequest req;
  req.t_end = 0.3;
  const ex::PhaseReport rep = plant.run(kZero, req);
  ASSERT_EQ(rep.end, ex::PhaseEnd::horizon);
  ASSERT_GE(rep.samples.size(), 10u);
  const double g = model.gravity(), dt = plant.controlPeriod();
  for (const ex::PlantSample& s : rep.samples) {
    const double t = s.t;
    const Eigen::Vector2d c = mb::centerOfMass(model, data, s.q);
    EXPECT_NEAR(c.x(), c0.x() + v0.x() * t, 1e-4) << t;
    EXPECT_NEAR(c.y(), c0.y() + v0.y() * t - 0.5 * g * t * t, g * t * dt) << t;
    EXPECT_NEAR(mb::angularMomentumAboutCom(model, data, s.q, s.qd), L0, 1e-4 * (1.0 + std::abs(L0))) << t;
  }
}

INSTANTIATE_TEST_SUITE_P(BundledModels, MujocoPlantOn, ::testing::ValuesIn(kRobots));

// Why the 3-link's model file asks for RK4: the same flight as above (joints swinging at 0.5-1.5
// rad/s about a spinning base) for 0.3 s, the CoM against the parabola of its initial state and
// the angular momentum about it against its initial value, under each integrator at the model's
// 0.5 ms step. Euler's CoM leaves the parabola by first-order steps (measured 0.69 mm, the
// momentum 7e-8 kg m^2/s); RK4's stays at rounding (measured 4e-15 m and 2e-16). The bounds:
// RK4 under 1e-9 in both, Euler's CoM more than 0.1 mm off (the scale of the late touch-downs
// it caused over long runs).
TEST(MujocoPlantIntegrator, RK4KeepsTheFlightOnItsParabolaWhereEulerDrifts) {
  struct Drift {
    double com = 0.0, momentum = 0.0;
  };
  const auto drift = [](mb::MujocoSettings::Integrator integrator) {
    mb::Robot robot = bundledRobot("tamaddoni3");
    robot.mujoco.integrator = integrator;
    MujocoPlant plant(robot, flatGround());
    const mb::Model& model = robot.model;
    const auto [q, qd] = spinningFlightStart(robot);
    plant.reset(0.0, q, qd);
    mb::Data data(model);
    const Eigen::Vector2d c0 = mb::centerOfMass(model, data, q), v0 = mb::centerOfMassVelocity(model, data, q, qd);
    const double L0 = mb::angularMomentumAboutCom(model, data, q, qd), g = model.gravity();
    ex::PhaseRequest req;
    req.t_end = 0.3;
    const ex::PhaseReport rep = plant.run(kZero, req);
    EXPECT_EQ(rep.end, ex::PhaseEnd::horizon);
    Drift d;
    for (const ex::PlantSample& s : rep.samples) {
      const Eigen::Vector2d parabola = c0 + v0 * s.t + Eigen::Vector2d(0.0, -0.5 * g * s.t * s.t);
      d.com = std::max(d.com, (mb::centerOfMass(model, data, s.q) - parabola).norm());
      d.momentum = std::max(d.momentum, std::abs(mb::angularMomentumAboutCom(model, data, s.q, s.qd) - L0));
    }
    return d;
  };
  const Drift euler = drift(mb::MujocoSettings::Integrator::euler), rk4 = drift(mb::MujocoSettings::Integrator::rk4);
  std::printf("flight drift over 0.3 s: Euler CoM %.3g m, momentum %.3g; RK4 CoM %.3g m, momentum %.3g\n", euler.com,
              euler.momentum, rk4.com, rk4.momentum);
  EXPECT_LT(rk4.com, 1e-9);
  EXPECT_LT(rk4.momentum, 1e-9);
  EXPECT_GT(euler.com, 1e-4);
}

// The 4-link stands on its sole in its first posture, every joint held by a stiff PD servo at
// that posture: after 3 s the robot is still, and the ground carries its weight.
TEST(MujocoPlantStanding, AHeldFlatFootRobotStandsOnItsWeight) {
  const mb::Robot robot = bundledRobot("guo4");
  MujocoPlant plant(robot, flatGround());
  const mb::Model& model = robot.model;
  const Eigen::VectorXd q0 = robot.postures.front().q;
  plant.reset(0.0, q0, Eigen::VectorXd::Zero(model.nv()));
  const std::vector<int>& dofs = model.actuatedDofs();
  const ex::TorqueLaw hold = [&](const ex::SensorView& x, Eigen::Ref<Eigen::VectorXd> u) {
    for (std::size_t a = 0; a < dofs.size(); ++a)
      u[static_cast<Eigen::Index>(a)] = -400.0 * (x.q[dofs[a]] - q0[dofs[a]]) - 20.0 * x.qd[dofs[a]];
  };
  ex::PhaseRequest req;
  req.t_end = 3.0;
  const ex::PhaseReport rep = plant.run(hold, req);
  ASSERT_EQ(rep.end, ex::PhaseEnd::horizon) << rep.message;
  const ex::SensorState s = plant.read();
  ASSERT_EQ(s.contacts, std::vector<int>{0});
  ASSERT_EQ(s.forces.size(), 1u);
  double mass = 0.0;
  for (int i = 0; i < model.numLinks(); ++i) mass += std::max(model.link(i).mass, robot.mujoco.min_mass);
  EXPECT_NEAR(s.forces[0].force_W.y(), mass * model.gravity(), 1e-3 * mass * model.gravity());
  EXPECT_NEAR(s.forces[0].force_W.x(), 0.0, 1e-3 * mass * model.gravity());
  EXPECT_LT(s.qd.norm(), 1e-3);
  // The centre of pressure is under the CoM (moment balance about it), within the sole.
  mb::Data data(model);
  EXPECT_NEAR(s.forces[0].cop_W.x(), mb::centerOfMass(model, data, s.q).x(), 1e-3);
  EXPECT_GE(s.forces[0].cop_offset, -model.contact(0).back);
  EXPECT_LE(s.forces[0].cop_offset, model.contact(0).front);
}

}  // namespace

namespace {

struct LandingLoss {
  double mujoco = 0.0;      ///< J, E before - E after the landing in MuJoCo
  double impact_map = 0.0;  ///< J, the home model's plastic impact at the touch-down state
};

// The 3-link dropped in its first posture at (vx, vy) = (0.3, -1) m/s with zero rates and
// torques: the posture is kept in free fall, so at the touch-down every point moves with
// (0.3, -1 - g t). MuJoCo's loss is the mechanical energy (home kinematics of its states)
// before the landing minus after it has settled (20 time constants later: with the foot held
// and zero torques nothing else does work); the impact map's is the home model's plastic
// impact of the foot at the touch-down state.
LandingLoss landing(double timeconst, double foot_radius) {
  mb::Robot robot = bundledRobot("tamaddoni3");
  robot.mujoco.solref_timeconst = timeconst;
  robot.mujoco.foot_radius = foot_radius;
  robot.mujoco.timestep = std::min(robot.mujoco.timestep, timeconst / 10.0);
  MujocoPlant plant(robot, flatGround());
  const mb::Model& m = robot.model;
  mb::Data data(m);
  Eigen::VectorXd q = robot.postures.front().q, qd = Eigen::VectorXd::Zero(m.nv());
  q[1] += 0.05;
  qd[0] = 0.3;
  qd[1] = -1.0;
  plant.reset(0.0, q, qd);
  const double E0 = mb::kineticEnergy(m, data, q, qd) + mb::potentialEnergy(m, data, q);
  ex::PhaseRequest fall;
  fall.t_end = 1.0;
  fall.end_on = ex::EndOn::first_touchdown;
  const ex::PhaseReport f = plant.run(kZero, fall);
  EXPECT_EQ(f.end, ex::PhaseEnd::touchdown);
  const ex::SensorState td = plant.read();
  ex::PhaseRequest settle;
  settle.t_end = td.t + 20.0 * timeconst;
  (void)plant.run(kZero, settle);
  const ex::SensorState x = plant.read();
  LandingLoss l;
  l.mujoco = E0 - (mb::kineticEnergy(m, data, x.q, x.qd) + mb::potentialEnergy(m, data, x.q));
  // The touch-down state of the exact fall: the contact point reaches the ground at t*.
  const double h = mb::pointPosition(m, data, q, m.contact(0).point).y();
  const double g = m.gravity();
  const double t_star = (-1.0 + std::sqrt(1.0 + 2.0 * g * h)) / g;
  Eigen::VectorXd q_td = q, qd_td = qd;
  q_td[0] += 0.3 * t_star;
  q_td[1] += -t_star - 0.5 * g * t_star * t_star;
  qd_td[1] = -1.0 - g * t_star;
  const int foot = 0;
  l.impact_map = mb::impactMap(m, data, q_td, qd_td, mb::ContactSet(&foot, 1)).energy_lost;
  return l;
}

}  // namespace

// Impact energy: MuJoCo's soft contact against the home model's plastic impact map. A soft
// contact spreads the impact over a few time constants, during which the body moves, gravity
// works and the penetration stores a little energy, so it need not give the map's loss exactly,
// nor converge to it as the contact stiffens (solimp's width and the friction cone's creep stay):
// measured with the `mujoco` section's default 5 mm foot sphere, MuJoCo loses 0.912, 0.905 and
// 0.912 J at solref 0.02, 0.005 (the default) and 0.002 s against the map's 0.901 J, gaps of
// 1.2, 0.5 and 1.2 %. The claim tested: at each of these stiffnesses the landing loses the
// plastic impact's energy to within 2 %.
TEST(MujocoPlantImpact, SoftContactLosesThePlasticImpactsEnergyWithinTwoPercent) {
  for (const double tc : {0.02, 0.005, 0.002}) {
    const LandingLoss l = landing(tc, 0.005);
    ASSERT_GT(l.impact_map, 0.0);
    const double gap = std::abs(l.mujoco - l.impact_map) / l.impact_map;
    std::printf("solref %.3f s: MuJoCo loses %.4f J, the impact map %.4f J (gap %.1f %%)\n", tc, l.mujoco, l.impact_map,
                100.0 * gap);
    EXPECT_LT(gap, 0.02) << "solref " << tc;
  }
}

// The 3-link's model file sets a 1 mm sphere (its contact rolls less: docs/INTERFACE.md, `mujoco`),
// and the smaller the sphere the more a landing loses beyond the plastic map: measured at
// solref 0.005 s, gaps of 0.5 % at 10 and 5 mm, 0.9 % at 2.5 mm, 5.0 % at 1 mm and 7.1 % at
// 0.5 mm (which part of the contact does it, the sliding or the penetration against the
// sphere's size, is not established). At 1 mm, over the three stiffnesses, 4.4-5.6 %: the test
// holds it below 7 % and above the 5 mm sphere's gap, so a change that moves it is seen.
TEST(MujocoPlantImpact, TheOneMillimetreSphereLosesFourToSixPercentMoreThanThePlasticMap) {
  for (const double tc : {0.02, 0.005, 0.002}) {
    const LandingLoss small = landing(tc, 0.001), large = landing(tc, 0.005);
    const double gap = (small.mujoco - small.impact_map) / small.impact_map;
    const double gap5 = std::abs(large.mujoco - large.impact_map) / large.impact_map;
    std::printf("solref %.3f s, 1 mm sphere: MuJoCo loses %.4f J, the impact map %.4f J (gap %.1f %%)\n", tc, small.mujoco,
                small.impact_map, 100.0 * gap);
    EXPECT_GT(gap, gap5) << "solref " << tc;
    EXPECT_LT(gap, 0.07) << "solref " << tc;
  }
}

// An unstable step is a fault of the run, at its time, in the state before it, and MuJoCo writes
// no log file: a torque of 1e9 N m on the 3-link's knee (no torque limits) accelerates it past
// MuJoCo's bound (mjMAXVAL, 1e10), which MuJoCo flags and answers by resetting its state; a
// torque of 1e15 N m, which MuJoCo would silently zero, stops the run before the step.
TEST(MujocoPlantFault, AnUnstableStepEndsThePhaseAtItsTimeAndWritesNoLog) {
  const std::filesystem::path log = std::filesystem::current_path() / "MUJOCO_LOG.TXT";
  std::filesystem::remove(log);
  const mb::Robot robot = bundledRobot("tamaddoni3");
  Eigen::VectorXd q = robot.postures.front().q;
  q[1] += 1.0;
  for (const double torque : {1e9, 1e15}) {
    SCOPED_TRACE(torque);
    MujocoPlant plant(robot, flatGround());
    plant.reset(0.25, q, Eigen::VectorXd::Zero(robot.model.nv()));
    const ex::TorqueLaw huge = [torque](const ex::SensorView& v, Eigen::Ref<Eigen::VectorXd> u) {
      if (v.t > 0.2504) u[0] = torque;
    };
    ex::PhaseRequest req;
    req.t_end = 1.0;
    const ex::PhaseReport rep = plant.run(huge, req);
    ASSERT_EQ(rep.end, ex::PhaseEnd::fault);
    EXPECT_NE(rep.message.find(torque < 1e10 ? "in the step from t = 0.2505" : "at t = 0.2505"), std::string::npos)
        << rep.message;
    EXPECT_NEAR(rep.t, 0.2505, 1e-12);
    const ex::SensorState x = plant.read();
    EXPECT_EQ(x.t, rep.t);
    EXPECT_TRUE(x.q.allFinite());
    EXPECT_GT(x.q[1], q[1] - 0.01);  // the state before the bad step, not MuJoCo's reset (qpos0 = 0)
  }
  EXPECT_FALSE(std::filesystem::exists(log));
}
