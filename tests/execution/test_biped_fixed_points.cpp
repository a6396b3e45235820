// The 5-DOF biped's own fixed points (Garofalo and Ott, section V, Figs 13-14: "a fixed point
// near, not at, the SLIP's"): Newton on the robot's return map with a central-difference
// Jacobian (the monodromy), for both controllers and the k_E values the README lists.
//
// The map: the take-off section (just after the rear leg leaves the ground, the new stance
// leg's pinned coordinates; garofalo5::simulateWalkFrom) to the next take-off, one step. The
// controller keeps no memory across that section (the swing spline is made there), and the two
// legs are the same, so the one-step map is the return map (the two-step map is checked too).
#include <slipstep/io/model_json.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/execution/robots/garofalo5_walk.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <complex>
#include <cstdio>
#include <string>

namespace biped_fixed_points {

using namespace slipstep::execution;
using slipstep::bipedal_slip::BipedalSlipParams;
using Vec = Eigen::Matrix<double, 10, 1>;

const slipstep::multibody::Robot& robot() {
  static const slipstep::multibody::Robot m =
      slipstep::io::loadModelFile(std::string(SLIPSTEP_DATA_DIR) + "/models/garofalo5.json");
  return m;
}

garofalo5::WalkOptions options(garofalo5::ControllerKind c, double k_E, int steps) {
  garofalo5::WalkOptions o;
  o.controller = c;
  o.k_E = k_E;
  o.steps = steps;
  o.record_dt = 0.0;
  return o;
}

Vec stateOf(const garofalo5::TakeoffState& s) {
  Vec x;
  x << s.q, s.qd;
  return x;
}

// One step of the return map from x (stance leg 0); ok false when the walk faults.
struct Step {
  bool ok = false;
  Vec next = Vec::Zero();
  garofalo5::WalkResult walk;
};
Step step(const Vec& x, const garofalo5::WalkOptions& o, int steps = 1) {
  garofalo5::TakeoffState s;
  s.q = x.head<5>();
  s.qd = x.tail<5>();
  garofalo5::WalkOptions oo = o;
  oo.steps = steps;
  Step r;
  r.walk = garofalo5::simulateWalkFrom(robot().model, BipedalSlipParams{}, oo, s);
  r.ok = r.walk.ok && static_cast<int>(r.walk.takeoffs.size()) >= steps;
  if (r.ok) r.next = stateOf(r.walk.takeoffs[static_cast<std::size_t>(steps - 1)]);
  return r;
}

Eigen::Matrix<double, 10, 10> monodromy(const Vec& x, const garofalo5::WalkOptions& o, double h, bool& ok) {
  Eigen::Matrix<double, 10, 10> J;
  ok = true;
  for (int k = 0; k < 10; ++k) {
    Vec xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const Step a = step(xp, o), b = step(xm, o);
    ok = ok && a.ok && b.ok;
    J.col(k) = (a.next - b.next) / (2 * h);
  }
  return J;
}

struct FixedPoint {
  garofalo5::ControllerKind controller{};
  double k_E = 0.0;
  bool ok = false;
  Vec x = Vec::Zero();
  double residual = 0.0;
  int iterations = 0;
  Eigen::VectorXcd eigenvalues;  // by decreasing modulus
};

FixedPoint fixedPoint(garofalo5::ControllerKind c, double k_E) {
  FixedPoint fp;
  fp.controller = c;
  fp.k_E = k_E;
  const garofalo5::WalkOptions o = options(c, k_E, 12);
  // Start: the take-off after 12 steps of a walk from the SLIP's VLO fixed point.
  const garofalo5::WalkResult w = garofalo5::simulateWalk(robot().model, BipedalSlipParams{}, o);
  if (!w.ok || w.takeoffs.size() < 2) return fp;
  Vec x = stateOf(w.takeoffs.back());
  // (A right-leg take-off serves as a left one: the two legs share coordinates and parameters.)
  Step s = step(x, o);
  if (!s.ok) return fp;
  Vec f = s.next - x;
  for (; fp.iterations < 12 && f.norm() > 1e-10; ++fp.iterations) {
    // Newton's Jacobian by forward differences (half the walks of the monodromy's central ones).
    Eigen::Matrix<double, 10, 10> J;
    for (int k = 0; k < 10; ++k) {
      Vec xp = x;
      xp[k] += 1e-7;
      const Step a = step(xp, o);
      if (!a.ok) return fp;
      J.col(k) = (a.next - s.next) / 1e-7;
    }
    const Vec dx = (J - Eigen::Matrix<double, 10, 10>::Identity()).fullPivLu().solve(-f);
    double a = 1.0;
    Step sn = step(x + dx, o);
    while ((!sn.ok || (sn.next - x - dx).norm() >= f.norm()) && a > 1e-4) {
      a *= 0.5;
      sn = step(x + a * dx, o);
    }
    if (!sn.ok || (sn.next - x - a * dx).norm() >= f.norm()) break;
    x += a * dx;
    s = sn;
    f = sn.next - x;
  }
  fp.x = x;
  fp.residual = f.norm();
  bool ok = false;
  const Eigen::Matrix<double, 10, 10> J = monodromy(x, o, 1e-6, ok);
  if (!ok) return fp;
  Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(J).eigenvalues();
  std::sort(ev.data(), ev.data() + ev.size(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return std::abs(a) > std::abs(b);
  });
  fp.eigenvalues = ev;
  fp.ok = true;
  return fp;
}

// Computed once: the six fixed points (about 3 s each).
const std::vector<FixedPoint>& fixedPoints() {
  static const std::vector<FixedPoint> all = [] {
    std::vector<FixedPoint> v;
    for (const auto c : {garofalo5::ControllerKind::feedback_linearisation, garofalo5::ControllerKind::multi_priority})
      for (const double k_E : {2.0, 5.0, 10.0}) v.push_back(fixedPoint(c, k_E));
    return v;
  }();
  return all;
}

struct Expected {
  double height, angle;  // VLO crossing of the fixed point's step (m, rad)
  double largest;        // largest |eigenvalue|
  double real_mode;      // the real eigenvalue after the complex pair
};

}  // namespace biped_fixed_points


TEST(BipedFixedPoints, NewtonOnTheReturnMapForBothControllersAndThreeGains) {
  using namespace biped_fixed_points;
  // The README's walking table, "robot fixed points" (FL then MP, k_E 2, 5, 10).
  const Expected expected[6] = {{0.9704, 0.1077, 0.932, 0.556}, {0.9736, 0.1330, 0.796, 0.227}, {0.9749, 0.1455, 0.710, 0.043},
                                {0.9752, 0.0496, 1.019, 0.295}, {0.9800, 0.0585, 0.951, 0.084}, {0.9820, 0.0676, 0.935, -0.009}};
  const auto& fps = fixedPoints();
  ASSERT_EQ(fps.size(), 6u);
  for (std::size_t i = 0; i < fps.size(); ++i) {
    const FixedPoint& fp = fps[i];
    const Expected& e = expected[i];
    SCOPED_TRACE(testing::Message() << "controller " << static_cast<int>(fp.controller) << ", k_E " << fp.k_E);
    ASSERT_TRUE(fp.ok);
    EXPECT_LT(fp.residual, 1e-9);
    const garofalo5::WalkOptions o = options(fp.controller, fp.k_E, 2);
    // The one-step map is the return map: two steps (left, then right stance) close as well.
    const Step two = step(fp.x, o, 2);
    ASSERT_TRUE(two.ok);
    EXPECT_LT((two.next - fp.x).norm(), 1e-9);
    ASSERT_GE(two.walk.vlo.size(), 2u);
    EXPECT_NEAR(two.walk.vlo[0].height, e.height, 5e-5);
    EXPECT_NEAR(two.walk.vlo[0].velocity_angle, e.angle, 5e-5);
    EXPECT_NEAR(two.walk.vlo[1].height, two.walk.vlo[0].height, 1e-9);
    // The monodromy's eigenvalues: a complex pair, then one real, then the controller's
    // near-zero directions (the outputs it drives whatever the state); at two difference steps.
    const Eigen::VectorXcd ev = fp.eigenvalues;
    bool ok = false;
    const Eigen::Matrix<double, 10, 10> J5 = monodromy(fp.x, o, 1e-5, ok);
    ASSERT_TRUE(ok);
    Eigen::VectorXcd ev5 = Eigen::EigenSolver<Eigen::MatrixXd>(J5).eigenvalues();
    std::sort(ev5.data(), ev5.data() + ev5.size(), [](const std::complex<double>& a, const std::complex<double>& b) {
      return std::abs(a) > std::abs(b);
    });
    EXPECT_NEAR(std::abs(ev5[0]), std::abs(ev[0]), 1e-3);
    EXPECT_NEAR(std::abs(ev[0]), e.largest, 5e-4);
    EXPECT_GT(std::abs(ev[0].imag()), 0.5);
    EXPECT_NEAR(std::abs(ev[1]), std::abs(ev[0]), 1e-9);
    EXPECT_NEAR(ev[2].real(), e.real_mode, 5e-3);
    EXPECT_LT(std::abs(ev[4]), 0.02);
    std::printf("  %s k_E %4.1f: VLO (%.5f m, %.5f rad), |P(x) - x| %.1e after %d iterations, eigenvalues", fp.controller == garofalo5::ControllerKind::feedback_linearisation ? "FL" : "MP",
                fp.k_E, two.walk.vlo[0].height, two.walk.vlo[0].velocity_angle, fp.residual, fp.iterations);
    for (int k = 0; k < 4; ++k) std::printf(" (%.4f%+.4fi)", ev[k].real(), ev[k].imag());
    std::printf(", largest |.| %.4f\n", std::abs(ev[0]));
  }
}

TEST(BipedFixedPoints, TheFlFixedPointAttractsOnlyCloseByTheWalkEndsOnAFiveStepCycle) {
  using namespace biped_fixed_points;
  const FixedPoint fp = fixedPoint(garofalo5::ControllerKind::feedback_linearisation, 5.0);  // |eigenvalues| <= 0.796
  ASSERT_TRUE(fp.ok);
  const garofalo5::WalkOptions o20 = options(fp.controller, fp.k_E, 20);
  // An error of 1e-5 in every coordinate decays (20 steps: below a tenth of it) ...
  {
    const Vec x0 = fp.x + Vec::Constant(1e-5);
    const Step s = step(x0, o20, 20);
    ASSERT_TRUE(s.ok);
    EXPECT_LT((s.next - fp.x).norm(), 0.1 * (x0 - fp.x).norm());
  }
  // ... one of 1e-4 does not: the map is not smooth there (the next touch-down comes 0.56 ms
  // later than the linear trend, about one 0.5 ms integrator step; 0.13 ms at 0.25 and 0.1 ms
  // steps), and the state lands 1e-2 away, on the cycle below.
  {
    const Vec x0 = fp.x + Vec::Constant(1e-4);
    const Step one = step(x0, options(fp.controller, fp.k_E, 1));
    ASSERT_TRUE(one.ok);
    EXPECT_GT((one.next - fp.x).norm(), 1e-2);
    const Step s = step(x0, o20, 20);
    ASSERT_TRUE(s.ok);
    EXPECT_GT((s.next - fp.x).norm(), 1e-3);
  }
  // The 100-step walk from the SLIP's VLO fixed point (the README's settled gait) ends on a cycle
  // of five steps around the fixed point, not on it.
  const garofalo5::WalkResult w = garofalo5::simulateWalk(robot().model, BipedalSlipParams{}, options(fp.controller, fp.k_E, 100));
  ASSERT_TRUE(w.ok);
  ASSERT_GE(w.takeoffs.size(), 99u);
  double period5 = 0.0, period1 = 1e300, nearest = 1e300;
  for (std::size_t i = 80; i + 5 < w.takeoffs.size(); ++i) {
    const Vec x = stateOf(w.takeoffs[i]);
    period5 = std::max(period5, (stateOf(w.takeoffs[i + 5]) - x).norm());
    period1 = std::min(period1, (stateOf(w.takeoffs[i + 1]) - x).norm());
    nearest = std::min(nearest, (x - fp.x).norm());
  }
  EXPECT_LT(period5, 1e-5);
  EXPECT_GT(period1, 1e-3);
  EXPECT_GT(nearest, 4e-3);
  std::printf("  FL k_E 5 from the SLIP's VLO: take-offs 80-98 repeat every 5 steps to %.1e, neighbours differ by >= %.1e, "
              "nearest to the fixed point %.1e\n", period5, period1, nearest);
}
