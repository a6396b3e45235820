/// \file
/// slipstep_bench_planner: the planners on the paper's Fig 6 scenario and on 1 km of
/// gaussian steps. Not a Google Benchmark program: a planning run is milliseconds to a
/// second and its cost and success matter as much as its time, so each configuration runs
/// a fixed number of times and the table reports median time, cost, steps and success.
///
/// Targets (issue 4): graph solves Fig 6 in < 5 ms and 1 km in < 200 ms.

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <cstdio>
#include <string>
#include <vector>

#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/generators.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace {

using namespace slipstep;
using planner::Algorithm;

struct Row {
  std::string what;
  double median_ms = 0.0;
  double cost = 0.0;
  std::size_t steps = 0;
  int reached = 0, runs = 0;
  double target_ms = 0.0;
};

planner::PlanRequest fig6(Algorithm a, std::optional<double> horizon, std::uint64_t seed) {
  planner::PlanRequest r;
  r.terrain = slipstep::io::loadTerrainFile(std::string(SLIPSTEP_DATA_DIR) + "/terrains/piovan_fig6.json").spec();
  r.slip.k_over_m = 100;
  r.slip.l_k0 = r.slip.l_act0 = 0.5;
  r.start = {1.3, 1.4, 3.0};
  r.goal_x = 48.0;
  r.options.algorithm = a;
  r.options.horizon = horizon;
  r.options.seed = seed;
  r.options.time_limit = 2.0;
  return r;
}

Row run(const std::string& what, int runs, double target_ms,
        const std::function<planner::PlanRequest(int)>& make) {
  Row row{what};
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const planner::PlanRequest r = make(i);
    const auto t0 = std::chrono::steady_clock::now();
    const planner::Plan p = planner::plan(r);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (p.status == planner::PlanStatus::reached) {
      ++row.reached;
      row.cost += p.cost;  // mean over reached runs, below
      row.steps += p.steps.size();
    }
  }
  if (row.reached > 0) {
    row.cost /= row.reached;
    row.steps /= static_cast<std::size_t>(row.reached);
  }
  std::sort(ms.begin(), ms.end());
  row.median_ms = ms[ms.size() / 2];
  row.runs = runs;
  row.target_ms = target_ms;
  return row;
}

}  // namespace

int main() {
  std::vector<Row> rows;
  rows.push_back(run("fig6 graph, global", 21, 5.0, [](int) { return fig6(Algorithm::graph, std::nullopt, 1); }));
  rows.push_back(run("fig6 graph, horizon D = 10 m", 11, 0.0, [](int) { return fig6(Algorithm::graph, 10.0, 1); }));
  rows.push_back(run("fig6 algorithm1, horizon D = 10 m", 5, 0.0, [](int) { return fig6(Algorithm::algorithm1, 10.0, 1); }));
  for (Algorithm a : {Algorithm::ompl_rrt, Algorithm::ompl_kpiece, Algorithm::ompl_sst})
    rows.push_back(run("fig6 " + std::string(planner::toString(a)) + ", 20 seeds", 20, 0.0,
                       [a](int i) { return fig6(a, std::nullopt, static_cast<std::uint64_t>(i + 1)); }));

  terrain::GaussianStepsParams g;
  g.length = 1000.0;
  const terrain::TerrainSpec km = terrain::generateGaussianSteps(g);
  auto km_request = [&](std::optional<double> horizon) {
    planner::PlanRequest r = fig6(Algorithm::graph, horizon, 1);
    r.terrain = km;
    r.goal_x = 995.0;
    r.options.time_limit = 10.0;
    return r;
  };
  rows.push_back(run("1 km graph, global", 5, 200.0, [&](int) { return km_request(std::nullopt); }));
  rows.push_back(run("1 km graph, horizon D = 10 m", 3, 0.0, [&](int) { return km_request(10.0); }));

  std::printf("Planning benchmark (cost and steps: mean over the runs that reached the goal)\n");
  std::printf("%-40s %10s %8s %6s %9s  %s\n", "configuration", "median ms", "cost", "steps", "reached", "target");
  for (const Row& r : rows) {
    std::printf("%-40s %10.2f %8.1f %6zu %4d/%-4d", r.what.c_str(), r.median_ms, r.cost, r.steps,
                r.reached, r.runs);
    if (r.target_ms > 0.0)
      std::printf("  < %.0f ms %s", r.target_ms, r.median_ms < r.target_ms ? "PASS" : "FAIL");
    std::printf("\n");
  }
  return 0;
}
