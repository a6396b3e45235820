#pragma once
/// \file
/// The executors, one per robot, and their registry. Why a registry: executePlan, the model
/// check of the codecs and the planning envelope used to ask each robot in turn by hand
/// (guo4::isHopper, garofalo5::runSupports...) in three places; now each robot's executor says what it
/// supports, what plans it can run (its envelope, with the reasons) and runs them, and adding a
/// robot is its folder under execution/src/robots/ plus its entry in executors().
///
/// The registry is an explicit list (registry.cpp), not self-registering statics: a static
/// library drops an object file nobody references, and its registration with it. The models
/// the executors drive are mutually exclusive (3, 4, 5 links), so at most one supports a
/// model; the order only decides the refusal's wording.

#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/plant.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::execution {

class Executor {
 public:
  virtual ~Executor() = default;
  /// The report's executor name (ExecutionResult::executor), e.g. "slip_synchronisation".
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// The robot's folder and model name, e.g. "tamaddoni3".
  [[nodiscard]] virtual std::string_view robot() const = 0;
  /// What it drives, for a refusal: e.g. "the 4-link flat-foot hopper (Guo)".
  [[nodiscard]] virtual std::string_view summary() const = 0;
  /// "" when it can drive \p robot, else why not.
  [[nodiscard]] virtual std::string supports(const multibody::Robot& robot) const = 0;
  /// The SLIP template and bounds its plans must keep on \p robot (which it supports), with a
  /// reason per field it sets.
  [[nodiscard]] virtual PlanningEnvelope envelope(const multibody::Robot& robot) const = 0;
  /// Throws std::invalid_argument naming the field when \p options are invalid for it.
  virtual void validate(const ExecutorOptions& options) const { (void)options; }
  /// The home hybrid simulator set up for it (its simulated model and integrator options).
  [[nodiscard]] virtual std::unique_ptr<Plant> homePlant(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                         const ExecutorOptions& options) const = 0;
  /// Runs \p steps on \p plant (a plant of \p robot; supports, steps and options checked by the
  /// caller). Everything that happens in the plant is a status of the result.
  [[nodiscard]] virtual ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                                const ExecutorOptions& options, Plant& plant) const = 0;
};

/// Every executor, in this order: tamaddoni3, guo4, garofalo5.
[[nodiscard]] const std::vector<const Executor*>& executors();
/// The executor that supports \p robot, or null.
[[nodiscard]] const Executor* executorFor(const multibody::Robot& robot);

}  // namespace slipstep::execution
