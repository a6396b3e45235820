#pragma once
/// \file
/// What a planner is asked and what it answers: the plan request and the plan of the
/// contract (docs/INTERFACE.md), as plain value types.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <slipstep/common/stop_token.hpp>
#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::planner {

enum class Algorithm { graph, algorithm1, ompl_rrt, ompl_kpiece, ompl_sst };
enum class Gait { symmetric, variable };
enum class Cost { steps, distance, effort, margin };

[[nodiscard]] std::string_view toString(Algorithm a);  ///< "graph", "algorithm1", "ompl:rrt", ...
[[nodiscard]] std::string_view toString(Gait g);
[[nodiscard]] std::string_view toString(Cost c);
[[nodiscard]] std::optional<Algorithm> algorithmFromString(std::string_view s);
[[nodiscard]] std::optional<Gait> gaitFromString(std::string_view s);
[[nodiscard]] std::optional<Cost> costFromString(std::string_view s);

struct PlannerOptions {
  Algorithm algorithm = Algorithm::graph;
  Gait gait = Gait::symmetric;
  Cost cost = Cost::steps;
  double resolution = 0.1;        ///< candidate foothold spacing [m] (paper: 0.1)
  /// Footholds at least this far inside their allowed stretch, beyond the terrain's own rules
  /// [m]: room for a robot's foothold error, so that a foot a little off the plan still lands on
  /// allowed ground (0: none).
  double foothold_margin = 0.0;
  /// Ratio (m per m of riser): no foothold within this many times an up-step's height before
  /// the step, since the foot that takes off there swings forward about as fast as it rises and
  /// meets the riser's face (0: none).
  double riser_clearance = 0.0;
  /// Ratio (m per m of drop): no foothold whose heel (a point foot: the foothold) lies within
  /// this many times a down-step's height after the step, since the foot landing there comes
  /// down onto it on a slanting path and its heel meets the upper piece's corner first (the
  /// 4-link's did 2 cm past drops of 2-3 cm: World::keepClearOfDownSteps). 0: none.
  double drop_clearance = 0.0;
  /// A flat foot's reach behind (heel) and ahead of (toe) its foothold [m]: no foothold whose
  /// sole would lie over ground more than `sole_rise` higher than its own (a riser up within
  /// `sole_front` ahead, a higher piece within `sole_back` behind) or over a forbidden stretch.
  /// Set from a model whose contact 0 is a flat foot (io::readPlanRequest); 0, 0: a point foot.
  double sole_back = 0.0, sole_front = 0.0;
  /// The rise a sole may rest over [m] (0: the sole lies on its foothold's piece). Over a rise the
  /// sole lands on the riser's corner and its heel or toe, and the corner's force is neither
  /// normal to the sole nor friction: in MuJoCo the regression's 1 mm risers case then had a
  /// friction use of 1 (mu 0.6) with 2 mm, and the 4-link campaign succeeded as often with 0.
  double sole_rise = 0.0;
  std::optional<double> horizon;  ///< perception range D [m]; absent: plan globally
  int commit_steps = 1;           ///< receding horizon: steps executed per replanning
  double time_limit = 1.0;        ///< wall-clock budget for the whole request [s]
  std::uint64_t seed = 1;         ///< OMPL planners: the same seed gives the same plan
  std::size_t max_expansions = 2'000'000;  ///< work bound (Algorithm 1: path extensions)
  /// Variable gait: the take-off leg lengths tried at each stance, as multiples of l0.
  std::vector<double> l_to_factors{0.9, 0.95, 1.0, 1.05, 1.1};
};

struct PlanRequest {
  terrain::TerrainSpec terrain;  ///< validated into a Terrain by the planner
  dynamics::SlipSpec slip;
  dynamics::ApexState start;
  double goal_x = 0.0;  ///< reached when a foothold lies at or beyond it [m]
  PlannerOptions options;
};

/// The goal is reached when a foothold lies at or beyond goal_x; footholds are solved for
/// candidate positions to rounding, hence the tolerance.
inline constexpr double kGoalTolerance = 1e-9;
[[nodiscard]] inline bool reachesGoal(double foothold_x, double goal_x) {
  return foothold_x >= goal_x - kGoalTolerance;
}

enum class PlanStatus { reached, partial, infeasible };
[[nodiscard]] std::string_view toString(PlanStatus s);

struct PlanStats {
  std::string algorithm;
  std::size_t expanded = 0;   ///< search nodes expanded
  std::size_t evaluated = 0;  ///< jumps evaluated (closed form + clearance)
  std::size_t reused = 0;     ///< jumps a receding-horizon round took from an earlier round
  double time_ms = 0.0;
  bool bound_hit = false;        ///< max_expansions reached: the answer may not be optimal
  bool time_limit_hit = false;   ///< time_limit reached
  bool cancelled = false;        ///< stopped through the stop flag
  int replans = 0;               ///< receding horizon: planning rounds
};

struct Plan {
  PlanStatus status = PlanStatus::infeasible;
  std::string message;               ///< for a person: what happened, what blocked
  std::vector<dynamics::Jump> steps;  ///< each ok; steps[i].next_apex == steps[i+1].apex
  /// Receding horizon: the index of the first step each round committed (empty for a global
  /// plan); pictures mark where each round started.
  std::vector<std::size_t> round_starts;
  double cost = 0.0;
  PlanStats stats;
};

/// Cooperative cancellation, checked by every planner between expansions (the time limit is
/// the SearchProblem's deadline).
using StopToken = common::StopToken;

}  // namespace slipstep::planner
