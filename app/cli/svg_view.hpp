#pragma once
// The view flags of the drawings in the terrain's frame (plan --svg, execute --svg): their help
// and their reading into render::SvgView, shared so both commands say and check the same.

#include <optional>
#include <string>

#include <slipstep/render/terrain_svg.hpp>

#include "commands.hpp"

namespace slipstep::app {

inline constexpr const char* kSvgTrueAspectHelp =
    "draw --svg to scale: a metre up as long as a metre along, whatever the picture's height (default: a long "
    "flat terrain is stretched upwards to a readable height, and the y label says by how much)";
inline constexpr const char* kSvgXRangeHelp =
    "XMIN,XMAX: draw only x in [XMIN, XMAX] m in --svg, the x axis exactly that range (default: the whole "
    "terrain)";

/// The view the flags ask for; UsageError for a malformed range or a view flag without
/// `svg_flag`'s file.
[[nodiscard]] inline render::SvgView svgView(const std::string& svg_flag, const std::string& svg_file, bool true_aspect,
                                             const std::optional<std::string>& x_range) {
  render::SvgView view;
  if (true_aspect && svg_file.empty()) throw UsageError("--svg-true-aspect: needs " + svg_flag);
  if (x_range && svg_file.empty()) throw UsageError("--svg-x-range: needs " + svg_flag);
  view.true_aspect = true_aspect;
  if (x_range) {
    const auto [lo, hi] = parseXRange("--svg-x-range", *x_range);
    view.x_range = dynamics::Range{lo, hi};
  }
  return view;
}

}  // namespace slipstep::app
