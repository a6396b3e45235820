// The hybrid simulator against independent computations: energy conservation of passive motion
// (flight and pinned stance), touch-down times of rigid drops against closed forms, impacts
// against the formula of Garofalo eq (6), lift-off against the closed-form normal force of a
// rod pivoting on its end, each fault by a constructed scenario with its time, the recording rate.
#include <slipstep/terrain/ground.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/multibody.hpp>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <boost/math/tools/toms748_solve.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace slipstep::multibody;
using namespace slipstep::io;
namespace terrain = slipstep::terrain;
constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;

std::string modelPath(const std::string& name) { return std::string(SLIPSTEP_DATA_DIR) + "/models/" + name + ".json"; }

terrain::Terrain flatGround(double h) {
  terrain::TerrainSpec s;
  s.profile = {{-1000.0, h}, {1000.0, h}};
  return terrain::Terrain(s);
}

const slipstep::multibody::Robot& tamaddoni() {
  static const slipstep::multibody::Robot m = loadModelFile(modelPath("tamaddoni3"));
  return m;
}
const slipstep::multibody::Robot& guo() {
  static const slipstep::multibody::Robot m = loadModelFile(modelPath("guo4"));
  return m;
}

// A uniform rod (1 m, 1 kg, I = 1/12 kg m^2) with point contacts at both ends "a" (frame
// origin) and "b"; floating, or pinned at (0, 1) with an actuated joint.
Model rod(BaseType base, double gravity = kG, double q_min = -1e9, double q_max = 1e9, double tau_lim = 1e9) {
  ModelSpec s;
  s.name = "rod";
  s.base = base;
  s.gravity = gravity;
  LinkSpec l;
  l.name = "rod";
  l.mass = 1.0;
  l.inertia = 1.0 / 12.0;
  l.com = Eigen::Vector2d(0.5, 0.0);
  if (base == BaseType::fixed) {
    l.joint_position = Eigen::Vector2d(0.0, 1.0);
    l.actuated = true;
    l.q_min = q_min;
    l.q_max = q_max;
    l.tau_min = -tau_lim;
    l.tau_max = tau_lim;
  }
  s.links = {l};
  s.points = {{"a", 0, Eigen::Vector2d::Zero()}, {"b", 0, Eigen::Vector2d(1.0, 0.0)}};
  ContactSpec ca, cb;
  ca.name = "a";
  ca.point = 0;
  cb.name = "b";
  cb.point = 1;
  s.contacts = {ca, cb};
  return Model(s);
}

HybridOptions tight(double t_end) {
  HybridOptions o;
  o.t_end = t_end;
  o.abs_tol = 1e-12;
  o.rel_tol = 1e-12;
  o.record_dt = 0.01;
  return o;
}

const HybridEvent* firstEvent(const HybridResult& r, HybridEventType type) {
  for (const HybridEvent& e : r.events)
    if (e.type == type) return &e;
  return nullptr;
}

// Root of f in [lo, hi] (f(lo) and f(hi) of opposite signs) to rounding.
double root(const std::function<double(double)>& f, double lo, double hi) {
  std::uintmax_t it = 200;
  const auto r = boost::math::tools::toms748_solve(f, lo, hi, boost::math::tools::eps_tolerance<double>(52), it);
  return 0.5 * (r.first + r.second);
}

// --- energy conservation ------------------------------------------------------------------------

TEST(Hybrid, FlightConservesEnergyAndTheCoMFallsWithG) {
  const Model& m = tamaddoni().model;
  const NominalPosture& p = *tamaddoni().posture("initial");
  HybridInitialState x0;
  x0.q = p.q;
  x0.q[1] += 1.0;
  x0.qd = p.qd;
  x0.qd[0] += 0.7;
  x0.qd[1] += 3.0;
  const terrain::Terrain ground = flatGround(-1000.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, tight(2.0));
  ASSERT_EQ(r.status, HybridStatus::completed) << r.message;
  EXPECT_TRUE(r.events.empty());
  Data d(m);
  const double T0 = kineticEnergy(m, d, x0.q, x0.qd), V0 = potentialEnergy(m, d, x0.q);
  const double scale = T0 + std::abs(V0);
  const Eigen::Vector2d c0 = centerOfMass(m, d, x0.q), v0 = centerOfMassVelocity(m, d, x0.q, x0.qd);
  double worst = 0.0;
  for (const HybridSample& s : r.samples) {
    worst = std::max(worst, std::abs(mechanicalEnergy(m, d, s.q, s.qd) - (T0 + V0)) / scale);
    const Eigen::Vector2d c = c0 + v0 * s.t - 0.5 * kG * s.t * s.t * Eigen::Vector2d::UnitY();
    EXPECT_LT((centerOfMass(m, d, s.q) - c).norm(), 1e-9) << s.t;
    EXPECT_EQ(s.mode, HybridMode::flight);
  }
  EXPECT_LT(worst, 1e-9);
}

// The 3-link hanging from its foot, pinned there by an active (bilateral) contact: a passive
// triple pendulum, through the simulator's constrained dynamics, drift projection included.
TEST(Hybrid, PinnedStanceConservesEnergy) {
  const Model& m = tamaddoni().model;
  const Eigen::Vector3d theta(2.5, 3.0, 3.6), rates(5.0, -4.0, 6.0);
  HybridInitialState x0;
  x0.q = configurationFromAbsolute(m, theta, Eigen::Vector2d::Zero());
  x0.qd = velocityFromAbsolute(m, rates, Eigen::Vector2d::Zero());  // the foot (root origin) at rest
  x0.active = {m.contactIndex("foot")};
  HybridOptions o = tight(2.0);
  o.contact_law = ContactLaw::bilateral;
  const terrain::Terrain ground = flatGround(-1000.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
  ASSERT_EQ(r.status, HybridStatus::completed) << r.message;
  EXPECT_EQ(r.impacts, 0);
  Data d(m);
  const double T0 = kineticEnergy(m, d, x0.q, x0.qd), V0 = potentialEnergy(m, d, x0.q);
  double worst = 0.0;
  for (const HybridSample& s : r.samples) {
    worst = std::max(worst, std::abs(mechanicalEnergy(m, d, s.q, s.qd) - (T0 + V0)) / (T0 + std::abs(V0)));
    EXPECT_LT(pointPosition(m, d, s.q, m.pointIndex("foot")).norm(), 1e-9);
    EXPECT_EQ(s.mode, HybridMode::stance);
    ASSERT_EQ(s.contact_forces.size(), 1u);
  }
  EXPECT_LT(worst, 1e-9);

  // The same chain on a fixed base (the pin is the base joint, no contact).
  ModelSpec spec = m.spec();
  spec.base = BaseType::fixed;
  const Model fixed(spec);
  HybridInitialState y0;
  y0.q = configurationFromAbsolute(fixed, theta);
  y0.qd = velocityFromAbsolute(fixed, rates);
  const HybridResult rf = simulateHybrid(fixed, slipstep::terrain::TerrainGround(ground), y0, {}, tight(2.0));
  ASSERT_EQ(rf.status, HybridStatus::completed) << rf.message;
  Data df(fixed);
  const double E0 = mechanicalEnergy(fixed, df, y0.q, y0.qd);
  const double sc = kineticEnergy(fixed, df, y0.q, y0.qd) + std::abs(potentialEnergy(fixed, df, y0.q));
  for (const HybridSample& s : rf.samples) EXPECT_LT(std::abs(mechanicalEnergy(fixed, df, s.q, s.qd) - E0) / sc, 1e-9);
  // Both describe the same pendulum: the final absolute angles agree.
  EXPECT_LT((absoluteAngles(m, r.q) - absoluteAngles(fixed, rf.q)).cwiseAbs().maxCoeff(), 1e-6);
}

// --- touch-down and impact -----------------------------------------------------------------------

TEST(Hybrid, TouchDownOfARigidDropMatchesTheClosedForm) {
  // 3-link standing straight up in the air, foot 0.5 m high, thrown up at 1 m/s: a rigid fall.
  const Model& m = tamaddoni().model;
  HybridInitialState x0;
  x0.q = configurationFromAbsolute(m, Eigen::Vector3d::Zero(), Eigen::Vector2d(0.2, 0.5));
  x0.qd = Eigen::VectorXd::Zero(m.nv());
  x0.qd[0] = 0.3;
  x0.qd[1] = 1.0;
  const terrain::Terrain ground = flatGround(0.0);
  const double t_td = (1.0 + std::sqrt(1.0 + 2.0 * kG * 0.5)) / kG;
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, tight(t_td + 1e-3));
  const HybridEvent* td = firstEvent(r, HybridEventType::touch_down);
  ASSERT_NE(td, nullptr);
  EXPECT_EQ(td->contact, m.contactIndex("foot"));
  EXPECT_NEAR(td->t, t_td, 1e-9);
}

TEST(Hybrid, TouchDownOfASpinningRodMatchesTheClosedFormAndTheImpactMatchesEq6) {
  const Model m = rod(BaseType::floating);
  const double phi0 = 0.3, w = 2.0;
  const Eigen::Vector2d a0(0.0, 2.0), va(0.4, 1.0);
  HybridInitialState x0;
  x0.q = Eigen::Vector3d(a0.x(), a0.y(), phi0);
  x0.qd = Eigen::Vector3d(va.x(), va.y(), w);
  // Closed form: the CoM on a parabola, the angle linear; ends at com -+ 0.5 (cos, sin).
  const Eigen::Vector2d c0 = a0 + 0.5 * Eigen::Vector2d(std::cos(phi0), std::sin(phi0));
  const Eigen::Vector2d vc0 = va + 0.5 * w * Eigen::Vector2d(-std::sin(phi0), std::cos(phi0));
  auto endHeight = [&](double t, double side) {
    return c0.y() + vc0.y() * t - 0.5 * kG * t * t + side * 0.5 * std::sin(phi0 + w * t);
  };
  double t_a = -1, t_b = -1;
  for (double t = 0.0; t < 2.0 && (t_a < 0 || t_b < 0); t += 1e-3) {
    if (t_a < 0 && endHeight(t + 1e-3, -1) < 0) t_a = root([&](double s) { return endHeight(s, -1); }, t, t + 1e-3);
    if (t_b < 0 && endHeight(t + 1e-3, +1) < 0) t_b = root([&](double s) { return endHeight(s, +1); }, t, t + 1e-3);
  }
  const double t_td = std::min(t_a, t_b);
  const int first = t_a < t_b ? 0 : 1;
  const terrain::Terrain ground = flatGround(0.0);
  HybridOptions o = tight(t_td + 1e-4);
  o.contact_law = ContactLaw::bilateral;  // keep the pivot: this test is about the instant
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
  ASSERT_EQ(r.status, HybridStatus::completed) << r.message;
  const HybridEvent* td = firstEvent(r, HybridEventType::touch_down);
  const HybridEvent* im = firstEvent(r, HybridEventType::impact);
  ASSERT_NE(td, nullptr);
  ASSERT_NE(im, nullptr);
  EXPECT_EQ(td->contact, first);
  EXPECT_NEAR(td->t, t_td, 1e-9);
  EXPECT_EQ(im->t, td->t);

  // After the impact the contact point is at rest ...
  Data d(m);
  const int point = m.contact(first).point;
  EXPECT_LT(pointVelocity(m, d, im->q, im->qd, point).norm(), 1e-12);
  // ... and the energy lost is the pseudo kinetic energy of the impact point (Garofalo eq 6),
  // computed here from M and J directly, and equals the kinetic energy drop.
  Eigen::MatrixXd J(2, m.nv());
  pointJacobian(m, d, im->q, point, J);
  const Eigen::MatrixXd M = crba(m, d, im->q);
  const Eigen::Vector2d v = J * im->qd_minus;
  const Eigen::Matrix2d S = J * M.ldlt().solve(J.transpose());
  const double eq6 = 0.5 * v.dot(S.ldlt().solve(v));
  EXPECT_NEAR(im->energy_lost, eq6, 1e-12 * eq6);
  EXPECT_NEAR(im->energy_lost, kineticEnergy(m, d, im->q, im->qd_minus) - kineticEnergy(m, d, im->q, im->qd), 1e-12);
  const int active[] = {first};
  EXPECT_NEAR(im->energy_lost, impactMap(m, d, im->q, im->qd_minus, active).energy_lost, 1e-13);
  EXPECT_GT(im->energy_lost, 0.0);
  EXPECT_EQ(r.mode, HybridMode::stance);
}

// --- lift-off and force faults: a rod pivoting on its end ---------------------------------------
// Uniform rod, length L, mass m, standing vertical on end "a" and tipping forward at w0: with
// c = cos(theta from the vertical) and kappa = L w0^2 / (2 g), the closed form normal force is
// N / (m g) = (3c - 1)^2 / 4 - kappa c, zero at the larger root of 9c^2 - (6 + 4 kappa) c + 1 = 0;
// the horizontal force is F = m (L/2)(cos(theta) thetaddot - sin(theta) thetadot^2) with
// thetaddot = (3g / 2L) sin(theta), thetadot^2 = w0^2 + (3g / L)(1 - c).
constexpr double kW0 = 2.0;

HybridInitialState tippingRod() {
  HybridInitialState x0;
  x0.q = Eigen::Vector3d(0.0, 0.0, kPi / 2);
  x0.qd = Eigen::Vector3d(0.0, 0.0, -kW0);  // clockwise: the top moves forward (+x)
  x0.active = {0};
  return x0;
}

double liftOffCos() {
  const double kappa = kW0 * kW0 / (2.0 * kG);
  const double b = 6.0 + 4.0 * kappa;
  return (b + std::sqrt(b * b - 36.0)) / 18.0;
}

TEST(Hybrid, LiftOffHappensWhenTheNormalForceCrossesZero) {
  const Model m = rod(BaseType::floating);
  const terrain::Terrain ground = flatGround(0.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), tippingRod(), {}, tight(0.8));
  const HybridEvent* lo = firstEvent(r, HybridEventType::lift_off);
  ASSERT_NE(lo, nullptr) << r.message;
  EXPECT_EQ(lo->contact, 0);
  // The angle at lift-off is the closed form's (cos theta = sin phi).
  EXPECT_NEAR(std::sin(lo->q[2]), liftOffCos(), 1e-9);
  // The normal force there, with the contact still held, is zero; before it was positive.
  Data d(m);
  const int held[] = {0};
  ASSERT_EQ(constrainedForwardDynamics(m, d, lo->q, lo->qd, Eigen::Vector3d::Zero(), held), DynamicsStatus::ok);
  EXPECT_NEAR(d.contact_forces[0].force_W.y(), 0.0, 1e-8);
  int stance_samples = 0;
  for (const HybridSample& s : r.samples) {
    if (s.t >= lo->t) break;
    ASSERT_EQ(s.mode, HybridMode::stance);
    EXPECT_GT(s.contact_forces[0].force_W.y(), 0.0);
    ++stance_samples;
  }
  EXPECT_GT(stance_samples, 5);
  // Closed-form normal force along the stance.
  for (const HybridSample& s : r.samples) {
    if (s.t >= lo->t) break;
    const double c = std::sin(s.q[2]), kappa = kW0 * kW0 / (2.0 * kG);
    EXPECT_NEAR(s.contact_forces[0].force_W.y() / kG, (3 * c - 1) * (3 * c - 1) / 4 - kappa * c, 1e-9);
  }
  // Released, the tip would accelerate into the ground: the closed-form horizontal force at
  // zero normal force is not zero, which only infinite friction could supply (the tipping rod
  // of the classics slips before it lifts). The simulator reports that instead of flying on.
  EXPECT_EQ(r.status, HybridStatus::fault);
  EXPECT_EQ(r.fault, FaultReason::normal_force_negative);
  EXPECT_EQ(r.t_final, lo->t);
  EXPECT_NE(r.message.find("can neither hold nor release"), std::string::npos) << r.message;
  const double c = std::sin(lo->q[2]), sn = std::cos(lo->q[2]);
  const double F = 0.5 * (c * 1.5 * kG * sn - sn * (kW0 * kW0 + 3.0 * kG * (1.0 - c)));
  EXPECT_LT(F, -1.0);  // backward: the ground held the tip from sliding forward
  EXPECT_NEAR(d.contact_forces[0].force_W.x(), F, 1e-8);
}

TEST(Hybrid, FaultNormalForceNegativeWhenTheContactIsHeld) {
  const Model m = rod(BaseType::floating);
  const terrain::Terrain ground = flatGround(0.0);
  const HybridResult free = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), tippingRod(), {}, tight(0.8));
  const HybridEvent* lo = firstEvent(free, HybridEventType::lift_off);
  ASSERT_NE(lo, nullptr);
  HybridOptions o = tight(0.8);
  o.contact_law = ContactLaw::held;
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), tippingRod(), {}, o);
  ASSERT_EQ(r.status, HybridStatus::fault);
  EXPECT_EQ(r.fault, FaultReason::normal_force_negative);
  EXPECT_EQ(r.events.back().type, HybridEventType::fault);
  EXPECT_EQ(r.events.back().contact, 0);
  EXPECT_NEAR(r.t_final, lo->t, 1e-10);
  EXPECT_NE(r.message.find("normal force"), std::string::npos) << r.message;
}

TEST(Hybrid, FaultFrictionConeAtTheClosedFormRatio) {
  const Model m = rod(BaseType::floating);
  const terrain::Terrain ground = flatGround(0.0);
  HybridOptions o = tight(0.8);
  o.mu = 0.3;
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), tippingRod(), {}, o);
  ASSERT_EQ(r.status, HybridStatus::fault);
  EXPECT_EQ(r.fault, FaultReason::friction_cone);
  const HybridEvent& f = r.events.back();
  EXPECT_EQ(f.contact, 0);
  const double c = std::sin(f.q[2]), s = std::cos(f.q[2]);  // cos and sin of theta from the vertical
  const double kappa = kW0 * kW0 / (2.0 * kG);
  const double N = kG * ((3 * c - 1) * (3 * c - 1) / 4 - kappa * c);
  const double thdd = 1.5 * kG * s, thd2 = kW0 * kW0 + 3.0 * kG * (1.0 - c);
  const double F = 0.5 * (c * thdd - s * thd2);
  EXPECT_NEAR(std::abs(F) / N, 0.3, 1e-9);
  EXPECT_LT(r.t_final, firstEvent(simulateHybrid(m, slipstep::terrain::TerrainGround(ground), tippingRod(), {}, tight(0.8)), HybridEventType::lift_off)->t);
}

TEST(Hybrid, FaultZmpOutsideTheFlatFoot) {
  const slipstep::multibody::Robot& g = guo();
  const Model& m = g.model;
  const NominalPosture& p = *g.posture("take_off");
  const int ankle = m.jointDof(m.linkIndex("shank")), knee = m.jointDof(m.linkIndex("thigh")),
            hip = m.jointDof(m.linkIndex("trunk"));
  // Hold knee and hip by PD; ramp the ankle torque until the centre of pressure leaves the sole.
  const Controller ctrl = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, HybridMode, ContactSet,
                              Eigen::Ref<Eigen::VectorXd> u) {
    u[0] = 60.0 * t;  // actuated order: shank (ankle), thigh (knee), trunk (hip)
    u[1] = -400.0 * (q[knee] - p.q[knee]) - 40.0 * qd[knee];
    u[2] = -400.0 * (q[hip] - p.q[hip]) - 40.0 * qd[hip];
    (void)ankle;
  };
  HybridInitialState x0{0.0, p.q, p.qd, p.contacts};
  HybridOptions o = tight(1.0);
  o.contact_law = ContactLaw::held;
  o.check_joint_limits = false;
  o.check_torque_limits = false;
  const terrain::Terrain ground = flatGround(0.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, ctrl, o);
  ASSERT_EQ(r.status, HybridStatus::fault) << r.message;
  EXPECT_EQ(r.fault, FaultReason::zmp_outside_foot) << r.message;
  // At the fault the centre of pressure is at the toe or the heel.
  const HybridEvent& f = r.events.back();
  Data d(m);
  Eigen::VectorXd u(3);
  ctrl(f.t, f.q, f.qd, HybridMode::stance, ContactSet(p.contacts), u);
  const Eigen::VectorXd tau = m.actuationMatrix() * u;
  ASSERT_EQ(constrainedForwardDynamics(m, d, f.q, f.qd, tau, p.contacts), DynamicsStatus::ok);
  const double cop = d.contact_forces[0].cop_offset;
  EXPECT_NEAR(std::min(std::abs(cop - 0.15), std::abs(cop + 0.05)), 0.0, 1e-9) << cop;
  EXPECT_GT(f.t, 0.05);
}

// --- state faults with closed-form times -------------------------------------------------------

TEST(Hybrid, FaultJointLimitAtTheClosedFormTime) {
  const Model m = rod(BaseType::fixed, 0.0, -1.0, 0.5);  // no gravity: q(t) = q0 + w t
  HybridInitialState x0;
  x0.q = Eigen::VectorXd::Zero(1);
  x0.qd = Eigen::VectorXd::Constant(1, 2.0);
  const terrain::Terrain ground = flatGround(-100.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, tight(1.0));
  ASSERT_EQ(r.status, HybridStatus::fault);
  EXPECT_EQ(r.fault, FaultReason::joint_limit);
  EXPECT_EQ(r.events.back().index, 0);
  EXPECT_NEAR(r.t_final, 0.25, 1e-11);
  EXPECT_NEAR(r.q[0], 0.5, 1e-10);
}

TEST(Hybrid, FaultTorqueLimitAtTheClosedFormTime) {
  const Model m = rod(BaseType::fixed, 0.0, -1e9, 1e9, 1.0);
  HybridInitialState x0;
  x0.q = Eigen::VectorXd::Zero(1);
  x0.qd = Eigen::VectorXd::Zero(1);
  const Controller ramp = [](double t, const Eigen::VectorXd&, const Eigen::VectorXd&, HybridMode, ContactSet,
                             Eigen::Ref<Eigen::VectorXd> u) { u[0] = -4.0 * t; };
  const terrain::Terrain ground = flatGround(-100.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, ramp, tight(1.0));
  ASSERT_EQ(r.status, HybridStatus::fault);
  EXPECT_EQ(r.fault, FaultReason::torque_limit);
  EXPECT_EQ(r.events.back().index, 0);
  EXPECT_NEAR(r.t_final, 0.25, 1e-11);
  EXPECT_NE(r.message.find("tau_min"), std::string::npos) << r.message;
}

TEST(Hybrid, FaultBodyBelowGroundWhenTheHeadLandsFirst) {
  // Upside down (every link pointing down from the foot), foot 1 m high: a rigid fall that the
  // head (0.3 m below the foot) ends at sqrt(2 * 0.7 / g).
  const Model& m = tamaddoni().model;
  HybridInitialState x0;
  x0.q = configurationFromAbsolute(m, Eigen::Vector3d::Constant(kPi), Eigen::Vector2d(0.0, 1.0));
  x0.qd = Eigen::VectorXd::Zero(m.nv());
  const terrain::Terrain ground = flatGround(0.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, tight(1.0));
  ASSERT_EQ(r.status, HybridStatus::fault);
  EXPECT_EQ(r.fault, FaultReason::body_below_ground);
  EXPECT_EQ(r.events.back().index, m.pointIndex("head"));
  EXPECT_NEAR(r.t_final, std::sqrt(2.0 * 0.7 / kG), 1e-9);
  EXPECT_NE(r.message.find("head"), std::string::npos) << r.message;
}

TEST(Hybrid, FaultFootNotFlatWhenTheSoleLandsTilted) {
  const slipstep::multibody::Robot& g = guo();
  const Model& m = g.model;
  HybridInitialState x0;
  x0.q = g.posture("take_off")->q;
  x0.q[2] += 0.1;  // the whole robot tilted back by 0.1 rad: the heel is lowest
  x0.q[1] += 0.3;
  x0.qd = Eigen::VectorXd::Zero(m.nv());
  Data d(m);
  forwardKinematics(m, d, x0.q);
  const double heel = d.point_W[m.pointIndex("heel")].y();
  const terrain::Terrain ground = flatGround(0.0);
  HybridOptions o = tight(1.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
  ASSERT_EQ(r.status, HybridStatus::fault) << r.message;
  EXPECT_EQ(r.fault, FaultReason::foot_not_flat);
  EXPECT_NEAR(r.t_final, std::sqrt(2.0 * heel / kG), 1e-9);
}

// --- several impacts, the recording rate ---------------------------------------------------------

// The passive 3-link hung by its foot (the ankle, a fixed-base pin) 0.244 m above flat ground
// and thrown (absolute angles (0.77, 0.73, 0.50) rad, rates (-7.18, 1.29, 5.58) rad/s): its head
// (0.3 m from the pin) strikes the ground and leaves it again at once (after the impact its
// normal force would pull: touch and go), and strikes again: 3 impacts and 2 lift-offs in 2 s
// with zero torques, the last strike pivoting the chain on its head (a four-bar). The
// same sequence at every integration tolerance from 1e-8 to 1e-12 (the motion is chaotic; this
// throw was picked for that robustness). Also the benchmark's scenario.
// (Dropping the free 3-link foot-first instead ends in a collapse, a body-part fault, and a
// no-slip contact of a tumbling chain mostly lifts off inconsistently: see the rod test.)
// Energy bookkeeping: E(t_end) + sum of impact losses = E0.
Model hangingTamaddoni() {
  ModelSpec s = tamaddoni().model.spec();
  s.base = BaseType::fixed;
  s.links[0].joint_position = Eigen::Vector2d(0.0, 0.244);
  ContactSpec head;
  head.name = "head";
  head.point = tamaddoni().model.pointIndex("head");
  s.contacts = {head};
  return Model(s);
}

TEST(Hybrid, PassiveThreeLinkStrikesTheGroundRepeatedly) {
  const Model m = hangingTamaddoni();
  HybridInitialState x0;
  x0.q = configurationFromAbsolute(m, Eigen::Vector3d(0.77, 0.73, 0.50));
  x0.qd = velocityFromAbsolute(m, Eigen::Vector3d(-7.18, 1.29, 5.58));
  HybridOptions o = tight(2.0);
  const terrain::Terrain ground = flatGround(0.0);
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
  ASSERT_EQ(r.status, HybridStatus::completed) << r.message;
  EXPECT_GE(r.impacts, 3);
  Data d(m);
  const int head = m.pointIndex("head");
  double lost = 0.0;
  int lift_offs = 0, crossings = 0;
  for (const HybridEvent& e : r.events) {
    if (e.type == HybridEventType::impact) {
      EXPECT_LT(pointVelocity(m, d, e.q, e.qd, head).norm(), 1e-10) << e.t;
      EXPECT_GE(e.energy_lost, 0.0);
    }
    if (e.type == HybridEventType::lift_off) {
      ++lift_offs;
      crossings += e.detail == "its normal force reached zero";
      const int held[] = {0};
      ASSERT_EQ(constrainedForwardDynamics(m, d, e.q, e.qd, Eigen::VectorXd::Zero(m.nv()), held), DynamicsStatus::ok);
      if (e.detail == "its normal force reached zero") EXPECT_NEAR(d.contact_forces[0].force_W.y(), 0.0, 1e-7) << e.t;
      else EXPECT_LT(d.contact_forces[0].force_W.y(), 0.0) << e.t << " " << e.detail;  // touch and go after an impact
    }
    lost += e.energy_lost;  // impacts and the (tiny) projections
  }
  EXPECT_GE(lift_offs, 2);
  (void)crossings;  // here every lift-off is a touch and go; zero crossings: the rod tests
  const double E0 = mechanicalEnergy(m, d, x0.q, x0.qd);
  const double scale = std::abs(potentialEnergy(m, d, x0.q)) + 1.0;
  EXPECT_NEAR(mechanicalEnergy(m, d, r.q, r.qd) + lost, E0, 1e-8 * scale);
  EXPECT_NEAR(r.energy_lost, lost, 1e-6 * scale);
  // Samples stay on the requested grid across the events.
  ASSERT_EQ(r.samples.size(), 201u);
  for (std::size_t k = 0; k < r.samples.size(); ++k) EXPECT_NEAR(r.samples[k].t, 0.01 * static_cast<double>(k), 1e-12);
}

TEST(Hybrid, RecordingRateIsHonoured) {
  const Model& m = tamaddoni().model;
  HybridInitialState x0;
  x0.t0 = 0.5;
  x0.q = tamaddoni().posture("initial")->q;
  x0.q[1] += 1.0;
  x0.qd = Eigen::VectorXd::Zero(m.nv());
  const terrain::Terrain ground = flatGround(-1000.0);
  for (const double dt : {0.001, 0.0137, 0.25}) {
    HybridOptions o;
    o.t_end = 1.5;
    o.record_dt = dt;
    const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
    ASSERT_EQ(r.status, HybridStatus::completed);
    const std::size_t expected = static_cast<std::size_t>(std::floor(1.0 / dt + 1e-9)) + 1;
    ASSERT_EQ(r.samples.size(), expected) << dt;
    for (std::size_t k = 0; k < r.samples.size(); ++k)
      EXPECT_NEAR(r.samples[k].t, 0.5 + dt * static_cast<double>(k), 1e-12) << dt;
  }
  HybridOptions none;
  none.t_end = 1.0;
  none.record_dt = 0.0;
  EXPECT_TRUE(simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, none).samples.empty());
}

}  // namespace

// stop_when ends the run at its crossing: a body thrown up at vy0 stops when its CoM falls
// back through its start height, at t = 2 vy0 / g (closed form), with status completed and
// the state there; the condition's first value (0 at t0, rising) does not trigger it.
TEST(Hybrid, StopConditionEndsTheRunAtItsCrossing) {
  const Model& m = tamaddoni().model;
  HybridInitialState x0;
  x0.q = configurationFromAbsolute(m, Eigen::Vector3d::Zero(), Eigen::Vector2d(0.0, 2.0));
  x0.qd = Eigen::VectorXd::Zero(m.nv());
  x0.qd[0] = 0.4;
  x0.qd[1] = 2.0;
  const terrain::Terrain ground = flatGround(-1000.0);
  Data d(m);
  const double y0 = centerOfMass(m, d, x0.q).y();
  HybridOptions o = tight(5.0);
  o.stop_when = [&m, y0](double, const Eigen::VectorXd& q, const Eigen::VectorXd&) {
    Data dd(m);
    return centerOfMass(m, dd, q).y() - y0 + 1e-12;
  };
  const HybridResult r = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
  ASSERT_EQ(r.status, HybridStatus::completed) << r.message;
  EXPECT_TRUE(r.stopped);
  EXPECT_NEAR(r.t_final, 2.0 * 2.0 / kG, 1e-9);
  EXPECT_NEAR(centerOfMass(m, d, r.q).y(), y0, 1e-9);
  EXPECT_NEAR(centerOfMassVelocity(m, d, r.q, r.qd).y(), -2.0, 1e-8);
  ASSERT_FALSE(r.samples.empty());
  EXPECT_LE(r.samples.back().t, r.t_final + 1e-12);
  // Without the condition the same run goes on to t_end.
  const HybridResult full = simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, tight(1.0));
  EXPECT_FALSE(full.stopped);
  EXPECT_NEAR(full.t_final, 1.0, 1e-12);
}
