#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep walk REQUEST.json`: a walking run of the 5-DOF biped on the bipedal SLIP
/// (Garofalo-Ott), or of the SLIP template alone; writes slipstep.walk/1. Exit 0 walked,
/// 1 fault or fall, 2 bad input.
std::unique_ptr<Command> makeWalkCommand(CLI::App& parent);

}  // namespace slipstep::server
