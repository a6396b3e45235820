#include "slipstep/execution/control/stance_control.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace slipstep::execution {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

// One classical RK4 step of size h for the 4-state polar SLIP.
template <class Rhs>
void rk4(const Rhs& f, const double* y, double h, double* out) {
  double k1[4], k2[4], k3[4], k4[4], tmp[4];
  f(y, k1);
  for (int i = 0; i < 4; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
  f(tmp, k2);
  for (int i = 0; i < 4; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
  f(tmp, k3);
  for (int i = 0; i < 4; ++i) tmp[i] = y[i] + h * k3[i];
  f(tmp, k4);
  for (int i = 0; i < 4; ++i) out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

// Sub-step in (0, h] at which event(y(tau)) = 0, by bisection on the RK4 step from y.
template <class Rhs, class Ev>
double locate(const Rhs& f, const double* y, double h, const Ev& event) {
  double lo = 0.0, hi = h, out[4];
  const double e0 = event(y);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    rk4(f, y, mid, out);
    if ((event(out) > 0.0) == (e0 > 0.0))
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

SlipReferenceState fromState(const double* y, const double* yd) {
  SlipReferenceState s;
  s.l = y[0];
  s.ldot = y[1];
  s.alpha = y[2];
  s.alphadot = y[3];
  s.lddot = yd[1];
  s.alphaddot = yd[3];
  return s;
}

}  // namespace

PassiveSlipReference::PassiveSlipReference(double g, double k_over_m, const dynamics::PolarState& td, double delta_l0,
                                           double t_max, double dt)
    : g_(g), k_(k_over_m), l_rest_(td.l), delta_(delta_l0), t_mid_(kInf), t_to_(kInf) {
  assert(td.l > 0.0 && dt > 0.0 && t_max > 0.0);
  bool after = td.alpha >= kHalfPi;
  if (after) t_mid_ = 0.0;
  double y[4] = {td.l, td.ldot, td.alpha, td.alphadot}, yn[4];
  double t = 0.0;
  auto push = [&](const double* s, bool aft) {
    Sample smp{};
    smp.t = t;
    std::copy(s, s + 4, smp.y);
    rhs(s, aft, smp.yd);
    samples_.push_back(smp);
  };
  push(y, after);
  const double l_to = l_rest_ + delta_;
  while (t < t_max) {
    auto f = [&](const double* s, double* d) { rhs(s, after, d); };
    rk4(f, y, dt, yn);
    if (!after && yn[2] >= kHalfPi) {
      const double tau = locate(f, y, dt, [](const double* s) { return s[2] - kHalfPi; });
      rk4(f, y, tau, yn);
      t += tau;
      std::copy(yn, yn + 4, y);
      push(y, false);
      after = true;
      t_mid_ = t;
      push(y, true);  // same instant, right-hand derivative: the table is smooth on each side
      continue;
    }
    if (after && yn[0] >= l_to && yn[1] > 0.0) {
      const double tau = locate(f, y, dt, [l_to](const double* s) { return s[0] - l_to; });
      rk4(f, y, tau, yn);
      t += tau;
      std::copy(yn, yn + 4, y);
      push(y, true);
      t_to_ = t;
      to_ = dynamics::PolarState{y[2], y[0], y[1], y[3]};
      return;
    }
    if (!(yn[0] > 0.0) || !(yn[2] > 0.0 && yn[2] < std::numbers::pi) || !std::isfinite(yn[1])) break;
    t += dt;
    std::copy(yn, yn + 4, y);
    push(y, after);
  }
  // No take-off within t_max: the reference stays the spring-mass (its last state beyond).
  to_ = dynamics::PolarState{y[2], y[0], y[1], y[3]};
}

void PassiveSlipReference::rhs(const double* y, bool after_mid, double* yd) const {
  const double l = y[0], ld = y[1], a = y[2], ad = y[3];
  const double rest = after_mid ? l_rest_ + delta_ : l_rest_;
  yd[0] = ld;
  yd[1] = l * ad * ad - g_ * std::sin(a) - k_ * (l - rest);
  yd[2] = ad;
  yd[3] = (-2.0 * ld * ad - g_ * std::cos(a)) / l;
}

SlipReferenceState PassiveSlipReference::at(double tau) const {
  if (tau >= t_to_) {
    SlipReferenceState s = ballisticPolar(g_, to_, tau - t_to_);
    s.in_stance = false;
    return s;
  }
  if (tau <= 0.0) return fromState(samples_.front().y, samples_.front().yd);
  if (tau >= samples_.back().t) return fromState(samples_.back().y, samples_.back().yd);
  // Last sample with t <= tau; the duplicated mid-stance sample makes a zero-length interval
  // that upper_bound skips.
  auto it = std::upper_bound(samples_.begin(), samples_.end(), tau, [](double v, const Sample& s) { return v < s.t; });
  const Sample& b = *it;
  const Sample& a = *(it - 1);
  const double h = b.t - a.t, s = (tau - a.t) / h;
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s), h01 = s * s * (3 - 2 * s),
               h11 = s * s * (s - 1);
  double y[4], yd[4];
  for (int i = 0; i < 4; ++i) y[i] = h00 * a.y[i] + h10 * h * a.yd[i] + h01 * b.y[i] + h11 * h * b.yd[i];
  rhs(y, tau >= t_mid_, yd);
  return fromState(y, yd);
}

ActiveSlipReference::ActiveSlipReference(double g, const dynamics::ActiveStance& stance, double alpha_to)
    : g_(g), stance_(stance), alpha_to_(alpha_to), t_to_(stance.timeTo(alpha_to)), to_(stance.stateAt(alpha_to)) {}

SlipReferenceState ActiveSlipReference::at(double tau) const {
  if (tau >= t_to_) {
    SlipReferenceState s = ballisticPolar(g_, to_, tau - t_to_);
    s.in_stance = false;
    return s;
  }
  const double a = stance_.alphaAt(std::max(tau, 0.0));
  const dynamics::PolarState p = stance_.stateAt(a);
  SlipReferenceState s;
  s.l = p.l;
  s.ldot = p.ldot;
  s.lddot = stance_.legAccel(a);
  s.alpha = a;
  s.alphadot = p.alphadot;
  s.alphaddot = stance_.A() * std::cos(a) * p.alphadot;  // d/dt (A sin alpha + c1)
  return s;
}

SlipReferenceState referenceAt(const StanceReference& ref, double tau) {
  return std::visit([tau](const auto& r) { return r.at(tau); }, ref);
}
double referenceTakeoffTime(const StanceReference& ref) {
  return std::visit([](const auto& r) { return r.takeoffTime(); }, ref);
}

SlipReferenceState ballisticPolar(double g, const dynamics::PolarState& from, double tau) {
  const double c = std::cos(from.alpha), s = std::sin(from.alpha);
  const Eigen::Vector2d p0(-from.l * c, from.l * s);
  const Eigen::Vector2d v0 = from.ldot * Eigen::Vector2d(-c, s) + from.l * from.alphadot * Eigen::Vector2d(s, c);
  const Eigen::Vector2d acc(0.0, -g);
  const Eigen::Vector2d p = p0 + v0 * tau + 0.5 * acc * tau * tau, v = v0 + acc * tau;
  SlipReferenceState r;
  const double l2 = p.squaredNorm();
  r.l = std::sqrt(l2);
  r.alpha = std::atan2(p.y(), -p.x());
  r.ldot = p.dot(v) / r.l;
  r.alphadot = (v.x() * p.y() - v.y() * p.x()) / l2;
  r.lddot = (p.dot(acc) + v.squaredNorm() - r.ldot * r.ldot) / r.l;
  r.alphaddot = (acc.x() * p.y() - acc.y() * p.x()) / l2 - 2.0 * r.ldot * r.alphadot / r.l;
  r.in_stance = false;
  return r;
}

StanceController::StanceController(const multibody::Model& model, Eigen::Vector2d foot_W, double t_td, StanceReference reference,
                                   PdGains gains, double velocity_gain, int idle_actuator)
    : model_(&model), foot_(std::move(foot_W)), t_td_(t_td), ref_(std::move(reference)), gains_(gains),
      velocity_gain_(velocity_gain), idle_(idle_actuator), data_(model) {
  assert(model.nu() - (idle_actuator >= 0 ? 1 : 0) == 2);
}

StanceOutputs StanceController::outputs(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  StanceOutputs o;
  o.y = comPolar(*model_, data_, q, qd, foot_);
  o.ref = referenceAt(ref_, t - t_td_);
  o.e = Eigen::Vector2d(o.y.l - o.ref.l, o.y.alpha - o.ref.alpha);
  o.edot = Eigen::Vector2d(o.y.ldot - o.ref.ldot, o.y.alphadot - o.ref.alphadot);
  return o;
}

bool StanceController::torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, multibody::ContactSet active,
                               Eigen::Ref<Eigen::VectorXd> u) const {
  u.setZero();
  const StanceOutputs o = outputs(t, q, qd);
  // e'' + kd e' + kp e = 0 (eq 24): ydd = ref'' - kd e' - kp e.
  const Eigen::Vector2d ydd(o.ref.lddot - gains_.kd * o.edot.x() - gains_.kp * o.e.x(),
                            o.ref.alphaddot - gains_.kd * o.edot.y() - gains_.kp * o.e.y());
  AffineAcceleration acc = affineAcceleration(*model_, data_, q, qd, active, velocity_gain_);
  const Eigen::MatrixXd J = o.y.J;
  const Eigen::VectorXd drift = o.y.drift, yddv = ydd;
  if (idle_ < 0) {
    if (!linearisingTorques(acc, J, drift, yddv, u)) {
      u.setZero();
      return false;
    }
    return true;
  }
  // The idle actuator's column out: the other two linearise the outputs, it stays at zero.
  const Eigen::Index nu = acc.Bq.cols();
  Eigen::MatrixXd B(acc.Bq.rows(), nu - 1);
  for (Eigen::Index k = 0, c = 0; k < nu; ++k)
    if (k != idle_) B.col(c++) = acc.Bq.col(k);
  acc.Bq = std::move(B);
  Eigen::VectorXd v(nu - 1);
  if (!linearisingTorques(acc, J, drift, yddv, v)) return false;
  for (Eigen::Index k = 0, c = 0; k < nu; ++k) u[k] = k == idle_ ? 0.0 : v[c++];
  return true;
}

}  // namespace slipstep::execution
