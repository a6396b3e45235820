#pragma once
// Test-side simulation of the 3-link hopper (Tamaddoni Table 1) under the tracking controllers:
// the stance on a pinned model (fixed base at the foot), the flight on a floating model, both
// integrated by Boost.Odeint (dense-output Dormand-Prince) with events located by bisection on
// the dense output. Independent of the controllers' own reduced models: this is the full
// multibody dynamics. (The project's hybrid simulator, multibody/hybrid.hpp, will replace it.)

#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/multibody/multibody.hpp>
#include <slipstep/execution/execution.hpp>

#include <boost/numeric/odeint.hpp>

#include <multibody/test_models.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace trk {

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;
namespace odeint = boost::numeric::odeint;
inline constexpr double kPi = std::numbers::pi;

using State = std::vector<double>;  // [q; qd]
using Torques = std::function<void(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> u)>;
using EventFn = std::function<double(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd)>;

inline Model pinnedModel(const Eigen::Vector2d& foot) {
  ModelSpec s = mbtest::tamaddoniSpec(BaseType::fixed);
  s.links[0].joint_position = foot;
  return Model(s);
}
inline Model floatingModel() { return Model(mbtest::tamaddoniSpec(BaseType::floating)); }

struct SegmentResult {
  double t = 0.0;
  Eigen::VectorXd q, qd;
  bool event = false;  // stopped on the event (else at t_end)
  double min_normal_force = 1e300;  // pinned stance: min over the accepted steps of the ground normal force (N)
  bool stalled = false;  // gave up after max_steps accepted steps (a stiff or singular motion)
};

// Integrates M qdd + h = B u (free, or pinned at the root) from (t0, q0, qd0) to t_end or the
// first sign change of event from >= 0 to < 0.
inline SegmentResult integrate(const Model& m, double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                               double t_end, const Torques& torques, const EventFn& event = {},
                               bool track_normal_force = false, double tol = 1e-11, int max_steps = 200000) {
  const int nv = m.nv();
  Data d(m);
  const Eigen::MatrixXd B = m.actuationMatrix();
  auto split = [nv](const State& x, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
    q = Eigen::Map<const Eigen::VectorXd>(x.data(), nv);
    qd = Eigen::Map<const Eigen::VectorXd>(x.data() + nv, nv);
  };
  auto rhs = [&](const State& x, State& dx, double t) {
    Eigen::VectorXd q, qd, u(m.nu());
    split(x, q, qd);
    torques(t, q, qd, u);
    const DynamicsStatus st = forwardDynamics(m, d, q, qd, B * u);
    (void)st;
    dx.resize(2 * nv);
    for (int i = 0; i < nv; ++i) {
      dx[i] = qd[i];
      dx[nv + i] = d.qdd[i];
    }
  };
  auto normalForce = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    Eigen::VectorXd u(m.nu());
    torques(t, q, qd, u);
    (void)forwardDynamics(m, d, q, qd, B * u);
    const Eigen::VectorXd qdd = d.qdd;
    Eigen::MatrixXd Jc(2, nv);
    centerOfMassJacobian(m, d, q, Jc);
    const Eigen::Vector2d cdd = Jc * qdd + centerOfMassJdotQd(m, d, q, qd);
    return m.totalMass() * (cdd.y() + m.gravity());
  };
  State x(2 * nv);
  for (int i = 0; i < nv; ++i) {
    x[i] = q0[i];
    x[nv + i] = qd0[i];
  }
  auto stepper = odeint::make_dense_output(tol, tol, odeint::runge_kutta_dopri5<State>());
  stepper.initialize(x, t0, 1e-4);
  SegmentResult r;
  Eigen::VectorXd q, qd;
  auto evAt = [&](double t, State& buf) {
    stepper.calc_state(t, buf);
    split(buf, q, qd);
    return event(t, q, qd);
  };
  State buf(2 * nv);
  double prev_ev = event ? event(t0, q0, qd0) : 1.0;
  for (int steps = 0; stepper.current_time() < t_end; ++steps) {
    if (steps == max_steps) {
      r.stalled = true;
      break;
    }
    if (stepper.current_time() + stepper.current_time_step() > t_end)
      stepper.initialize(stepper.current_state(), stepper.current_time(), t_end - stepper.current_time());
    const auto [ta, tb] = stepper.do_step(rhs);
    if (track_normal_force) {
      split(stepper.current_state(), q, qd);
      r.min_normal_force = std::min(r.min_normal_force, normalForce(tb, q, qd));
    }
    if (event) {
      const double ev = evAt(tb, buf);
      if (prev_ev >= 0.0 && ev < 0.0) {
        double lo = ta, hi = tb;
        for (int it = 0; it < 80 && hi - lo > 1e-14; ++it) {
          const double mid = 0.5 * (lo + hi);
          if (evAt(mid, buf) >= 0.0) lo = mid; else hi = mid;
        }
        stepper.calc_state(hi, buf);
        split(buf, r.q, r.qd);
        r.t = hi;
        r.event = true;
        return r;
      }
      prev_ev = ev;
    }
  }
  split(stepper.current_state(), r.q, r.qd);
  r.t = stepper.current_time();
  return r;
}

// Absolute (paper) angles of the 3-link: from the upward vertical, clockwise.
inline Eigen::VectorXd pinnedFromAbsolute(const Model& pinned, const Eigen::Vector3d& th) {
  return configurationFromAbsolute(pinned, th);
}

// Floating state from a pinned one (root origin = the foot, at rest).
inline void pinnedToFloating(const Eigen::Vector2d& foot, const Eigen::VectorXd& qp, const Eigen::VectorXd& qdp,
                             Eigen::VectorXd& qf, Eigen::VectorXd& qdf) {
  qf.resize(5);
  qdf.resize(5);
  qf << foot.x(), foot.y(), qp[0], qp[1], qp[2];
  qdf << 0.0, 0.0, qdp[0], qdp[1], qdp[2];
}

}  // namespace trk
