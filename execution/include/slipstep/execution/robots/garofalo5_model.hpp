#pragma once
/// \file
/// The 5-DOF planar biped of Garofalo, Ott and Albu-Schaeffer (section II.B, Table II) as the
/// paper models it: a fixed-base chain pinned at the stance foot with an actuated stance ankle
/// (eq 2), the inelastic touch-down impact (eqs 3-6) and the double-support reduced dynamics
/// (eqs 7-11, the matrix Gamma).
///
/// Why pinned models and not the floating base of data/models/garofalo5.json. The paper's robot
/// is fully actuated in single support: five joint torques (stance ankle, stance knee, trunk,
/// swing hip, swing knee) for five tasks (CoM 2, swing foot 2, trunk 1). A point foot on a
/// floating base transmits no ankle torque, so the floating model cannot represent it. From the
/// same numbers (read from the floating Model: masses, inertias, CoMs, segment lengths) two
/// fixed-base Models are built, one per stance leg, pinned at the origin; the simulation keeps
/// the stance foot's world position beside it and switches models at the rear leg's take-off
/// (the end of double support). The switch is exact: the configurations share the absolute link
/// angles (same `angle_zero`/`angle_sign` convention as the floating file: trunk CCW from the
/// upward vertical, leg segments CCW from the downward vertical) and the rear foot is at rest.
///
/// Pinned model, link order and coordinates (stance leg s, other leg o):
///   links  [shank_s (root, frame at the foot, x to the knee), thigh_s (frame at the knee, x to
///          the hip), trunk (frame at the hip, x up the trunk), thigh_o, shank_o (as in the
///          floating file: frame at the hip / knee, x down to knee / foot)]
///   q      [q0 stance ankle = absolute shank angle theta_shank_s, q1 = theta_thigh_s -
///          theta_shank_s, q2 = theta_trunk - theta_thigh_s, q3 = theta_thigh_o - theta_trunk
///          (swing hip, as in the floating file), q4 = theta_shank_o - theta_thigh_o (swing knee)]
///   points hip, head, knee_s, knee_o, foot_o (the swing foot), trunk_com, foot_s (the pin)
///   contact 0: the swing foot (point)
/// Torques are generalised forces of these coordinates. The floating file's joint torques
/// (hip on the thigh against the trunk, knee on the shank against the thigh) relate to them as
/// knee_s = -tau1, hip_s = -tau2, hip_o = tau3, knee_o = tau4, and tau0 is the ground's moment
/// on the stance shank (CCW). The tests check the pinned dynamics against the floating Model
/// with point contacts (constrained forward dynamics and impact map of multibody).
/// Frames: the pinned model's W has its origin at the stance foot; world = pinned + foot.

#include <slipstep/multibody/data.hpp>
#include <slipstep/multibody/model.hpp>

#include <Eigen/Core>

#include <array>

namespace slipstep::execution::garofalo5 {

/// Leg index: 0 left, 1 right.
inline constexpr int kLeft = 0;
inline constexpr int kRight = 1;

/// The two pinned models and the maps between them and the floating model.
class Model {
 public:
  /// Reads the segment numbers from \p floating (links trunk, thigh_l, shank_l, thigh_r, shank_r,
  /// points head, foot_l, foot_r, knee_l; data/models/garofalo5.json). Throws
  /// std::invalid_argument("model: ...") when a link or point is missing or the model is not a
  /// floating base.
  explicit Model(const multibody::Model& floating);

  /// The fixed-base model pinned at the foot of leg \p stance (0 left, 1 right).
  [[nodiscard]] const multibody::Model& pinned(int stance) const { return pinned_[stance]; }
  [[nodiscard]] const multibody::Model& floating() const { return floating_; }
  [[nodiscard]] double totalMass() const { return floating_.totalMass(); }
  [[nodiscard]] double gravity() const { return floating_.gravity(); }
  [[nodiscard]] double thighLength() const { return l_thigh_; }
  [[nodiscard]] double shankLength() const { return l_shank_; }

  // Point indices of the pinned models (the same in both).
  static constexpr int kHip = 0, kHead = 1, kKneeStance = 2, kKneeSwing = 3, kFootSwing = 4, kTrunkCom = 5,
                       kFootStance = 6;
  // Coordinate indices of the pinned models.
  static constexpr int kAnkle = 0, kKneeS = 1, kTrunk = 2, kHipO = 3, kKneeO = 4;

  /// Absolute link angles in the floating file's order [trunk, thigh_l, shank_l, thigh_r,
  /// shank_r] (rad) of a pinned configuration.
  [[nodiscard]] Eigen::Matrix<double, 5, 1> absoluteAngles(int stance, const Eigen::VectorXd& q) const;
  /// Absolute rates in the same order (rad/s).
  [[nodiscard]] Eigen::Matrix<double, 5, 1> absoluteRates(int stance, const Eigen::VectorXd& qd) const;
  /// Pinned configuration (size 5) from absolute angles in the floating order.
  [[nodiscard]] Eigen::VectorXd pinnedFromAbsolute(int stance, const Eigen::Matrix<double, 5, 1>& theta) const;
  [[nodiscard]] Eigen::VectorXd pinnedRatesFromAbsolute(int stance, const Eigen::Matrix<double, 5, 1>& thetadot) const;

  /// The same physical state on the floating model (size 7) given the stance foot's world
  /// position (the foot is at rest).
  void toFloating(int stance, const Eigen::Vector2d& stance_foot_W, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                  Eigen::VectorXd& qf, Eigen::VectorXd& qdf) const;

  /// Joint torques of the floating file's convention from pinned generalised forces:
  /// [ankle_l, ankle_r, hip_l, knee_l, hip_r, knee_r] (N m; the swing ankle is 0).
  [[nodiscard]] Eigen::Matrix<double, 6, 1> canonicalTorques(int stance, const Eigen::VectorXd& tau) const;

 private:
  multibody::Model floating_;
  std::array<multibody::Model, 2> pinned_;
  double l_thigh_ = 0.0, l_shank_ = 0.0;
};

/// Double-support reduced dynamics (eqs 7-11) of a pinned model with the other foot held:
/// qd = Gamma qd_a with qd_a = qd(0..2) (stance ankle, stance knee, trunk), the swing-leg rates
/// from J_c qd = 0 (eq 9 solved for the held leg). Then qdd = Gamma qdd_a + gammadot, with
/// gammadot = Gammadot qd_a, and
///   M_a qdd_a + n_a = tau_a,  M_a = Gamma^T M Gamma,  n_a = Gamma^T (h + M gammadot)
/// (n_a = C_a qd_a + g_a of eq 11), tau_a = Gamma^T tau.
struct ReducedDynamics {
  bool ok = false;                 ///< false when the held leg's 2x2 Jacobian is singular
  Eigen::Matrix<double, 5, 3> Gamma = Eigen::Matrix<double, 5, 3>::Zero();
  Eigen::Matrix<double, 5, 1> gammadot = Eigen::Matrix<double, 5, 1>::Zero();  ///< Gammadot qd_a
  Eigen::Matrix<double, 3, 3> Ma = Eigen::Matrix<double, 3, 3>::Zero();
  Eigen::Vector3d na = Eigen::Vector3d::Zero();    ///< C_a qd_a + g_a
  Eigen::Vector3d ga = Eigen::Vector3d::Zero();    ///< g_a = Gamma^T g
  Eigen::Matrix<double, 2, 5> Jc = Eigen::Matrix<double, 2, 5>::Zero();  ///< held-foot Jacobian
  Eigen::Vector2d Jcdot_qd = Eigen::Vector2d::Zero();
};
[[nodiscard]] ReducedDynamics reducedDynamics(const multibody::Model& pinned, multibody::Data& data, const Eigen::VectorXd& q,
                                              const Eigen::VectorXd& qd);

/// Accelerations of the reduced model (eq 11) under full torques tau (size 5): qdd (size 5).
[[nodiscard]] Eigen::VectorXd reducedForwardDynamics(const ReducedDynamics& rd, const Eigen::VectorXd& tau);

/// Touch-down impact of the swing foot on the pinned model (eq 5): lambda = -(Jc M^-1 Jc^T)^-1
/// Jc qd-, qd+ = (I - M^-1 Jc^T (Jc M^-1 Jc^T)^-1 Jc) qd-, and eq (6)'s energy loss
/// -Delta E = 1/2 qd-^T Jc^T (Jc M^-1 Jc^T)^-1 Jc qd- (J, >= 0).
struct ImpactMap {
  Eigen::VectorXd qd_plus;
  Eigen::Vector2d impulse = Eigen::Vector2d::Zero();  ///< N s on the robot at the swing foot, world axes
  double energy_lost = 0.0;                           ///< eq (6), J
};
[[nodiscard]] ImpactMap swingImpact(const multibody::Model& pinned, multibody::Data& data, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& qd_minus);

/// Weighted pseudo-inverse redistribution of eq (27): tau = (Gamma^T)^{+W} tau_a +
/// (I - (Gamma^T)^{+W} Gamma^T) tau_d with (Gamma^T)^{+W} = W^-1 Gamma (Gamma^T W^-1 Gamma)^-1,
/// W = diag(w) > 0 (size 5). Gamma^T tau = tau_a holds exactly.
[[nodiscard]] Eigen::Matrix<double, 5, 1> redistributeTorques(const Eigen::Matrix<double, 5, 3>& Gamma,
                                                               const Eigen::Vector3d& tau_a,
                                                               const Eigen::Matrix<double, 5, 1>& w,
                                                               const Eigen::Matrix<double, 5, 1>& tau_d);

}  // namespace slipstep::execution::garofalo5
