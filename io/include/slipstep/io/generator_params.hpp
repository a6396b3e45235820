#pragma once
/// \file
/// The terrain generators' parameters (terrain::GeneratorParams) as front ends see them: one
/// table of fields that both `slipstep terrain generate` (as --flags) and the experiment
/// requests (as a JSON `generator` object) are built from, so the two spell, document and
/// scope every parameter the same way.
///
/// JSON form: {"kind": "gaussian-steps", "seed": 14, "length": 60, "step": 0.6, "sigma": 0.3,
/// "lead_in": 2}. Keys are the GeneratorParams member names; the CLI flag is the key with
/// '-' for '_' (`lead_in` -> `--lead-in`). A key the kind does not read is refused.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <slipstep/terrain/generators.hpp>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

/// One parameter of terrain::GeneratorParams.
struct GeneratorField {
  using P = terrain::GeneratorParams;
  using Member = std::variant<double P::*, std::optional<double> P::*, int P::*,
                              std::uint64_t P::*, std::string P::*, std::vector<double> P::*>;
  std::string_view key;    ///< JSON key, = the member name
  /// One line for --help, with the unit. It does not name the kinds: `terrain generate KIND
  /// --help` shows only the fields KIND reads.
  std::string_view help;
  /// The generator kinds that read it; empty: every kind.
  std::vector<std::string_view> kinds;
  Member member;
  /// Kinds that read the field with a meaning of their own (`count`: steps for stairs, water
  /// intervals for water), and the help line for each; the others use `help`.
  std::vector<std::pair<std::string_view, std::string_view>> help_by_kind{};

  /// "--" + key with '-' for '_'.
  [[nodiscard]] std::string flag() const;
  /// True if generate(kind, ...) reads this field.
  [[nodiscard]] bool usedBy(std::string_view kind) const;
  /// The help line for `kind` (which must read the field).
  [[nodiscard]] std::string_view helpFor(std::string_view kind) const;
};

/// Every field of GeneratorParams, in the order `terrain generate KIND --help` lists them.
[[nodiscard]] const std::vector<GeneratorField>& generatorFields();

/// One line saying what terrain a kind (one of terrain::generatorKinds()) builds, for
/// `terrain generate --help`; empty for an unknown kind.
[[nodiscard]] std::string_view generatorKindHelp(std::string_view kind);

/// A generator request: the kind and its parameters.
struct GeneratorRequest {
  std::string kind;
  terrain::GeneratorParams params;
};

/// Reads a JSON `generator` object at `path` ("generator"): `kind` (required, one of
/// terrain::generatorKinds()) and the fields that kind reads, each type-checked (numbers
/// finite, count and seed integers, widths an array of numbers, direction a string). An
/// unknown key, or a key the kind does not read, is refused. Throws common::FieldError naming
/// `path.key` and the rule. Range rules (step > 0, ...) are the generator's: see
/// generateTerrain.
[[nodiscard]] GeneratorRequest readGenerator(const Json& j, const std::string& path);

/// terrain::generate, with its std::invalid_argument ("step: must be > 0, got 0") turned
/// into common::FieldError("<path>.step", "must be > 0, got 0").
[[nodiscard]] terrain::TerrainSpec generateTerrain(const GeneratorRequest& g,
                                                   const std::string& path);

/// The JSON form of a generator request, with only the fields its kind reads (unset rule
/// overrides omitted); readGenerator(generatorToJson(g)) == g for those fields.
[[nodiscard]] Json generatorToJson(const GeneratorRequest& g);

}  // namespace slipstep::io
