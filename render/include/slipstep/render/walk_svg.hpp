#pragma once
/// \file
/// The drawing of a walk (Garofalo-Ott Figs 7-14 in one picture).

#include <slipstep/io/walk_codec.hpp>

#include <string>

namespace slipstep::render {

/// Four stacked panels: CoM height against time (with the SLIP reference), the virtual spring
/// forces (vertical components), the energy, and the VLO section with the SLIP's fixed point.
[[nodiscard]] std::string walkSvg(const io::WalkRun& run);

}  // namespace slipstep::render
