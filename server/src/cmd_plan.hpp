#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep plan REQUEST.json [-o PLAN.json] [--svg PLAN.svg]` and flags for common fields.
std::unique_ptr<Command> makePlanCommand(CLI::App& parent);

}  // namespace slipstep::server
