/// \file
/// The Tamaddoni 3-link point-foot hopper's executor ("slip_synchronisation"; executor.hpp
/// describes its phases): the SLIP hopper's hooks of the phase loop (robots/slip_hopper.hpp)
/// on its point foot, and its registry entry.
#include "loop/phase_loop.hpp"
#include "loop/report.hpp"
#include "plants/home_plant.hpp"
#include "robots/envelope.hpp"
#include "robots/robots.hpp"
#include "robots/slip_hopper.hpp"

#include <memory>

namespace slipstep::execution::tamaddoni3 {

namespace {

std::string tamaddoni3Supports(const multibody::Robot& robot) {
  const multibody::Model& m = robot.model;
  if (!m.floatingBase()) return "the executor needs a floating-base model";
  if (m.numLinks() != 3 || m.nu() != 2) return "the executor drives 3-link models with 2 actuated joints (the Tamaddoni hopper)";
  if (m.numContacts() < 1 || m.contact(0).type != multibody::ContactType::point) return "the executor needs a point foot as contact 0";
  if (robot.postures.empty()) return "the model has no nominal posture to start the flight from";
  return "";
}

class HopperExecutor final : public Executor {
 public:
  [[nodiscard]] std::string_view name() const override { return "slip_synchronisation"; }
  [[nodiscard]] std::string_view robot() const override { return "tamaddoni3"; }
  [[nodiscard]] std::string_view summary() const override { return "the 3-link point-foot hopper (Tamaddoni)"; }
  [[nodiscard]] std::string supports(const multibody::Robot& robot) const override { return tamaddoni3Supports(robot); }
  [[nodiscard]] PlanningEnvelope envelope(const multibody::Robot& robot) const override { return commonEnvelope(robot); }
  [[nodiscard]] std::unique_ptr<Plant> homePlant(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                 const ExecutorOptions& options) const override {
    return std::make_unique<HomePlant>(HomePlantSetup{robot.model, phaseOptionsFor(options, 0.0)}, terrain);
  }
  [[nodiscard]] ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                        const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                        const ExecutorOptions& options, Plant& plant) const override {
    slip_hopper::Hooks hooks(robot, terrain, slip_hopper::Layout{});
    ExecutionResult r;
    r.executor = std::string(name());
    return runPhases(hooks, plant, steps, options, terrain, correctionSlip(slip), std::move(r));
  }
};

}  // namespace

const Executor& executor() {
  static const HopperExecutor e;
  return e;
}

}  // namespace slipstep::execution::tamaddoni3
