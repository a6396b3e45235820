#pragma once
/// \file
/// The `slipstep.terrain/1` loader and writer, and the contract's `segment` result.
/// Errors name the JSON path and the rule, e.g. `terrain.profile[3][0]: x must not decrease`.

#include <string>

#include <slipstep/io/strict_json.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::io {

inline constexpr const char* kTerrainFormat = "slipstep.terrain/1";

/// Reads a terrain document (already parsed). `path` prefixes error paths ("" for a whole
/// file, "terrain" inside a plan request). Throws common::FieldError.
[[nodiscard]] terrain::Terrain terrainFromJson(const Json& j, const std::string& path = "");
/// Reads and validates a terrain file. Throws common::FieldError (path = the file name for I/O and
/// JSON syntax errors).
[[nodiscard]] terrain::Terrain loadTerrainFile(const std::string& file);

/// The document for a spec (format, name, profile, forbidden, obstacles, rules).
[[nodiscard]] Json toJson(const terrain::TerrainSpec& spec);
/// A terrain's `rules` object at \p path (the values are checked when the Terrain is built).
[[nodiscard]] terrain::Rules readTerrainRules(const Json& rules, const std::string& path);
/// The document as text for files: one profile point per line, the rest compact.
[[nodiscard]] std::string toText(const terrain::TerrainSpec& spec);
/// `{"allowed": [[x0, x1], ...], "forbidden": [{"from", "to", "reason"}, ...]}`.
[[nodiscard]] Json toJson(const terrain::Segmentation& seg);
/// `[{"x", "y", "margin"}, ...]`.
[[nodiscard]] Json toJson(const std::vector<terrain::Candidate>& candidates);

}  // namespace slipstep::io
