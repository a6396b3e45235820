// The stored 4-link gaits (data/gaits, guo4_gait_library.hpp): the one test of the suite that
// optimises a gait from scratch compares it with the stored one and with its own rebuild, bit
// for bit; keys of another model, other settings or another command miss, and the executor
// then optimises as without a library.

#include <slipstep/dynamics/states.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/execution/robots/guo4_gait.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <utility>

#include <slipstep/io/gait_codec.hpp>
#include "guo_gaits.hpp"

namespace {

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::io;

// ---- bit-for-bit comparison of two gaits: every double by its bits, every size, every flag.
std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
#define EXPECT_BITS(a, b) EXPECT_EQ(bits(a), bits(b)) << #a << " = " << (a) << " vs " << (b)

template <class M>
void expectSameMatrix(const M& a, const M& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) EXPECT_BITS(a(i, j), b(i, j));
}

void expectSamePhase(const guo4::OptimisedPhase& a, const guo4::OptimisedPhase& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.nlopt_result, b.nlopt_result);
  EXPECT_EQ(a.evaluations, b.evaluations);
  expectSameMatrix(a.torques, b.torques, "torques");
  EXPECT_BITS(a.duration, b.duration);
  EXPECT_BITS(a.dt, b.dt);
  EXPECT_BITS(a.cost, b.cost);
  EXPECT_BITS(a.energy, b.energy);
  EXPECT_BITS(a.positive_work, b.positive_work);
  EXPECT_BITS(a.absolute_work, b.absolute_work);
  EXPECT_BITS(a.max_equality_error, b.max_equality_error);
  EXPECT_BITS(a.max_inequality_violation, b.max_inequality_violation);
  expectSameMatrix(a.q_end, b.q_end, "q_end");
  expectSameMatrix(a.qd_end, b.qd_end, "qd_end");
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k));
    const guo4::Sample &x = a.samples[k], &y = b.samples[k];
    EXPECT_BITS(x.t, y.t);
    expectSameMatrix(x.q, y.q, "q");
    expectSameMatrix(x.qd, y.qd, "qd");
    expectSameMatrix(x.u, y.u, "u");
    EXPECT_BITS(x.fx, y.fx);
    EXPECT_BITS(x.fy, y.fy);
    if (std::isnan(x.zmp) || std::isnan(y.zmp)) EXPECT_EQ(std::isnan(x.zmp), std::isnan(y.zmp));
    else EXPECT_BITS(x.zmp, y.zmp);
  }
}

void expectSameGait(const guo4::Gait& a, const guo4::Gait& b) {
  const guo4::FlightBoundary &x = a.boundary, &y = b.boundary;
  EXPECT_EQ(x.ok, y.ok);
  EXPECT_EQ(x.message, y.message);
  expectSameMatrix(x.thetadot_to, y.thetadot_to, "thetadot_to");
  expectSameMatrix(x.thetadot_td, y.thetadot_td, "thetadot_td");
  EXPECT_BITS(x.t_flight, y.t_flight);
  EXPECT_BITS(x.t_stance, y.t_stance);
  EXPECT_BITS(x.objective, y.objective);
  expectSameMatrix(x.q_to, y.q_to, "q_to");
  expectSameMatrix(x.qd_to, y.qd_to, "qd_to");
  expectSameMatrix(x.q_td, y.q_td, "q_td");
  expectSameMatrix(x.qd_td, y.qd_td, "qd_td");
  expectSamePhase(a.flight, b.flight, "flight");
  EXPECT_BITS(a.impact.energy_lost, b.impact.energy_lost);
  expectSameMatrix(a.impact.qd_plus, b.impact.qd_plus, "impact qd_plus");
  expectSamePhase(a.stance, b.stance, "stance");
  EXPECT_BITS(a.flight_energy, b.flight_energy);
  EXPECT_BITS(a.stance_energy, b.stance_energy);
  EXPECT_BITS(a.cost_of_transport, b.cost_of_transport);
}

double relativeError(double a, double b) { return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b))); }

// The executor's default settings: the gait of the nominal command, which it solves cold.
const guo4::ExecutorSettings kSettings;
Model executionModel() { return guo4::executionModel(guo_gaits::robot().model, kSettings); }

}  // namespace

// The only gait optimisation of the test suite (a few seconds; everything else rebuilds the
// stored gaits). One test for three checks of the same solve.
TEST(GuoGaitLibrary, StoredGaitIsWhatAColdOptimisationReturnsAndRebuildsBitForBit) {
  const Model model = executionModel();
  const guo4::GaitParams params = guo4::gaitParams(guo4::Command{}, kSettings);  // Ls 0.25 m, h 0, Vx 0.5 m/s: the nominal command
  const guo4::ShootingOptions options = guo4::executorShooting(kSettings);
  const guo4::Gait fresh = guo4::optimiseGait(model, params, options);
  ASSERT_TRUE(fresh.ok()) << fresh.flight.message << " / " << fresh.stance.message;
  const std::string key = guo4::gaitKey(model, params, options);
  const guo4::GaitDecisions* stored = guo_gaits::library()->find(key);
  ASSERT_NE(stored, nullptr) << key << " is not in data/gaits/guo4.gaits.json: run scripts/regenerate-gaits.sh";

  {
    SCOPED_TRACE("the stored torques are the fresh optimisation's");
    const guo4::GaitDecisions mine = guo4::gaitDecisions(fresh);
    for (const auto& [s, f, name] : {std::tuple{&stored->flight, &mine.flight, "flight"},
                                     std::tuple{&stored->stance, &mine.stance, "stance"}}) {
      SCOPED_TRACE(name);
      ASSERT_EQ(s->torques.rows(), f->torques.rows());
      ASSERT_EQ(s->torques.cols(), f->torques.cols());
      for (Eigen::Index k = 0; k < s->torques.rows(); ++k)
        for (Eigen::Index a = 0; a < s->torques.cols(); ++a)
          EXPECT_LE(relativeError(s->torques(k, a), f->torques(k, a)), 1e-9) << "interval " << k << " torque " << a;
      EXPECT_EQ(s->nlopt_result, f->nlopt_result);
      EXPECT_EQ(s->evaluations, f->evaluations);
    }
  }
  {
    SCOPED_TRACE("the stored gait rebuilt has the fresh gait's cost and samples");
    const guo4::Gait rebuilt = guo4::rebuildGait(model, params, options, *stored);
    ASSERT_TRUE(rebuilt.ok());
    EXPECT_LE(relativeError(rebuilt.flight.cost + rebuilt.stance.cost, fresh.flight.cost + fresh.stance.cost), 1e-9);
    EXPECT_LE(relativeError(rebuilt.cost_of_transport, fresh.cost_of_transport), 1e-9);
    for (const auto& [r, f] : {std::pair{&rebuilt.flight, &fresh.flight}, std::pair{&rebuilt.stance, &fresh.stance}}) {
      ASSERT_EQ(r->samples.size(), f->samples.size());
      for (std::size_t k = 0; k < r->samples.size(); ++k) {
        EXPECT_BITS(r->samples[k].t, f->samples[k].t);
        for (Eigen::Index i = 0; i < r->samples[k].q.size(); ++i) {
          EXPECT_LE(relativeError(r->samples[k].q[i], f->samples[k].q[i]), 1e-9);
          EXPECT_LE(relativeError(r->samples[k].qd[i], f->samples[k].qd[i]), 1e-9);
        }
      }
    }
  }
  {
    SCOPED_TRACE("the fresh gait written, read back and rebuilt is the fresh gait, bit for bit");
    guo4::GaitLibrary mine;
    mine.gaits.emplace(key, guo4::gaitDecisions(fresh));
    const std::string text = slipstep::io::gaitLibraryToText(mine);
    const guo4::GaitLibrary back = slipstep::io::gaitLibraryFromJson(slipstep::io::Json::parse(text));
    ASSERT_NE(back.find(key), nullptr);
    expectSameGait(guo4::rebuildGait(model, params, options, *back.find(key)), fresh);
  }
  {
    SCOPED_TRACE("through the executor: the library's gait, not optimised");
    guo4::ExecutorSettings s = kSettings;
    s.gait_library = guo_gaits::library();
    s.shared_cache = true;
    bool optimised = true;
    const auto g = guo4::gaitFor(model, guo4::Command{0.25, 0.0, 0.5}, s, &optimised);
    EXPECT_FALSE(optimised);
    expectSameGait(*g, guo4::rebuildGait(model, params, options, *stored));
  }
}

// Any difference in the model, the settings or the command is another key. The model hash
// covers what the in-memory cache's key does not (geometry) and every digit.
TEST(GuoGaitLibrary, AnotherModelSettingOrCommandMissesAndIsOptimised) {
  const Model model = executionModel();
  const guo4::GaitParams params = guo4::gaitParams(guo4::Command{}, kSettings);
  const guo4::ShootingOptions options = guo4::executorShooting(kSettings);
  const std::string key = guo4::gaitKey(model, params, options);
  const auto lib = guo_gaits::library();
  ASSERT_NE(lib->find(key), nullptr) << key;
  EXPECT_EQ(key.rfind("guo-gait/1 model=", 0), 0u) << key;
  EXPECT_NE(key.find(" step_length=0.25 step_height=0 speed=0.5"), std::string::npos) << key;
  EXPECT_EQ(key, guo4::gaitKey(Model(model.spec()), guo4::gaitParams(guo4::Command{}, guo4::ExecutorSettings{}), guo4::executorShooting(guo4::ExecutorSettings{})));

  auto expectMiss = [&](const std::string& k, const char* what) {
    EXPECT_NE(k, key) << what;
    EXPECT_EQ(lib->find(k), nullptr) << what << ": " << k;
  };
  auto variant = [&](auto&& change) {
    ModelSpec spec = model.spec();
    change(spec);
    return Model(spec);
  };
  const int thigh = model.linkIndex("thigh");
  expectMiss(guo4::gaitKey(variant([&](ModelSpec& s) { s.links[static_cast<std::size_t>(thigh)].joint_position.x() += 1e-3; }),
                           params, options),
             "a thigh 1 mm longer");
  expectMiss(guo4::gaitKey(variant([&](ModelSpec& s) { s.links[static_cast<std::size_t>(thigh)].mass *= 1.0 + 1e-15; }),
                           params, options),
             "a thigh mass in the 16th digit");
  expectMiss(guo4::gaitKey(variant([&](ModelSpec& s) { s.points[0].position.y() += 1e-6; }), params, options),
             "a point moved");
  expectMiss(guo4::gaitKey(guo4::executionModel(guo_gaits::robot().model, guo4::problemSettings(guo4::GaitProblem::relaxed)),
                           params, options),
             "the lengthened sole (another execution model)");
  guo4::ExecutorSettings other = kSettings;
  other.flight_intervals = 9;
  expectMiss(guo4::gaitKey(model, params, guo4::executorShooting(other)), "9 flight intervals");
  guo4::ShootingOptions o2 = options;
  o2.max_evaluations += 1;
  expectMiss(guo4::gaitKey(model, params, o2), "another evaluation budget");
  guo4::GaitParams p2 = params;
  p2.mu = 0.61;
  expectMiss(guo4::gaitKey(model, p2, options), "another friction coefficient");
  p2 = params;
  p2.theta_td[2] += 1e-9;
  expectMiss(guo4::gaitKey(model, p2, options), "a touch-down shank angle 1e-9 rad off");
  p2 = params;
  p2.step_length = 0.3;
  expectMiss(guo4::gaitKey(model, p2, options), "another step length");
  p2 = params;
  p2.speed = std::nextafter(0.5, 1.0);
  expectMiss(guo4::gaitKey(model, p2, options), "a speed one ulp off");

  // The executor falls back to the optimisation on a miss (a one-interval problem: milliseconds),
  // and takes a hit without one.
  guo4::ExecutorSettings tiny = kSettings;
  tiny.flight_intervals = tiny.stance_intervals = 1;
  tiny.shared_cache = true;
  tiny.gait_library = lib;
  bool optimised = false;
  const auto g = guo4::gaitFor(guo4::executionModel(guo_gaits::robot().model, tiny), guo4::Command{0.25, 0.0, 0.5}, tiny, &optimised);
  EXPECT_TRUE(optimised) << "a key the library lacks is optimised";
  EXPECT_EQ(g->flight.torques.rows(), 1);
  EXPECT_EQ(g->stance.torques.rows(), 1);
  (void)guo4::gaitFor(guo4::executionModel(guo_gaits::robot().model, tiny), guo4::Command{0.25, 0.0, 0.5}, tiny, &optimised);
  EXPECT_FALSE(optimised) << "then cached";

  // Decisions that do not fit the options are refused, not simulated.
  guo4::GaitDecisions bad = *lib->find(key);
  bad.stance.torques.conservativeResize(bad.stance.torques.rows() - 1, Eigen::NoChange);
  EXPECT_THROW((void)guo4::rebuildGait(model, params, options, bad), std::invalid_argument);
  bad = *lib->find(key);
  bad.flight.torques.resize(bad.flight.torques.rows(), 3);
  EXPECT_THROW((void)guo4::rebuildGait(model, params, options, bad), std::invalid_argument);
}
