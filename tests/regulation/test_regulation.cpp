// Speed and apex-height regulation (issue 6), checked against independent computations:
// the numerical SLIP integrator, dense scans of the take-off angle, the eq (10) formula in
// polar form, and dense sampling of the foot path.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <slipstep/dynamics/slip_integrator.hpp>
#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/generators.hpp>

namespace slipstep::regulation {
namespace {
using namespace slipstep::dynamics;
constexpr double kPi = std::numbers::pi;
const double kTd = 80.0 * kPi / 180.0;

// The paper's terrain for Figs 7-8 is "rough, errors often over 50% of the leg length":
// gaussian-steps, sigma 0.3 m, 0.6 m pieces, 2 m flat lead-in, seed 14 (on it all four
// scenarios complete 12 steps; 2-6 steps land more than 0.5 m off the sensed ground).
constexpr std::uint64_t kSeed = 14;
terrain::Terrain roughTerrain(std::uint64_t seed = kSeed, double sigma = 0.3) {
  terrain::GaussianStepsParams gp;
  gp.length = 60.0;
  gp.sigma = sigma;
  gp.step = 0.6;
  gp.seed = seed;
  return terrain::Terrain(terrain::generateGaussianSteps(gp));
}
terrain::Terrain flatTerrain() {
  terrain::TerrainSpec s;
  s.name = "flat";
  s.profile = {{-5.0, 0.0}, {500.0, 0.0}};
  return terrain::Terrain(s);
}
SlipParams paperParams(double l_max = 1.2) {
  SlipSpec s = paperRegulationSlip();
  s.l_to.max = l_max;
  return SlipParams(s);
}
ActiveStance stanceFrom(const SlipParams& p, const ApexState& a, double h = 0.0) {
  TouchDown td;
  EXPECT_EQ(touchDown(p, a, kTd, h, td), JumpStatus::ok);
  return ActiveStance(p.g(), p.kOverM(), p.l0(), td.polar);
}

// Re-simulates every reported step with the numerical integrator (eq 3 actuator fed back
// at the measured angle, stance ended at the reported alpha_to on the real foothold) and
// checks the achieved value there.
void resimulate(const SlipParams& p, const ExperimentResult& r, RegulationTarget kind) {
  for (const ExperimentStep& s : r.steps) {
    const Jump& j = s.jump;
    const ActiveStance st = *j.stance;
    IntegratorOptions opt;
    opt.abs_tol = opt.rel_tol = 1e-13;
    const NumericalJump n = integrateJump(
        p, j.apex, j.alpha_td, j.touchdown.foothold.y,
        [st](const StanceSample& q) { return st.actuator(q.alpha); },
        {StanceEnd::Kind::angle, j.alpha_to}, opt);
    ASSERT_EQ(n.status, IntegrationStatus::ok) << "step " << s.index << ": " << n.reason;
    EXPECT_NEAR(n.foothold.x, j.touchdown.foothold.x, 1e-9);
    EXPECT_NEAR(n.l_to, j.l_to, 1e-8);
    EXPECT_LE(n.l_to, p.lToBounds().max + 1e-8);
    const double achieved = kind == RegulationTarget::speed ? n.next_apex.vx
                                                            : n.next_apex.y - n.foothold.y;
    EXPECT_NEAR(achieved, s.achieved, 1e-7) << "step " << s.index;
    if (s.on_target) EXPECT_NEAR(achieved, s.target, 1e-7) << "step " << s.index;
  }
}

ExperimentResult runPaper(const SlipParams& p, const terrain::Terrain& t, ApexState start,
                          RegulationTarget kind, double target, int steps = 12) {
  ExperimentSpec e;
  e.start = start;
  e.alpha_td = kTd;
  e.kind = kind;
  e.target = target;
  e.steps = steps;
  e.check_leg_clearance = false;  // the paper's point-foot model (see the header)
  return runExperiment(p, t, e);
}

void printRun(const char* name, const ExperimentResult& r) {
  std::printf("%s: %s, steps_to_target %d, held %d\n", name, std::string(toString(r.status)).c_str(),
              r.steps_to_target, r.held);
  for (const auto& s : r.steps)
    std::printf("  step %2d: range [%.4f (%s), %.4f (%s)] alpha_to %.4f l_to %.4f achieved %.4f "
                "reachable %d ground err %+.3f\n",
                s.index, s.range.min, s.range.min_limited_by.c_str(), s.range.max,
                s.range.max_limited_by.c_str(), s.jump.alpha_to, s.jump.l_to, s.achieved,
                s.reachable, s.ground_error);
}

// ---- paper scenarios ----------------------------------------------------------------------

TEST(PaperScenario, SpeedUpTo2p5OnRoughTerrain) {
  // Paper: 2 steps. With l_max = 1.2 l0 (20% of the leg length) the first stance can reach
  // up to 2.5134 m/s, so one step suffices; with l_max = l_k0 + 1.2 l_act0 = 1.1 m (20% of
  // the actuator's rest length) the first step tops out at 2.2541 m/s and the paper's two
  // steps follow. Both are checked.
  const terrain::Terrain t = roughTerrain();
  const SlipParams p = paperParams(1.2);
  const ExperimentResult r = runPaper(p, t, {0, 1.3, 2.0}, RegulationTarget::speed, 2.5);
  printRun("speed 2 -> 2.5, l_max 1.2", r);
  ASSERT_EQ(r.status, ExperimentStatus::completed) << r.message;
  EXPECT_EQ(r.steps_to_target, 1);
  EXPECT_TRUE(r.held);
  EXPECT_NEAR(r.steps[0].range.max, 2.5134, 1e-4);
  int big = 0;
  for (const auto& s : r.steps) big += std::fabs(s.ground_error) > 0.5;
  EXPECT_GE(big, 2);  // rough as the paper's: errors over half a leg length
  resimulate(p, r, RegulationTarget::speed);

  const SlipParams p11 = paperParams(1.1);
  const ExperimentResult r2 = runPaper(p11, t, {0, 1.3, 2.0}, RegulationTarget::speed, 2.5);
  printRun("speed 2 -> 2.5, l_max 1.1", r2);
  ASSERT_EQ(r2.status, ExperimentStatus::completed) << r2.message;
  EXPECT_EQ(r2.steps_to_target, 2);
  EXPECT_TRUE(r2.held);
  EXPECT_FALSE(r2.steps[0].reachable);
  EXPECT_NEAR(r2.steps[0].achieved, r2.steps[0].range.max, 1e-12);
  EXPECT_NEAR(r2.steps[0].jump.l_to, 1.1, 1e-12);
  resimulate(p11, r2, RegulationTarget::speed);
}

TEST(PaperScenario, SpeedDownTo2InOneStep) {
  const terrain::Terrain t = roughTerrain();
  for (double l_max : {1.2, 1.1}) {
    const SlipParams p = paperParams(l_max);
    const ExperimentResult r = runPaper(p, t, {0, 2.5, 2.3}, RegulationTarget::speed, 2.0);
    printRun("speed 2.3 -> 2", r);
    ASSERT_EQ(r.status, ExperimentStatus::completed) << r.message;
    EXPECT_EQ(r.steps_to_target, 1);
    EXPECT_TRUE(r.held);
    resimulate(p, r, RegulationTarget::speed);
  }
}

TEST(PaperScenario, HeightRegulation) {
  const terrain::Terrain t = roughTerrain();
  const SlipParams p = paperParams(1.2);
  const ExperimentResult a = runPaper(p, t, {0, 2.3, 2.3}, RegulationTarget::height, 1.5);
  printRun("height 1.5 from {0, 2.3, 2.3}", a);
  ASSERT_EQ(a.status, ExperimentStatus::completed) << a.message;
  EXPECT_EQ(a.steps_to_target, 1);
  EXPECT_TRUE(a.held);
  resimulate(p, a, RegulationTarget::height);
  const ExperimentResult b = runPaper(p, t, {0, 1.3, 2.0}, RegulationTarget::height, 1.7);
  printRun("height 1.7 from {0, 1.3, 2}", b);
  ASSERT_EQ(b.status, ExperimentStatus::completed) << b.message;
  EXPECT_EQ(b.steps_to_target, 1);
  EXPECT_TRUE(b.held);
  resimulate(p, b, RegulationTarget::height);
  // With l_max = 1.1 m the first stance reaches only 1.6856 m: more than one step (three
  // on this terrain: the second landing is 0.40 m higher than sensed).
  const SlipParams p11 = paperParams(1.1);
  const ExperimentResult c = runPaper(p11, t, {0, 1.3, 2.0}, RegulationTarget::height, 1.7);
  ASSERT_EQ(c.status, ExperimentStatus::completed) << c.message;
  EXPECT_FALSE(c.steps[0].reachable);
  EXPECT_NEAR(c.steps[0].achieved, 1.6856, 1e-4);
  EXPECT_EQ(c.steps_to_target, 3);
  resimulate(p11, c, RegulationTarget::height);
}

// ---- one stance -----------------------------------------------------------------------------

std::vector<ApexState> sampleApexes() {
  std::vector<ApexState> v{{0, 1.3, 2.0}, {0, 2.5, 2.3}, {0, 2.3, 2.3}, {0, 2.097, 2.5}};
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 12; ++i) v.push_back({0, 1.05 + 1.6 * U(rng), 1.0 + 2.5 * U(rng)});
  return v;
}

TEST(Stance, DerivedPolynomialsVanishAtTheValue) {
  const SlipParams p = paperParams();
  for (const ApexState& a : sampleApexes()) {
    const ActiveStance st = stanceFrom(p, a);
    for (double alpha : {1.6, 1.7, 1.8, 1.9}) {
      if (!(st.alphadot(alpha) > 0.0)) continue;
      const double z = std::sqrt(st.alphadot(alpha));
      EXPECT_NEAR(alphaToFromZ(st, z), alpha, 1e-10);
      for (auto kind : {RegulationTarget::speed, RegulationTarget::height}) {
        const auto c = regulationPolynomial(p.g(), st.A(), st.c1(), st.c2(), kind,
                                            regulatedValue(st, p.g(), kind, alpha));
        double v = 0.0, scale = 0.0, zk = 1.0;
        for (double ck : c) { v += ck * zk; scale += std::fabs(ck * zk); zk *= z; }
        EXPECT_LE(std::fabs(v), 1e-12 * scale) << toString(kind) << " alpha " << alpha;
      }
    }
  }
}

TEST(Stance, RootsSatisfyEq10And13AndArePolynomialRoots) {
  const SlipParams p = paperParams();
  int solved = 0;
  for (const ApexState& a : sampleApexes()) {
    const ActiveStance st = stanceFrom(p, a);
    for (auto kind : {RegulationTarget::speed, RegulationTarget::height}) {
      const ReachableRange rr = reachableRange(p, st, kind);
      if (rr.empty) continue;
      for (double f : {0.05, 0.3, 0.5, 0.7, 0.95}) {
        const double target = rr.min + f * (rr.max - rr.min);
        const TakeoffChoice ch = chooseTakeoff(p, st, kind, target);
        ASSERT_TRUE(ch.found);
        if (rr.has_gaps && !ch.reachable) continue;
        ASSERT_TRUE(ch.reachable);
        ++solved;
        // Eq (10) / (13) evaluated from the polar state, independent of the z forms.
        const PolarState s = st.stateAt(ch.alpha_to);
        const double ca = std::cos(s.alpha), sa = std::sin(s.alpha);
        const double rhs = kind == RegulationTarget::speed
            ? -s.ldot * ca + s.alphadot * s.l * sa
            : s.l * sa + std::pow(s.ldot * sa + s.l * s.alphadot * ca, 2) / (2 * p.g());
        EXPECT_NEAR(rhs, target, 1e-10);
        // The jump the apex map builds at that angle is feasible and reaches the target.
        const Jump j = jumpWithAlphaTo(p, a, kTd, 0.0, ch.alpha_to);
        ASSERT_TRUE(j.ok()) << j.reason;
        EXPECT_LE(j.l_to, 1.2 + 1e-12);
        EXPECT_NEAR(kind == RegulationTarget::speed ? j.next_apex.vx : j.next_apex.y, target, 1e-10);
        // Polynomial cross-check: its positive roots, found by an independent dense sign
        // scan in z, include the chosen z, which is the earliest feasible one.
        const auto c = regulationPolynomial(p.g(), st.A(), st.c1(), st.c2(), kind, target);
        auto P = [&](double z) { double v = 0, zk = 1; for (double ck : c) { v += ck * zk; zk *= z; } return v; };
        const double z_star = std::sqrt(st.alphadot(ch.alpha_to));
        const double z0 = 1e-6, z1 = 3.0 * std::sqrt(std::fabs(st.A()) + std::fabs(st.c1()));
        std::vector<double> feasible_roots;
        const int n = 200000;
        for (int i = 0; i < n; ++i) {
          double lo = z0 + (z1 - z0) * i / n, hi = z0 + (z1 - z0) * (i + 1) / n;
          if ((P(lo) < 0) == (P(hi) < 0)) continue;
          for (int it = 0; it < 100; ++it) { const double m = 0.5 * (lo + hi); ((P(lo) < 0) == (P(m) < 0) ? lo : hi) = m; }
          const double alpha = alphaToFromZ(st, lo);
          if (std::isfinite(alpha) && jumpWithAlphaTo(p, a, kTd, 0.0, alpha).ok()) feasible_roots.push_back(lo);
        }
        ASSERT_FALSE(feasible_roots.empty());
        double best = feasible_roots.front();
        for (double z : feasible_roots)
          if (alphaToFromZ(st, z) < alphaToFromZ(st, best)) best = z;
        EXPECT_NEAR(best, z_star, 1e-8);
      }
    }
  }
  EXPECT_GE(solved, 100);
}

TEST(Stance, ReachableRangeMatchesDenseScanOfAlphaTo) {
  const SlipParams p = paperParams();
  for (const ApexState& a : sampleApexes()) {
    const ActiveStance st = stanceFrom(p, a);
    for (auto kind : {RegulationTarget::speed, RegulationTarget::height}) {
      const ReachableRange rr = reachableRange(p, st, kind);
      // Scan with the apex map as the feasibility oracle.
      double lo = 1e300, hi = -1e300, a_lo = 0, a_hi = 0;
      const int n = 20000;
      for (int i = 0; i <= n; ++i) {
        const double alpha = kPi / 2 + (kPi / 2) * i / (n + 1.0);
        const Jump j = jumpWithAlphaTo(p, a, kTd, 0.0, alpha);
        if (!j.ok()) continue;
        const double v = kind == RegulationTarget::speed ? j.next_apex.vx : j.next_apex.y;
        if (v < lo) { lo = v; a_lo = alpha; }
        if (v > hi) { hi = v; a_hi = alpha; }
      }
      if (lo > hi) { EXPECT_TRUE(rr.empty); continue; }
      ASSERT_FALSE(rr.empty);
      // The exact range contains the scan and is tight to the scan spacing.
      const double tol = 2e-3 * (1.0 + std::fabs(hi));
      EXPECT_LE(rr.min, lo + 1e-12);
      EXPECT_GE(rr.max, hi - 1e-12);
      EXPECT_NEAR(rr.min, lo, tol) << toString(kind) << " a_lo " << a_lo;
      EXPECT_NEAR(rr.max, hi, tol) << toString(kind) << " a_hi " << a_hi;
      EXPECT_LE(rr.l_to_at_max, 1.2 + 1e-12);
    }
  }
}

TEST(Stance, PaperEndsOfTheSpeedRange) {
  // Paper: max at the l_to limit (eq 11-12), min at alpha_to = pi/2. Found: the max is at
  // l_to = l_max; the min is the pi/2 limit (where vy_to -> 0) unless l(pi/2) < l_to.min,
  // in which case the l_to.min end bounds it.
  const SlipParams p = paperParams();
  const ActiveStance st = stanceFrom(p, {0, 1.3, 2.0});
  const ReachableRange r = reachableRange(p, st, RegulationTarget::speed);
  EXPECT_EQ(r.max_limited_by, "l_to.max");
  EXPECT_NEAR(r.l_to_at_max, 1.2, 1e-12);
  // Eq (11): z_hat = (c2 + sqrt(c2^2 + 4 g l_max / A)) / (2 l_max) is z at that end.
  const double A = st.A(), c2 = st.c2(), g = p.g();
  EXPECT_NEAR(std::sqrt(st.alphadot(r.alpha_to_at_max)),
              (c2 + std::sqrt(c2 * c2 + 4 * g * 1.2 / A)) / (2 * 1.2), 1e-9);
  EXPECT_NEAR(r.alpha_to_at_min, kPi / 2, 1e-6);
  EXPECT_NEAR(r.min, takeoffSpeed(st, kPi / 2), 1e-6);
  const ReachableRange r2 = reachableRange(p, stanceFrom(p, {0, 2.5, 2.3}), RegulationTarget::speed);
  EXPECT_EQ(r2.min_limited_by, "l_to.min");
  EXPECT_NEAR(r2.l_to_at_min, 0.8, 1e-12);
}

TEST(Stance, CurrentSpeedIsAlwaysReachable) {
  // The symmetric take-off (l_to = l0) keeps the speed: it lies in every range.
  const SlipParams p = paperParams();
  for (const ApexState& a : sampleApexes()) {
    const ReachableRange r = reachableRange(p, stanceFrom(p, a), RegulationTarget::speed);
    ASSERT_FALSE(r.empty);
    EXPECT_LE(r.min, a.vx + 1e-12);
    EXPECT_GE(r.max, a.vx - 1e-12);
  }
}

// ---- unreachable targets --------------------------------------------------------------------

TEST(Experiment, UnreachableTargetsApproachMonotonicallyWithinTheLimit) {
  const SlipParams p = paperParams();
  const terrain::Terrain flat = flatTerrain();
  const terrain::Terrain rough = roughTerrain();
  struct Case { ApexState a; RegulationTarget k; double t; bool rough; };
  for (const Case& c : {Case{{0, 1.3, 2.0}, RegulationTarget::speed, 4.5, true},
                        Case{{0, 2.5, 2.3}, RegulationTarget::speed, 1.5, false},
                        Case{{0, 1.3, 2.0}, RegulationTarget::height, 3.0, false},
                        Case{{0, 2.6, 2.0}, RegulationTarget::height, 1.1, false}}) {
    const ExperimentResult r = runPaper(p, c.rough ? rough : flat, c.a, c.k, c.t, 8);
    SCOPED_TRACE(std::string(toString(c.k)) + " " + std::to_string(c.t));
    // Slowing down to the pi/2 end of the range leaves almost no vertical speed: the next
    // apex can be too low for alpha_td (a status, foot_below_ground), so >= 1 step here.
    ASSERT_GE(r.steps.size(), 1u) << r.message;
    double prev = c.k == RegulationTarget::speed ? std::fabs(c.a.vx - c.t) : std::fabs(c.a.y - c.t);
    EXPECT_FALSE(r.steps[0].reachable);
    bool reached = false;
    for (const auto& s : r.steps) {
      EXPECT_LE(s.jump.l_to, 1.2 + 1e-12);
      EXPECT_GE(s.jump.l_to, 0.8 - 1e-12);
      EXPECT_LE(std::fabs(s.error), prev + 1e-12) << "step " << s.index;
      EXPECT_LT(std::fabs(s.error), prev) << "step " << s.index;  // strictly, until reached
      if (!s.reachable) {
        EXPECT_FALSE(reached);
        EXPECT_NEAR(s.achieved, s.error > 0 ? s.range.min : s.range.max, 1e-12);
      } else {
        reached = true;
        break;
      }
      prev = std::fabs(s.error);
    }
    resimulate(p, r, c.k);
  }
}

// ---- blind contact --------------------------------------------------------------------------

TEST(Blind, ContactAgreesWithDenseSamplingOfTheFootPath) {
  const SlipParams p = paperParams();
  const terrain::Terrain t = roughTerrain(kSeed, 0.3);
  const terrain::Clearance ground(t);
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int risers = 0, checked = 0;
  for (int i = 0; i < 300; ++i) {
    const ApexState a{2.0 + 50.0 * U(rng), 1.2 + 1.5 * U(rng), 0.5 + 3.0 * U(rng)};
    const BlindContact c = blindContact(ground, p, a, kTd);
    const double fx = a.x + std::cos(kTd), fy = a.y - std::sin(kTd);
    if (!(fy > t.groundHeight(fx))) { EXPECT_EQ(c.status, ContactStatus::foot_below_ground); continue; }
    // Independent: march the foot path in dx steps, first sample at or below the ground.
    const double dx = 1e-5;
    double x_hit = -1;
    for (double x = fx; x < t.xMax(); x += dx) {
      const double u = (x - fx) / a.vx;
      if (fy - 0.5 * 9.81 * u * u <= t.groundHeight(x)) { x_hit = x; break; }
    }
    if (x_hit < 0) { EXPECT_EQ(c.status, ContactStatus::no_contact); continue; }
    ASSERT_EQ(c.status, ContactStatus::ok);
    EXPECT_LE(c.foothold.x, x_hit + 1e-9);
    EXPECT_GE(c.foothold.x, x_hit - dx - 1e-9);
    const double u = (c.foothold.x - fx) / a.vx;
    EXPECT_NEAR(c.foothold.y, fy - 0.5 * 9.81 * u * u, 1e-9);
    EXPECT_NEAR(c.t_descent, u, 1e-12);
    risers += c.on_riser;
    ++checked;
  }
  EXPECT_GE(checked, 150);
  EXPECT_GE(risers, 5);  // the walls of the steps are met too
}

TEST(Blind, TouchDownIsTheApexMapTouchDownOnTheRealFoothold) {
  const SlipParams p = paperParams();
  const terrain::Terrain t = roughTerrain();
  const ExperimentResult r = runPaper(p, t, {0, 1.3, 2.0}, RegulationTarget::speed, 2.5);
  ASSERT_EQ(r.status, ExperimentStatus::completed);
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const auto& s = r.steps[i];
    EXPECT_NEAR(s.jump.touchdown.foothold.y, s.ground_error + s.sensed_ground, 1e-12);
    if (i > 0) {
      EXPECT_EQ(s.sensed_ground, r.steps[i - 1].jump.touchdown.foothold.y);
      EXPECT_EQ(s.jump.apex.x, r.steps[i - 1].jump.next_apex.x);
    }
    // The sensed (flat) prediction differs from the real foothold exactly when the ground does.
    if (std::fabs(s.ground_error) > 1e-9)
      EXPECT_GT(std::fabs(s.predicted_foothold_x - s.jump.touchdown.foothold.x), 1e-9);
  }
}

TEST(Experiment, FailuresAreStatuses) {
  const SlipParams p = paperParams();
  // Off the end of the terrain: no contact.
  terrain::TerrainSpec s;
  s.profile = {{0.0, 0.0}, {3.0, 0.0}};
  const terrain::Terrain shortT(s);
  ExperimentResult r = runPaper(p, shortT, {0, 1.3, 2.0}, RegulationTarget::speed, 2.0, 10);
  EXPECT_EQ(r.status, ExperimentStatus::failed);
  EXPECT_EQ(r.failure, ExperimentFailure::no_contact);
  ASSERT_TRUE(r.failed_step.has_value());
  EXPECT_FALSE(r.message.empty());
  // An apex below the leg: the foot starts in the ground.
  r = runPaper(p, flatTerrain(), {0, 0.9, 2.0}, RegulationTarget::speed, 2.0);
  EXPECT_EQ(r.failure, ExperimentFailure::foot_below_ground);
  EXPECT_TRUE(r.steps.empty());
  // A wall ahead: the body meets it.
  s.profile = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 3.0}, {9.0, 3.0}};
  r = runPaper(p, terrain::Terrain(s), {0, 1.3, 2.0}, RegulationTarget::speed, 2.0);
  EXPECT_EQ(r.status, ExperimentStatus::failed);
  EXPECT_TRUE(r.failure == ExperimentFailure::body_hits_ground || r.failure == ExperimentFailure::jump_infeasible ||
              r.failure == ExperimentFailure::foot_below_ground) << toString(r.failure);
}

TEST(Experiment, BadInputsNameTheField) {
  const SlipParams p = paperParams();
  const terrain::Terrain t = flatTerrain();
  auto expectField = [&](ExperimentSpec e, const std::string& field) {
    try {
      (void)runExperiment(p, t, e);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& ex) {
      EXPECT_EQ(std::string(ex.what()).rfind(field + ":", 0), 0u) << ex.what();
    }
  };
  ExperimentSpec ok;
  ok.start = {0, 1.3, 2.0};
  ExperimentSpec e = ok; e.start.vx = 0.0; expectField(e, "start.vx");
  e = ok; e.start.y = NAN; expectField(e, "start.y");
  e = ok; e.start.x = INFINITY; expectField(e, "start.x");
  e = ok; e.alpha_td = 1.6; expectField(e, "alpha_td");
  e = ok; e.target = -1.0; expectField(e, "target");
  e = ok; e.target = NAN; expectField(e, "target");
  e = ok; e.steps = 0; expectField(e, "steps");
  e = ok; e.tolerance = 0.0; expectField(e, "tolerance");
  e = ok; e.stance_samples = 1; expectField(e, "stance_samples");
  e = ok; e.max_contact_distance = -1.0; expectField(e, "max_contact_distance");
  e = ok; e.initial_sensed_ground = NAN; expectField(e, "initial_sensed_ground");
  EXPECT_THROW((void)chooseTakeoff(p, stanceFrom(p, {0, 1.3, 2.0}), RegulationTarget::speed, NAN),
               std::invalid_argument);
  EXPECT_EQ(regulationTargetFromString("speed"), RegulationTarget::speed);
  EXPECT_EQ(regulationTargetFromString("height"), RegulationTarget::height);
  EXPECT_FALSE(regulationTargetFromString("Speed").has_value());
}

TEST(Experiment, LegClearanceCheckCatchesRiserLandings) {
  // With the leg check on, the same rough run stops with a leg collision or completes;
  // never silently differs in the steps it did run.
  const SlipParams p = paperParams();
  const terrain::Terrain t = roughTerrain(3, 0.1);
  ExperimentSpec e;
  e.start = {0, 1.3, 2.0};
  e.alpha_td = kTd;
  e.target = 2.5;
  e.steps = 12;
  const ExperimentResult on = runExperiment(p, t, e);
  e.check_leg_clearance = false;
  const ExperimentResult off = runExperiment(p, t, e);
  ASSERT_EQ(off.status, ExperimentStatus::completed);
  ASSERT_LE(on.steps.size(), off.steps.size());
  for (std::size_t i = 0; i < on.steps.size(); ++i)
    EXPECT_EQ(on.steps[i].jump.alpha_to, off.steps[i].jump.alpha_to);
  if (on.status == ExperimentStatus::failed) EXPECT_EQ(on.failure, ExperimentFailure::leg_hits_ground);
}

}  // namespace
}  // namespace slipstep::regulation
