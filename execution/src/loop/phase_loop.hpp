#pragma once
/// \file
/// The one phase loop every executor runs (runPhases) and the hooks a robot gives it. Why one
/// loop: the three executors (3-link, 4-link flat foot, 5-link running biped) went through the
/// same steps per planned jump (flight to a touch-down, the touch-down bookkeeping, a stance,
/// the take-off bookkeeping, the judgement), each with its own copy; what differs per robot is
/// the start, the controllers and a few report rules, which are the hooks. The loop talks to the
/// robot only through a Plant (plant.hpp). The report rules that differ between the robots
/// (when a step's minimum normal force restarts, a non-finite torque peak) stay per robot:
/// unifying them would change reports, which is a separate decision.

#include "loop/report.hpp"

#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/plant.hpp>

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace slipstep::execution {

/// What a hook knows of the run: the plan, the step and the options.
struct StepEnv {
  const std::vector<dynamics::Jump>& steps;
  std::size_t i;                  ///< the step
  const dynamics::Jump& planned;  ///< steps[i]
  const ExecutorOptions& o;
  const terrain::Terrain& terrain;
  const dynamics::SlipParams& slip;
};

/// A flight: its torque law to the touch-down, and what ends it. The touch-down is the plant's:
/// the law runs past the time the controller expects it (its flight policy continues) until the
/// plant reports a contact or the horizon passes (the step fails, with the foot's height).
struct FlightSetup {
  std::string fail;  ///< non-empty: the step fails before the flight ("step i: " + fail)
  TorqueLaw law;
  double t_expected = std::numeric_limits<double>::quiet_NaN();  ///< s, the controller's predicted touch-down
  double t_end = 0.0;         ///< s, absolute horizon: no touch-down by then fails the step
  int landing_contact = -1;   ///< the contact meant to land; another one touching down fails the step (-1: any)
  /// A touch-down at t_td (s) that is not the landing: the failure text ("" when it is the landing).
  std::function<std::string(double t_td)> check_touchdown;
  std::string no_touchdown;  ///< the failure text when the horizon passes without a touch-down
};

/// A stance: its torque law from the touch-down, and what ends it.
struct StanceSetup {
  std::string fail;  ///< non-empty: the step fails before the stance ("step i: " + fail)
  TorqueLaw law;
  int contact = -1;     ///< the contact stood on
  double t_end = 0.0;   ///< s, absolute horizon
  StopCondition stop;   ///< optional: the stance ends when it crosses zero
  /// With stop: the failure text when the stance reached its horizon instead.
  std::function<std::string(const SensorState& end)> not_stopped;
  /// |error| over the stance samples -> max_stance_error (empty: no metric; nullopt: the sample does not count).
  std::function<std::optional<double>(const PlantSample&)> stance_error;
  /// early_liftoff = max(0, reference - t_liftoff); NaN: the stance's end.
  double liftoff_reference = std::numeric_limits<double>::quiet_NaN();
  bool other_touchdown_fails = false;  ///< a touch-down of another contact fails the step (the biped's swing foot)
};

class RobotHooks {
 public:
  virtual ~RobotHooks() = default;
  /// The model of the report's kinematics (CoM, feet, figures).
  [[nodiscard]] virtual const multibody::Model& model() const = 0;
  /// Before anything of step i: "" or the failure text (the step is pushed).
  virtual std::string prepareStep(const StepEnv&, ExecutedStep&, ExecutionResult&) { return ""; }
  /// The state step 0 starts from (t = 0).
  [[nodiscard]] virtual std::pair<Eigen::VectorXd, Eigen::VectorXd> startState(const StepEnv&) = 0;
  /// "" or why the start is below the ground (failed, body_below_ground, no step pushed).
  [[nodiscard]] virtual std::string startProblem(const SensorState&) { return ""; }
  virtual FlightSetup flight(const StepEnv&, const SensorState& now, ExecutedStep&) = 0;
  /// The point whose position is the achieved foothold.
  [[nodiscard]] virtual int footholdPoint(const StepEnv&) const = 0;
  virtual void touchedDown(const StepEnv&, const Eigen::Vector2d& /*foot*/, ExecutedStep&) {}
  virtual StanceSetup stance(const StepEnv&, const SensorState& td, const Eigen::Vector2d& foot, ExecutedStep&) = 0;
  virtual void tookOff(const StepEnv&, const Eigen::Vector2d& /*foot*/, ExecutedStep&) {}
  [[nodiscard]] virtual Clearance clearance(const StepEnv&) const = 0;
  /// The stance's planned end came with the foot still on the ground (a soft contact settles
  /// out over a few ms; a rigid one lets go at once): the law that runs until the plant lets the
  /// foot go, from the state \p end. Empty: none (the take-off is the stance's end, the home
  /// plant's rigid contact).
  [[nodiscard]] virtual TorqueLaw releaseLaw(const StepEnv&, const SensorState& /*end*/) { return {}; }
  /// Whether a phase's first contact-force sample restarts the step's minimum normal force,
  /// given the value the previous phase of the step left (true at the step's start).
  [[nodiscard]] virtual bool firstForceSample(bool stance, bool previous, const ExecutedStep&) const = 0;
  /// Folds one sample's contact forces into the step (and the run's contact path).
  virtual void accountForces(const StepEnv&, bool stance, const PlantSample&, ExecutedStep&, ExecutionResult&,
                             bool& first) = 0;
  /// A non-finite torque makes the peak infinite (true) or is skipped by std::max (false).
  [[nodiscard]] virtual bool nonFiniteTorqueIsInfinite() const { return false; }
  virtual void figure(ExecutionResult& r, const SensorState& x, const char* event) = 0;
  /// Appended to the note of a forbidden foothold.
  [[nodiscard]] virtual std::string forbiddenDetail() const { return ""; }
};

/// Runs \p steps on \p plant with \p hooks; \p r holds the report's header (executor name,
/// relaxation). Everything that happens in the plant is a status of the result.
[[nodiscard]] ExecutionResult runPhases(RobotHooks& hooks, Plant& plant, const std::vector<dynamics::Jump>& steps,
                                        const ExecutorOptions& o, const terrain::Terrain& terrain,
                                        const dynamics::SlipParams& slip, ExecutionResult r = {});

}  // namespace slipstep::execution
