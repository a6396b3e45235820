/// \file
/// The optimal footstep search: A* (Boost.Graph) over an implicit graph of jump states.
///
/// Why implicit: the state space is only known by jumping, and a plan touches a small part
/// of it, so vertices are created the first time a jump reaches them, and a vertex's
/// out-edges are evaluated with World::evaluate only when A* examines it. Every edge is an
/// ok StepResult, so a returned plan is valid by construction.
///
/// A state is a foothold and the apex the jump onto it arrives at. Everything after it (the
/// jumps that follow and their step costs) depends on the apex alone, and the one cost that
/// looks back, distance, telescopes (the sum of foothold advances is last foothold - start
/// x), so states are merged by their apex: the arrivals at one apex differ only in the cost
/// so far, and A* keeps the cheapest. (The foothold only decides whether the goal is
/// reached, so every arrival at the goal is one sink vertex instead.) The merge key:
///  - symmetric gait: apex height and speed never change, and the next apex lies as far past
///    the foothold as the foothold lies past the apex (x' = 2 f - x). With footholds on the
///    grid f = k * resolution, every apex x is +-start.x + m * resolution: the key is the
///    integer pair (sign, m), exact and known before the jump is evaluated, which lets
///    expand() skip evaluating jumps that could not improve anything.
///  - variable gait: height and speed change from jump to jump, so the key bins x, y, vx at
///    0.01 (m, m, m/s) and the search is optimal over that binned state space: a state
///    stands for every apex in its bin and continues from one of them.
/// A state continues from the apex of its cheapest arrival found before it is expanded; it
/// is frozen then (see Search::expand), so consecutive plan steps join exactly:
/// steps[i].next_apex == steps[i + 1].apex.
///
/// The goal is every foothold at or beyond horizonGoal(p): p.goal_x, or, in a receding-horizon
/// round that clipped the goal to the horizon, the last l0 of the window; the search is optimal
/// (fewest steps, ...) to that set. Aiming at x_limit itself would make nearly every round's
/// goal unreachable (footholds are on the grid, x_limit is not), and the round exhaustive.
///
/// The only exception to exact optimality besides the bins: a distance step that advances
/// less than 1 mm costs 1 mm (stepCost), which breaks the telescoping by at most that much.

#include <slipstep/planner/planner.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <boost/graph/astar_search.hpp>
#include <boost/graph/graph_traits.hpp>
#include <boost/property_map/property_map.hpp>
#include <boost/property_map/vector_property_map.hpp>

#include "message.hpp"

namespace slipstep::planner {
namespace {

using dynamics::ApexState;
using Vertex = std::size_t;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kNoCandidate = std::numeric_limits<std::size_t>::max();
constexpr double kVariableBin = 0.01;  // [m, m, m/s] bins of the apex x, y, vx

/// The merge key of a state (see the file comment). Symmetric gait: apex x = y * start.x +
/// x * resolution (y = +-1); variable gait: the bins of the apex x, y, vx.
struct Key {
  std::int64_t x = 0, y = 0, vx = 0;
  bool goal = false;  ///< the sink: every arrival at or beyond the goal
  bool operator==(const Key&) const = default;
};

/// One search state: an apex, with the foothold of its cheapest arrival. The start state has
/// no foothold (cand == kNoCandidate); its foot_x is the start apex x, which is what stepCost
/// measures the first advance from.
struct Node {
  dynamics::ApexState apex;                   ///< apex this state continues from
  double foot_x = 0.0;              ///< [m]
  std::size_t cand = kNoCandidate;  ///< foothold candidate index of the cheapest arrival
  std::size_t takeoff = 0;          ///< its take-off choice (index into the choices)
  Key key;
  bool expanded = false;
};

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::uint64_t h = k.goal ? 0x2545F4914F6CDD1DULL : 0;
    for (std::int64_t v : {k.x, k.y, k.vx})
      h = (h ^ static_cast<std::uint64_t>(v)) * 0x9E3779B97F4A7C15ULL;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

/// An evaluated jump u -> v. The jump itself is not kept (it is large); the path is rebuilt
/// at the end by evaluating its few steps again, which World::evaluate, a pure function,
/// does bit for bit.
struct Edge {
  Vertex source = 0, target = 0;
  double weight = 0.0;
  std::size_t cand = 0, takeoff = 0;
  dynamics::ApexState next_apex;
  bool operator==(const Edge& o) const {
    return source == o.source && target == o.target && cand == o.cand && takeoff == o.takeoff;
  }
};

class Search;

/// The implicit graph BGL walks: a handle on the search, which owns the vertices.
struct ImplicitGraph {
  using vertex_descriptor = Vertex;
  using edge_descriptor = Edge;
  using out_edge_iterator = std::vector<Edge>::const_iterator;
  using directed_category = boost::directed_tag;
  using edge_parallel_category = boost::allow_parallel_edge_tag;
  using traversal_category = boost::incidence_graph_tag;
  using degree_size_type = std::size_t;
  using vertices_size_type = std::size_t;
  using edges_size_type = std::size_t;
  static Vertex null_vertex() { return std::numeric_limits<Vertex>::max(); }
  Search* search;
};

/// Edge weights are carried by the edges themselves.
struct EdgeWeightMap {
  using key_type = Edge;
  using value_type = double;
  using reference = double;
  using category = boost::readable_property_map_tag;
};
double get(const EdgeWeightMap&, const Edge& e) { return e.weight; }

/// A*'s queue key: f = g + h, ties broken towards the larger g, then the farther apex. Why:
/// with the steps bound (and with h = 1, the variable gait) many states share the optimal
/// f, and taking the deepest, most advanced of them first reaches the goal without
/// expanding the rest of that layer (variable gait on Fig 6: 2.3k instead of 19k expansions).
struct Rank {
  double f = kInf;
  double g = 0.0;
  double x = 0.0;  ///< apex x [m]
};
/// A heuristic value and the apex x it was computed at: a distinct type, so that combining
/// it with a distance gives a Rank.
struct Bound {
  double h = 0.0;
  double x = 0.0;
};
/// BGL uses one comparison and one combination for distances (relax: g + w < g'), for edge
/// weights against zero, and for queue keys (g + h, then rank against rank).
struct Compare {
  bool operator()(double a, double b) const { return a < b; }
  bool operator()(double w, const Rank& zero) const { return w < zero.f; }
  bool operator()(const Rank& a, const Rank& b) const {
    if (a.f != b.f) return a.f < b.f;
    return a.g != b.g ? a.g > b.g : a.x > b.x;
  }
};
struct Combine {
  double operator()(double g, double w) const { return g + w; }
  Rank operator()(double g, const Bound& b) const { return {g + b.h, g, b.x}; }
};

// Thrown from the visitor to leave astar_search_no_init: the BGL way to stop early.
struct GoalFound {
  Vertex v;
};
struct SearchStopped {};

using IndexMap = boost::typed_identity_property_map<Vertex>;

class Search {
 public:
  explicit Search(const SearchProblem& p);

  Plan run();

  /// Evaluates every jump out of u (the BGL out_edges of the implicit graph).
  std::pair<ImplicitGraph::out_edge_iterator, ImplicitGraph::out_edge_iterator> expand(Vertex u);
  /// The visitor's hooks.
  void examine(Vertex u);
  void examineEdge(const Edge& e);
  /// A* lower bound on the cost from v to the goal.
  double heuristic(Vertex v) const;
  double apexX(Vertex v) const { return nodes_[v].apex.x; }

 private:
  Vertex vertexFor(const Node& arrival);
  Key keyOf(const dynamics::ApexState& apex) const;
  Key symmetricKeyAfter(const Key& from, std::size_t cand) const;
  bool mayImprove(Vertex u, const Key& to, std::size_t cand) const;
  double stepsLowerBound(const Node& n) const;
  Plan finish(Vertex end, PlanStatus status, const std::string& why);

  const SearchProblem& p_;
  const World& world_;
  const PlannerOptions& opt_;
  const std::vector<TakeOff> takeoffs_;
  const bool symmetric_;
  // The footholds that end the search: at or beyond this x (see horizonGoal).
  const double goal_x_;
  double reach_ = 0.0;  // symmetric gait: farthest foothold past any apex [m]
  // Symmetric gait: when 2 start.x is a grid multiple j * resolution, -start.x + m res is
  // start.x + (m - j) res, and keys are normalised to the + sign so the two merge.
  std::optional<std::int64_t> start_flip_;

  std::vector<Node> nodes_;
  std::unordered_map<Key, Vertex, KeyHash> index_;
  Vertex sink_ = ImplicitGraph::null_vertex();
  std::vector<Edge> out_;  // out-edges of the vertex being expanded
  PlanStats stats_;
  Vertex best_ = 0;  // expanded state with the greatest foothold x (ties: lower cost)

  // BGL property maps over growing storage: vector_property_map resizes on access and its
  // copies (BGL takes them by value) share one storage.
  boost::vector_property_map<double, IndexMap> distance_{IndexMap()};
  boost::vector_property_map<Rank, IndexMap> rank_{IndexMap()};
  boost::vector_property_map<Vertex, IndexMap> pred_{IndexMap()};
  boost::vector_property_map<boost::default_color_type, IndexMap> color_{IndexMap()};
};

// The implicit graph's incidence interface, found by BGL through argument-dependent lookup.
std::pair<ImplicitGraph::out_edge_iterator, ImplicitGraph::out_edge_iterator> out_edges(
    Vertex u, const ImplicitGraph& g) {
  return g.search->expand(u);
}
// Required by BGL's IncidenceGraph concept, not called by A*: counting out-edges means
// evaluating them.
std::size_t out_degree(Vertex u, const ImplicitGraph& g) {
  const auto [first, last] = g.search->expand(u);
  return static_cast<std::size_t>(last - first);
}
Vertex source(const Edge& e, const ImplicitGraph&) { return e.source; }
Vertex target(const Edge& e, const ImplicitGraph&) { return e.target; }

struct Heuristic : boost::astar_heuristic<ImplicitGraph, Bound> {
  explicit Heuristic(const Search* s) : search(s) {}
  Bound operator()(Vertex v) const { return {search->heuristic(v), search->apexX(v)}; }
  const Search* search;
};

struct Visitor : boost::default_astar_visitor {
  explicit Visitor(Search* s) : search(s) {}
  void examine_vertex(Vertex u, const ImplicitGraph&) const { search->examine(u); }
  void examine_edge(const Edge& e, const ImplicitGraph&) const { search->examineEdge(e); }
  Search* search;
};

using detail::fmt;

Search::Search(const SearchProblem& p)
    : p_(p),
      world_(*p.world),
      opt_(*p.options),
      takeoffs_(takeOffChoices(world_, opt_)),
      symmetric_(opt_.gait == Gait::symmetric),
      goal_x_(horizonGoal(p, world_.slip().l0())) {
  // Symmetric jumps keep apex height and speed, so one reach bound holds for every state.
  // The slack only makes it larger (the heuristic smaller) against rounding.
  const auto [x0, x1] = world_.reach(p.start);
  reach_ = (x1 - x0) * (1.0 + 1e-9) + 1e-9;
  const double j = 2.0 * p.start.x / world_.resolution();
  if (std::fabs(j - std::round(j)) < 1e-9 * std::max(1.0, std::fabs(j)))
    start_flip_ = std::llround(j);
}

Key Search::keyOf(const dynamics::ApexState& a) const {
  if (symmetric_) return {0, 1, 0, false};  // only ever asked for the start: m = 0, sign +
  return {std::llround(a.x / kVariableBin), std::llround(a.y / kVariableBin),
          std::llround(a.vx / kVariableBin), false};
}

Key Search::symmetricKeyAfter(const Key& from, std::size_t cand) const {
  // x' = 2 k res - (s start.x + m res) = (-s) start.x + (2k - m) res. Candidates are built as
  // k * resolution, so k is recovered exactly.
  const std::int64_t k = std::llround(world_.candidates()[cand].x / world_.resolution());
  Key to{2 * k - from.x, -from.y, 0, false};
  if (to.y < 0 && start_flip_) to = {to.x - *start_flip_, 1, 0, false};
  return to;
}

bool Search::mayImprove(Vertex u, const Key& to, std::size_t cand) const {
  // Whether the jump from u to the state `to` could relax it, decided without evaluating it;
  // a jump that cannot is not needed, valid or not. The step cost is known beforehand except
  // for effort, which depends on the stance.
  const auto it = index_.find(to);
  if (it == index_.end()) return true;
  const Node& v = nodes_[it->second];
  if (v.expanded) return false;
  if (opt_.cost == Cost::effort) return true;
  const double w = stepCost(opt_.cost, StepResult{}, world_.candidates()[cand], nodes_[u].foot_x);
  return get(distance_, u) + w < get(distance_, it->second);
}

Vertex Search::vertexFor(const Node& arrival) {
  auto [it, fresh] = index_.try_emplace(arrival.key, nodes_.size());
  if (!fresh) return it->second;
  const Vertex v = nodes_.size();
  nodes_.push_back(arrival);
  // A fresh vertex must look undiscovered to A*: white, infinitely far.
  put(distance_, v, kInf);
  put(rank_, v, Rank{});
  put(pred_, v, v);
  put(color_, v, boost::white_color);
  return v;
}

std::pair<ImplicitGraph::out_edge_iterator, ImplicitGraph::out_edge_iterator> Search::expand(
    Vertex u) {
  out_.clear();
  // Copies: vertexFor below may reallocate nodes_.
  const dynamics::ApexState apex = nodes_[u].apex;
  const double foot_x = nodes_[u].foot_x;
  const Key key = nodes_[u].key;
  const std::vector<terrain::Candidate>& cands = world_.candidates();
  const auto [x0, x1] = world_.reach(apex);
  const auto [first, last] = world_.candidatesIn(x0, std::min(x1, p_.x_limit));
  for (std::size_t c = first; c < last; ++c) {
    const bool goal = reachesGoal(cands[c].x, goal_x_);
    const Key sink_key{0, 0, 0, true};
    if (symmetric_ && !mayImprove(u, goal ? sink_key : symmetricKeyAfter(key, c), c)) continue;
    for (std::size_t t = 0; t < takeoffs_.size(); ++t) {
      StepResult fresh;
      const StepResult& r = p_.memo ? p_.memo->evaluate(apex, c, takeoffs_[t], t)
                                    : (fresh = world_.evaluate(apex, c, takeoffs_[t]));
      ++stats_.evaluated;
      if (!r.ok()) continue;
      // The symmetric key relies on the jump's symmetry: same height and speed, x' = 2 f - x.
      assert(!symmetric_ || (std::fabs(r.jump.next_apex.x - (2.0 * cands[c].x - apex.x)) < 1e-6 &&
                             std::fabs(r.jump.next_apex.y - apex.y) < 1e-9 &&
                             std::fabs(r.jump.next_apex.vx - apex.vx) < 1e-9));
      const Key to = goal         ? sink_key
                     : symmetric_ ? symmetricKeyAfter(key, c)
                                  : keyOf(r.jump.next_apex);
      const Vertex v = vertexFor({r.jump.next_apex, cands[c].x, c, t, to, false});
      if (goal) sink_ = v;
      // Closed-set A*: with a consistent heuristic an expanded state is final, and leaving it
      // alone keeps the apex its successors were evaluated from.
      if (nodes_[v].expanded) continue;
      out_.push_back({u, v, stepCost(opt_.cost, r, cands[c], foot_x), c, t, r.jump.next_apex});
    }
  }
  return {out_.cbegin(), out_.cend()};
}

void Search::examineEdge(const Edge& e) {
  // The edge is relaxed right after this call when it is a cheaper way into its target (the
  // same test, on the same numbers, as BGL's relax). The target then continues from where
  // this jump lands. Done here rather than in edge_relaxed because A* computes the target's
  // queue key, which reads this state, before it reports the relaxation.
  if (!(get(distance_, e.source) + e.weight < get(distance_, e.target))) return;
  Node& n = nodes_[e.target];
  assert(!n.expanded);
  n.apex = e.next_apex;
  n.foot_x = world_.candidates()[e.cand].x;
  n.cand = e.cand;
  n.takeoff = e.takeoff;
}

void Search::examine(Vertex u) {
  if (u == sink_) throw GoalFound{u};
  if (p_.shouldStop()) {
    (p_.stop.cancelled() ? stats_.cancelled : stats_.time_limit_hit) = true;
    throw SearchStopped{};
  }
  if (stats_.expanded >= opt_.max_expansions) {
    stats_.bound_hit = true;
    throw SearchStopped{};
  }
  ++stats_.expanded;
  nodes_[u].expanded = true;
  const Node& n = nodes_[u];
  const Node& b = nodes_[best_];
  if (n.foot_x > b.foot_x || (n.foot_x == b.foot_x && get(distance_, u) < get(distance_, best_)))
    best_ = u;
}

double Search::stepsLowerBound(const Node& n) const {
  if (!symmetric_) return 1.0;  // at least one more jump; the apex energy may grow: no reach bound
  // Jump k from here lands at most (2k - 1) R past the current apex: the first at most R past
  // it, each further one at most R before plus R after its apex (a symmetric jump puts the
  // next apex as far past the foothold as the foothold is past the apex). Consistent: the
  // apex advances at most 2R per jump, so the bound drops by at most 1.
  const double k = std::ceil(0.5 * ((goal_x_ - n.apex.x) / reach_ + 1.0));
  return std::max(k, 1.0);
}

double Search::heuristic(Vertex v) const {
  // Admissible (never above the true remaining cost) and consistent (h(u) <= w(u,v) + h(v)),
  // as the closed set in expand() requires.
  //  - steps: a lower bound on the number of jumps left (stepsLowerBound).
  //  - margin: every step costs at least 1, so the same bound.
  //  - distance: (goal - foothold) would be admissible, but every path's cost telescopes to
  //    (last foothold - start x), so g + (goal - foothold) is the same for every state and
  //    would order nothing: 0, i.e. Dijkstra, which sweeps forward by foothold.
  //  - effort: a step may cost as little as 1e-3 and there is no useful bound: 0.
  if (v == sink_) return 0.0;
  switch (opt_.cost) {
    case Cost::steps:
    case Cost::margin: return stepsLowerBound(nodes_[v]);
    case Cost::distance:
    case Cost::effort: return 0.0;
  }
  return 0.0;
}

Plan Search::run() {
  nodes_.reserve(1024);
  index_.reserve(1024);
  const Vertex s = vertexFor({p_.start, p_.start.x, kNoCandidate, 0, keyOf(p_.start), false});
  put(distance_, s, 0.0);
  put(rank_, s, Rank{heuristic(s), 0.0, p_.start.x});
  best_ = s;
  const ImplicitGraph g{this};
  try {
    boost::astar_search_no_init(g, s, Heuristic(this), Visitor(this), pred_, rank_, distance_,
                                EdgeWeightMap(), color_, IndexMap(), Compare(), Combine(),
                                Rank{}, Rank{0.0, 0.0, 0.0});
  } catch (const GoalFound& found) {
    // Past goal_x_ but short of p.goal_x: a clipped round at the edge of what it sees, which
    // is not the goal it was given (as the OMPL planners report it).
    const bool edge = !reachesGoal(nodes_[found.v].foot_x, p_.goal_x);
    Plan out = finish(found.v, edge ? PlanStatus::partial : PlanStatus::reached, "");
    out.message = fmt(edge ? "reached the horizon edge: foothold x = %.2f m of x <= %.2f m"
                           : "reached x = %.2f m",
                      out.steps.back().touchdown.foothold.x, p_.x_limit) +
                  " in " + std::to_string(out.steps.size()) + fmt(" steps (cost %.6g)", out.cost);
    return out;
  } catch (const SearchStopped&) {
    const char* why = stats_.cancelled        ? "cancelled"
                      : stats_.time_limit_hit ? "time limit reached"
                                              : "expansion bound reached";
    return finish(best_, best_ == s ? PlanStatus::infeasible : PlanStatus::partial, why);
  }
  // The queue ran dry: every state reachable within x_limit was expanded.
  return finish(best_, best_ == s ? PlanStatus::infeasible : PlanStatus::partial,
                "every reachable state expanded");
}

Plan Search::finish(Vertex end, PlanStatus status, const std::string& why) {
  Plan out;
  out.status = status;
  out.cost = get(distance_, end);
  std::vector<Vertex> chain;
  for (Vertex v = end; get(pred_, v) != v; v = get(pred_, v)) chain.push_back(v);
  std::reverse(chain.begin(), chain.end());
  dynamics::ApexState apex = p_.start;
  for (Vertex v : chain) {
    const Node& n = nodes_[v];
    StepResult r = world_.evaluate(apex, n.cand, takeoffs_[n.takeoff]);
    ++stats_.evaluated;
    // evaluate is pure, so this is the jump the search found, landing on this state's apex.
    if (!r.ok() || r.jump.next_apex.x != n.apex.x || r.jump.next_apex.y != n.apex.y ||
        r.jump.next_apex.vx != n.apex.vx)
      throw std::logic_error("searchGraph: a step of the plan found does not replay");
    apex = r.jump.next_apex;
    out.steps.push_back(std::move(r.jump));
  }
  out.stats = stats_;
  out.stats.algorithm = std::string(toString(Algorithm::graph));
  if (!why.empty()) {  // stopped short of the goal; run() writes the message of a goal found
    const Node& b = nodes_[end];
    out.message = describeBlock(world_, b.apex, opt_, p_.x_limit) + "; search stopped (" + why +
                  ") after " + std::to_string(stats_.expanded) + " expansions";
    if (!out.steps.empty())
      out.message += fmt(", best progress: foothold x = %.2f m", b.foot_x) + " after " +
                     std::to_string(out.steps.size()) + " steps";
  }
  return out;
}

}  // namespace

Plan searchGraph(const SearchProblem& p) {
  assert(p.world && p.options);
  const Clock::time_point t0 = Clock::now();
  Search search(p);
  Plan out = search.run();
  out.stats.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

}  // namespace slipstep::planner
