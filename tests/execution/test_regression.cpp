// Planning-vs-execution regression (issues 8 and 9: the hoppers and the running biped): every case of data/regression/cases.json is
// re-planned from its request and re-executed on its model; the test fails when a foothold or
// apex error grows past both its stored value plus a small slack and the absolute tolerance
// (foothold 2% of l0, apex height 2%, speed 3%), when a torque limit is broken, when a
// forbidden foothold is touched, or when the execution fails. The 4-link (flat foot) cases
// also fail when the friction use passes mu or the ZMP margin (against the real sole) drops
// below both its stored value - 1 mm and zero (their gaits are the relaxed problem's: the
// stored margins are negative and the status degraded, see data/regression/README.md). The
// stored reports are rewritten on purpose by scripts/regenerate-regression.sh. The 4-link
// cases rebuild their gaits from data/gaits (as `slipstep execute` does) and fail if one had
// to be optimised.
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/planner/planner.hpp>

#include <gtest/gtest.h>

#include <slipstep/execution/robots/guo4.hpp>

#include <algorithm>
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
constexpr double kSlack = 1e-3;  // relative units of each error (0.1% of l0, of the height, of the speed)
constexpr double kZmpSlack = 1e-3;  // m

struct Case {
  std::string name, request, model, report;
};

std::vector<Case> cases() {
  const Json j = slipstep::io::readRequestFile(kRegDir + "/cases.json");
  std::vector<Case> v;
  for (const Json& c : j["cases"])
    v.push_back({c["name"].get<std::string>(), kRegDir + "/" + c["request"].get<std::string>(),
                 kRegDir + "/" + c["model"].get<std::string>(), kRegDir + "/" + c["report"].get<std::string>()});
  return v;
}

void checkCase(const Case& c) {
  SCOPED_TRACE(c.name);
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
  const slipstep::execution::ExecutionResult e = slipstep::execution::executePlan(robot, t, doc.slip, doc.steps, o);
  ASSERT_NE(e.status, slipstep::execution::ExecutionStatus::failed) << e.message;
  const bool flat_foot = slipstep::execution::guo4::isHopper(robot);
  if (flat_foot) {
    ASSERT_NE(o.guo.gait_library, nullptr) << "no data/gaits library beside " << c.model;
    EXPECT_EQ(e.gaits_optimised, 0) << "a gait of this case is not in data/gaits: run scripts/regenerate-gaits.sh";
  }

  const Json stored = slipstep::io::readRequestFile(c.report);
  ASSERT_EQ(stored["status"].get<std::string>(), std::string(toString(e.status)));
  const Json& ss = stored["steps"];
  ASSERT_EQ(ss.size(), e.steps.size()) << "the plan changed its number of steps: regenerate on purpose";
  const slipstep::execution::ExecutionTolerance tol;
  for (std::size_t i = 0; i < e.steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    const slipstep::execution::ExecutedStep& s = e.steps[i];
    const Json& st = ss[i];
    const double f0 = st["foothold"]["error_rel_l0"].get<double>();
    const double h0 = st["next_apex"]["height_error_rel"].get<double>();
    const double v0 = st["next_apex"]["speed_error_rel"].get<double>();
    EXPECT_FALSE(s.foothold_error_rel > f0 + kSlack && s.foothold_error_rel > tol.foothold)
        << "foothold error " << s.foothold_error_rel << " (stored " << f0 << ")";
    EXPECT_FALSE(s.apex_height_error_rel > h0 + kSlack && s.apex_height_error_rel > tol.apex_height)
        << "apex height error " << s.apex_height_error_rel << " (stored " << h0 << ")";
    EXPECT_FALSE(s.apex_speed_error_rel > v0 + kSlack && s.apex_speed_error_rel > tol.apex_speed)
        << "apex speed error " << s.apex_speed_error_rel << " (stored " << v0 << ")";
    EXPECT_FALSE(s.foothold_forbidden) << "foothold x = " << s.foothold_achieved.x << " is forbidden";
    for (const auto& jp : s.torques) EXPECT_LE(jp.peak, jp.limit) << jp.joint;
    EXPECT_GT(s.min_normal_force, 0.0);
    if (flat_foot) {
      EXPECT_LE(s.peak_friction_use, slipstep::execution::guo4::GaitParams{}.mu) << "friction cone";
      ASSERT_TRUE(st["zmp_margin"].is_number());
      const double z0 = st["zmp_margin"].get<double>();
      EXPECT_FALSE(s.zmp_margin < std::min(0.0, z0 - kZmpSlack)) << "ZMP margin " << s.zmp_margin << " (stored " << z0 << ")";
    }
  }
}

}  // namespace

TEST(Regression, CasesAreListed) { EXPECT_GE(cases().size(), 9u); }

TEST(Regression, Tamaddoni3Flat) { checkCase(cases().at(0)); }
TEST(Regression, Tamaddoni3Rough) { checkCase(cases().at(1)); }
TEST(Regression, Tamaddoni3Water) { checkCase(cases().at(2)); }
TEST(Regression, Guo4Flat) { checkCase(cases().at(3)); }
TEST(Regression, Guo4Rough) { checkCase(cases().at(4)); }
TEST(Regression, Guo4Water) { checkCase(cases().at(5)); }
TEST(Regression, Garofalo5Flat) { checkCase(cases().at(6)); }
TEST(Regression, Garofalo5Rough) { checkCase(cases().at(7)); }
TEST(Regression, Garofalo5Water) { checkCase(cases().at(8)); }
