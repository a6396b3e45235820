// MuJoCo as an execution::Plant (mujoco/plant.hpp), against independent expectations: a drop's
// first touch-down at the closed-form fall time, ballistic flight of the CoM with constant
// angular momentum about it, and a robot held still by a joint servo standing on a total
// ground force equal to its weight (Newton: the CoM does not accelerate).

#include <slipstep/mujoco/plant.hpp>
#include <Eigen/Geometry>

#include <slipstep/io/model_json.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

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
TEST_P(MujocoPlantOn, FlightIsBallisticWithConstantAngularMomentum) {
  const mb::Robot robot = bundledRobot(GetParam());
  MujocoPlant plant(robot, flatGround());
  const mb::Model& model = robot.model;
  Eigen::VectorXd q = robot.postures.front().q, qd = Eigen::VectorXd::Zero(model.nv());
  q[1] += 3.0;
  qd[0] = 1.0;
  qd[1] = 2.0;
  qd[2] = 1.5;
  for (int i = 3; i < model.nv(); ++i) qd[i] = (i % 2 ? 1.0 : -0.5);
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
