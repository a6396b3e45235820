// OMPL control-based planners (RRT, KPIECE1, SST) over the apex-to-apex map.
//
// Why a control formulation: the SLIP is not steerable between arbitrary apexes, but one
// jump is a deterministic function of the apex and the leg angles, which is exactly OMPL's
// state propagator. A state is an apex, a control the (touch-down, take-off) angles, one
// propagation step one jump. The foothold is where the swing foot first meets the ground
// (the terrain chooses it, not a candidate grid), and every jump is judged by World::check,
// so plans obey the same rules as the other planners.
//
// Determinism: OMPL seeds every RNG it constructs from a process-wide generator, so two
// requests in one process would differ. Every random source the planners use is reseeded
// here from the request seed: the planner's own rng_ (subclasses below), the state sampler
// and the control sampler (through the spaces' sampler allocators; the directed control
// sampler draws from the latter). The nearest-neighbour structures (GNAT) pick pivots at
// random but answer exactly, so they do not change the result. Each planner stops at its
// first exact solution (SST through its cost threshold), so a reached plan does not
// depend on the time limit; a partial plan (time ran out) does.

#include <slipstep/planner/planner.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <ompl/base/Goal.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SimpleDirectedControlSampler.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "message.hpp"

namespace slipstep::planner {
namespace {

namespace ob = ompl::base;
namespace oc = ompl::control;
using dynamics::ApexState;
using dynamics::Jump;

constexpr double kPi = std::numbers::pi;
// Control bounds [rad]: touch-down angles away from a flat leg and from vertical (where the
// stance maps degenerate), take-off angles from vertical to nearly flat.
constexpr double kAlphaTdLow = 0.2;
constexpr double kAlphaTdHigh = kPi / 2.0 - 0.01;
constexpr double kAlphaToLow = kPi / 2.0;
constexpr double kAlphaToHigh = kPi - 0.05;
constexpr double kHeadroom = 3.0;  // apex heights up to start.y + this [m]
// The result of a refused jump: a state the validity checker rejects (no NaN involved).
constexpr double kRefusedVx = -1.0;
// Candidate controls the directed control sampler tries per RRT expansion (it keeps the
// one landing closest to the random target). More is worse here: the closest landing is
// usually the longest jump, and the tree piles up at a frontier that needs a short one
// (water.json, 5 seeds: median 600 propagations with 1, 30000 with 4).
constexpr unsigned kDirectedSamples = 1;
// KPIECE1's grid cells over (apex x, y, vx) [m, m, m/s].
constexpr double kCellX = 0.25, kCellY = 0.1, kCellVx = 0.25;
// Continuity of the replayed path with the planner's states [m, m/s]; the replay is the
// same computation on the same numbers, so this only guards against surprises.
constexpr double kContinuityTol = 1e-9;

// State layout. The 4th component holds the x of the last foothold: the goal is "a foothold
// at or beyond goal_x", which an apex alone does not tell (the foothold lies between two
// apexes, and for the variable gait not at their midpoint).
enum : unsigned { kX = 0, kY = 1, kVx = 2, kFoot = 3, kDims = 4 };

using detail::fmt;

std::uint32_t mixSeed(std::uint64_t seed, std::uint64_t k) {
  // splitmix64 finaliser: nearby request seeds give unrelated streams.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (k + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z) | 1u;  // never 0
}

double* values(ob::State* s) { return s->as<ob::RealVectorStateSpace::StateType>()->values; }
const double* values(const ob::State* s) {
  return s->as<ob::RealVectorStateSpace::StateType>()->values;
}

/// What the OMPL callbacks share for one search: the world, the limits, the counters.
struct Context {
  const World* world = nullptr;
  bool variable = false;
  double foot_max = 0.0;     ///< footholds at or before this x [m]
  double goal_foot = 0.0;    ///< success: a foothold at or beyond this x [m]
  double start_foot = 0.0;   ///< the 4th component of the start (no foothold yet)
  std::size_t propagations = 0;
  std::uint64_t seed = 1;
  std::uint64_t streams = 0;  ///< RNG streams handed out so far

  std::uint32_t nextSeed() { return mixSeed(seed, streams++); }

  /// The jump from `apex` with touch-down angle a_td (and take-off angle a_to for the
  /// variable gait) onto wherever the swing foot first meets the ground, if valid.
  [[nodiscard]] std::optional<dynamics::Jump> jump(const dynamics::ApexState& apex, double a_td, double a_to) const {
    const dynamics::SlipParams& slip = world->slip();
    const terrain::Clearance& cl = world->clearance();
    const double l0 = slip.l0();
    if (!(apex.vx > 0.0)) return std::nullopt;
    // The swing foot is held at body + l0 (cos a, -sin a) during the descent: it follows
    // the body's parabola, shifted.
    const terrain::Point foot{apex.x + l0 * std::cos(a_td), apex.y - l0 * std::sin(a_td)};
    if (foot.x > foot_max || foot.y < cl.groundHeight(foot.x)) return std::nullopt;
    const std::optional<terrain::Point> contact =
        cl.firstGroundContact(foot, apex.vx, 0.0, foot_max, slip.g());
    if (!contact) return std::nullopt;
    dynamics::Jump j = variable ? dynamics::jumpWithAlphaTo(slip, apex, a_td, contact->y, a_to)
                      : dynamics::symmetricJump(slip, apex, a_td, contact->y);
    if (!j.ok() || j.touchdown.foothold.x > foot_max || !(j.next_apex.vx > 0.0)) return std::nullopt;
    if (world->check(j) != StepFailure::none) return std::nullopt;
    return j;
  }
};

/// One propagation = one jump; the duration is ignored (one step per control).
class JumpPropagator : public oc::StatePropagator {
 public:
  JumpPropagator(const oc::SpaceInformationPtr& si, Context& ctx)
      : oc::StatePropagator(si), ctx_(ctx) {}

  void propagate(const ob::State* state, const oc::Control* control, double /*duration*/,
                 ob::State* result) const override {
    ++ctx_.propagations;
    const double* s = values(state);
    const double* u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    double* r = values(result);
    const std::optional<dynamics::Jump> j = ctx_.jump({s[kX], s[kY], s[kVx]}, u[0], u[1]);
    if (!j) {
      r[kX] = s[kX];
      r[kY] = s[kY];
      r[kVx] = kRefusedVx;
      r[kFoot] = s[kFoot];
      return;
    }
    r[kX] = j->next_apex.x;
    r[kY] = j->next_apex.y;
    r[kVx] = j->next_apex.vx;
    r[kFoot] = j->touchdown.foothold.x;
  }

  bool canPropagateBackward() const override { return false; }

 private:
  Context& ctx_;
};

/// Uniform apex samples with a consistent 4th component (the foothold just behind the apex),
/// so distances to samples are not dominated by a random foothold coordinate.
class ApexSampler : public ob::StateSampler {
 public:
  ApexSampler(const ob::StateSpace* space, std::uint32_t seed, double y_low)
      : ob::StateSampler(space),
        bounds_(space->as<ob::RealVectorStateSpace>()->getBounds()),
        y_low_(y_low) {
    rng_.setLocalSeed(seed);
  }

  void sampleUniform(ob::State* state) override {
    double* v = values(state);
    v[kX] = rng_.uniformReal(bounds_.low[kX], bounds_.high[kX]);
    v[kY] = rng_.uniformReal(y_low_, bounds_.high[kY]);
    v[kVx] = rng_.uniformReal(bounds_.low[kVx], bounds_.high[kVx]);
    v[kFoot] = std::clamp(v[kX], bounds_.low[kFoot], bounds_.high[kFoot]);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    double* v = values(state);
    const double* n = values(near);
    for (unsigned i = 0; i < kDims; ++i)
      v[i] = std::clamp(rng_.uniformReal(n[i] - distance, n[i] + distance), bounds_.low[i],
                        bounds_.high[i]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    double* v = values(state);
    const double* m = values(mean);
    for (unsigned i = 0; i < kDims; ++i)
      v[i] = std::clamp(rng_.gaussian(m[i], std_dev), bounds_.low[i], bounds_.high[i]);
  }

 private:
  ob::RealVectorBounds bounds_;
  double y_low_;
};

class SeededControlSampler : public oc::RealVectorControlUniformSampler {
 public:
  SeededControlSampler(const oc::ControlSpace* space, std::uint32_t seed)
      : oc::RealVectorControlUniformSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// KPIECE's grid: apex x, height and speed (the default projection for a 4-D real space is
/// a random linear one, which would break determinism).
class ApexProjection : public ob::ProjectionEvaluator {
 public:
  explicit ApexProjection(const ob::StateSpacePtr& space) : ob::ProjectionEvaluator(space) {}
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override { cellSizes_ = {kCellX, kCellY, kCellVx}; }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const double* v = values(state);
    projection(0) = v[kX];
    projection(1) = v[kY];
    projection(2) = v[kVx];
  }
};

/// Reached when the last foothold lies at or beyond the goal; distance = what is missing.
class FootholdGoal : public ob::Goal {
 public:
  FootholdGoal(const ob::SpaceInformationPtr& si, const Context& ctx) : ob::Goal(si), ctx_(ctx) {}
  bool isSatisfied(const ob::State* st) const override {
    double d = 0.0;
    return isSatisfied(st, &d);
  }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    const double f = values(st)[kFoot];
    const bool has_foothold = f > ctx_.start_foot;
    if (distance) *distance = has_foothold ? std::max(0.0, ctx_.goal_foot - f)
                                           : std::max(0.0, ctx_.goal_foot - ctx_.start_foot);
    return has_foothold && f >= ctx_.goal_foot;
  }

 private:
  const Context& ctx_;
};

/// Number of jumps, for SST. The threshold is infinite, so any solution is good enough and
/// SST stops at the first one (deterministic under a seed, like RRT and KPIECE1).
class StepsObjective : public ob::OptimizationObjective {
 public:
  explicit StepsObjective(const ob::SpaceInformationPtr& si) : ob::OptimizationObjective(si) {
    description_ = "jumps";
    setCostThreshold(infiniteCost());
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State*, const ob::State*) const override { return ob::Cost(1.0); }
};

template <class Base>
class Seeded : public Base {
 public:
  Seeded(const oc::SpaceInformationPtr& si, std::uint32_t seed) : Base(si) {
    this->rng_.setLocalSeed(seed);
  }
};

/// KPIECE1 with the start motion given one step of coverage. KPIECE1 ranks cells by
/// score / (coverage * selections ...), and adds its start motions with zero steps, so the
/// start cell has infinite importance until another motion lands in it; a jump always
/// leaves the start cell, so without this every expansion would be from the start.
class SeededKpiece : public Seeded<oc::KPIECE1> {
 public:
  SeededKpiece(const oc::SpaceInformationPtr& si, std::uint32_t seed) : Seeded<oc::KPIECE1>(si, seed) {}

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    checkValidity();
    while (const ob::State* st = pis_.nextStart()) {
      auto* motion = new Motion(siC_);
      si_->copyState(motion->state, st);
      siC_->nullControl(motion->control);
      motion->steps = 1;
      double dist = 0.0;
      pdef_->getGoal()->isSatisfied(motion->state, &dist);
      addMotion(motion, dist);
    }
    return oc::KPIECE1::solve(ptc);  // the starts are taken: it goes on from this tree
  }
};

/// SST that frees its witnesses' state and control: OMPL 1.5.2 deletes the witnesses
/// without them (a leak per witness region, seen by LeakSanitizer).
class SeededSst : public Seeded<oc::SST> {
 public:
  SeededSst(const oc::SpaceInformationPtr& si, std::uint32_t seed) : Seeded<oc::SST>(si, seed) {}
  SeededSst(const SeededSst&) = delete;
  SeededSst& operator=(const SeededSst&) = delete;
  ~SeededSst() override {
    if (!witnesses_) return;
    std::vector<Motion*> witnesses;
    witnesses_->list(witnesses);
    for (Motion* w : witnesses) {
      if (w->state_) si_->freeState(w->state_);
      if (w->control_) siC_->freeControl(w->control_);
      w->state_ = nullptr;
      w->control_ = nullptr;
    }
  }
};

ob::PlannerPtr makePlanner(Algorithm a, const oc::SpaceInformationPtr& si, Context& ctx) {
  switch (a) {
    case Algorithm::ompl_kpiece: {
      auto k = std::make_shared<SeededKpiece>(si, ctx.nextSeed());
      k->setProjectionEvaluator(std::make_shared<ApexProjection>(si->getStateSpace()));
      return k;
    }
    case Algorithm::ompl_sst: {
      auto s = std::make_shared<SeededSst>(si, ctx.nextSeed());
      // In state-space units (m and m/s): a jump moves the apex about 1-2 m.
      s->setSelectionRadius(0.3);
      s->setPruningRadius(0.1);
      return s;
    }
    case Algorithm::ompl_rrt:
    default: return std::make_shared<Seeded<oc::RRT>>(si, ctx.nextSeed());
  }
}

void quietOmpl() {
  // OMPL's default handler prints information to stdout, which the service uses for its
  // replies; keep warnings and errors (stderr) only.
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); });
}

bool sameApex(const dynamics::ApexState& a, const double* s) {
  return std::fabs(a.x - s[kX]) <= kContinuityTol && std::fabs(a.y - s[kY]) <= kContinuityTol &&
         std::fabs(a.vx - s[kVx]) <= kContinuityTol;
}

/// Replays the solution's controls from the start apex: the plan steps, exactly the jumps
/// the planner propagated (stops at the first that does not match, which should not happen).
std::vector<dynamics::Jump> replay(const Context& ctx, const dynamics::ApexState& start, oc::PathControl& path,
                         double step_size) {
  std::vector<dynamics::Jump> steps;
  dynamics::ApexState apex = start;
  const std::vector<ob::State*>& states = path.getStates();
  const std::vector<oc::Control*>& controls = path.getControls();
  const std::vector<double>& durations = path.getControlDurations();
  for (std::size_t i = 0; i < controls.size() && i + 1 < states.size(); ++i) {
    const double* u = controls[i]->as<oc::RealVectorControlSpace::ControlType>()->values;
    const long n = std::max(1L, std::lround(durations[i] / step_size));
    for (long k = 0; k < n; ++k) {
      const std::optional<dynamics::Jump> j = ctx.jump(apex, u[0], u[1]);
      if (!j) return steps;
      steps.push_back(*j);
      apex = j->next_apex;
    }
    if (!sameApex(apex, values(states[i + 1]))) {
      steps.resize(steps.size() - static_cast<std::size_t>(n));
      return steps;
    }
  }
  return steps;
}

}  // namespace

Plan searchOmpl(const SearchProblem& p) {
  const Clock::time_point t0 = Clock::now();
  quietOmpl();
  const World& world = *p.world;
  const PlannerOptions& o = *p.options;
  const terrain::Terrain& terrain = world.terrain();
  const dynamics::SlipParams& slip = world.slip();
  const double l0 = slip.l0();

  Plan out;
  out.stats.algorithm = std::string(toString(o.algorithm));
  auto finish = [&](Plan& plan) -> Plan& {
    plan.stats.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return plan;
  };

  Context ctx;
  ctx.world = &world;
  ctx.variable = o.gait == Gait::variable;
  ctx.seed = o.seed;
  ctx.foot_max = std::min(p.x_limit, terrain.xMax());
  const bool clipped = p.goal_x >= p.x_limit;  // receding horizon: the goal is the edge
  ctx.goal_foot = horizonGoal(p, l0);  // clipped: a foothold in [x_limit - l0, x_limit]
  ctx.start_foot = p.start.x - l0 - 1.0;

  const double td_low = std::max(kAlphaTdLow, slip.alphaTdBounds().min);
  const double td_high = std::min(kAlphaTdHigh, slip.alphaTdBounds().max);
  const double vx_high = 3.0 * p.start.vx + 5.0;
  const double y_high = p.start.y + kHeadroom;
  if (!(p.start.vx > 0.0) || !(td_low < td_high) || !(p.start.y > terrain.yMin()) ||
      !(p.start.x < ctx.foot_max)) {
    out.status = PlanStatus::infeasible;
    out.message = !(p.start.vx > 0.0)   ? fmt("the start apex speed vx = %.2f m/s is not positive", p.start.vx)
                  : !(td_low < td_high) ? fmt("no touch-down angle in [%.3f, %.3f] rad to sample", td_low, td_high)
                  : !(p.start.y > terrain.yMin())
                      ? fmt("the start apex y = %.2f m is below the ground", p.start.y)
                      : fmt("no foothold ahead of the start x = %.2f m before x = %.2f m", p.start.x,
                            ctx.foot_max);
    return finish(out);
  }

  // State space. Apexes beyond the last allowed foothold still occur (the flight after it),
  // so x extends past foot_max by the longest half-jump.
  const double half_jump = vx_high * std::sqrt(2.0 * (y_high - terrain.yMin()) / slip.g()) + l0;
  auto space = std::make_shared<ob::RealVectorStateSpace>(kDims);
  ob::RealVectorBounds sb(kDims);
  sb.setLow(kX, p.start.x);
  sb.setHigh(kX, ctx.foot_max + half_jump);
  sb.setLow(kY, terrain.yMin());
  sb.setHigh(kY, y_high);
  sb.setLow(kVx, 0.0);
  sb.setHigh(kVx, vx_high);
  sb.setLow(kFoot, ctx.start_foot);
  sb.setHigh(kFoot, ctx.foot_max);
  space->setBounds(sb);
  // Sampled apexes are at least l0 above the lowest ground (lower ones cannot be valid).
  const double y_sample_low = std::min(terrain.yMin() + l0, y_high);
  space->setStateSamplerAllocator([&ctx, y_sample_low](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<ApexSampler>(s, ctx.nextSeed(), y_sample_low);
  });

  auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, 2);
  ob::RealVectorBounds cb(2);
  cb.setLow(0, td_low);
  cb.setHigh(0, td_high);
  cb.setLow(1, kAlphaToLow);
  cb.setHigh(1, kAlphaToHigh);  // ignored by the symmetric gait (alpha_to = pi - alpha_td)
  cspace->setBounds(cb);
  cspace->setControlSamplerAllocator([&ctx](const oc::ControlSpace* s) -> oc::ControlSamplerPtr {
    return std::make_shared<SeededControlSampler>(s, ctx.nextSeed());
  });

  auto si = std::make_shared<oc::SpaceInformation>(space, cspace);
  ob::SpaceInformation* si_raw = si.get();
  si->setStateValidityChecker([si_raw](const ob::State* s) {
    return values(s)[kVx] > 0.0 && si_raw->satisfiesBounds(s);
  });
  si->setStatePropagator(std::make_shared<JumpPropagator>(si, ctx));
  si->setPropagationStepSize(1.0);
  si->setMinMaxControlDuration(1, 1);
  si->setDirectedControlSamplerAllocator([](const oc::SpaceInformation* s) -> oc::DirectedControlSamplerPtr {
    return std::make_shared<oc::SimpleDirectedControlSampler>(s, kDirectedSamples);
  });
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<ob::RealVectorStateSpace> start(space);
    start[kX] = p.start.x;
    start[kY] = p.start.y;
    start[kVx] = p.start.vx;
    start[kFoot] = ctx.start_foot;
    pdef->addStartState(start);
  }
  pdef->setGoal(std::make_shared<FootholdGoal>(si, ctx));
  pdef->setOptimizationObjective(std::make_shared<StepsObjective>(si));

  ob::PlannerPtr planner = makePlanner(o.algorithm, si, ctx);
  planner->setProblemDefinition(pdef);
  planner->setup();

  const std::size_t max_propagations = o.max_expansions;
  const ob::PlannerTerminationCondition on_time([&p] { return Clock::now() >= p.deadline; });
  const ob::PlannerTerminationCondition on_stop([&p, &ctx, max_propagations] {
    return p.stop.cancelled() || ctx.propagations >= max_propagations;
  });
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      ob::plannerOrTerminationCondition(on_time, on_stop),
      ob::exactSolnPlannerTerminationCondition(pdef));
  const ob::PlannerStatus status = planner->solve(ptc);

  out.stats.expanded = ctx.propagations;
  out.stats.evaluated = ctx.propagations;
  out.stats.cancelled = p.stop.cancelled();
  out.stats.time_limit_hit = !pdef->hasExactSolution() && Clock::now() >= p.deadline;
  out.stats.bound_hit = ctx.propagations >= max_propagations;

  if (status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    if (auto path = std::dynamic_pointer_cast<oc::PathControl>(pdef->getSolutionPath()))
      out.steps = replay(ctx, p.start, *path, si->getPropagationStepSize());
  }
  out.cost = planCost(world, out.steps, o.cost);

  const double last_foot = out.steps.empty() ? p.start.x : out.steps.back().touchdown.foothold.x;
  const std::string name(toString(o.algorithm));
  const std::string work = fmt(" (%.0f jumps propagated)", static_cast<double>(ctx.propagations));
  if (!out.steps.empty() && last_foot >= p.goal_x) {
    out.status = PlanStatus::reached;
    out.message = name + fmt(" reached the goal x = %.2f m in %.0f steps", p.goal_x,
                             static_cast<double>(out.steps.size())) + work;
    return finish(out);
  }
  out.status = out.steps.empty() ? PlanStatus::infeasible : PlanStatus::partial;
  const dynamics::ApexState& last_apex = out.steps.empty() ? p.start : out.steps.back().next_apex;
  if (clipped && !out.steps.empty() && last_foot >= ctx.goal_foot) {
    out.message = name + fmt(" reached the horizon edge: last foothold x = %.2f m of x <= %.2f m",
                             last_foot, p.x_limit) + work;
    return finish(out);
  }
  std::string why = out.stats.cancelled        ? "cancelled"
                    : out.stats.time_limit_hit ? "time limit"
                    : out.stats.bound_hit      ? "propagation bound"
                                               : "search exhausted";
  out.message = name + " stopped (" + why + ")" + work +
                fmt(", best foothold x = %.2f m of goal x = %.2f m", last_foot, p.goal_x);
  if (!out.stats.cancelled)
    out.message += "; from the last apex: " + describeBlock(world, last_apex, o, p.x_limit);
  return finish(out);
}

}  // namespace slipstep::planner
