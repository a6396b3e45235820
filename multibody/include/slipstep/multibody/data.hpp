#pragma once
/// \file
/// Workspace of the multibody algorithms: every buffer sized once from a Model, so that the
/// algorithms allocate nothing per call. One Data per thread (or per simulation); the
/// algorithms write their results into it and return references to them.

#include "slipstep/multibody/model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <limits>

#include <vector>

namespace slipstep::multibody {

/// Force (and moment) the ground exerts on the robot at one active contact.
struct ContactForce {
  int contact = -1;                                    ///< index in Model contacts
  Eigen::Vector2d force_W = Eigen::Vector2d::Zero();   ///< N, in W, acting on the robot
  double moment = 0.0;    ///< N m about reference_W, CCW (flat foot; 0 for a point contact)
  Eigen::Vector2d reference_W = Eigen::Vector2d::Zero();  ///< contact point / sole reference point in W (m)
  Eigen::Vector2d sole_direction_W = Eigen::Vector2d::UnitX();  ///< unit toe-ward sole direction (flat foot)
  Eigen::Vector2d normal_W = Eigen::Vector2d::UnitY();  ///< unit sole normal (flat foot); +y for a point contact
  /// Flat foot: centre of pressure (= ZMP of this foot) as the signed distance from the
  /// reference point along sole_direction_W (m), moment / (force . normal); NaN when the
  /// normal force is zero. 0 for a point contact.
  double cop_offset = 0.0;
  Eigen::Vector2d cop_W = Eigen::Vector2d::Zero();     ///< centre of pressure in W (m)
  /// A plant whose contact is several points (MuJoCo's): |the points' friction forces, summed|
  /// over the sum of their normal forces, each taken in its own contact frame (a sole's end on a
  /// riser's corner pushes along a normal at 45 deg, which the summed force read in the sole's
  /// frame calls friction use 1). NaN: not given (the summed force's ratio in the sole's frame).
  double friction_use = std::numeric_limits<double>::quiet_NaN();
};

/// Fixed-capacity storage for the stacked constraint quantities (no heap).
using ConstraintVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Model::kMaxConstraintRows, 1>;
using ConstraintMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0,
                                       Model::kMaxConstraintRows, Model::kMaxConstraintRows>;

struct Data {
  explicit Data(const Model& model);

  // --- forward kinematics (forwardKinematics) ---
  std::vector<double> link_angle;             ///< phi_i, link-frame angle in W (rad)
  std::vector<Eigen::Vector2d> link_origin_W;  ///< link-frame origin (its joint) in W (m)
  std::vector<Eigen::Vector2d> link_com_W;     ///< link CoM in W (m)
  std::vector<Eigen::Vector2d> point_W;        ///< named points in W (m)
  std::vector<double> link_cos;                ///< cos(link_angle)
  std::vector<double> link_sin;                ///< sin(link_angle)
  // --- velocities (forwardKinematics with qd) ---
  std::vector<double> link_omega;               ///< link angular velocity (rad/s)
  std::vector<Eigen::Vector2d> link_origin_vel_W;  ///< m/s
  std::vector<Eigen::Vector2d> link_com_vel_W;     ///< m/s
  std::vector<Eigen::Vector2d> point_vel_W;        ///< m/s

  // --- dynamics ---
  Eigen::MatrixXd M;      ///< nv x nv mass matrix (crba), full symmetric
  Eigen::VectorXd h;      ///< nv bias forces C qd + g (nonLinearEffects)
  Eigen::VectorXd g;      ///< nv gravity forces dV/dq (gravityForces)
  Eigen::MatrixXd C;      ///< nv x nv Coriolis matrix (coriolisMatrix)
  Eigen::VectorXd tau;    ///< nv inverse-dynamics result (rnea)
  Eigen::VectorXd qdd;    ///< nv accelerations (forwardDynamics, constrainedForwardDynamics)

  // --- constraints (contactJacobian, constrainedForwardDynamics, impactMap) ---
  int constraint_rows = 0;   ///< rows of the active set last evaluated
  Eigen::MatrixXd J;         ///< kMaxConstraintRows x nv; top constraint_rows rows valid
  ConstraintVector Jdot_qd;  ///< constraint_rows: Jdot * qd
  ConstraintVector lambda;   ///< constraint_rows: contact force / impulse, stacked per contact
  std::vector<ContactForce> contact_forces;  ///< one per active contact, in call order

  // --- scratch (internal; contents unspecified between calls) ---
  Eigen::LDLT<Eigen::MatrixXd> M_ldlt;
  Eigen::LDLT<ConstraintMatrix> schur_ldlt;
  Eigen::MatrixXd MinvJt;   ///< nv x kMaxConstraintRows
  ConstraintMatrix schur;   ///< J M^-1 J^T
  ConstraintVector rhs_c;
  Eigen::VectorXd rhs_v;
  Eigen::MatrixXd jac_tmp;  ///< 2 x nv
  Eigen::MatrixXd jac_dot_tmp;  ///< 2 x nv
  std::vector<Eigen::Vector3d> spatial_v;   ///< per link (omega, vx, vy) at the root origin
  std::vector<Eigen::Vector3d> spatial_a;
  std::vector<Eigen::Vector3d> spatial_f;
  std::vector<Eigen::Vector4d> composite;   ///< per link (m, m cx, m cy, J about the root origin)
};

}  // namespace slipstep::multibody
