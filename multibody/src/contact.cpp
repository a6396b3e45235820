#include "slipstep/multibody/contact.hpp"

#include "internal.hpp"

#include <cassert>
#include <cmath>
#include <limits>

namespace slipstep::multibody {

using detail::perp;

namespace {

int countRows(const Model& model, ContactSet active) {
  int m = 0;
  for (const int c : active) {
    assert(c >= 0 && c < model.numContacts());
    m += model.contactDim(c);
  }
  return m;
}

// Stacks J (and Jdot qd when with_velocity) from the kinematics already in data.
void stackConstraints(const Model& model, Data& data, ContactSet active, bool with_velocity) {
  int r = 0;
  for (const int c : active) {
    const ContactSpec& s = model.contact(c);
    const int link = model.point(s.point).link;
    const Eigen::Vector2d& p = data.point_W[s.point];
    detail::worldPointJacobian(model, data, link, p, data.J.middleRows(r, 2));
    if (with_velocity) data.Jdot_qd.segment<2>(r) = detail::worldPointJdotQd(model, data, link, p);
    r += 2;
    if (s.type == ContactType::flat_foot) {
      data.J.row(r).setZero();
      for (int j = link; j >= 0; j = model.parent(j)) data.J(r, model.jointDof(j)) = 1.0;
      if (with_velocity) data.Jdot_qd[r] = 0.0;  // the angle row's Jacobian is constant
      ++r;
    }
  }
}

// Per-contact forces (or impulses) from the stacked vector \p lambda.
template <class Vec>
void fillContactForces(const Model& model, const Data& data, ContactSet active, const Vec& lambda,
                       std::vector<ContactForce>& out) {
  out.clear();
  int r = 0;
  for (const int c : active) {
    const ContactSpec& s = model.contact(c);
    ContactForce f;
    f.contact = c;
    f.force_W = lambda.template segment<2>(r);
    f.reference_W = data.point_W[s.point];
    f.cop_W = f.reference_W;
    r += 2;
    if (s.type == ContactType::flat_foot) {
      f.moment = lambda[r];
      ++r;
      const double a = data.link_angle[model.point(s.point).link] + s.sole_angle;
      f.sole_direction_W = Eigen::Vector2d(std::cos(a), std::sin(a));
      f.normal_W = perp(f.sole_direction_W);
      const double fn = f.force_W.dot(f.normal_W);
      f.cop_offset = fn != 0.0 ? f.moment / fn : std::numeric_limits<double>::quiet_NaN();
      f.cop_W = f.reference_W + f.cop_offset * f.sole_direction_W;
    }
    out.push_back(f);
  }
}

// Factor M and J M^-1 J^T (top m rows of data.J): fills data.MinvJt, data.schur, data.schur_ldlt.
DynamicsStatus factorKkt(Data& data, int m) {
  if (!detail::factorMassMatrix(data)) return DynamicsStatus::singular_mass_matrix;
  auto MinvJt = data.MinvJt.leftCols(m);
  MinvJt = data.J.topRows(m).transpose();
  data.M_ldlt.solveInPlace(MinvJt);
  data.schur.resize(m, m);
  data.schur.noalias() = data.J.topRows(m) * MinvJt;
  data.schur_ldlt.compute(data.schur);
  const double scale = data.schur.diagonal().cwiseAbs().maxCoeff();
  if (data.schur_ldlt.info() != Eigen::Success || !data.schur_ldlt.isPositive() ||
      !(data.schur_ldlt.vectorD().minCoeff() > 1e-12 * scale))
    return DynamicsStatus::singular_constraints;
  return DynamicsStatus::ok;
}

}  // namespace

int contactJacobian(const Model& model, Data& data, const VectorRef& q, ContactSet active) {
  const int m = countRows(model, active);
  if (m > Model::kMaxConstraintRows) return -1;
  forwardKinematics(model, data, q);
  data.constraint_rows = m;
  stackConstraints(model, data, active, false);
  return m;
}

int contactJacobian(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd, ContactSet active) {
  const int m = countRows(model, active);
  if (m > Model::kMaxConstraintRows) return -1;
  forwardKinematics(model, data, q, qd);
  data.constraint_rows = m;
  data.Jdot_qd.resize(m);
  stackConstraints(model, data, active, true);
  return m;
}

namespace {

// The state's part of the constrained dynamics: kinematics, M, h, the constraints and the KKT
// factorisation (m = 0: M's only).
DynamicsStatus prepareConstrained(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd, ContactSet active,
                                  int m) {
  forwardKinematics(model, data, q, qd);
  detail::crbaFromKinematics(model, data);
  detail::rneaImpl(model, data, qd.data(), nullptr, 1.0, data.h);
  data.constraint_rows = m;
  data.Jdot_qd.resize(m);
  data.lambda.resize(m);
  data.contact_forces.clear();
  if (m == 0) return detail::factorMassMatrix(data) ? DynamicsStatus::ok : DynamicsStatus::singular_mass_matrix;
  stackConstraints(model, data, active, true);
  return factorKkt(data, m);
}

// One generalised force's accelerations (and multipliers) on the prepared state.
template <class Tau>
void solveConstrained(const Model& model, Data& data, const VectorRef& qd, const Tau& tau, ContactSet active, int m,
                      double velocity_gain) {
  if (m == 0) {
    data.qdd = tau - data.h;
    data.M_ldlt.solveInPlace(data.qdd);
    return;
  }
  data.contact_forces.clear();
  data.qdd = tau - data.h;
  data.M_ldlt.solveInPlace(data.qdd);  // unconstrained acceleration
  auto J = data.J.topRows(m);
  data.rhs_c.resize(m);
  data.rhs_c.noalias() = J * data.qdd;
  data.rhs_c = -data.rhs_c - data.Jdot_qd;
  if (velocity_gain > 0.0) data.rhs_c.noalias() -= velocity_gain * (J * qd);
  data.lambda = data.rhs_c;
  data.schur_ldlt.solveInPlace(data.lambda);
  data.qdd.noalias() += data.MinvJt.leftCols(m) * data.lambda;
  fillContactForces(model, data, active, data.lambda, data.contact_forces);
}

}  // namespace

DynamicsStatus constrainedForwardDynamics(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                                          const VectorRef& tau, ContactSet active, double velocity_gain) {
  assert(tau.size() == model.nv() && qd.size() == model.nv());
  assert(velocity_gain >= 0.0);
  const int m = countRows(model, active);
  if (m > Model::kMaxConstraintRows) return DynamicsStatus::too_many_constraints;
  if (const DynamicsStatus st = prepareConstrained(model, data, q, qd, active, m); st != DynamicsStatus::ok) return st;
  solveConstrained(model, data, qd, tau, active, m, velocity_gain);
  return DynamicsStatus::ok;
}

DynamicsStatus constrainedForwardDynamicsMany(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                                              const Eigen::MatrixXd& taus, ContactSet active, double velocity_gain,
                                              Eigen::MatrixXd& qdd) {
  assert(taus.rows() == model.nv() && qd.size() == model.nv());
  assert(velocity_gain >= 0.0);
  const int m = countRows(model, active);
  if (m > Model::kMaxConstraintRows) return DynamicsStatus::too_many_constraints;
  if (const DynamicsStatus st = prepareConstrained(model, data, q, qd, active, m); st != DynamicsStatus::ok) return st;
  qdd.resize(model.nv(), taus.cols());
  for (Eigen::Index j = 0; j < taus.cols(); ++j) {
    solveConstrained(model, data, qd, taus.col(j), active, m, velocity_gain);
    qdd.col(j) = data.qdd;
  }
  return DynamicsStatus::ok;
}

ImpactResult impactMap(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd_minus,
                       ContactSet active) {
  assert(qd_minus.size() == model.nv());
  ImpactResult res;
  res.qd_plus = qd_minus;
  const int m = countRows(model, active);
  if (m > Model::kMaxConstraintRows) {
    res.status = DynamicsStatus::too_many_constraints;
    return res;
  }
  forwardKinematics(model, data, q, qd_minus);
  detail::crbaFromKinematics(model, data);
  data.constraint_rows = m;
  data.lambda.resize(m);
  if (m == 0) return res;
  stackConstraints(model, data, active, false);
  res.status = factorKkt(data, m);
  if (res.status != DynamicsStatus::ok) return res;
  data.lambda.noalias() = data.J.topRows(m) * qd_minus;
  data.lambda = -data.lambda;
  data.schur_ldlt.solveInPlace(data.lambda);
  res.impulse = data.lambda;
  res.qd_plus.noalias() += data.MinvJt.leftCols(m) * data.lambda;
  fillContactForces(model, data, active, data.lambda, res.contact_impulses);
  const double t_minus = 0.5 * qd_minus.dot(data.M * qd_minus);
  const double t_plus = 0.5 * res.qd_plus.dot(data.M * res.qd_plus);
  res.energy_lost = t_minus - t_plus;
  return res;
}

ContactCheck checkContact(const Model& model, const ContactForce& force, double mu, const Eigen::Vector2d& ground_normal_W) {
  assert(mu >= 0.0);
  assert(force.contact >= 0 && force.contact < model.numContacts());
  ContactCheck chk;
  const Eigen::Vector2d t(ground_normal_W.y(), -ground_normal_W.x());
  chk.normal_force = force.force_W.dot(ground_normal_W);
  chk.tangential_force = force.force_W.dot(t);
  chk.unilateral = chk.normal_force >= 0.0;
  chk.friction = std::abs(chk.tangential_force) <= mu * chk.normal_force;
  const ContactSpec& s = model.contact(force.contact);
  if (s.type == ContactType::flat_foot) chk.zmp = force.cop_offset >= -s.back && force.cop_offset <= s.front;
  return chk;
}

Eigen::Vector2d netCenterOfPressure(const std::vector<ContactForce>& forces) {
  double fy = 0.0;
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();
  for (const ContactForce& f : forces) {
    fy += f.force_W.y();
    acc += f.force_W.y() * f.cop_W;
  }
  if (fy == 0.0) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return acc / fy;
}

}  // namespace slipstep::multibody
