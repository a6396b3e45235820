// Model validation: every bad field is rejected with "field: rule"; sizes and lookups.
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace mbtest {
namespace {

// Expects Model(spec) to throw std::invalid_argument whose message starts with `field: `.
void expectRejected(const ModelSpec& spec, const std::string& field) {
  try {
    Model m(spec);
    ADD_FAILURE() << "accepted a spec with a bad " << field;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(field + ": ", 0), 0u) << "message '" << msg << "' does not name " << field;
  }
}

const double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(ModelSpec, TestModelsAreValidWithExpectedSizes) {
  const Model t(tamaddoniSpec(BaseType::fixed));
  EXPECT_EQ(t.nv(), 3);
  EXPECT_EQ(t.nq(), 3);
  EXPECT_EQ(t.nu(), 2);
  EXPECT_NEAR(t.totalMass(), 0.9, 1e-15);
  const Model tf(tamaddoniSpec(BaseType::floating));
  EXPECT_EQ(tf.nv(), 5);
  EXPECT_EQ(tf.jointDof(0), 2);
  EXPECT_EQ(tf.jointDof(2), 4);
  const Model g(garofaloFloatingSpec());
  EXPECT_EQ(g.nv(), 7);
  EXPECT_EQ(g.nu(), 4);
  EXPECT_NEAR(g.totalMass(), 80.0, 1e-12);  // 5 + 5 + 5 + 5 + 60, Garofalo Table I's SLIP mass
  EXPECT_EQ(Model(garofaloFixedSpec()).nv(), 5);
  const Model guo(guoSpec());
  EXPECT_EQ(guo.nv(), 6);
  EXPECT_EQ(guo.contactDim(guo.contactIndex("sole")), 3);
  EXPECT_EQ(guo.contactDim(guo.contactIndex("toe")), 2);
}

TEST(ModelSpec, LookupsAndActuationMatrix) {
  const Model m(tamaddoniSpec(BaseType::floating));
  EXPECT_EQ(m.linkIndex("thigh"), 1);
  EXPECT_EQ(m.linkIndex("nope"), -1);
  EXPECT_EQ(m.pointIndex("head"), 3);
  EXPECT_EQ(m.contactIndex("foot"), 0);
  const Eigen::MatrixXd B = m.actuationMatrix();
  ASSERT_EQ(B.rows(), 5);
  ASSERT_EQ(B.cols(), 2);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(5, 2);
  expected(3, 0) = 1.0;  // knee (thigh joint)
  expected(4, 1) = 1.0;  // hip (torso joint)
  EXPECT_EQ(B, expected);
  EXPECT_EQ(m.actuatedDofs(), (std::vector<int>{3, 4}));
}

TEST(ModelSpec, RejectsBadLinks) {
  const ModelSpec good = tamaddoniSpec(BaseType::fixed);
  ModelSpec s = good;
  s.links[1].mass = -0.1;
  expectRejected(s, "links[1].mass");
  s = good;
  s.links[2].mass = kNan;
  expectRejected(s, "links[2].mass");
  s = good;
  s.links[0].inertia = 0.0;
  expectRejected(s, "links[0].inertia");
  s = good;
  s.links[1].inertia = -1.0;
  expectRejected(s, "links[1].inertia");
  s = good;
  s.links[2].parent = 2;
  expectRejected(s, "links[2].parent");
  s = good;
  s.links[1].parent = -1;
  expectRejected(s, "links[1].parent");
  s = good;
  s.links[0].parent = 0;
  expectRejected(s, "links[0].parent");
  s = good;
  s.links[1].com.x() = kNan;
  expectRejected(s, "links[1].com");
  s = good;
  s.links[2].joint_position.y() = std::numeric_limits<double>::infinity();
  expectRejected(s, "links[2].joint_position");
  s = good;
  s.links[1].joint_angle_offset = kNan;
  expectRejected(s, "links[1].joint_angle_offset");
  s = good;
  s.links[1].name = "shank";
  expectRejected(s, "links[1].name");
  s = good;
  s.links[1].name.clear();
  expectRejected(s, "links[1].name");
  s = good;
  s.links[1].q_min = 1.0;
  s.links[1].q_max = 0.0;
  expectRejected(s, "links[1].q_min");
  s = good;
  s.links[2].tau_max = kNan;
  expectRejected(s, "links[2].tau_max");
  s = good;
  s.links[2].tau_min = 5.0;
  s.links[2].tau_max = -5.0;
  expectRejected(s, "links[2].tau_min");
  s = good;
  s.links[0].angle_sign = 0.5;
  expectRejected(s, "links[0].angle_sign");
  s = tamaddoniSpec(BaseType::floating);
  s.links[0].actuated = true;
  expectRejected(s, "links[0].actuated");
  s = good;
  s.links.clear();
  expectRejected(s, "links");
  s = good;
  for (auto& l : s.links) l.mass = 0.0;
  expectRejected(s, "links");
}

TEST(ModelSpec, RejectsBadPointsContactsAndGravity) {
  const ModelSpec good = guoSpec();
  ModelSpec s = good;
  s.points[1].link = 4;
  expectRejected(s, "points[1].link");
  s = good;
  s.points[2].position.x() = kNan;
  expectRejected(s, "points[2].position");
  s = good;
  s.points[3].name = "toe";
  expectRejected(s, "points[3].name");
  s = good;
  s.contacts[0].point = 9;
  expectRejected(s, "contacts[0].point");
  s = good;
  s.contacts[0].front = -0.1;
  expectRejected(s, "contacts[0].front");
  s = good;
  s.contacts[0].back = kNan;
  expectRejected(s, "contacts[0].back");
  s = good;
  s.contacts[0].front = 0.0;
  s.contacts[0].back = 0.0;
  expectRejected(s, "contacts[0].front");
  s = good;
  s.contacts[2].name = "sole";
  expectRejected(s, "contacts[2].name");
  s = good;
  s.contacts[1].sole_angle = kNan;
  expectRejected(s, "contacts[1].sole_angle");
  s = good;
  s.gravity = -9.81;
  expectRejected(s, "gravity");
  s = good;
  s.gravity = kNan;
  expectRejected(s, "gravity");
}

TEST(ModelSpec, GravityIsConfigurable) {
  ModelSpec s = tamaddoniSpec(BaseType::fixed);
  s.gravity = 1.62;
  const Model m(s);
  Data d(m);
  const Eigen::VectorXd q = Eigen::Vector3d(0.3, -0.2, 0.1);
  EXPECT_NEAR(potentialEnergy(m, d, q), 1.62 * m.totalMass() * centerOfMass(m, d, q).y(), 1e-14);
}

}  // namespace
}  // namespace mbtest
