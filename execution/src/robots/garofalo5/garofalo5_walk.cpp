#include <slipstep/execution/robots/garofalo5_walk.hpp>

#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/bipedal_slip/vlo_map.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace slipstep::execution::garofalo5 {
namespace {

void require(bool ok, const char* field, const char* rule) {
  if (!ok) throw std::invalid_argument(std::string(field) + ": " + rule);
}

void validate(const WalkOptions& o) {
  require(std::isfinite(o.k_E) && o.k_E >= 0.0, "k_E", "must be a finite number >= 0");
  require(std::isnan(o.energy_desired) || (std::isfinite(o.energy_desired) && o.energy_desired > 0.0),
          "energy_desired", "must be a finite number > 0 (or NaN for the SLIP's energy)");
  require(o.steps >= 1 && o.steps <= 100000, "steps", "must be in [1, 100000]");
  require(std::isfinite(o.t_max) && o.t_max > 0.0 && o.t_max <= 3600.0, "t_max", "must be in (0, 3600] s");
  require(std::isfinite(o.record_dt) && (o.record_dt <= 0.0 || o.record_dt >= 1e-4), "record_dt",
          "must be finite and >= 1e-4 s (or <= 0: no samples)");
  require(std::isfinite(o.dt) && o.dt >= kMinWalkDt && o.dt <= 0.01, "dt", "must be in [1e-6, 0.01] s");
  require(o.t_max / o.dt <= kMaxWalkIntegratorSteps, "dt", "t_max / dt must be at most 2e6 integrator steps");
  require(o.record_dt <= 0.0 || o.t_max / o.record_dt <= kMaxWalkSamples, "record_dt",
          "t_max / record_dt must be at most 1e6 samples");
  require(!std::isnan(o.mu) && o.mu >= 0.0, "mu", "must be >= 0");
  require(std::isfinite(o.fall_height) && o.fall_height > 0.0, "fall_height", "must be a finite number > 0");
  require(std::isnan(o.initial_height) || (std::isfinite(o.initial_height) && o.initial_height > 0.0),
          "initial_height", "must be > 0 (or NaN)");
  require(std::isnan(o.initial_velocity_angle) || std::isfinite(o.initial_velocity_angle), "initial_velocity_angle",
          "must be finite (or NaN)");
  for (const Push& p : o.pushes) {
    require(std::isfinite(p.t_start) && std::isfinite(p.duration) && p.duration >= 0.0, "pushes",
            "t_start must be finite and duration finite >= 0");
    require(p.force.allFinite(), "pushes", "force must be finite");
  }
  const ControlGains& g = o.gains;
  for (const double v : {g.fl_kp_swing, g.fl_kd_swing, g.fl_kp_trunk, g.fl_kd_trunk, g.mp_kp_swing, g.mp_kd_swing,
                         g.mp_kp_trunk, g.mp_kd_trunk, g.sa_m0, g.sa_kp, g.sa_kd, g.swing_clearance})
    require(std::isfinite(v) && v >= 0.0, "gains", "every gain must be a finite number >= 0");
  require(std::isfinite(g.ankle_weight) && g.ankle_weight > 0.0, "gains.ankle_weight", "must be > 0");
  require(std::isfinite(g.swing_beta_mid) && std::isfinite(g.swing_beta_end) && g.swing_beta_end > 0.0,
          "gains.swing_beta_end", "must be finite and > 0");
}

void validateSlip(const bipedal_slip::BipedalSlipParams& p) {
  require(std::isfinite(p.mass) && p.mass > 0.0, "slip.mass", "must be > 0");
  require(std::isfinite(p.l0) && p.l0 > 0.0, "slip.l0", "must be > 0");
  require(std::isfinite(p.k) && p.k > 0.0, "slip.k", "must be > 0");
  require(std::isfinite(p.angle_of_attack) && p.angle_of_attack > 0.0 && p.angle_of_attack < 1.5707963267948966,
          "slip.angle_of_attack", "must be in (0, pi/2)");
  require(std::isfinite(p.energy) && p.energy > 0.0, "slip.energy", "must be > 0");
  require(std::isfinite(p.gravity) && p.gravity > 0.0, "slip.gravity", "must be > 0");
}

using State = Eigen::Matrix<double, 10, 1>;

struct Eval {
  bool ok = false;
  ControlOutput ctrl;
  Eigen::Matrix<double, 5, 1> qdd = Eigen::Matrix<double, 5, 1>::Zero();
  std::array<Eigen::Vector2d, 2> grf{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  // left, right
};

class Walker {
 public:
  Walker(const Model& bm, const bipedal_slip::BipedalSlipParams& slip, const WalkOptions& opt)
      : bm_(bm), slip_(slip), opt_(opt), data_{multibody::Data(bm.pinned(0)), multibody::Data(bm.pinned(1))} {
    ed_ = std::isnan(opt.energy_desired) ? slip.energy : opt.energy_desired;
  }

  Eigen::Vector2d push(double t) const {
    Eigen::Vector2d f = Eigen::Vector2d::Zero();
    for (const Push& p : opt_.pushes)
      if (t >= p.t_start && t < p.t_start + p.duration) f += p.force;
    return f;
  }

  Eval evaluate(double t, const State& x) {
    Eval e;
    const multibody::Model& P = bm_.pinned(phase_.stance);
    multibody::Data& d = data_[phase_.stance];
    const Eigen::VectorXd q = x.head<5>(), qd = x.tail<5>();
    e.ctrl = computeControl(bm_, d, opt_.controller, slip_, opt_.gains, opt_.k_E, ed_, phase_, q, qd);
    if (!e.ctrl.ok) return e;
    Eigen::VectorXd tau = e.ctrl.tau;
    const Eigen::Vector2d fp = push(t);
    if (fp.squaredNorm() > 0.0) {
      Eigen::MatrixXd J(2, 5);
      pointJacobian(P, d, q, Model::kTrunkCom, J);
      tau += J.transpose() * fp;
    }
    Eigen::Vector2d front = Eigen::Vector2d::Zero();
    if (phase_.double_support) {
      const int active[1] = {0};
      if (constrainedForwardDynamics(P, d, q, qd, tau, multibody::ContactSet(active, 1)) != multibody::DynamicsStatus::ok) return e;
      front = d.lambda.head<2>();
    } else {
      if (forwardDynamics(P, d, q, qd, tau) != multibody::DynamicsStatus::ok) return e;
    }
    e.qdd = d.qdd;
    // Total ground force from the CoM acceleration: m a_G = sum grf + m g0 + push.
    const Eigen::Vector2d aG = e.ctrl.tasks.J_com * e.qdd + e.ctrl.tasks.Jdot_qd_com;
    const Eigen::Vector2d total = bm_.totalMass() * (aG + Eigen::Vector2d(0.0, bm_.gravity())) - fp;
    e.grf[phase_.stance] = total - front;
    e.grf[1 - phase_.stance] = front;
    e.ok = e.qdd.allFinite();
    return e;
  }

  bool deriv(double t, const State& x, State& dx) {
    const Eval e = evaluate(t, x);
    dx.head<5>() = x.tail<5>();
    dx.tail<5>() = e.qdd;
    return e.ok;
  }

  bool rk4(double t, const State& x, double h, State& out) {
    State k1, k2, k3, k4;
    if (!deriv(t, x, k1)) return false;
    if (!deriv(t + 0.5 * h, x + 0.5 * h * k1, k2)) return false;
    if (!deriv(t + 0.5 * h, x + 0.5 * h * k2, k3)) return false;
    if (!deriv(t + h, x + h * k3, k4)) return false;
    out = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    return out.allFinite();
  }

  // Guards: 0 touch-down (foot height), 1 VLO (CoM x over the stance foot), 2 take-off (rear leg - l0).
  // Each is "crossed" when it goes from negative to >= 0 (touch-down is negated).
  std::array<double, 3> guards(const State& x) {
    const multibody::Model& P = bm_.pinned(phase_.stance);
    multibody::Data& d = data_[phase_.stance];
    const Eigen::VectorXd q = x.head<5>();
    std::array<double, 3> g{-1.0, -1.0, -1.0};
    const Eigen::Vector2d c = centerOfMass(P, d, q);
    if (!phase_.double_support) {
      if (armed_) g[0] = -(pointPosition(P, d, q, Model::kFootSwing).y() + phase_.stance_foot_W.y());
      g[1] = (t_now_ - last_vlo_ > 0.05) ? c.x() : -1.0;
    } else {
      g[2] = c.norm() - slip_.l0;
    }
    return g;
  }

  // From the VLO state init (left stance), or, with at_vlo false, from a take-off state of leg
  // \p stance (no VLO recorded at t = 0).
  WalkResult run(const InitialState& init, bool at_vlo = true, int stance = kLeft) {
    WalkResult r;
    r.peak_torque = Eigen::VectorXd::Zero(6);
    r.min_normal_force = std::numeric_limits<double>::infinity();
    phase_ = Phase{};
    phase_.stance = stance;
    phase_.stance_foot_W = Eigen::Vector2d::Zero();
    State x;
    x << init.q, init.qd;
    phase_.swing = makeSwingSpline(bm_.pinned(stance), data_[stance], slip_, opt_.gains, init.q, init.qd);
    armed_ = false;
    double t = 0.0, ss_start = 0.0, next_record = 0.0;
    bool finishing = false;
    if (at_vlo) r.vlo.push_back({0.0, 0, init.height, init.velocity_angle, evaluate(0.0, x).ctrl.slip_energy});
    else last_vlo_ = -1.0;  // the VLO guard is armed from the start
    auto fault = [&](const std::string& what, double when) {
      r.ok = false;
      r.fault = what;
      r.fault_time = when;
      r.t_final = when;
      return r;
    };
    auto record = [&](double tt, const State& xs, const Eval& e) {
      const multibody::Model& P = bm_.pinned(phase_.stance);
      multibody::Data& d = data_[phase_.stance];
      const Eigen::VectorXd q = xs.head<5>(), qd = xs.tail<5>();
      WalkSample s;
      s.t = tt;
      s.com = e.ctrl.tasks.com_W;
      s.com_velocity = e.ctrl.tasks.com_velocity;
      s.energy = kineticEnergy(P, d, q, qd) + potentialEnergy(P, d, q) +
                 bm_.totalMass() * bm_.gravity() * phase_.stance_foot_W.y();
      s.slip_energy = e.ctrl.slip_energy;
      s.spring_left = e.ctrl.spring_left;
      s.spring_right = e.ctrl.spring_right;
      s.grf_left = e.grf[0];
      s.grf_right = e.grf[1];
      s.tau = bm_.canonicalTorques(phase_.stance, e.ctrl.tau);
      s.support = phase_.double_support ? 0 : 1 + phase_.stance;
      s.trunk = e.ctrl.tasks.trunk;
      s.swing_error = e.ctrl.tasks.xi;
      r.samples.push_back(std::move(s));
    };
    // Checks at an accepted state; returns a fault name or "".
    auto check = [&](double tt, const State& xs, const Eval& e) -> std::string {
      if (!e.ok) return "torque_non_finite";
      const multibody::Model& P = bm_.pinned(phase_.stance);
      multibody::Data& d = data_[phase_.stance];
      const Eigen::VectorXd q = xs.head<5>();
      const Eigen::Matrix<double, 6, 1> tc = bm_.canonicalTorques(phase_.stance, e.ctrl.tau);
      r.peak_torque = r.peak_torque.cwiseMax(tc.cwiseAbs());
      for (int leg = 0; leg < 2; ++leg) {
        const bool contact = leg == phase_.stance || phase_.double_support;
        if (!contact) continue;
        const Eigen::Vector2d f = e.grf[leg];
        r.min_normal_force = std::min(r.min_normal_force, f.y());
        // A foot whose virtual spring reaches its rest length unloads to zero (the take-off):
        // allow rounding there.
        if (f.y() < -1e-6 * bm_.totalMass() * bm_.gravity() && opt_.contact_faults) return "normal_force_negative";
        if (f.y() > 0.01 * bm_.totalMass() * bm_.gravity()) r.peak_friction_ratio = std::max(r.peak_friction_ratio, std::abs(f.x()) / f.y());
        if (std::abs(f.x()) > opt_.mu * f.y() + 1e-6 * bm_.totalMass() * bm_.gravity() && opt_.contact_faults)
          return "friction_cone";
      }
      const double y0 = phase_.stance_foot_W.y();
      for (const int pt : {Model::kHip, Model::kHead, Model::kKneeStance, Model::kKneeSwing})
        if (pointPosition(P, d, q, pt).y() + y0 < 0.0) return "body_below_ground";
      const double foot_y = pointPosition(P, d, q, Model::kFootSwing).y() + y0;
      if (!phase_.double_support && !armed_ && foot_y < -1e-3) return "body_below_ground";
      if (e.ctrl.tasks.com.y() < opt_.fall_height || std::abs(e.ctrl.tasks.trunk) > 1.2) return "fall";
      if (!phase_.double_support && tt - ss_start > 3.0) return "fall";
      return "";
    };

    if (opt_.record_dt > 0.0) {
      record(0.0, x, evaluate(0.0, x));
      next_record = opt_.record_dt;
    }
    const double h0 = opt_.dt;
    // Each pass advances t by dt or to an event; validate() bounds t_max / dt, and the counter
    // (with room for the events) makes the bound hold whatever the guards do.
    const auto max_passes = static_cast<std::size_t>(2.0 * opt_.t_max / opt_.dt) + 1000;
    std::size_t passes = 0;
    while (t < opt_.t_max - 1e-12) {
      if (opt_.stop.cancelled()) return fault("cancelled", t);
      if (++passes > max_passes) return fault("integrator_step_limit", t);
      const double h = std::min(h0, opt_.t_max - t);
      State xn;
      if (!rk4(t, x, h, xn)) return fault("torque_non_finite", t);
      t_now_ = t;
      const std::array<double, 3> g0 = guards(x), g1 = guards(xn);
      int which = -1;
      double s_best = h;
      State x_best = xn;
      for (int k = 0; k < 3; ++k) {
        if (!(g0[k] < 0.0 && g1[k] >= 0.0)) continue;
        double lo = 0.0, hi = h;
        State xh = xn;
        while (hi - lo > 1e-12) {
          const double mid = 0.5 * (lo + hi);
          State xm;
          if (!rk4(t, x, mid, xm)) return fault("torque_non_finite", t);
          if (guards(xm)[k] >= 0.0) { hi = mid; xh = xm; } else { lo = mid; }
        }
        if (which < 0 || hi < s_best) { which = k; s_best = hi; x_best = xh; }
      }
      t += (which >= 0) ? s_best : h;
      x = (which >= 0) ? x_best : xn;
      {
        const Eval e = evaluate(t, x);
        const std::string f = check(t, x, e);
        if (!f.empty()) return fault(f, t);
        if (opt_.record_dt > 0.0 && t >= next_record - 1e-12) {
          record(t, x, e);
          while (next_record <= t + 1e-12) next_record += opt_.record_dt;
        }
      }
      const multibody::Model& P = bm_.pinned(phase_.stance);
      multibody::Data& d = data_[phase_.stance];
      if (!phase_.double_support && !armed_ &&
          pointPosition(P, d, x.head<5>(), Model::kFootSwing).y() + phase_.stance_foot_W.y() > 0.005)
        armed_ = true;
      if (which == 0) {  // touch-down: impact (eq 5), double support
        const Eigen::VectorXd q = x.head<5>(), qd = x.tail<5>();
        const ImpactMap im = swingImpact(P, d, q, qd);
        x.tail<5>() = im.qd_plus;
        r.impacts.push_back({t, 1 - phase_.stance, im.energy_lost});
        ++r.steps_completed;
        if (opt_.progress) opt_.progress(r.steps_completed, opt_.steps);
        phase_.double_support = true;
        phase_.other_foot_W = pointPosition(P, d, q, Model::kFootSwing) + phase_.stance_foot_W;
        if (r.steps_completed >= opt_.steps) finishing = true;
        if (guards(x)[2] >= 0.0) which = 2;  // rear leg already at its rest length: no double support
      }
      if (which == 2) {  // take-off of the rear leg: the front leg becomes the pinned stance leg
        const int s = phase_.stance, o = 1 - s;
        const Eigen::Matrix<double, 5, 1> th = bm_.absoluteAngles(s, x.head<5>());
        const Eigen::Matrix<double, 5, 1> thd = bm_.absoluteRates(s, x.tail<5>());
        x.head<5>() = bm_.pinnedFromAbsolute(o, th);
        x.tail<5>() = bm_.pinnedRatesFromAbsolute(o, thd);
        phase_.stance = o;
        phase_.stance_foot_W = phase_.other_foot_W;
        phase_.double_support = false;
        phase_.swing = makeSwingSpline(bm_.pinned(o), data_[o], slip_, opt_.gains, x.head<5>(), x.tail<5>());
        armed_ = false;
        ss_start = t;
        r.takeoffs.push_back({t, o, x.head<5>(), x.tail<5>()});
      }
      if (which == 1) {  // VLO
        const Eval e = evaluate(t, x);
        const Eigen::Vector2d v = e.ctrl.tasks.com_velocity;
        last_vlo_ = t;
        r.vlo.push_back({t, r.steps_completed, e.ctrl.tasks.com.y(), std::atan2(v.y(), v.x()), e.ctrl.slip_energy});
        if (finishing) break;
      }
    }
    r.ok = true;
    r.t_final = t;
    if (!std::isfinite(r.min_normal_force)) r.min_normal_force = 0.0;
    return r;
  }

 private:
  const Model& bm_;
  const bipedal_slip::BipedalSlipParams& slip_;
  const WalkOptions& opt_;
  std::array<multibody::Data, 2> data_;
  double ed_ = 0.0;
  Phase phase_;
  bool armed_ = false;
  double t_now_ = 0.0, last_vlo_ = 0.0;
};

}  // namespace

InitialState vloInitialState(const Model& biped, const bipedal_slip::BipedalSlipParams& slip,
                             const WalkOptions& options) {
  InitialState init;
  double h = options.initial_height, a = options.initial_velocity_angle;
  if (std::isnan(h) || std::isnan(a)) {
    double fh = 0.97, fa = 0.0;
    try {
      const bipedal_slip::VloFixedPoint fp = findVloFixedPoint(slip, bipedal_slip::VloPoint{0.97, 0.0});
      if (fp.converged) {
        fh = fp.point.height;
        fa = fp.point.velocity_angle;
      }
    } catch (const std::invalid_argument&) {
      // keep the hand guess
    }
    if (std::isnan(h)) h = fh;
    if (std::isnan(a)) a = fa;
  }
  init.height = h;
  init.velocity_angle = a;
  bipedal_slip::SlipCoMState cs;
  try {
    cs = vloState(slip, bipedal_slip::VloPoint{h, a}, slip.energy);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("initial_height: no VLO state at this height and energy (") + e.what() +
                                ")");
  }
  const multibody::Model& P = biped.pinned(kLeft);
  multibody::Data d(P);
  // Guess: data/models/garofalo5.json's single_support posture (left stance).
  Eigen::Matrix<double, 5, 1> th;
  th << 0.0, 0.17453292519943295, -0.17453292519943295, 0.08726646259971647, -0.6981317007977318;
  Eigen::VectorXd q = biped.pinnedFromAbsolute(kLeft, th);
  const Eigen::Vector2d mid(0.0, options.gains.swing_clearance - h);
  Eigen::MatrixXd JG(2, 5), JF(2, 5), JT(1, 5);
  Eigen::Matrix<double, 5, 5> J;
  auto residual = [&](const Eigen::VectorXd& qq) {
    const Eigen::Vector2d c = centerOfMass(P, d, qq);
    const Eigen::Vector2d f = pointPosition(P, d, qq, Model::kFootSwing);
    Eigen::Matrix<double, 5, 1> r;
    r << c - cs.x, f - c - mid, multibody::absoluteAngles(P, qq)[2];
    return r;
  };
  for (int it = 0; it < 50; ++it) {
    const Eigen::Matrix<double, 5, 1> r = residual(q);
    if (r.lpNorm<Eigen::Infinity>() < 1e-13) break;
    centerOfMassJacobian(P, d, q, JG);
    pointJacobian(P, d, q, Model::kFootSwing, JF);
    linkAngularJacobian(P, 2, JT);
    J << JG, JF - JG, JT;
    Eigen::Matrix<double, 5, 1> dq = J.fullPivLu().solve(r);
    const double n = dq.lpNorm<Eigen::Infinity>();
    if (n > 0.2) dq *= 0.2 / n;
    q -= dq;
  }
  if (residual(q).lpNorm<Eigen::Infinity>() > 1e-10) return init;
  centerOfMassJacobian(P, d, q, JG);
  pointJacobian(P, d, q, Model::kFootSwing, JF);
  linkAngularJacobian(P, 2, JT);
  J << JG, JF - JG, JT;
  Eigen::Matrix<double, 5, 1> rhs;
  rhs << cs.v, 0.0, 0.0, 0.0;
  init.q = q;
  init.qd = J.fullPivLu().solve(rhs);
  init.ok = init.q.allFinite() && init.qd.allFinite();
  return init;
}

WalkResult simulateWalk(const multibody::Model& model, const bipedal_slip::BipedalSlipParams& slip, const WalkOptions& options) {
  validate(options);
  validateSlip(slip);
  const Model bm(model);
  const InitialState init = vloInitialState(bm, slip, options);
  if (!init.ok) {
    WalkResult r;
    r.ok = false;
    r.fault = "initial_state: no posture matches the VLO CoM state";
    r.peak_torque = Eigen::VectorXd::Zero(6);
    return r;
  }
  Walker w(bm, slip, options);
  return w.run(init);
}

WalkResult simulateWalkFrom(const multibody::Model& model, const bipedal_slip::BipedalSlipParams& slip,
                            const WalkOptions& options, const TakeoffState& start) {
  validate(options);
  validateSlip(slip);
  if (start.stance != 0 && start.stance != 1) throw std::invalid_argument("start.stance: must be 0 (left) or 1 (right)");
  if (start.q.size() != 5 || start.qd.size() != 5 || !start.q.allFinite() || !start.qd.allFinite())
    throw std::invalid_argument("start.q, start.qd: must be 5 finite pinned coordinates each");
  const Model bm(model);
  InitialState init;
  init.ok = true;
  init.q = start.q;
  init.qd = start.qd;
  Walker w(bm, slip, options);
  return w.run(init, false, start.stance);
}

}  // namespace slipstep::execution::garofalo5
