// Running plans on the 5-DOF biped (issue 9 item 9): a plan made by the planner for the
// garofalo5 model's SLIP template is executed with alternating legs on the floating-base
// multibody model by the hybrid simulator. Checked independently of the executor's own
// bookkeeping, from the recorded states and the multibody functions:
// - the stance CoM follows the active-SLIP closed form's path l(alpha) (ActiveStance, re-solved
//   from the actual touch-down) about the actual foothold, and leaves at its alpha_to;
// - in flight the CoM is ballistic and the angular momentum about the CoM constant (and near
//   zero: the swing leg's take-off rate is searched for it);
// - the footholds and next apexes against the plan, recomputed from the recorded states.
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/dynamics/states.hpp>
#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/dynamics/active_stance.hpp>
#include <slipstep/multibody/kinematics.hpp>
#include <slipstep/execution/robots/garofalo5_run.hpp>
#include <slipstep/planner/planner.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/io/plan_codec.hpp>

using namespace slipstep;
using namespace slipstep::dynamics;
using namespace slipstep::multibody;
using namespace slipstep::execution;
using namespace slipstep::bipedal_slip;
using namespace slipstep::io;

namespace {

const slipstep::multibody::Robot& biped() {
  static const slipstep::multibody::Robot m = loadModelFile(SLIPSTEP_DATA_DIR "/models/garofalo5.json");
  return m;
}

struct Planned {
  slipstep::io::PlanDocument doc;
  terrain::Terrain terrain;
};

Planned planRequest(const std::string& file) {
  const slipstep::io::Json req = slipstep::io::readRequestFile(file);
  const planner::PlanRequest r = slipstep::io::readPlanRequest(req, std::filesystem::path(file).parent_path().string());
  const planner::Plan plan = planner::plan(r);
  EXPECT_EQ(plan.status, planner::PlanStatus::reached) << plan.message;
  return Planned{slipstep::io::planFromJson(slipstep::io::planToJson(plan, r, slipstep::io::PlanModel{"model", "model.json"})), terrain::Terrain(r.terrain)};
}

struct RunOutcome {
  Planned planned;
  ExecutionResult result;
  std::vector<garofalo5::RunSample> trace;
};

RunOutcome execute(const std::string& file) {
  RunOutcome run{planRequest(file), {}, {}};
  ExecutorOptions o;
  for (const auto& f : slipstep::terrain::segment(run.planned.terrain).forbidden) o.forbidden.push_back({f.from, f.to});
  const garofalo5::RunPostures post;
  run.result = garofalo5::executeRun(biped(), run.planned.terrain, run.planned.doc.slip, run.planned.doc.steps, o,
                                     post, &run.trace);
  return run;
}

const RunOutcome& flatRun() {
  static const RunOutcome r = execute(SLIPSTEP_DATA_DIR "/requests/garofalo5_flat.json");
  return r;
}

}  // namespace

TEST(BipedRun, SupportsOnlyTheBiped) {
  EXPECT_EQ(garofalo5::runSupports(biped()), "");
  const slipstep::multibody::Robot hopper = loadModelFile(SLIPSTEP_DATA_DIR "/models/tamaddoni3.json");
  EXPECT_NE(garofalo5::runSupports(hopper), "");
  const Planned& p = flatRun().planned;
  EXPECT_THROW((void)garofalo5::executeRun(hopper, p.terrain, p.doc.slip, p.doc.steps, {}), std::invalid_argument);
  EXPECT_THROW((void)garofalo5::executeRun(biped(), p.terrain, p.doc.slip, {}, {}), std::invalid_argument);
}

// Apex (height, speed) of the ballistic flight that starts at the first recorded sample of
// step `step`'s flight phase whose time is t_from or later: from the CoM state by hand.
ApexState apexFromTrace(const RunOutcome& run, int step, double t_from) {
  const Model& m = biped().model;
  Data d(m);
  for (const garofalo5::RunSample& sm : run.trace) {
    if (sm.stance || sm.step != step || sm.t < t_from - 1e-12) continue;
    const Eigen::Vector2d c = centerOfMass(m, d, sm.q), v = centerOfMassVelocity(m, d, sm.q, sm.qd);
    const double g = m.gravity();
    return ApexState{c.x() + v.x() * v.y() / g, c.y() + v.y() * v.y() / (2.0 * g), v.x()};
  }
  ADD_FAILURE() << "no flight sample of step " << step << " after t = " << t_from;
  return {};
}

// The whole flat plan runs: every planned step is executed with alternating legs, each lands
// within 2 % of l0 of its planned foothold with the shortened touch-down leg, and every next
// apex (recomputed from the recorded flight after take-off, not from the report) is within the
// tolerances (height 2 % of the apex height above the ground, speed 3 %).
TEST(BipedRun, FlatPlanIsTrackedStepByStep) {
  const RunOutcome& run = flatRun();
  const ExecutionResult& r = run.result;
  const auto& steps = run.planned.doc.steps;
  ASSERT_GE(steps.size(), 3u);
  ASSERT_LE(steps.size(), 5u);
  std::printf("  status %s: %s\n", std::string(toString(r.status)).c_str(), r.message.c_str());
  EXPECT_EQ(r.executor, "biped_running");
  EXPECT_EQ(r.status, ExecutionStatus::tracked) << r.message;
  ASSERT_EQ(r.steps.size(), steps.size());
  const double l0 = run.planned.doc.slip.l0();
  const garofalo5::RunPostures post;
  const Model& m = biped().model;
  Data d(m);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const ExecutedStep& s = r.steps[i];
    // The landing foot alternates: left on even steps, right on odd ones.
    const garofalo5::RunSample* td = nullptr;
    for (const garofalo5::RunSample& sm : run.trace)
      if (sm.stance && sm.step == static_cast<int>(i)) {
        td = &sm;
        break;
      }
    ASSERT_NE(td, nullptr) << "step " << i;
    EXPECT_EQ(td->stance_leg, static_cast<int>(i % 2));
    const Eigen::Vector2d foot = pointPosition(m, d, td->q, m.pointIndex(i % 2 ? "foot_r" : "foot_l"));
    EXPECT_LT(std::abs(foot.x() - steps[i].touchdown.foothold.x), 0.02 * l0) << "step " << i;
    EXPECT_NEAR(foot.y(), steps[i].touchdown.foothold.y, 1e-6);
    EXPECT_NEAR(s.l_td_achieved, l0 - post.touchdown_shortening, 1e-6) << "step " << i;
    const double h_next = i + 1 < steps.size() ? steps[i + 1].touchdown.foothold.y : steps[i].touchdown.foothold.y;
    if (i + 1 < steps.size()) {  // the run ends at the last take-off
      const ApexState a = apexFromTrace(run, static_cast<int>(i + 1), s.t_takeoff);
      EXPECT_LT(std::abs(a.y - steps[i].next_apex.y), 0.02 * (steps[i].next_apex.y - h_next)) << "step " << i;
      EXPECT_LT(std::abs(a.vx - steps[i].next_apex.vx), 0.03 * steps[i].next_apex.vx) << "step " << i;
    }
    EXPECT_GT(s.min_normal_force, 0.0);
    for (const JointTorquePeak& tp : s.torques) EXPECT_TRUE(std::isfinite(tp.peak)) << tp.joint;
    std::printf("  step %zu: foothold %+.3g%% l0, next apex height %+.3g%%, speed %+.3g%%, impact %.3g J\n", i,
                100 * s.foothold_error / l0, 100 * s.apex_height_error_rel * (s.apex_height_error < 0 ? -1 : 1),
                100 * s.apex_speed_error_rel * (s.apex_speed_error < 0 ? -1 : 1), s.impact_energy);
  }
}

// Stance: the CoM stays on the commanded path about the actual foothold, the closed form's
// l(alpha) plus the step's extension e s^3, s = (alpha - alpha_td) / (pi - 2 alpha_td) (the
// documented shape, written out here; the output is zero at the touch-down and the
// linearisation exact, so only the integrator's error remains), and the stance ends when the
// leg angle reaches the applied alpha_to.
TEST(BipedRun, StanceCoMFollowsTheClosedFormPath) {
  const RunOutcome& run = flatRun();
  const Model& m = biped().model;
  Data data(m);
  int checked = 0;
  for (const ExecutedStep& s : run.result.steps) {
    ASSERT_TRUE(s.correction.jump.stance.has_value());
    const ActiveStance& st = *s.correction.jump.stance;
    const Eigen::Vector2d foot(s.foothold_achieved.x, s.foothold_achieved.y);
    const double a_td = st.touchdown().alpha;
    auto path = [&](double alpha) {
      const double u = std::max(alpha - a_td, 0.0) / (std::numbers::pi - 2.0 * a_td);
      return st.legLength(alpha) + s.stance_extension * u * u * u;
    };
    double err_l = 0.0, alpha_max = -1.0;
    for (const garofalo5::RunSample& sm : run.trace) {
      if (!sm.stance || sm.step != s.index) continue;
      const Eigen::Vector2d c = centerOfMass(m, data, sm.q) - foot;
      const double l = c.norm(), alpha = std::atan2(c.y(), -c.x());
      err_l = std::max(err_l, std::abs(l - path(alpha)));
      alpha_max = std::max(alpha_max, alpha);
      ++checked;
    }
    std::printf("  step %d stance: extension %.2f mm, max |l - l(alpha)| %.3g m; alpha_to applied %.5f, achieved %.5f rad\n",
                s.index, 1e3 * s.stance_extension, err_l, s.alpha_to_applied, s.alpha_to_achieved);
    EXPECT_LT(err_l, 5e-12);  // the README: the stance path error is below 5e-12 m
    EXPECT_LE(alpha_max, s.alpha_to_applied + 1e-9);
    EXPECT_NEAR(s.alpha_to_achieved, s.alpha_to_applied, 1e-8);
    EXPECT_NEAR(s.l_to_achieved, path(s.alpha_to_applied), 1e-6);
    // The closed form starts at the robot's actual touch-down state.
    EXPECT_NEAR(st.touchdown().alpha, s.alpha_td_achieved, 1e-9);
    EXPECT_NEAR(st.touchdown().l, s.l_td_achieved, 1e-9);
  }
  EXPECT_GT(checked, 50);
}

// The path's first derivative, by the rule the controller's hand derivation uses
// (dl/dalpha = legRate / alphadot), against central differences of eq (5); the second
// derivative is exercised by the path error above (a wrong l'' leaves a visible error).
// And why the leg angle may be left free: on its own path the closed form obeys the point
// mass's angular momentum balance about the foot, d/dt(l^2 alphadot) = -g l cos(alpha)
// (per unit mass, Piovan's angle), here with d/dt = alphadot d/dalpha by central differences.
TEST(BipedRun, ClosedFormPathSlopeAndMomentumBalanceMatchFiniteDifferences) {
  const RunOutcome& run = flatRun();
  const double g = run.planned.doc.slip.g();
  int checked = 0;
  for (const ExecutedStep& s : run.result.steps) {
    const ActiveStance& st = *s.correction.jump.stance;
    const double a0 = st.touchdown().alpha, a1 = s.alpha_to_applied;
    auto H = [&st](double a) { return st.legLength(a) * st.legLength(a) * st.alphadot(a); };
    for (int k = 1; k < 10; ++k) {
      const double a = a0 + (a1 - a0) * k / 10.0, h = 1e-5;
      const double fd = (st.legLength(a + h) - st.legLength(a - h)) / (2 * h);
      EXPECT_NEAR(st.legRate(a) / st.alphadot(a), fd, 1e-7) << a;
      const double dHdt = st.alphadot(a) * (H(a + h) - H(a - h)) / (2 * h);
      EXPECT_NEAR(dHdt, -g * st.legLength(a) * std::cos(a), 1e-6) << a;
      ++checked;
    }
  }
  EXPECT_GE(checked, 27);
}

TEST(BipedRun, FlightIsBallisticWithConstantAngularMomentum) {
  const RunOutcome& run = flatRun();
  const Model& m = biped().model;
  Data data(m);
  const double g = m.gravity();
  int phases = 0;
  for (const ExecutedStep& s : run.result.steps) {
    const garofalo5::RunSample* first = nullptr;
    double err_c = 0.0, err_h = 0.0, h_scale = 0.0;
    double h0 = 0.0;
    Eigen::Vector2d c0, v0;
    for (const garofalo5::RunSample& sm : run.trace) {
      if (sm.stance || sm.step != s.index || sm.t >= s.t_touchdown - 1e-9) continue;
      if (!first) {
        first = &sm;
        c0 = centerOfMass(m, data, sm.q);
        v0 = centerOfMassVelocity(m, data, sm.q, sm.qd);
        h0 = angularMomentumAboutCom(m, data, sm.q, sm.qd);
        continue;
      }
      const double tau = sm.t - first->t;
      const Eigen::Vector2d c_ref = c0 + v0 * tau + Eigen::Vector2d(0.0, -0.5 * g * tau * tau);
      err_c = std::max(err_c, (centerOfMass(m, data, sm.q) - c_ref).norm());
      const double h = angularMomentumAboutCom(m, data, sm.q, sm.qd);
      err_h = std::max(err_h, std::abs(h - h0));
      // Scale: the links' own angular momenta (sum of |I omega| terms) at this sample.
      h_scale = std::max(h_scale, kineticEnergy(m, data, sm.q, sm.qd));
    }
    ASSERT_NE(first, nullptr) << "step " << s.index;
    std::printf("  step %d flight: max CoM deviation from ballistic %.3g m, |H - H0| %.3g kg m^2/s (H0 %.3g)\n",
                s.index, err_c, err_h, h0);
    EXPECT_LT(err_c, 5e-13);  // the README: ballistic to within 5e-13 m
    EXPECT_LT(err_h, 1e-10);  // the README: constant momentum to 1e-10 kg m^2/s
    // The take-off momentum search leaves |H| <= 0.05 kg m^2/s (0 before the first flight).
    EXPECT_LT(std::abs(h0), 0.05 + 1e-9);
    ++phases;
  }
  EXPECT_GE(phases, 1);
}

TEST(BipedRun, RoughPlanIsTrackedOffItsForbiddenFootholds) {
  const RunOutcome run = execute(SLIPSTEP_DATA_DIR "/requests/garofalo5_rough.json");
  std::printf("  status %s: %s\n", std::string(toString(run.result.status)).c_str(), run.result.message.c_str());
  EXPECT_EQ(run.result.status, ExecutionStatus::tracked) << run.result.message;
  ASSERT_EQ(run.result.steps.size(), run.planned.doc.steps.size());
  const Model& m = biped().model;
  Data d(m);
  for (const ExecutedStep& s : run.result.steps) {
    EXPECT_LT(s.foothold_error_rel, 0.02);
    EXPECT_FALSE(s.foothold_forbidden);
    // Independently of the report: the foothold is not inside a forbidden stretch of the terrain.
    for (const garofalo5::RunSample& sm : run.trace)
      if (sm.stance && sm.step == s.index) {
        const Eigen::Vector2d f = pointPosition(m, d, sm.q, m.pointIndex(s.index % 2 ? "foot_r" : "foot_l"));
        EXPECT_FALSE(run.planned.terrain.inForbiddenInterval(f.x())) << "step " << s.index << " at x = " << f.x();
        break;
      }
  }
}

// With the swing rate search off the take-off momentum is left to the posture cubics; the
// report still comes back (the run may degrade or fail, but says so with a step and time).
TEST(BipedRun, WithoutTheMomentumSearchTheRunStillReports) {
  RunOutcome run{planRequest(SLIPSTEP_DATA_DIR "/requests/garofalo5_flat.json"), {}, {}};
  ExecutorOptions o;
  for (const auto& f : slipstep::terrain::segment(run.planned.terrain).forbidden) o.forbidden.push_back({f.from, f.to});
  garofalo5::RunPostures post;
  post.cancel_takeoff_momentum = false;
  post.apex_iterations = 0;
  run.result = garofalo5::executeRun(biped(), run.planned.terrain, run.planned.doc.slip, run.planned.doc.steps, o, post,
                                     &run.trace);
  std::printf("  status %s: %s\n", std::string(toString(run.result.status)).c_str(), run.result.message.c_str());
  EXPECT_NE(run.result.status, ExecutionStatus::tracked);
  EXPECT_FALSE(run.result.message.empty());
  ASSERT_FALSE(run.result.steps.empty());
}

// The stance search integrates its own model at RunPostures::prediction_tolerance; the internal
// plant integrates the same model at the executor's 1e-10. On that plant the only difference
// between a stance's predicted next apex and the one the plant then reaches is the search's
// integration error (the flight's CoM is ballistic whatever the legs do): within 2e-6 m and
// 2e-6 m/s on the flat and rough plans (measured 6e-7 m, 4e-7 m/s at 1e-7: a few times the
// tolerance, as a global error is), against the 1-3 mm/s the model misses MuJoCo by
// (Executor.BipedPointLikeFootKeepsMuJoCoOnTheStanceSearchsPrediction). At the plant's own
// tolerance the two are the same simulation.
TEST(BipedRun, StanceSearchPredictsTheInternalPlantsApexToItsTolerance) {
  auto worstMiss = [](const std::string& file, double tolerance) {
    const Planned planned = planRequest(file);
    ExecutorOptions o;
    for (const auto& f : slipstep::terrain::segment(planned.terrain).forbidden) o.forbidden.push_back({f.from, f.to});
    garofalo5::RunPostures post;
    post.prediction_tolerance = tolerance;
    const ExecutionResult r = garofalo5::executeRun(biped(), planned.terrain, planned.doc.slip, planned.doc.steps, o, post, nullptr);
    EXPECT_EQ(r.status, ExecutionStatus::tracked) << file << ": " << r.message;
    double height = 0.0, speed = 0.0;
    int compared = 0;
    for (const ExecutedStep& s : r.steps) {
      if (!std::isfinite(s.next_apex_model_predicted.vx) || !std::isfinite(s.next_apex_achieved.vx)) continue;
      height = std::max(height, std::abs(s.next_apex_model_predicted.y - s.next_apex_achieved.y));
      speed = std::max(speed, std::abs(s.next_apex_model_predicted.vx - s.next_apex_achieved.vx));
      ++compared;
    }
    EXPECT_GE(compared + 1, static_cast<int>(r.steps.size())) << file;  // all but the last step
    std::printf("  %s at %g: worst predicted - achieved apex %.3g m, %.3g m/s\n", std::filesystem::path(file).stem().c_str(),
                tolerance, height, speed);
    return std::pair{height, speed};
  };
  const garofalo5::RunPostures defaults;
  for (const char* name : {"garofalo5_flat", "garofalo5_rough"}) {
    const std::string file = std::string(SLIPSTEP_DATA_DIR "/requests/") + name + ".json";
    const auto [height, speed] = worstMiss(file, defaults.prediction_tolerance);
    EXPECT_LT(height, 2e-6) << name;
    EXPECT_LT(speed, 2e-6) << name;
    const auto [height_same, speed_same] = worstMiss(file, 1e-10);
    EXPECT_LT(height_same, 1e-12) << name;
    EXPECT_LT(speed_same, 1e-12) << name;
  }
}
