#pragma once
/// \file
/// The picture of a regulation experiment, in the style of Piovan-Byl Figs 7 and 8: a top
/// panel with the real terrain (dark line, shaded below), the ground the blind controller
/// sensed at each step (dotted green, flat from the step's apex to the next), the body path
/// (dotted blue: descent parabola, closed-form stance arc, ascent parabola, sampled by
/// planner::bodyPath), the landing points (red crosses) and the apexes (magenta dots); and
/// a bottom panel with the regulated value at every apex (speed, or height above the
/// previous foothold) against the target (dashed line), with each step's one-step reachable
/// range as a grey bar.
///
/// Why here and not in planner/: the drawing needs planner::bodyPath (slipstep::planner,
/// the closed-form sampling of a jump that plan pictures use) and the regulation types
/// (slipstep::regulation); neither library depends on the other, and the picture is a
/// front-end output like the JSON and CSV.
///
/// The two panels are two terrain::SvgPlot documents nested in one <svg> root (each keeps
/// its own axes, clip region and legend).

#include <string>

#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <slipstep/io/experiment_codec.hpp>

namespace slipstep::render {

/// The whole SVG document (XML declaration, one <svg> root). Elements carry the classes
/// `sensed-ground`, `body-path`, `foothold`, `apex`, `failed-apex` (top panel) and
/// `target`, `reachable-range`, `value` (bottom panel).
[[nodiscard]] std::string experimentSvg(const terrain::Terrain& terrain,
                                        const io::ExperimentRequest& req,
                                        const regulation::ExperimentResult& res);

}  // namespace slipstep::render
