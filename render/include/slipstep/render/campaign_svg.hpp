#pragma once
/// \file
/// The picture of a campaign summary (slipstep.campaign_summary/1, io::campaignSummary): one
/// panel per robot with the success rate against roughness, a line per terrain family, the
/// robot's targets as dashed steps; under it the failure reasons of the robot's runs as bars.
/// Drawn from the summary document alone, so a summary of merged shards draws the same.

#include <string>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::render {

/// The whole SVG document. Elements carry the classes `rate` (a family's line), `target`
/// and `failure-bar`.
[[nodiscard]] std::string campaignSvg(const io::Json& summary);

}  // namespace slipstep::render
