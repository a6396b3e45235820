#pragma once
/// \file
/// Deterministic-by-seed terrain generators: each returns a TerrainSpec that Terrain(spec)
/// accepts, starting at x = 0 with the ground at y = 0 (world frame: x forward, y up, metres).
///
/// Why our own random mapping: std::normal_distribution and std::uniform_real_distribution
/// are implementation-defined, so the same seed would give different terrains with different
/// standard libraries. The generators use the raw output of std::mt19937_64 (fully specified),
/// mapped to [0, 1) by (u >> 11) * 2^-53, and a Box-Muller transform of their own. (std::log,
/// std::cos and std::sqrt are used; IEEE sqrt is exact, log/cos agree across mainstream libms
/// to the last bit in practice but are not guaranteed to.)
///
/// Every parameter is checked; a bad one throws std::invalid_argument whose message starts
/// with the parameter's name and states the rule, e.g. "step: must be > 0, got 0".

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain {

/// Longest terrain any generator builds [m]; longer requests throw.
inline constexpr double kMaxGeneratedLength = 1e6;
/// Largest |grade| a ramp accepts [-] (keeps heights finite and meaningful).
inline constexpr double kMaxGrade = 1e3;
/// Most forbidden intervals (water) or holes (gaps) a generator places.
inline constexpr int kMaxGeneratedCount = 100'000;

/// The paper's rough terrain (Piovan-Byl VI.A): piecewise-constant heights drawn from
/// N(0, sigma^2), one per `step` metres, with vertical steps where the height changes.
/// Layout: flat at y = 0 on [0, lead_in], then pieces [lead_in + k*step, lead_in + (k+1)*step]
/// up to x = length; the last piece is shorter when (length - lead_in) is not a multiple of
/// step (a remainder below 1e-6 * step is absorbed into the previous piece).
struct GaussianStepsParams {
  double length = 50.0;  ///< total length [m], > lead_in, <= kMaxGeneratedLength
  double step = 0.6;     ///< length of one constant-height piece [m], > 0
  double sigma = 0.1;    ///< standard deviation of the heights [m], >= 0
  double lead_in = 2.0;  ///< flat start at height 0 [m], >= 0 (0: rough from x = 0)
  std::uint64_t seed = 1;
  /// The paper's rules: |y| >= 0.2 m forbidden, 0.1 m margin at height changes, no slope rule.
  Rules rules{.max_abs_height = 0.2, .edge_margin = 0.1};
};

enum class StairDirection { up, down };

/// A staircase: flat lead-in at 0, `count` risers of `rise` each followed by a tread of `run`,
/// the last tread continuing into a flat lead-out. Risers at x = lead_in + k*run,
/// k = 0..count-1; tread k at height +-(k+1)*rise. Total length lead_in + count*run + lead_out.
struct StairsParams {
  StairDirection direction = StairDirection::up;
  double rise = 0.15;     ///< height of one step [m], > 0
  double run = 0.6;       ///< depth of one tread [m], > 0
  int count = 5;          ///< number of steps, >= 1
  double lead_in = 2.0;   ///< flat before the first riser [m], >= 0
  double lead_out = 2.0;  ///< flat after the last tread [m], >= 0
  std::uint64_t seed = 1; ///< only names the terrain (the geometry is not random)
  Rules rules{.edge_margin = 0.1};
};

/// Flat ground at 0 with holes: lead_in, hole 0, spacing, hole 1, ..., lead_out. Each hole is
/// a dip of `depth` with vertical walls and also a forbidden interval labelled "gap" covering
/// exactly the hole.
struct GapsParams {
  std::vector<double> widths{0.5, 0.8, 1.0};  ///< hole widths in order [m], each > 0
  double spacing = 2.0;   ///< flat ground between consecutive holes [m], > 0
  double depth = 1.0;     ///< depth of the holes [m], > 0
  double lead_in = 2.0;   ///< flat before the first hole [m], >= 0
  double lead_out = 2.0;  ///< flat after the last hole [m], >= 0
  std::uint64_t seed = 1; ///< only names the terrain (the geometry is not random)
  Rules rules{.edge_margin = 0.1};
};

/// Flat at 0 on [0, lead_in], a straight slope dy/dx = grade over [lead_in, lead_in +
/// ramp_length], then flat at grade * ramp_length for lead_out. With the default max_slope
/// of 0.5 a ramp steeper than that is forbidden ground.
struct RampParams {
  double grade = 0.3;        ///< dy/dx of the slope [-], |grade| <= kMaxGrade (< 0: downhill)
  double ramp_length = 3.0;  ///< horizontal length of the slope [m], > 0
  double lead_in = 2.0;      ///< flat before the slope [m], >= 0
  double lead_out = 2.0;     ///< flat after the slope [m], >= 0
  std::uint64_t seed = 1;    ///< only names the terrain (the geometry is not random)
  Rules rules{.max_slope = 0.5, .edge_margin = 0.1};
};

/// Flat ground at 0 on [0, length] with `count` forbidden intervals labelled "water", widths
/// uniform in [width_min, width_max], placed uniformly at random (by seed) inside
/// [lead_in, length - lead_out] with at least min_gap of dry land between two of them.
/// The fit is checked with width_max for every interval, so whether parameters are accepted
/// does not depend on the seed.
struct WaterParams {
  double length = 50.0;    ///< total length [m], > 0
  int count = 5;           ///< number of water intervals, >= 0
  double width_min = 0.5;  ///< [m], > 0
  double width_max = 1.5;  ///< [m], >= width_min
  double min_gap = 0.5;    ///< dry land between two intervals [m], >= 0 (0: may touch)
  double lead_in = 2.0;    ///< dry start [m], >= 0
  double lead_out = 2.0;   ///< dry end [m], >= 0
  std::uint64_t seed = 1;
  Rules rules{.edge_margin = 0.1};
};

/// A random sequence (by seed) of gaussian-steps, stairs, gaps, ramp and water pieces, each
/// 4 to 12 m long, after a flat lead-in; the pieces are shifted in x to follow each other and
/// in y so the ground is continuous where one piece meets the next (within a piece, heights
/// change by vertical steps as that kind does). Stairs and ramps head back towards height 0,
/// so the ground does not drift far. The end (less than a piece) is flat; the terrain spans
/// exactly [0, length]. One rule set for the whole terrain: no height rule (pieces sit at
/// different levels), max_slope 0.5, edge_margin 0.1.
struct MixedParams {
  double length = 50.0;  ///< total length [m], > 0, <= kMaxGeneratedLength / 10
  double lead_in = 2.0;  ///< flat start at 0 [m], in [0, length]
  std::uint64_t seed = 1;
  Rules rules{.max_slope = 0.5, .edge_margin = 0.1};
};

[[nodiscard]] TerrainSpec generateGaussianSteps(const GaussianStepsParams& p);
[[nodiscard]] TerrainSpec generateStairs(const StairsParams& p);
[[nodiscard]] TerrainSpec generateGaps(const GapsParams& p);
[[nodiscard]] TerrainSpec generateRamp(const RampParams& p);
[[nodiscard]] TerrainSpec generateWater(const WaterParams& p);
[[nodiscard]] TerrainSpec generateMixed(const MixedParams& p);

/// Parameters for every kind at once, for front ends (CLI, service). Each kind reads only
/// the fields listed with it; the defaults equal the per-kind defaults.
struct GeneratorParams {
  std::uint64_t seed = 1;  ///< all kinds (random kinds draw from it; all are named by it)
  double length = 50.0;    ///< gaussian-steps, water, mixed: total length [m]
  double lead_in = 2.0;    ///< all kinds: flat start [m]
  double lead_out = 2.0;   ///< stairs, gaps, ramp, water: flat end [m]
  double step = 0.6;       ///< gaussian-steps: piece length [m]
  double sigma = 0.1;      ///< gaussian-steps: height standard deviation [m]
  std::string direction = "up";  ///< stairs: "up" or "down"
  double rise = 0.15;      ///< stairs: step height [m]
  double run = 0.6;        ///< stairs: tread depth [m]
  int count = 5;           ///< stairs: number of steps; water: number of intervals
  std::vector<double> widths{0.5, 0.8, 1.0};  ///< gaps: hole widths [m]
  double spacing = 2.0;    ///< gaps: flat ground between holes [m]
  double depth = 1.0;      ///< gaps: hole depth [m]
  double grade = 0.3;      ///< ramp: dy/dx [-]
  double ramp_length = 3.0;  ///< ramp: horizontal length of the slope [m]
  double width_min = 0.5;  ///< water: narrowest interval [m]
  double width_max = 1.5;  ///< water: widest interval [m]
  double min_gap = 0.5;    ///< water: least dry land between intervals [m]
  /// Rule overrides; unset: the kind's default rule (see the per-kind structs).
  std::optional<double> max_abs_height;  ///< [m]
  std::optional<double> max_slope;       ///< [-]
  std::optional<double> edge_margin;     ///< [m]
};

/// Builds a terrain of the named kind (one of generatorKinds()). Throws std::invalid_argument
/// naming the parameter and the rule; an unknown kind gives
/// "kind: unknown 'foo'; expected one of gaussian-steps, stairs, gaps, ramp, water, mixed".
[[nodiscard]] TerrainSpec generate(std::string_view kind, const GeneratorParams& params);

/// The kinds generate() knows, in a fixed order.
[[nodiscard]] std::vector<std::string_view> generatorKinds();

}  // namespace slipstep::terrain
