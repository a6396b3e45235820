#include "slipstep/multibody/dynamics.hpp"

#include "internal.hpp"

#include <cassert>

namespace slipstep::multibody {

using detail::cross;
using detail::perp;

std::string_view toString(DynamicsStatus s) {
  switch (s) {
    case DynamicsStatus::ok: return "ok";
    case DynamicsStatus::singular_mass_matrix: return "singular_mass_matrix";
    case DynamicsStatus::singular_constraints: return "singular_constraints";
    case DynamicsStatus::too_many_constraints: return "too_many_constraints";
  }
  return "unknown";
}

// Spatial algebra in a world-aligned frame placed, at this instant, at the root-link origin
// (positions relative to it keep the numbers small far from the W origin). Planar motion
// vectors are (omega, vx, vy), force vectors (moment, fx, fy). A revolute joint at p has
// motion subspace S = (1, p_y, -p_x).

namespace detail {
void crbaFromKinematics(const Model& model, Data& data) {
  const int n = model.numLinks();
  const Eigen::Vector2d o0 = data.link_origin_W[0];
  // Composite inertias (m, h = m c, J about the frame origin), leaves to root.
  for (int i = 0; i < n; ++i) {
    const LinkSpec& l = model.link(i);
    const Eigen::Vector2d c = data.link_com_W[i] - o0;
    data.composite[i] << l.mass, l.mass * c.x(), l.mass * c.y(), l.inertia + l.mass * c.squaredNorm();
  }
  for (int i = n - 1; i > 0; --i) data.composite[model.parent(i)] += data.composite[i];

  Eigen::MatrixXd& M = data.M;
  const bool floating = model.floatingBase();
  for (int i = n - 1; i >= (floating ? 1 : 0); --i) {
    const Eigen::Vector4d& Ic = data.composite[i];
    const Eigen::Vector2d p = data.link_origin_W[i] - o0;
    // F = Ic S_i
    const double fx = Ic[0] * p.y() - Ic[2];
    const double fy = -Ic[0] * p.x() + Ic[1];
    const double nz = Ic[3] - Ic[1] * p.x() - Ic[2] * p.y();
    const int di = model.jointDof(i);
    for (int j = i; j >= 0; j = model.parent(j)) {
      const int dj = model.jointDof(j);
      if (floating && j == 0) {
        M(0, di) = M(di, 0) = fx;
        M(1, di) = M(di, 1) = fy;
        M(2, di) = M(di, 2) = nz;  // S_theta at the frame origin: (1, 0, 0)
      } else {
        const Eigen::Vector2d pj = data.link_origin_W[j] - o0;
        M(dj, di) = M(di, dj) = nz + pj.y() * fx - pj.x() * fy;
      }
    }
  }
  if (floating) {
    const Eigen::Vector4d& Ic = data.composite[0];
    M(0, 0) = Ic[0];
    M(1, 1) = Ic[0];
    M(0, 1) = M(1, 0) = 0.0;
    M(0, 2) = M(2, 0) = -Ic[2];
    M(1, 2) = M(2, 1) = Ic[1];
    M(2, 2) = Ic[3];
  }
}
}  // namespace detail

const Eigen::MatrixXd& crba(const Model& model, Data& data, const VectorRef& q) {
  forwardKinematics(model, data, q);
  detail::crbaFromKinematics(model, data);
  return data.M;
}

namespace detail {

// Recursive Newton-Euler: out = M qdd + C qd + gravity_scale * g. qd / qdd may be null (zero).
void rneaImpl(const Model& model, Data& data, const double* qd, const double* qdd, double gravity_scale,
              Eigen::VectorXd& out) {
  const int n = model.numLinks();
  const Eigen::Vector2d o0 = data.link_origin_W[0];
  auto rate = [&](int dof) { return qd ? qd[dof] : 0.0; };
  auto accel = [&](int dof) { return qdd ? qdd[dof] : 0.0; };
  const double g = gravity_scale * model.gravity();

  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d& v = data.spatial_v[i];
    Eigen::Vector3d& a = data.spatial_a[i];
    if (i == 0) {
      if (model.floatingBase()) {
        const double xd = rate(0), yd = rate(1), th = rate(2);
        v << th, xd, yd;
        a << accel(2), accel(0) + th * yd, accel(1) - th * xd + g;
      } else {
        v << rate(0), 0.0, 0.0;
        a << accel(0), 0.0, g;
      }
    } else {
      const int pi = model.parent(i);
      const int d = model.jointDof(i);
      const Eigen::Vector2d p = data.link_origin_W[i] - o0;
      const Eigen::Vector3d S(1.0, p.y(), -p.x());
      const Eigen::Vector3d& vp = data.spatial_v[pi];
      v = vp + S * rate(d);
      // Sdot qd = (v x S) qd; linear part omega ẑ×S_lin - 1 ẑ×v_lin.
      const Eigen::Vector2d cross_lin = v[0] * perp(S.tail<2>()) - perp(v.tail<2>());
      a = data.spatial_a[pi] + S * accel(d);
      a.tail<2>() += cross_lin * rate(d);
    }
    // f = I a + v x* (I v)
    const LinkSpec& l = model.link(i);
    const Eigen::Vector2d c = data.link_com_W[i] - o0;
    const Eigen::Vector2d hh = l.mass * c;
    const double J = l.inertia + l.mass * c.squaredNorm();
    const Eigen::Vector2d u = v.tail<2>();
    const Eigen::Vector2d F_v = l.mass * u + v[0] * perp(hh);
    const Eigen::Vector2d ua = a.tail<2>();
    const Eigen::Vector2d F_a = l.mass * ua + a[0] * perp(hh);
    const double n_a = J * a[0] + cross(hh, ua);
    Eigen::Vector3d& f = data.spatial_f[i];
    f[0] = n_a + cross(u, F_v);
    f.tail<2>() = F_a + v[0] * perp(F_v);
  }
  for (int i = n - 1; i >= 0; --i) {
    const Eigen::Vector3d& f = data.spatial_f[i];
    if (i == 0 && model.floatingBase()) {
      out[0] = f[1];
      out[1] = f[2];
      out[2] = f[0];
    } else {
      const Eigen::Vector2d p = data.link_origin_W[i] - o0;
      out[model.jointDof(i)] = f[0] - cross(p, f.tail<2>());
    }
    if (i > 0) data.spatial_f[model.parent(i)] += f;
  }
}

}  // namespace detail
using detail::rneaImpl;

const Eigen::VectorXd& nonLinearEffects(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  assert(qd.size() == model.nv());
  forwardKinematics(model, data, q);
  rneaImpl(model, data, qd.data(), nullptr, 1.0, data.h);
  return data.h;
}

const Eigen::VectorXd& gravityForces(const Model& model, Data& data, const VectorRef& q) {
  forwardKinematics(model, data, q);
  rneaImpl(model, data, nullptr, nullptr, 1.0, data.g);
  return data.g;
}

const Eigen::VectorXd& rnea(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                            const VectorRef& qdd) {
  assert(qd.size() == model.nv() && qdd.size() == model.nv());
  forwardKinematics(model, data, q);
  rneaImpl(model, data, qd.data(), qdd.data(), 1.0, data.tau);
  return data.tau;
}

const Eigen::MatrixXd& coriolisMatrix(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd) {
  forwardKinematics(model, data, q, qd);
  data.C.setZero();
  for (int i = 0; i < model.numLinks(); ++i) {
    const double m = model.link(i).mass;
    if (m == 0.0) continue;
    detail::worldPointJacobian(model, data, i, data.link_com_W[i], data.jac_tmp);
    detail::worldPointJacobianDot(model, data, i, data.link_com_vel_W[i], data.jac_dot_tmp);
    data.C.noalias() += m * data.jac_tmp.transpose() * data.jac_dot_tmp;
  }
  return data.C;
}

namespace detail {
bool factorMassMatrix(Data& data) {
  data.M_ldlt.compute(data.M);
  return data.M_ldlt.info() == Eigen::Success && data.M_ldlt.isPositive() &&
         data.M_ldlt.vectorD().minCoeff() > 1e-14 * data.M.diagonal().maxCoeff();
}
}  // namespace detail

DynamicsStatus forwardDynamics(const Model& model, Data& data, const VectorRef& q, const VectorRef& qd,
                               const VectorRef& tau) {
  assert(tau.size() == model.nv());
  forwardKinematics(model, data, q);
  detail::crbaFromKinematics(model, data);
  rneaImpl(model, data, qd.data(), nullptr, 1.0, data.h);  // reuses crba's forward kinematics
  if (!detail::factorMassMatrix(data)) return DynamicsStatus::singular_mass_matrix;
  data.qdd = tau - data.h;
  data.M_ldlt.solveInPlace(data.qdd);
  return DynamicsStatus::ok;
}

}  // namespace slipstep::multibody
