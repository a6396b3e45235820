#include "slipstep/execution/control/flight_control.hpp"

#include <slipstep/multibody/kinematics.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace slipstep::execution {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The reduced flight model: everything as a function of the absolute (paper) angles and
// rates, with the root origin at 0 and at rest (CoM-relative quantities do not depend on it).
struct Reduced {
  const multibody::Model& model;
  mutable multibody::Data data;
  int foot;
  explicit Reduced(const multibody::Model& m, int foot_point) : model(m), data(m), foot(foot_point) {}

  Eigen::Vector2d rel(const Eigen::VectorXd& th) const {  // CoM - foot
    const Eigen::VectorXd q = configurationFromAbsolute(model, th);
    return centerOfMass(model, data, q) - pointPosition(model, data, q, foot);
  }
  Eigen::Vector2d relDot(const Eigen::VectorXd& th, const Eigen::VectorXd& thd) const {
    const Eigen::VectorXd q = configurationFromAbsolute(model, th);
    const Eigen::VectorXd qd = velocityFromAbsolute(model, thd);
    return centerOfMassVelocity(model, data, q, qd) - pointVelocity(model, data, q, qd, foot);
  }
  // Coefficients h_i with H = sum h_i thetadot_i (H about the CoM is linear in the rates and
  // independent of the CoM velocity).
  Eigen::VectorXd momentumRow(const Eigen::VectorXd& th) const {
    const Eigen::VectorXd q = configurationFromAbsolute(model, th);
    const Eigen::RowVectorXd A = angularMomentumMatrixAboutCom(model, data, q);
    // Joint rate i is w_i - w_parent(i), w_k = sign_k thetadot_k (velocityFromAbsolute), so
    // thetadot_k's coefficient is sign_k (A_k - sum of A over k's children).
    const int n = model.numLinks();
    Eigen::VectorXd h(n);
    for (int k = 0; k < n; ++k) h[k] = A[model.jointDof(k)];
    for (int i = 0; i < n; ++i)
      if (const int p = model.parent(i); p >= 0) h[p] -= A[model.jointDof(i)];
    for (int k = 0; k < n; ++k) h[k] *= model.link(k).angle_sign;
    return h;
  }
};

struct Cubic {
  double c[4];
  void eval(double s, double& v, double& d, double& dd) const {
    v = c[0] + s * (c[1] + s * (c[2] + s * c[3]));
    d = c[1] + s * (2.0 * c[2] + 3.0 * s * c[3]);
    dd = 2.0 * c[2] + 6.0 * s * c[3];
  }
};

std::array<double, 4> hermiteCubic(double th0, double thd0, double thT, double thdT, double T) {
  const double d = thT - th0;
  return {th0, thd0, (3.0 * d - (2.0 * thd0 + thdT) * T) / (T * T), (-2.0 * d + (thd0 + thdT) * T) / (T * T * T)};
}

// Full angle and rate vectors at s, given the free angle.
void assemble(const FlightPlan& plan, const Reduced& red, double s, double free_angle, Eigen::VectorXd& th,
              Eigen::VectorXd& thd) {
  const int n = red.model.numLinks();
  th.resize(n);
  thd.resize(n);
  for (int k = 0; k < 2; ++k) {
    double v, d, dd;
    Cubic{{plan.cubic[k][0], plan.cubic[k][1], plan.cubic[k][2], plan.cubic[k][3]}}.eval(s, v, d, dd);
    th[plan.profiled_links[k]] = v;
    thd[plan.profiled_links[k]] = d;
  }
  th[plan.free_link] = free_angle;
  thd[plan.free_link] = 0.0;
  const Eigen::VectorXd h = red.momentumRow(th);
  thd[plan.free_link] = (plan.H - h.dot(thd)) / h[plan.free_link];
}

// Integrates the free angle to s by RK4; returns angles and rates there.
void integrate(const FlightPlan& plan, const Reduced& red, double s_end, int steps, Eigen::VectorXd& th,
               Eigen::VectorXd& thd) {
  double x = plan.free0;
  const int n = std::max(1, steps);
  const double h = s_end / n;
  auto f = [&](double s, double xf) {
    assemble(plan, red, s, xf, th, thd);
    return thd[plan.free_link];
  };
  for (int i = 0; i < n; ++i) {
    const double s = i * h;
    const double k1 = f(s, x), k2 = f(s + 0.5 * h, x + 0.5 * h * k1), k3 = f(s + 0.5 * h, x + 0.5 * h * k2),
                 k4 = f(s + h, x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  assemble(plan, red, s_end, x, th, thd);
}

}  // namespace

double ballisticTimeTo(double g, double y, double vy, double y_end) {
  const double disc = vy * vy + 2.0 * g * (y - y_end);
  if (!(disc >= 0.0)) return kNaN;
  return (vy + std::sqrt(disc)) / g;
}

void FlightPlan::profile(double t, Eigen::Vector2d& theta, Eigen::Vector2d& thetadot, Eigen::Vector2d& thetaddot) const {
  const double s = std::clamp(t - t0, 0.0, T);
  for (int k = 0; k < 2; ++k) {
    double v, d, dd;
    Cubic{{cubic[k][0], cubic[k][1], cubic[k][2], cubic[k][3]}}.eval(s, v, d, dd);
    theta[k] = v;
    thetadot[k] = d;
    thetaddot[k] = dd;
    if (t - t0 > T) {  // late touch-down: hold the touch-down posture, so the foot falls with the body
      thetadot[k] = 0.0;
      thetaddot[k] = 0.0;
    }
  }
}

FlightPrediction predictFlight(const multibody::Model& model, const FlightPlan& plan, double s, int ode_steps) {
  const Reduced red(model, plan.foot_point);
  FlightPrediction p;
  integrate(plan, red, s, ode_steps, p.theta, p.thetadot);
  const double g = model.gravity();
  p.com_W = plan.com0_W + plan.comvel0_W * s + Eigen::Vector2d(0.0, -0.5 * g * s * s);
  p.comvel_W = plan.comvel0_W + Eigen::Vector2d(0.0, -g * s);
  p.foot_W = p.com_W - red.rel(p.theta);
  p.footvel_W = p.comvel_W - red.relDot(p.theta, p.thetadot);
  return p;
}

FlightPlan planFlight(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double t0,
                      const TouchdownTarget& target, const FlightOptions& options) {
  assert(model.floatingBase() && model.numLinks() == 3);
  FlightPlan plan;
  plan.t0 = t0;
  plan.target = target;
  plan.profiled_links = options.profiled_links;
  plan.free_link = 3 - options.profiled_links[0] - options.profiled_links[1];
  plan.foot_point = options.foot_point;
  multibody::Data data(model);
  const Reduced red(model, options.foot_point);
  const Eigen::VectorXd th0 = absoluteAngles(model, q), thd0 = absoluteRates(model, qd);
  plan.com0_W = centerOfMass(model, data, q);
  plan.comvel0_W = centerOfMassVelocity(model, data, q, qd);
  plan.H = angularMomentumAboutCom(model, data, q, qd);
  plan.free0 = th0[plan.free_link];
  const double g = model.gravity();
  const double ca = std::cos(target.alpha_td), sa = std::sin(target.alpha_td);
  plan.T = ballisticTimeTo(g, plan.com0_W.y(), plan.comvel0_W.y(), target.y_ground + target.l_td * sa);
  if (!(plan.T > 0.0)) {
    plan.status = FlightPlanStatus::no_touchdown;
    return plan;
  }
  const double T = plan.T;
  const Eigen::Vector2d rel_target(-target.l_td * ca, target.l_td * sa);
  const Eigen::Vector2d comvelT = plan.comvel0_W + Eigen::Vector2d(0.0, -g * T);

  auto setEnds = [&](const Eigen::Vector4d& z) {
    for (int k = 0; k < 2; ++k) {
      const int i = plan.profiled_links[k];
      plan.cubic[k] = hermiteCubic(th0[i], thd0[i], z[k], z[2 + k], T);
    }
  };
  auto residual = [&](const Eigen::Vector4d& z) {
    setEnds(z);
    Eigen::VectorXd th, thd;
    integrate(plan, red, T, options.ode_steps, th, thd);
    Eigen::Vector4d r;
    r.head<2>() = red.rel(th) - rel_target;
    if (target.end_rates) r.tail<2>() = z.tail<2>() - *target.end_rates;  // the given rates (eq 33 off)
    else r.tail<2>() = comvelT - red.relDot(th, thd);  // foot velocity at touch-down (eq 33)
    return r;
  };

  if (target.end_angles && target.end_rates) {
    // Eq 28 literally: both ends of each cubic are given; only the touch-down time is free, the
    // time at which the foot reaches the ground (secant from the posture's ballistic estimate).
    const Eigen::Vector4d z(target.end_angles->x(), target.end_angles->y(), target.end_rates->x(), target.end_rates->y());
    const auto footHeight = [&](double Tn) {
      plan.T = Tn;
      setEnds(z);
      Eigen::VectorXd th, thd;
      integrate(plan, red, Tn, options.ode_steps, th, thd);
      const double com_y = plan.com0_W.y() + plan.comvel0_W.y() * Tn - 0.5 * g * Tn * Tn;
      return com_y - red.rel(th).y() - target.y_ground;
    };
    double Ta = T, Tb = 1.01 * T, fa = footHeight(Ta), fb = footHeight(Tb);
    for (plan.iterations = 0; plan.iterations < options.max_newton && std::abs(fb) > options.tolerance; ++plan.iterations) {
      if (fb == fa) break;
      const double Tn = Tb - fb * (Tb - Ta) / (fb - fa);
      Ta = Tb;
      fa = fb;
      Tb = Tn;
      if (!(Tb > 0.0)) break;
      fb = footHeight(Tb);
    }
    plan.residual = std::abs(fb);
    if (!(Tb > 0.0) || !(plan.residual < 1e3 * options.tolerance)) plan.status = FlightPlanStatus::not_converged;
    return plan;
  }

  // Start: the take-off posture held (rates zero at the end, or the given ones).
  Eigen::Vector4d z(th0[plan.profiled_links[0]], th0[plan.profiled_links[1]], 0.0, 0.0);
  if (target.end_rates) z.tail<2>() = *target.end_rates;
  Eigen::Vector4d r = residual(z);
  for (plan.iterations = 0; plan.iterations < options.max_newton; ++plan.iterations) {
    if (r.norm() < options.tolerance) break;
    Eigen::Matrix4d Jac;
    for (int j = 0; j < 4; ++j) {
      const double h = 1e-7 * std::max(1.0, std::abs(z[j]));
      Eigen::Vector4d zp = z, zm = z;
      zp[j] += h;
      zm[j] -= h;
      Jac.col(j) = (residual(zp) - residual(zm)) / (2.0 * h);
    }
    const Eigen::FullPivLU<Eigen::Matrix4d> lu(Jac);
    if (lu.rank() < 4) {
      plan.status = FlightPlanStatus::singular;
      break;
    }
    const Eigen::Vector4d dz = lu.solve(-r);
    double step = 1.0;
    Eigen::Vector4d zn = z + dz, rn = residual(zn);
    while (rn.norm() >= r.norm() && step > 1e-4) {  // damped Newton
      step *= 0.5;
      zn = z + step * dz;
      rn = residual(zn);
    }
    z = zn;
    r = rn;
  }
  setEnds(z);
  plan.residual = r.norm();
  if (plan.status == FlightPlanStatus::ok && !(plan.residual < 1e3 * options.tolerance))
    plan.status = FlightPlanStatus::not_converged;
  return plan;
}

FlightController::FlightController(const multibody::Model& model, FlightPlan plan, PdGains gains)
    : model_(&model), plan_(std::move(plan)), gains_(gains), data_(model) {
  const Eigen::MatrixXd A = absoluteAngleMap(model);
  Jy_.resize(2, model.nv());
  for (int k = 0; k < 2; ++k) Jy_.row(k) = A.row(plan_.profiled_links[k]);
}

bool FlightController::torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                               Eigen::Ref<Eigen::VectorXd> u) const {
  u.setZero();
  Eigen::Vector2d th_r, thd_r, thdd_r;
  plan_.profile(t, th_r, thd_r, thdd_r);
  const Eigen::VectorXd th = absoluteAngles(*model_, q), thd = absoluteRates(*model_, qd);
  Eigen::VectorXd ydd(2);
  for (int k = 0; k < 2; ++k) {
    const int i = plan_.profiled_links[k];
    ydd[k] = thdd_r[k] + gains_.kd * (thd_r[k] - thd[i]) + gains_.kp * (th_r[k] - th[i]);
  }
  const AffineAcceleration acc = affineAcceleration(*model_, data_, q, qd, multibody::ContactSet{});
  if (!linearisingTorques(acc, Jy_, Eigen::VectorXd::Zero(2), ydd, u)) {
    u.setZero();
    return false;
  }
  return true;
}

}  // namespace slipstep::execution
