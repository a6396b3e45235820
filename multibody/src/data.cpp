#include "slipstep/multibody/data.hpp"

namespace slipstep::multibody {

Data::Data(const Model& model)
    : link_angle(model.numLinks(), 0.0),
      link_origin_W(model.numLinks(), Eigen::Vector2d::Zero()),
      link_com_W(model.numLinks(), Eigen::Vector2d::Zero()),
      point_W(model.numPoints(), Eigen::Vector2d::Zero()),
      link_cos(model.numLinks(), 1.0),
      link_sin(model.numLinks(), 0.0),
      link_omega(model.numLinks(), 0.0),
      link_origin_vel_W(model.numLinks(), Eigen::Vector2d::Zero()),
      link_com_vel_W(model.numLinks(), Eigen::Vector2d::Zero()),
      point_vel_W(model.numPoints(), Eigen::Vector2d::Zero()),
      M(Eigen::MatrixXd::Zero(model.nv(), model.nv())),
      h(Eigen::VectorXd::Zero(model.nv())),
      g(Eigen::VectorXd::Zero(model.nv())),
      C(Eigen::MatrixXd::Zero(model.nv(), model.nv())),
      tau(Eigen::VectorXd::Zero(model.nv())),
      qdd(Eigen::VectorXd::Zero(model.nv())),
      J(Eigen::MatrixXd::Zero(Model::kMaxConstraintRows, model.nv())),
      M_ldlt(model.nv()),
      schur_ldlt(Model::kMaxConstraintRows),
      MinvJt(Eigen::MatrixXd::Zero(model.nv(), Model::kMaxConstraintRows)),
      rhs_v(Eigen::VectorXd::Zero(model.nv())),
      jac_tmp(Eigen::MatrixXd::Zero(2, model.nv())),
      jac_dot_tmp(Eigen::MatrixXd::Zero(2, model.nv())),
      spatial_v(model.numLinks(), Eigen::Vector3d::Zero()),
      spatial_a(model.numLinks(), Eigen::Vector3d::Zero()),
      spatial_f(model.numLinks(), Eigen::Vector3d::Zero()),
      composite(model.numLinks(), Eigen::Vector4d::Zero()) {
  contact_forces.reserve(model.numContacts());
  // Prime the LDLT workspaces at their working sizes so later compute() calls reuse them.
  M_ldlt.compute(Eigen::MatrixXd::Identity(model.nv(), model.nv()));
}

}  // namespace slipstep::multibody
