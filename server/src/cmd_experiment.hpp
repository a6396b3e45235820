#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep experiment speed|height REQUEST.json [-o RESULT.json] [--csv FILE] [--svg FILE]`
/// (one blind regulation run, Piovan-Byl Figs 7-8) and
/// `slipstep experiment sweep SWEEP.json [-o SUMMARY.json] [--csv FILE] [--jobs N]`.
std::unique_ptr<Command> makeExperimentCommand(CLI::App& parent);

}  // namespace slipstep::server
