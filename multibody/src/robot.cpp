#include "slipstep/multibody/robot.hpp"

namespace slipstep::multibody {

const NominalPosture* Robot::posture(std::string_view n) const {
  for (const NominalPosture& p : postures)
    if (p.name == n) return &p;
  return nullptr;
}

}  // namespace slipstep::multibody
