#pragma once
/// \file
/// The `slipstep.model/1` robot-model documents (data/models/*.json): loader and metadata.
///
/// Why a document format of its own: the papers print their robots as tables (masses, inertias,
/// lengths, CoM offsets, limits) in their own angle conventions. The file keeps those numbers as
/// printed, states the convention chosen for each angle in a `conventions` text, and adds what
/// the project needs around them (named points, contacts, nominal postures, the SLIP template).
/// The loader checks every field at the edge with the readers of strict_json.hpp and names it:
/// errors read `links[2].mass: must be >= 0`. nlohmann-json stays inside the source file.
///
/// Document (all objects refuse unknown keys and duplicate keys; `notes` strings are allowed in
/// every object):
///   format      "slipstep.model/1"                          required
///   name        non-empty string                            required
///   source      citation of the paper (section, tables)     required, non-empty
///   conventions text: frames, link numbering, angle conventions, assumptions  required, non-empty
///   angle_unit  "rad" | "deg" for every angle field (limits, offsets, postures)  default "rad"
///   base        "floating" | "fixed"                        required
///   gravity     m/s^2 >= 0                                  default 9.81
///   links[]     {name, parent (link name; absent only for the root, links[0]), length (m, > 0),
///                mass (kg), inertia (kg m^2 about the CoM), com ([x, y] m in the link frame) or
///                com_ratio (CoM at com_ratio * length along the link x axis), joint_position
///                ([x, y] in the parent frame; fixed-base root: the pin in W), joint_angle_offset,
///                actuated (bool), q_limits ([min, max], relative joint angle), tau_limits
///                ([min, max] N m, actuated joints only), theta_limits ([min, max], the paper's
///                absolute angle; metadata, not a Model limit), angle_zero, angle_sign (+1 | -1)}
///   points[]    {name, link (name), position ([x, y] m in the link frame)}
///   contacts[]  {name, type ("point" | "flat_foot"), point (name); flat foot: front, back (m),
///                sole_angle}
///   slip        {mass (kg), l0 (m), k (N/m), all > 0; angle_of_attack, energy (J) optional;
///                origin ("paper" | "derived")}
///   postures[]  {name, theta ({link name: paper absolute angle} for every link), thetadot
///                ({link name: rate}, angle_unit per second, default 0), place ({point, at: [x, y]}:
///                floating base only, required there: the root is translated so that the point is
///                at `at` and at rest), contacts ([contact names] touching the ground)}
/// Files larger than kMaxModelFileBytes and non-regular files are refused before reading.

#include <slipstep/common/field_error.hpp>
#include <slipstep/multibody/robot.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slipstep::io {

inline constexpr const char* kModelFormat = "slipstep.model/1";
inline constexpr std::size_t kMaxModelFileBytes = std::size_t{1} << 20;  ///< 1 MiB

/// Parses and validates a document given as text. Throws common::FieldError (path
/// "(document)" for JSON syntax errors; duplicate keys name the key's path). A relative
/// `planning_envelope` is read from \p base_dir (empty: the working directory).
[[nodiscard]] multibody::Robot modelFromJsonText(std::string_view text, const std::string& base_dir = {});
/// Reads, parses and validates a model file. Throws common::FieldError (path = the file name for I/O
/// and syntax errors, the JSON path otherwise).
[[nodiscard]] multibody::Robot loadModelFile(const std::string& file);

}  // namespace slipstep::io
