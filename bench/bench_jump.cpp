/// \file
/// slipstep_bench: what one closed-form apex-to-apex jump costs, and how much it saves over
/// integrating the same jump numerically to the same accuracy.
///
/// Why the set-up looks the way it does:
/// - Every multi-input benchmark cycles through kCaseCount different feasible jumps, so that
///   branch predictors and caches cannot learn one input and flatter the closed form.
/// - The numerical benchmark integrates the very same symmetric jumps with the closed form's
///   eq (3) actuator displacement fed back as a function of the measured leg angle. The
///   closed-form trajectory is then an exact solution of the integrated ODE, so the two next
///   apexes differ by integration error only, which the program measures.
/// - "Matching accuracy": the closed form is exact to rounding (~1e-15), which no integrator
///   reaches; the closest it comes in double precision is ~1e-11 (tol 1e-12, as the oracle
///   suite runs it). That is the headline ratio (kMatchingAgreement). Because the ratio
///   depends on this choice, it is also reported at a looser 1e-9 agreement. For each level
///   the integrator runs at the loosest tolerance that reaches it, so it is never slowed
///   beyond what the level needs.
///
/// A summary with the targets is printed after Google Benchmark's own table. Standard
/// Google Benchmark flags work (--benchmark_filter, --benchmark_repetitions, ...); with
/// repetitions the summary uses the median.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/dynamics/slip_integrator.hpp>

namespace {

namespace dyn = slipstep::dynamics;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr std::size_t kCaseCount = 64;
constexpr int kMaxDraws = 100000;  // give up on filling a case set after this many draws
constexpr double kGround = 0.0;    // foothold height h of every benchmarked jump [m]

constexpr double kClosedFormTargetNs = 300.0;
constexpr double kCheckedTargetNs = 1000.0;
constexpr double kRatioTarget = 300.0;
constexpr double kMatchingAgreement = 1e-11;  // headline: as close as integration gets
constexpr double kLooseAgreement = 1e-9;      // reported for comparison
// Integrator tolerances tried, loosest first (abs_tol = rel_tol = each value).
constexpr std::array kTolerances{1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13};

constexpr dyn::JumpOptions kNoCheck{.check_actuator = false};
constexpr dyn::JumpOptions kChecked{};

// Benchmark names; the summary looks the timings up by them.
namespace name {
constexpr const char* kSymmetric = "closed_form/symmetric/no_check";
constexpr const char* kAlphaTo = "closed_form/alpha_to/no_check";
constexpr const char* kLegLengthTo = "closed_form/l_to/no_check";
constexpr const char* kSymmetricChecked = "closed_form/symmetric/actuator_check";
constexpr const char* kNumerical = "numerical/symmetric/matching";
constexpr const char* kNumericalLoose = "numerical/symmetric/loose";
constexpr const char* kFig3 = "fig3/closed_form/no_check";
constexpr const char* kFig3Checked = "fig3/closed_form/actuator_check";
constexpr const char* kFig3Numerical = "fig3/numerical";
}  // namespace name

// l_k0 = l_act0 = 0.5 m, no bounds. Assigned field by field: designated initializers that
// skip fields trip -Wmissing-field-initializers on GCC 12.
dyn::SlipParams slipParams(double k_over_m) {
  dyn::SlipSpec spec;
  spec.k_over_m = k_over_m;
  spec.l_k0 = 0.5;
  spec.l_act0 = 0.5;
  return dyn::SlipParams(spec);
}

// Uniform draws on [lo, hi) from a fixed seed. The raw 64-bit output is mapped by hand
// because std::uniform_real_distribution may differ between standard libraries, and the
// case set should be the same wherever the benchmark runs.
class Draw {
 public:
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  }

 private:
  std::mt19937_64 rng_{0x51197e9};
};

struct JumpCase {
  dyn::ApexState apex;
  double alpha_td = 0.0;
  double take_off = 0.0;  ///< alpha_to [rad] or l_to [m], for the kinds that need one
};

struct CaseSets {
  std::vector<JumpCase> symmetric, alpha_to, l_to;
  int draws = 0;
  int skipped_symmetric = 0, skipped_alpha_to = 0, skipped_l_to = 0;
};

// Realistic inputs for k/m = 100: apex 1.2..1.6 m over a 1 m leg, 1.5..4 m/s, touch-down
// 1.1..1.4 rad, take-off within +-0.08 rad or +-5 % leg length of the symmetric one. A draw
// enters a set only if that kind of jump is feasible, with the exact actuator check on, so
// the no-check and checked benchmarks time the same (successful) work.
CaseSets makeCases(const dyn::SlipParams& p) {
  CaseSets s;
  Draw draw;
  auto full = [&s] {
    return s.symmetric.size() == kCaseCount && s.alpha_to.size() == kCaseCount &&
           s.l_to.size() == kCaseCount;
  };
  while (!full() && s.draws < kMaxDraws) {
    ++s.draws;
    // Draw every value each time so one kind's rejections do not shift the others' inputs.
    const dyn::ApexState apex{0.0, draw(1.2, 1.6), draw(1.5, 4.0)};
    const double alpha_td = draw(1.1, 1.4);
    const double alpha_to = kPi - alpha_td + draw(-0.08, 0.08);
    const double l_to = p.l0() * draw(0.95, 1.05);
    if (s.symmetric.size() < kCaseCount) {
      if (dyn::symmetricJump(p, apex, alpha_td, kGround, kChecked).ok())
        s.symmetric.push_back({apex, alpha_td, kPi - alpha_td});
      else
        ++s.skipped_symmetric;
    }
    if (s.alpha_to.size() < kCaseCount) {
      if (dyn::jumpWithAlphaTo(p, apex, alpha_td, kGround, alpha_to, kChecked).ok())
        s.alpha_to.push_back({apex, alpha_td, alpha_to});
      else
        ++s.skipped_alpha_to;
    }
    if (s.l_to.size() < kCaseCount) {
      if (dyn::jumpWithLegLengthTo(p, apex, alpha_td, kGround, l_to, kChecked).ok())
        s.l_to.push_back({apex, alpha_td, l_to});
      else
        ++s.skipped_l_to;
    }
  }
  return s;
}

// A symmetric jump posed to the integrator, with the closed-form answer it must reproduce.
struct NumericalCase {
  dyn::ApexState apex;
  double alpha_td = 0.0;
  dyn::ActuatorLaw law;
  dyn::StanceEnd end;
  dyn::Jump closed;
};

// Precondition: the symmetric jump is feasible (it comes from CaseSets::symmetric).
NumericalCase makeNumericalCase(const dyn::SlipParams& p, const dyn::ApexState& apex,
                                double alpha_td) {
  NumericalCase c{apex, alpha_td, {}, {dyn::StanceEnd::Kind::angle, kPi - alpha_td},
                  dyn::symmetricJump(p, apex, alpha_td, kGround, kChecked)};
  // Built once here, not per timed jump: the law is the controller's given, the integration
  // is what is being timed.
  c.law = [stance = *c.closed.stance](const dyn::StanceSample& s) {
    return stance.actuator(s.alpha);
  };
  return c;
}

dyn::IntegratorOptions integratorOptions(double tol) {
  dyn::IntegratorOptions o;
  o.abs_tol = tol;
  o.rel_tol = tol;
  return o;
}

// Largest relative difference between the two next apexes: x as the distance travelled
// (absolute x depends on where the jump started), y as the height above ground, and vx.
double apexDisagreement(const dyn::Jump& closed, const dyn::NumericalJump& num) {
  if (num.status != dyn::IntegrationStatus::ok) return kInf;
  const dyn::ApexState& a = closed.next_apex;
  const dyn::ApexState& b = num.next_apex;
  const double d = std::max({std::fabs(b.x - a.x) / (a.x - closed.apex.x),
                             std::fabs(b.y - a.y) / (a.y - kGround),
                             std::fabs(b.vx - a.vx) / a.vx});
  return std::isfinite(d) ? d : kInf;
}

struct Agreement {
  double tol = kNaN;
  double worst = kNaN;  ///< worst apexDisagreement over the cases
  double steps = kNaN;  ///< mean accepted integrator steps per jump
};

Agreement measureAgreement(const dyn::SlipParams& p, const std::vector<NumericalCase>& cases,
                           double tol) {
  Agreement a{tol, 0.0, 0.0};
  for (const NumericalCase& c : cases) {
    const dyn::NumericalJump num =
        dyn::integrateJump(p, c.apex, c.alpha_td, kGround, c.law, c.end, integratorOptions(tol));
    a.worst = std::max(a.worst, apexDisagreement(c.closed, num));
    a.steps += static_cast<double>(num.steps);
  }
  a.steps /= static_cast<double>(cases.size());
  return a;
}

// The loosest tolerance of kTolerances that meets `target` on every case (or the tightest
// if none does; the summary then says so). Prints the scan.
Agreement chooseTolerance(const dyn::SlipParams& p, const std::vector<NumericalCase>& cases,
                          double target) {
  std::printf("Integrator tolerance scan (abs_tol = rel_tol; worst relative next-apex "
              "difference to the closed form over %zu jumps; target %.0e):\n",
              cases.size(), target);
  Agreement chosen;
  for (double tol : kTolerances) {
    const Agreement a = measureAgreement(p, cases, tol);
    std::printf("  tol %.0e: worst %.2e, %.1f steps/jump\n", tol, a.worst, a.steps);
    chosen = a;
    if (a.worst <= target) break;
  }
  std::printf("  -> chosen tol %.0e\n\n", chosen.tol);
  return chosen;
}

void timeNumerical(benchmark::State& state, const dyn::SlipParams& p,
                   const std::vector<NumericalCase>& cases, double tol) {
  const dyn::IntegratorOptions opt = integratorOptions(tol);
  double steps = 0.0;
  slipstep::bench::cycle(state, cases.size(), [&](std::size_t i) {
    const NumericalCase& c = cases[i];
    dyn::NumericalJump j = dyn::integrateJump(p, c.apex, c.alpha_td, kGround, c.law, c.end, opt);
    steps += static_cast<double>(j.steps);
    return j;
  });
  state.counters["steps"] = benchmark::Counter(steps, benchmark::Counter::kAvgIterations);
}

using slipstep::bench::SummaryReporter;

const char* verdict(double value, double limit, bool at_most) {
  if (std::isnan(value)) return "n/a";
  return (at_most ? value <= limit : value >= limit) ? "PASS" : "FAIL";
}

void printTime(const char* what, double ns, double target_ns) {
  if (target_ns > 0.0)
    std::printf("  %-46s %12.1f ns   target <= %5.0f ns  %s\n", what, ns, target_ns,
                verdict(ns, target_ns, true));
  else
    std::printf("  %-46s %12.1f ns\n", what, ns);
}

void printRatio(const char* what, double numerical_ns, double closed_ns, bool judged = true) {
  const double r = numerical_ns / closed_ns;
  if (judged)
    std::printf("  %-46s %12.0f x    target >= %5.0f x   %s\n", what, r, kRatioTarget,
                verdict(r, kRatioTarget, false));
  else
    std::printf("  %-46s %12.0f x    (the target applies at matching accuracy)\n", what, r);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  // The multi-input set: k/m = 100 1/s^2, l_k0 = l_act0 = 0.5 m, unbounded actuator.
  const dyn::SlipParams p = slipParams(100.0);
  const CaseSets sets = makeCases(p);
  std::printf("Inputs: %zu symmetric, %zu alpha_to, %zu l_to feasible jumps from %d draws "
              "(skipped as infeasible: %d, %d, %d)\n",
              sets.symmetric.size(), sets.alpha_to.size(), sets.l_to.size(), sets.draws,
              sets.skipped_symmetric, sets.skipped_alpha_to, sets.skipped_l_to);

  std::vector<NumericalCase> numerical;
  for (const JumpCase& c : sets.symmetric)
    numerical.push_back(makeNumericalCase(p, c.apex, c.alpha_td));
  const Agreement agreement = chooseTolerance(p, numerical, kMatchingAgreement);
  const Agreement loose = chooseTolerance(p, numerical, kLooseAgreement);

  // Piovan and Byl, Fig 3: k/m = 500, l_k0 = l_act0 = 0.5 m, apex (0, 1.4, 2), 80 deg.
  const dyn::SlipParams p3 = slipParams(500.0);
  const dyn::ApexState fig3_apex{0.0, 1.4, 2.0};
  const double fig3_alpha_td = 80.0 * kPi / 180.0;
  std::vector<NumericalCase> fig3;
  const dyn::Jump fig3_jump = dyn::symmetricJump(p3, fig3_apex, fig3_alpha_td, kGround, kChecked);
  if (fig3_jump.ok())
    fig3.push_back(makeNumericalCase(p3, fig3_apex, fig3_alpha_td));
  else
    std::printf("Piovan Fig 3 jump is infeasible (%s); its benchmarks are skipped\n",
                fig3_jump.reason.c_str());
  const Agreement fig3_agreement =
      fig3.empty() ? Agreement{} : measureAgreement(p3, fig3, agreement.tol);

  benchmark::RegisterBenchmark(name::kSymmetric, [&](benchmark::State& st) {
    slipstep::bench::cycle(st, sets.symmetric.size(), [&](std::size_t i) {
      const JumpCase& c = sets.symmetric[i];
      return dyn::symmetricJump(p, c.apex, c.alpha_td, kGround, kNoCheck);
    });
  });
  benchmark::RegisterBenchmark(name::kAlphaTo, [&](benchmark::State& st) {
    slipstep::bench::cycle(st, sets.alpha_to.size(), [&](std::size_t i) {
      const JumpCase& c = sets.alpha_to[i];
      return dyn::jumpWithAlphaTo(p, c.apex, c.alpha_td, kGround, c.take_off, kNoCheck);
    });
  });
  benchmark::RegisterBenchmark(name::kLegLengthTo, [&](benchmark::State& st) {
    slipstep::bench::cycle(st, sets.l_to.size(), [&](std::size_t i) {
      const JumpCase& c = sets.l_to[i];
      return dyn::jumpWithLegLengthTo(p, c.apex, c.alpha_td, kGround, c.take_off, kNoCheck);
    });
  });
  benchmark::RegisterBenchmark(name::kSymmetricChecked, [&](benchmark::State& st) {
    slipstep::bench::cycle(st, sets.symmetric.size(), [&](std::size_t i) {
      const JumpCase& c = sets.symmetric[i];
      return dyn::symmetricJump(p, c.apex, c.alpha_td, kGround, kChecked);
    });
  });
  benchmark::RegisterBenchmark(name::kNumerical, [&](benchmark::State& st) {
    timeNumerical(st, p, numerical, agreement.tol);
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(name::kNumericalLoose, [&](benchmark::State& st) {
    timeNumerical(st, p, numerical, loose.tol);
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(name::kFig3, [&](benchmark::State& st) {
    slipstep::bench::cycle(st, fig3.size(), [&](std::size_t) {
      return dyn::symmetricJump(p3, fig3_apex, fig3_alpha_td, kGround, kNoCheck);
    });
  });
  benchmark::RegisterBenchmark(name::kFig3Checked, [&](benchmark::State& st) {
    slipstep::bench::cycle(st, fig3.size(), [&](std::size_t) {
      return dyn::symmetricJump(p3, fig3_apex, fig3_alpha_td, kGround, kChecked);
    });
  });
  benchmark::RegisterBenchmark(name::kFig3Numerical, [&](benchmark::State& st) {
    timeNumerical(st, p3, fig3, agreement.tol);
  })->Unit(benchmark::kMicrosecond);

  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  const double symmetric = reporter.ns(name::kSymmetric);
  const double checked = reporter.ns(name::kSymmetricChecked);
  const double num = reporter.ns(name::kNumerical);
  std::printf("\nSummary: real time per jump (ground h = 0; one cycle = %zu different feasible "
              "jumps, k/m = 100 1/s^2, l_k0 = l_act0 = 0.5 m)\n", kCaseCount);
  printTime("closed form, symmetric, no actuator check", symmetric, kClosedFormTargetNs);
  printTime("closed form, given alpha_to, no check", reporter.ns(name::kAlphaTo),
            kClosedFormTargetNs);
  printTime("closed form, given l_to, no check", reporter.ns(name::kLegLengthTo),
            kClosedFormTargetNs);
  printTime("closed form, symmetric, exact actuator check", checked, kCheckedTargetNs);
  auto printNumerical = [&](const char* label, const Agreement& a, double target, double ns,
                            bool judged) {
    std::printf("  numerical (dopri5), symmetric, %s\n", label);
    std::printf("    worst relative next-apex difference %.2e over %zu jumps (target %.0e) at "
                "abs_tol = rel_tol = %.0e, %.1f steps/jump%s\n",
                a.worst, numerical.size(), target, a.tol, a.steps,
                a.worst <= target ? "" : "  -- TARGET NOT MET");
    printTime("    time", ns, 0.0);
    printRatio("    ratio to closed form, no check", ns, symmetric, judged);
    printRatio("    ratio to closed form, actuator check", ns, checked, judged);
  };
  printNumerical("matching accuracy (headline)", agreement, kMatchingAgreement, num, true);
  printNumerical("looser accuracy (for comparison)", loose, kLooseAgreement,
                 reporter.ns(name::kNumericalLoose), false);

  const double f3 = reporter.ns(name::kFig3);
  const double f3_checked = reporter.ns(name::kFig3Checked);
  const double f3_num = reporter.ns(name::kFig3Numerical);
  std::printf("\nPiovan Fig 3 (k/m = 500 1/s^2, l_k0 = l_act0 = 0.5 m, apex (0, 1.4, 2), "
              "alpha_td = 80 deg)\n");
  printTime("closed form, no actuator check", f3, kClosedFormTargetNs);
  printTime("closed form, exact actuator check", f3_checked, kCheckedTargetNs);
  printTime("numerical (dopri5)", f3_num, 0.0);
  printRatio("ratio numerical / closed form, no check", f3_num, f3);
  printRatio("ratio numerical / closed form, actuator check", f3_num, f3_checked);
  std::printf("  numerical vs closed form: relative next-apex difference %.2e at tol %.0e, "
              "%.1f steps\n", fig3_agreement.worst, fig3_agreement.tol, fig3_agreement.steps);
  return 0;
}
