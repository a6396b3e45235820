#pragma once
// Helpers shared by the multibody sources (not installed).

#include <Eigen/Core>

#include <cmath>

namespace slipstep::multibody::detail {

/// z x v for the planar cross product with the unit normal: (-v_y, v_x).
inline Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }
/// Planar cross product a x b (scalar).
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
/// R(phi) v.
inline Eigen::Vector2d rotate(double c, double s, const Eigen::Vector2d& v) {
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace slipstep::multibody::detail

#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/model.hpp"

namespace slipstep::multibody::detail {
// All three read the forward kinematics (and velocities, for the last two) already in data.
void worldPointJacobian(const Model& model, const Data& data, int link, const Eigen::Vector2d& p_W,
                        Eigen::Ref<Eigen::MatrixXd> J);
void worldPointJacobianDot(const Model& model, const Data& data, int link, const Eigen::Vector2d& v_W,
                           Eigen::Ref<Eigen::MatrixXd> Jdot);
Eigen::Vector2d worldPointJdotQd(const Model& model, const Data& data, int link, const Eigen::Vector2d& p_W);
}  // namespace slipstep::multibody::detail

namespace slipstep::multibody::detail {
/// LDLT of data.M into data.M_ldlt; false unless positive definite.
bool factorMassMatrix(Data& data);
}  // namespace slipstep::multibody::detail

namespace slipstep::multibody::detail {
/// Mass matrix into data.M from the forward kinematics already in data.
void crbaFromKinematics(const Model& model, Data& data);
/// out = M qdd + C qd + gravity_scale g from the forward kinematics in data; null qd / qdd mean zero.
void rneaImpl(const Model& model, Data& data, const double* qd, const double* qdd, double gravity_scale,
              Eigen::VectorXd& out);
}  // namespace slipstep::multibody::detail
