#include "slipstep/execution/control/output_tracking.hpp"

#include <slipstep/multibody/kinematics.hpp>

#include <Eigen/LU>

#include <cassert>
#include <cmath>

namespace slipstep::execution {

AffineAcceleration affineAcceleration(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& qd, multibody::ContactSet active, double velocity_gain) {
  const int nv = model.nv(), nu = model.nu();
  AffineAcceleration out;
  out.a.resize(nv);
  out.Bq.resize(nv, nu);
  // The constrained solve is linear in tau: one solve per unit torque gives Bq's columns, all
  // at one factorisation of the state's dynamics (the same numbers as one call per torque).
  Eigen::MatrixXd taus = Eigen::MatrixXd::Zero(nv, nu + 1);
  taus.rightCols(nu) = model.actuationMatrix();
  Eigen::MatrixXd qdd;
  out.status = constrainedForwardDynamicsMany(model, data, q, qd, taus, active, velocity_gain, qdd);
  if (out.status != multibody::DynamicsStatus::ok) return out;
  out.a = qdd.col(0);
  for (int j = 0; j < nu; ++j) out.Bq.col(j) = qdd.col(j + 1) - out.a;
  return out;
}

ComPolar comPolar(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                  const Eigen::Vector2d& foot_W) {
  ComPolar s;
  const int nv = model.nv();
  Eigen::MatrixXd Jc(2, nv);
  centerOfMassJacobian(model, data, q, Jc);
  s.com_W = centerOfMass(model, data, q);
  s.com_vel_W = Jc * qd;
  const Eigen::Vector2d cdd0 = centerOfMassJdotQd(model, data, q, qd);
  const Eigen::Vector2d p = s.com_W - foot_W, pd = s.com_vel_W;
  const double l2 = p.squaredNorm();
  s.l = std::sqrt(l2);
  s.alpha = std::atan2(p.y(), -p.x());
  s.ldot = p.dot(pd) / s.l;
  s.alphadot = (pd.x() * p.y() - pd.y() * p.x()) / l2;
  s.J.resize(2, nv);
  s.J.row(0) = (p.x() * Jc.row(0) + p.y() * Jc.row(1)) / s.l;
  s.J.row(1) = (p.y() * Jc.row(0) - p.x() * Jc.row(1)) / l2;
  // lddot = (p.pdd + |pd|^2 - ldot^2)/l, alphaddot = (pdd_x p_y - pdd_y p_x)/l^2 - 2 ldot alphadot / l,
  // with pdd = Jc qdd + cdd0: the parts without qdd are the drift.
  s.drift.x() = (p.dot(cdd0) + pd.squaredNorm() - s.ldot * s.ldot) / s.l;
  s.drift.y() = (cdd0.x() * p.y() - cdd0.y() * p.x()) / l2 - 2.0 * s.ldot * s.alphadot / s.l;
  return s;
}

dynamics::PolarState polarAbout(const Eigen::Vector2d& foot_W, const Eigen::Vector2d& com_W, const Eigen::Vector2d& com_vel_W) {
  const Eigen::Vector2d p = com_W - foot_W, pd = com_vel_W;
  dynamics::PolarState s;
  s.l = p.norm();
  s.alpha = std::atan2(p.y(), -p.x());
  s.ldot = p.dot(pd) / s.l;
  s.alphadot = (pd.x() * p.y() - pd.y() * p.x()) / p.squaredNorm();
  return s;
}

bool linearisingTorques(const AffineAcceleration& acc, const Eigen::MatrixXd& Jy, const Eigen::VectorXd& drift,
                        const Eigen::VectorXd& ydd_des, Eigen::Ref<Eigen::VectorXd> u) {
  if (acc.status != multibody::DynamicsStatus::ok || Jy.rows() != acc.Bq.cols() || Jy.cols() != acc.Bq.rows() ||
      u.size() != acc.Bq.cols())
    return false;
  const Eigen::MatrixXd G = Jy * acc.Bq;  // decoupling matrix, g_kappa B of eq (25)
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
  // Relative threshold: G's scale is 1/(kg m^2) for angles, 1/(kg m) for lengths.
  if (lu.rank() < G.rows() || std::abs(lu.determinant()) < 1e-12 * std::pow(G.norm(), static_cast<double>(G.rows())))
    return false;
  const Eigen::VectorXd sol = lu.solve(ydd_des - Jy * acc.a - drift);
  if (!sol.allFinite()) return false;
  u = sol;
  return true;
}

}  // namespace slipstep::execution
