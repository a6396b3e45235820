#include <slipstep/dynamics/slip_integrator.hpp>

#include <array>
#include <cmath>
#include <utility>

#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>

namespace slipstep::dynamics {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::array<double, 4>;  // x, y, vx, vy (world frame)

struct EventHit {
  bool hit = false;
  double t = 0.0;
  State x{};
  std::size_t steps = 0;
};

// Integrates `sys` from (x0, t0) until event(x) crosses zero from below, locating the
// crossing on the dense output to opt.event_time_tol. `abort(x)` stops the run early
// (hit = false). Gives up after `t_max`.
template <class System, class Event, class Abort>
EventHit integrateToEvent(System sys, const State& x0, double t0, double t_max, Event event,
                          Abort abort, const IntegratorOptions& opt, JumpPhase phase) {
  auto observe = [&](double t, const State& x) {
    if (opt.observer) opt.observer(phase, t, FlightState{x[0], x[1], x[2], x[3]});
  };
  observe(t0, x0);
  auto stepper = odeint::make_dense_output(opt.abs_tol, opt.rel_tol,
                                           odeint::runge_kutta_dopri5<State>());
  stepper.initialize(x0, t0, opt.initial_dt);
  EventHit out;
  double g_prev = event(x0);
  while (stepper.current_time() < t_max) {
    stepper.do_step(sys);
    ++out.steps;
    const State& xc = stepper.current_state();
    const double g_cur = event(xc);
    if (g_prev < 0.0 && g_cur >= 0.0) {
      State tmp;
      auto g_at = [&](double t) { stepper.calc_state(t, tmp); return event(tmp); };
      const double ta = stepper.previous_time(), tb = stepper.current_time();
      std::uintmax_t iters = 100;
      const double tol = opt.event_time_tol;
      auto r = boost::math::tools::toms748_solve(
          g_at, ta, tb, g_prev, g_cur,
          [tol](double a, double b) { return std::fabs(b - a) <= tol; }, iters);
      out.hit = true;
      out.t = 0.5 * (r.first + r.second);
      stepper.calc_state(out.t, out.x);
      observe(out.t, out.x);
      return out;
    }
    observe(stepper.current_time(), xc);
    if (abort(xc)) return out;
    g_prev = g_cur;
  }
  return out;
}

}  // namespace

NumericalJump integrateJump(const SlipParams& p, const ApexState& apex, double alpha_td,
                            double h, const ActuatorLaw& law, const StanceEnd& end,
                            const IntegratorOptions& opt) {
  NumericalJump out;
  const double g = p.g(), k = p.kOverM(), l0 = p.l0();
  const double y_td = h + l0 * std::sin(alpha_td);
  if (!(apex.y > y_td)) {
    out.status = IntegrationStatus::apex_too_low;
    out.reason = "apex is below the touch-down height";
    return out;
  }
  auto ballistic = [g](const State& x, State& dx, double) {
    dx = {x[2], x[3], 0.0, -g};
  };
  auto never = [](const State&) { return false; };

  // Descent: until y falls to the touch-down height.
  const State apex_state{apex.x, apex.y, apex.vx, 0.0};
  const EventHit d = integrateToEvent(
      ballistic, apex_state, 0.0, 1e3, [y_td](const State& x) { return y_td - x[1]; }, never,
      opt, JumpPhase::descent);
  out.steps += d.steps;
  out.t_descent = d.t;
  out.touchdown = {d.x[0], d.x[1], d.x[2], d.x[3]};
  const double xf = d.x[0] + l0 * std::cos(alpha_td);
  out.foothold = {xf, h};

  // Stance: point mass on a leg of spring (k/m) in series with the actuator law.
  auto sample = [&](const State& x, double t) {
    StanceSample s;
    const double px = x[0] - xf, py = x[1] - h;
    s.t = t;
    s.l = std::hypot(px, py);
    s.alpha = std::atan2(py, -px);
    s.ldot = (px * x[2] + py * x[3]) / s.l;
    s.alphadot = (x[2] * py - x[3] * px) / (s.l * s.l);
    s.x = x[0]; s.y = x[1]; s.vx = x[2]; s.vy = x[3];
    return s;
  };
  auto stance = [&](const State& x, State& dx, double t) {
    const StanceSample s = sample(x, t);
    const double f = k * (l0 + law(s) - s.l);  // spring force / m along the leg
    const double ex = (x[0] - xf) / s.l, ey = (x[1] - h) / s.l;
    dx = {x[2], x[3], f * ex, f * ey - g};
  };
  auto end_event = [&](const State& x) {
    const double px = x[0] - xf, py = x[1] - h;
    return end.kind == StanceEnd::Kind::angle ? std::atan2(py, -px) - end.value
                                              : std::hypot(px, py) - end.value;
  };
  bool fell = false;
  auto fallen = [&](const State& x) {
    fell = x[1] - h <= 0.0 || std::hypot(x[0] - xf, x[1] - h) <= 0.0;
    return fell;
  };
  const EventHit s = integrateToEvent(stance, d.x, 0.0, opt.max_stance_time, end_event,
                                      fallen, opt, JumpPhase::stance);
  out.steps += s.steps;
  if (!s.hit) {
    out.status = fell ? IntegrationStatus::fell : IntegrationStatus::no_takeoff;
    out.reason = fell ? "the body reached the ground during stance"
                      : "the stance did not end within max_stance_time";
    return out;
  }
  out.t_stance = s.t;
  out.takeoff = {s.x[0], s.x[1], s.x[2], s.x[3]};
  out.alpha_to = std::atan2(s.x[1] - h, -(s.x[0] - xf));
  out.l_to = std::hypot(s.x[0] - xf, s.x[1] - h);
  if (!(s.x[3] > 0.0)) {
    out.status = IntegrationStatus::no_apex;
    out.reason = "the body left the ground moving down";
    return out;
  }

  // Ascent: until the vertical speed reaches zero.
  const EventHit a = integrateToEvent(
      ballistic, s.x, 0.0, 1e3, [](const State& x) { return -x[3]; }, never, opt,
      JumpPhase::ascent);
  out.steps += a.steps;
  out.t_ascent = a.t;
  out.next_apex = {a.x[0], a.x[1], a.x[2]};
  return out;
}

NumericalJump integratePassiveJump(const SlipParams& p, const ApexState& apex, double alpha_td,
                                   double h, const IntegratorOptions& opt) {
  return integrateJump(
      p, apex, alpha_td, h, [](const StanceSample&) { return 0.0; },
      {StanceEnd::Kind::leg_length, p.l0()}, opt);
}

}  // namespace slipstep::dynamics
