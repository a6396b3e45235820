#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep model`: a robot model's summary and its dynamics at one state, as JSON.
std::unique_ptr<Command> makeModelCommand(CLI::App& parent);

}  // namespace slipstep::server
