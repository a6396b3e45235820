#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep execute PLAN.json --model MODEL.json`: runs a plan on an articulated model in the
/// hybrid simulator and writes the execution report (slipstep.execution/1). Exit 0 tracked,
/// 1 degraded or failed, 2 bad input.
std::unique_ptr<Command> makeExecuteCommand(CLI::App& parent);

}  // namespace slipstep::server
