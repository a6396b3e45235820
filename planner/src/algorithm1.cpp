/// \file
/// Algorithm 1 of Piovan and Byl (section V.A): the exhaustive foothold-path enumeration.
///
/// Vertices are the World's candidate footholds. From the current foothold v, with d0 the
/// distance from v to the current apex, an edge goes to every foothold v_i whose forward
/// distance lies in [d0 + m, min(D, d0 + M)] (the NOTES.md erratum of line 5), with m and M
/// the eq (9) half-step range and edge weight d_i = d(v, v_i) - d0 (the apex-to-foothold
/// distance). The recursion (line 10) continues from v_i with the next d0 until no forward
/// jump is feasible; every path whose last foothold is in the goal set is returned, and the
/// best one by the request's cost is the plan.
///
/// Choices where the paper is silent or assumes flat ground:
/// - Rough terrain: m and M depend on the foothold height h (eq 9), so they are computed per
///   candidate, from dynamics::touchdownWindow at that candidate's height (cached per
///   apex height, speed and h, which is all the window depends on). The window is the hull of
///   the feasible touch-down angles, so it may hold infeasible footholds: each edge is kept
///   only if World::evaluate accepts it, which makes every plan valid by construction.
/// - Variable gait: eq (9)'s window is the symmetric gait's, and a shorter or longer take-off
///   can make touch-down angles outside it feasible; there the window is the World's reach
///   (every candidate the foot can possibly touch), and each candidate is tried with every
///   take-off of takeOffChoices().
/// - The window test is written in its equivalent apex-relative form, x_i - x_apex in [m, M]
///   (d0 = x_apex - x_v), so d0 is carried by the jump's next apex: next apex x minus
///   foothold x, which equals d_i for the symmetric gait. The start has no previous foothold:
///   its window is measured from the start apex (v = the apex's x for D and the cost).
/// - D: the absolute limit is SearchProblem::x_limit (the receding horizon's edge); when
///   options.horizon is set, d(v, v_i) <= D is also applied literally, per step.
/// - A path ends when its foothold reaches the goal set: extending it further can only add
///   cost (every step cost is positive), and the goal set is everything beyond goal_x.
/// - No memoisation across paths: the search enumerates paths, and each path extension is
///   counted. World::evaluate results are cached per (exact apex bits, candidate, take-off):
///   evaluate is a pure function, so the cache changes the time, never the answer (it stops
///   growing at kMaxCachedEvaluations). stats.evaluated counts the real evaluate calls.
/// - The goal test uses the vertex's (candidate's) x: the jump's foothold x equals it only
///   to rounding.

#include <slipstep/planner/planner.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <unordered_map>
#include <vector>

#include "message.hpp"

namespace slipstep::planner {


namespace {

using dynamics::ApexState;
using dynamics::Jump;

// Window ends are compared with this slack [m]: a foothold a rounding error outside is still
// handed to World::evaluate, which has the last word.
constexpr double kWindowSlack = 1e-9;
// Relative tolerance under which two path costs count as equal (then fewer steps wins).
constexpr double kCostTieTolerance = 1e-9;
// The evaluate cache stops growing beyond this many results (a memory bound; once full,
// evaluate is simply called again).
constexpr std::size_t kMaxCachedEvaluations = 500'000;

using detail::fmt;

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

struct ApexKey {
  std::uint64_t x, y, vx;
  bool operator==(const ApexKey&) const = default;
};
struct ApexKeyHash {
  std::size_t operator()(const ApexKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ULL;
    h ^= k.y + 0x7F4A7C159E3779B9ULL + (h << 6) + (h >> 2);
    h ^= k.vx + 0x94D049BB133111EBULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// One edge of the paper's graph: a jump World::evaluate accepted.
struct DfsEdge {
  std::size_t candidate = 0;
  std::shared_ptr<const StepResult> step;
  double weight = 0.0;  ///< d_i = d(v, v_i) - d0 [m]
  double cost = 0.0;    ///< stepCost under options.cost
};

/// A vertex on the depth-first stack: its outgoing edges and the next one to follow.
struct Frame {
  std::vector<DfsEdge> edges;
  std::size_t next = 0;
  double path_cost = 0.0;  ///< cost of the path up to this vertex
};

class Enumerator {
 public:
  Enumerator(const SearchProblem& p, const Algorithm1Visitor* visit)
      : p_(p), w_(*p.world), o_(*p.options), visit_(visit), takeoffs_(takeOffChoices(w_, o_)) {}

  Plan run();

 private:
  /// The edges out of the vertex reached at `apex` (foothold `foothold_x`, the apex itself
  /// for the start), in enumeration order: footholds ascending in x, then take-offs.
  std::vector<DfsEdge> expand(const dynamics::ApexState& apex, double foothold_x);
  const dynamics::TouchdownWindow& window(const dynamics::ApexState& apex, double h);
  std::shared_ptr<const StepResult> evaluate(const dynamics::ApexState& apex, std::size_t c, std::size_t t);
  std::vector<dynamics::Jump> currentPath() const;
  std::vector<double> currentWeights() const;
  bool stopRequested(Plan& out) const;

  const SearchProblem& p_;
  const World& w_;
  const PlannerOptions& o_;
  const Algorithm1Visitor* visit_;
  const std::vector<TakeOff> takeoffs_;

  std::vector<Frame> stack_;
  std::map<std::array<std::uint64_t, 3>, dynamics::TouchdownWindow> windows_;
  // Per apex: per (candidate, take-off) the cached result (null = refused).
  std::unordered_map<ApexKey, std::unordered_map<std::size_t, std::shared_ptr<const StepResult>>,
                     ApexKeyHash>
      cache_;
  std::size_t cached_ = 0;
  std::size_t evaluated_ = 0;
};

const dynamics::TouchdownWindow& Enumerator::window(const dynamics::ApexState& apex, double h) {
  // eq (9) does not depend on the apex's x: key on what it depends on.
  const std::array<std::uint64_t, 3> key{bits(apex.y), bits(apex.vx), bits(h)};
  auto it = windows_.find(key);
  if (it == windows_.end()) it = windows_.emplace(key, dynamics::touchdownWindow(w_.slip(), apex, h)).first;
  return it->second;
}

std::shared_ptr<const StepResult> Enumerator::evaluate(const dynamics::ApexState& apex, std::size_t c,
                                                       std::size_t t) {
  const ApexKey key{bits(apex.x), bits(apex.y), bits(apex.vx)};
  const std::size_t slot = c * takeoffs_.size() + t;
  auto* per_apex = cached_ < kMaxCachedEvaluations ? &cache_[key] : nullptr;
  if (!per_apex) {
    const auto found = cache_.find(key);
    if (found != cache_.end()) per_apex = &found->second;
  }
  if (per_apex) {
    const auto hit = per_apex->find(slot);
    if (hit != per_apex->end()) return hit->second;
  }
  ++evaluated_;
  StepResult r = w_.evaluate(apex, c, takeoffs_[t]);
  std::shared_ptr<const StepResult> out;
  if (r.ok()) out = std::make_shared<const StepResult>(std::move(r));
  if (per_apex && cached_ < kMaxCachedEvaluations) {
    per_apex->emplace(slot, out);
    ++cached_;
  }
  return out;
}

std::vector<DfsEdge> Enumerator::expand(const dynamics::ApexState& apex, double foothold_x) {
  std::vector<DfsEdge> edges;
  const auto [reach_lo, reach_hi] = w_.reach(apex);
  double hi = std::min(reach_hi, p_.x_limit);
  if (o_.horizon) hi = std::min(hi, foothold_x + *o_.horizon);  // d(v, v_i) <= D
  if (!(hi > reach_lo)) return edges;
  const auto [first, last] = w_.candidatesIn(reach_lo, hi);
  const bool symmetric = o_.gait == Gait::symmetric;
  for (std::size_t c = first; c < last; ++c) {
    const terrain::Candidate& cand = w_.candidates()[c];
    // d(v, v_i) - d0 with d0 = apex.x - v.x: the apex-to-foothold distance.
    const double d = cand.x - apex.x;
    if (!(d > 0.0)) continue;
    if (symmetric) {
      const dynamics::TouchdownWindow& win = window(apex, cand.y);
      if (win.empty() || d < win.m - kWindowSlack || d > win.M + kWindowSlack) continue;
    }
    for (std::size_t t = 0; t < takeoffs_.size(); ++t) {
      std::shared_ptr<const StepResult> r = evaluate(apex, c, t);
      if (!r) continue;
      const double cost = stepCost(o_.cost, *r, cand, foothold_x);
      edges.push_back({c, std::move(r), d, cost});
    }
  }
  return edges;
}

std::vector<dynamics::Jump> Enumerator::currentPath() const {
  std::vector<dynamics::Jump> steps;
  steps.reserve(stack_.size());
  for (const Frame& f : stack_) steps.push_back(f.edges[f.next - 1].step->jump);
  return steps;
}

std::vector<double> Enumerator::currentWeights() const {
  std::vector<double> ws;
  ws.reserve(stack_.size());
  for (const Frame& f : stack_) ws.push_back(f.edges[f.next - 1].weight);
  return ws;
}

bool Enumerator::stopRequested(Plan& out) const {
  if (p_.stop.cancelled()) {
    out.stats.cancelled = true;
    return true;
  }
  if (Clock::now() >= p_.deadline) {
    out.stats.time_limit_hit = true;
    return true;
  }
  return false;
}

Plan Enumerator::run() {
  Plan out;
  out.stats.algorithm = std::string(toString(Algorithm::algorithm1));
  std::size_t extensions = 0;
  std::size_t complete = 0;

  // Best complete path (lowest cost, then fewer steps, then first found) and the furthest
  // path (greatest foothold x, then lowest cost, then fewer steps, then first found).
  std::vector<dynamics::Jump> best;
  double best_cost = 0.0;
  bool have_best = false;
  std::vector<dynamics::Jump> furthest;
  double furthest_x = -std::numeric_limits<double>::infinity();
  double furthest_cost = 0.0;

  auto lessCost = [](double a, std::size_t na, double b, std::size_t nb) {
    const double tol = kCostTieTolerance * std::max(1.0, std::fabs(b));
    if (a < b - tol) return true;
    return a <= b + tol && na < nb;
  };

  stack_.push_back({expand(p_.start, p_.start.x), 0, 0.0});
  bool stopped = false;
  // The frame whose edges are being followed is stack_.back(); the path to it is the edge
  // last taken in every frame below it. Following an edge is one path extension (a new G_i).
  while (!stack_.empty()) {
    Frame& f = stack_.back();
    if (f.next == f.edges.size()) {
      stack_.pop_back();
      continue;
    }
    if (extensions >= o_.max_expansions) {
      out.stats.bound_hit = true;
      stopped = true;
      break;
    }
    if (stopRequested(out)) {
      stopped = true;
      break;
    }
    const DfsEdge& e = f.edges[f.next++];
    ++extensions;
    const double cost = f.path_cost + e.cost;
    const dynamics::Jump& j = e.step->jump;
    // The vertex's x, not the jump's foothold x: the closed form reproduces the foothold only
    // to rounding (4.9999999999999991 for 5.0), and the goal set is a set of vertices.
    const double fx = w_.candidates()[e.candidate].x;
    const std::size_t n = stack_.size();  // steps in the path ending with e
    if (fx > furthest_x || (fx == furthest_x && lessCost(cost, n, furthest_cost, furthest.size()))) {
      furthest = currentPath();
      furthest_x = fx;
      furthest_cost = cost;
    }
    if (fx >= p_.goal_x) {
      ++complete;
      if (visit_ && *visit_) (*visit_)(currentPath(), currentWeights(), cost);
      if (!have_best || lessCost(cost, n, best_cost, best.size())) {
        best = currentPath();
        best_cost = cost;
        have_best = true;
      }
      continue;  // the path ends in the goal set
    }
    const dynamics::ApexState next = j.next_apex;
    std::vector<DfsEdge> edges = expand(next, fx);
    stack_.push_back({std::move(edges), 0, cost});
  }
  stack_.clear();

  out.stats.expanded = extensions;
  out.stats.evaluated = evaluated_;
  const std::string counts = std::to_string(extensions) + " extensions, " +
                             std::to_string(evaluated_) + " jump evaluations";
  std::string stop_note;
  if (stopped) {
    const char* why = out.stats.bound_hit   ? "the max_expansions bound"
                      : out.stats.cancelled ? "cancellation"
                                            : "the time limit";
    stop_note = "Algorithm 1 enumeration stopped after " + std::to_string(extensions) +
                " extensions (" + why + "); best of " + std::to_string(complete) +
                " complete paths found so far";
  }

  if (have_best) {
    out.status = PlanStatus::reached;
    out.steps = std::move(best);
    out.cost = best_cost;
    const std::string summary = fmt(": %.0f steps, cost %.3f, last foothold x = %.2f m",
                                    static_cast<double>(out.steps.size()), out.cost,
                                    out.steps.back().touchdown.foothold.x);
    out.message = stopped ? stop_note + summary + " (" + counts + ")"
                          : "Algorithm 1 enumerated " + std::to_string(complete) +
                                " complete paths (" + counts + "); best" + summary;
    return out;
  }

  const dynamics::ApexState stuck = furthest.empty() ? p_.start : furthest.back().next_apex;
  const std::string progress =
      furthest.empty() ? std::string("no valid jump from the start")
                       : fmt("furthest foothold x = %.2f m (goal x = %.2f m)", furthest_x, p_.goal_x);
  const std::string block = describeBlock(w_, stuck, o_, p_.x_limit);
  out.status = furthest.empty() ? PlanStatus::infeasible : PlanStatus::partial;
  out.steps = std::move(furthest);
  out.cost = furthest_cost;
  out.message = (stopped ? stop_note : "Algorithm 1 found 0 complete paths") + " (" + counts +
                "); " + progress + "; " + block;
  return out;
}

}  // namespace

Plan enumerateAlgorithm1(const SearchProblem& p, const Algorithm1Visitor& on_complete) {
  Enumerator e(p, &on_complete);
  return e.run();
}

Plan searchAlgorithm1(const SearchProblem& p) {
  Enumerator e(p, nullptr);
  return e.run();
}

}  // namespace slipstep::planner
