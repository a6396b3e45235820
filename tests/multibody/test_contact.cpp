// Contacts: constrained forward dynamics (constraint acceleration, Newton-Euler balance of the
// whole robot), impacts (Garofalo eq 5-6), flat-foot centre of pressure, double support,
// contact checks and the singular / oversized active-set statuses.
#include "test_models.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <array>

namespace mbtest {
namespace {

struct Case {
  std::string name;
  Model model;
  std::vector<int> active;
};

std::vector<Case> contactCases() {
  std::vector<Case> cs;
  const Model tf(tamaddoniSpec(BaseType::floating));
  cs.push_back({"tamaddoni point foot", tf, {tf.contactIndex("foot")}});
  const Model guo(guoSpec());
  cs.push_back({"guo flat foot", guo, {guo.contactIndex("sole")}});
  cs.push_back({"guo toe", guo, {guo.contactIndex("toe")}});
  cs.push_back({"guo heel", guo, {guo.contactIndex("heel")}});
  const Model gf(garofaloFloatingSpec());
  cs.push_back({"garofalo single support", gf, {gf.contactIndex("foot_l")}});
  cs.push_back({"garofalo double support", gf, {gf.contactIndex("foot_l"), gf.contactIndex("foot_r")}});
  const Model gx(garofaloFixedSpec());
  cs.push_back({"garofalo fixed + swing foot", gx, {gx.contactIndex("foot_r")}});
  return cs;
}

// Whole-robot Newton-Euler with the independent CoM quantities: m a_com = sum f + m g, and
// dL_com/dt = sum (p_k - c) x f_k + moments, L's rate by central differences along the motion.
TEST(Contact, ConstrainedDynamicsHoldsTheContactAndBalancesForces) {
  std::mt19937 rng(20);
  std::normal_distribution<double> nd(0.0, 5.0);
  for (const Case& c : contactCases()) {
    const Model& m = c.model;
    Data d(m), dd(m);
    Eigen::MatrixXd Jc(2, m.nv());
    for (int s = 0; s < 10; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(m.nu(), [&] { return nd(rng); });
      const Eigen::VectorXd tau = m.actuationMatrix() * u;
      ASSERT_EQ(constrainedForwardDynamics(m, d, q, qd, tau, c.active), DynamicsStatus::ok) << c.name;
      const Eigen::VectorXd qdd = d.qdd;
      const int rows = d.constraint_rows;
      const Eigen::VectorXd lambda = d.lambda;
      const std::vector<ContactForce> forces = d.contact_forces;
      // Constraint acceleration J qdd + Jdot qd = 0, with J and Jdot qd from the point functions.
      for (const int ci : c.active) {
        const int pt = m.contact(ci).point;
        pointJacobian(m, dd, q, pt, Jc);
        EXPECT_LT((Jc * qdd + pointJdotQd(m, dd, q, qd, pt)).norm(), 1e-9 * (1.0 + qdd.norm())) << c.name;
      }
      // Equations of motion residual.
      ASSERT_EQ(contactJacobian(m, dd, q, c.active), rows);
      const Eigen::VectorXd res = crba(m, dd, q) * qdd + nonLinearEffects(m, dd, q, qd) - tau -
                                  dd.J.topRows(rows).transpose() * lambda;
      EXPECT_LT(res.norm(), 1e-9 * (1.0 + tau.norm() + lambda.norm())) << c.name;
      if (!m.floatingBase()) continue;  // the pin's reaction is not among the contact forces
      // CoM acceleration J_com qdd + Jdot_com qd (both checked against finite differences).
      Eigen::MatrixXd Jcom(2, m.nv());
      centerOfMassJacobian(m, dd, q, Jcom);
      const Eigen::Vector2d a_com = Jcom * qdd + centerOfMassJdotQd(m, dd, q, qd);
      const double e = 1e-4;
      const Eigen::VectorXd qp = q + e * qd + 0.5 * e * e * qdd, qm = q - e * qd + 0.5 * e * e * qdd;
      Eigen::Vector2d F = Eigen::Vector2d(0.0, -m.gravity() * m.totalMass());
      const Eigen::Vector2d com = centerOfMass(m, dd, q);
      double torque = 0.0;
      for (const ContactForce& f : forces) {
        F += f.force_W;
        torque += (f.reference_W - com).x() * f.force_W.y() - (f.reference_W - com).y() * f.force_W.x() + f.moment;
      }
      EXPECT_LT((m.totalMass() * a_com - F).norm(), 1e-9 * (1.0 + F.norm())) << c.name;
      const Eigen::VectorXd qdp = qd + e * qdd, qdm = qd - e * qdd;
      const double Ldot = (angularMomentumAboutCom(m, dd, qp, qdp) - angularMomentumAboutCom(m, dd, qm, qdm)) / (2 * e);
      EXPECT_NEAR(Ldot, torque, 1e-5 * (1.0 + std::abs(torque) + qdd.squaredNorm() * 1e-4)) << c.name;
    }
  }
}

// Several generalised forces at one state share the factorisation: each column is bit for bit
// the single solve of its own tau (a controller's affine map relies on it: the reports and
// campaigns must not change with the batching), for every contact case, none, and Baumgarte.
TEST(Contact, ManyTorquesAtOneStateEqualOneSolveEach) {
  std::mt19937 rng(21);
  std::normal_distribution<double> nd(0.0, 5.0);
  std::vector<Case> cases = contactCases();
  cases.push_back({"tamaddoni flight", Model(tamaddoniSpec(BaseType::floating)), {}});
  for (const Case& c : cases) {
    const Model& m = c.model;
    Data d(m), dd(m);
    for (int s = 0; s < 5; ++s) {
      Eigen::VectorXd q, qd;
      randomState(m, rng, q, qd);
      const Eigen::MatrixXd taus = Eigen::MatrixXd::NullaryExpr(m.nv(), 4, [&] { return nd(rng); });
      for (const double gain : {0.0, 10.0}) {
        Eigen::MatrixXd qdd;
        ASSERT_EQ(constrainedForwardDynamicsMany(m, d, q, qd, taus, c.active, gain, qdd), DynamicsStatus::ok) << c.name;
        ASSERT_EQ(qdd.cols(), taus.cols());
        for (Eigen::Index j = 0; j < taus.cols(); ++j) {
          const Eigen::VectorXd tau = taus.col(j);
          ASSERT_EQ(constrainedForwardDynamics(m, dd, q, qd, tau, c.active, gain), DynamicsStatus::ok) << c.name;
          for (Eigen::Index i = 0; i < qdd.rows(); ++i) EXPECT_EQ(qdd(i, j), dd.qdd[i]) << c.name << " column " << j;
        }
        // The last column's multipliers and forces are left in data, as one solve leaves them.
        ASSERT_EQ(d.lambda.size(), dd.lambda.size());
        for (Eigen::Index i = 0; i < d.lambda.size(); ++i) EXPECT_EQ(d.lambda[i], dd.lambda[i]) << c.name;
        ASSERT_EQ(d.contact_forces.size(), dd.contact_forces.size()) << c.name;
      }
    }
  }
}

TEST(Contact, BaumgarteGainDampsConstraintVelocityDrift) {
  const Model m(garofaloFloatingSpec());
  Data d(m);
  std::mt19937 rng(21);
  Eigen::VectorXd q, qd;
  randomState(m, rng, q, qd);
  const std::array<int, 1> active{0};
  ASSERT_EQ(constrainedForwardDynamics(m, d, q, qd, Eigen::VectorXd::Zero(m.nv()), active, 10.0), DynamicsStatus::ok);
  const Eigen::VectorXd qdd = d.qdd;
  contactJacobian(m, d, q, qd, active);
  const Eigen::Vector2d Jqd = d.J.topRows(2) * qd;
  EXPECT_LT((d.J.topRows(2) * qdd + d.Jdot_qd.head<2>() + 10.0 * Jqd).norm(), 1e-9 * (1.0 + qdd.norm()));
}

// Random pre-impact states of the 3-, 4- and 5-link models: the contact stops, the impulse
// changes momentum (M dqd = J^T impulse), and the energy lost is 1/2 v^T (J M^-1 J^T)^-1 v,
// v = J qd- (Garofalo eq 6), with M^-1 formed here by a plain inverse.
TEST(Contact, ImpactStopsTheContactAndLosesGarofaloEnergy) {
  std::mt19937 rng(22);
  for (const Case& c : contactCases()) {
    const Model& m = c.model;
    Data d(m), dd(m);
    for (int s = 0; s < 10; ++s) {
      Eigen::VectorXd q, qdm;
      randomState(m, rng, q, qdm);
      const ImpactResult r = impactMap(m, d, q, qdm, c.active);
      ASSERT_EQ(r.status, DynamicsStatus::ok) << c.name;
      const int rows = contactJacobian(m, dd, q, c.active);
      const Eigen::MatrixXd J = dd.J.topRows(rows);
      EXPECT_LT((J * r.qd_plus).norm(), 1e-10 * (1.0 + qdm.norm())) << c.name;
      for (const int ci : c.active)
        EXPECT_LT(pointVelocity(m, dd, q, r.qd_plus, m.contact(ci).point).norm(), 1e-10 * (1.0 + qdm.norm()));
      const Eigen::MatrixXd M = crba(m, dd, q);
      EXPECT_LT((M * (r.qd_plus - qdm) - J.transpose() * r.impulse).norm(), 1e-9 * (1.0 + r.impulse.norm()));
      const Eigen::VectorXd v = J * qdm;
      const double expected = 0.5 * v.dot((J * M.inverse() * J.transpose()).inverse() * v);
      EXPECT_NEAR(r.energy_lost, expected, 1e-9 * (1.0 + expected)) << c.name;
      EXPECT_GE(r.energy_lost, 0.0);
      EXPECT_NEAR(r.energy_lost, kineticEnergy(m, dd, q, qdm) - kineticEnergy(m, dd, q, r.qd_plus), 1e-9 * (1.0 + expected));
      ASSERT_EQ(r.contact_impulses.size(), c.active.size());
      EXPECT_LT((r.contact_impulses[0].force_W - r.impulse.head<2>()).norm(), 1e-15);
    }
  }
}

// Guo hopper standing on its flat foot, motionless, joints holding gravity (tau = g on the
// actuated joints). Statics: the ground carries the weight and its centre of pressure is under
// the CoM; both are computed here from the model's CoM, independently of the contact solve.
TEST(Contact, FlatFootCentreOfPressureUnderTheComWhenBalanced) {
  const Model m(guoSpec());
  Data d(m), dd(m);
  const int sole = m.contactIndex("sole");
  const std::array<int, 1> active{sole};
  // Foot flat at x = 0.2 on the ground, shank forward-leaning, knee bent, trunk upright-ish.
  auto posture = [](double shank, double knee, double hip) {
    Eigen::VectorXd q(6);
    q << 0.2, 0.0, 0.0, shank, knee, hip;
    return q;
  };
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(6);
  for (const auto& [q, inside] : {std::pair{posture(1.5, 0.0, 0.0), true}, std::pair{posture(1.6, -0.3, 0.15), true},
                                   std::pair{posture(1.3, -0.6, 0.3), false}, std::pair{posture(2.0, 0.0, 0.0), false}}) {
    Eigen::VectorXd tau = gravityForces(m, dd, q);
    tau.head<3>().setZero();  // the floating base is unactuated
    ASSERT_EQ(constrainedForwardDynamics(m, d, q, qd, tau, active), DynamicsStatus::ok);
    EXPECT_LT(d.qdd.norm(), 1e-9);
    const ContactForce f = d.contact_forces.at(0);
    const Eigen::Vector2d com = centerOfMass(m, dd, q);
    EXPECT_NEAR(f.force_W.x(), 0.0, 1e-9);
    EXPECT_NEAR(f.force_W.y(), m.totalMass() * m.gravity(), 1e-9);
    // CoP from the wrench: the point on the sole about which the contact moment vanishes.
    const double x_cop = f.reference_W.x() + f.moment / f.force_W.y();
    EXPECT_NEAR(x_cop, com.x(), 1e-10);
    EXPECT_NEAR(f.cop_W.x(), com.x(), 1e-10);
    EXPECT_NEAR(f.cop_W.y(), 0.0, 1e-15);
    EXPECT_NEAR(f.cop_offset, com.x() - 0.2, 1e-10);
    const ContactCheck chk = checkContact(m, f, 0.6);
    EXPECT_TRUE(chk.unilateral);
    EXPECT_TRUE(chk.friction);
    const bool com_over_sole = com.x() >= 0.2 - 0.05 && com.x() <= 0.2 + 0.15;
    EXPECT_EQ(com_over_sole, inside) << "posture chosen wrongly, CoM x " << com.x();
    EXPECT_EQ(chk.zmp, inside) << "CoM x " << com.x();
    EXPECT_EQ(chk.ok(), inside);
  }
}

TEST(Contact, DoubleSupportStandingSharesTheWeightAndNetCopIsBetweenTheFeet) {
  const Model m(garofaloFloatingSpec());
  Data d(m), dd(m);
  // Trunk upright (x-axis up: theta = pi/2) with the hip at 0.9 m, legs spread symmetrically.
  Eigen::VectorXd q(7);
  const double a = 0.3;  // thigh angle from the downward vertical
  q << 0.0, 0.0, kPi / 2, -kPi + a, -0.2, -kPi - a, 0.2;
  // Put both feet on y = 0.
  const Eigen::Vector2d foot = pointPosition(m, dd, q, m.pointIndex("foot_l"));
  q[1] = -foot.y();
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(7);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  const std::array<int, 2> both{0, 1};
  ASSERT_EQ(constrainedForwardDynamics(m, d, q, qd, tau, both), DynamicsStatus::ok);
  ASSERT_EQ(d.contact_forces.size(), 2u);
  const ContactForce fl = d.contact_forces[0], fr = d.contact_forces[1];
  EXPECT_NEAR(fl.reference_W.y(), 0.0, 1e-12);
  EXPECT_NEAR(fr.reference_W.y(), 0.0, 1e-12);
  // A passive robot collapses: the accelerations hold the feet but the vertical forces need
  // not equal the weight; the resultant is m (a_com - g) (checked in the balance test). Here
  // the symmetric posture makes the net CoP sit under the hip at x = 0.
  const Eigen::Vector2d cop = netCenterOfPressure(d.contact_forces);
  EXPECT_NEAR(cop.x(), 0.0, 1e-9);
  EXPECT_LT(std::min(fl.reference_W.x(), fr.reference_W.x()), cop.x());
  EXPECT_GT(std::max(fl.reference_W.x(), fr.reference_W.x()), cop.x());
  EXPECT_NEAR(fl.force_W.y(), fr.force_W.y(), 1e-9 * std::abs(fl.force_W.y()));
}

TEST(Contact, ChecksOfUnilateralFrictionAndZmp) {
  const Model m(guoSpec());
  ContactForce f;
  f.contact = m.contactIndex("toe");
  f.force_W = Eigen::Vector2d(3.0, 10.0);
  EXPECT_TRUE(checkContact(m, f, 0.6).ok());
  EXPECT_FALSE(checkContact(m, f, 0.2).friction);
  f.force_W = Eigen::Vector2d(0.0, -1.0);
  EXPECT_FALSE(checkContact(m, f, 0.6).unilateral);
  // On a slope rising at 30 degrees a vertical force has a tangential part.
  f.force_W = Eigen::Vector2d(0.0, 10.0);
  const Eigen::Vector2d n(-std::sin(kPi / 6), std::cos(kPi / 6));
  const ContactCheck slope = checkContact(m, f, 0.5, n);
  EXPECT_NEAR(slope.normal_force, 10.0 * std::cos(kPi / 6), 1e-12);
  EXPECT_NEAR(std::abs(slope.tangential_force), 5.0, 1e-12);
  EXPECT_FALSE(slope.friction);
  f.contact = m.contactIndex("sole");
  f.cop_offset = 0.149;
  EXPECT_TRUE(checkContact(m, f, 0.6).zmp);
  f.cop_offset = 0.151;
  EXPECT_FALSE(checkContact(m, f, 0.6).zmp);
  f.cop_offset = -0.051;
  EXPECT_FALSE(checkContact(m, f, 0.6).zmp);
}

TEST(Contact, RedundantOrOversizedActiveSetsAreStatuses) {
  const Model m(guoSpec());
  Data d(m);
  std::mt19937 rng(23);
  Eigen::VectorXd q, qd;
  randomState(m, rng, q, qd);
  // Sole (3 rows) plus toe and heel (2 each) on the same rigid foot: 7 rows on 3 DOFs.
  const std::array<int, 3> redundant{0, 1, 2};
  EXPECT_EQ(constrainedForwardDynamics(m, d, q, qd, Eigen::VectorXd::Zero(6), redundant),
            DynamicsStatus::singular_constraints);
  EXPECT_EQ(impactMap(m, d, q, qd, redundant).status, DynamicsStatus::singular_constraints);
  const std::array<int, 5> too_many{0, 0, 0, 0, 0};
  EXPECT_EQ(constrainedForwardDynamics(m, d, q, qd, Eigen::VectorXd::Zero(6), too_many),
            DynamicsStatus::too_many_constraints);
  EXPECT_EQ(contactJacobian(m, d, q, too_many), -1);
  EXPECT_EQ(toString(DynamicsStatus::singular_constraints), "singular_constraints");
}

}  // namespace
}  // namespace mbtest
