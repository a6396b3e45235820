// The `slipstep.model/1` loader: the three robot files load with the papers' numbers, their
// nominal postures are physically sensible, the SLIP templates follow from the postures as the
// files' notes say, and every loader rule refuses bad input naming the JSON path and the rule.
#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/multibody.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace slipstep::multibody;
using namespace slipstep::io;
using Json = nlohmann::ordered_json;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::string modelPath(const std::string& name) { return std::string(SLIPSTEP_DATA_DIR) + "/models/" + name + ".json"; }

// --- the three files -------------------------------------------------------------------------

TEST(ModelFiles, TamaddoniLoadsWithTable1) {
  const slipstep::multibody::Robot m = loadModelFile(modelPath("tamaddoni3"));
  EXPECT_EQ(m.name, "tamaddoni3");
  EXPECT_TRUE(m.model.floatingBase());
  EXPECT_EQ(m.model.nv(), 5);
  EXPECT_EQ(m.model.nu(), 2);
  EXPECT_NEAR(m.model.totalMass(), 0.9, 1e-15);
  EXPECT_DOUBLE_EQ(m.model.link(2).inertia, 0.1);
  EXPECT_DOUBLE_EQ(m.model.link(2).com.x(), 0.03);
  EXPECT_DOUBLE_EQ(m.slip.k, 1000.0);
  EXPECT_EQ(m.slip.origin, "paper");
  EXPECT_FALSE(m.conventions.empty());
  ASSERT_NE(m.posture("initial"), nullptr);
  // Table 2 round-trips through the declared convention.
  const NominalPosture& p = *m.posture("initial");
  const Eigen::VectorXd theta = absoluteAngles(m.model, p.q);
  EXPECT_NEAR(theta[0], 0.0, 1e-15);
  EXPECT_NEAR(theta[1], -kPi / 6, 1e-15);
  EXPECT_NEAR(theta[2], kPi / 8, 1e-15);
  const Eigen::VectorXd rates = absoluteRates(m.model, p.qd);
  EXPECT_NEAR(rates[0], 5.6, 1e-14);
  EXPECT_NEAR(rates[1], -3.0, 1e-14);
  EXPECT_NEAR(rates[2], -1.0, 1e-14);
  // The foot is placed at the origin and at rest (start of a stance).
  Data d(m.model);
  EXPECT_LT(pointPosition(m.model, d, p.q, m.model.pointIndex("foot")).norm(), 1e-15);
  EXPECT_LT(pointVelocity(m.model, d, p.q, p.qd, m.model.pointIndex("foot")).norm(), 1e-14);
}

TEST(ModelFiles, GuoLoadsWithTableI) {
  const slipstep::multibody::Robot m = loadModelFile(modelPath("guo4"));
  EXPECT_EQ(m.model.nv(), 6);
  EXPECT_EQ(m.model.nu(), 3);
  EXPECT_NEAR(m.model.totalMass(), 10.8, 1e-14);
  const int trunk = m.model.linkIndex("trunk"), thigh = m.model.linkIndex("thigh"), shank = m.model.linkIndex("shank");
  EXPECT_DOUBLE_EQ(m.model.link(trunk).com.x(), 0.4 * 0.6);
  EXPECT_DOUBLE_EQ(m.model.link(thigh).com.x(), 0.6 * 0.35);
  EXPECT_DOUBLE_EQ(m.model.link(shank).com.x(), 0.6 * 0.4);
  EXPECT_DOUBLE_EQ(m.model.link(trunk).tau_max, 40.0);
  EXPECT_DOUBLE_EQ(m.model.link(thigh).tau_min, -30.0);
  EXPECT_NEAR(m.model.link(thigh).q_max, 150 * kDeg, 1e-15);
  EXPECT_NEAR(m.model.link(shank).q_min, 30 * kDeg, 1e-15);
  EXPECT_NEAR(m.theta_limits[static_cast<std::size_t>(trunk)].first, 45 * kDeg, 1e-15);
  const ContactSpec& sole = m.model.contact(m.model.contactIndex("sole"));
  EXPECT_EQ(sole.type, ContactType::flat_foot);
  EXPECT_DOUBLE_EQ(sole.front, 0.15);
  EXPECT_DOUBLE_EQ(sole.back, 0.05);
  EXPECT_EQ(m.slip.origin, "derived");
  ASSERT_NE(m.posture("touch_down"), nullptr);
  ASSERT_NE(m.posture("take_off"), nullptr);
  // Theta_td = (75, 115, 95) deg as (trunk, thigh, shank).
  const Eigen::VectorXd th = absoluteAngles(m.model, m.posture("touch_down")->q);
  EXPECT_NEAR(th[trunk], 75 * kDeg, 1e-14);
  EXPECT_NEAR(th[thigh], 115 * kDeg, 1e-14);
  EXPECT_NEAR(th[shank], 95 * kDeg, 1e-14);
}

TEST(ModelFiles, GarofaloLoadsWithTablesIAndII) {
  const slipstep::multibody::Robot m = loadModelFile(modelPath("garofalo5"));
  EXPECT_EQ(m.model.nv(), 7);  // 3 base + 4 joints (issue 7's "8 coordinates" miscounts)
  EXPECT_EQ(m.model.nu(), 4);
  EXPECT_NEAR(m.model.totalMass(), 80.0, 1e-13);
  EXPECT_DOUBLE_EQ(m.slip.mass, 80.0);
  EXPECT_DOUBLE_EQ(m.slip.l0, 1.0);
  EXPECT_DOUBLE_EQ(m.slip.k, 15696.0);
  EXPECT_DOUBLE_EQ(m.slip.angle_of_attack, 1.2);
  EXPECT_DOUBLE_EQ(m.slip.energy, 824.0);
  for (int i = 0; i < m.model.numLinks(); ++i) EXPECT_DOUBLE_EQ(m.model.link(i).com.x(), 0.24);
  // Hip joint angle 0 = leg straight under an upright trunk.
  const Eigen::VectorXd q = configurationFromAbsolute(m.model, Eigen::VectorXd::Zero(5));
  EXPECT_EQ(q.segment<4>(3), Eigen::Vector4d::Zero());
  Data d(m.model);
  const Eigen::Vector2d foot = pointPosition(m.model, d, q, m.model.pointIndex("foot_l"));
  EXPECT_NEAR(foot.x(), 0.0, 1e-15);
  EXPECT_NEAR(foot.y(), -0.96, 1e-15);
  EXPECT_NEAR(pointPosition(m.model, d, q, m.model.pointIndex("head")).y(), 0.48, 1e-15);
}

// The SLIP masses are the robots' masses; the rest lengths are the foot-to-CoM distances of
// the postures the files' notes name.
TEST(ModelFiles, SlipTemplatesFollowFromTheModels) {
  for (const char* name : {"tamaddoni3", "guo4", "garofalo5"}) {
    const slipstep::multibody::Robot m = loadModelFile(modelPath(name));
    EXPECT_NEAR(m.slip.mass, m.model.totalMass(), 1e-12) << name;
  }
  auto leg = [](const slipstep::multibody::Robot& m, const char* posture, const char* foot) {
    Data d(m.model);
    const Eigen::VectorXd& q = m.posture(posture)->q;
    return (centerOfMass(m.model, d, q) - pointPosition(m.model, d, q, m.model.pointIndex(foot))).norm();
  };
  const slipstep::multibody::Robot t = loadModelFile(modelPath("tamaddoni3"));
  EXPECT_NEAR(t.slip.l0, leg(t, "initial", "foot"), 1e-6);  // eq (34): eta at t = 0
  const slipstep::multibody::Robot g = loadModelFile(modelPath("guo4"));
  EXPECT_NEAR(g.slip.l0, leg(g, "touch_down", "ankle"), 1e-4);
}

// The 4-link's stiffness derivation of the file's notes, redone from the model: the commanded
// gait (Ls = 0.25 m, Vx = 0.5 m/s) leaves T_st = Ls/Vx - T_fl of stance, T_fl from eq (15);
// k = m (pi / T_st)^2 (half a spring-mass period).
TEST(ModelFiles, GuoStiffnessMatchesTheCommandedStanceTime) {
  const slipstep::multibody::Robot g = loadModelFile(modelPath("guo4"));
  Data d(g.model);
  const int ankle = g.model.pointIndex("ankle");
  auto comOffset = [&](const char* posture) -> Eigen::Vector2d {
    const Eigen::VectorXd& q = g.posture(posture)->q;
    return centerOfMass(g.model, d, q) - pointPosition(g.model, d, q, ankle);
  };
  const double Ls = 0.25, Vx = 0.5;
  const double T_fl = (Ls + comOffset("touch_down").x() - comOffset("take_off").x()) / Vx;
  const double T_st = Ls / Vx - T_fl;
  EXPECT_NEAR(T_fl, 0.2136, 1e-4);
  const double k = g.slip.mass * std::pow(kPi / T_st, 2);
  EXPECT_NEAR(g.slip.k, k, 0.01 * k);
  const double relative = g.slip.k * g.slip.l0 / (g.slip.mass * g.model.gravity());
  EXPECT_GT(relative, 5.0);
  EXPECT_LT(relative, 30.0);
}

// Foot under the hip, knee bent the natural way (ahead of the foot-hip line, like a human's),
// every body part above the ground, the listed contacts on it, joint and paper limits held.
struct Leg {
  const char* foot;
  const char* knee;
  const char* hip;
  double length;
};

void checkPostures(const char* file, const std::vector<Leg>& legs) {
  const slipstep::multibody::Robot m = loadModelFile(modelPath(file));
  const Model& model = m.model;
  Data d(model);
  ASSERT_FALSE(m.postures.empty()) << file;
  for (const NominalPosture& p : m.postures) {
    SCOPED_TRACE(std::string(file) + " / " + p.name);
    forwardKinematics(model, d, p.q);
    for (int k = 0; k < model.numPoints(); ++k) EXPECT_GE(d.point_W[k].y(), -1e-12) << model.point(k).name;
    for (int i = 0; i < model.numLinks(); ++i) {
      EXPECT_GE(d.link_origin_W[i].y(), -1e-12) << model.link(i).name;
      if (model.link(i).mass > 0.0) EXPECT_GT(d.link_com_W[i].y(), 0.0) << model.link(i).name;
    }
    EXPECT_GT(centerOfMass(model, d, p.q).y(), 0.0);
    for (const int c : p.contacts) {
      const ContactSpec& s = model.contact(c);
      EXPECT_NEAR(d.point_W[s.point].y(), 0.0, 1e-12) << s.name;
      if (s.type == ContactType::flat_foot) EXPECT_NEAR(d.link_angle[model.point(s.point).link] + s.sole_angle, 0.0, 1e-12);
    }
    EXPECT_EQ(firstJointLimitViolation(model, p.q), -1);
    const Eigen::VectorXd theta = absoluteAngles(model, p.q);
    for (int i = 0; i < model.numLinks(); ++i) {
      EXPECT_GE(theta[i], m.theta_limits[static_cast<std::size_t>(i)].first - 1e-12);
      EXPECT_LE(theta[i], m.theta_limits[static_cast<std::size_t>(i)].second + 1e-12);
    }
    for (const Leg& leg : legs) {
      const Eigen::Vector2d foot = d.point_W[model.pointIndex(leg.foot)];
      const Eigen::Vector2d knee = d.point_W[model.pointIndex(leg.knee)];
      const Eigen::Vector2d hip = d.point_W[model.pointIndex(leg.hip)];
      EXPECT_GT(hip.y() - foot.y(), 0.7 * leg.length) << leg.foot;           // leg mostly extended downward
      EXPECT_LT(std::abs(hip.x() - foot.x()), 0.5 * leg.length) << leg.foot;  // foot under the hip
      const Eigen::Vector2d a = hip - foot, b = knee - foot;
      EXPECT_LT(a.x() * b.y() - a.y() * b.x(), 0.0) << leg.knee;  // knee ahead of the foot-hip line
      EXPECT_GT(knee.y(), foot.y());
      EXPECT_LT(knee.y(), hip.y());
    }
  }
}

TEST(ModelFiles, NominalPosturesArePhysicallySensible) {
  checkPostures("tamaddoni3", {{"foot", "knee", "hip", 0.2}});
  checkPostures("guo4", {{"ankle", "knee", "hip", 0.75}});
  checkPostures("garofalo5", {{"foot_l", "knee_l", "hip", 0.96}, {"foot_r", "knee_r", "hip", 0.96}});
}

// --- loader rules ------------------------------------------------------------------------------

Json minimalDoc() {
  return Json::parse(R"({"format": "slipstep.model/1", "name": "m", "source": "s", "conventions": "c", "base": "floating",
    "links": [{"name": "a", "length": 1, "mass": 1, "inertia": 0.1, "com": [0.5, 0]},
              {"name": "b", "parent": "a", "joint_position": [1, 0], "length": 1, "mass": 1, "inertia": 0.1,
               "com_ratio": 0.5, "actuated": true, "q_limits": [-1, 1], "tau_limits": [-2, 2]}],
    "points": [{"name": "p", "link": "b", "position": [1, 0]}],
    "contacts": [{"name": "c", "type": "point", "point": "p"}],
    "slip": {"mass": 2, "l0": 1, "k": 100, "origin": "derived"},
    "postures": [{"name": "n", "theta": {"a": 0, "b": 0}, "place": {"point": "p", "at": [0, 0]}, "contacts": ["c"]}]})");
}

std::string errorOf(const std::string& text) {
  try {
    (void)modelFromJsonText(text);
  } catch (const slipstep::common::FieldError& e) {
    return e.what();
  }
  return "";
}

std::string errorOf(const std::function<void(Json&)>& edit) {
  Json j = minimalDoc();
  edit(j);
  return errorOf(j.dump());
}

TEST(ModelLoader, TheMinimalDocumentLoads) {
  EXPECT_EQ(errorOf([](Json&) {}), "");
  const slipstep::multibody::Robot m = modelFromJsonText(minimalDoc().dump());
  EXPECT_EQ(m.model.nv(), 4);
  EXPECT_DOUBLE_EQ(m.model.link(1).com.x(), 0.5);
  Data d(m.model);
  EXPECT_NEAR(pointPosition(m.model, d, m.postures[0].q, 0).norm(), 0.0, 1e-15);
}

TEST(ModelLoader, EveryRuleNamesTheFieldAndTheRule) {
  struct Case {
    std::function<void(Json&)> edit;
    std::string expect;
  };
  auto flat = [](Json& j) {
    j["contacts"][0]["type"] = "flat_foot";
    j["contacts"][0]["front"] = 0.1;
    j["contacts"][0]["back"] = 0.1;
  };
  const std::vector<Case> cases = {
      {[](Json& j) { j.erase("format"); }, "format: is required"},
      {[](Json& j) { j["format"] = "slipstep.model/2"; }, R"(format: unknown format "slipstep.model/2"; expected "slipstep.model/1")"},
      {[](Json& j) { j["colour"] = "red"; }, "colour: unknown field; expected one of format, name, source, conventions, angle_unit, base, gravity, links, "
                                                "points, contacts, slip, postures, mujoco, planning_envelope, notes"},
      {[](Json& j) { j["gravty"] = 9.81; }, "gravty: unknown field; did you mean 'gravity'? expected one of format, name, "
                                            "source, conventions, angle_unit, base, gravity, links, points, contacts, "
                                            "slip, postures, mujoco, planning_envelope, notes"},
      {[](Json& j) { j["name"] = ""; }, "name: must not be empty"},
      {[](Json& j) { j["name"] = 3; }, "name: must be a string"},
      {[](Json& j) { j.erase("source"); }, "source: is required"},
      {[](Json& j) { j["conventions"] = ""; }, "conventions: must not be empty"},
      {[](Json& j) { j["notes"] = 1; }, "notes: must be a string"},
      {[](Json& j) { j["angle_unit"] = "grad"; }, R"(angle_unit: must be "rad" or "deg")"},
      {[](Json& j) { j["base"] = "wobbly"; }, R"(base: must be "floating" or "fixed")"},
      {[](Json& j) { j["gravity"] = -1; }, "gravity: must be >= 0"},
      {[](Json& j) { j["links"] = Json::object(); }, "links: must be an array"},
      {[](Json& j) { j["links"] = Json::array(); }, "links: at least one link is required"},
      {[](Json& j) { j["links"][0] = 3; }, "links[0]: must be a JSON object"},
      {[](Json& j) { j["links"][1]["wings"] = 2; }, "links[1].wings: unknown field; expected one of name, parent, length, mass, inertia, com, "
                                                           "com_ratio, joint_position, joint_angle_offset, actuated, q_limits, "
                                                           "tau_limits, theta_limits, angle_zero, angle_sign, notes"},
      {[](Json& j) { j["links"][1].erase("name"); }, "links[1].name: is required"},
      {[](Json& j) { j["links"][1]["name"] = "a"; }, "links[1].name: duplicate link name 'a'"},
      {[](Json& j) { j["links"][1]["parent"] = "zz"; }, "links[1].parent: unknown link 'zz' (parents must precede their children)"},
      {[](Json& j) { j["links"][1]["parent"] = "b"; }, "links[1].parent: unknown link 'b' (parents must precede their children)"},
      {[](Json& j) { j["links"][0]["parent"] = "b"; }, "links[0].parent: the root link (links[0]) has no parent"},
      {[](Json& j) { j["links"][1].erase("parent"); }, "links[1].parent: is required (only links[0], the root, has no parent)"},
      {[](Json& j) { j["links"][1]["length"] = 0; }, "links[1].length: must be > 0"},
      {[](Json& j) { j["links"][1]["mass"] = -1; }, "links[1].mass: must be >= 0"},
      {[](Json& j) { j["links"][1]["mass"] = "heavy"; }, "links[1].mass: must be a number"},
      {[](Json& j) { j["links"][1]["inertia"] = 0; }, "links[1].inertia: must be > 0"},
      {[](Json& j) { j["links"][1]["com"] = {0.5, 0}; }, "links[1].com: exactly one of com and com_ratio is required"},
      {[](Json& j) { j["links"][0].erase("com"); }, "links[0].com: exactly one of com and com_ratio is required"},
      {[](Json& j) { j["links"][0]["com"] = {0.5}; }, "links[0].com: must be an [x, y] pair"},
      {[](Json& j) { j["links"][0]["com"] = {0.5, "x"}; }, "links[0].com[1]: must be a number"},
      {[](Json& j) { j["links"][1]["joint_position"] = 1; }, "links[1].joint_position: must be an [x, y] pair"},
      {[](Json& j) { j["links"][1]["actuated"] = "yes"; }, "links[1].actuated: must be true or false"},
      {[](Json& j) { j["links"][1]["q_limits"] = {1, -1}; }, "links[1].q_limits: min must be <= max"},
      {[](Json& j) { j["links"][1]["q_limits"] = {-1, 0, 1}; }, "links[1].q_limits: must be a [min, max] pair"},
      {[](Json& j) { j["links"][1]["theta_limits"] = {2, 1}; }, "links[1].theta_limits: min must be <= max"},
      {[](Json& j) { j["links"][0]["tau_limits"] = {-1, 1}; }, "links[0].tau_limits: only an actuated joint has torque limits"},
      {[](Json& j) { j["links"][1]["angle_sign"] = 2; }, "links[1].angle_sign: must be +1 or -1"},
      {[](Json& j) { j["mujoco"] = 1; }, "mujoco: must be a JSON object"},
      {[](Json& j) { j["mujoco"]["timestamp"] = 1; }, "mujoco.timestamp: unknown field; did you mean 'timestep'? expected one of "
                                                       "timestep, integrator, solref, solimp, friction, cone, impratio, foot_radius, "
                                                       "sole_thickness, min_mass, notes"},
      {[](Json& j) { j["mujoco"]["timestep"] = 0.1; }, "mujoco.timestep: must be in [1e-06, 0.01] s"},
      {[](Json& j) { j["mujoco"]["integrator"] = "implicit"; }, R"(mujoco.integrator: must be "Euler" or "RK4" (MuJoCo's names))"},
      {[](Json& j) { j["mujoco"]["integrator"] = 4; }, "mujoco.integrator: must be a string"},
      {[](Json& j) { j["mujoco"]["solref"] = {0.0005, 1}; },
       "mujoco.solref: timeconst must be >= 2 timestep (MuJoCo's soft contact needs two steps per time constant)"},
      {[](Json& j) { j["mujoco"]["solref"] = {0.01, 0}; }, "mujoco.solref: dampratio must be > 0"},
      {[](Json& j) { j["mujoco"]["solimp"] = {0.9, 0.95}; }, "mujoco.solimp: must be an array [dmin, dmax, width m, midpoint, power]"},
      {[](Json& j) { j["mujoco"]["solimp"] = {0.96, 0.95, 0.001, 0.5, 2}; }, "mujoco.solimp: must have 0 < dmin <= dmax < 1"},
      {[](Json& j) { j["mujoco"]["solimp"] = {0.9, 0.95, 0.001, 0.5, 0.5}; },
       "mujoco.solimp: must have width > 0, 0 < midpoint < 1 and power >= 1"},
      {[](Json& j) { j["mujoco"]["friction"] = 0; }, "mujoco.friction: must be in (0, 10]"},
      {[](Json& j) { j["mujoco"]["cone"] = "round"; }, R"(mujoco.cone: must be "elliptic" or "pyramidal")"},
      {[](Json& j) { j["mujoco"]["impratio"] = 0.5; }, "mujoco.impratio: must be in [1, 100]"},
      {[](Json& j) { j["mujoco"]["foot_radius"] = 0; }, "mujoco.foot_radius: must be in (0, 0.1] m"},
      {[](Json& j) { j["links"][0]["actuated"] = true; }, "links[0].actuated: a floating base cannot be actuated"},
      {[](Json& j) { j["links"][0]["mass"] = 0; j["links"][1]["mass"] = 0; }, "links: total mass must be > 0"},
      {[](Json& j) { j["links"][1]["notes"] = 1; }, "links[1].notes: must be a string"},
      {[](Json& j) { j["points"] = 1; }, "points: must be an array"},
      {[](Json& j) { j["points"][0]["link"] = "zz"; }, "points[0].link: unknown link 'zz'"},
      {[](Json& j) { j["points"].push_back(j["points"][0]); }, "points[1].name: duplicate point name 'p'"},
      {[](Json& j) { j["points"][0]["name"] = ""; }, "points[0].name: must not be empty"},
      {[](Json& j) { j["points"][0]["side"] = "left"; }, "points[0].side: unknown field; expected one of name, link, position, notes"},
      {[](Json& j) { j["contacts"][0]["type"] = "hoof"; }, R"(contacts[0].type: must be "point" or "flat_foot")"},
      {[](Json& j) { j["contacts"][0]["point"] = "zz"; }, "contacts[0].point: unknown point 'zz'"},
      {[](Json& j) { j["contacts"][0]["front"] = 0.1; }, "contacts[0].front: only a flat_foot contact has this field"},
      {[](Json& j) { j["contacts"].push_back(j["contacts"][0]); }, "contacts[1].name: duplicate contact name 'c'"},
      {[&](Json& j) { flat(j); j["contacts"][0].erase("back"); }, "contacts[0].back: is required"},
      {[&](Json& j) { flat(j); j["contacts"][0]["front"] = -0.1; }, "contacts[0].front: must be >= 0"},
      {[&](Json& j) { flat(j); j["contacts"][0]["front"] = 0; j["contacts"][0]["back"] = 0; },
       "contacts[0].front: a flat foot needs front + back > 0"},
      {[](Json& j) { j.erase("slip"); }, "slip: is required"},
      {[](Json& j) { j["slip"] = 1; }, "slip: must be a JSON object"},
      {[](Json& j) { j["slip"]["k"] = 0; }, "slip.k: must be > 0"},
      {[](Json& j) { j["slip"]["l0"] = -1; }, "slip.l0: must be > 0"},
      {[](Json& j) { j["slip"].erase("mass"); }, "slip.mass: is required"},
      {[](Json& j) { j["slip"]["origin"] = "guess"; }, R"(slip.origin: must be "paper" or "derived")"},
      {[](Json& j) { j["slip"]["damping"] = 1; }, "slip.damping: unknown field; expected one of mass, l0, k, angle_of_attack, energy, origin, notes"},
      {[](Json& j) { j.erase("postures"); }, "postures: is required"},
      {[](Json& j) { j["postures"][0]["theta"].erase("b"); }, "postures[0].theta.b: is required (every link needs an angle)"},
      {[](Json& j) { j["postures"][0]["theta"]["zz"] = 0; }, "postures[0].theta.zz: unknown link 'zz'"},
      {[](Json& j) { j["postures"][0]["thetadot"] = {{"a", "fast"}}; }, "postures[0].thetadot.a: must be a number"},
      {[](Json& j) { j["postures"][0].erase("place"); }, "postures[0].place: is required for a floating base"},
      {[](Json& j) { j["postures"][0]["place"]["point"] = "zz"; }, "postures[0].place.point: unknown point 'zz'"},
      {[](Json& j) { j["base"] = "fixed"; }, "postures[0].place: only a floating base is placed (a fixed base is pinned by links[0].joint_position)"},
      {[](Json& j) { j["postures"][0]["contacts"] = {"zz"}; }, "postures[0].contacts[0]: unknown contact 'zz'"},
      {[](Json& j) { j["postures"][0]["contacts"] = {"c", "c"}; }, "postures[0].contacts[1]: duplicate contact"},
      {[](Json& j) { j["postures"].push_back(j["postures"][0]); }, "postures[1].name: duplicate posture name 'n'"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(errorOf(cases[i].edit), cases[i].expect) << "case " << i;
}

TEST(ModelLoader, DocumentLevelErrors) {
  EXPECT_EQ(errorOf("[1, 2]"), "(document): must be a JSON object");
  EXPECT_EQ(errorOf("{\"format\": ").rfind("(document): is not valid JSON", 0), 0u);
  // Numbers that overflow a double are refused (there is no JSON NaN; 1e999 would be inf).
  std::string text = minimalDoc().dump();
  text.replace(text.find("\"mass\":1"), 8, "\"mass\":1e999");
  const std::string e = errorOf(text);
  EXPECT_TRUE(e == "links[0].mass: must be a finite number" || e.rfind("(document): is not valid JSON", 0) == 0) << e;
}

TEST(ModelLoader, DuplicateKeysAreRefusedWithTheirPath) {
  std::string text = minimalDoc().dump();
  EXPECT_EQ(errorOf("{\"format\": \"slipstep.model/1\", \"format\": \"x\"}"), "format: duplicate key");
  text.replace(text.find("\"mass\":1"), 8, "\"mass\":1,\"mass\":2");
  EXPECT_EQ(errorOf(text), "links[0].mass: duplicate key");
  std::string text2 = minimalDoc().dump();
  text2.replace(text2.find("\"at\":[0,0]"), 10, "\"at\":[0,0],\"at\":[1,1]");
  EXPECT_EQ(errorOf(text2), "postures[0].place.at: duplicate key");
}

TEST(ModelLoader, FileErrorsNameTheFile) {
  try {
    (void)loadModelFile("/nonexistent/model.json");
    FAIL();
  } catch (const slipstep::common::FieldError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/model.json: cannot open the file (no such file)");
  }
  for (const char* special : {"/dev/zero", "/dev/null", "/tmp"}) {
    try {
      (void)loadModelFile(special);
      FAIL() << special;
    } catch (const slipstep::common::FieldError& e) {
      EXPECT_EQ(e.rule(), "is not a regular file") << special;
    }
  }
  const std::string f = testing::TempDir() + "bad_model.json";
  std::ofstream(f) << "{ not json";
  try {
    (void)loadModelFile(f);
    FAIL();
  } catch (const slipstep::common::FieldError& e) {
    EXPECT_EQ(e.path(), f);
    EXPECT_EQ(e.rule().rfind("is not valid JSON", 0), 0u) << e.rule();
  }
  {
    std::ofstream big(f);
    big << minimalDoc().dump() << std::string(kMaxModelFileBytes, ' ');
  }
  try {
    (void)loadModelFile(f);
    FAIL();
  } catch (const slipstep::common::FieldError& e) {
    EXPECT_EQ(std::string(e.what()), f + ": is larger than 1 MiB");
  }
  std::ofstream(f) << minimalDoc().dump();
  EXPECT_NO_THROW((void)loadModelFile(f));
}

}  // namespace
