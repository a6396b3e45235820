#pragma once
/// \file
/// Stance: SLIP synchronisation of a point-footed hopper by feedback linearisation of the CoM
/// polar coordinates about the foot (Tamaddoni eqs 13-25).
///
/// The master system is a SLIP stance expressed as a function of the time since touch-down,
/// (l, alpha)(tau) with its rates and accelerations; the slave is the robot, whose outputs
/// y = [l_com, alpha_com] are made to obey e'' + Kd e' + Kp e = 0 with e = y - y_ref (eq 24).
/// Two references:
/// - passive: the spring-mass of eq (10) (corrected: l alphadot^2 in the radial equation,
///   angle from the horizontal), integrated numerically from the robot's touch-down state,
///   with the rest length of eq (34): l_td while compressing, l_td + delta_l0 after
///   mid-stance (alpha >= pi/2). This is what the paper's reproduction uses.
/// - active: the Piovan-Byl closed form (ActiveStance) re-initialised from the actual
///   touch-down state, leaving at a chosen alpha_to. This is what plans are executed with.
/// Past its take-off time a reference continues as the free ballistic motion of the point
/// mass (passive: the spring may pull, so the robot's normal force crosses zero there).

#include <slipstep/dynamics/active_stance.hpp>
#include <slipstep/execution/control/output_tracking.hpp>

#include <Eigen/Core>

#include <optional>
#include <variant>
#include <vector>

namespace slipstep::execution {

/// Reference leg state at one instant (Piovan's angle convention, m, rad, s).
struct SlipReferenceState {
  double l = 0.0, ldot = 0.0, lddot = 0.0;
  double alpha = 0.0, alphadot = 0.0, alphaddot = 0.0;
  bool in_stance = true;  ///< false past the reference's take-off
};

/// Passive spring-mass stance (eq 10 corrected, eq 34 rest lengths) integrated once by
/// fixed-step RK4 and stored as a table (cubic Hermite in between). The mid-stance switch of
/// the rest length is located inside its step, so the table is smooth on each side of it.
class PassiveSlipReference {
 public:
  /// \p td the SLIP's touch-down polar state (the robot's CoM about its foot after impact);
  /// rest length l_td while alpha < pi/2, l_td + delta_l0 after; \p k_over_m in 1/s^2.
  /// Integrates until the spring is unloaded while extending (take-off) or \p t_max.
  PassiveSlipReference(double g, double k_over_m, const dynamics::PolarState& td, double delta_l0, double t_max = 2.0,
                       double dt = 2e-5);

  [[nodiscard]] SlipReferenceState at(double tau) const;  ///< tau: s since touch-down
  [[nodiscard]] double takeoffTime() const { return t_to_; }  ///< s since touch-down (inf: none found)
  [[nodiscard]] const dynamics::PolarState& takeoffState() const { return to_; }
  [[nodiscard]] double midstanceTime() const { return t_mid_; }
  [[nodiscard]] double restLength(bool after_midstance) const { return after_midstance ? l_rest_ + delta_ : l_rest_; }

 private:
  struct Sample {
    double t;
    double y[4];   // l, ldot, alpha, alphadot
    double yd[4];  // derivatives
  };
  void rhs(const double* y, bool after_mid, double* yd) const;
  double g_, k_, l_rest_, delta_;
  double t_mid_, t_to_;
  dynamics::PolarState to_;
  std::vector<Sample> samples_;
};

/// The active-SLIP closed form from a touch-down state, leaving at alpha_to.
class ActiveSlipReference {
 public:
  ActiveSlipReference(double g, const dynamics::ActiveStance& stance, double alpha_to);
  [[nodiscard]] SlipReferenceState at(double tau) const;
  [[nodiscard]] double takeoffTime() const { return t_to_; }
  [[nodiscard]] const dynamics::ActiveStance& stance() const { return stance_; }
  [[nodiscard]] double alphaTo() const { return alpha_to_; }

 private:
  double g_;
  dynamics::ActiveStance stance_;
  double alpha_to_, t_to_;
  dynamics::PolarState to_;
};

using StanceReference = std::variant<PassiveSlipReference, ActiveSlipReference>;
[[nodiscard]] SlipReferenceState referenceAt(const StanceReference& ref, double tau);
[[nodiscard]] double referenceTakeoffTime(const StanceReference& ref);

/// Ballistic motion of a point mass expressed in polar coordinates about a foot (s since the
/// given state): the reference past take-off.
[[nodiscard]] SlipReferenceState ballisticPolar(double g, const dynamics::PolarState& from, double tau);

/// Outputs and errors of the stance controller at one state (for reports and tests).
struct StanceOutputs {
  ComPolar y;                 ///< robot CoM about the foot
  SlipReferenceState ref;     ///< reference at this time
  Eigen::Vector2d e = Eigen::Vector2d::Zero();     ///< [l - l_ref, alpha - alpha_ref] (m, rad)
  Eigen::Vector2d edot = Eigen::Vector2d::Zero();  ///< rates
};

/// Feedback-linearising stance controller. A plain value: the foot, the touch-down time and
/// the reference are fixed when the stance starts; torques() is a pure function of (t, q, qd),
/// as the hybrid simulator's Controller requires.
class StanceController {
 public:
  /// \p foot_W the stance foot (fixed), \p t_td the touch-down time (s, simulation clock).
  /// \p idle_actuator (index in actuatedDofs order; -1: none) is given zero torque and the two
  /// outputs are linearised with the other two: the 4-link's ankle, so that its stance is the
  /// point-foot hopper's about the ankle and the centre of pressure stays under it (the foot is
  /// massless). The model must have two actuators besides it.
  StanceController(const multibody::Model& model, Eigen::Vector2d foot_W, double t_td, StanceReference reference,
                   PdGains gains = {}, double velocity_gain = 0.0, int idle_actuator = -1);


  /// Motor torques (size nu) at (t, q, qd) with the \p active contacts held (a pinned model:
  /// none). Returns false when the decoupling matrix is singular (eq 26) or the dynamics fail;
  /// u is then zero.
  bool torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, multibody::ContactSet active,
               Eigen::Ref<Eigen::VectorXd> u) const;
  [[nodiscard]] StanceOutputs outputs(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;

  [[nodiscard]] const StanceReference& reference() const { return ref_; }
  [[nodiscard]] double touchdownTime() const { return t_td_; }
  [[nodiscard]] double takeoffTime() const { return t_td_ + referenceTakeoffTime(ref_); }  ///< s, simulation clock
  [[nodiscard]] const Eigen::Vector2d& foot() const { return foot_; }
  [[nodiscard]] const PdGains& gains() const { return gains_; }

 private:
  const multibody::Model* model_;
  Eigen::Vector2d foot_;
  double t_td_;
  StanceReference ref_;
  PdGains gains_;
  double velocity_gain_;
  int idle_;
  mutable multibody::Data data_;  // workspace, not state: results never depend on it (one controller per thread)
};

}  // namespace slipstep::execution
