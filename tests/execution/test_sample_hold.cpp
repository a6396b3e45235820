/// midpointHeld (control/sample_hold.hpp) against the continuous closed loop it stands for.
///
/// The independent expectation is the order of the error: a plant that holds a law's torque
/// for h follows the continuous loop to O(h) (the held torque lags by h/2); a law evaluated at
/// the predicted middle of each period follows it to O(h^2). Both loops are integrated here by
/// a hand RK4 over the model's (constrained) forward dynamics, the continuous one at a step far
/// below h, the held one with the torque fixed over each period; halving h must halve the plain
/// error and quarter the compensated one.
#include <slipstep/execution/control/sample_hold.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/data.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace slipstep;
using namespace slipstep::execution;

namespace sample_hold_test {

const multibody::Robot& robot() {
  static const multibody::Robot r = io::loadModelFile(SLIPSTEP_DATA_DIR "/models/tamaddoni3.json");
  return r;
}

// Joint PD toward sines (20 rad/s, 0.3 rad about the nominal posture): a smooth law whose torques
// change fast enough over a stance-length horizon for the hold to matter.
TorqueLaw sineLaw() {
  const multibody::Model& m = robot().model;
  const Eigen::VectorXd q0 = robot().postures.front().q;
  return [&m, q0](const SensorView& x, Eigen::Ref<Eigen::VectorXd> u) {
    int k = 0;
    for (int dof : m.actuatedDofs()) {
      const double ref = q0[dof] + 0.3 * std::sin(20.0 * x.t + k);
      u[k] = 50.0 * (ref - x.q[dof]) - 1.0 * x.qd[dof];
      ++k;
    }
  };
}

struct State {
  Eigen::VectorXd q, qd;
};

// One RK4 step of the model's dynamics with the contacts held; the torque from `torque(t, x)`.
template <class Torque>
State rk4(const multibody::Model& m, multibody::Data& d, const std::vector<int>& contacts, double t, const State& x, double dt,
          Torque torque) {
  const Eigen::MatrixXd B = m.actuationMatrix();
  auto f = [&](double ti, const State& s) {
    const Eigen::VectorXd u = torque(ti, s);
    const Eigen::VectorXd tau = B * u;
    EXPECT_EQ(multibody::constrainedForwardDynamics(m, d, s.q, s.qd, tau, multibody::ContactSet(contacts)),
              multibody::DynamicsStatus::ok);
    return State{s.qd, d.qdd};
  };
  auto add = [](const State& s, const State& k, double c) { return State{s.q + c * k.q, s.qd + c * k.qd}; };
  const State k1 = f(t, x), k2 = f(t + dt / 2, add(x, k1, dt / 2)), k3 = f(t + dt / 2, add(x, k2, dt / 2)),
              k4 = f(t + dt, add(x, k3, dt));
  return State{x.q + dt / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q), x.qd + dt / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd)};
}

Eigen::VectorXd evaluate(const TorqueLaw& law, double t, const State& s, const std::vector<int>& contacts) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(robot().model.nu());
  law(SensorView{t, s.q, s.qd, multibody::ContactSet(contacts)}, u);
  return u;
}

constexpr double kHorizon = 0.2;  // s

State start() {
  const multibody::Model& m = robot().model;
  State s{robot().postures.front().q, Eigen::VectorXd::Zero(m.nv())};
  s.qd[0] = 0.3;  // the base moving: the law's state changes over a period even without torque
  return s;
}

State continuous(const std::vector<int>& contacts) {
  const multibody::Model& m = robot().model;
  multibody::Data d(m);
  const TorqueLaw law = sineLaw();
  State x = start();
  const double dt = 1e-5;
  const int n = static_cast<int>(std::lround(kHorizon / dt));
  for (int i = 0; i < n; ++i)
    x = rk4(m, d, contacts, i * dt, x, dt, [&](double t, const State& s) { return evaluate(law, t, s, contacts); });
  return x;
}

// The torque of `law` (held or compensated) fixed over each period h, the motion by RK4 inside it.
State heldLoop(const TorqueLaw& law, double h, const std::vector<int>& contacts) {
  const multibody::Model& m = robot().model;
  multibody::Data d(m);
  State x = start();
  const int n = static_cast<int>(std::lround(kHorizon / h)), sub = 10;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd u = evaluate(law, i * h, x, contacts);
    for (int j = 0; j < sub; ++j)
      x = rk4(m, d, contacts, i * h + j * h / sub, x, h / sub, [&](double, const State&) { return u; });
  }
  return x;
}

double errorOf(const State& a, const State& b) { return (a.q - b.q).lpNorm<Eigen::Infinity>(); }

void checkOrders(const std::vector<int>& contacts) {
  const State truth = continuous(contacts);
  const double h1 = 1e-3, h2 = 5e-4;
  const double plain1 = errorOf(heldLoop(sineLaw(), h1, contacts), truth);
  const double plain2 = errorOf(heldLoop(sineLaw(), h2, contacts), truth);
  const multibody::Model& m = robot().model;
  const double mid1 = errorOf(heldLoop(midpointHeld(sineLaw(), m, contacts, h1), h1, contacts), truth);
  const double mid2 = errorOf(heldLoop(midpointHeld(sineLaw(), m, contacts, h2), h2, contacts), truth);
  std::printf("held for h: error %.3g (1 ms), %.3g (0.5 ms); midpoint: %.3g, %.3g\n", plain1, plain2, mid1, mid2);
  // First order: halving h halves the error; second order: it quarters it (ranges of +-15 %
  // for the next order's share at these h).
  EXPECT_NEAR(plain1 / plain2, 2.0, 0.3);
  EXPECT_NEAR(mid1 / mid2, 4.0, 0.6);
  EXPECT_LT(mid2, 0.1 * plain2);
}

TEST(MidpointHeld, FollowsTheContinuousLoopToSecondOrderInFlight) { checkOrders({}); }

TEST(MidpointHeld, FollowsTheContinuousLoopToSecondOrderOnAPinnedFoot) { checkOrders({0}); }

TEST(MidpointHeld, IsTheLawItselfOnAContinuousPlant) {
  const State s = start();
  const std::vector<int> none;
  const TorqueLaw law = sineLaw();
  const TorqueLaw same = midpointHeld(sineLaw(), robot().model, none, 0.0);
  EXPECT_EQ(evaluate(law, 0.013, s, none), evaluate(same, 0.013, s, none));
}

}  // namespace sample_hold_test
