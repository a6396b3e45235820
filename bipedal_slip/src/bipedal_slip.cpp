#include <slipstep/bipedal_slip/bipedal_slip.hpp>

namespace slipstep::bipedal_slip {

Eigen::Vector2d legSpringForce(const BipedalSlipParams& p, const Eigen::Vector2d& x_com,
                               const Eigen::Vector2d& x_foot) {
  const Eigen::Vector2d d = x_com - x_foot;
  const double l = d.norm();
  if (l <= 0.0) return Eigen::Vector2d::Zero();
  return p.k * (p.l0 - l) / l * d;
}

double legSpringEnergy(const BipedalSlipParams& p, const Eigen::Vector2d& x_com, const Eigen::Vector2d& x_foot) {
  const double dl = p.l0 - (x_com - x_foot).norm();
  return 0.5 * p.k * dl * dl;
}

double bipedalSlipEnergy(const BipedalSlipParams& p, const Eigen::Vector2d& x_com, const Eigen::Vector2d& v_com,
                         const Eigen::Vector2d* foot_left, const Eigen::Vector2d* foot_right) {
  double e = 0.5 * p.mass * v_com.squaredNorm() + p.mass * p.gravity * x_com.y();
  if (foot_left != nullptr) e += legSpringEnergy(p, x_com, *foot_left);
  if (foot_right != nullptr) e += legSpringEnergy(p, x_com, *foot_right);
  return e;
}

Eigen::Vector2d virtualGravityTerm(const BipedalSlipParams& p, const Eigen::Vector2d& v_com, double k_E,
                                   double energy_desired, double energy) {
  const double v2 = v_com.squaredNorm();
  if (v2 < 1e-18) return Eigen::Vector2d::Zero();
  return (k_E * (energy_desired - energy) / (p.mass * v2)) * v_com;
}

Eigen::Vector2d bipedalSlipAcceleration(const BipedalSlipParams& p, const Eigen::Vector2d& x_com,
                                        const Eigen::Vector2d& v_com, const Eigen::Vector2d* foot_left,
                                        const Eigen::Vector2d* foot_right, double k_E, double energy_desired) {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  if (foot_left != nullptr) f += legSpringForce(p, x_com, *foot_left);
  if (foot_right != nullptr) f += legSpringForce(p, x_com, *foot_right);
  const double e = bipedalSlipEnergy(p, x_com, v_com, foot_left, foot_right);
  return f / p.mass + Eigen::Vector2d(0.0, -p.gravity) + virtualGravityTerm(p, v_com, k_E, energy_desired, e);
}

}  // namespace slipstep::bipedal_slip
