#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep jump`: one apex-to-apex map evaluation, printed as the contract's step object.
std::unique_ptr<Command> makeJumpCommand(CLI::App& parent);

}  // namespace slipstep::server
