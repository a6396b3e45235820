#pragma once
/// \file
/// The world a planner searches: terrain, its segmentation and candidate footholds, the
/// clearance index and the SLIP. `World::evaluate` is the single place where a candidate
/// jump is judged, so every algorithm returns plans valid by the same rules.

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <string_view>
#include <utility>
#include <vector>

#include <slipstep/dynamics/apex_map.hpp>
#include <slipstep/planner/problem.hpp>
#include <slipstep/terrain/clearance.hpp>
#include <slipstep/terrain/segmentation.hpp>

namespace slipstep::planner {

/// How the leg leaves the ground.
struct TakeOff {
  enum class Kind { symmetric, leg_length, angle } kind = Kind::symmetric;
  double value = 0.0;  ///< l_to [m] or alpha_to [rad]
};

/// Why a candidate jump was refused (for diagnostics and the plan's message).
enum class StepFailure {
  none,
  unreachable,        ///< no touch-down angle puts the foot there
  dynamics,           ///< the closed-form jump is infeasible (see jump.status)
  foothold,           ///< the foothold is forbidden
  descent,            ///< body or swing foot hits terrain/obstacle before touch-down
  stance,             ///< the stance leg crosses the ground or an obstacle
  ascent,             ///< body hits terrain/obstacle after take-off
  apex_clearance,     ///< at the next apex the body is not more than l0 above the ground
};
[[nodiscard]] std::string_view toString(StepFailure f);

struct StepResult {
  dynamics::Jump jump;
  StepFailure failure = StepFailure::none;
  [[nodiscard]] bool ok() const { return failure == StepFailure::none; }
};

class World {
 public:
  /// Validates the terrain (throws common::FieldError) and the SLIP (std::invalid_argument).
  /// Candidates lie more than \p foothold_margin inside their allowed stretch (0: the terrain's
  /// rules alone; PlannerOptions::foothold_margin) and, with \p riser_clearance > 0, more than
  /// that many times an up-step's height before the step (PlannerOptions::riser_clearance).
  /// \p stop is polled while the terrain is
  /// segmented and between the stages of the build (common::Cancelled once set).
  World(terrain::TerrainSpec terrain, const dynamics::SlipSpec& slip, double resolution, double foothold_margin = 0.0,
        double riser_clearance = 0.0,
        common::StopToken stop = {});
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  /// Drops the candidates whose flat sole, \p back behind and \p front ahead of the foothold,
  /// would lie over ground more than \p rise higher than the foothold's or over a forbidden
  /// stretch (PlannerOptions::sole_back, sole_front, sole_rise).
  /// With a riser clearance (the constructor's), it counts from the toe: no candidate whose toe
  /// is within riser_clearance times an up-step's height (of more than \p rise) before the step.
  void keepSolesOnTheirGround(double back, double front, double rise);
  /// Drops the candidates whose heel (\p back behind the foothold; 0: a point foot) lies within
  /// \p ratio times a down-step's height (of more than \p rise) after the step: a down-step at
  /// xs of height d drops the candidates at x with x - back in [xs, xs + ratio d)
  /// (PlannerOptions::drop_clearance).
  void keepClearOfDownSteps(double back, double rise, double ratio);

  [[nodiscard]] const terrain::Terrain& terrain() const { return *terrain_; }
  [[nodiscard]] const dynamics::SlipParams& slip() const { return slip_; }
  [[nodiscard]] const terrain::Segmentation& segmentation() const { return seg_; }
  [[nodiscard]] const std::vector<terrain::Candidate>& candidates() const { return candidates_; }
  [[nodiscard]] const terrain::Clearance& clearance() const { return *clearance_; }
  [[nodiscard]] double resolution() const { return resolution_; }

  /// Index range [first, last) of the candidates with x in [x0, x1].
  [[nodiscard]] std::pair<std::size_t, std::size_t> candidatesIn(double x0, double x1) const;
  /// The forward x range from an apex where a foothold can possibly be reached
  /// (touch-down angle in (0, pi/2) within slip.alpha_td), ignoring the terrain.
  [[nodiscard]] std::pair<double, double> reach(const dynamics::ApexState& apex) const;

  /// Judges the jump from `apex` onto candidate `c` with the given take-off: the
  /// touch-down angle is solved for the foothold, the jump evaluated in closed form (exact
  /// actuator range), and every validity rule of the contract checked: foothold allowed,
  /// body and swing foot clear during descent, stance leg clear (at touch-down, take-off and
  /// 6 angles between), body clear during ascent, next apex more than l0 above the ground.
  [[nodiscard]] StepResult evaluate(const dynamics::ApexState& apex, std::size_t c,
                                    const TakeOff& takeoff = {}) const;
  /// The same checks for a jump already computed (used for validation).
  [[nodiscard]] StepFailure check(const dynamics::Jump& j) const;

  /// Apex clearance rule alone: is an apex more than l0 above the ground below it.
  [[nodiscard]] bool apexClear(const dynamics::ApexState& apex) const;

  /// Exact clearance against the ground polyline alone, ignoring obstacles (check() uses
  /// these on terrains without obstacles, in place of the AABB queries of
  /// terrain::Clearance, which they equal there): the ballistic path from `start` with
  /// velocity (vx > 0, vy) under the SLIP's gravity is above the ground on [start.x, x_end];
  /// the leg from `foot` to `body` meets the ground nowhere but within foot_tolerance of
  /// the foot, and the body is above the ground.
  [[nodiscard]] bool flightClearOfGround(const terrain::Point& start, double vx, double vy,
                                         double x_end) const;
  [[nodiscard]] bool legClearOfGround(const terrain::Point& foot, const terrain::Point& body,
                                      double foot_tolerance = 1e-9) const;

 private:
  // True if the ground is nowhere above height y on [x0, x1].
  [[nodiscard]] bool groundBelow(double x0, double x1, double y) const;
  // Drops the candidates with an up-step of more than `rise` in (x, x + front + ratio * height].
  void dropBeforeUpSteps(double front, double rise, double ratio);


  std::unique_ptr<terrain::Terrain> terrain_;
  dynamics::SlipParams slip_;
  terrain::Segmentation seg_;
  std::vector<terrain::Candidate> candidates_;
  std::unique_ptr<terrain::Clearance> clearance_;
  double resolution_;
  double riser_clearance_ = 0.0;
};

/// A memo of World::evaluate for one planning request. Receding-horizon rounds start from
/// an apex the previous round already expanded, and evaluate is a pure function of (apex,
/// candidate, take-off), so each round re-uses the jumps judged before instead of judging
/// them again. Keys are the apex's exact bits: a round's start apex is the very value the
/// previous round computed. One per request; not shared between threads.
class EvaluationMemo {
 public:
  explicit EvaluationMemo(const World& world) : world_(world) {}
  /// world.evaluate(apex, c, takeoff), computed once per (apex, c, takeoff_index). The
  /// reference is valid until the next call.
  [[nodiscard]] const StepResult& evaluate(const dynamics::ApexState& apex, std::size_t c,
                                           const TakeOff& takeoff, std::size_t takeoff_index);
  [[nodiscard]] std::size_t size() const { return map_.size(); }
  [[nodiscard]] std::size_t hits() const { return hits_; }

 private:
  struct Key {
    std::uint64_t x, y, vx, candidate_and_takeoff;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  // About 64 MB of results at most; a request that needs more evaluates the rest afresh.
  static constexpr std::size_t kMaxEntries = std::size_t{64} << 20 >> 9;
  const World& world_;
  std::unordered_map<Key, StepResult, KeyHash> map_;
  StepResult last_;  // the result returned once the memo is full
  std::size_t hits_ = 0;
};

/// Per-step cost of a feasible step under a cost function (all positive, so Dijkstra/A*
/// apply): steps 1; distance: foothold-to-foothold advance [m] (at least the resolution);
/// effort: actuator displacement travel over the stance [m] + 1e-3; margin: 1 + 0.1 m /
/// (candidate margin), preferring footholds far from forbidden boundaries.
[[nodiscard]] double stepCost(Cost cost, const StepResult& step, const terrain::Candidate& c,
                              double previous_foothold_x);

}  // namespace slipstep::planner
