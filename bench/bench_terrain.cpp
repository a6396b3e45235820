/// \file
/// slipstep_bench_terrain: what the terrain layer costs a planner on a 1 km terrain.
///
/// Terrain: the paper's rough ground (gaussian steps, length 1000 m, step 0.6 m, sigma 0.1 m,
/// seed 1, paper rules: |y| >= 0.2 m forbidden, 0.1 m edge margin), about 3300 profile
/// points. Timed:
/// - segment() and candidates(resolution 0.1 m), together (the planner's set-up cost) and
///   each on its own;
/// - Terrain construction (validation, including copying the spec it takes by value) and
///   Clearance construction (the CGAL AABB tree build), for information;
/// - Clearance::legClear for realistic stance legs: the foot on an allowed candidate, the
///   body l0 = 1 m away at an angle 1.0..2.1 rad from the negative x axis;
/// - Clearance::flightClearance for realistic ballistic arcs: start about 1 m above the
///   ground, vx 2..4 m/s, vy 1..3 m/s, flying 0.5..2 m forward.
///
/// The queries run on the plain terrain and on a copy with kObstacleCount boxes floating
/// above the ground (so obstacle edges are in the tree), once with queries spread over the
/// whole terrain and once with queries placed around the obstacles (so obstacle edges are
/// actually returned by the tree and tested).
///
/// Every query benchmark cycles through kQueryCount different queries, so that branch
/// predictors and caches cannot learn one input. Inputs come from a fixed seed mapped by
/// hand (std:: distributions differ between standard libraries).
///
/// A summary with the targets is printed after Google Benchmark's own table. Standard
/// Google Benchmark flags work (--benchmark_filter, --benchmark_repetitions, ...); with
/// repetitions the summary uses the median.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"

#include <slipstep/terrain/clearance.hpp>
#include <slipstep/terrain/generators.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace {

namespace ter = slipstep::terrain;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr std::size_t kQueryCount = 256;
constexpr int kObstacleCount = 20;
constexpr double kResolution = 0.1;  // candidate grid [m]
constexpr double kLegLength = 1.0;   // l0 [m]

constexpr double kSetupTargetNs = 50e6;   // segment + candidates
constexpr double kQueryTargetNs = 2000.0; // one leg or flight query

// Benchmark names; the summary looks the timings up by them.
namespace name {
constexpr const char* kGenerate = "setup/generate_gaussian_steps";
constexpr const char* kTerrain = "setup/terrain_construct";
constexpr const char* kSegCand = "setup/segment+candidates";
constexpr const char* kSegment = "setup/segment";
constexpr const char* kCandidates = "setup/candidates";
constexpr const char* kClearance = "setup/clearance_construct";
constexpr const char* kClearanceObst = "setup/clearance_construct/obstacles";
constexpr const char* kLegPlain = "query/leg/plain";
constexpr const char* kLegObst = "query/leg/obstacles/spread";
constexpr const char* kLegNear = "query/leg/obstacles/near";
constexpr const char* kFlightPlain = "query/flight/plain";
constexpr const char* kFlightObst = "query/flight/obstacles/spread";
constexpr const char* kFlightNear = "query/flight/obstacles/near";
}  // namespace name

// Uniform draws on [lo, hi) from a fixed seed (raw mt19937_64 output mapped by hand).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  }
  std::size_t index(std::size_t n) {  // uniform-enough index in [0, n), n > 0
    return std::min(n - 1, static_cast<std::size_t>((*this)(0.0, static_cast<double>(n))));
  }

 private:
  std::mt19937_64 rng_;
};

ter::GaussianStepsParams terrainParams() {
  ter::GaussianStepsParams p;
  p.length = 1000.0;
  p.step = 0.6;
  p.sigma = 0.1;
  p.seed = 1;
  return p;  // lead_in 2 m and the paper's rules are the defaults
}

// Highest ground on [x0, x1].
double groundMax(const ter::Terrain& t, double x0, double x1) {
  double y = std::max(t.groundHeight(x0), t.groundHeight(x1));
  for (const ter::Point& p : t.profile())
    if (p.x >= x0 && p.x <= x1) y = std::max(y, p.y);
  return y;
}

// kObstacleCount axis-aligned boxes, 0.3..1 m wide and 0.2..0.6 m tall, their bottom
// 0.4..1.0 m above the highest ground beneath them: at the height of a body or a flight,
// never touching the ground (so the segmentation is unchanged).
std::vector<ter::Polygon> makeObstacles(const ter::Terrain& t) {
  Draw draw(0x0b57ac1e);
  std::vector<ter::Polygon> boxes;
  for (int i = 0; i < kObstacleCount; ++i) {
    const double x0 = draw(t.xMin() + 5.0, t.xMax() - 5.0);
    const double x1 = x0 + draw(0.3, 1.0);
    const double y0 = groundMax(t, x0, x1) + draw(0.4, 1.0);
    const double y1 = y0 + draw(0.2, 0.6);
    boxes.push_back({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
  }
  return boxes;
}

// x extent of a polygon.
std::pair<double, double> xRange(const ter::Polygon& poly) {
  double lo = poly.front().x, hi = lo;
  for (const ter::Point& p : poly) {
    lo = std::min(lo, p.x);
    hi = std::max(hi, p.x);
  }
  return {lo, hi};
}

struct LegQuery {
  ter::Point foot, body;
};
struct FlightQuery {
  ter::Point start;
  double vx = 0.0, vy = 0.0, x_end = 0.0;
};

// The foot on a candidate drawn from `pool` (indices into cands), the body at l0 along an
// angle 1.0..2.1 rad from the negative x axis.
std::vector<LegQuery> makeLegs(const std::vector<ter::Candidate>& cands,
                               const std::vector<std::size_t>& pool, std::uint64_t seed) {
  Draw draw(seed);
  std::vector<LegQuery> q;
  if (pool.empty()) return q;
  for (std::size_t i = 0; i < kQueryCount; ++i) {
    const ter::Candidate& c = cands[pool[draw.index(pool.size())]];
    const double a = draw(1.0, 2.1);
    q.push_back({{c.x, c.y}, {c.x - kLegLength * std::cos(a), c.y + kLegLength * std::sin(a)}});
  }
  return q;
}

// A flight starting at start_x(draw) about 1 m above the ground.
template <class StartX>
std::vector<FlightQuery> makeFlights(const ter::Terrain& t, std::uint64_t seed, StartX start_x) {
  Draw draw(seed);
  std::vector<FlightQuery> q;
  for (std::size_t i = 0; i < kQueryCount; ++i) {
    const double x = start_x(draw);
    const double y = t.groundHeight(x) + draw(0.9, 1.1);
    const double vx = draw(2.0, 4.0), vy = draw(1.0, 3.0);
    q.push_back({{x, y}, vx, vy, x + draw(0.5, 2.0)});
  }
  return q;
}

using slipstep::bench::SummaryReporter;

const char* verdict(double value, double limit) {
  if (std::isnan(value)) return "n/a";
  return value <= limit ? "PASS" : "FAIL";
}

// Prints ns in a readable unit; target_ns <= 0: information only.
void printTime(const char* what, double ns, double target_ns) {
  const bool ms = ns >= 1e6 || target_ns >= 1e6;
  const bool us = !ms && (ns >= 1e4 || target_ns >= 1e4);
  const double scale = ms ? 1e-6 : us ? 1e-3 : 1.0;
  const char* unit = ms ? "ms" : us ? "us" : "ns";
  if (target_ns > 0.0)
    std::printf("  %-52s %10.3f %s   target < %7.1f %s  %s\n", what, ns * scale, unit,
                target_ns * scale, unit, verdict(ns, target_ns));
  else
    std::printf("  %-52s %10.3f %s\n", what, ns * scale, unit);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  const ter::GaussianStepsParams params = terrainParams();
  const ter::TerrainSpec spec = ter::generateGaussianSteps(params);
  const ter::Terrain plain(spec);
  ter::TerrainSpec obst_spec = spec;
  obst_spec.name += "+boxes";
  obst_spec.obstacles = makeObstacles(plain);
  const ter::Terrain obst(obst_spec);

  const ter::Segmentation seg = ter::segment(plain);
  const std::vector<ter::Candidate> cands = ter::candidates(plain, seg, kResolution);
  const ter::Segmentation obst_seg = ter::segment(obst);
  const std::vector<ter::Candidate> obst_cands = ter::candidates(obst, obst_seg, kResolution);
  const ter::Clearance plain_cl(plain);
  const ter::Clearance obst_cl(obst);

  // Queries spread over the terrain: every candidate may carry a foot; flights start
  // anywhere with room for the longest hop.
  std::vector<std::size_t> all(cands.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<std::size_t> obst_all(obst_cands.size());
  for (std::size_t i = 0; i < obst_all.size(); ++i) obst_all[i] = i;
  const double x_lo = plain.xMin() + 0.5, x_hi = plain.xMax() - 2.5;
  auto spread = [&](Draw& d) { return d(x_lo, x_hi); };
  const std::vector<LegQuery> legs_plain = makeLegs(cands, all, 0x1e9);
  const std::vector<LegQuery> legs_obst = makeLegs(obst_cands, obst_all, 0x1e9);
  const std::vector<FlightQuery> flights_plain = makeFlights(plain, 0xf1197, spread);
  const std::vector<FlightQuery> flights_obst = makeFlights(obst, 0xf1197, spread);

  // Queries around the obstacles: feet on candidates within 1 m of a box in x; flights
  // taking off 0.5..2.5 m before a box's left side, so the arc spans its x range.
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < obst_cands.size(); ++i)
    for (const ter::Polygon& b : obst.obstacles()) {
      const auto [lo, hi] = xRange(b);
      if (obst_cands[i].x >= lo - 1.0 && obst_cands[i].x <= hi + 1.0) {
        near.push_back(i);
        break;
      }
    }
  const std::vector<LegQuery> legs_near = makeLegs(obst_cands, near, 0x1e9);
  std::size_t next_box = 0;
  const std::vector<FlightQuery> flights_near = makeFlights(obst, 0xf1197, [&](Draw& d) {
    const double left = xRange(obst.obstacles()[next_box]).first;
    if (++next_box == obst.obstacles().size()) next_box = 0;
    return left - d(0.5, 2.5);
  });

  auto countLegs = [](const ter::Clearance& cl, const std::vector<LegQuery>& q) {
    int n = 0;
    for (const LegQuery& l : q) n += cl.legClear(l.foot, l.body) ? 1 : 0;
    return n;
  };
  auto countFlights = [](const ter::Clearance& cl, const std::vector<FlightQuery>& q,
                         int& hits_obstacle) {
    int n = 0;
    hits_obstacle = 0;
    for (const FlightQuery& f : q) {
      const ter::FlightClearance r = cl.flightClearance(f.start, f.vx, f.vy, f.x_end);
      n += r.clear ? 1 : 0;
      hits_obstacle += r.hits_obstacle ? 1 : 0;
    }
    return n;
  };
  int fh_plain = 0, fh_obst = 0, fh_near = 0;
  const int fc_plain = countFlights(plain_cl, flights_plain, fh_plain);
  const int fc_obst = countFlights(obst_cl, flights_obst, fh_obst);
  const int fc_near = countFlights(obst_cl, flights_near, fh_near);
  std::printf("Terrain '%s': %zu profile points, x in [%.1f, %.1f], y in [%.3f, %.3f]\n",
              plain.name().c_str(), plain.profile().size(), plain.xMin(), plain.xMax(),
              plain.yMin(), plain.yMax());
  std::printf("  %zu allowed intervals, %zu forbidden stretches, %zu candidates at %.1f m\n",
              seg.allowed.size(), seg.forbidden.size(), cands.size(), kResolution);
  std::printf("  with %zu boxes: %zu candidates (%zu within 1 m of a box)\n",
              obst.obstacles().size(), obst_cands.size(), near.size());
  std::printf("Queries (%zu each), clear / total:\n", kQueryCount);
  std::printf("  leg:    plain %d, boxes spread %d, boxes near %d\n",
              countLegs(plain_cl, legs_plain), countLegs(obst_cl, legs_obst),
              countLegs(obst_cl, legs_near));
  std::printf("  flight: plain %d, boxes spread %d (%d hit a box), boxes near %d (%d hit a box)"
              "\n\n", fc_plain, fc_obst, fh_obst, fc_near, fh_near);

  benchmark::RegisterBenchmark(name::kGenerate, [&](benchmark::State& st) {
    for (auto _ : st) {
      ter::TerrainSpec s = ter::generateGaussianSteps(params);
      benchmark::DoNotOptimize(s);
    }
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(name::kTerrain, [&](benchmark::State& st) {
    for (auto _ : st) {
      ter::Terrain t(spec);  // includes copying the spec (Terrain takes it by value)
      benchmark::DoNotOptimize(t);
    }
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(name::kSegCand, [&](benchmark::State& st) {
    for (auto _ : st) {
      const ter::Segmentation s = ter::segment(plain);
      std::vector<ter::Candidate> c = ter::candidates(plain, s, kResolution);
      benchmark::DoNotOptimize(c);
    }
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(name::kSegment, [&](benchmark::State& st) {
    for (auto _ : st) {
      ter::Segmentation s = ter::segment(plain);
      benchmark::DoNotOptimize(s);
    }
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(name::kCandidates, [&](benchmark::State& st) {
    for (auto _ : st) {
      std::vector<ter::Candidate> c = ter::candidates(plain, seg, kResolution);
      benchmark::DoNotOptimize(c);
    }
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(name::kClearance, [&](benchmark::State& st) {
    for (auto _ : st) {
      ter::Clearance c(plain);
      benchmark::DoNotOptimize(c);
    }
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(name::kClearanceObst, [&](benchmark::State& st) {
    for (auto _ : st) {
      ter::Clearance c(obst);
      benchmark::DoNotOptimize(c);
    }
  })->Unit(benchmark::kMicrosecond);

  auto legBench = [](const ter::Clearance& cl, const std::vector<LegQuery>& q) {
    return [&cl, &q](benchmark::State& st) {
      slipstep::bench::cycle(st, q.size(), [&](std::size_t i) { return cl.legClear(q[i].foot, q[i].body); });
    };
  };
  auto flightBench = [](const ter::Clearance& cl, const std::vector<FlightQuery>& q) {
    return [&cl, &q](benchmark::State& st) {
      slipstep::bench::cycle(st, q.size(), [&](std::size_t i) {
        const FlightQuery& f = q[i];
        return cl.flightClearance(f.start, f.vx, f.vy, f.x_end);
      });
    };
  };
  benchmark::RegisterBenchmark(name::kLegPlain, legBench(plain_cl, legs_plain));
  benchmark::RegisterBenchmark(name::kLegObst, legBench(obst_cl, legs_obst));
  benchmark::RegisterBenchmark(name::kLegNear, legBench(obst_cl, legs_near));
  benchmark::RegisterBenchmark(name::kFlightPlain, flightBench(plain_cl, flights_plain));
  benchmark::RegisterBenchmark(name::kFlightObst, flightBench(obst_cl, flights_obst));
  benchmark::RegisterBenchmark(name::kFlightNear, flightBench(obst_cl, flights_near));

  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::printf("\nSummary: real time per call (1 km gaussian steps, step 0.6 m, sigma 0.1 m, "
              "seed 1, paper rules; %zu profile points, %zu candidates; queries cycle over "
              "%zu inputs)\n",
              plain.profile().size(), cands.size(), kQueryCount);
  printTime("segment + candidates (0.1 m)", reporter.ns(name::kSegCand), kSetupTargetNs);
  printTime("  segment alone", reporter.ns(name::kSegment), 0.0);
  printTime("  candidates alone", reporter.ns(name::kCandidates), 0.0);
  printTime("generateGaussianSteps (information)", reporter.ns(name::kGenerate), 0.0);
  printTime("Terrain construction incl. spec copy (information)", reporter.ns(name::kTerrain),
            0.0);
  printTime("Clearance construction, AABB tree (information)", reporter.ns(name::kClearance),
            0.0);
  printTime("  with the boxes", reporter.ns(name::kClearanceObst), 0.0);
  printTime("legClear, plain terrain", reporter.ns(name::kLegPlain), kQueryTargetNs);
  printTime("legClear, boxes, spread over the terrain", reporter.ns(name::kLegObst),
            kQueryTargetNs);
  printTime("legClear, boxes, feet within 1 m of a box", reporter.ns(name::kLegNear),
            kQueryTargetNs);
  printTime("flightClearance, plain terrain", reporter.ns(name::kFlightPlain), kQueryTargetNs);
  printTime("flightClearance, boxes, spread", reporter.ns(name::kFlightObst),
            kQueryTargetNs);
  printTime("flightClearance, boxes, arcs over a box", reporter.ns(name::kFlightNear),
            kQueryTargetNs);
  return 0;
}
