#include "slipstep/execution/executor.hpp"

#include "robots/envelope.hpp"

#include <slipstep/execution/registry.hpp>
#include <slipstep/multibody/data.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <algorithm>
#include <numbers>
#include <stdexcept>

namespace slipstep::execution {

std::string_view toString(ExecutionStatus s) {
  switch (s) {
    case ExecutionStatus::tracked: return "tracked";
    case ExecutionStatus::degraded: return "degraded";
    case ExecutionStatus::failed: return "failed";
  }
  return "?";
}

std::string_view toString(TrajectoryPhase p) {
  switch (p) {
    case TrajectoryPhase::flight: return "flight";
    case TrajectoryPhase::stance: return "stance";
    case TrajectoryPhase::release: return "release";
  }
  return "?";
}

std::string_view toString(StepReached r) {
  switch (r) {
    case StepReached::start: return "start";
    case StepReached::apex: return "apex";
    case StepReached::touch_down: return "touch_down";
    case StepReached::take_off: return "take_off";
  }
  return "?";
}

const Executor* executorFor(const multibody::Robot& robot) {
  for (const Executor* e : executors())
    if (e->supports(robot).empty()) return e;
  return nullptr;
}

std::string executorSupports(const multibody::Robot& robot) {
  if (executorFor(robot)) return "";
  const std::vector<const Executor*>& all = executors();
  std::string why = all.front()->supports(robot);
  for (std::size_t k = 1; k < all.size(); ++k) why += (k == 1 ? "; or " : ", or ") + std::string(all[k]->summary());
  return why;
}

dynamics::SlipParams correctionSlip(const dynamics::SlipParams& planned) {
  dynamics::SlipSpec spec = planned.spec();
  spec.alpha_td = dynamics::Bounds{};
  spec.l_to = dynamics::Bounds{};
  return dynamics::SlipParams(spec);
}

void setReason(PlanningEnvelope& e, const std::string& field, const std::string& why) {
  for (EnvelopeReason& r : e.reasons)
    if (r.field == field) {
      r.why = why;
      return;
    }
  e.reasons.push_back(EnvelopeReason{field, why});
}

PlanningEnvelope commonEnvelope(const multibody::Robot& robot) {
  const multibody::Model& m = robot.model;
  PlanningEnvelope e;
  dynamics::SlipSpec& s = e.spec;
  s.g = m.gravity();
  s.mass = robot.slip.mass;
  s.k_over_m = robot.slip.k / robot.slip.mass;
  s.l_k0 = 0.5 * robot.slip.l0;
  s.l_act0 = 0.5 * robot.slip.l0;
  setReason(e, "g", "the model's gravity");
  setReason(e, "mass", "the model's SLIP template (its slip block)");
  setReason(e, "k_over_m", "the model's SLIP template: k / mass");
  setReason(e, "l_k0", "the model's SLIP template: half its l0");
  setReason(e, "l_act0", "the model's SLIP template: half its l0");
  const double l0 = robot.slip.l0;
  // The straight posture: every relative joint angle zero (clamped into its limits).
  double l_straight = 1.1 * l0;
  if (m.floatingBase() && m.numContacts() > 0) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.nv());
    for (int i = 1; i < m.numLinks(); ++i) {
      const auto& L = m.link(i);
      q[m.jointDof(i)] = std::clamp(0.0, L.q_min, L.q_max);
    }
    multibody::Data data(m);
    const Eigen::Vector2d c = multibody::centerOfMass(m, data, q);
    const Eigen::Vector2d f = multibody::pointPosition(m, data, q, m.contact(0).point);
    l_straight = (c - f).norm();
  }
  s.l_to.min = 0.9 * l0;
  s.l_to.max = std::max(l0, std::min(1.1 * l0, 0.97 * l_straight));
  setReason(e, "l_to",
            "[0.9 l0, max(l0, min(1.1 l0, 0.97 l_straight))], l_straight the foot-to-CoM distance of the straight "
            "posture: the decoupling matrix is singular at full extension");
  s.alpha_td.min = 80.0 * std::numbers::pi / 180.0;
  s.alpha_td.max = 88.0 * std::numbers::pi / 180.0;
  setReason(e, "alpha_td",
            "[80, 88] deg: measured on the Tamaddoni 3-link, whose foot scuffs the ground just after take-off when "
            "the stance sweeps from below 80 deg");
  return e;
}

void applyFlatFootRule(const multibody::Robot& robot, PlanningEnvelope& e) {
  const multibody::Model& m = robot.model;
  // The 4-link flat-foot hopper executes each step as a Guo gait. With its real-sole postures
  // (guo4::ExecutorSettings) the single shooting solves step lengths 0.24-0.27 m at 0.5 m/s and
  // not 0.18-0.23 m nor 0.28 m (measured, warm started as the executor does); from its nominal
  // apex the SLIP steps 0.249 m at 85 deg, 0.31 m at 83 and 0.189 m at 87, about 0.03 m a degree,
  // so 0.24-0.27 m is alpha_td in [84.4, 85.3] deg. (Narrower, [85, 85.3] deg, the rough
  // regression case has no plan.) Each gait leaves at its own periodic take-off velocity (eq 16),
  // so the executor holds a plan's step lengths and speeds but not its changes of apex height:
  // plans that mix angles in the window ask for some (regression cases: 2.4 % off, degraded).
  if (m.numContacts() > 0 && m.contact(0).type == multibody::ContactType::flat_foot) {
    e.spec.alpha_td.min = 84.4 * std::numbers::pi / 180.0;
    e.spec.alpha_td.max = 85.3 * std::numbers::pi / 180.0;
    setReason(e, "alpha_td",
              "[84.4, 85.3] deg for a flat foot: the Guo 4-link's real-sole gait optimisation solves the step "
              "lengths these give (0.24-0.27 m at 0.5 m/s), not 0.23 m or less nor 0.28 m or more");
  }
}

namespace {

// The envelope measured in a plant (the model's planning_envelope) replaces the executor's own
// touch-down angles and take-off lengths: those were reasoned, these were tracked.
void applyMeasured(const multibody::Robot& robot, PlanningEnvelope& e) {
  if (!robot.envelope) return;
  const multibody::MeasuredEnvelope& m = *robot.envelope;
  if (m.empty) {
    std::string why;
    for (const EnvelopeReason& r : e.reasons)
      if (r.field == "alpha_td") why = r.why;
    setReason(e, "alpha_td", why + " (the envelope in " + m.file + " is empty: no touch-down angle met its rule; " + m.how +
                                 "; so the executor's own bounds stay)");
    return;
  }
  e.spec.alpha_td.min = m.alpha_td_min;
  e.spec.alpha_td.max = m.alpha_td_max;
  e.spec.l_to.min = m.l_to_min;
  e.spec.l_to.max = m.l_to_max;
  setReason(e, "alpha_td", "the envelope in " + m.file + ": " + m.how);
  setReason(e, "l_to", "the envelope in " + m.file + ": " + m.how);
}

}  // namespace

PlanningEnvelope planningEnvelope(const multibody::Robot& robot) {
  PlanningEnvelope e;
  if (const Executor* x = executorFor(robot)) {
    e = x->envelope(robot);
  } else {
    // A model no executor drives keeps the common envelope and the flat-foot rule, which is a
    // property of the foot, not of the Guo executor.
    e = commonEnvelope(robot);
    applyFlatFootRule(robot, e);
  }
  applyMeasured(robot, e);
  return e;
}

ExecutionResult executePlan(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                            const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options,
                            const PlantFactory& factory) {
  const Executor* e = executorFor(robot);
  if (!e) throw std::invalid_argument("model: " + executorSupports(robot));
  if (steps.empty()) throw std::invalid_argument("steps: the plan has no steps to execute");
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!steps[i].ok() || !steps[i].stance) throw std::invalid_argument("steps[" + std::to_string(i) + "]: not a feasible jump");
  e->validate(options);
  const std::unique_ptr<Plant> plant = factory ? factory(robot, terrain) : e->homePlant(robot, terrain, options);
  if (!plant) throw std::invalid_argument("engine: the plant factory built no plant");
  ExecutionResult r = e->execute(robot, terrain, slip, steps, options, *plant);
  if (r.executor.empty()) r.executor = std::string(e->name());
  r.engine = plant->info();
  return r;
}

}  // namespace slipstep::execution
