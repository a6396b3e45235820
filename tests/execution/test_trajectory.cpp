// The executed motion a report keeps (ExecutorOptions::trajectory_dt, `slipstep execute
// --trajectory`): sampled at its rate from the plant's record, phases in the order the steps
// ran them, and physically consistent in a way the recorder does not compute: the stance foot
// stays where the report says it landed, no force is recorded in flight, and on the internal
// plant the recorded contact forces balance the whole robot's momentum change
// (m dv_com/dt = sum F - m g, the CoM velocity differenced between samples). The CSV and JSON forms hold the same numbers.
#include "jobs/jobs.hpp"

#include <gtest/gtest.h>

#include <slipstep/execution/executor.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace slipstep::trajectory_test {
namespace {

using app::jobs::Engine;
using execution::TrajectoryPhase;

const std::string kData = SLIPSTEP_DATA_DIR;

app::jobs::ExecuteInput input(const std::string& name, const std::string& model, Engine engine, double dt) {
  const io::PlanDocument plan = io::planFromJson(io::readRequestFile(kData + "/regression/" + name + ".plan.json"));
  const std::string model_file = kData + "/models/" + model + ".json";
  multibody::Robot robot = io::loadModelFile(model_file);
  app::jobs::ExecuteInput in{plan, robot, *plan.terrain, true, nullptr, engine, std::nullopt};
  in.gait_library = io::gaitLibraryFor(robot, model_file, io::GaitLibraryChoice{}, "gaits");
  in.trajectory_dt = dt;
  return in;
}

class Trajectory : public ::testing::TestWithParam<Engine> {};

TEST_P(Trajectory, IsSampledAtItsRateInThePhasesTheStepsRan) {
  const app::jobs::ExecuteInput in = input("tamaddoni3_rough", "tamaddoni3", GetParam(), 0.01);
  const execution::ExecutionResult r = app::jobs::execute(in);
  // Every step run (tracked on the internal plant; MuJoCo degrades on the apex speed).
  ASSERT_NE(r.status, execution::ExecutionStatus::failed) << r.message;
  ASSERT_EQ(r.steps.size(), in.plan.steps.size());
  ASSERT_GE(r.trajectory.size(), 50u);
  // Every 10 ms, taken from the plant's 1 ms record: never closer, at most a record apart more.
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
    const double gap = r.trajectory[k].t - r.trajectory[k - 1].t;
    EXPECT_GE(gap, 0.01 - 1e-9) << k;
    EXPECT_LE(gap, 0.01 + 1e-3 + 1e-9) << k;
  }
  EXPECT_NEAR(r.trajectory.back().t, r.duration, 0.011);
  // Per step: flight, then stance within the step's touch-down and take-off (then perhaps release).
  for (const execution::TrajectorySample& s : r.trajectory) {
    ASSERT_GE(s.step, 0);
    ASSERT_LT(s.step, static_cast<int>(r.steps.size()));
    const execution::ExecutedStep& st = r.steps[static_cast<std::size_t>(s.step)];
    if (s.phase == TrajectoryPhase::stance) {
      EXPECT_GE(s.t, st.t_touchdown - 1e-9);
      EXPECT_LE(s.t, st.t_takeoff + 1e-9);
      // MuJoCo's soft contact may open for a sample while it settles just after the touch-down
      // (the 3-link's foot arrives at rest: 1 ms after this plan's first one); after 2 ms the
      // foot is on the ground at every sample.
      if (s.t > st.t_touchdown + 2e-3) EXPECT_FALSE(s.forces.empty()) << "no contact force in stance at t = " << s.t;
    } else if (s.phase == TrajectoryPhase::flight) {
      EXPECT_LE(s.t, st.t_touchdown + 1e-9);
      // The touch-down instant ends the flight and is sampled with the plant's contact on.
      if (s.t < st.t_touchdown - 1e-9) EXPECT_TRUE(s.forces.empty()) << "a force in flight at t = " << s.t;
    }
  }
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) EXPECT_GE(r.trajectory[k].step, r.trajectory[k - 1].step);
}

TEST_P(Trajectory, ContactForcesBalanceTheMomentumChangeAndTheFootStaysPut) {
  // Every millisecond (the plant's own record), so that differences approximate derivatives.
  const app::jobs::ExecuteInput in = input("tamaddoni3_rough", "tamaddoni3", GetParam(), 1e-3);
  const execution::ExecutionResult r = app::jobs::execute(in);
  // Every step run (tracked on the internal plant; MuJoCo degrades on the apex speed).
  ASSERT_NE(r.status, execution::ExecutionStatus::failed) << r.message;
  ASSERT_EQ(r.steps.size(), in.plan.steps.size());
  const multibody::Model& m = in.robot.model;
  multibody::Data data(m);
  const double mass = m.totalMass(), g = m.gravity();
  const int foot = m.contact(0).point;
  std::size_t checked = 0;
  double worst = 0.0;
  for (std::size_t k = 1; k + 1 < r.trajectory.size(); ++k) {
    const execution::TrajectorySample &a = r.trajectory[k - 1], &s = r.trajectory[k], &b = r.trajectory[k + 1];
    // Inside one phase of one step (no impact between the three samples).
    if (a.phase != s.phase || b.phase != s.phase || a.step != s.step || b.step != s.step) continue;
    const Eigen::Vector2d accel = (b.com_velocity - a.com_velocity) / (b.t - a.t);
    Eigen::Vector2d force(0.0, -mass * g);
    for (const multibody::ContactForce& f : s.forces) force += f.force_W;
    worst = std::max(worst, (mass * accel - force).norm() / (mass * g));
    ++checked;
    if (s.phase == TrajectoryPhase::stance) {
      const Eigen::Vector2d p = multibody::pointPosition(m, data, s.q, foot);
      const auto& landed = r.steps[static_cast<std::size_t>(s.step)].foothold_achieved;
      EXPECT_NEAR(p.x(), landed.x, 2e-3) << "t = " << s.t;
      EXPECT_NEAR(p.y(), landed.y, 2e-3) << "t = " << s.t;
    }
  }
  EXPECT_GT(checked, 500u);
  // On the internal plant (rigid contact: its recorded force is the constraint's) within 5 % of
  // the weight: central differences of a 1 ms record across a stance's rising force. In MuJoCo
  // the balance does not hold yet: in the last 10 ms of a flight, with no contact reported, the
  // CoM's acceleration departs from -g by up to 17 % of g, and after touch-down by up to 38 %;
  // what acts there is not in the recorded forces (an open finding, not asserted away).
  if (GetParam() == Engine::internal) EXPECT_LT(worst, 0.05) << "the recorded forces do not move the recorded CoM";
}

INSTANTIATE_TEST_SUITE_P(Plants, Trajectory, ::testing::Values(Engine::internal, Engine::mujoco),
                         [](const auto& p) { return std::string(app::jobs::toString(p.param)); });

TEST(TrajectoryFormats, CsvAndJsonHoldTheSameNumbers) {
  const app::jobs::ExecuteInput in = input("tamaddoni3_flat", "tamaddoni3", Engine::internal, 0.02);
  const execution::ExecutionResult r = app::jobs::execute(in);
  const multibody::Model& m = in.robot.model;
  const std::vector<std::string> cols = io::trajectoryColumns(m);
  EXPECT_EQ(cols[0], "t");
  EXPECT_EQ(cols[3], "q.base_x");
  EXPECT_EQ(cols.back(), "com.vy");
  EXPECT_EQ(cols.size(), 3u + 3 * static_cast<std::size_t>(m.nv()) - static_cast<std::size_t>(m.nv() - m.nu()) +
                             3 * static_cast<std::size_t>(m.numContacts()) + 4);
  const io::Json j = io::trajectoryToJson(r, m, 0.02);
  EXPECT_EQ(j["format"], "slipstep.trajectory/1");
  ASSERT_EQ(j["rows"].size(), r.trajectory.size());
  std::istringstream csv(io::trajectoryToCsv(r, m));
  std::string line;
  std::getline(csv, line);
  std::size_t row = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), cols.size());
    const io::Json& jr = j["rows"][row];
    EXPECT_EQ(cells[2], jr[2].get<std::string>());
    for (std::size_t c = 3; c < cols.size(); ++c) EXPECT_EQ(std::stod(cells[c]), jr[c].get<double>()) << cols[c];
    ++row;
  }
  EXPECT_EQ(row, r.trajectory.size());
  // The service's and Python's report carries it only when asked.
  EXPECT_TRUE(app::jobs::executionReport(in, r).contains("trajectory"));
  app::jobs::ExecuteInput plain = in;
  plain.trajectory_dt = 0.0;
  EXPECT_FALSE(app::jobs::executionReport(plain, r).contains("trajectory"));
}

}  // namespace
}  // namespace slipstep::trajectory_test
