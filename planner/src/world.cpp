#include <slipstep/planner/world.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace slipstep::planner {
namespace {

using dynamics::ApexState;
using dynamics::Jump;
using terrain::Point;

// Samples of the stance leg between touch-down and take-off (both included as well).
constexpr int kStanceLegSamples = 6;
// The swing foot reaches the ground exactly at the foothold; its path is checked up to
// this short distance before it.
constexpr double kFootApproach = 1e-6;

}  // namespace

std::string_view toString(StepFailure f) {
  switch (f) {
    case StepFailure::none: return "none";
    case StepFailure::unreachable: return "unreachable";
    case StepFailure::dynamics: return "dynamics";
    case StepFailure::foothold: return "foothold";
    case StepFailure::descent: return "descent";
    case StepFailure::stance: return "stance";
    case StepFailure::ascent: return "ascent";
    case StepFailure::apex_clearance: return "apex_clearance";
  }
  return "unknown";
}

World::World(terrain::TerrainSpec terrain, const dynamics::SlipSpec& slip, double resolution, double foothold_margin,
             double riser_clearance, common::StopToken stop)
    : terrain_(std::make_unique<terrain::Terrain>(std::move(terrain))),
      slip_(slip),
      seg_(terrain::segment(*terrain_, stop)),
      candidates_((stop.throwIfCancelled(), terrain::candidates(*terrain_, seg_, resolution))),
      clearance_((stop.throwIfCancelled(), std::make_unique<terrain::Clearance>(*terrain_))),
      resolution_(resolution) {
  if (foothold_margin > 0.0)
    std::erase_if(candidates_, [foothold_margin](const terrain::Candidate& c) { return !(c.margin > foothold_margin); });
  riser_clearance_ = riser_clearance;
  if (riser_clearance > 0.0) dropBeforeUpSteps(0.0, 0.0, riser_clearance);
}

void World::dropBeforeUpSteps(double front, double rise, double ratio) {
  // Up-steps: vertical profile segments that rise by more than `rise`; a candidate at x is
  // dropped when one starts in (x, x + front + ratio * its height].
  std::vector<std::pair<double, double>> up;  // (x, height), ascending in x
  double highest = 0.0;
  const std::vector<Point>& P = terrain_->profile();
  for (std::size_t i = 0; i + 1 < P.size(); ++i)
    if (P[i + 1].x == P[i].x && P[i + 1].y - P[i].y > rise) {
      up.emplace_back(P[i].x, P[i + 1].y - P[i].y);
      highest = std::max(highest, P[i + 1].y - P[i].y);
    }
  const double reach = front + ratio * highest;  // no riser further ahead can reach back
  std::erase_if(candidates_, [&](const terrain::Candidate& c) {
    const auto first = std::upper_bound(up.begin(), up.end(), c.x,
                                        [](double x, const std::pair<double, double>& r) { return x < r.first; });
    for (auto it = first; it != up.end() && it->first - c.x <= reach; ++it)
      if (it->first - c.x <= front + ratio * it->second) return true;
    return false;
  });
}

void World::keepSolesOnTheirGround(double back, double front, double rise) {
  if (!(back > 0.0) && !(front > 0.0)) return;
  constexpr double kLevel = 1e-9;  // m: rounding
  std::erase_if(candidates_, [&](const terrain::Candidate& c) {
    const double y = terrain_->groundHeight(c.x);
    if (terrain_->maxHeight(c.x - back, c.x + front) > y + rise + kLevel) return true;
    for (const terrain::ForbiddenInterval& f : terrain_->forbidden())
      if (c.x + front >= f.from && c.x - back <= f.to) return true;
    return false;
  });
  // The riser clearance counts from the toe: the toe is what meets the riser's face.
  if (riser_clearance_ > 0.0) dropBeforeUpSteps(front, rise, riser_clearance_);
}

void World::keepClearOfDownSteps(double back, double rise, double ratio) {
  if (!(ratio > 0.0)) return;
  // Down-steps: vertical profile segments that fall by more than `rise`, ascending in x.
  std::vector<std::pair<double, double>> down;  // (x, drop)
  double deepest = 0.0;
  const std::vector<Point>& P = terrain_->profile();
  for (std::size_t i = 0; i + 1 < P.size(); ++i)
    if (P[i + 1].x == P[i].x && P[i].y - P[i + 1].y > rise) {
      down.emplace_back(P[i].x, P[i].y - P[i + 1].y);
      deepest = std::max(deepest, P[i].y - P[i + 1].y);
    }
  const double reach = ratio * deepest;  // no down-step further behind the heel can reach it
  std::erase_if(candidates_, [&](const terrain::Candidate& c) {
    const double heel = c.x - back;
    // The down-steps at or behind the heel, nearest first.
    auto it = std::upper_bound(down.begin(), down.end(), heel,
                               [](double x, const std::pair<double, double>& d) { return x < d.first; });
    while (it != down.begin()) {
      --it;
      if (heel - it->first >= reach) break;
      if (heel - it->first < ratio * it->second) return true;
    }
    return false;
  });
}

std::pair<std::size_t, std::size_t> World::candidatesIn(double x0, double x1) const {
  auto lo = std::lower_bound(candidates_.begin(), candidates_.end(), x0,
                             [](const terrain::Candidate& c, double x) { return c.x < x; });
  auto hi = std::upper_bound(lo, candidates_.end(), x1,
                             [](double x, const terrain::Candidate& c) { return x < c.x; });
  return {static_cast<std::size_t>(lo - candidates_.begin()),
          static_cast<std::size_t>(hi - candidates_.begin())};
}

std::pair<double, double> World::reach(const dynamics::ApexState& apex) const {
  // Longest: the lowest ground, the flattest leg; shortest: straight down (distance >= 0).
  const double drop = std::max(0.0, apex.y - terrain_->yMin());
  return {apex.x, apex.x + apex.vx * std::sqrt(2.0 * drop / slip_.g()) + slip_.l0()};
}

bool World::groundBelow(double x0, double x1, double y) const {
  // The ground on [x0, x1] is the polyline through the vertices inside plus the two ends.
  if (clearance_->groundHeight(x0) > y || clearance_->groundHeight(x1) > y) return false;
  const auto& P = terrain_->profile();
  auto it = std::lower_bound(P.begin(), P.end(), x0, [](const Point& p, double x) { return p.x < x; });
  for (; it != P.end() && it->x <= x1; ++it)
    if (it->y > y) return false;
  return true;
}

bool World::apexClear(const dynamics::ApexState& apex) const {
  return apex.y - clearance_->groundHeight(apex.x) > slip_.l0();
}

// Exact checks against the ground polyline alone, for terrains without obstacles. Both
// rest on one fact: between two consecutive "check points" (the path's ends and the ground
// vertices inside its x range) the ground is linear, and so is a leg, while a flight is a
// downward parabola; so (path - ground) is linear or concave there and is positive on the
// whole interval once it is positive at both ends. They agree with the CGAL queries of
// terrain::Clearance (tested in tests/planner) at a fraction of the cost.

bool World::flightClearOfGround(const Point& start, double vx, double vy, double x_end) const {
  const double g = slip_.g();
  const double m = vy / vx, k = 0.5 * g / (vx * vx);
  auto y_at = [&](double x) {
    const double u = x - start.x;
    return start.y + (m - k * u) * u;
  };
  if (!(start.y > terrain_->groundHeight(start.x)) || !(y_at(x_end) > terrain_->groundHeight(x_end)))
    return false;
  const auto& P = terrain_->profile();
  auto it = std::upper_bound(P.begin(), P.end(), start.x, [](double x, const Point& q) { return x < q.x; });
  for (; it != P.end() && it->x < x_end; ++it)
    if (!(y_at(it->x) > it->y)) return false;
  return true;
}

bool World::legClearOfGround(const Point& foot, const Point& body, double foot_tolerance) const {
  const double dx = body.x - foot.x;
  // A (nearly) vertical leg can run along a wall at the foot: leave it to the exact query.
  if (std::fabs(dx) <= foot_tolerance) return clearance_->legClear(foot, body, foot_tolerance);
  if (!(body.y > terrain_->groundHeight(body.x))) return false;
  const double slope = (body.y - foot.y) / dx;
  const double x0 = std::min(foot.x, body.x), x1 = std::max(foot.x, body.x);
  const auto& P = terrain_->profile();
  auto it = std::lower_bound(P.begin(), P.end(), x0 - foot_tolerance,
                             [](const Point& q, double x) { return q.x < x; });
  // A wall at the foot: the ground leaves x = foot.x toward the body from the last vertex
  // there (body to the right) or the first (body to the left). If that vertex is above the
  // foot, the leg starts inside the step; otherwise the vertices there are touched at most at
  // the foot itself, which is allowed.
  const bool right = dx > 0.0;
  const Point* wall = nullptr;
  for (; it != P.end() && it->x <= x1 + foot_tolerance; ++it) {
    if (std::fabs(it->x - foot.x) <= foot_tolerance) {
      if (right || wall == nullptr) wall = &*it;
      continue;
    }
    if (it->x < x0 || it->x > x1) continue;
    if (!(it->y < foot.y + slope * (it->x - foot.x))) return false;
  }
  return !(wall && wall->y > foot.y + foot_tolerance);
}

StepFailure World::check(const dynamics::Jump& j) const {
  if (!j.ok()) return StepFailure::dynamics;
  const Point foot{j.touchdown.foothold.x, j.touchdown.foothold.y};
  // Cheapest first: the rules that need no geometry queries.
  if (!terrain::isAllowed(seg_, foot.x) ||
      std::fabs(foot.y - terrain_->groundHeight(foot.x)) > 1e-9)
    return StepFailure::foothold;
  if (!apexClear(j.next_apex)) return StepFailure::apex_clearance;
  const double g = slip_.g();
  // Without obstacles the ground polyline is all there is, and the exact scans above
  // replace the AABB queries. A flight whose lowest point is above the highest ground
  // cannot touch it at all (descent is lowest at touch-down, ascent at take-off).
  const bool open_sky = terrain_->obstacles().empty();
  const double ground_top = terrain_->yMax();
  auto flightClear = [&](const Point& start, double vx, double vy, double x_end, double y_low) {
    if (open_sky) return y_low > ground_top || flightClearOfGround(start, vx, vy, x_end);
    return clearance_->flightClearance(start, vx, vy, x_end, g).clear;
  };
  // Descent: the body, and the swing foot held at alpha_td (body + l0 (cos a, -sin a)).
  const double vx = j.apex.vx;
  if (!flightClear({j.apex.x, j.apex.y}, vx, 0.0, j.touchdown.state.x, j.touchdown.state.y))
    return StepFailure::descent;
  const double l0 = slip_.l0();
  const Point foot_start{j.apex.x + l0 * j.touchdown.cos_alpha, j.apex.y - l0 * j.touchdown.sin_alpha};
  if (foot.x - kFootApproach > foot_start.x &&
      !flightClear(foot_start, vx, 0.0, foot.x - kFootApproach, -std::numeric_limits<double>::infinity()))
    return StepFailure::descent;
  // Stance: the leg from the foot to the body at touch-down, take-off and between.
  const dynamics::ActiveStance& st = *j.stance;
  std::array<Point, kStanceLegSamples + 2> bodies;
  double x_lo = foot.x, x_hi = foot.x;
  for (int i = 0; i <= kStanceLegSamples + 1; ++i) {
    const double a = j.alpha_td + (j.alpha_to - j.alpha_td) * i / (kStanceLegSamples + 1);
    const double l = (i == 0) ? l0 : (i == kStanceLegSamples + 1 ? j.l_to : st.legLength(a));
    bodies[i] = {foot.x - l * std::cos(a), foot.y + l * std::sin(a)};
    x_lo = std::min(x_lo, bodies[i].x);
    x_hi = std::max(x_hi, bodies[i].x);
  }
  // With no obstacles and no ground above the foot under any of these legs, none can meet
  // the ground (each is above the foot everywhere but at the foot): no queries needed.
  if (!(open_sky && groundBelow(x_lo, x_hi, foot.y)))
    for (const Point& body : bodies)
      if (!(open_sky ? legClearOfGround(foot, body) : clearance_->legClear(foot, body)))
        return StepFailure::stance;
  // Ascent to the next apex.
  if (!flightClear({j.takeoff.x, j.takeoff.y}, j.takeoff.vx, j.takeoff.vy, j.next_apex.x, j.takeoff.y))
    return StepFailure::ascent;
  return StepFailure::none;
}

StepResult World::evaluate(const dynamics::ApexState& apex, std::size_t c, const TakeOff& takeoff) const {
  StepResult r;
  const terrain::Candidate& cand = candidates_[c];
  const auto alpha = dynamics::alphaTdForFoothold(slip_, apex, cand.y, cand.x);
  if (!alpha) {
    r.failure = StepFailure::unreachable;
    return r;
  }
  switch (takeoff.kind) {
    case TakeOff::Kind::symmetric: r.jump = dynamics::symmetricJump(slip_, apex, *alpha, cand.y); break;
    case TakeOff::Kind::leg_length:
      r.jump = dynamics::jumpWithLegLengthTo(slip_, apex, *alpha, cand.y, takeoff.value);
      break;
    case TakeOff::Kind::angle:
      r.jump = dynamics::jumpWithAlphaTo(slip_, apex, *alpha, cand.y, takeoff.value);
      break;
  }
  r.failure = check(r.jump);
  return r;
}

std::size_t EvaluationMemo::KeyHash::operator()(const Key& k) const {
  // 64-bit mixing of the four words (splitmix64 finaliser on a running combination).
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (std::uint64_t w : {k.x, k.y, k.vx, k.candidate_and_takeoff}) {
    h ^= w + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h ^= h >> 31;
    h *= 0xbf58476d1ce4e5b9ULL;
  }
  return static_cast<std::size_t>(h ^ (h >> 29));
}

const StepResult& EvaluationMemo::evaluate(const dynamics::ApexState& apex, std::size_t c, const TakeOff& takeoff,
                                           std::size_t takeoff_index) {
  const Key key{std::bit_cast<std::uint64_t>(apex.x), std::bit_cast<std::uint64_t>(apex.y),
                std::bit_cast<std::uint64_t>(apex.vx),
                (static_cast<std::uint64_t>(c) << 8) | static_cast<std::uint64_t>(takeoff_index)};
  auto it = map_.find(key);
  if (it != map_.end()) {
    ++hits_;
    return it->second;
  }
  if (map_.size() >= kMaxEntries) {  // a memory bound: past it, judge without keeping
    last_ = world_.evaluate(apex, c, takeoff);
    return last_;
  }
  return map_.emplace(key, world_.evaluate(apex, c, takeoff)).first->second;
}

double stepCost(Cost cost, const StepResult& step, const terrain::Candidate& c,
                double previous_foothold_x) {
  switch (cost) {
    case Cost::steps: return 1.0;
    case Cost::distance: return std::max(c.x - previous_foothold_x, 1e-3);
    case Cost::effort: return step.jump.actuator.max - step.jump.actuator.min + 1e-3;
    case Cost::margin: return 1.0 + 0.1 / std::max(c.margin, 1e-3);
  }
  return 1.0;
}

std::string_view toString(Algorithm a) {
  switch (a) {
    case Algorithm::graph: return "graph";
    case Algorithm::algorithm1: return "algorithm1";
    case Algorithm::ompl_rrt: return "ompl:rrt";
    case Algorithm::ompl_kpiece: return "ompl:kpiece";
    case Algorithm::ompl_sst: return "ompl:sst";
  }
  return "unknown";
}
std::string_view toString(Gait g) { return g == Gait::symmetric ? "symmetric" : "variable"; }
std::string_view toString(Cost c) {
  switch (c) {
    case Cost::steps: return "steps";
    case Cost::distance: return "distance";
    case Cost::effort: return "effort";
    case Cost::margin: return "margin";
  }
  return "unknown";
}
std::string_view toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::reached: return "reached";
    case PlanStatus::partial: return "partial";
    case PlanStatus::infeasible: return "infeasible";
  }
  return "unknown";
}
std::optional<Algorithm> algorithmFromString(std::string_view s) {
  for (Algorithm a : {Algorithm::graph, Algorithm::algorithm1, Algorithm::ompl_rrt,
                      Algorithm::ompl_kpiece, Algorithm::ompl_sst})
    if (toString(a) == s) return a;
  return std::nullopt;
}
std::optional<Gait> gaitFromString(std::string_view s) {
  if (s == "symmetric") return Gait::symmetric;
  if (s == "variable") return Gait::variable;
  return std::nullopt;
}
std::optional<Cost> costFromString(std::string_view s) {
  for (Cost c : {Cost::steps, Cost::distance, Cost::effort, Cost::margin})
    if (toString(c) == s) return c;
  return std::nullopt;
}

}  // namespace slipstep::planner
