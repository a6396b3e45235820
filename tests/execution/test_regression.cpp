// Planning-vs-execution regression (issues 8, 9 and 16): every case of data/regression/cases.json
// is re-planned from its request and re-executed on its model on both plants, MuJoCo (the
// stored `report`) and the internal hybrid simulator (`internal_report`). The status must be
// the stored one, and a failed run must fail at the same step for the same kind of reason
// (the text up to its first number): a run that fails in an engine stays failed until the
// executor is fixed, and the test says when it changes. Over the steps that ran to their
// take-off, the test fails when a foothold or apex error grows past max(2 x stored, stored +
// 1e-6) (relative errors: of l0, of the apex height, of the speed; + 1e-9 on the internal
// plant), when
// a torque limit is broken or a forbidden foothold touched; the 4-link (flat foot) also when
// the friction use passes mu or the ZMP margin (against the real sole) drops below both its
// stored value - 1 mm and zero. The re-planned plans must equal the stored ones (1e-9). The
// stored plans and reports are rewritten on purpose by scripts/regenerate-regression.sh
// --accept. The 4-link cases rebuild their gaits from data/gaits (as
// `slipstep execute` does) and fail if one had to be optimised.
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/planner/planner.hpp>

#include <gtest/gtest.h>

#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/mujoco/plant.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <string>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/plan_codec.hpp>

using namespace slipstep;
using slipstep::io::Json;

namespace {

const std::string kRegDir = SLIPSTEP_DATA_DIR "/regression";
// An error may grow to twice its stored value, or by an absolute slack (of l0, of the apex
// height, of the speed) when that is more: 1e-6 in MuJoCo, whose stored errors are 1e-4 to a few
// per cent, and 1e-9 in the internal plant, whose foothold errors are 1e-11 of l0 (so that
// figure is held). A change of the executors or the plants that doubles one is a change to
// regenerate on purpose.
[[nodiscard]] double allowed(double stored, double slack) { return std::max(2.0 * stored, stored + slack); }
constexpr double kZmpSlack = 1e-3;  // m

struct Case {
  std::string name, request, model, report, internal_report;
};

std::vector<Case> cases() {
  const Json j = slipstep::io::readRequestFile(kRegDir + "/cases.json");
  std::vector<Case> v;
  for (const Json& c : j["cases"])
    v.push_back({c["name"].get<std::string>(), kRegDir + "/" + c["request"].get<std::string>(),
                 kRegDir + "/" + c["model"].get<std::string>(), kRegDir + "/" + c["report"].get<std::string>(),
                 kRegDir + "/" + c["internal_report"].get<std::string>()});
  return v;
}

// The kind of a failure: its text from "step N" up to the first digit after it.
std::string failureKind(const std::string& message) {
  const std::size_t colon = message.find(':');
  std::size_t end = colon == std::string::npos ? message.size() : colon + 1;
  while (end < message.size() && !std::isdigit(static_cast<unsigned char>(message[end]))) ++end;
  return message.substr(0, end);
}

enum class Engine { mujoco, internal };

void checkCase(const Case& c, Engine engine) {
  SCOPED_TRACE(c.name + (engine == Engine::mujoco ? " (mujoco)" : " (internal)"));
  const Json req = slipstep::io::readRequestFile(c.request);
  const planner::PlanRequest r =
      slipstep::io::readPlanRequest(req, std::filesystem::path(c.request).parent_path().string());
  const planner::Plan plan = planner::plan(r);
  ASSERT_EQ(plan.status, planner::PlanStatus::reached) << plan.message;
  // The plan document reads back to the same jumps (planFromJson re-evaluates every step).
  const slipstep::io::PlanDocument doc = slipstep::io::planFromJson(slipstep::io::planToJson(plan, r, slipstep::io::PlanModel{"model", "model.json"}));
  ASSERT_EQ(doc.steps.size(), plan.steps.size());

  const slipstep::multibody::Robot robot = slipstep::io::loadModelFile(c.model);
  const terrain::Terrain t(r.terrain);
  slipstep::execution::ExecutorOptions o;
  for (const auto& f : slipstep::terrain::segment(t).forbidden) o.forbidden.push_back({f.from, f.to});
  // The 4-link's stored gaits, found as `slipstep execute` finds them (beside the model file).
  o.guo.gait_library = slipstep::io::gaitLibraryFor(robot, c.model, slipstep::io::GaitLibraryChoice{}, "gaits");
  slipstep::execution::PlantFactory plant;
  if (engine == Engine::mujoco)
    plant = [](const slipstep::multibody::Robot& rb, const terrain::Terrain& tr) {
      slipstep::mujoco::PlantOptions po;
      po.record_dt = 1e-3;  // as `slipstep execute`
      return std::make_unique<slipstep::mujoco::MujocoPlant>(rb, tr, po);
    };
  const slipstep::execution::ExecutionResult e = slipstep::execution::executePlan(robot, t, doc.slip, doc.steps, o, plant);
  EXPECT_EQ(e.engine.engine, engine == Engine::mujoco ? "mujoco" : "internal");
  const bool flat_foot = slipstep::execution::guo4::isHopper(robot);
  if (flat_foot) {
    ASSERT_NE(o.guo.gait_library, nullptr) << "no data/gaits library beside " << c.model;
    EXPECT_EQ(e.gaits_optimised, 0) << "a gait of this case is not in data/gaits: run scripts/regenerate-gaits.sh";
  }

  const Json stored = slipstep::io::readRequestFile(engine == Engine::mujoco ? c.report : c.internal_report);
  ASSERT_EQ(stored["status"].get<std::string>(), std::string(toString(e.status))) << e.message;
  const bool failed = e.status == slipstep::execution::ExecutionStatus::failed;
  if (failed) EXPECT_EQ(failureKind(e.message), failureKind(stored["message"].get<std::string>())) << e.message;
  const Json& ss = stored["steps"];
  ASSERT_EQ(ss.size(), e.steps.size()) << "the plan changed its number of steps: regenerate on purpose";
  // A failed run's last step stopped before its take-off: its errors are not measured.
  const std::size_t measured = failed ? e.steps.size() - 1 : e.steps.size();
  for (std::size_t i = 0; i < measured; ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    const slipstep::execution::ExecutedStep& s = e.steps[i];
    const Json& st = ss[i];
    const double f0 = st["foothold"]["error_rel_l0"].get<double>();
    const double h0 = st["next_apex"]["height_error_rel"].get<double>();
    const double v0 = st["next_apex"]["speed_error_rel"].get<double>();
    const double slack = engine == Engine::mujoco ? 1e-6 : 1e-9;
    EXPECT_LE(s.foothold_error_rel, allowed(f0, slack)) << "foothold error (of l0); stored " << f0;
    EXPECT_LE(s.apex_height_error_rel, allowed(h0, slack)) << "apex height error; stored " << h0;
    EXPECT_LE(s.apex_speed_error_rel, allowed(v0, slack)) << "apex speed error; stored " << v0;
    // The real sole's ZMP margin on every measured step, in or out of tolerance.
    if (flat_foot) {
      ASSERT_TRUE(st["zmp_margin"].is_number());
      const double z0 = st["zmp_margin"].get<double>();
      EXPECT_FALSE(s.zmp_margin < std::min(0.0, z0 - kZmpSlack)) << "ZMP margin " << s.zmp_margin << " (stored " << z0 << ")";
    }
    // The physics of a step the stored report has within tolerance must stay sound; a step it
    // stores out of tolerance (the 4-link's real sole in MuJoCo) is held to its errors only.
    if (!st["within_tolerance"].get<bool>()) continue;
    EXPECT_FALSE(s.foothold_forbidden) << "foothold x = " << s.foothold_achieved.x << " is forbidden";
    for (const auto& jp : s.torques) EXPECT_LE(jp.peak, jp.limit) << jp.joint;
    EXPECT_GT(s.min_normal_force, 0.0);
    if (flat_foot) EXPECT_LE(s.peak_friction_use, slipstep::execution::guo4::GaitParams{}.mu) << "friction cone";
  }
}

}  // namespace

TEST(Regression, CasesAreListed) { EXPECT_GE(cases().size(), 9u); }

// Planning is deterministic: every case re-planned from its request gives the stored plan, step
// for step (footholds, apexes and touch-down angles within 1e-9 m, m/s, rad), or the test says
// where the first difference is. A deliberate change is stored by
// scripts/regenerate-regression.sh --accept.
TEST(Regression, ReplannedPlansEqualTheStoredOnes) {
  constexpr double kTol = 1e-9;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Json req = slipstep::io::readRequestFile(c.request);
    const planner::PlanRequest r =
        slipstep::io::readPlanRequest(req, std::filesystem::path(c.request).parent_path().string());
    const Json now = slipstep::io::planToJson(planner::plan(r), r, slipstep::io::PlanModel{"model", "model.json"});
    const Json stored = slipstep::io::readRequestFile(kRegDir + "/" + c.name + ".plan.json");
    ASSERT_EQ(now["status"], stored["status"]);
    ASSERT_EQ(now["steps"].size(), stored["steps"].size()) << "the plan has another number of steps";
    for (std::size_t i = 0; i < now["steps"].size(); ++i) {
      const Json& a = now["steps"][i];
      const Json& b = stored["steps"][i];
      const auto near = [&](const char* what, double x, double y) {
        ASSERT_LE(std::abs(x - y), kTol) << "first difference: step " << i << " " << what << " " << x << " (stored " << y
                                         << ")";
      };
      near("foothold.x", a["foothold"]["x"].get<double>(), b["foothold"]["x"].get<double>());
      near("foothold.y", a["foothold"]["y"].get<double>(), b["foothold"]["y"].get<double>());
      near("alpha_td", a["alpha_td"].get<double>(), b["alpha_td"].get<double>());
      for (const char* k : {"x", "y", "vx"}) {
        near((std::string("apex.") + k).c_str(), a["apex"][k].get<double>(), b["apex"][k].get<double>());
        near((std::string("next_apex.") + k).c_str(), a["next_apex"][k].get<double>(), b["next_apex"][k].get<double>());
      }
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

// The two plants, step by step, on every case the internal plant tracks, over the steps MuJoCo
// runs within its tolerances (up to its first step out of them: the 3-link's three cases degrade
// on the apex speed late in the plan, the biped's at its second step): the achieved footholds and
// next apexes of MuJoCo and of the internal simulator differ by less than the execution
// tolerances (foothold 2 % of l0, apex height 2 % of its height above the ground, speed 3 %);
// measured: at most 0.2 %, 0.27 % and 2.6 % (the internal plant is within 1e-4 of the plan, so
// the difference is MuJoCo's). From the stored reports, which the cases above hold to the runs.
TEST(Regression, EnginesAgreeStepByStepWhileMuJoCoIsWithinTolerance) {
  int compared = 0;
  for (const Case& c : cases()) {
    const Json a = slipstep::io::readRequestFile(c.report), b = slipstep::io::readRequestFile(c.internal_report);
    if (b["status"] != "tracked" || a["status"] == "failed") continue;
    SCOPED_TRACE(c.name);
    ASSERT_EQ(a["steps"].size(), b["steps"].size());
    const std::size_t within = a["first_bad_step"].is_null() ? a["steps"].size() : a["first_bad_step"].get<std::size_t>();
    const slipstep::multibody::Robot robot = slipstep::io::loadModelFile(c.model);
    const double l0 = robot.slip.l0;
    for (std::size_t i = 0; i < within; ++i) {
      const Json& x = a["steps"][i];
      const Json& y = b["steps"][i];
      const double fx = x["foothold"]["achieved"]["x"].get<double>() - y["foothold"]["achieved"]["x"].get<double>();
      EXPECT_LE(std::abs(fx) / l0, 0.02) << "step " << i;
      const double hx = x["next_apex"]["achieved"]["y"].get<double>(), hy = y["next_apex"]["achieved"]["y"].get<double>();
      const double ground = x["foothold"]["planned"]["y"].get<double>();
      EXPECT_LE(std::abs(hx - hy) / (x["next_apex"]["planned"]["y"].get<double>() - ground), 0.02) << "step " << i;
      const double vx = x["next_apex"]["achieved"]["vx"].get<double>(), vy = y["next_apex"]["achieved"]["vx"].get<double>();
      EXPECT_LE(std::abs(vx - vy) / x["next_apex"]["planned"]["vx"].get<double>(), 0.03) << "step " << i;
      ++compared;
    }
  }
  EXPECT_GE(compared, 19);  // the 3-link's three cases: 6, 5 and 8 steps within tolerance
}

TEST(Regression, Tamaddoni3Flat) { checkCase(cases().at(0), Engine::mujoco); }
TEST(Regression, Tamaddoni3FlatInternal) { checkCase(cases().at(0), Engine::internal); }
TEST(Regression, Tamaddoni3Rough) { checkCase(cases().at(1), Engine::mujoco); }
TEST(Regression, Tamaddoni3RoughInternal) { checkCase(cases().at(1), Engine::internal); }
TEST(Regression, Tamaddoni3Water) { checkCase(cases().at(2), Engine::mujoco); }
TEST(Regression, Tamaddoni3WaterInternal) { checkCase(cases().at(2), Engine::internal); }
TEST(Regression, Guo4Flat) { checkCase(cases().at(3), Engine::mujoco); }
TEST(Regression, Guo4FlatInternal) { checkCase(cases().at(3), Engine::internal); }
TEST(Regression, Guo4Rough) { checkCase(cases().at(4), Engine::mujoco); }
TEST(Regression, Guo4RoughInternal) { checkCase(cases().at(4), Engine::internal); }
TEST(Regression, Guo4Water) { checkCase(cases().at(5), Engine::mujoco); }
TEST(Regression, Guo4WaterInternal) { checkCase(cases().at(5), Engine::internal); }
TEST(Regression, Garofalo5Flat) { checkCase(cases().at(6), Engine::mujoco); }
TEST(Regression, Garofalo5FlatInternal) { checkCase(cases().at(6), Engine::internal); }
TEST(Regression, Garofalo5Rough) { checkCase(cases().at(7), Engine::mujoco); }
TEST(Regression, Garofalo5RoughInternal) { checkCase(cases().at(7), Engine::internal); }
TEST(Regression, Garofalo5Water) { checkCase(cases().at(8), Engine::mujoco); }
TEST(Regression, Garofalo5WaterInternal) { checkCase(cases().at(8), Engine::internal); }
