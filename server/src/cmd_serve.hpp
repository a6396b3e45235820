#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep serve`: the JSON-RPC 2.0 service on stdin/stdout (see service/rpc_service.hpp).
std::unique_ptr<Command> makeServeCommand(CLI::App& parent);

}  // namespace slipstep::server
