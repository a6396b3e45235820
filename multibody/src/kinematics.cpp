#include "slipstep/multibody/kinematics.hpp"

#include "internal.hpp"

#include <cassert>
#include <cmath>

namespace slipstep::multibody {

using detail::cross;
using detail::perp;
using detail::rotate;

void forwardKinematics(const Model& model, Data& data, const VectorRef& q) {
  assert(q.size() == model.nv());
  const int n = model.numLinks();
  const bool floating = model.floatingBase();
  for (int i = 0; i < n; ++i) {
    const LinkSpec& l = model.link(i);
    if (i == 0) {
      data.link_angle[0] = q[model.jointDof(0)] + l.joint_angle_offset;
      data.link_origin_W[0] = floating ? Eigen::Vector2d(q[0], q[1]) : l.joint_position;
    } else {
      const int p = l.parent;
      data.link_angle[i] = data.link_angle[p] + l.joint_angle_offset + q[model.jointDof(i)];
      data.link_origin_W[i] = data.link_origin_W[p] + rotate(data.link_cos[p], data.link_sin[p], l.joint_position);
    }
    const double a = data.link_angle[i];
    data.link_cos[i] = std::cos(a);
    data.link_sin[i] = std::sin(a);
    data.link_com_W[i] = data.link_origin_W[i] + rotate(data.link_cos[i], data.link_sin[i], l.com);
  }
  for (int k = 0; k < model.numPoints(); ++k) {
    const PointSpec& p = model.point(k);
    data.point_W[k] = data.link_origin_W[p.link] + rotate(data.link_cos[p.link], data.link_sin[p.link], p.position);
  }
}

void forwardKinematics(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  assert(qd.size() == model.nv());
  forwardKinematics(model, data, q);
  const int n = model.numLinks();
  for (int i = 0; i < n; ++i) {
    const double rate = qd[model.jointDof(i)];
    if (i == 0) {
      data.link_omega[0] = rate;
      data.link_origin_vel_W[0] = model.floatingBase() ? Eigen::Vector2d(qd[0], qd[1]) : Eigen::Vector2d::Zero();
    } else {
      const int p = model.parent(i);
      data.link_omega[i] = data.link_omega[p] + rate;
      data.link_origin_vel_W[i] =
          data.link_origin_vel_W[p] + data.link_omega[p] * perp(data.link_origin_W[i] - data.link_origin_W[p]);
    }
    data.link_com_vel_W[i] =
        data.link_origin_vel_W[i] + data.link_omega[i] * perp(data.link_com_W[i] - data.link_origin_W[i]);
  }
  for (int k = 0; k < model.numPoints(); ++k) {
    const int l = model.point(k).link;
    data.point_vel_W[k] = data.link_origin_vel_W[l] + data.link_omega[l] * perp(data.point_W[k] - data.link_origin_W[l]);
  }
}

namespace detail {

// Jacobian (2 x nv) of a point at p_W rigidly attached to link `link`, from data's FK.
void worldPointJacobian(const Model& model, const Data& data, int link, const Eigen::Vector2d& p_W,
                        Eigen::Ref<Eigen::MatrixXd> J) {
  J.setZero();
  if (model.floatingBase()) {
    J(0, 0) = 1.0;
    J(1, 1) = 1.0;
  }
  for (int j = link; j >= 0; j = model.parent(j)) {
    const Eigen::Vector2d c = perp(p_W - data.link_origin_W[j]);
    J(0, model.jointDof(j)) = c.x();
    J(1, model.jointDof(j)) = c.y();
  }
}

// Time derivative of worldPointJacobian, needs data's velocities; v_W the point's velocity.
void worldPointJacobianDot(const Model& model, const Data& data, int link, const Eigen::Vector2d& v_W,
                           Eigen::Ref<Eigen::MatrixXd> Jdot) {
  Jdot.setZero();
  for (int j = link; j >= 0; j = model.parent(j)) {
    const Eigen::Vector2d c = perp(v_W - data.link_origin_vel_W[j]);
    Jdot(0, model.jointDof(j)) = c.x();
    Jdot(1, model.jointDof(j)) = c.y();
  }
}

// Jdot qd of a point at p_W on `link`: with qdd = 0 every link rotates at constant rate about
// its joint, so the acceleration is the sum of the centripetal terms -omega_k^2 (r_k).
Eigen::Vector2d worldPointJdotQd(const Model& model, const Data& data, int link, const Eigen::Vector2d& p_W) {
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();
  Eigen::Vector2d cur = p_W;
  for (int k = link; k >= 0; k = model.parent(k)) {
    const double w = data.link_omega[k];
    acc -= w * w * (cur - data.link_origin_W[k]);
    cur = data.link_origin_W[k];
  }
  return acc;
}

}  // namespace detail

Eigen::Vector2d pointPosition(const Model& model, Data& data, const VectorRef& q, int point) {
  assert(point >= 0 && point < model.numPoints());
  forwardKinematics(model, data, q);
  return data.point_W[point];
}

Eigen::Vector2d pointVelocity(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd, int point) {
  assert(point >= 0 && point < model.numPoints());
  forwardKinematics(model, data, q, qd);
  return data.point_vel_W[point];
}

void pointJacobian(const Model& model, Data& data, const VectorRef& q, int point, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(point >= 0 && point < model.numPoints());
  assert(J.rows() == 2 && J.cols() == model.nv());
  forwardKinematics(model, data, q);
  detail::worldPointJacobian(model, data, model.point(point).link, data.point_W[point], J);
}

Eigen::Vector2d pointJdotQd(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd, int point) {
  assert(point >= 0 && point < model.numPoints());
  forwardKinematics(model, data, q, qd);
  return detail::worldPointJdotQd(model, data, model.point(point).link, data.point_W[point]);
}

void linkAngularJacobian(const Model& model, int link, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(link >= 0 && link < model.numLinks());
  assert(J.rows() == 1 && J.cols() == model.nv());
  J.setZero();
  for (int j = link; j >= 0; j = model.parent(j)) J(0, model.jointDof(j)) = 1.0;
}

namespace {
Eigen::Vector2d comFromData(const Model& model, const Data& data) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = 0; i < model.numLinks(); ++i) c += model.link(i).mass * data.link_com_W[i];
  return c / model.totalMass();
}
Eigen::Vector2d comVelFromData(const Model& model, const Data& data) {
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  for (int i = 0; i < model.numLinks(); ++i) v += model.link(i).mass * data.link_com_vel_W[i];
  return v / model.totalMass();
}
}  // namespace

Eigen::Vector2d centerOfMass(const Model& model, Data& data, const VectorRef& q) {
  forwardKinematics(model, data, q);
  return comFromData(model, data);
}

Eigen::Vector2d centerOfMassVelocity(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  forwardKinematics(model, data, q, qd);
  return comVelFromData(model, data);
}

void centerOfMassJacobian(const Model& model, Data& data, const VectorRef& q, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(J.rows() == 2 && J.cols() == model.nv());
  forwardKinematics(model, data, q);
  J.setZero();
  for (int i = 0; i < model.numLinks(); ++i) {
    const double m = model.link(i).mass;
    if (m == 0.0) continue;
    detail::worldPointJacobian(model, data, i, data.link_com_W[i], data.jac_tmp);
    J += (m / model.totalMass()) * data.jac_tmp;
  }
}

Eigen::Vector2d centerOfMassJdotQd(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  forwardKinematics(model, data, q, qd);
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  for (int i = 0; i < model.numLinks(); ++i)
    a += model.link(i).mass * detail::worldPointJdotQd(model, data, i, data.link_com_W[i]);
  return a / model.totalMass();
}

double angularMomentumAboutCom(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  forwardKinematics(model, data, q, qd);
  const Eigen::Vector2d c = comFromData(model, data);
  const Eigen::Vector2d v = comVelFromData(model, data);
  double L = 0.0;
  for (int i = 0; i < model.numLinks(); ++i) {
    const LinkSpec& l = model.link(i);
    L += l.inertia * data.link_omega[i] + l.mass * cross(data.link_com_W[i] - c, data.link_com_vel_W[i] - v);
  }
  return L;
}

Eigen::RowVectorXd angularMomentumMatrixAboutCom(const Model& model, Data& data, const VectorRef& q) {
  forwardKinematics(model, data, q);
  const Eigen::Vector2d c = comFromData(model, data);
  Eigen::RowVectorXd A = Eigen::RowVectorXd::Zero(model.nv());
  for (int i = 0; i < model.numLinks(); ++i) {
    const LinkSpec& l = model.link(i);
    const Eigen::Vector2d r = data.link_com_W[i];
    for (int k = i; k >= 0; k = model.parent(k))
      A[model.jointDof(k)] += l.inertia + l.mass * (r - c).dot(r - data.link_origin_W[k]);
  }
  return A;
}

double kineticEnergy(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  forwardKinematics(model, data, q, qd);
  double T = 0.0;
  for (int i = 0; i < model.numLinks(); ++i) {
    const LinkSpec& l = model.link(i);
    T += 0.5 * (l.mass * data.link_com_vel_W[i].squaredNorm() + l.inertia * data.link_omega[i] * data.link_omega[i]);
  }
  return T;
}

double potentialEnergy(const Model& model, Data& data, const VectorRef& q) {
  forwardKinematics(model, data, q);
  double V = 0.0;
  for (int i = 0; i < model.numLinks(); ++i) V += model.link(i).mass * model.gravity() * data.link_com_W[i].y();
  return V;
}

Eigen::VectorXd linkAngles(const Model& model, const VectorRef& q) {
  assert(q.size() == model.nv());
  Eigen::VectorXd phi(model.numLinks());
  for (int i = 0; i < model.numLinks(); ++i) {
    const int p = model.parent(i);
    phi[i] = (p < 0 ? 0.0 : phi[p]) + model.link(i).joint_angle_offset + q[model.jointDof(i)];
  }
  return phi;
}

Eigen::VectorXd absoluteAngles(const Model& model, const VectorRef& q) {
  Eigen::VectorXd theta = linkAngles(model, q);
  for (int i = 0; i < model.numLinks(); ++i)
    theta[i] = model.link(i).angle_sign * (theta[i] - model.link(i).angle_zero);
  return theta;
}

Eigen::VectorXd absoluteRates(const Model& model, const VectorRef& qd) {
  assert(qd.size() == model.nv());
  Eigen::VectorXd w(model.numLinks());
  for (int i = 0; i < model.numLinks(); ++i) {
    const int p = model.parent(i);
    w[i] = (p < 0 ? 0.0 : w[p]) + qd[model.jointDof(i)];
  }
  for (int i = 0; i < model.numLinks(); ++i) w[i] *= model.link(i).angle_sign;
  return w;
}

Eigen::MatrixXd absoluteAngleMap(const Model& model) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(model.numLinks(), model.nv());
  for (int i = 0; i < model.numLinks(); ++i)
    for (int j = i; j >= 0; j = model.parent(j)) A(i, model.jointDof(j)) = model.link(i).angle_sign;
  return A;
}

Eigen::VectorXd configurationFromAbsolute(const Model& model, const VectorRef& theta, const Eigen::Vector2d& root_origin_W) {
  assert(theta.size() == model.numLinks());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nv());
  if (model.floatingBase()) q.head<2>() = root_origin_W;
  // phi_i = zero_i + theta_i / sign_i (sign is +-1, its own inverse).
  auto phi = [&](int i) { return model.link(i).angle_zero + model.link(i).angle_sign * theta[i]; };
  for (int i = 0; i < model.numLinks(); ++i) {
    const int p = model.parent(i);
    q[model.jointDof(i)] = phi(i) - (p < 0 ? 0.0 : phi(p)) - model.link(i).joint_angle_offset;
  }
  return q;
}

Eigen::VectorXd velocityFromAbsolute(const Model& model, const VectorRef& thetadot, const Eigen::Vector2d& root_origin_vel_W) {
  assert(thetadot.size() == model.numLinks());
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(model.nv());
  if (model.floatingBase()) qd.head<2>() = root_origin_vel_W;
  auto w = [&](int i) { return model.link(i).angle_sign * thetadot[i]; };
  for (int i = 0; i < model.numLinks(); ++i) {
    const int p = model.parent(i);
    qd[model.jointDof(i)] = w(i) - (p < 0 ? 0.0 : w(p));
  }
  return qd;
}

int firstJointLimitViolation(const Model& model, const VectorRef& q, double tol) {
  assert(q.size() == model.nv());
  for (int i = model.floatingBase() ? 1 : 0; i < model.numLinks(); ++i) {
    const double v = q[model.jointDof(i)];
    if (!(v >= model.link(i).q_min - tol && v <= model.link(i).q_max + tol)) return i;
  }
  return -1;
}

int firstTorqueLimitViolation(const Model& model, const VectorRef& u, double tol) {
  assert(u.size() == model.nu());
  int j = 0;
  for (int i = 0; i < model.numLinks(); ++i) {
    const LinkSpec& l = model.link(i);
    if (!l.actuated) continue;
    if (!(u[j] >= l.tau_min - tol && u[j] <= l.tau_max + tol)) return j;
    ++j;
  }
  return -1;
}

}  // namespace slipstep::multibody
