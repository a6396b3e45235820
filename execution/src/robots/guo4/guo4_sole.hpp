#pragma once
/// \file
/// What the 4-link's two executors (the optimised gaits, guo4.cpp, and SLIP synchronisation on
/// the ankle, guo4_slip.cpp) report alike about its flat sole: the contact forces with the
/// centre of pressure's margin against the real sole and the friction used, the sole in the
/// stick figures, a sole over a forbidden stretch.
#include "loop/phase_loop.hpp"

#include <slipstep/multibody/robot.hpp>

namespace slipstep::execution::guo4 {

/// The real sole: its reach ahead of (toe) and behind (heel) the ankle, m.
struct Sole {
  double front = 0.0, back = 0.0;
};
[[nodiscard]] Sole realSole(const multibody::Model& robot);

/// One plant sample's contact forces into the step: the contact path, the least normal force,
/// the friction used and the ZMP margin against \p sole (samples above 1 % of the weight).
void accountSoleForces(const multibody::Model& model, const Sole& sole, const PlantSample& sm, ExecutedStep& s,
                       ExecutionResult& r, bool& first);
/// The stick figure with the foot (link 0) drawn as the real sole, heel to toe.
[[nodiscard]] StickFigure soleFigure(const multibody::Robot& robot, const multibody::Model& model, multibody::Data& data,
                                     const Sole& sole, const SensorState& x, const char* event);
/// True when any part of the sole (ankle at \p ankle_x) lies on a forbidden stretch.
[[nodiscard]] bool soleOnForbidden(const terrain::Terrain& terrain, const Sole& sole, double ankle_x);

/// The 4-link's SLIP-synchronisation run (guo4_slip.cpp; ExecutorSettings::controller slip).
[[nodiscard]] ExecutionResult executeSlip(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                          const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                          const ExecutorOptions& options, Plant& plant);

}  // namespace slipstep::execution::guo4
