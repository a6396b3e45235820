#pragma once
/// \file
/// Planning entry points. `plan()` is what front ends call; the per-algorithm searches are
/// exposed for tests and benchmarks and share one contract (`SearchProblem` in, `Plan` out).

#include <chrono>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <slipstep/planner/problem.hpp>
#include <slipstep/planner/world.hpp>

namespace slipstep::planner {

using Clock = std::chrono::steady_clock;

/// One planning round: from `start` toward `goal_x`, using only footholds with x <= x_limit
/// (the perception horizon; +inf when global). A search must stop expanding once
/// `stop.cancelled()` or `Clock::now() >= deadline`, returning its best partial plan with
/// stats.cancelled / stats.time_limit_hit set.
struct SearchProblem {
  const World* world = nullptr;
  dynamics::ApexState start;
  double goal_x = 0.0;
  double x_limit = std::numeric_limits<double>::infinity();
  const PlannerOptions* options = nullptr;
  StopToken stop;
  Clock::time_point deadline = Clock::time_point::max();
  /// Optional memo of jump evaluations shared by the rounds of one request (may be null).
  EvaluationMemo* memo = nullptr;

  [[nodiscard]] bool shouldStop() const { return stop.cancelled() || Clock::now() >= deadline; }
};

/// The goal a search aims at: footholds at or beyond the returned x. A receding-horizon round
/// clips the request's goal to the edge of what it sees (goal_x >= x_limit), and a foothold
/// exactly at x_limit = apex x + D is a measure-zero target: footholds lie on the resolution
/// grid, the edge anywhere, so almost no round could reach it and every one would search its
/// whole window (for the variable gait, hundreds of thousands of states). A clipped round aims
/// at the last kHorizonEdgeL0 * l0 of the window instead, [x_limit - l0, x_limit], the same
/// band the OMPL planners use; otherwise the goal is p.goal_x itself.
inline constexpr double kHorizonEdgeL0 = 1.0;
[[nodiscard]] inline double horizonGoal(const SearchProblem& p, double l0) {
  return p.goal_x >= p.x_limit ? p.x_limit - kHorizonEdgeL0 * l0 : p.goal_x;
}

/// The take-off choices a search branches over: {symmetric} for the symmetric gait; for the
/// variable gait the symmetric take-off plus a leg length l0 * f for each factor f != 1.
[[nodiscard]] std::vector<TakeOff> takeOffChoices(const World& world, const PlannerOptions& o);

/// Why nothing could be reached from an apex: evaluates every candidate in reach and counts
/// the refusals by reason, e.g. "no valid jump from the apex at x = 23.40 m: 14 footholds in
/// [24.10, 26.00] m, refused for stance leg (9), swing-foot/body descent (5)".
[[nodiscard]] std::string describeBlock(const World& world, const dynamics::ApexState& apex,
                                        const PlannerOptions& o, double x_limit);

/// Plan sequence cost under o.cost (sum of stepCost over the steps).
[[nodiscard]] double planCost(const World& world, const std::vector<dynamics::Jump>& steps,
                              Cost cost);

/// Algorithm 1 with every complete path reported, in enumeration order, with its edge
/// weights d_i (the paper's apex-to-foothold distances) and its cost (tests, analysis).
using Algorithm1Visitor = std::function<void(const std::vector<dynamics::Jump>& steps,
                                             const std::vector<double>& weights, double cost)>;
[[nodiscard]] Plan enumerateAlgorithm1(const SearchProblem& p, const Algorithm1Visitor& on_complete);

// The algorithms (one source file each).
[[nodiscard]] Plan searchGraph(const SearchProblem& p);       ///< graph_search.cpp
[[nodiscard]] Plan searchAlgorithm1(const SearchProblem& p);  ///< algorithm1.cpp
[[nodiscard]] Plan searchOmpl(const SearchProblem& p);        ///< ompl_planners.cpp

/// One round of p.options->algorithm on the problem as given (no receding horizon): what each
/// round of plan() runs, and what a robot that replans at every apex calls with its world built
/// once (app/jobs: plan, execute, replan).
[[nodiscard]] Plan planRound(const SearchProblem& p);

/// Runs o.algorithm once (global) or in receding-horizon rounds (o.horizon set): plan within
/// what is seen, commit o.commit_steps steps, move on. The whole request is bounded by
/// o.time_limit and `stop`. Throws common::FieldError / std::invalid_argument for a bad
/// terrain or SLIP (the caller validated the rest).
[[nodiscard]] Plan plan(const PlanRequest& request, StopToken stop = {});

}  // namespace slipstep::planner
