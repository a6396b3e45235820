// The contract every executor of the registry (registry.hpp) keeps, checked for each executor
// against each planning-vs-execution regression case (data/regression/cases.json): it supports
// its own model and refuses the others (and executorFor agrees), gives an envelope with a
// reason for the bounds it sets, tracks the case's first planned step on its home plant,
// reports a fault with its time (ice: mu = 0.01) and a start below the ground as a status, and
// fills a finite report. Why over the registry: a robot added to executors() is held to the
// same contract without a line of test.
#include <slipstep/execution/registry.hpp>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/segmentation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

using namespace slipstep;
using namespace slipstep::execution;

namespace {

const std::string kRegDir = SLIPSTEP_DATA_DIR "/regression";

struct Case {
  std::string name, request, model, internal_report;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> v = [] {
    std::vector<Case> out;
    const io::Json j = io::readRequestFile(kRegDir + "/cases.json");
    for (const io::Json& c : j["cases"])
      out.push_back({c["name"].get<std::string>(), kRegDir + "/" + c["request"].get<std::string>(),
                     kRegDir + "/" + c["model"].get<std::string>(), kRegDir + "/" + c["internal_report"].get<std::string>()});
    return out;
  }();
  return v;
}

// The case's first planned step, as the CLI gives it to an executor (through the plan document).
struct OneStep {
  io::PlanDocument doc;
  terrain::Terrain terrain;
};

OneStep firstStep(const Case& c) {
  const planner::PlanRequest r =
      io::readPlanRequest(io::readRequestFile(c.request), std::filesystem::path(c.request).parent_path().string());
  const planner::Plan plan = planner::plan(r);
  EXPECT_EQ(plan.status, planner::PlanStatus::reached) << plan.message;
  io::PlanDocument doc = io::planFromJson(io::planToJson(plan, r, io::PlanModel{"model", "model.json"}));
  if (doc.steps.size() > 1) doc.steps.resize(1);
  return OneStep{std::move(doc), terrain::Terrain(r.terrain)};
}

ExecutionResult run(const Executor& e, const multibody::Robot& robot, const OneStep& one, const ExecutorOptions& o) {
  e.validate(o);
  const std::unique_ptr<Plant> plant = e.homePlant(robot, one.terrain, o);
  return e.execute(robot, one.terrain, one.doc.slip, one.doc.steps, o, *plant);
}

bool finite(const dynamics::ApexState& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.vx); }

void expectFiniteReport(const ExecutionResult& r) {
  EXPECT_TRUE(std::isfinite(r.duration));
  EXPECT_TRUE(std::isfinite(r.energy_lost));
  EXPECT_TRUE(std::isfinite(r.max_foothold_error_rel));
  EXPECT_TRUE(std::isfinite(r.max_apex_height_error_rel));
  EXPECT_TRUE(std::isfinite(r.max_apex_speed_error_rel));
  EXPECT_FALSE(r.com_path.empty());
  for (const Eigen::Vector3d& c : r.com_path) EXPECT_TRUE(c.allFinite());
  EXPECT_FALSE(r.figures.empty());
  for (const StickFigure& f : r.figures)
    for (const auto& l : f.links) EXPECT_TRUE(l.first.allFinite() && l.second.allFinite()) << f.event;
  for (const ExecutedStep& s : r.steps) {
    EXPECT_TRUE(finite(s.apex_achieved));
    EXPECT_TRUE(finite(s.next_apex_achieved));
    EXPECT_TRUE(std::isfinite(s.foothold_achieved.x) && std::isfinite(s.foothold_achieved.y));
    EXPECT_TRUE(std::isfinite(s.alpha_td_applied) && std::isfinite(s.alpha_td_achieved));
    EXPECT_TRUE(std::isfinite(s.alpha_to_applied) && std::isfinite(s.alpha_to_achieved));
    EXPECT_TRUE(std::isfinite(s.l_td_achieved) && std::isfinite(s.l_to_achieved));
    EXPECT_TRUE(std::isfinite(s.impact_energy) && std::isfinite(s.early_liftoff));
    EXPECT_TRUE(std::isfinite(s.min_normal_force) && std::isfinite(s.peak_friction_use));
    EXPECT_TRUE(std::isfinite(s.max_stance_error));
    EXPECT_TRUE(std::isfinite(s.foothold_error_rel) && std::isfinite(s.apex_height_error_rel) &&
                std::isfinite(s.apex_speed_error_rel));
    EXPECT_FALSE(s.torques.empty());
    for (const JointTorquePeak& jp : s.torques) EXPECT_TRUE(std::isfinite(jp.peak)) << jp.joint;
  }
}

using Param = std::tuple<std::size_t, std::size_t>;  // executor, case

bool ownModel(const Executor& e, const Case& c) { return std::filesystem::path(c.model).stem().string() == e.robot(); }

class ExecutorContract : public ::testing::TestWithParam<Param> {
 protected:
  const Executor& executor() const { return *executors()[std::get<0>(GetParam())]; }
  const Case& regressionCase() const { return cases()[std::get<1>(GetParam())]; }
};

TEST_P(ExecutorContract, SupportsItsOwnModelAndRefusesTheOthers) {
  const Executor& e = executor();
  const Case& c = regressionCase();
  const multibody::Robot robot = io::loadModelFile(c.model);
  const bool own = ownModel(e, c);
  EXPECT_EQ(e.supports(robot).empty(), own) << e.name() << " on " << c.model << ": " << e.supports(robot);
  EXPECT_EQ(executorFor(robot) == &e, own);
  if (!own) return;
  EXPECT_EQ(executorSupports(robot), "");
  // The envelope plans for this model are made with: the executor's own, with the touch-down
  // angles and take-off lengths the model's measured envelope gives when it names one that is
  // not empty; a reason for every bound either sets.
  const PlanningEnvelope env = e.envelope(robot);
  const PlanningEnvelope planned = planningEnvelope(robot);
  const bool measured = robot.envelope && !robot.envelope->empty;
  EXPECT_EQ(planned.spec.alpha_td.min, measured ? robot.envelope->alpha_td_min : env.spec.alpha_td.min);
  EXPECT_EQ(planned.spec.alpha_td.max, measured ? robot.envelope->alpha_td_max : env.spec.alpha_td.max);
  EXPECT_EQ(planned.spec.l_to.min, measured ? robot.envelope->l_to_min : env.spec.l_to.min);
  EXPECT_EQ(planned.spec.l_to.max, measured ? robot.envelope->l_to_max : env.spec.l_to.max);
  EXPECT_EQ(planned.spec.k_over_m, env.spec.k_over_m);
  EXPECT_EQ(planned.spec.l_k0, env.spec.l_k0);
  for (const PlanningEnvelope* x : {&env, &planned})
    for (const dynamics::SlipBound b : dynamics::kSlipBounds) {
      if (!dynamics::boundOf(x->spec, b).isBounded()) continue;
      bool has = false;
      for (const EnvelopeReason& r : x->reasons) has = has || (r.field == dynamics::toString(b) && !r.why.empty());
      EXPECT_TRUE(has) << e.name() << ": no reason for " << dynamics::toString(b);
    }
}

std::vector<Param> ownPairs() {
  std::vector<Param> v;
  for (std::size_t k = 0; k < executors().size(); ++k)
    for (std::size_t c = 0; c < cases().size(); ++c)
      if (ownModel(*executors()[k], cases()[c])) v.emplace_back(k, c);
  return v;
}

class ExecutorOnItsModel : public ExecutorContract {};

TEST_P(ExecutorOnItsModel, TracksTheFirstStepReportsFaultsWithTheirTimeAndFillsAFiniteReport) {
  const Executor& e = executor();
  const Case& c = regressionCase();
  const multibody::Robot robot = io::loadModelFile(c.model);
  const OneStep one = firstStep(c);
  ASSERT_EQ(one.doc.steps.size(), 1u);

  ExecutorOptions o;
  for (const auto& f : terrain::segment(one.terrain).forbidden) o.forbidden.push_back({f.from, f.to});  // as the CLI
  // The 4-link's stored gaits, as the CLI finds them: the suite checks executors, not the
  // optimiser (which test_guo_library checks once, from scratch).
  o.guo.gait_library = io::gaitLibraryFor(robot, c.model, io::GaitLibraryChoice{}, "gaits");
  const ExecutionResult r = run(e, robot, one, o);
  // A case whose stored internal report fails in its first step (the 4-link's risers and ponds:
  // data/regression/README.md) must fail here the same way, as a fault with its reason and time
  // inside that step and a finite report; the others track it.
  const io::Json stored = io::readRequestFile(c.internal_report);
  if (stored["status"] == "failed" && stored["steps"].size() == 1) {
    ASSERT_EQ(r.status, ExecutionStatus::failed) << "the stored internal report fails in step 0: " << r.message;
    EXPECT_EQ(std::string(multibody::toString(r.fault)), stored["fault"]["reason"].get<std::string>()) << r.message;
    ASSERT_EQ(r.steps.size(), 1u);
    EXPECT_GT(r.fault_time, r.steps[0].t_touchdown);
    EXPECT_EQ(r.duration, r.fault_time);
    EXPECT_EQ(r.executor, e.name());
    expectFiniteReport(r);
    return;
  }
  ASSERT_NE(r.status, ExecutionStatus::failed) << r.message;
  EXPECT_EQ(r.gaits_optimised, 0) << "a gait of this case is not in data/gaits: run scripts/regenerate-gaits.sh";
  EXPECT_EQ(r.executor, e.name());
  ASSERT_EQ(r.steps.size(), 1u);
  const ExecutedStep& s = r.steps[0];
  EXPECT_GT(s.t_touchdown, 0.0);
  EXPECT_GT(s.t_takeoff, s.t_touchdown);
  EXPECT_LE(s.foothold_error_rel, o.tolerance.foothold) << s.note;
  EXPECT_GT(s.min_normal_force, 0.0);
  EXPECT_EQ(r.duration, s.t_takeoff);
  expectFiniteReport(r);

  // Ice: a fault of the plant is a failed status with its reason and time, never an exception.
  ExecutorOptions ice = o;
  ice.mu = 0.01;
  const ExecutionResult f = run(e, robot, one, ice);
  ASSERT_EQ(f.status, ExecutionStatus::failed) << f.message;
  EXPECT_NE(f.fault, multibody::FaultReason::none) << f.message;
  EXPECT_TRUE(std::isfinite(f.fault_time));
  EXPECT_GT(f.fault_time, 0.0);
  EXPECT_EQ(f.duration, f.fault_time);
  EXPECT_NE(f.message.find("(t = "), std::string::npos) << f.message;

  // A start 0.6 m below the first apex: either the executor starts from its own state (the
  // 4-link starts in its gait's take-off state) or it says the start is below the ground.
  ExecutorOptions low = o;
  low.start_offset = dynamics::ApexState{0.0, -0.6, 0.0};
  const ExecutionResult b = run(e, robot, one, low);
  if (b.status == ExecutionStatus::failed && b.fault == multibody::FaultReason::body_below_ground) {
    EXPECT_EQ(b.fault_time, 0.0);
    EXPECT_TRUE(b.steps.empty());
    EXPECT_EQ(b.figures.size(), 1u);  // the start
  } else {
    EXPECT_NE(b.status, ExecutionStatus::failed) << b.message;
  }
}

// Models no executor drives: the refusal names the first executor's reason and what the others
// drive (the text the codecs show), and the envelope falls back to the common one, with the
// flat-foot rule kept for a flat foot as contact 0 (it is a property of the foot) unless the
// model names a measured envelope.
TEST(ExecutorRegistry, RefusesAModelNoExecutorDrivesAndKeepsTheCommonEnvelope) {
  multibody::Robot bare = io::loadModelFile(SLIPSTEP_DATA_DIR "/models/tamaddoni3.json");
  bare.postures.clear();
  EXPECT_EQ(executorFor(bare), nullptr);
  EXPECT_EQ(executorSupports(bare),
            "the model has no nominal posture to start the flight from; or the 4-link flat-foot hopper (Guo), or the "
            "5-link biped (running)");

  const multibody::Robot guo = io::loadModelFile(SLIPSTEP_DATA_DIR "/models/guo4.json");
  multibody::ModelSpec spec = guo.model.spec();
  spec.contacts.front().name = "heel";  // no contact "sole": not the Guo hopper
  multibody::Robot other = guo;
  other.model = multibody::Model(spec);
  EXPECT_EQ(executorFor(other), nullptr);
  const PlanningEnvelope fallback = planningEnvelope(other);
  const PlanningEnvelope own = planningEnvelope(guo);
  EXPECT_EQ(fallback.spec.alpha_td.min, own.spec.alpha_td.min);
  EXPECT_EQ(fallback.spec.alpha_td.max, own.spec.alpha_td.max);
  ASSERT_TRUE(guo.envelope && !guo.envelope->empty);
  EXPECT_EQ(own.spec.alpha_td.min, guo.envelope->alpha_td_min);
  EXPECT_EQ(own.spec.alpha_td.max, guo.envelope->alpha_td_max);
  other.envelope.reset();  // no measured envelope: the flat-foot rule's window
  const PlanningEnvelope rule = planningEnvelope(other);
  EXPECT_NEAR(rule.spec.alpha_td.max, 85.3 * 3.14159265358979323846 / 180.0, 1e-15);
  EXPECT_NEAR(rule.spec.alpha_td.min, 84.4 * 3.14159265358979323846 / 180.0, 1e-15);
}

std::string paramName(const ::testing::TestParamInfo<Param>& info) {
  return std::string(executors()[std::get<0>(info.param)]->robot()) + "_on_" + cases()[std::get<1>(info.param)].name;
}

INSTANTIATE_TEST_SUITE_P(Registry, ExecutorContract,
                         ::testing::Combine(::testing::Range<std::size_t>(0, executors().size()),
                                            ::testing::Range<std::size_t>(0, cases().size())),
                         paramName);
INSTANTIATE_TEST_SUITE_P(Registry, ExecutorOnItsModel, ::testing::ValuesIn(ownPairs()), paramName);

}  // namespace
