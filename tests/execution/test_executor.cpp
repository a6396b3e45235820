// The plan executor on the Tamaddoni 3-link: a planned step on flat ground is tracked within
// tolerance, the closed-form corrections reduce the errors after a perturbed start, and a
// simulator fault is reported as a failed execution with its time. The plans are chains of
// closed-form jumps (apex_map.hpp) for the model's SLIP template; the achieved numbers come
// from the hybrid simulator of the full multibody dynamics, an independent computation.
#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/mujoco/plant.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/planner/planner.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;
namespace terrain = slipstep::terrain;

namespace {

const slipstep::multibody::Robot& robot() {
  static const slipstep::multibody::Robot m = loadModelFile(SLIPSTEP_DATA_DIR "/models/tamaddoni3.json");
  return m;
}

SlipParams templateParams() {
  const SlipTemplate& t = robot().slip;
  SlipSpec s;
  s.mass = t.mass;
  s.k_over_m = t.k / t.mass;
  s.l_k0 = 0.5 * t.l0;
  s.l_act0 = 0.5 * t.l0;
  return SlipParams(s);
}

terrain::Terrain flat() {
  terrain::TerrainSpec s;
  s.name = "flat";
  s.profile = {{-1.0, 0.0}, {3.0, 0.0}};
  return terrain::Terrain(s);
}

// n symmetric jumps from apex a at alpha_td on flat ground.
std::vector<Jump> chain(const SlipParams& p, ApexState a, double alpha_td, int n) {
  std::vector<Jump> v;
  for (int i = 0; i < n; ++i) {
    v.push_back(symmetricJump(p, a, alpha_td, 0.0));
    EXPECT_TRUE(v.back().ok()) << v.back().reason;
    a = v.back().next_apex;
  }
  return v;
}

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

TEST(Executor, SinglePlannedStepOnFlatGroundIsTracked) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 82.0 * kDeg, 1);
  const ExecutionResult r = executePlan(robot(), flat(), p, steps);
  ASSERT_EQ(r.status, ExecutionStatus::tracked) << r.message;
  ASSERT_EQ(r.steps.size(), 1u);
  const ExecutedStep& s = r.steps[0];
  EXPECT_LT(s.foothold_error_rel, 0.02);
  EXPECT_LT(s.apex_height_error_rel, 0.02);
  EXPECT_LT(s.apex_speed_error_rel, 0.03);
  EXPECT_GT(s.min_normal_force, 0.0);
  EXPECT_EQ(s.torques.size(), 2u);
  EXPECT_GT(s.t_takeoff, s.t_touchdown);
  EXPECT_FALSE(r.com_path.empty());
  EXPECT_EQ(r.figures.size(), 3u);  // start, touch-down, take-off
  std::printf("  foothold %.3g%% l0, apex height %.3g%%, speed %.3g%%, impact %.3g J, torques %.3g %.3g N m\n",
              100 * s.foothold_error_rel, 100 * s.apex_height_error_rel, 100 * s.apex_speed_error_rel, s.impact_energy,
              s.torques[0].peak, s.torques[1].peak);
}

TEST(Executor, CorrectionsReduceErrorsAfterAPerturbedStart) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 82.0 * kDeg, 3);
  ExecutorOptions on;
  on.start_offset = ApexState{0.0, 0.0, 0.03};  // 10% fast at the first apex
  ExecutorOptions off = on;
  off.correct_touchdown = false;
  off.correct_takeoff = false;
  const ExecutionResult a = executePlan(robot(), flat(), p, steps, on);
  const ExecutionResult b = executePlan(robot(), flat(), p, steps, off);
  ASSERT_NE(a.status, ExecutionStatus::failed) << a.message;
  ASSERT_NE(b.status, ExecutionStatus::failed) << b.message;
  ASSERT_EQ(a.steps.size(), 3u);
  ASSERT_EQ(b.steps.size(), 3u);
  double fa = 0, fb = 0, ha = 0, hb = 0;
  for (int i = 0; i < 3; ++i) {
    fa = std::max(fa, a.steps[i].foothold_error_rel);
    fb = std::max(fb, b.steps[i].foothold_error_rel);
    ha = std::max(ha, a.steps[i].apex_height_error_rel);
    hb = std::max(hb, b.steps[i].apex_height_error_rel);
    std::printf("  step %d: corrected foothold %.3g%% apex %.3g%% | uncorrected %.3g%% %.3g%%\n", i,
                100 * a.steps[i].foothold_error_rel, 100 * a.steps[i].apex_height_error_rel,
                100 * b.steps[i].foothold_error_rel, 100 * b.steps[i].apex_height_error_rel);
  }
  EXPECT_LT(fa, 0.5 * fb);
  // The README's figures: with the corrections every foothold within 1e-9 of l0; without, the
  // footholds drift 0.8, 2.4 and 4.0 % of l0 (to the 0.05 % it prints them at).
  EXPECT_LT(fa, 1e-9);
  EXPECT_NEAR(b.steps[0].foothold_error_rel, 0.008, 5e-4);
  EXPECT_NEAR(b.steps[1].foothold_error_rel, 0.024, 5e-4);
  EXPECT_NEAR(b.steps[2].foothold_error_rel, 0.040, 5e-4);
  EXPECT_TRUE(a.steps[0].correction.touchdown_corrected);
  EXPECT_TRUE(a.steps[0].correction.takeoff_corrected);
  EXPECT_NE(a.steps[0].alpha_td_applied, a.steps[0].alpha_td_planned);
}

TEST(Executor, FrictionFaultIsReportedAsFailedWithItsTime) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 82.0 * kDeg, 2);
  ExecutorOptions o;
  o.mu = 0.01;  // ice: the touch-down impulse leaves the cone at once
  const ExecutionResult r = executePlan(robot(), flat(), p, steps, o);
  ASSERT_EQ(r.status, ExecutionStatus::failed) << r.message;
  EXPECT_EQ(r.fault, FaultReason::friction_cone) << r.message;
  ASSERT_FALSE(r.steps.empty());
  // The fault is the touch-down impact itself (its impulse leaves the cone), so the step
  // reached its apex and flew but has no touch-down: the fault comes at the flight's expected
  // touch-down (its foot lands at rest, on time to a millisecond).
  const ExecutedStep& s = r.steps.back();
  EXPECT_EQ(s.reached, StepReached::apex);
  EXPECT_NEAR(r.fault_time, s.t_touchdown_expected, 1e-3);
  EXPECT_NE(r.message.find("t = "), std::string::npos);
  const Json j = executionToJson(r, "tamaddoni3")["steps"].back();
  EXPECT_EQ(j["reached"], "apex");
  EXPECT_TRUE(j["t_touchdown"].is_null());
  EXPECT_TRUE(j["t_touchdown_expected"].is_number());
}

// What the report writes for a step that stopped at each stage (ExecutedStep::reached): the
// quantities of the stages it reached, null for the others (never the zeros of an unset field).
TEST(ExecutionReport, AFailedStepWritesNullForWhatItDidNotReach) {
  ExecutionResult r;
  ExecutedStep s;
  s.index = 3;
  s.apex_achieved = {0.1, 0.2, 0.3};
  s.foothold_achieved = {0.4, 0.01};
  s.t_touchdown = 1.5;
  s.l_td_achieved = 0.16;
  s.next_apex_achieved = {0.5, 0.2, 0.3};
  s.t_takeoff = 1.7;
  s.alpha_td_applied = s.correction.alpha_td_applied = 1.4;
  s.correction.alpha_td_planned = 1.41;
  s.alpha_to_applied = std::numeric_limits<double>::quiet_NaN();  // no take-off angle chosen
  const auto write = [&](StepReached reached) {
    r.steps = {s};
    r.steps[0].reached = reached;
    return executionToJson(r, "m")["steps"][0];
  };
  const Json start = write(StepReached::start), apex = write(StepReached::apex), td = write(StepReached::touch_down),
             to = write(StepReached::take_off);
  EXPECT_EQ(start["reached"], "start");
  EXPECT_TRUE(start["apex"]["achieved"].is_null());
  EXPECT_TRUE(start["alpha_td"]["applied"].is_null());
  EXPECT_TRUE(start["corrections"]["alpha_td_delta"].is_null());
  EXPECT_TRUE(apex["apex"]["achieved"].is_object());
  EXPECT_NEAR(apex["corrections"]["alpha_td_delta"].get<double>(), -0.01, 1e-12);
  EXPECT_TRUE(apex["foothold"]["achieved"].is_null());
  EXPECT_TRUE(apex["t_touchdown"].is_null());
  EXPECT_TRUE(apex["corrections"]["takeoff_corrected"].is_null());
  EXPECT_TRUE(td["foothold"]["achieved"].is_object());
  EXPECT_EQ(td["t_touchdown"], 1.5);
  EXPECT_EQ(td["l_td_achieved"], 0.16);
  EXPECT_TRUE(td["alpha_to"]["applied"].is_null());  // NaN: none chosen
  EXPECT_TRUE(td["corrections"]["takeoff_corrected"].is_boolean());
  for (const Json* j : {&start, &apex, &td}) {
    EXPECT_TRUE((*j)["within_tolerance"].is_null());
    EXPECT_TRUE((*j)["next_apex"]["achieved"].is_null());
    EXPECT_TRUE((*j)["t_takeoff"].is_null());
  }
  EXPECT_EQ(to["within_tolerance"], true);
  EXPECT_EQ(to["next_apex"]["achieved"]["x"], 0.5);
  EXPECT_EQ(to["t_takeoff"], 1.7);
}

namespace {

PlantFactory engineFactory(bool mujoco) {
  if (!mujoco) return {};
  return [](const slipstep::multibody::Robot& rb, const terrain::Terrain& t) {
    return std::make_unique<slipstep::mujoco::MujocoPlant>(rb, t);
  };
}

}  // namespace

// Nothing puts a foot on the ground (issue 16). The flight aims the foot at rest 0.1 mm (MuJoCo:
// 0.5 mm) above the ground at its planned time (touchdown_lowering < 0): the old executor snapped such a foot
// into contact at that time; now, on either plant, it is in the air then, the posture is held,
// and the touch-down is the plant's, later, with the foot on the ground. Aimed 7 cm above the
// ground (from an apex of 0.25 m), the foot cannot land within half a flight more: the step
// fails and says how high the foot is.
TEST(Executor, AFootShortOfTheGroundAtThePlannedTimeIsNotPutOnIt) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 84.0 * kDeg, 1);
  const auto from_high = chain(p, ApexState{0.0, 0.25, 0.3}, 84.0 * kDeg, 1);
  const terrain::Terrain ground = flat();
  for (const bool mujoco : {false, true}) {
    SCOPED_TRACE(mujoco ? "mujoco" : "internal");
    ExecutorOptions o;
    // Above the plant's own slack at touch-down: the home guard is exact; MuJoCo's sphere reaches
    // 0.08 mm below the point and its flight tracks to a few hundredths of a mm.
    o.touchdown_lowering = mujoco ? -5e-4 : -1e-4;
    const ExecutionResult r = executePlan(robot(), ground, p, steps, o, engineFactory(mujoco));
    ASSERT_FALSE(r.steps.empty()) << r.message;
    const ExecutedStep& s = r.steps[0];
    EXPECT_GT(s.t_touchdown, s.t_touchdown_expected);  // strictly later than planned
    // On the ground there: the home plant's guard to its event tolerance, MuJoCo within its
    // contact's penetration (the sphere's bottom is at most 0.08 mm below the point, solimp's
    // width 1 mm).
    EXPECT_NEAR(s.foothold_achieved.y, 0.0, mujoco ? 1e-3 : 1e-9);

    o.touchdown_lowering = -0.07;
    const ExecutionResult high = executePlan(robot(), ground, p, from_high, o, engineFactory(mujoco));
    ASSERT_EQ(high.status, ExecutionStatus::failed);
    EXPECT_NE(high.message.find("no touch-down"), std::string::npos) << high.message;
    EXPECT_NE(high.message.find("m above the ground"), std::string::npos) << high.message;
    // The failed step reached its apex and flew, and never touched down: the report has its
    // apex and the applied touch-down angle, and null (not 0) for the foothold and all after it.
    ASSERT_EQ(high.steps.size(), 1u);
    EXPECT_EQ(high.steps[0].reached, StepReached::apex);
    const Json j = executionToJson(high, "tamaddoni3")["steps"][0];
    EXPECT_EQ(j["reached"], "apex");
    EXPECT_TRUE(j["apex"]["achieved"].is_object());
    EXPECT_TRUE(j["alpha_td"]["applied"].is_number());
    for (const char* key : {"within_tolerance", "l_td_achieved", "t_touchdown", "t_takeoff", "impact_energy", "min_normal_force",
                            "max_stance_leg_error"})
      EXPECT_TRUE(j[key].is_null()) << key;
    for (const char* key : {"achieved", "error", "error_rel_l0", "forbidden"}) EXPECT_TRUE(j["foothold"][key].is_null()) << key;
    EXPECT_TRUE(j["next_apex"]["achieved"].is_null());
    EXPECT_TRUE(j["corrections"]["next_apex_predicted"].is_null());
    EXPECT_EQ(j["l_to"]["planned"], from_high[0].l_to);  // the plan's, known before the step
  }
}

// Foot clearance (ExecutorOptions::foot_clearance): a kerb between the footholds of the second
// step, where the plain flight swings its foot, makes the flight touch down on it; with the
// clearance the flight lifts the foot over it and lands where planned, on both plants. The
// other steps' flights, over flat ground, keep the plain profiles or lift a little (the cone
// about the footholds); the report says how much.
TEST(Executor, FootClearanceLiftsTheFlightOverAKerbBetweenFootholds) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 82.0 * kDeg, 3);
  const double mid = 0.5 * (steps[0].touchdown.foothold.x + steps[1].touchdown.foothold.x);
  terrain::TerrainSpec ts;
  ts.name = "kerb";
  ts.profile = {{-1.0, 0.0}, {mid - 0.005, 0.0}, {mid - 0.005, 0.012}, {mid + 0.005, 0.012}, {mid + 0.005, 0.0}, {3.0, 0.0}};
  const terrain::Terrain kerb(ts);
  for (const bool mujoco : {false, true}) {
    SCOPED_TRACE(mujoco ? "mujoco" : "internal");
    ExecutorOptions o;
    o.foot_clearance = 0.0;
    const ExecutionResult plain = executePlan(robot(), kerb, p, steps, o, engineFactory(mujoco));
    ASSERT_EQ(plain.status, ExecutionStatus::failed) << plain.message;
    ASSERT_EQ(plain.steps.size(), 2u) << plain.message;  // the second step's flight does not reach its foothold
    std::printf("  %s, no clearance: %s\n", mujoco ? "MuJoCo" : "internal", plain.message.c_str());
    EXPECT_EQ(plain.steps[1].flight_lift, 0.0);

    const ExecutionResult r = executePlan(robot(), kerb, p, steps, ExecutorOptions{}, engineFactory(mujoco));
    ASSERT_NE(r.status, ExecutionStatus::failed) << r.message;
    ASSERT_EQ(r.steps.size(), 3u);
    EXPECT_GT(r.steps[1].flight_lift, 0.0);
    EXPECT_LT(r.steps[1].foothold_error_rel, 0.02);
    std::printf("  %s, 5 mm clearance: lifts %.4f %.4f %.4f m, second foothold error %.2e l0\n", mujoco ? "MuJoCo" : "internal",
                r.steps[0].flight_lift, r.steps[1].flight_lift, r.steps[2].flight_lift, r.steps[1].foothold_error_rel);
  }
}

// The momentum pivot (ExecutorOptions::momentum_pivot). MuJoCo's sphere foot rolls, and the
// ground force, acting at its moving contact, adds angular momentum about the CoM every stance,
// which the closed form's central force never takes out: H at the touch-downs (from the plant's
// state, by the model's momentum, not by the controller) grows hop by hop. Pivoting each
// stance's closed form H / J_y ahead of the foot takes out what there is: H stays near one
// stance's share. On the internal plant's point foot nothing rolls and the shift is micrometres.
TEST(Executor, MomentumPivotKeepsTheAngularMomentumFromGrowing) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.18, 0.3}, 84.0 * kDeg, 14);
  const Model& m = robot().model;
  Data d(m);
  // |H| at the first stance sample of every step (the touch-down, as the plant ran it).
  auto touchdownMomenta = [&](const ExecutionResult& r) {
    std::vector<double> H;
    int step = -1;
    for (const TrajectorySample& s : r.trajectory)
      if (s.phase == TrajectoryPhase::stance && s.step != step) {
        step = s.step;
        H.push_back(std::abs(angularMomentumAboutCom(m, d, s.q, s.qd)));
      }
    return H;
  };
  ExecutorOptions o;
  o.trajectory_dt = 1e-3;
  o.momentum_pivot = false;
  const ExecutionResult plain = executePlan(robot(), flat(), p, steps, o, engineFactory(true));
  o.momentum_pivot = true;
  const ExecutionResult pivoted = executePlan(robot(), flat(), p, steps, o, engineFactory(true));
  const std::vector<double> H0 = touchdownMomenta(plain), H1 = touchdownMomenta(pivoted);
  ASSERT_EQ(pivoted.steps.size(), steps.size()) << pivoted.message;
  ASSERT_GE(H0.size(), 10u) << plain.message;
  ASSERT_EQ(H1.size(), steps.size());
  std::printf("  |H| at touch-down 10 (kg m^2/s): %.2e without the pivot, %.2e with it (largest over the run %.2e)\n", H0[9],
              H1[9], *std::max_element(H1.begin() + 1, H1.end()));
  EXPECT_GT(H0[9], 5.0 * H0[1]);  // grows: each stance adds about the same
  for (std::size_t k = 1; k < H1.size(); ++k) EXPECT_LT(H1[k], 0.25 * H0[9]) << "touch-down " << k;
  double largest_shift = 0.0;
  for (const ExecutedStep& s : pivoted.steps) largest_shift = std::max(largest_shift, std::abs(s.pivot_shift));
  EXPECT_GT(largest_shift, 1e-5);
  EXPECT_LT(largest_shift, 2e-3);

  const ExecutionResult internal = executePlan(robot(), flat(), p, steps, ExecutorOptions{});
  ASSERT_EQ(internal.steps.size(), steps.size()) << internal.message;
  for (const ExecutedStep& s : internal.steps) EXPECT_LT(std::abs(s.pivot_shift), 1e-5) << s.index;
}

// Plan, execute, replan (ExecutorOptions::replan). A replanner that hands back the steps the
// robot has not made yet changes nothing: the execution equals the open-loop one bit for bit
// (the hook only reads the plant, and the plan it returns is the plan in force).
TEST(ExecutorReplan, ReturningTheRemainingStepsChangesNothing) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 82.0 * kDeg, 4);
  const ExecutionResult open = executePlan(robot(), flat(), p, steps);
  ExecutorOptions o;
  std::vector<std::size_t> called;
  o.replan = [&](std::size_t i, const ApexState& apex) {
    called.push_back(i);
    // The apex the hook is given is the one the robot is on: the step's achieved apex.
    EXPECT_TRUE(std::isfinite(apex.x) && apex.y > 0.1) << i;
    return std::vector<Jump>(steps.begin() + static_cast<std::ptrdiff_t>(i), steps.end());
  };
  const ExecutionResult closed = executePlan(robot(), flat(), p, steps, o);
  EXPECT_EQ(called, (std::vector<std::size_t>{1, 2, 3}));  // before every flight but the first
  ASSERT_EQ(closed.status, open.status) << closed.message;
  ASSERT_EQ(closed.steps.size(), open.steps.size());
  for (std::size_t i = 0; i < open.steps.size(); ++i) {
    EXPECT_EQ(closed.steps[i].foothold_achieved.x, open.steps[i].foothold_achieved.x) << i;
    EXPECT_EQ(closed.steps[i].next_apex_achieved.vx, open.steps[i].next_apex_achieved.vx) << i;
  }
  ASSERT_EQ(closed.replans.size(), 3u);
  for (const ReplanRecord& r : closed.replans) {
    EXPECT_TRUE(r.replaced);
    EXPECT_EQ(r.foothold_shift, 0.0);
    EXPECT_EQ(r.apex.x, closed.steps[static_cast<std::size_t>(r.step)].apex_achieved.x);
  }
  EXPECT_TRUE(open.replans.empty());
}

// A replan that moves the remaining footholds is followed: from step 2 on the robot is judged
// against, and lands on, the new plan (a chain from its actual apex at a steeper angle), and a
// replan that finds nothing keeps the plan in force.
TEST(ExecutorReplan, TheNewPlanIsFollowedAndAnEmptyOneKeepsTheOld) {
  const SlipParams p = templateParams();
  const auto steps = chain(p, ApexState{0.0, 0.172, 0.3}, 82.0 * kDeg, 4);
  ExecutorOptions o;
  std::vector<Jump> second;
  o.replan = [&](std::size_t i, const ApexState& apex) -> std::vector<Jump> {
    if (i != 2) return {};
    second = chain(p, apex, 83.0 * kDeg, 2);
    return second;
  };
  const ExecutionResult r = executePlan(robot(), flat(), p, steps, o);
  ASSERT_EQ(r.status, ExecutionStatus::tracked) << r.message;
  ASSERT_EQ(r.steps.size(), 4u);
  ASSERT_EQ(r.replans.size(), 3u);
  EXPECT_FALSE(r.replans[0].replaced);
  EXPECT_TRUE(r.replans[1].replaced);
  EXPECT_FALSE(r.replans[2].replaced);  // step 3: nothing found, the new plan stays
  EXPECT_EQ(r.replans[1].steps, 2);
  EXPECT_DOUBLE_EQ(r.replans[1].foothold_shift, second[0].touchdown.foothold.x - steps[2].touchdown.foothold.x);
  EXPECT_GT(std::abs(r.replans[1].foothold_shift), 1e-3);  // a steeper landing: a nearer foothold
  EXPECT_EQ(r.steps[1].foothold_planned.x, steps[1].touchdown.foothold.x);
  EXPECT_EQ(r.steps[2].foothold_planned.x, second[0].touchdown.foothold.x);
  EXPECT_EQ(r.steps[3].foothold_planned.x, second[1].touchdown.foothold.x);
  EXPECT_LT(std::abs(r.steps[2].foothold_achieved.x - second[0].touchdown.foothold.x), 1e-6 * p.l0());
  EXPECT_LT(std::abs(r.steps[3].foothold_achieved.x - second[1].touchdown.foothold.x), 1e-6 * p.l0());
}

// The biped's point feet in MuJoCo. Its stance search predicts each stance on the model (point
// feet); MuJoCo runs them on spheres, which roll under the shank: the contact moves r per radian
// the shank turns (about 0.3 rad a stance), an effective pivot the prediction does not have.
// With the model file's 1 mm the apex after each of the first six stances of a flat plan lands
// within 5 mm/s and 2 mm of the search's prediction (measured: 1.3-3.1 mm/s, 0.2-1.4 mm); the
// default 5 mm sphere ends every stance slow and low (measured: 16-54 mm/s, 3-22 mm, growing),
// which is why the file sets 1 mm. The prediction is the controller's, the apex the plant's
// state: nothing here is imposed.
TEST(Executor, BipedPointLikeFootKeepsMuJoCoOnTheStanceSearchsPrediction) {
  const std::string file = SLIPSTEP_DATA_DIR "/requests/garofalo5_flat.json";
  slipstep::planner::PlanRequest req = readPlanRequest(readRequestFile(file), std::filesystem::path(file).parent_path().string());
  req.terrain.profile = {{-1.0, 0.0}, {6.0, 0.0}};
  req.goal_x = 4.0;
  const slipstep::planner::Plan plan = slipstep::planner::plan(req);
  ASSERT_EQ(plan.status, slipstep::planner::PlanStatus::reached) << plan.message;
  ASSERT_GE(plan.steps.size(), 6u);
  const SlipParams p(req.slip);
  const terrain::Terrain ground(req.terrain);
  slipstep::multibody::Robot biped = loadModelFile(SLIPSTEP_DATA_DIR "/models/garofalo5.json");
  ASSERT_EQ(biped.mujoco.foot_radius, 0.001);
  // (achieved - predicted) next apex speed and height of every stance with a prediction.
  auto misses = [&](double radius) {
    biped.mujoco.foot_radius = radius;
    const ExecutionResult r = executePlan(biped, ground, p, plan.steps, ExecutorOptions{}, engineFactory(true));
    std::vector<std::pair<double, double>> m;
    for (const ExecutedStep& s : r.steps)
      if (std::isfinite(s.next_apex_model_predicted.vx) && std::isfinite(s.next_apex_achieved.vx))
        m.emplace_back(s.next_apex_achieved.vx - s.next_apex_model_predicted.vx,
                       s.next_apex_achieved.y - s.next_apex_model_predicted.y);
    return m;
  };
  const auto point_like = misses(0.001), rolling = misses(0.005);
  constexpr std::size_t kStances = 6;
  ASSERT_GE(point_like.size(), kStances);
  ASSERT_GE(rolling.size(), kStances);
  double mean_rolling = 0.0;
  for (std::size_t k = 0; k < kStances; ++k) {
    std::printf("  stance %zu: speed miss %+.1f mm/s (1 mm foot), %+.1f mm/s (5 mm); height %+.1f mm, %+.1f mm\n", k,
                1e3 * point_like[k].first, 1e3 * rolling[k].first, 1e3 * point_like[k].second, 1e3 * rolling[k].second);
    EXPECT_LT(std::abs(point_like[k].first), 0.005) << "stance " << k;
    EXPECT_LT(std::abs(point_like[k].second), 0.002) << "stance " << k;
    mean_rolling += rolling[k].first / kStances;
  }
  EXPECT_LT(mean_rolling, -0.008);  // the rolling sphere: systematically slow
}

namespace {
// The biped's flat plan over \p length m of terrain (the garofalo5_flat request's start and
// template), goal 2 m before its end.
slipstep::planner::PlanRequest bipedFlatRequest(double length) {
  const std::string file = SLIPSTEP_DATA_DIR "/requests/garofalo5_flat.json";
  slipstep::planner::PlanRequest req = readPlanRequest(readRequestFile(file), std::filesystem::path(file).parent_path().string());
  req.terrain.profile = {{-1.0, 0.0}, {length, 0.0}};
  req.goal_x = length - 2.0;
  return req;
}
}  // namespace

// The biped's second stance knob (ExecutorOptions::stance_extension, control/shaped_stance.hpp):
// over a 20-step flat plan in MuJoCo, with the extension every apex stays on the plan (the run
// tracked, apex speed and height errors within a third of their tolerances); with the take-off
// angle as the one knob the stances' misses walk on and the run leaves its tolerances. The
// apexes are the plant's states; the plan is the planner's.
TEST(Executor, BipedStanceExtensionKeepsALongRunOnItsApexes) {
  const slipstep::planner::PlanRequest req = bipedFlatRequest(14.0);
  const slipstep::planner::Plan plan = slipstep::planner::plan(req);
  ASSERT_EQ(plan.status, slipstep::planner::PlanStatus::reached) << plan.message;
  ASSERT_GE(plan.steps.size(), 20u);
  const SlipParams p(req.slip);
  const terrain::Terrain ground(req.terrain);
  const slipstep::multibody::Robot biped = loadModelFile(SLIPSTEP_DATA_DIR "/models/garofalo5.json");
  ExecutorOptions shaped;
  ExecutorOptions one_knob;
  one_knob.stance_extension = 0.0;
  const ExecutionResult a = executePlan(biped, ground, p, plan.steps, shaped, engineFactory(true));
  const ExecutionResult b = executePlan(biped, ground, p, plan.steps, one_knob, engineFactory(true));
  auto worst = [](const ExecutionResult& r, double ExecutedStep::*f) {
    double w = 0.0;
    for (const ExecutedStep& s : r.steps)
      if (std::isfinite(s.*f)) w = std::max(w, std::abs(s.*f));
    return w;
  };
  double largest_extension = 0.0;
  for (const ExecutedStep& s : a.steps) largest_extension = std::max(largest_extension, std::abs(s.stance_extension));
  std::printf("  %zu steps; extension: %s, %zu steps run, apex speed %.2f %%, height %.2f %% (largest extension %.1f mm); "
              "one knob: %s, %zu steps run, apex speed %.2f %%, height %.2f %%\n",
              plan.steps.size(), std::string(toString(a.status)).c_str(), a.steps.size(),
              100 * worst(a, &ExecutedStep::apex_speed_error_rel), 100 * worst(a, &ExecutedStep::apex_height_error_rel),
              1e3 * largest_extension, std::string(toString(b.status)).c_str(), b.steps.size(),
              100 * worst(b, &ExecutedStep::apex_speed_error_rel), 100 * worst(b, &ExecutedStep::apex_height_error_rel));
  EXPECT_EQ(a.status, ExecutionStatus::tracked) << a.message;
  EXPECT_EQ(a.steps.size(), plan.steps.size());
  EXPECT_LT(worst(a, &ExecutedStep::apex_speed_error_rel), shaped.tolerance.apex_speed / 3);
  EXPECT_LT(worst(a, &ExecutedStep::apex_height_error_rel), shaped.tolerance.apex_height / 3);
  EXPECT_GT(largest_extension, 0.0);
  EXPECT_LE(largest_extension, shaped.stance_extension);
  EXPECT_NE(b.status, ExecutionStatus::tracked);
  for (const ExecutedStep& s : b.steps) EXPECT_EQ(s.stance_extension, 0.0);
}

// The biped's swing foot over a step down (ExecutorOptions::foot_clearance): the stance foot
// lands 0.1 m past a 12 cm drop, and as its leg compresses the swing foot, tucked behind, comes
// down onto the higher piece it is over (the terrain of the campaign run garofalo5/steps/0.04/2,
// whose plan put step 2 there). With foot_clearance 0 the run fails there in MuJoCo ("the swing
// foot touched the ground"); with the default the stance search finds the touch on its own model
// and bends the swing knee further mid-stance, and the run tracks.
TEST(Executor, BipedSwingFootClearsTheHigherGroundBehindAStepDown) {
  slipstep::planner::PlanRequest req = bipedFlatRequest(4.0);
  req.terrain.profile = {{-1.0, 0.0},   {1.0, 0.0},    {1.0, 0.051},  {1.5, 0.051},  {1.5, -0.07},
                         {2.0, -0.07},  {2.0, 0.062},  {2.5, 0.062},  {2.5, -0.032}, {3.0, -0.032},
                         {3.0, 0.02},   {4.0, 0.02}};
  req.goal_x = 2.5;
  const slipstep::planner::Plan plan = slipstep::planner::plan(req);
  ASSERT_EQ(plan.status, slipstep::planner::PlanStatus::reached) << plan.message;
  ASSERT_GE(plan.steps.size(), 4u);
  // The premise: a stance foot on the low piece within 0.15 m of the drop behind it.
  ASSERT_GT(plan.steps[2].touchdown.foothold.x, 1.5);
  ASSERT_LT(plan.steps[2].touchdown.foothold.x, 1.65);
  const SlipParams p(req.slip);
  const terrain::Terrain ground(req.terrain);
  const slipstep::multibody::Robot biped = loadModelFile(SLIPSTEP_DATA_DIR "/models/garofalo5.json");
  ExecutorOptions plain;
  plain.foot_clearance = 0.0;
  const ExecutionResult r0 = executePlan(biped, ground, p, plan.steps, plain, engineFactory(true));
  const ExecutionResult r = executePlan(biped, ground, p, plan.steps, ExecutorOptions{}, engineFactory(true));
  std::printf("  clearance 0: %s (%s); default: %s, swing lifts", std::string(toString(r0.status)).c_str(),
              r0.message.c_str(), std::string(toString(r.status)).c_str());
  for (const ExecutedStep& s : r.steps) std::printf(" %.3f", s.swing_lift);
  std::printf(" rad\n");
  EXPECT_EQ(r0.status, ExecutionStatus::failed);
  EXPECT_NE(r0.message.find("swing foot"), std::string::npos) << r0.message;
  for (const ExecutedStep& s : r0.steps) EXPECT_EQ(s.swing_lift, 0.0);
  EXPECT_EQ(r.status, ExecutionStatus::tracked) << r.message;
  ASSERT_GE(r.steps.size(), 3u);
  EXPECT_GT(r.steps[2].swing_lift, 0.0);
  EXPECT_EQ(r.steps[0].swing_lift, 0.0);  // flat ground behind: no lift asked
}
