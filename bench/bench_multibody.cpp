// slipstep_bench_multibody: planar multibody dynamics of the Garofalo 5-link biped (Table II:
// shanks and thighs 5 kg, 0.01 kg m^2, 0.48 m; trunk 60 kg, 1 kg m^2, 0.48 m) on a floating
// base at the trunk (7 coordinates: x, y, theta + 4 leg joints), over 64 varied random states.
// Targets (issue 7): M and h together < 1 us; constrained forward dynamics with one point
// contact < 3 us. Also timed: double support, the Guo flat foot, an impact, the fixed base.
#include "bench_support.hpp"

#include <slipstep/dynamics/multibody/multibody.hpp>

#include <cstdio>
#include <random>
#include <vector>

namespace {

namespace dyn = slipstep::dynamics;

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
  benchmark::Shutdown();
  return 0;
}
