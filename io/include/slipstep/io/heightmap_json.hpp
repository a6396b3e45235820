#pragma once
/// \file
/// The elevation map document `slipstep.heightmap/1` (docs/INTERFACE.md, section 17): grid_map's
/// layout (resolution, length, position of the centre, named float layers, row 0 the largest
/// x and column 0 the largest y, unknown cells null), each layer inline or in a file (a grey
/// PNG of 8 or 16 bits with a height scale, or a CSV grid); and the slice request that turns a
/// map into a sagittal terrain (terrain::sliceHeightMap), for `slipstep terrain slice` and for a
/// plan request's `heightmap` in place of its terrain.

#include <string>

#include <slipstep/terrain/heightmap.hpp>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kHeightMapFormat = "slipstep.heightmap/1";

/// Reads a map document. Relative layer files resolve against \p base_dir. Every error is a
/// common::FieldError naming the field's JSON path (`layers.elevation[3][7]`) and the rule.
[[nodiscard]] terrain::HeightMap readHeightMap(const Json& j, const std::string& base_dir);

/// Reads a map file: a `slipstep.heightmap/1` document (its layer files next to it).
[[nodiscard]] terrain::HeightMap loadHeightMapFile(const std::string& file);

/// A grey PNG as heights: sample g of an image of bit depth d is min + (max - min) g / (2^d - 1);
/// a pixel with alpha 0 (an alpha channel, or tRNS) is unknown. Row r, column c of the image is
/// cell (r, c). Colour and palette images are refused. The error names \p field.
[[nodiscard]] terrain::HeightMap readHeightPng(const std::string& file, double min, double max, const std::string& field);

/// A CSV grid as heights: one map row per line, cells separated by commas; an empty cell or
/// `nan` is unknown. The error names \p field and the line.
[[nodiscard]] terrain::HeightMap readHeightCsv(const std::string& file, const std::string& field);

/// The map as a document, its elevation inline (null where unknown).
[[nodiscard]] Json heightMapToJson(const terrain::HeightMap& m);

/// A slice request: {file | map, from: {x, y}, heading, length?, step_threshold?,
/// max_cross_slope?, max_roughness?, foot_size?, rules?} (rules: the terrain's own, section 3).
struct HeightMapSlice {
  terrain::HeightMap map;
  terrain::SliceOptions options;
};
[[nodiscard]] HeightMapSlice readHeightMapSlice(const Json& j, const std::string& path, const std::string& base_dir);

/// The slice's terrain with where it came from, as a terrain document: the terrain's fields and
/// `_slice` {map, from, heading, length, resolution} (a comment to every reader).
[[nodiscard]] Json slicedTerrainToJson(const terrain::TerrainSpec& t, const terrain::HeightMap& map,
                                       const terrain::SliceOptions& o);

}  // namespace slipstep::io
