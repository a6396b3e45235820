#pragma once
#include <memory>

#include "commands.hpp"

namespace slipstep::server {

/// `slipstep terrain generate KIND ... -o FILE`: write a generated terrain document.
std::unique_ptr<Command> makeTerrainCommand(CLI::App& parent);
/// `slipstep segment TERRAIN.json`: allowed and forbidden footholds (and an SVG).
std::unique_ptr<Command> makeSegmentCommand(CLI::App& parent);

}  // namespace slipstep::server
