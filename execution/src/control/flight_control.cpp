#include "slipstep/execution/control/flight_control.hpp"

#include <slipstep/multibody/kinematics.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>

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
    plan.profiledAt(k, s, v, d, dd);
    th[plan.profiled_links[k]] = v;
    thd[plan.profiled_links[k]] = d;
  }
  if (plan.held_link >= 0) {
    th[plan.held_link] = plan.held_angle;
    thd[plan.held_link] = 0.0;
  }
  th[plan.free_link] = free_angle;
  thd[plan.free_link] = 0.0;
  const Eigen::VectorXd h = red.momentumRow(th);
  thd[plan.free_link] = (plan.H - h.dot(thd)) / h[plan.free_link];
}

// Integrates the free angle to s by RK4; returns angles and rates there. \p each, when given,
// is called after every step with (s, angles, rates).
template <class Each = std::nullptr_t>
void integrate(const FlightPlan& plan, const Reduced& red, double s_end, int steps, Eigen::VectorXd& th,
               Eigen::VectorXd& thd, const Each& each = nullptr) {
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
    if constexpr (!std::is_same_v<Each, std::nullptr_t>) {
      assemble(plan, red, (i + 1) * h, x, th, thd);
      each((i + 1) * h, th, thd);
    }
  }
  assemble(plan, red, s_end, x, th, thd);
}

// The lift's bump 16 u^2 (1-u)^2 and its first two derivatives in s (u = s / T).
void bumpAt(double s, double T, double& b, double& bd, double& bdd) {
  const double u = std::clamp(s / T, 0.0, 1.0);
  b = 16.0 * u * u * (1.0 - u) * (1.0 - u);
  bd = 32.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / T;
  bdd = 32.0 * (1.0 - 6.0 * u + 6.0 * u * u) / (T * T);
}

}  // namespace

double ballisticTimeTo(double g, double y, double vy, double y_end) {
  const double disc = vy * vy + 2.0 * g * (y - y_end);
  if (!(disc >= 0.0)) return kNaN;
  return (vy + std::sqrt(disc)) / g;
}

void FlightPlan::profiledAt(int k, double s, double& theta, double& thetadot, double& thetaddot) const {
  Cubic{{cubic[k][0], cubic[k][1], cubic[k][2], cubic[k][3]}}.eval(s, theta, thetadot, thetaddot);
  if (bump[k] != 0.0) {
    double b, bd, bdd;
    bumpAt(s, T, b, bd, bdd);
    theta += bump[k] * b;
    thetadot += bump[k] * bd;
    thetaddot += bump[k] * bdd;
  }
}

namespace {
constexpr double kPitchKp = 2e5, kPitchKd = 900.0;  // 1/s^2, 1/s: critically damped at 450 rad/s
}  // namespace

double FlightPlan::heldAngleAt(double s, double foot_above) const {
  if (!(toe_pitch > 0.0) || !(pitch_heel > 0.0) || !(T > 0.0)) return held_angle;
  const double u = s / T, u0 = pitch_fade[0], u1 = pitch_fade[1];
  double w = 1.0;
  if (u >= u1) {
    w = 0.0;
  } else if (u > u0) {
    const double x = (u - u0) / (u1 - u0);
    w = 1.0 - x * x * (3.0 - 2.0 * x);
  }
  if (w <= 0.0) return held_angle;
  constexpr double kHeelGap = 1e-3;  // m: the heel kept this far above the take-off ground
  const double room = std::clamp((foot_above - kHeelGap) / pitch_heel, 0.0, 1.0);
  return held_angle + w * std::min(toe_pitch, std::asin(room));
}

void FlightPlan::profile(double t, Eigen::Vector2d& theta, Eigen::Vector2d& thetadot, Eigen::Vector2d& thetaddot) const {
  const double s = std::clamp(t - t0, 0.0, T);
  const double late = t - t0 - T;
  for (int k = 0; k < 2; ++k) {
    double v, d, dd;
    profiledAt(k, s, v, d, dd);
    theta[k] = v;
    thetadot[k] = d;
    thetaddot[k] = dd;
    if (late > 0.0) {  // late touch-down: the posture held (after the rates run down), the foot falls with the body
      if (late_decay > 0.0) {
        const double u = std::min(late, late_decay);
        theta[k] = v + d * (u - 0.5 * u * u / late_decay);
        thetadot[k] = late < late_decay ? d * (1.0 - late / late_decay) : 0.0;
        thetaddot[k] = late < late_decay ? -d / late_decay : 0.0;
      } else {
        thetadot[k] = 0.0;
        thetaddot[k] = 0.0;
      }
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
  const int held = options.held_link;
  assert(model.floatingBase() && model.numLinks() == (held >= 0 ? 4 : 3));
  FlightPlan plan;
  plan.t0 = t0;
  plan.target = target;
  plan.profiled_links = options.profiled_links;
  plan.held_link = held;
  plan.held_angle = options.held_angle;
  plan.late_decay = options.late_decay;
  plan.toe_pitch = options.toe_pitch;
  plan.pitch_heel = options.pitch_heel;
  plan.pitch_fade = options.pitch_fade;
  for (int k = 0; k < model.numLinks(); ++k)
    if (k != options.profiled_links[0] && k != options.profiled_links[1] && k != held) plan.free_link = k;
  plan.foot_point = options.foot_point;
  multibody::Data data(model);
  const Reduced red(model, options.foot_point);
  Eigen::VectorXd th0 = absoluteAngles(model, q);
  const Eigen::VectorXd thd0 = absoluteRates(model, qd);
  // The reduced model has the held link at its angle from the start (the controller brings it
  // there within its first milliseconds).
  if (held >= 0) th0[held] = options.held_angle;
  plan.com0_W = centerOfMass(model, data, q);
  plan.comvel0_W = centerOfMassVelocity(model, data, q, qd);
  plan.foot0_y = pointPosition(model, data, q, options.foot_point).y();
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
  plan.lift = options.lift;
  if (options.lift != 0.0) {
    // The direction in the profiled angles that moves the foot straight up toward the CoM at
    // the take-off posture (the free angle held): J^-1 (0, -1), J = d(CoM - foot)/d(profiled).
    Eigen::Matrix2d J;
    for (int k = 0; k < 2; ++k) {
      const double h = 1e-6;
      Eigen::VectorXd thp = th0, thm = th0;
      thp[plan.profiled_links[k]] += h;
      thm[plan.profiled_links[k]] -= h;
      J.col(k) = (red.rel(thp) - red.rel(thm)) / (2.0 * h);
    }
    if (!(std::abs(J.determinant()) > 1e-9)) {
      plan.status = FlightPlanStatus::singular;
      return plan;
    }
    const Eigen::Vector2d dir = J.inverse() * Eigen::Vector2d(0.0, -options.lift);
    plan.bump = {dir.x(), dir.y()};
  }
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

  // Start: the given end values, else the take-off posture held (rates zero at the end, or
  // the given ones).
  Eigen::Vector4d z(th0[plan.profiled_links[0]], th0[plan.profiled_links[1]], 0.0, 0.0);
  if (options.start) z = *options.start;
  if (target.end_rates) z.tail<2>() = *target.end_rates;
  Eigen::Vector4d r = residual(z);
  for (plan.iterations = 0; plan.iterations < options.max_newton; ++plan.iterations) {
    if (r.norm() < options.tolerance) break;
    // Forward differences: the Jacobian's O(h) error only slows the quadratic convergence to
    // a linear one of ratio ~1e-7, which meets the tolerance in the same iterations, at half
    // the residuals of central ones.
    Eigen::Matrix4d Jac;
    for (int j = 0; j < 4; ++j) {
      const double h = 1e-7 * std::max(1.0, std::abs(z[j]));
      Eigen::Vector4d zp = z;
      zp[j] += h;
      Jac.col(j) = (residual(zp) - r) / h;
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

ClearanceCheck flightClearance(const multibody::Model& model, const FlightPlan& plan, const terrain::Terrain& terrain,
                               double x_takeoff, const ClearanceSpec& spec) {
  ClearanceCheck c;
  c.shortfall = -std::numeric_limits<double>::infinity();
  const Reduced red(model, plan.foot_point);
  const double g = model.gravity();
  const double x_td = plan.com0_W.x() + plan.comvel0_W.x() * plan.T + plan.target.l_td * std::cos(plan.target.alpha_td);
  const int n = std::max(2, spec.samples);
  const int per = std::max(1, spec.samples > 0 ? 400 / n : 1);  // RK4 steps per sample
  Eigen::VectorXd th, thd;
  Eigen::Vector2d prev(x_takeoff, std::numeric_limits<double>::quiet_NaN());
  int step = 0;
  integrate(plan, red, plan.T, n * per, th, thd, [&](double s, const Eigen::VectorXd& a, const Eigen::VectorXd&) {
    if (++step % per != 0) return;
    const Eigen::Vector2d com = plan.com0_W + plan.comvel0_W * s + Eigen::Vector2d(0.0, -0.5 * g * s * s);
    const Eigen::Vector2d foot = com - red.rel(a);
    const double from_ends = std::min(std::abs(foot.x() - x_takeoff), std::abs(foot.x() - x_td));
    const double w = spec.ramp > 0.0 ? std::min(1.0, from_ends / spec.ramp) : 1.0;
    double shortfall;
    const double pitch = plan.heldAngleAt(s, foot.y() - plan.foot0_y) - plan.held_angle;
    if (pitch > 0.0 && (spec.sole_back > 0.0 || spec.sole_front > 0.0)) {
      // A pitched sole: the ground under each of its stretches against that stretch's lowest
      // point (the sole's line), from the heel to the toe.
      constexpr int kParts = 8;
      const double len = spec.sole_back + spec.sole_front, c = std::cos(pitch), sn = std::sin(pitch);
      shortfall = -std::numeric_limits<double>::infinity();
      for (int j = 0; j < kParts; ++j) {
        const double d0 = -spec.sole_back + len * j / kParts, d1 = d0 + len / kParts;
        const double lo = std::min(prev.x(), foot.x()) + c * d0, hi = std::max(prev.x(), foot.x()) + c * d1;
        shortfall = std::max(shortfall, terrain.maxHeight(lo, hi) + spec.margin * w - (foot.y() + sn * d0));
      }
    } else {
      // The ground the foot passed over since the last sample, and the margin asked there.
      const double ground = terrain.maxHeight(std::min(prev.x(), foot.x()) - spec.sole_back,
                                              std::max(prev.x(), foot.x()) + spec.sole_front);
      shortfall = ground + spec.margin * w - foot.y();
    }
    if (spec.joint_margin >= 0.0) {
      const Eigen::VectorXd q = configurationFromAbsolute(model, a);
      for (int k = 0; k < model.numLinks(); ++k) {
        const multibody::LinkSpec& l = model.link(k);
        const double qk = q[model.jointDof(k)];
        if (std::isfinite(l.q_min)) shortfall = std::max(shortfall, (l.q_min + spec.joint_margin - qk) * spec.joint_lever);
        if (std::isfinite(l.q_max)) shortfall = std::max(shortfall, (qk - l.q_max + spec.joint_margin) * spec.joint_lever);
      }
    }
    if (s < plan.T && shortfall > c.shortfall) {
      c.shortfall = shortfall;
      c.u = s / plan.T;
    }
    prev = foot;
  });
  return c;
}

FlightPlan planFlightClear(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double t0,
                           const TouchdownTarget& target, const FlightOptions& options, const terrain::Terrain& terrain,
                           const ClearanceSpec& spec) {
  FlightOptions o = options;
  o.lift = 0.0;
  FlightPlan best = planFlight(model, q, qd, t0, target, o);
  if (!best.ok() || !(spec.margin > 0.0 || spec.joint_margin >= 0.0)) return best;
  multibody::Data data(model);
  const double x_takeoff = pointPosition(model, data, q, options.foot_point).x();
  ClearanceCheck check = flightClearance(model, best, terrain, x_takeoff, spec);
  double best_shortfall = check.shortfall;
  // The shortfall falls about linearly with the lift: a first step of shortfall / bump(u) at
  // the worst sample, then secant steps, aiming a twentieth of the margin past clear so the
  // last step lands on the clear side.
  const double aim = -0.05 * spec.margin;
  double lift_prev = 0.0, short_prev = check.shortfall;
  const double enough = spec.tolerance * spec.margin;
  for (int it = 0; it < spec.iterations && check.shortfall > enough; ++it) {
    double next;
    if (it == 0) {
      const double b = 16.0 * check.u * check.u * (1.0 - check.u) * (1.0 - check.u);
      next = (check.shortfall - aim) / std::max(b, 0.1);
    } else {
      const double slope = (check.shortfall - short_prev) / (o.lift - lift_prev);
      next = slope < 0.0 ? o.lift + (aim - check.shortfall) / slope : 2.0 * o.lift;
    }
    next = std::min(spec.max_lift, next);
    if (!(next > o.lift)) break;
    lift_prev = o.lift;
    short_prev = check.shortfall;
    o.lift = next;
    // Newton from the last plan's end values (the bump leaves them nearly where they were).
    o.start = Eigen::Vector4d(best.cubic[0][0], best.cubic[1][0], 0.0, 0.0);
    for (int k = 0; k < 2; ++k) {
      double v, d, dd;
      best.profiledAt(k, best.T, v, d, dd);
      (*o.start)[k] = v;
      (*o.start)[2 + k] = d;
    }
    const FlightPlan p = planFlight(model, q, qd, t0, target, o);
    if (!p.ok()) break;
    check = flightClearance(model, p, terrain, x_takeoff, spec);
    if (check.shortfall < best_shortfall) {
      best = p;
      best_shortfall = check.shortfall;
    }
  }
  return best;
}

FlightController::FlightController(const multibody::Model& model, FlightPlan plan, PdGains gains)
    : model_(&model), plan_(std::move(plan)), gains_(gains), data_(model) {
  const Eigen::MatrixXd A = absoluteAngleMap(model);
  Jy_.resize(plan_.held_link >= 0 ? 3 : 2, model.nv());
  for (int k = 0; k < 2; ++k) Jy_.row(k) = A.row(plan_.profiled_links[k]);
  if (plan_.held_link >= 0) Jy_.row(2) = A.row(plan_.held_link);
}

bool FlightController::torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                               Eigen::Ref<Eigen::VectorXd> u) const {
  u.setZero();
  Eigen::Vector2d th_r, thd_r, thdd_r;
  plan_.profile(t, th_r, thd_r, thdd_r);
  const Eigen::VectorXd th = absoluteAngles(*model_, q), thd = absoluteRates(*model_, qd);
  Eigen::VectorXd ydd(Jy_.rows());
  for (int k = 0; k < 2; ++k) {
    const int i = plan_.profiled_links[k];
    ydd[k] = thdd_r[k] + gains_.kd * (thd_r[k] - thd[i]) + gains_.kp * (th_r[k] - th[i]);
  }
  if (const int i = plan_.held_link; i >= 0) {
    double target = plan_.held_angle;
    if (plan_.toe_pitch > 0.0)
      target = plan_.heldAngleAt(t - plan_.t0, pointPosition(*model_, data_, q, plan_.foot_point).y() - plan_.foot0_y);
    // A pitched foot follows its target within a few ms (the foot is massless: stiff gains cost
    // no torque; 20 ms at the profiles' gains, too slow for a toe 1 cm from a riser).
    const double kp = plan_.toe_pitch > 0.0 ? kPitchKp : gains_.kp, kd = plan_.toe_pitch > 0.0 ? kPitchKd : gains_.kd;
    ydd[2] = kd * (0.0 - thd[i]) + kp * (target - th[i]);
  }
  const AffineAcceleration acc = affineAcceleration(*model_, data_, q, qd, multibody::ContactSet{});
  if (!linearisingTorques(acc, Jy_, Eigen::VectorXd::Zero(Jy_.rows()), ydd, u)) {
    u.setZero();
    return false;
  }
  return true;
}

}  // namespace slipstep::execution
