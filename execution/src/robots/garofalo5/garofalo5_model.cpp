#include <slipstep/execution/robots/garofalo5_model.hpp>

#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace slipstep::execution::garofalo5 {
namespace {

constexpr double kPi = std::numbers::pi;

int needLink(const multibody::Model& m, const char* name) {
  const int i = m.linkIndex(name);
  if (i < 0) throw std::invalid_argument(std::string("model: the biped needs a link named '") + name + "'");
  return i;
}
int needPoint(const multibody::Model& m, const char* name) {
  const int i = m.pointIndex(name);
  if (i < 0) throw std::invalid_argument(std::string("model: the biped needs a point named '") + name + "'");
  return i;
}

// Pinned link order [shank_s, thigh_s, trunk, thigh_o, shank_o] -> floating order
// [trunk, thigh_l, shank_l, thigh_r, shank_r]: floating index of pinned link k.
constexpr std::array<std::array<int, 5>, 2> kToFloatingOrder{{{2, 1, 0, 3, 4}, {4, 3, 0, 1, 2}}};

}  // namespace

// Model has no default constructor: the two slots start as copies and are replaced below.
Model::Model(const multibody::Model& floating) : floating_(floating), pinned_{floating, floating} {
  if (!floating.floatingBase()) throw std::invalid_argument("model: the biped model must have a floating base");
  const int trunk = needLink(floating, "trunk");
  const std::array<int, 2> thigh{needLink(floating, "thigh_l"), needLink(floating, "thigh_r")};
  const std::array<int, 2> shank{needLink(floating, "shank_l"), needLink(floating, "shank_r")};
  const int head = needPoint(floating, "head");
  const std::array<int, 2> foot{needPoint(floating, "foot_l"), needPoint(floating, "foot_r")};
  if (floating.point(head).link != trunk || floating.point(foot[0]).link != shank[0] ||
      floating.point(foot[1]).link != shank[1])
    throw std::invalid_argument("model: head must be on the trunk and foot_l/foot_r on the shanks");
  l_thigh_ = floating.link(shank[0]).joint_position.x();
  l_shank_ = floating.point(foot[0]).position.x();
  const double l_trunk = floating.point(head).position.x();
  if (!(l_thigh_ > 0.0) || !(l_shank_ > 0.0))
    throw std::invalid_argument("model: thigh and shank lengths must be > 0 (knee joint and foot along the link x axis)");

  for (int s = 0; s < 2; ++s) {
    const int o = 1 - s;
    const multibody::LinkSpec& sh = floating.link(shank[s]);
    const multibody::LinkSpec& th = floating.link(thigh[s]);
    multibody::ModelSpec spec;
    spec.name = floating.name() + (s == 0 ? "_pinned_left" : "_pinned_right");
    spec.base = multibody::BaseType::fixed;
    spec.gravity = floating.gravity();
    // Stance shank reversed: frame at the foot, x towards the knee.
    multibody::LinkSpec l0;
    l0.name = sh.name;
    l0.parent = -1;
    l0.joint_position = Eigen::Vector2d::Zero();
    l0.joint_angle_offset = kPi / 2.0;
    l0.mass = sh.mass;
    l0.inertia = sh.inertia;
    l0.com = Eigen::Vector2d(l_shank_ - sh.com.x(), -sh.com.y());
    l0.actuated = true;
    l0.angle_zero = kPi / 2.0;
    l0.angle_sign = 1.0;
    multibody::LinkSpec l1;
    l1.name = th.name;
    l1.parent = 0;
    l1.joint_position = Eigen::Vector2d(l_shank_, 0.0);
    l1.mass = th.mass;
    l1.inertia = th.inertia;
    l1.com = Eigen::Vector2d(l_thigh_ - th.com.x(), -th.com.y());
    l1.actuated = true;
    l1.angle_zero = kPi / 2.0;
    l1.angle_sign = 1.0;
    multibody::LinkSpec l2 = floating.link(trunk);
    l2.parent = 1;
    l2.joint_position = Eigen::Vector2d(l_thigh_, 0.0);
    l2.joint_angle_offset = 0.0;
    l2.actuated = true;
    l2.q_min = -std::numeric_limits<double>::infinity();
    l2.q_max = std::numeric_limits<double>::infinity();
    multibody::LinkSpec l3 = floating.link(thigh[o]);
    l3.parent = 2;
    multibody::LinkSpec l4 = floating.link(shank[o]);
    l4.parent = 3;
    spec.links = {l0, l1, l2, l3, l4};
    spec.points = {
        {"hip", 2, Eigen::Vector2d::Zero()},
        {"head", 2, Eigen::Vector2d(l_trunk, 0.0)},
        {"knee_stance", 1, Eigen::Vector2d::Zero()},
        {"knee_swing", 4, Eigen::Vector2d::Zero()},
        {"foot_swing", 4, Eigen::Vector2d(l_shank_, 0.0)},
        {"trunk_com", 2, floating.link(trunk).com},
        {"foot_stance", 0, Eigen::Vector2d::Zero()},
    };
    multibody::ContactSpec c;
    c.name = "foot_swing";
    c.type = multibody::ContactType::point;
    c.point = kFootSwing;
    spec.contacts = {c};
    pinned_[s] = multibody::Model(std::move(spec));
  }
}

Eigen::Matrix<double, 5, 1> Model::absoluteAngles(int stance, const Eigen::VectorXd& q) const {
  const Eigen::VectorXd th = multibody::absoluteAngles(pinned_[stance], q);
  Eigen::Matrix<double, 5, 1> out;
  for (int k = 0; k < 5; ++k) out[kToFloatingOrder[stance][k]] = th[k];
  return out;
}

Eigen::Matrix<double, 5, 1> Model::absoluteRates(int stance, const Eigen::VectorXd& qd) const {
  const Eigen::VectorXd th = multibody::absoluteRates(pinned_[stance], qd);
  Eigen::Matrix<double, 5, 1> out;
  for (int k = 0; k < 5; ++k) out[kToFloatingOrder[stance][k]] = th[k];
  return out;
}

Eigen::VectorXd Model::pinnedFromAbsolute(int stance, const Eigen::Matrix<double, 5, 1>& theta) const {
  Eigen::VectorXd th(5);
  for (int k = 0; k < 5; ++k) th[k] = theta[kToFloatingOrder[stance][k]];
  return configurationFromAbsolute(pinned_[stance], th);
}

Eigen::VectorXd Model::pinnedRatesFromAbsolute(int stance, const Eigen::Matrix<double, 5, 1>& thetadot) const {
  Eigen::VectorXd th(5);
  for (int k = 0; k < 5; ++k) th[k] = thetadot[kToFloatingOrder[stance][k]];
  return velocityFromAbsolute(pinned_[stance], th);
}

void Model::toFloating(int stance, const Eigen::Vector2d& stance_foot_W, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& qd, Eigen::VectorXd& qf, Eigen::VectorXd& qdf) const {
  multibody::Data d(pinned_[stance]);
  const Eigen::Vector2d hip = pointPosition(pinned_[stance], d, q, kHip) + stance_foot_W;
  const Eigen::Vector2d hip_v = pointVelocity(pinned_[stance], d, q, qd, kHip);
  // Floating link order is [trunk, thigh_l, shank_l, thigh_r, shank_r] by construction of the
  // file; map by name to be safe.
  const Eigen::Matrix<double, 5, 1> th = absoluteAngles(stance, q);
  const Eigen::Matrix<double, 5, 1> thd = absoluteRates(stance, qd);
  const std::array<const char*, 5> names{"trunk", "thigh_l", "shank_l", "thigh_r", "shank_r"};
  Eigen::VectorXd a(floating_.numLinks()), ad(floating_.numLinks());
  for (int k = 0; k < 5; ++k) {
    a[floating_.linkIndex(names[k])] = th[k];
    ad[floating_.linkIndex(names[k])] = thd[k];
  }
  qf = configurationFromAbsolute(floating_, a, hip);
  qdf = velocityFromAbsolute(floating_, ad, hip_v);
}

Eigen::Matrix<double, 6, 1> Model::canonicalTorques(int stance, const Eigen::VectorXd& tau) const {
  Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero();
  const int o = 1 - stance;
  c[stance] = tau[kAnkle];
  c[2 + 2 * stance] = -tau[kTrunk];      // stance hip
  c[3 + 2 * stance] = -tau[kKneeS];      // stance knee
  c[2 + 2 * o] = tau[kHipO];
  c[3 + 2 * o] = tau[kKneeO];
  return c;
}

ReducedDynamics reducedDynamics(const multibody::Model& pinned, multibody::Data& data, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd) {
  ReducedDynamics rd;
  Eigen::MatrixXd J(2, 5);
  pointJacobian(pinned, data, q, Model::kFootSwing, J);
  rd.Jc = J;
  rd.Jcdot_qd = pointJdotQd(pinned, data, q, qd, Model::kFootSwing);
  const Eigen::Matrix2d Jb = rd.Jc.rightCols<2>();
  const double scale = rd.Jc.norm();
  if (!(std::abs(Jb.determinant()) > 1e-10 * scale * scale)) return rd;
  const Eigen::Matrix2d Jb_inv = Jb.inverse();
  rd.Gamma.topRows<3>().setIdentity();
  rd.Gamma.bottomRows<2>() = -Jb_inv * rd.Jc.leftCols<3>();
  rd.gammadot.setZero();
  rd.gammadot.tail<2>() = -Jb_inv * rd.Jcdot_qd;
  const Eigen::MatrixXd& M = crba(pinned, data, q);
  const Eigen::VectorXd h = nonLinearEffects(pinned, data, q, qd);
  const Eigen::VectorXd g = gravityForces(pinned, data, q);
  rd.Ma = rd.Gamma.transpose() * M * rd.Gamma;
  rd.na = rd.Gamma.transpose() * (h + M * rd.gammadot);
  rd.ga = rd.Gamma.transpose() * g;
  rd.ok = true;
  return rd;
}

Eigen::VectorXd reducedForwardDynamics(const ReducedDynamics& rd, const Eigen::VectorXd& tau) {
  const Eigen::Vector3d qdd_a = rd.Ma.ldlt().solve(rd.Gamma.transpose() * tau - rd.na);
  return rd.Gamma * qdd_a + rd.gammadot;
}

ImpactMap swingImpact(const multibody::Model& pinned, multibody::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd_minus) {
  ImpactMap r;
  const Eigen::MatrixXd M = crba(pinned, data, q);
  Eigen::MatrixXd Jc(2, 5);
  pointJacobian(pinned, data, q, Model::kFootSwing, Jc);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(M);
  const Eigen::MatrixXd MinvJt = ldlt.solve(Jc.transpose());
  const Eigen::Matrix2d A = Jc * MinvJt;
  const Eigen::Vector2d v = Jc * qd_minus;  // velocity of the impact point before the impact
  const Eigen::Vector2d Ainv_v = A.ldlt().solve(v);
  r.impulse = -Ainv_v;                                       // eq (5), lambda
  r.qd_plus = qd_minus + MinvJt * r.impulse;                 // eq (5), qd+
  r.energy_lost = 0.5 * v.dot(Ainv_v);                       // eq (6), -Delta E
  return r;
}

Eigen::Matrix<double, 5, 1> redistributeTorques(const Eigen::Matrix<double, 5, 3>& Gamma, const Eigen::Vector3d& tau_a,
                                                 const Eigen::Matrix<double, 5, 1>& w,
                                                 const Eigen::Matrix<double, 5, 1>& tau_d) {
  const Eigen::Matrix<double, 5, 1> winv = w.cwiseInverse();
  const Eigen::Matrix<double, 5, 3> WiG = winv.asDiagonal() * Gamma;
  const Eigen::Matrix3d S = Gamma.transpose() * WiG;
  const Eigen::Matrix<double, 5, 3> P = WiG * S.inverse();  // (Gamma^T)^{+W}
  return P * tau_a + (Eigen::Matrix<double, 5, 5>::Identity() - P * Gamma.transpose()) * tau_d;
}

}  // namespace slipstep::execution::garofalo5
