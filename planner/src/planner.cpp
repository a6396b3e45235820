#include <slipstep/planner/planner.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>

#include "message.hpp"

namespace slipstep::planner {
namespace {

using detail::fmt;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Plan runOnce(const SearchProblem& p) { return planRound(p); }

bool reachesGoal(const std::vector<dynamics::Jump>& steps, double goal_x) {
  return !steps.empty() && planner::reachesGoal(steps.back().touchdown.foothold.x, goal_x);
}

}  // namespace

Plan planRound(const SearchProblem& p) {
  switch (p.options->algorithm) {
    case Algorithm::graph: return searchGraph(p);
    case Algorithm::algorithm1: return searchAlgorithm1(p);
    case Algorithm::ompl_rrt:
    case Algorithm::ompl_kpiece:
    case Algorithm::ompl_sst: return searchOmpl(p);
  }
  throw std::logic_error("unknown algorithm");
}

std::vector<TakeOff> takeOffChoices(const World& world, const PlannerOptions& o) {
  std::vector<TakeOff> out{TakeOff{}};
  if (o.gait == Gait::variable)
    for (double f : o.l_to_factors)
      if (std::fabs(f - 1.0) > 1e-12) out.push_back({TakeOff::Kind::leg_length, f * world.slip().l0()});
  return out;
}

std::string describeBlock(const World& world, const dynamics::ApexState& apex,
                          const PlannerOptions& o, double x_limit) {
  const auto [x0, x1] = world.reach(apex);
  // An apex at or past the horizon sees nothing ahead of it: it is not blocked, and its reach
  // clipped to the horizon would be an empty, inverted interval.
  if (x_limit <= x0)
    return fmt("the apex at x = %.2f m is past the horizon x = %.2f m: no foothold seen ahead of it",
               apex.x, x_limit);
  const auto [first, last] = world.candidatesIn(x0, std::min(x1, x_limit));
  if (first == last)
    return fmt("no allowed foothold within reach of the apex at x = %.2f m (reach [%.2f, %.2f] m",
               apex.x, x0, x1) +
           (x_limit < x1 ? fmt(", seen up to x = %.2f m)", x_limit) : std::string(")"));
  std::map<StepFailure, int> why;
  std::map<dynamics::JumpStatus, int> dyn;
  const std::vector<TakeOff> takeoffs = takeOffChoices(world, o);
  for (std::size_t c = first; c < last; ++c) {
    StepFailure best = StepFailure::unreachable;
    for (const TakeOff& t : takeoffs) {
      const StepResult r = world.evaluate(apex, c, t);
      if (r.ok()) return fmt("a valid jump exists from the apex at x = %.2f m", apex.x);
      // Report the most informative refusal: later checks mean the jump got further.
      if (static_cast<int>(r.failure) > static_cast<int>(best) || best == StepFailure::unreachable) {
        best = r.failure;
        if (r.failure == StepFailure::dynamics) ++dyn[r.jump.status];
      }
    }
    ++why[best];
  }
  std::string msg = fmt("no valid jump from the apex at x = %.2f m (y = %.2f m, vx = %.2f m/s): ",
                        apex.x, apex.y, apex.vx) +
                    std::to_string(last - first) +
                    fmt(" candidate footholds in [%.2f, %.2f] m refused:", world.candidates()[first].x,
                        world.candidates()[last - 1].x);
  const std::map<StepFailure, const char*> words = {
      {StepFailure::unreachable, "no touch-down angle reaches them"},
      {StepFailure::dynamics, "the jump itself is infeasible"},
      {StepFailure::foothold, "foothold forbidden"},
      {StepFailure::descent, "body or swing foot hits the terrain before touch-down"},
      {StepFailure::stance, "stance leg hits the terrain"},
      {StepFailure::ascent, "body hits the terrain after take-off"},
      {StepFailure::apex_clearance, "next apex less than l0 above the ground"}};
  bool first_reason = true;
  for (const auto& [f, n] : why) {
    msg += first_reason ? " " : "; ";  // appended piecewise: GCC 12 -Wrestrict false positive
    msg += std::to_string(n);
    msg += ' ';
    msg += words.at(f);
    first_reason = false;
  }
  if (!dyn.empty()) {
    msg += " (jump statuses:";
    for (const auto& [s, n] : dyn) {
      msg += ' ';
      msg += toString(s);
      msg += " x";
      msg += std::to_string(n);
    }
    msg += ")";
  }
  return msg;
}

double planCost(const World& world, const std::vector<dynamics::Jump>& steps, Cost cost) {
  double total = 0.0;
  double prev = steps.empty() ? 0.0 : steps.front().apex.x;
  for (const dynamics::Jump& j : steps) {
    const double fx = j.touchdown.foothold.x;
    // The candidate record for this foothold (for its margin): nearest by x.
    const auto [lo, hi] = world.candidatesIn(fx - 0.5 * world.resolution(), fx + 0.5 * world.resolution());
    terrain::Candidate c{fx, j.touchdown.foothold.y, 0.0};
    if (lo < hi) c = world.candidates()[lo];
    StepResult r;
    r.jump = j;
    total += stepCost(cost, r, c, prev);
    prev = fx;
  }
  return total;
}

Plan plan(const PlanRequest& request, StopToken stop) {
  const Clock::time_point t0 = Clock::now();
  const PlannerOptions& o = request.options;
  // The World's build (segmentation, candidates, the clearance index) is bounded by the
  // terrain's limits (io) and stops with the request; the deadline counts from t0, so a
  // build that used the time limit up leaves the search none.
  std::optional<World> built;
  try {
    built.emplace(request.terrain, request.slip, o.resolution, o.foothold_margin, o.riser_clearance, stop);
  } catch (const common::Cancelled&) {
    Plan out;
    out.stats.algorithm = std::string(toString(o.algorithm));
    out.stats.cancelled = true;
    out.stats.time_ms = msSince(t0);
    return out;
  }
  built->keepSolesOnTheirGround(o.sole_back, o.sole_front, o.sole_rise);
  built->keepClearOfDownSteps(o.sole_back, o.sole_rise, o.drop_clearance);
  const World& world = *built;
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(o.time_limit));
  // Only receding-horizon rounds revisit states; a single global search would only pay
  // for the memo's bookkeeping.
  EvaluationMemo memo(world);
  SearchProblem p{&world, request.start, request.goal_x,
                  std::numeric_limits<double>::infinity(), &o, stop, deadline,
                  o.horizon ? &memo : nullptr};

  if (!o.horizon) {
    Plan out = runOnce(p);
    out.stats.algorithm = std::string(toString(o.algorithm));
    out.stats.time_ms = msSince(t0);
    out.stats.replans = 1;
    return out;
  }

  // Receding horizon: see D metres ahead of the apex, plan to the edge of what is seen (or
  // the goal), commit the first steps, repeat from where they end.
  Plan out;
  out.stats.algorithm = std::string(toString(o.algorithm));
  dynamics::ApexState apex = request.start;
  while (true) {
    p.start = apex;
    p.x_limit = apex.x + *o.horizon;
    p.goal_x = std::min(request.goal_x, p.x_limit);
    Plan round = runOnce(p);
    ++out.stats.replans;
    out.stats.expanded += round.stats.expanded;
    out.stats.evaluated += round.stats.evaluated;
    out.stats.bound_hit = out.stats.bound_hit || round.stats.bound_hit;
    out.stats.cancelled = out.stats.cancelled || round.stats.cancelled;
    out.stats.time_limit_hit = out.stats.time_limit_hit || round.stats.time_limit_hit;
    const int n = std::min<int>(std::max(o.commit_steps, 1), static_cast<int>(round.steps.size()));
    if (n > 0) out.round_starts.push_back(out.steps.size());
    for (int i = 0; i < n; ++i) out.steps.push_back(round.steps[i]);
    if (reachesGoal(out.steps, request.goal_x)) break;
    // The round's own message is not the request's: it describes the end of the round's plan
    // (of which only n steps were committed) and counts that round's expansions alone. The
    // message is written below, from the committed steps and the summed statistics.
    if (n == 0 || out.stats.cancelled || out.stats.time_limit_hit) break;
    apex = out.steps.back().next_apex;
  }
  // The rounds counted every judgement; those the memo answered were not evaluated again.
  out.stats.reused = memo.hits();
  out.stats.evaluated -= std::min(out.stats.evaluated, memo.hits());
  out.cost = planCost(world, out.steps, o.cost);
  if (reachesGoal(out.steps, request.goal_x)) {
    out.status = PlanStatus::reached;
    out.message = fmt("reached the goal x = %.2f m in %.0f steps with a %.1f m horizon",
                      request.goal_x, static_cast<double>(out.steps.size()), *o.horizon);
  } else {
    out.status = out.steps.empty() ? PlanStatus::infeasible : PlanStatus::partial;
    // Where the committed plan ends, with the horizon seen from there, and why the rounds
    // ended; the numbers are those of out.steps and out.stats.
    const dynamics::ApexState& end = out.steps.empty() ? request.start : out.steps.back().next_apex;
    const char* why = out.stats.cancelled        ? "cancelled"
                      : out.stats.time_limit_hit ? "time limit reached"
                                                 : "no step found within the horizon";
    out.message = describeBlock(world, end, o, end.x + *o.horizon) + "; receding horizon stopped (" + why +
                  ") in round " + std::to_string(out.stats.replans) + " after " +
                  std::to_string(out.stats.expanded) + " expansions";
    if (!out.steps.empty())
      out.message += fmt(", best progress: foothold x = %.2f m", out.steps.back().touchdown.foothold.x) +
                     " after " + std::to_string(out.steps.size()) + " steps";
  }
  out.stats.time_ms = msSince(t0);
  return out;
}

}  // namespace slipstep::planner
