#pragma once
/// \file
/// The lower-level controllers of Garofalo, Ott and Albu-Schaeffer (section IV.B) on the pinned
/// biped of biped_model.hpp: the swing-foot virtual constraint (eqs 12-13), the trunk task,
/// feedback linearisation (eqs 18-21), the multi-priority law (eqs 22-26) with singularity
/// avoidance (24-25), and in double support the same laws on the reduced model (eq 11) with the
/// torques redistributed by eq (27).
///
/// The upper level is bipedal_slip's bipedal_slip.hpp, evaluated at the robot's measured CoM
/// state with a virtual spring from the CoM to each foot in contact: legSpringForce,
/// virtualGravityTerm (eq 16), bipedalSlipAcceleration (eq 17).
///
/// Swing-foot constraint. beta is the angle of the line from the stance foot to the CoM,
/// measured from the upward vertical, positive with the CoM ahead of the foot:
/// beta = atan2(x_G - x_S, y_G - y_S) (0 at the VLO). Pi(beta) (eq 12) is a clamped cubic spline
/// in beta, fixed at the start of each single support: it starts at the swing foot's current
/// offset from the CoM with the slope that makes xi' = 0 there, passes (when the step starts
/// behind beta_mid) through a mid-swing knot at beta_mid with the foot `swing_clearance` above
/// the ground under the CoM (offset (0, clearance - y_G at the start)), and ends at beta_end
/// with zero slope at the SLIP's touch-down offset l0 (cos alpha, -sin alpha); beyond beta_end
/// it is constant. So the foot reaches the angle of attack before the touch-down, which then
/// happens when the CoM has descended to l0 sin(alpha), as in the SLIP. (The paper's spline
/// "with two virtual instants" [17] is not printed; this is the same idea with explicit knots.)
///
/// Virtual springs. In single support the stance spring always acts (the bare law of eq 1); in
/// double support a leg's spring acts only while compressed (|x_G - x_F| < l0): a foot that lands
/// beyond l0 (a swing-foot error) or a rear leg at its rest length (the take-off) contributes no
/// force and no elastic energy, as in the SLIP.
///
/// Multi-priority details. Eq (23)'s gravity projections are the operational-space ones,
/// g_task = Lambda J M^-1 g with Lambda = (J M^-1 J^T)^-1, for the stacked (xi, theta_T) task;
/// (J_G^T)^{+M} = Lambda_G J_G M^-1 (eq 26). Singularity avoidance (24-25) uses the closed form
/// m_kin = l_thigh l_shank |sin q_knee| of a 2-link leg; its damping is blended in over
/// [m0/2, m0] so that the torque is continuous where it switches on. In double support the
/// same laws act on the reduced model (J_G Gamma, J_theta Gamma, M_a), the singularity torques
/// enter as Gamma^T tau_SA.
///
/// Frames: the pinned model's (origin at the stance foot); CoM and feet positions passed to the
/// SLIP functions are in the world. Units SI.

#include <slipstep/multibody/data.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/execution/robots/garofalo5_model.hpp>

#include <Eigen/Core>

#include <optional>
#include <string_view>
#include <vector>

namespace slipstep::execution::garofalo5 {

enum class ControllerKind { feedback_linearisation, multi_priority };
[[nodiscard]] std::string_view toString(ControllerKind k);
/// "feedback_linearisation" | "multi_priority"; nullopt for anything else.
[[nodiscard]] std::optional<ControllerKind> controllerKindFromString(std::string_view s);

/// Gains of the lower-level controllers (the paper prints none; these are the defaults used).
struct ControlGains {
  // Feedback linearisation (eq 21): error dynamics e'' + kd e' + kp e = 0.
  double fl_kp_swing = 400.0;  ///< 1/s^2
  double fl_kd_swing = 40.0;   ///< 1/s
  double fl_kp_trunk = 400.0;  ///< 1/s^2
  double fl_kd_trunk = 40.0;   ///< 1/s
  // Multi-priority (eq 23): task-space PD forces.
  double mp_kp_swing = 8000.0;  ///< N/m
  double mp_kd_swing = 300.0;   ///< N s/m
  double mp_kp_trunk = 3000.0;  ///< N m/rad
  double mp_kd_trunk = 300.0;   ///< N m s/rad
  // Singularity avoidance (eqs 24-25), on each leg's manipulability l_thigh l_shank |sin knee|.
  double sa_m0 = 0.04;    ///< m^2, threshold (0.04 ~ knee bent 10 deg for 0.48 m segments)
  double sa_kp = 5000.0;  ///< N m / m^2 per (m^2/rad)
  double sa_kd = 0.0;     ///< N m s / m^4 (damping; 200 and more made the MP walk fail in our runs)
  // Eq (27): weights of the torque norm, [ankle, stance knee, trunk, swing hip, swing knee].
  double ankle_weight = 100.0;  ///< W entry of the ankle (the others are 1)
  /// Eq (27)'s tau_d. The null space of Gamma^T is the range of J_c^T: torques there change only
  /// how the ground force is shared between the feet. true: tau_d = J_c^T (lambda_0 - f_front)
  /// makes the front foot's ground force equal its virtual spring force (the SLIP's split; the
  /// rear foot carries the rest); false: tau_d = 0, the plain W-weighted minimum-norm torques
  /// (these pull on the front foot right after touch-down with the default W).
  bool ds_spring_split = true;
  // Swing-foot spline (eq 12).
  double swing_beta_mid = 0.0;    ///< rad
  double swing_beta_end = 0.12;   ///< rad, the touch-down offset is reached here
  double swing_clearance = 0.08;  ///< m, foot height at beta_mid
};

/// Clamped cubic spline Pi(beta) in R^2 (eq 12), knots increasing in beta.
class SwingSpline {
 public:
  SwingSpline() = default;
  /// Knots (beta_k, p_k), slopes dPi/dbeta at the first and last knot; interior slopes from C2
  /// continuity. Needs >= 2 knots with strictly increasing beta (asserted).
  SwingSpline(std::vector<double> beta, std::vector<Eigen::Vector2d> p, const Eigen::Vector2d& slope_start,
              const Eigen::Vector2d& slope_end);
  /// Pi, dPi/dbeta, d2Pi/dbeta2. Before the first knot: linear extension; after the last: constant.
  void evaluate(double beta, Eigen::Vector2d& p, Eigen::Vector2d& dp, Eigen::Vector2d& ddp) const;
  [[nodiscard]] const std::vector<double>& knots() const { return beta_; }

 private:
  std::vector<double> beta_;
  std::vector<Eigen::Vector2d> p_, m_;
};

/// Discrete state of the controllers (changes only at touch-down and take-off).
struct Phase {
  int stance = kLeft;          ///< pinned leg
  bool double_support = false;      ///< the other foot held at other_foot_W
  Eigen::Vector2d stance_foot_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d other_foot_W = Eigen::Vector2d::Zero();
  SwingSpline swing;           ///< single support only
};

/// Task quantities at a state of the pinned model (frame of the pinned model unless _W).
struct Tasks {
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), com_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_W = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 5> J_com = Eigen::Matrix<double, 2, 5>::Zero();
  Eigen::Vector2d Jdot_qd_com = Eigen::Vector2d::Zero();
  double beta = 0.0, beta_rate = 0.0;
  Eigen::Vector2d xi = Eigen::Vector2d::Zero(), xi_rate = Eigen::Vector2d::Zero();  ///< eq (13), SS only
  Eigen::Matrix<double, 2, 5> J_xi = Eigen::Matrix<double, 2, 5>::Zero();
  Eigen::Vector2d Jdot_qd_xi = Eigen::Vector2d::Zero();
  double trunk = 0.0, trunk_rate = 0.0;  ///< theta_T (rad, 0 upright, CCW), rate
  Eigen::Matrix<double, 1, 5> J_trunk = Eigen::Matrix<double, 1, 5>::Zero();
  Eigen::Vector2d swing_foot = Eigen::Vector2d::Zero();  ///< pinned frame
};
[[nodiscard]] Tasks computeTasks(const multibody::Model& pinned, multibody::Data& data, const Phase& phase, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& qd);

/// Controller output at one state.
struct ControlOutput {
  bool ok = false;  ///< false: singular task Jacobian / reduced model, or non-finite torque
  Eigen::Matrix<double, 5, 1> tau = Eigen::Matrix<double, 5, 1>::Zero();  ///< pinned coordinates
  Eigen::Vector2d com_acceleration_slip = Eigen::Vector2d::Zero();  ///< eq (17) at the robot's CoM state
  Eigen::Vector2d spring_left = Eigen::Vector2d::Zero(), spring_right = Eigen::Vector2d::Zero();
  double slip_energy = 0.0;  ///< SLIP energy at the robot's CoM state (what eq 15 regulates)
  Eigen::Vector3d tau_a = Eigen::Vector3d::Zero();  ///< double support: the reduced torques (eq 11)
  Eigen::Matrix<double, 5, 1> tau_null = Eigen::Matrix<double, 5, 1>::Zero();  ///< MP, SS: (I - J_G^T (J_G^T)^+M) tau_PD
  Tasks tasks;
};

/// Torques of controller \p kind (SLIP parameters \p slip, energy gain k_E, target energy_desired).
[[nodiscard]] ControlOutput computeControl(const Model& biped, multibody::Data& data, ControllerKind kind,
                                           const bipedal_slip::BipedalSlipParams& slip, const ControlGains& gains,
                                           double k_E, double energy_desired, const Phase& phase,
                                           const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

/// The swing spline for a single support starting at (q, qd) (see the file comment).
[[nodiscard]] SwingSpline makeSwingSpline(const multibody::Model& pinned, multibody::Data& data, const bipedal_slip::BipedalSlipParams& slip,
                                          const ControlGains& gains, const Eigen::VectorXd& q,
                                          const Eigen::VectorXd& qd);

}  // namespace slipstep::execution::garofalo5
