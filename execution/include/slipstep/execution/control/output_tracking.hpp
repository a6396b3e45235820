#pragma once
/// \file
/// Output feedback linearisation on a planar multibody Model: the building block of the stance
/// (CoM polar coordinates about the foot, Tamaddoni eqs 13-25) and flight (absolute joint
/// angles, eq 28-31) controllers.
///
/// Why through the general dynamics rather than the paper's eq (2): that equation is garbled
/// (see papers/NOTES.md). Here the accelerations come from multibody's CRBA/RNEA and, with
/// active contacts, from the KKT solve, so the same code serves a pinned-stance model (fixed
/// base at the foot, no active contact), a floating base with the foot contact active and a
/// floating base in flight. Because qdd is affine in the motor torques u,
///   qdd = a(q, qd) + Bq(q) u,
/// a is one constrained forward-dynamics solve at u = 0 and each column of Bq one more at a
/// unit torque. An output y(q) with ydd = Jy qdd + drift is then linearised by solving the
/// nu x nu system (Jy Bq) u = ydd_des - Jy a - drift (eq 25's decoupling matrix g B).
/// Frames: W (multibody/model.hpp). Units SI.

#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/data.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/model.hpp>
#include <slipstep/dynamics/active_stance.hpp>

#include <Eigen/Core>

namespace slipstep::execution {

/// qdd = a + Bq u at one state (nv, nv x nu).
struct AffineAcceleration {
  multibody::DynamicsStatus status = multibody::DynamicsStatus::ok;
  Eigen::VectorXd a;   ///< nv, accelerations at zero torque
  Eigen::MatrixXd Bq;  ///< nv x nu, acceleration per unit motor torque (order of actuatedDofs)
};

/// The affine map from motor torques to accelerations with the \p active contacts held
/// (constrainedForwardDynamics with velocity_gain; empty active set: free dynamics).
[[nodiscard]] AffineAcceleration affineAcceleration(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& qd, multibody::ContactSet active,
                                                    double velocity_gain = 0.0);

/// Polar coordinates of the robot's CoM about a fixed foot point, Piovan's convention: the leg
/// angle alpha is measured clockwise from the negative horizontal, CoM = foot + l(-cos alpha,
/// sin alpha). (Tamaddoni's eta = l and gamma = alpha - pi/2, measured from the vertical.)
struct ComPolar {
  double l = 0.0, alpha = 0.0;         ///< m, rad
  double ldot = 0.0, alphadot = 0.0;   ///< m/s, rad/s
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;  ///< 2 x nv: [ldot, alphadot] = J qd
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();  ///< [lddot, alphaddot] = J qdd + drift
  Eigen::Vector2d com_W = Eigen::Vector2d::Zero(), com_vel_W = Eigen::Vector2d::Zero();
};

/// CoM polar state about \p foot_W (the foot is assumed not to move: stance).
[[nodiscard]] ComPolar comPolar(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const Eigen::Vector2d& foot_W);

/// Polar state of a point mass at \p com_W with velocity \p com_vel_W about \p foot_W
/// (Piovan's convention), as a PolarState of the closed form.
[[nodiscard]] dynamics::PolarState polarAbout(const Eigen::Vector2d& foot_W, const Eigen::Vector2d& com_W,
                                    const Eigen::Vector2d& com_vel_W);

/// Solves (Jy Bq) u = ydd_des - Jy a - drift for u (size nu). Returns false (u untouched) when
/// the decoupling matrix is singular (eq 26) or sizes disagree (Jy must have nu rows).
[[nodiscard]] bool linearisingTorques(const AffineAcceleration& acc, const Eigen::MatrixXd& Jy,
                                      const Eigen::VectorXd& drift, const Eigen::VectorXd& ydd_des,
                                      Eigen::Ref<Eigen::VectorXd> u);

/// PD gains of an output: ydd_des = ydd_ref + kd (yd_ref - yd) + kp (y_ref - y), so that the
/// error e = y - y_ref obeys e'' + kd e' + kp e = 0 (eq 24).
struct PdGains {
  double kp = 8.0;  ///< 1/s^2 (Tamaddoni eq 35)
  double kd = 6.0;  ///< 1/s
};

}  // namespace slipstep::execution
