#include <slipstep/bipedal_slip/bipedal_slip_sim.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>

namespace slipstep::bipedal_slip {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::array<double, 4>;  // x, y, vx, vy (world frame)

[[noreturn]] void fail(const std::string& field, const std::string& rule) {
  throw std::invalid_argument(field + ": " + rule);
}

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

// The event functions: each fires when it crosses zero from below (g_prev < 0 <= g).
enum class Ev { fell, backwards, touchdown, takeoff_left, takeoff_right, vlo };
constexpr int kNumEv = 6;

struct Contacts {
  std::array<Eigen::Vector2d, 2> foot;
  std::array<bool, 2> on{false, false};
  [[nodiscard]] int count() const { return static_cast<int>(on[0]) + static_cast<int>(on[1]); }
  [[nodiscard]] int stance() const { return on[0] ? kSlipLeft : kSlipRight; }  // single support only
};

}  // namespace

void validateBipedalSlipParams(const BipedalSlipParams& p) {
  if (!finitePositive(p.mass)) fail("mass", "must be finite and > 0");
  if (!finitePositive(p.l0)) fail("l0", "must be finite and > 0");
  if (!finitePositive(p.k)) fail("k", "must be finite and > 0");
  if (!finitePositive(p.gravity)) fail("gravity", "must be finite and > 0");
  if (!(std::isfinite(p.angle_of_attack) && p.angle_of_attack > 0.0 && p.angle_of_attack < 0.5 * std::numbers::pi))
    fail("angle_of_attack", "must be in (0, pi/2) rad");
  if (!finitePositive(p.energy)) fail("energy", "must be finite and > 0");
}

SlipSupport slipSupport(const BipedalSlipState& s) {
  if (s.contact[0] && s.contact[1]) return SlipSupport::double_support;
  if (s.contact[0]) return SlipSupport::left;
  if (s.contact[1]) return SlipSupport::right;
  return SlipSupport::flight;
}

double bipedalSlipEnergy(const BipedalSlipParams& p, const BipedalSlipState& s) {
  return bipedalSlipEnergy(p, s.x, s.v, s.contact[0] ? &s.foot[0] : nullptr, s.contact[1] ? &s.foot[1] : nullptr);
}

std::string_view toString(SlipSimStatus s) {
  switch (s) {
    case SlipSimStatus::vlo_reached: return "vlo_reached";
    case SlipSimStatus::time_limit: return "time_limit";
    case SlipSimStatus::step_limit: return "step_limit";
    case SlipSimStatus::fell: return "fell";
    case SlipSimStatus::flight: return "flight";
    case SlipSimStatus::backwards: return "backwards";
    case SlipSimStatus::cancelled: return "cancelled";
  }
  return "unknown";
}

SlipSimulation simulateBipedalSlip(const BipedalSlipParams& p, const BipedalSlipState& initial,
                                   const SlipSimOptions& opt) {
  validateBipedalSlipParams(p);
  if (!(std::isfinite(opt.k_E) && opt.k_E >= 0.0)) fail("k_E", "must be finite and >= 0");
  const double e_d = opt.energy_desired.value_or(p.energy);
  if (!std::isfinite(e_d)) fail("energy_desired", "must be finite");
  if (!(opt.touchdown_loss >= 0.0 && opt.touchdown_loss <= 1.0)) fail("touchdown_loss", "must be in [0, 1]");
  if (!finitePositive(opt.t_max)) fail("t_max", "must be finite and > 0");
  if (!(std::isfinite(opt.record_dt) && opt.record_dt >= 0.0)) fail("record_dt", "must be finite and >= 0");
  if (!finitePositive(opt.abs_tol) || !finitePositive(opt.rel_tol)) fail("abs_tol", "tolerances must be > 0");
  if (!finitePositive(opt.event_time_tol)) fail("event_time_tol", "must be finite and > 0");
  if (!finitePositive(opt.initial_dt)) fail("initial_dt", "must be finite and > 0");
  if (!(initial.x.allFinite() && initial.v.allFinite() && std::isfinite(initial.t)))
    fail("initial", "state must be finite");
  for (int i = 0; i < 2; ++i) {
    if (!initial.contact[i]) continue;
    const std::string name = i == 0 ? "initial.foot[left]" : "initial.foot[right]";
    if (!initial.foot[i].allFinite() || std::abs(initial.foot[i].y()) > 1e-9) fail(name, "a contact foot must be on the ground y = 0");
    if ((initial.x - initial.foot[i]).norm() > p.l0 * (1.0 + 1e-12)) fail(name, "a contact leg must not be longer than l0");
  }

  const double l0 = p.l0, y_td = p.l0 * std::sin(p.angle_of_attack);
  SlipSimulation out;
  Contacts c;
  c.foot = initial.foot;
  c.on = initial.contact;

  auto hybrid = [&](double t, const State& s) {
    BipedalSlipState h;
    h.t = t;
    h.x = {s[0], s[1]};
    h.v = {s[2], s[3]};
    h.foot = c.foot;
    h.contact = c.on;
    return h;
  };
  auto footPtr = [&](int i) -> const Eigen::Vector2d* { return c.on[i] ? &c.foot[i] : nullptr; };

  State s{initial.x.x(), initial.x.y(), initial.v.x(), initial.v.y()};
  double t = initial.t;
  const double t_end = initial.t + opt.t_max;

  auto finish = [&](SlipSimStatus st, std::string why, double tf, const State& sf) {
    out.status = st;
    out.reason = std::move(why);
    out.final_state = hybrid(tf, sf);
    return out;
  };
  if (c.count() == 0) return finish(SlipSimStatus::flight, "no leg on the ground at the start", t, s);
  if (!(s[2] > 0.0)) return finish(SlipSimStatus::backwards, "forward velocity not positive at the start", t, s);

  auto rhs = [&](const State& z, State& dz, double) {
    const Eigen::Vector2d x(z[0], z[1]), v(z[2], z[3]);
    const Eigen::Vector2d a = bipedalSlipAcceleration(p, x, v, footPtr(0), footPtr(1), opt.k_E, e_d);
    dz = {z[2], z[3], a.x(), a.y()};
  };

  auto eventValue = [&](int e, const State& z) -> double {
    switch (static_cast<Ev>(e)) {
      case Ev::fell: return -z[1];
      case Ev::backwards: return -z[2];
      case Ev::touchdown: return c.count() == 1 ? y_td - z[1] : -1.0;
      case Ev::takeoff_left:
        return c.on[0] ? std::hypot(z[0] - c.foot[0].x(), z[1] - c.foot[0].y()) - l0 : -1.0;
      case Ev::takeoff_right:
        return c.on[1] ? std::hypot(z[0] - c.foot[1].x(), z[1] - c.foot[1].y()) - l0 : -1.0;
      case Ev::vlo: return c.count() == 1 ? z[0] - c.foot[c.stance()].x() : -1.0;
    }
    return -1.0;
  };

  auto record = [&](double ts, const State& z) {
    SlipSample smp;
    smp.t = ts;
    smp.x = {z[0], z[1]};
    smp.v = {z[2], z[3]};
    smp.energy = bipedalSlipEnergy(p, smp.x, smp.v, footPtr(0), footPtr(1));
    if (c.on[0]) smp.f_left = legSpringForce(p, smp.x, c.foot[0]);
    if (c.on[1]) smp.f_right = legSpringForce(p, smp.x, c.foot[1]);
    smp.support = slipSupport(hybrid(ts, z));
    out.samples.push_back(smp);
  };
  std::size_t n_sample = 0;
  auto sampleTime = [&](std::size_t n) { return initial.t + static_cast<double>(n) * opt.record_dt; };

  auto stepper = odeint::make_dense_output(opt.abs_tol, opt.rel_tol, odeint::runge_kutta_dopri5<State>());
  stepper.initialize(s, t, opt.initial_dt);
  int vlo_count = 0;
  State tmp;

  for (;;) {
    if (opt.stop.cancelled())
      return finish(SlipSimStatus::cancelled, "stopped by its caller", stepper.current_time(), stepper.current_state());
    const auto [ta, tb] = stepper.do_step(rhs);
    ++out.integrator_steps;
    const double t_hi = std::min(tb, t_end);
    const State s_a = stepper.previous_state();
    State s_hi;
    if (t_hi < tb) stepper.calc_state(t_hi, s_hi); else s_hi = stepper.current_state();

    // Earliest event in (ta, t_hi].
    int best = -1;
    double t_best = std::numeric_limits<double>::infinity();
    for (int e = 0; e < kNumEv; ++e) {
      const double ga = eventValue(e, s_a), gb = eventValue(e, s_hi);
      if (!(ga < 0.0 && gb >= 0.0)) continue;
      auto g_at = [&](double tt) { stepper.calc_state(tt, tmp); return eventValue(e, tmp); };
      std::uintmax_t iters = 200;
      const double tol = opt.event_time_tol;
      const auto r = boost::math::tools::toms748_solve(
          g_at, ta, t_hi, ga, gb, [tol](double a, double b) { return std::fabs(b - a) <= tol; }, iters);
      // The upper end has g >= 0 (past the event) unless toms748 returned a bracket with the
      // root exactly at its lower end.
      double te = r.second;
      if (g_at(te) < 0.0) te = r.first;
      if (te < t_best) { t_best = te; best = e; }
    }
    const double t_stop = best >= 0 ? t_best : t_hi;
    if (opt.record_dt > 0.0) {
      while (sampleTime(n_sample) <= t_stop) {
        const double ts = sampleTime(n_sample);
        if (ts >= ta) {
          State zs;
          stepper.calc_state(ts, zs);
          record(ts, zs);
        }
        ++n_sample;
      }
    }
    if (best < 0) {
      if (t_hi >= t_end) return finish(SlipSimStatus::time_limit, "reached t_max", t_hi, s_hi);
      continue;
    }

    State se;
    stepper.calc_state(t_best, se);
    SlipEvent ev;
    ev.before = hybrid(t_best, se);
    ev.energy_before = bipedalSlipEnergy(p, ev.before);
    switch (static_cast<Ev>(best)) {
      case Ev::fell: return finish(SlipSimStatus::fell, "CoM reached the ground", t_best, se);
      case Ev::backwards: return finish(SlipSimStatus::backwards, "forward velocity reversed", t_best, se);
      case Ev::touchdown: {
        const int leg = 1 - c.stance();
        const double y = std::min(se[1], l0);
        c.foot[leg] = {se[0] + std::sqrt(l0 * l0 - y * y), 0.0};
        c.on[leg] = true;
        if (opt.touchdown_loss > 0.0) {
          const Eigen::Vector2d d(se[0] - c.foot[leg].x(), se[1] - c.foot[leg].y());
          const Eigen::Vector2d u = d / d.norm();
          const Eigen::Vector2d v(se[2], se[3]);
          const Eigen::Vector2d vn = v.dot(u) * u;
          const Eigen::Vector2d vp = v - opt.touchdown_loss * vn;
          se[2] = vp.x();
          se[3] = vp.y();
        }
        ev.kind = SlipEventKind::touchdown;
        ev.leg = leg;
        ++out.touchdowns;
        break;
      }
      case Ev::takeoff_left:
      case Ev::takeoff_right: {
        const int leg = best == static_cast<int>(Ev::takeoff_left) ? kSlipLeft : kSlipRight;
        c.on[leg] = false;
        ev.kind = SlipEventKind::takeoff;
        ev.leg = leg;
        ++out.takeoffs;
        break;
      }
      case Ev::vlo: {
        ev.kind = SlipEventKind::vlo;
        ev.leg = c.stance();
        break;
      }
    }
    ev.after = hybrid(t_best, se);
    ev.energy_after = bipedalSlipEnergy(p, ev.after);
    if (ev.kind == SlipEventKind::vlo) {
      SlipVloCrossing vc;
      vc.t = t_best;
      vc.height = se[1] - c.foot[ev.leg].y();
      vc.velocity_angle = std::atan2(se[3], se[2]);
      vc.energy = ev.energy_after;
      vc.leg = ev.leg;
      vc.state = ev.after;
      out.vlo.push_back(vc);
    }
    if (opt.record_events) out.events.push_back(ev);
    if (ev.kind == SlipEventKind::takeoff && c.count() == 0)
      return finish(SlipSimStatus::flight, "both legs off the ground (running, not walking)", t_best, se);
    if (ev.kind == SlipEventKind::touchdown && out.touchdowns > opt.max_touchdowns)
      return finish(SlipSimStatus::step_limit, "reached max_touchdowns", t_best, se);
    if (ev.kind == SlipEventKind::vlo && opt.stop_after_vlo > 0 && ++vlo_count >= opt.stop_after_vlo)
      return finish(SlipSimStatus::vlo_reached, "reached the requested VLO crossing", t_best, se);
    if (t_best >= t_end) return finish(SlipSimStatus::time_limit, "reached t_max", t_best, se);
    stepper.initialize(se, t_best, std::max(stepper.current_time_step(), 1e-6));
  }
}

}  // namespace slipstep::bipedal_slip
