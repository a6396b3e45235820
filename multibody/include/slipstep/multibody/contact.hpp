#pragma once
/// \file
/// Contacts as holonomic constraints. A point contact fixes a named point (2 rows: x, y of W);
/// a flat foot fixes its sole reference point and the angle of its link (3 rows: x, y, angle).
/// The active set is chosen per call as indices into the model's contacts (single support:
/// one, double support: two). Constraint forces lambda are stacked per contact in call order:
/// (fx, fy) N in W, then for a flat foot the moment (N m, CCW) about the reference point.
/// Dynamics with contacts:  M qdd + h = tau + J^T lambda,  J qdd + Jdot qd = -gain J qd.

#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/dynamics.hpp"
#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/multibody/model.hpp"

#include <span>
#include <vector>

namespace slipstep::multibody {

/// Indices into Model contacts, each at most once.
using ContactSet = std::span<const int>;

/// Stacked constraint Jacobian of the active set into the top data.constraint_rows rows of
/// data.J, and Jdot qd into data.Jdot_qd when qd is given. Returns the number of rows, or -1
/// if more than Model::kMaxConstraintRows.
int contactJacobian(const Model& model, Data& data, const VectorRef& q, ContactSet active);
int contactJacobian(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd, ContactSet active);

/// Constrained forward dynamics (KKT by the Schur complement J M^-1 J^T, both by LDLT):
/// data.qdd, data.lambda and data.contact_forces (one per active contact, with the flat
/// foot's centre of pressure). \p tau generalised forces (nv). \p velocity_gain >= 0 (1/s)
/// adds Baumgarte damping of the constraint velocity drift (0: exact J qdd + Jdot qd = 0).
/// An empty active set is forwardDynamics.
DynamicsStatus constrainedForwardDynamics(const Model& model, Data& data, const VectorRef& q,
                                          const VectorRef& qd, const VectorRef& tau, ContactSet active,
                                          double velocity_gain = 0.0);

/// constrainedForwardDynamics for several generalised forces at one state: the columns of
/// \p taus (nv x k) give the columns of \p qdd. The kinematics, the mass matrix, the bias forces
/// and the KKT factorisation are computed once (they depend on q and qd only), and each column
/// then takes the same operations as constrainedForwardDynamics, so every column is bit for bit
/// what that would give for its tau. Why: a controller's affine map qdd = a + B u needs nu + 1
/// solves at one state (execution/control/output_tracking.hpp), which refactored the same
/// matrices nu + 1 times. data.qdd, lambda and contact_forces are the last column's.
DynamicsStatus constrainedForwardDynamicsMany(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                                              const Eigen::MatrixXd& taus, ContactSet active, double velocity_gain,
                                              Eigen::MatrixXd& qdd);

/// Result of an inelastic impact (Garofalo eqs 3-6).
struct ImpactResult {
  DynamicsStatus status = DynamicsStatus::ok;
  Eigen::VectorXd qd_plus;                    ///< nv, velocity after the impact (J qd_plus = 0)
  Eigen::VectorXd impulse;                    ///< stacked impulses (N s, and N m s for a flat foot's moment)
  std::vector<ContactForce> contact_impulses; ///< per active contact, same layout as ContactForce (N s)
  double energy_lost = 0.0;                   ///< J, >= 0: T(qd-) - T(qd+)
};

/// Inelastic impact of the active contacts:
/// qd+ = (I - M^-1 J^T (J M^-1 J^T)^-1 J) qd-, impulse = -(J M^-1 J^T)^-1 J qd-.
[[nodiscard]] ImpactResult impactMap(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd_minus,
                                     ContactSet active);

/// Checks of one contact force against the ground.
struct ContactCheck {
  double normal_force = 0.0;      ///< N, along the ground normal
  double tangential_force = 0.0;  ///< N, along the ground tangent (+x-ward for flat ground)
  bool unilateral = true;         ///< normal_force >= 0
  bool friction = true;           ///< |tangential| <= mu * normal
  bool zmp = true;                ///< flat foot: -back <= cop_offset <= front (true for a point contact)
  [[nodiscard]] bool ok() const { return unilateral && friction && zmp; }
};

/// Unilateral, friction-cone (mu >= 0) and ZMP checks of \p force; \p ground_normal_W unit.
[[nodiscard]] ContactCheck checkContact(const Model& model, const ContactForce& force, double mu,
                                        const Eigen::Vector2d& ground_normal_W = Eigen::Vector2d::UnitY());

/// Net centre of pressure of several contacts on a horizontal ground line (double support):
/// x = sum(cop_x f_y) / sum(f_y), y the mean reference height weighted the same way. NaN if sum f_y == 0.
[[nodiscard]] Eigen::Vector2d netCenterOfPressure(const std::vector<ContactForce>& forces);

}  // namespace slipstep::multibody
