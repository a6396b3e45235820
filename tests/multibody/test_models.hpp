#pragma once
// Test models built from the papers' tables, and finite-difference helpers shared by the suites.
//
// Link frames: origin at the joint to the parent, x-axis along the link towards its distal end.
// - Tamaddoni 2010 Table 1: shank, thigh, torso (0.2 / 0.2 / 0.5 kg, I 0.02 / 0.02 / 0.1,
//   l 0.1 m each, CoM 0.05 / 0.05 / 0.03 m from the proximal joint). Pinned at the ankle
//   (fixed base, ankle unactuated) or free (floating base on the shank).
// - Guo & MacNab Table I: trunk M1 8 kg I1 0.4 l1 0.6 r1 0.4, thigh M2 2 kg I2 0.02 l2 0.35
//   r2 0.6, shank M3 0.8 kg I3 0.01 l3 0.4 r3 0.6 (r measured here from the lower joint, an
//   assumption), foot front lf1 0.15 m, back lf2 0.05 m. The paper's foot is massless; here it
//   is the floating root with mass 0 and a tiny inertia 1e-4 kg m^2 (Model requires I > 0).
// - Garofalo & Ott Table II: two shanks, two thighs (5 kg, 0.01 kg m^2, 0.48 m) and a trunk
//   (60 kg, 1 kg m^2, 0.48 m), CoMs at mid-segment, point feet at the shank ends. Floating
//   base on the trunk (7 coordinates), or fixed base pinned at the stance foot (5, the paper's).

#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/multibody.hpp>

#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace mbtest {

using namespace slipstep::multibody;
using namespace slipstep::io;
inline constexpr double kPi = std::numbers::pi;

inline LinkSpec link(std::string name, int parent, Eigen::Vector2d joint, double mass, double inertia,
                     double com_x, bool actuated) {
  LinkSpec l;
  l.name = std::move(name);
  l.parent = parent;
  l.joint_position = joint;
  l.mass = mass;
  l.inertia = inertia;
  l.com = Eigen::Vector2d(com_x, 0.0);
  l.actuated = actuated;
  return l;
}

inline PointSpec point(std::string name, int link, double x, double y = 0.0) {
  return PointSpec{std::move(name), link, Eigen::Vector2d(x, y)};
}

inline ContactSpec pointContact(std::string name, int point) {
  ContactSpec c;
  c.name = std::move(name);
  c.type = ContactType::point;
  c.point = point;
  return c;
}

/// Tamaddoni 3-link: links shank(0), thigh(1), torso(2); points foot, knee, hip, head.
inline ModelSpec tamaddoniSpec(BaseType base) {
  ModelSpec s;
  s.name = "tamaddoni3";
  s.base = base;
  s.links.push_back(link("shank", -1, Eigen::Vector2d::Zero(), 0.2, 0.02, 0.05, false));
  s.links.push_back(link("thigh", 0, Eigen::Vector2d(0.1, 0.0), 0.2, 0.02, 0.05, true));
  s.links.push_back(link("torso", 1, Eigen::Vector2d(0.1, 0.0), 0.5, 0.1, 0.03, true));
  // Paper convention (assumed for the test): absolute angles from the upward vertical, clockwise.
  for (auto& l : s.links) {
    l.angle_zero = kPi / 2;
    l.angle_sign = -1.0;
  }
  s.points = {point("foot", 0, 0.0), point("knee", 0, 0.1), point("hip", 1, 0.1), point("head", 2, 0.1)};
  s.contacts = {pointContact("foot", 0)};
  return s;
}

/// Guo 4-link: foot(0, floating root), shank(1), thigh(2), trunk(3); flat foot contact and
/// toe/heel point contacts.
inline ModelSpec guoSpec() {
  ModelSpec s;
  s.name = "guo4";
  s.base = BaseType::floating;
  s.links.push_back(link("foot", -1, Eigen::Vector2d::Zero(), 0.0, 1e-4, 0.0, false));
  s.links.push_back(link("shank", 0, Eigen::Vector2d::Zero(), 0.8, 0.01, 0.6 * 0.4, true));
  s.links.push_back(link("thigh", 1, Eigen::Vector2d(0.4, 0.0), 2.0, 0.02, 0.6 * 0.35, true));
  s.links.push_back(link("trunk", 2, Eigen::Vector2d(0.35, 0.0), 8.0, 0.4, 0.4 * 0.6, true));
  s.points = {point("ankle", 0, 0.0), point("toe", 0, 0.15), point("heel", 0, -0.05), point("hip", 2, 0.35),
              point("head", 3, 0.6)};
  ContactSpec flat;
  flat.name = "sole";
  flat.type = ContactType::flat_foot;
  flat.point = 0;
  flat.front = 0.15;
  flat.back = 0.05;
  s.contacts = {flat, pointContact("toe", 1), pointContact("heel", 2)};
  return s;
}

/// Garofalo biped, floating base on the trunk: trunk(0, frame at the hip, x up the trunk),
/// thigh_l(1), shank_l(2), thigh_r(3), shank_r(4); points foot_l, foot_r, hip, head.
inline ModelSpec garofaloFloatingSpec() {
  ModelSpec s;
  s.name = "garofalo5";
  s.base = BaseType::floating;
  s.links.push_back(link("trunk", -1, Eigen::Vector2d::Zero(), 60.0, 1.0, 0.24, false));
  s.links.push_back(link("thigh_l", 0, Eigen::Vector2d::Zero(), 5.0, 0.01, 0.24, true));
  s.links.push_back(link("shank_l", 1, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24, true));
  s.links.push_back(link("thigh_r", 0, Eigen::Vector2d::Zero(), 5.0, 0.01, 0.24, true));
  s.links.push_back(link("shank_r", 3, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24, true));
  s.points = {point("foot_l", 2, 0.48), point("foot_r", 4, 0.48), point("hip", 0, 0.0), point("head", 0, 0.48)};
  s.contacts = {pointContact("foot_l", 0), pointContact("foot_r", 1)};
  return s;
}

/// Garofalo biped, fixed base pinned at the stance (left) foot, the paper's 5-DOF model:
/// shank_l(0, from foot to knee), thigh_l(1, knee to hip), trunk(2, hip up), thigh_r(3, hip
/// to knee), shank_r(4); all joints actuated (the paper's robot is fully actuated).
inline ModelSpec garofaloFixedSpec() {
  ModelSpec s;
  s.name = "garofalo5_fixed";
  s.base = BaseType::fixed;
  s.links.push_back(link("shank_l", -1, Eigen::Vector2d(0.3, 0.0), 5.0, 0.01, 0.24, true));
  s.links.push_back(link("thigh_l", 0, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24, true));
  s.links.push_back(link("trunk", 1, Eigen::Vector2d(0.48, 0.0), 60.0, 1.0, 0.24, true));
  s.links.push_back(link("thigh_r", 1, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24, true));
  s.links.push_back(link("shank_r", 3, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24, true));
  s.points = {point("foot_l", 0, 0.0), point("foot_r", 4, 0.48), point("hip", 1, 0.48)};
  s.contacts = {pointContact("foot_r", 1)};
  return s;
}

struct NamedModel {
  std::string name;
  Model model;
};

/// Every test model: the 3-link pinned and free, the 4-link, the biped free and pinned.
inline std::vector<NamedModel> allModels() {
  return {{"tamaddoni_fixed", Model(tamaddoniSpec(BaseType::fixed))},
          {"tamaddoni_floating", Model(tamaddoniSpec(BaseType::floating))},
          {"guo_floating", Model(guoSpec())},
          {"garofalo_floating", Model(garofaloFloatingSpec())},
          {"garofalo_fixed", Model(garofaloFixedSpec())}};
}

/// A random state: positions near 1 m height, angles anywhere, moderate rates.
inline void randomState(const Model& m, std::mt19937& rng, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  std::uniform_real_distribution<double> ang(-kPi, kPi), rate(-3.0, 3.0), pos(-0.5, 0.5);
  q.resize(m.nv());
  qd.resize(m.nv());
  for (int i = 0; i < m.nv(); ++i) {
    q[i] = ang(rng);
    qd[i] = rate(rng);
  }
  if (m.floatingBase()) {
    q[0] = pos(rng);
    q[1] = 1.0 + pos(rng);
  }
}

/// Central difference of a vector function along direction dir: (f(q + e dir) - f(q - e dir)) / 2e.
inline Eigen::VectorXd centralDiff(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                   const Eigen::VectorXd& q, const Eigen::VectorXd& dir, double e = 1e-5) {
  return (f(q + e * dir) - f(q - e * dir)) / (2.0 * e);
}

/// Link CoM positions and link angles stacked [c0x c0y ... phi0 phi1 ...] by forward kinematics only.
inline Eigen::VectorXd comsAndAngles(const Model& m, const Eigen::VectorXd& q) {
  Data d(m);
  forwardKinematics(m, d, q);
  const int n = m.numLinks();
  Eigen::VectorXd out(3 * n);
  for (int i = 0; i < n; ++i) {
    out.segment<2>(2 * i) = d.link_com_W[i];
    out[2 * n + i] = d.link_angle[i];
  }
  return out;
}

/// Kinetic energy from link velocities obtained by finite differences of forward kinematics:
/// T = sum 1/2 m |v_com|^2 + 1/2 I omega^2. Independent of the library's velocity code.
inline double kineticEnergyFd(const Model& m, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const Eigen::VectorXd v = centralDiff([&](const Eigen::VectorXd& x) { return comsAndAngles(m, x); }, q, qd, 1e-6);
  const int n = m.numLinks();
  double T = 0.0;
  for (int i = 0; i < n; ++i)
    T += 0.5 * m.link(i).mass * v.segment<2>(2 * i).squaredNorm() + 0.5 * m.link(i).inertia * v[2 * n + i] * v[2 * n + i];
  return T;
}

}  // namespace mbtest
