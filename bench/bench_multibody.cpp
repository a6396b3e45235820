// slipstep_bench_multibody: planar multibody dynamics of the Garofalo 5-link biped (Table II:
// shanks and thighs 5 kg, 0.01 kg m^2, 0.48 m; trunk 60 kg, 1 kg m^2, 0.48 m) on a floating
// base at the trunk (7 coordinates: x, y, theta + 4 leg joints), over 64 varied random states.
// Targets (issue 7): M and h together < 1 us; constrained forward dynamics with one point
// contact < 3 us. Also timed: double support, the Guo flat foot, an impact, the fixed base.
#include "bench_support.hpp"

#include <slipstep/io/model_json.hpp>
#include <slipstep/terrain/ground.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/multibody/multibody.hpp>

#include <cstdio>
#include <random>
#include <vector>

namespace {

namespace dyn = slipstep::multibody;
using slipstep::io::loadModelFile;

dyn::LinkSpec link(const char* name, int parent, Eigen::Vector2d joint, double mass, double inertia, double com_x) {
  dyn::LinkSpec l;
  l.name = name;
  l.parent = parent;
  l.joint_position = joint;
  l.mass = mass;
  l.inertia = inertia;
  l.com = Eigen::Vector2d(com_x, 0.0);
  l.actuated = parent >= 0;
  return l;
}

dyn::Model biped() {
  dyn::ModelSpec s;
  s.name = "garofalo5";
  s.base = dyn::BaseType::floating;
  s.links = {link("trunk", -1, Eigen::Vector2d::Zero(), 60.0, 1.0, 0.24),
             link("thigh_l", 0, Eigen::Vector2d::Zero(), 5.0, 0.01, 0.24),
             link("shank_l", 1, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24),
             link("thigh_r", 0, Eigen::Vector2d::Zero(), 5.0, 0.01, 0.24),
             link("shank_r", 3, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24)};
  s.points = {{"foot_l", 2, Eigen::Vector2d(0.48, 0.0)}, {"foot_r", 4, Eigen::Vector2d(0.48, 0.0)}};
  dyn::ContactSpec l, r;
  l.name = "foot_l";
  l.point = 0;
  r.name = "foot_r";
  r.point = 1;
  s.contacts = {l, r};
  return dyn::Model(s);
}

dyn::Model bipedFixed() {
  dyn::ModelSpec s;
  s.name = "garofalo5_fixed";
  s.base = dyn::BaseType::fixed;
  s.links = {link("shank_l", -1, Eigen::Vector2d::Zero(), 5.0, 0.01, 0.24),
             link("thigh_l", 0, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24),
             link("trunk", 1, Eigen::Vector2d(0.48, 0.0), 60.0, 1.0, 0.24),
             link("thigh_r", 1, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24),
             link("shank_r", 3, Eigen::Vector2d(0.48, 0.0), 5.0, 0.01, 0.24)};
  return dyn::Model(s);
}

dyn::Model guo() {
  dyn::ModelSpec s;
  s.name = "guo4";
  s.links = {link("foot", -1, Eigen::Vector2d::Zero(), 0.0, 1e-4, 0.0),
             link("shank", 0, Eigen::Vector2d::Zero(), 0.8, 0.01, 0.24),
             link("thigh", 1, Eigen::Vector2d(0.4, 0.0), 2.0, 0.02, 0.21),
             link("trunk", 2, Eigen::Vector2d(0.35, 0.0), 8.0, 0.4, 0.24)};
  s.points = {{"ankle", 0, Eigen::Vector2d::Zero()}};
  dyn::ContactSpec c;
  c.name = "sole";
  c.type = dyn::ContactType::flat_foot;
  c.point = 0;
  c.front = 0.15;
  c.back = 0.05;
  s.contacts = {c};
  return dyn::Model(s);
}

struct States {
  std::vector<Eigen::VectorXd> q, qd, tau;
};

States makeStates(const dyn::Model& m, std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), rate(-3.0, 3.0), torque(-30.0, 30.0);
  States s;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::VectorXd q(m.nv()), qd(m.nv());
    for (int k = 0; k < m.nv(); ++k) {
      q[k] = ang(rng);
      qd[k] = rate(rng);
    }
    if (m.floatingBase()) q[1] = 1.0;
    Eigen::VectorXd u(m.nu());
    for (int k = 0; k < m.nu(); ++k) u[k] = torque(rng);
    s.q.push_back(q);
    s.qd.push_back(qd);
    s.tau.push_back(m.actuationMatrix() * u);
  }
  return s;
}

constexpr std::size_t kStates = 64;
const dyn::Model kBiped = biped();
const dyn::Model kBipedFixed = bipedFixed();
const dyn::Model kGuo = guo();
const States kBipedStates = makeStates(kBiped, kStates);
const States kFixedStates = makeStates(kBipedFixed, kStates);
const States kGuoStates = makeStates(kGuo, kStates);

void BM_MassMatrixAndBias_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    dyn::crba(kBiped, d, kBipedStates.q[i]);
    dyn::nonLinearEffects(kBiped, d, kBipedStates.q[i], kBipedStates.qd[i]);
    return d.M(2, 2) + d.h[0];
  });
}
BENCHMARK(BM_MassMatrixAndBias_Biped7);

void BM_MassMatrix_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) { return dyn::crba(kBiped, d, kBipedStates.q[i])(2, 2); });
}
BENCHMARK(BM_MassMatrix_Biped7);

void BM_Bias_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    return dyn::nonLinearEffects(kBiped, d, kBipedStates.q[i], kBipedStates.qd[i])[0];
  });
}
BENCHMARK(BM_Bias_Biped7);

void BM_MassMatrixAndBias_BipedFixed5(benchmark::State& state) {
  dyn::Data d(kBipedFixed);
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    dyn::crba(kBipedFixed, d, kFixedStates.q[i]);
    dyn::nonLinearEffects(kBipedFixed, d, kFixedStates.q[i], kFixedStates.qd[i]);
    return d.M(2, 2) + d.h[0];
  });
}
BENCHMARK(BM_MassMatrixAndBias_BipedFixed5);

void BM_ForwardDynamics_Flight_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    return dyn::forwardDynamics(kBiped, d, kBipedStates.q[i], kBipedStates.qd[i], kBipedStates.tau[i]);
  });
}
BENCHMARK(BM_ForwardDynamics_Flight_Biped7);

void BM_ConstrainedDynamics_PointContact_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  const int active[1] = {0};
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    return dyn::constrainedForwardDynamics(kBiped, d, kBipedStates.q[i], kBipedStates.qd[i], kBipedStates.tau[i], active);
  });
}
BENCHMARK(BM_ConstrainedDynamics_PointContact_Biped7);

void BM_ConstrainedDynamics_DoubleSupport_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  const int active[2] = {0, 1};
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    return dyn::constrainedForwardDynamics(kBiped, d, kBipedStates.q[i], kBipedStates.qd[i], kBipedStates.tau[i], active);
  });
}
BENCHMARK(BM_ConstrainedDynamics_DoubleSupport_Biped7);

void BM_ConstrainedDynamics_FlatFoot_Guo6(benchmark::State& state) {
  dyn::Data d(kGuo);
  const int active[1] = {0};
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    return dyn::constrainedForwardDynamics(kGuo, d, kGuoStates.q[i], kGuoStates.qd[i], kGuoStates.tau[i], active);
  });
}
BENCHMARK(BM_ConstrainedDynamics_FlatFoot_Guo6);

void BM_ImpactMap_PointContact_Biped7(benchmark::State& state) {
  dyn::Data d(kBiped);
  const int active[1] = {1};
  slipstep::bench::cycle(state, kStates, [&](std::size_t i) {
    return dyn::impactMap(kBiped, d, kBipedStates.q[i], kBipedStates.qd[i], active).energy_lost;
  });
}
BENCHMARK(BM_ImpactMap_PointContact_Biped7);

const char* verdict(double ns, double target_ns) { return ns < target_ns ? "met" : "MISSED"; }

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  slipstep::bench::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double mh = reporter.ns("BM_MassMatrixAndBias_Biped7");
  const double cfd = reporter.ns("BM_ConstrainedDynamics_PointContact_Biped7");
  std::printf("\nTargets (issue 7), floating-base biped, %d coordinates:\n", kBiped.nv());
  std::printf("  M and h together                        %8.0f ns   target < 1000 ns   %s\n", mh, verdict(mh, 1000.0));
  std::printf("  constrained dynamics, one point contact %8.0f ns   target < 3000 ns   %s\n", cfd, verdict(cfd, 3000.0));
  const double hyb = reporter.ns("BM_HybridPassive2s_Tamaddoni3");
  std::printf("  2 s passive hybrid 3-link, impacts    %8.2f ms   target < 20 ms     %s\n", hyb * 1e-6, verdict(hyb, 2e7));
  benchmark::Shutdown();
  return 0;
}

// --- hybrid simulation (issue 7 item 4) -------------------------------------------------------
// 2 s of passive hybrid simulation of the Tamaddoni 3-link (Table 1) with impacts: the chain
// hung by its ankle from a pin 0.244 m above flat ground and thrown (absolute angles
// (0.77, 0.73, 0.50) rad, rates (-7.18, 1.29, 5.58) rad/s); its head strikes the ground three
// times (the scenario of tests/multibody/test_hybrid.cpp). Tolerances 1e-8, trajectory recorded
// at 100 Hz. Target < 20 ms (summary printed by main above).

namespace {

dyn::Model hangingTamaddoni() {
  dyn::ModelSpec s;
  s.name = "tamaddoni3_hanging";
  s.base = dyn::BaseType::fixed;
  auto l = [](const char* name, int parent, double y_joint, double mass, double inertia, double com_x) {
    dyn::LinkSpec k = link(name, parent, parent < 0 ? Eigen::Vector2d(0.0, y_joint) : Eigen::Vector2d(0.1, 0.0), mass,
                           inertia, com_x);
    k.actuated = parent >= 0;
    k.angle_zero = 1.5707963267948966;  // paper angles: clockwise from the upward vertical
    k.angle_sign = -1.0;
    return k;
  };
  s.links = {l("shank", -1, 0.244, 0.2, 0.02, 0.05), l("thigh", 0, 0, 0.2, 0.02, 0.05), l("torso", 1, 0, 0.5, 0.1, 0.03)};
  s.points = {{"foot", 0, Eigen::Vector2d::Zero()}, {"knee", 0, Eigen::Vector2d(0.1, 0.0)},
              {"hip", 1, Eigen::Vector2d(0.1, 0.0)}, {"head", 2, Eigen::Vector2d(0.1, 0.0)}};
  dyn::ContactSpec head;
  head.name = "head";
  head.point = 3;
  s.contacts = {head};
  return dyn::Model(s);
}

void BM_HybridPassive2s_Tamaddoni3(benchmark::State& state) {
  const dyn::Model m = hangingTamaddoni();
  slipstep::terrain::TerrainSpec ts;
  ts.profile = {{-100.0, 0.0}, {100.0, 0.0}};
  const slipstep::terrain::Terrain ground(ts);
  dyn::HybridInitialState x0;
  x0.q = dyn::configurationFromAbsolute(m, Eigen::Vector3d(0.77, 0.73, 0.50));
  x0.qd = dyn::velocityFromAbsolute(m, Eigen::Vector3d(-7.18, 1.29, 5.58));
  dyn::HybridOptions o;
  o.t_end = 2.0;
  o.abs_tol = 1e-8;
  o.rel_tol = 1e-8;
  o.record_dt = 0.01;
  int impacts = 0;
  std::size_t steps = 0;
  for (auto _ : state) {
    const dyn::HybridResult r = dyn::simulateHybrid(m, slipstep::terrain::TerrainGround(ground), x0, {}, o);
    if (r.status != dyn::HybridStatus::completed) state.SkipWithError(r.message.c_str());
    impacts = r.impacts;
    steps = r.steps;
    benchmark::DoNotOptimize(r.q.data());
  }
  state.counters["impacts"] = impacts;
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_HybridPassive2s_Tamaddoni3)->Unit(benchmark::kMillisecond);

}  // namespace
