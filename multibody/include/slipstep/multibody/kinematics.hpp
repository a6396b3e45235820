#pragma once
/// \file
/// Kinematics of a planar Model: link frames, named points, their velocities and Jacobians,
/// centre of mass, angular momentum, energies, limits and the papers' absolute-angle maps.
/// Every function taking q runs forward kinematics itself (a few sin/cos), so calls are
/// independent; results also stay in Data. q, qd have size model.nv(); points are indices
/// into the model's points. Frames: W (see model.hpp).

#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/model.hpp"

#include <Eigen/Core>

namespace slipstep::multibody {

using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

/// Link angles, origins, CoMs and named points in W into data (link_angle, link_origin_W,
/// link_com_W, point_W).
void forwardKinematics(const Model& model, Data& data, const VectorRef& q);
/// As above plus velocities (link_omega, link_origin_vel_W, link_com_vel_W, point_vel_W).
void forwardKinematics(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd);

/// Position of a named point in W (m).
[[nodiscard]] Eigen::Vector2d pointPosition(const Model& model, Data& data, const VectorRef& q, int point);
/// Velocity of a named point in W (m/s).
[[nodiscard]] Eigen::Vector2d pointVelocity(const Model& model, Data& data, const VectorRef& q,
                                            const VectorRef& qd, int point);
/// Point Jacobian (2 x nv): velocity in W = J qd. \p J must be 2 x nv.
void pointJacobian(const Model& model, Data& data, const VectorRef& q, int point,
                   Eigen::Ref<Eigen::MatrixXd> J);
/// Jdot * qd of a named point (m/s^2): its acceleration in W is J qdd + Jdot qd.
[[nodiscard]] Eigen::Vector2d pointJdotQd(const Model& model, Data& data, const VectorRef& q,
                                          const VectorRef& qd, int point);
/// Angular Jacobian of a link (1 x nv, constant): link_omega = J qd. \p J must be 1 x nv.
void linkAngularJacobian(const Model& model, int link, Eigen::Ref<Eigen::MatrixXd> J);

/// Centre of mass of the whole robot in W (m).
[[nodiscard]] Eigen::Vector2d centerOfMass(const Model& model, Data& data, const VectorRef& q);
/// CoM velocity in W (m/s).
[[nodiscard]] Eigen::Vector2d centerOfMassVelocity(const Model& model, Data& data, const VectorRef& q,
                                                   const VectorRef& qd);
/// CoM Jacobian (2 x nv). \p J must be 2 x nv.
void centerOfMassJacobian(const Model& model, Data& data, const VectorRef& q, Eigen::Ref<Eigen::MatrixXd> J);
/// CoM Jdot * qd (m/s^2).
[[nodiscard]] Eigen::Vector2d centerOfMassJdotQd(const Model& model, Data& data, const VectorRef& q,
                                                 const VectorRef& qd);
/// Angular momentum of the robot about its CoM (kg m^2/s, CCW positive).
[[nodiscard]] double angularMomentumAboutCom(const Model& model, Data& data, const VectorRef& q,
                                             const VectorRef& qd);
/// The row A(q) (1 x nv) with angularMomentumAboutCom = A qd, from positions alone: a joint's
/// rate turns its link and every descendant about the joint, so A_j = sum over that subtree of
/// I_i + m_i (r_i - c) . (r_i - p_j); the base's translations carry none (kg m^2). One forward
/// kinematics pass, where the rate-by-rate evaluation takes one per column.
[[nodiscard]] Eigen::RowVectorXd angularMomentumMatrixAboutCom(const Model& model, Data& data, const VectorRef& q);
/// Kinetic energy (J), sum over links of 1/2 m |v_com|^2 + 1/2 I omega^2.
[[nodiscard]] double kineticEnergy(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd);
/// Potential energy (J) of gravity, zero at y = 0 of W.
[[nodiscard]] double potentialEnergy(const Model& model, Data& data, const VectorRef& q);

/// Link-frame angles phi_i in W (rad, CCW from +x), size numLinks.
[[nodiscard]] Eigen::VectorXd linkAngles(const Model& model, const VectorRef& q);
/// The papers' absolute link angles theta_i = angle_sign_i (phi_i - angle_zero_i), size numLinks.
[[nodiscard]] Eigen::VectorXd absoluteAngles(const Model& model, const VectorRef& q);
/// Absolute angular rates thetadot_i = angle_sign_i * omega_i, size numLinks.
[[nodiscard]] Eigen::VectorXd absoluteRates(const Model& model, const VectorRef& qd);
/// A (numLinks x nv) with theta = A q + b and thetadot = A qd (b from the offsets and zeros).
[[nodiscard]] Eigen::MatrixXd absoluteAngleMap(const Model& model);
/// Inverse of absoluteAngles: q from absolute angles (size numLinks) and, for a floating base,
/// the root-frame origin in W (ignored for a fixed base).
[[nodiscard]] Eigen::VectorXd configurationFromAbsolute(const Model& model, const VectorRef& theta,
                                                        const Eigen::Vector2d& root_origin_W = Eigen::Vector2d::Zero());
/// Inverse of absoluteRates: qd from absolute rates and, for a floating base, the root-origin
/// velocity in W.
[[nodiscard]] Eigen::VectorXd velocityFromAbsolute(const Model& model, const VectorRef& thetadot,
                                                   const Eigen::Vector2d& root_origin_vel_W = Eigen::Vector2d::Zero());

/// First link whose joint angle lies outside [q_min - tol, q_max + tol], or -1 (floating root skipped).
[[nodiscard]] int firstJointLimitViolation(const Model& model, const VectorRef& q, double tol = 0.0);
/// First actuated joint (index into actuatedDofs) whose torque u (size nu) is outside
/// [tau_min - tol, tau_max + tol], or -1.
[[nodiscard]] int firstTorqueLimitViolation(const Model& model, const VectorRef& u, double tol = 0.0);

}  // namespace slipstep::multibody
