// HomePlant (the home hybrid simulator as a Plant) against a direct simulateHybrid on the
// Tamaddoni 3-link: a flight that ends at its first touch-down, a stance that stands on the
// foot, the contact made at the planned touch-down (impact map) and the ground cleared after a
// take-off. Why exact equality (==, not a tolerance): the executors' phase loop runs on a Plant
// and must reproduce the executors that called simulateHybrid themselves bit for bit, so the
// plant must be the same computation, not a close one.
#include "plants/home_plant.hpp"

#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <gtest/gtest.h>

#include <algorithm>

using namespace slipstep;
using namespace slipstep::execution;

namespace {

const multibody::Robot& robot() {
  static const multibody::Robot r = io::loadModelFile(SLIPSTEP_DATA_DIR "/models/tamaddoni3.json");
  return r;
}

terrain::Terrain flat() {
  terrain::TerrainSpec s;
  s.name = "flat";
  s.profile = {{-1.0, 0.0}, {3.0, 0.0}};
  return terrain::Terrain(s);
}

multibody::HybridOptions baseOptions() {
  multibody::HybridOptions h;
  h.record_dt = 1e-3;
  h.contact_law = multibody::ContactLaw::unilateral;
  return h;
}

// A joint-space PD about the first nominal posture: a pure function with nonzero torques.
TorqueLaw pdLaw() {
  const multibody::Model& m = robot().model;
  const Eigen::VectorXd q0 = robot().postures.front().q;
  return [&m, q0](const SensorView& x, Eigen::Ref<Eigen::VectorXd> u) {
    int k = 0;
    for (const int d : m.actuatedDofs()) u[k++] = -20.0 * (x.q[d] - q0[d]) - 0.5 * x.qd[d];
  };
}

multibody::Controller asController(const TorqueLaw& law) {
  return [law](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, multibody::HybridMode,
               multibody::ContactSet a, Eigen::Ref<Eigen::VectorXd> u) { law(SensorView{t, q, qd, a}, u); };
}

// The posture 2 cm above the ground with the foot lowest, moving forward.
void startState(Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  const multibody::Model& m = robot().model;
  multibody::Data d(m);
  q = robot().postures.front().q;
  const Eigen::Vector2d f = multibody::pointPosition(m, d, q, m.contact(0).point);
  q[1] += 0.02 - f.y();
  qd = Eigen::VectorXd::Zero(m.nv());
  qd[0] = 0.3;
}

void expectSamplesEqual(const std::vector<PlantSample>& got, const multibody::HybridResult& want, double t0, double t1,
                        const TorqueLaw& law) {
  std::vector<const multibody::HybridSample*> kept;
  for (const multibody::HybridSample& s : want.samples)
    if (s.t >= t0 - 1e-12 && s.t <= t1 + 1e-12) kept.push_back(&s);
  ASSERT_EQ(got.size(), kept.size());
  ASSERT_FALSE(got.empty());
  Eigen::VectorXd u(robot().model.nu());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const multibody::HybridSample& w = *kept[i];
    EXPECT_EQ(got[i].t, w.t);
    EXPECT_EQ(got[i].q, w.q);
    EXPECT_EQ(got[i].qd, w.qd);
    EXPECT_EQ(got[i].contacts, w.active);
    ASSERT_EQ(got[i].forces.size(), w.contact_forces.size());
    for (std::size_t c = 0; c < w.contact_forces.size(); ++c) {
      EXPECT_EQ(got[i].forces[c].force_W, w.contact_forces[c].force_W);
      EXPECT_EQ(got[i].forces[c].reference_W, w.contact_forces[c].reference_W);
    }
    u.setZero();
    law(SensorView{w.t, w.q, w.qd, multibody::ContactSet(w.active)}, u);
    EXPECT_EQ(got[i].u, u);
  }
}

}  // namespace

TEST(HomePlant, FlightToTheFirstTouchdownIsTheDirectSimulation) {
  const terrain::Terrain t = flat();
  const TorqueLaw law = pdLaw();
  Eigen::VectorXd q, qd;
  startState(q, qd);
  HomePlant plant(HomePlantSetup{robot().model, baseOptions()}, t);
  plant.reset(0.0, q, qd);
  const PhaseReport rep = plant.run(law, PhaseRequest{0.5, {}, EndOn::first_touchdown, {}});

  multibody::HybridOptions h = baseOptions();
  h.t_end = 0.5;
  const multibody::HybridResult hr = simulateHybrid(robot().model, terrain::TerrainGround(t),
                                                    multibody::HybridInitialState{0.0, q, qd, {}}, asController(law), h);
  const auto td = std::find_if(hr.events.begin(), hr.events.end(),
                               [](const multibody::HybridEvent& e) { return e.type == multibody::HybridEventType::impact; });
  ASSERT_NE(td, hr.events.end()) << "the fall must touch down";
  ASSERT_EQ(rep.end, PhaseEnd::touchdown);
  ASSERT_TRUE(rep.touchdown);
  EXPECT_EQ(rep.t, td->t);
  EXPECT_EQ(rep.touchdown->t, td->t);
  EXPECT_EQ(rep.touchdown->contact, td->contact);
  EXPECT_EQ(rep.touchdown->energy_lost, td->energy_lost);
  ASSERT_FALSE(rep.events.empty());
  EXPECT_EQ(rep.events.back().kind, PlantEventKind::touch_down);
  EXPECT_EQ(rep.events.back().t, td->t);
  const SensorState x = plant.read();
  EXPECT_EQ(x.t, td->t);
  EXPECT_EQ(x.q, td->q);
  EXPECT_EQ(x.qd, td->qd);
  EXPECT_EQ(x.contacts, std::vector<int>{td->contact});
  expectSamplesEqual(rep.samples, hr, 0.0, td->t, law);
}

TEST(HomePlant, StanceOnTheFootIsTheDirectSimulation) {
  const terrain::Terrain t = flat();
  const TorqueLaw law = pdLaw();
  Eigen::VectorXd q, qd;
  startState(q, qd);
  HomePlant plant(HomePlantSetup{robot().model, baseOptions()}, t);
  plant.reset(0.0, q, qd);
  (void)plant.run(law, PhaseRequest{0.5, {}, EndOn::first_touchdown, {}});
  const SensorState td = plant.read();
  const double t_end = td.t + 0.08;
  const PhaseReport rep = plant.run(law, PhaseRequest{t_end, {0}, EndOn::horizon, {}});

  multibody::HybridOptions h = baseOptions();
  h.t_end = t_end;
  const multibody::HybridResult hr = simulateHybrid(
      robot().model, terrain::TerrainGround(t), multibody::HybridInitialState{td.t, td.q, td.qd, {0}}, asController(law), h);
  EXPECT_EQ(rep.end, hr.status == multibody::HybridStatus::fault ? PhaseEnd::fault : PhaseEnd::horizon);
  EXPECT_EQ(rep.t, hr.t_final);
  EXPECT_EQ(rep.fault, hr.fault);
  EXPECT_EQ(rep.message, hr.message);
  const SensorState x = plant.read();
  EXPECT_EQ(x.q, hr.q);
  EXPECT_EQ(x.qd, hr.qd);
  EXPECT_EQ(x.contacts, hr.active);
  std::vector<multibody::HybridEvent> want;
  for (const multibody::HybridEvent& e : hr.events)
    if (e.type == multibody::HybridEventType::impact || e.type == multibody::HybridEventType::lift_off) want.push_back(e);
  ASSERT_EQ(rep.events.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(rep.events[i].t, want[i].t);
    EXPECT_EQ(rep.events[i].contact, want[i].contact);
    EXPECT_EQ(rep.events[i].kind, want[i].type == multibody::HybridEventType::impact ? PlantEventKind::touch_down
                                                                                     : PlantEventKind::lift_off);
  }
  expectSamplesEqual(rep.samples, hr, td.t, hr.t_final, law);
}

TEST(HomePlant, StopConditionEndsThePhaseAsTheSimulatorsStopWhen) {
  const terrain::Terrain t = flat();
  const TorqueLaw law = pdLaw();
  Eigen::VectorXd q, qd;
  startState(q, qd);
  HomePlant plant(HomePlantSetup{robot().model, baseOptions()}, t);
  plant.reset(0.0, q, qd);
  (void)plant.run(law, PhaseRequest{0.5, {}, EndOn::first_touchdown, {}});
  const SensorState td = plant.read();
  const double t_stop = td.t + 0.03;
  const StopCondition stop = [t_stop](double tt, const Eigen::VectorXd&, const Eigen::VectorXd&) { return t_stop - tt; };
  const PhaseReport rep = plant.run(law, PhaseRequest{td.t + 0.2, {0}, EndOn::horizon, stop});
  multibody::HybridOptions h = baseOptions();
  h.t_end = td.t + 0.2;
  h.stop_when = stop;
  const multibody::HybridResult hr = simulateHybrid(
      robot().model, terrain::TerrainGround(t), multibody::HybridInitialState{td.t, td.q, td.qd, {0}}, asController(law), h);
  ASSERT_TRUE(hr.stopped) << hr.message;
  EXPECT_EQ(rep.end, PhaseEnd::stopped);
  EXPECT_EQ(rep.t, hr.t_final);
  EXPECT_LT(rep.t, td.t + 0.2);
  EXPECT_EQ(plant.read().q, hr.q);
  EXPECT_EQ(plant.read().qd, hr.qd);
  expectSamplesEqual(rep.samples, hr, td.t, hr.t_final, law);
}

// Nothing puts a foot on the ground: a foot 0.5 mm above it at rest, falling freely (zero
// torques, zero rates: every point falls g t^2 / 2) for 1 ms (4.9 um), is still in the air at the
// horizon of a phase that ends at the first touch-down, with no contact and no event.
TEST(HomePlant, AFootShortOfTheGroundAtTheHorizonStaysInTheAir) {
  const terrain::Terrain t = flat();
  const multibody::Model& m = robot().model;
  Eigen::VectorXd q, qd;
  startState(q, qd);
  qd.setZero();
  multibody::Data d(m);
  const int foot = m.contact(0).point;
  q[1] -= multibody::pointPosition(m, d, q, foot).y() - 5e-4;
  HomePlant plant(HomePlantSetup{m, baseOptions()}, t);
  plant.reset(0.1, q, qd);
  const double T = 1e-3;
  const PhaseReport rep = plant.run([](const SensorView&, Eigen::Ref<Eigen::VectorXd>) {}, PhaseRequest{0.1 + T, {}, EndOn::first_touchdown, {}});
  EXPECT_EQ(rep.end, PhaseEnd::horizon);
  EXPECT_FALSE(rep.touchdown.has_value());
  EXPECT_TRUE(rep.events.empty());
  const SensorState x = plant.read();
  EXPECT_TRUE(x.contacts.empty());
  EXPECT_NEAR(multibody::pointPosition(m, d, x.q, foot).y(), 5e-4 - 0.5 * m.gravity() * T * T, 1e-12);
}

TEST(HomePlant, ClearGroundRaisesThePointOrAddsHeight) {
  const terrain::Terrain t = flat();
  const multibody::Model& m = robot().model;
  Eigen::VectorXd q, qd;
  startState(q, qd);
  multibody::Data d(m);
  const int foot = m.contact(0).point;
  q[1] -= multibody::pointPosition(m, d, q, foot).y() + 3e-9;  // 3 nm below the ground
  HomePlant plant(HomePlantSetup{m, baseOptions()}, t);
  plant.reset(0.0, q, qd);
  plant.clearGround(Clearance{foot, 1e-8, 0.0});
  Eigen::VectorXd want = q;
  const double clearance = multibody::pointPosition(m, d, q, foot).y();
  want[1] += 1e-8 - clearance;
  EXPECT_EQ(plant.read().q, want);
  plant.clearGround(Clearance{-1, 0.0, 1e-5});
  want[1] += 1e-5;
  EXPECT_EQ(plant.read().q, want);
  plant.clearGround(Clearance{-1, 0.0, 0.0});  // nothing added (not even +0.0)
  EXPECT_EQ(plant.read().q, want);
}
