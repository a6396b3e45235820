#pragma once
/// \file
/// Joint-space dynamics  M(q) qdd + h(q, qd) = tau,  h = C(q, qd) qd + g(q).
/// tau is the generalised force (size nv): for motor torques u (size nu), tau = B u with
/// B = model.actuationMatrix() (the base coordinates receive no motor force).
/// Results are written into Data and returned by reference (valid until the next call).

#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/multibody/model.hpp"

#include <string_view>

namespace slipstep::multibody {

/// Outcome of a dynamics solve; a failure is a status, not an exception.
enum class DynamicsStatus {
  ok,
  singular_mass_matrix,   ///< M not positive definite (massless subtree)
  singular_constraints,   ///< J M^-1 J^T singular: redundant or degenerate active constraints
  too_many_constraints,   ///< more than Model::kMaxConstraintRows active rows
};
[[nodiscard]] std::string_view toString(DynamicsStatus s);

/// Mass matrix M(q) (nv x nv, symmetric positive definite) by the composite-rigid-body
/// algorithm, into data.M.
const Eigen::MatrixXd& crba(const Model& model, Data& data, const VectorRef& q);
/// Bias forces h = C(q, qd) qd + g(q) (N m / N) by recursive Newton-Euler, into data.h.
const Eigen::VectorXd& nonLinearEffects(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd);
/// Gravity forces g(q) = dV/dq, into data.g.
const Eigen::VectorXd& gravityForces(const Model& model, Data& data, const VectorRef& q);
/// Inverse dynamics tau = M qdd + h by recursive Newton-Euler, into data.tau.
const Eigen::VectorXd& rnea(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                            const VectorRef& qdd);
/// A Coriolis matrix with C qd = h - g and Mdot - 2C skew-symmetric, into data.C
/// (C = sum over links of m J_com^T Jdot_com).
const Eigen::MatrixXd& coriolisMatrix(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd);
/// Unconstrained forward dynamics qdd = M^-1 (tau - h), into data.qdd (flight).
DynamicsStatus forwardDynamics(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                               const VectorRef& tau);

}  // namespace slipstep::multibody
