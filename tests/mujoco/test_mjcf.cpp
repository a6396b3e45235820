// The MJCF writer (mujoco/mjcf.hpp) checked by MuJoCo itself: MuJoCo compiles the document and
// computes, with its own algorithms, what the home multibody code computes with its own (CRBA,
// RNEA, forward kinematics). They agree only if every mass, centre of mass, inertia, frame,
// joint axis and sign of the document is the Model's. The ground is probed with MuJoCo's ray
// caster against the terrain's height; a passive drop is timed against the closed-form fall.

#include <slipstep/mujoco/engine.hpp>
#include <slipstep/mujoco/mjcf.hpp>

#include <slipstep/io/model_json.hpp>
#include <slipstep/io/terrain_json.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <mujoco/mujoco.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

using slipstep::mujoco::Engine;
namespace mb = slipstep::multibody;

const char* const kModels[] = {"tamaddoni3", "guo4", "garofalo5"};

mb::Robot loadRobot(const std::string& name) {
  return slipstep::io::loadModelFile(std::string(SLIPSTEP_DATA_DIR) + "/models/" + name + ".json");
}

// MuJoCo's qpos index of each Model coordinate, found by joint name.
std::vector<int> qposIndex(const mjModel* m, const mb::Model& model) {
  std::vector<int> idx;
  for (const std::string& name : slipstep::mujoco::mjcfJointNames(model)) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    EXPECT_GE(j, 0) << name;
    idx.push_back(j < 0 ? 0 : m->jnt_qposadr[j]);
  }
  return idx;
}

class MjcfModel : public ::testing::TestWithParam<const char*> {};

TEST_P(MjcfModel, MuJoCoCompilesItWithTheModelsCoordinatesMotorsAndMass) {
  const mb::Robot robot = loadRobot(GetParam());
  const Engine engine(slipstep::mujoco::mjcf(robot));
  const mjModel* m = engine.model();
  EXPECT_EQ(m->nq, robot.model.nv());
  EXPECT_EQ(m->nv, robot.model.nv());
  EXPECT_EQ(m->nu, robot.model.nu());
  // Massless links get min_mass (MuJoCo needs positive mass on moving bodies).
  double expected = 0.0;
  for (int i = 0; i < robot.model.numLinks(); ++i) expected += std::max(robot.model.link(i).mass, robot.mujoco.min_mass);
  EXPECT_NEAR(mj_getTotalmass(m), expected, 1e-12);
  // Torque limits: ctrlrange is the Model's [tau_min, tau_max] per actuated joint, in order.
  const std::vector<std::string> motors = slipstep::mujoco::motorNames(robot.model);
  int k = 0;
  for (int i = 0; i < robot.model.numLinks(); ++i) {
    const mb::LinkSpec& l = robot.model.link(i);
    if (!l.actuated) continue;
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, motors[static_cast<std::size_t>(k++)].c_str());
    ASSERT_GE(a, 0);
    if (std::isfinite(l.tau_max)) {
      EXPECT_EQ(m->actuator_ctrlrange[2 * a], l.tau_min);
      EXPECT_EQ(m->actuator_ctrlrange[2 * a + 1], l.tau_max);
    }
  }
  EXPECT_EQ(slipstep::mujoco::engineVersion(), "2.2.2");
}

// At random states: site positions (forward kinematics), the joint-space mass matrix (CRBA vs
// MuJoCo's composite rigid body) and the bias forces C qd + g (RNEA vs MuJoCo's RNE). The
// 4-link's massless foot gets 1e-6 kg in MuJoCo; the home model is given the same for this
// comparison, so that the tolerance stays at rounding level.
TEST_P(MjcfModel, KinematicsMassMatrixAndBiasEqualTheHomeModelsAtRandomStates) {
  mb::Robot robot = loadRobot(GetParam());
  mb::ModelSpec spec = robot.model.spec();
  for (mb::LinkSpec& l : spec.links) {
    l.mass = std::max(l.mass, robot.mujoco.min_mass);
    l.inertia = std::max(l.inertia, robot.mujoco.min_mass);
  }
  const mb::Model home(spec);
  mb::Data data(home);
  const Engine engine(slipstep::mujoco::mjcf(robot));
  const mjModel* m = engine.model();
  mjData* d = engine.data();
  const std::vector<int> qi = qposIndex(m, home);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<mjtNum> M(static_cast<std::size_t>(m->nv * m->nv));
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(home.nv()), qd(home.nv());
    for (int i = 0; i < home.nv(); ++i) {
      q[i] = u(rng);
      qd[i] = 2.0 * u(rng);
    }
    for (int i = 0; i < home.nv(); ++i) {
      d->qpos[qi[static_cast<std::size_t>(i)]] = q[i];
      d->qvel[qi[static_cast<std::size_t>(i)]] = qd[i];  // dof index == qpos index: slides and hinges only
    }
    mj_forward(m, d);
    mb::forwardKinematics(home, data, q);
    for (int k = 0; k < home.numPoints(); ++k) {
      const int s = mj_name2id(m, mjOBJ_SITE, home.point(k).name.c_str());
      ASSERT_GE(s, 0);
      const Eigen::Vector2d p = mb::pointPosition(home, data, q, k);
      EXPECT_NEAR(d->site_xpos[3 * s], p.x(), 1e-12) << home.point(k).name;
      EXPECT_NEAR(d->site_xpos[3 * s + 1], 0.0, 1e-12);
      EXPECT_NEAR(d->site_xpos[3 * s + 2], p.y(), 1e-12) << home.point(k).name;
    }
    mj_fullM(m, M.data(), d->qM);
    const Eigen::MatrixXd& H = mb::crba(home, data, q);
    const Eigen::VectorXd& h = mb::nonLinearEffects(home, data, q, qd);
    const double scale = H.cwiseAbs().maxCoeff();
    for (int i = 0; i < home.nv(); ++i) {
      for (int j = 0; j < home.nv(); ++j)
        EXPECT_NEAR(M[static_cast<std::size_t>(qi[i] * m->nv + qi[j])], H(i, j), 1e-10 * scale) << i << "," << j;
      EXPECT_NEAR(d->qfrc_bias[qi[i]], h[i], 1e-9 * (1.0 + h.cwiseAbs().maxCoeff())) << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BundledModels, MjcfModel, ::testing::ValuesIn(kModels));

// MuJoCo's ray caster, straight down from 10 m, finds the terrain's height everywhere, and a
// vertical step stays vertical: just left and just right of the riser the heights differ by it.
TEST(MjcfGround, RaysDownFindTheTerrainHeightAndVerticalSteps) {
  const mb::Robot robot = loadRobot("tamaddoni3");
  const slipstep::terrain::Terrain terrain = slipstep::io::terrainFromJson(
      slipstep::io::Json::parse(R"({"format": "slipstep.terrain/1", "profile": [[-1, 0], [1, 0], [1, 0.05], [2, 0.05], [3, 0.25], [4, 0.25], [4, 0.1], [6, 0.1]]})"),
      "terrain");
  const Engine engine(slipstep::mujoco::mjcf(robot, &terrain));
  const mjModel* m = engine.model();
  mjData* d = engine.data();
  mj_forward(m, d);
  const mjtNum down[3] = {0, 0, -1};
  mjtByte ground_only[mjNGROUP] = {0, 0, 1, 0, 0, 0};  // group 2: the ground
  for (double x = -0.9; x < 5.95; x += 0.0137) {
    if (std::abs(x - 1.0) < 1e-6 || std::abs(x - 4.0) < 1e-6) continue;
    const mjtNum from[3] = {x, 0.0, 10.0};
    int geom = -1;
    const double dist = mj_ray(m, d, from, down, ground_only, 1, -1, &geom);
    ASSERT_GE(geom, 0) << x;
    // Level segments are boxes (double precision); slopes are meshes, single precision in MuJoCo.
    const bool level = x < 2.0 || x > 3.0;
    EXPECT_NEAR(10.0 - dist, terrain.groundHeight(x), level ? 1e-12 : 1e-6) << x;
  }
  for (const double x : {1.0, 4.0}) {
    const mjtNum left[3] = {x - 1e-6, 0.0, 10.0}, right[3] = {x + 1e-6, 0.0, 10.0};
    int g = -1;
    const double hl = 10.0 - mj_ray(m, d, left, down, ground_only, 1, -1, &g);
    const double hr = 10.0 - mj_ray(m, d, right, down, ground_only, 1, -1, &g);
    EXPECT_NEAR(hl, terrain.groundHeight(x - 1e-6), 1e-12);
    EXPECT_NEAR(hr, terrain.groundHeight(x + 1e-6), 1e-12);
  }
}

// A passive drop: released from rest in its first posture with its lowest contact geometry h
// above flat ground, with zero torques (in a uniform field a free fall keeps the posture: no
// internal force arises), MuJoCo's first contact comes at t = sqrt(2 h / g), the closed-form fall,
// within one time step. Collisions are found at the start of mj_step (the state at time - dt), and
// semi-implicit Euler falls g t dt / 2 ahead of the exact fall, under half a step of time.
TEST_P(MjcfModel, PassiveDropTouchesDownAtTheClosedFormFallTimeWithinOneStep) {
  const mb::Robot robot = loadRobot(GetParam());
  if (!robot.model.floatingBase()) GTEST_SKIP() << "fixed base";
  const slipstep::terrain::Terrain flat =
      slipstep::io::terrainFromJson(slipstep::io::Json::parse(R"({"format": "slipstep.terrain/1", "profile": [[-5, 0], [5, 0]]})"), "terrain");
  const Engine engine(slipstep::mujoco::mjcf(robot, &flat));
  const mjModel* m = engine.model();
  mjData* d = engine.data();
  const std::vector<int> qi = qposIndex(m, robot.model);
  const mb::NominalPosture& p = robot.postures.front();
  for (int i = 0; i < robot.model.nv(); ++i) d->qpos[qi[static_cast<std::size_t>(i)]] = p.q[i];
  d->qpos[qi[1]] += 0.3;  // lift the robot 0.3 m above its posture
  mj_forward(m, d);
  // The lowest point of any contact geometry (sphere bottoms, box corners).
  double lowest = 1e9;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_contype[g] == 0) continue;
    const mjtNum* c = d->geom_xpos + 3 * g;
    const mjtNum* R = d->geom_xmat + 9 * g;
    if (m->geom_type[g] == mjGEOM_SPHERE) lowest = std::min(lowest, c[2] - m->geom_size[3 * g]);
    if (m->geom_type[g] == mjGEOM_BOX)
      for (const int sx : {-1, 1})
        for (const int sy : {-1, 1})
          for (const int sz : {-1, 1}) {
            const double* s = m->geom_size + 3 * g;
            lowest = std::min(lowest, c[2] + R[6] * sx * s[0] + R[7] * sy * s[1] + R[8] * sz * s[2]);
          }
  }
  ASSERT_GT(lowest, 0.0);
  const double t_fall = std::sqrt(2.0 * lowest / robot.model.gravity());
  while (d->ncon == 0 && d->time < 2.0 * t_fall + 0.1) mj_step(m, d);  // ctrl stays 0
  ASSERT_GT(d->ncon, 0) << "no contact by t = " << d->time;
  EXPECT_NEAR(d->time - m->opt.timestep, t_fall, m->opt.timestep) << "lowest " << lowest;
}

}  // namespace

namespace {

// The model file's `mujoco` section reaches MuJoCo: read back from the compiled mjModel.
TEST(MjcfSettings, TheModelFilesMujocoSectionIsWhatMuJoCoCompiles) {
  std::ifstream in(std::string(SLIPSTEP_DATA_DIR) + "/models/guo4.json");
  slipstep::io::Json doc = slipstep::io::Json::parse(in);
  doc["mujoco"] = {{"timestep", 0.001}, {"solref", {0.01, 0.8}},  {"friction", 0.7},
                   {"cone", "pyramidal"}, {"impratio", 2},        {"sole_thickness", 0.02},
                   {"integrator", "RK4"}};
  // An edited model is not the one its envelope was measured for (the loader would refuse it).
  doc.erase("planning_envelope");
  const mb::Robot robot = slipstep::io::modelFromJsonText(doc.dump());
  EXPECT_EQ(robot.mujoco.timestep, 0.001);
  const Engine engine(slipstep::mujoco::mjcf(robot));
  const mjModel* m = engine.model();
  EXPECT_EQ(m->opt.timestep, 0.001);
  EXPECT_EQ(m->opt.cone, mjCONE_PYRAMIDAL);
  EXPECT_EQ(m->opt.impratio, 2.0);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  const int g = mj_name2id(m, mjOBJ_GEOM, slipstep::mujoco::contactGeomName(robot.model, 0).c_str());
  ASSERT_GE(g, 0);
  EXPECT_EQ(m->geom_type[g], mjGEOM_BOX);
  EXPECT_EQ(m->geom_friction[3 * g], 0.7);
  EXPECT_EQ(m->geom_solref[mjNREF * g], 0.01);
  EXPECT_EQ(m->geom_solref[mjNREF * g + 1], 0.8);
  EXPECT_EQ(m->geom_size[3 * g + 2], 0.01);  // half the sole thickness
  // The sole box is the real sole: front + back long (guo4: 0.15 + 0.05 m).
  EXPECT_NEAR(2.0 * m->geom_size[3 * g], 0.2, 1e-15);
}

}  // namespace
