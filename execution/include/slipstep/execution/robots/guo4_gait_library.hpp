#pragma once
/// \file
/// A library of stored Guo 4-link gaits: optimised once (scripts/regenerate-gaits.sh), stored
/// as their decision variables (data/gaits/, read and written by io/src/gait_codec.*), and
/// rebuilt in any process by re-simulation (rebuildGait) instead of re-optimised.
///
/// Why this is exact. A gait is a deterministic function of the model it is optimised on, its
/// GaitParams and its ShootingOptions; the optimiser's result is computed from the final
/// decision variables and NLopt's outcome alone (guo_hopper.cpp, finishPhase). So the stored
/// variables, written with 17 significant digits (they read back to the same doubles), rebuild
/// the very gait the optimisation returned, bit for bit, in the same build. A library is plain
/// data: no JSON here (the execution library does not read files).
///
/// The key (gaitKey), one line, stable:
///
///     guo-gait/1 model=<16 hex> options=<16 hex> step_length=<Ls> step_height=<h> speed=<Vx>
///
/// - model: FNV-1a 64 of modelDescription(model), every number of the ModelSpec the optimiser
///   and the simulator read (links with their joints, masses, inertias, CoMs, limits and angle
///   conventions; points; contacts with their sole lengths; gravity; the base), not its name.
///   The executor's model is the relaxed one (executionModel: the sole lengthened), so the
///   sole extension is in this hash;
/// - options: FNV-1a 64 of optionsDescription(params, options), every scalar of the shooting
///   options (intervals, substeps, tolerances, margins, the (28) and (30) switches, levelling
///   gains...; not the warm starts) and of the params other than the three commands (postures,
///   gamma, kx, ky, mu, F_y,max, trunk range);
/// - the commands Ls, h, Vx (m, m, m/s) in the shortest form that reads back to the same double.
/// Any other model, setting or command gives another key: the library misses and the gait is
/// optimised as without a library. Numbers in the descriptions are written in that shortest
/// exact form too, so a change in the 17th digit changes the key.
///
/// What an entry holds: the executor's gait for its key (guo_executor.hpp: the nominal command,
/// Ls 0.25 m with h = 0, is optimiseGait's cold result; any other command is warm started
/// from the nominal gait of its speed, and solved cold only when that fails). What it cannot
/// detect: a change of the optimiser's code itself (a new algorithm reaches other torques from
/// the same inputs); tests/execution's one cold optimisation compares a fresh solve with the
/// stored gait for that.

#include <slipstep/multibody/model.hpp>
#include <slipstep/execution/robots/guo4_gait.hpp>

#include <cstdint>
#include <map>
#include <string>

namespace slipstep::execution::guo4 {

/// The canonical text of everything in \p model that a gait depends on (see the file comment).
[[nodiscard]] std::string modelDescription(const multibody::Model& model);
/// The canonical text of \p options (but the warm starts) and of \p params but its commands.
[[nodiscard]] std::string optionsDescription(const GaitParams& params, const ShootingOptions& options);
/// 64-bit FNV-1a of \p text.
[[nodiscard]] std::uint64_t fnv1a64(const std::string& text);
/// The key of optimiseGait(model, params, options) as the file comment gives it.
[[nodiscard]] std::string gaitKey(const multibody::Model& model, const GaitParams& params, const ShootingOptions& options);

/// Stored gaits: key -> decisions. A value type; share it read-only (ExecutorSettings::gait_library).
struct GaitLibrary {
  std::map<std::string, GaitDecisions> gaits;
  /// The stored decisions for \p key, or nullptr.
  [[nodiscard]] const GaitDecisions* find(const std::string& key) const {
    const auto it = gaits.find(key);
    return it == gaits.end() ? nullptr : &it->second;
  }
};

}  // namespace slipstep::execution::guo4
