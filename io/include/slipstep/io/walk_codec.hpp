#pragma once
/// \file
/// Walking experiments of the 5-DOF biped on the bipedal SLIP (issue 9; Garofalo-Ott section V,
/// Figs 7-14): the request `slipstep.walk_request/1`, the run (the robot under one of the two
/// controllers, or the SLIP template alone, plus the SLIP from the same start as the reference),
/// the result `slipstep.walk/1`, a CSV of the samples and an SVG of CoM height, virtual spring
/// forces, energy and the Poincare section. Formats: data/walks/README.md.
///
/// Readers are strict: an unknown field (other than one starting with '_', a comment) or a
/// wrong type is a common::FieldError naming the field's JSON path and the rule.

#include <optional>
#include <string>

#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/bipedal_slip/bipedal_slip_sim.hpp>
#include <slipstep/bipedal_slip/vlo_map.hpp>
#include <slipstep/execution/robots/garofalo5_walk.hpp>
#include <slipstep/multibody/robot.hpp>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kWalkRequestFormat = "slipstep.walk_request/1";
inline constexpr const char* kWalkFormat = "slipstep.walk/1";
/// Longest walk a request may ask for (steps; the simulated time is bounded by t_max).
inline constexpr int kMaxWalkSteps = 1000;
/// Return-map iterations of a basin (cells x max_steps; each a few ms of integration at most).
inline constexpr double kMaxBasinIterations = 2e5;

/// A walk request, read and checked.
struct WalkRequest {
  /// "slip": the template alone (no model needed); otherwise the robot under `options.controller`.
  bool template_only = false;
  std::string model_file;  ///< resolved path ("" when template_only and no model given)
  /// The model read from model_file (absent when template_only and no model given).
  std::optional<multibody::Robot> robot;
  bipedal_slip::BipedalSlipParams slip;  ///< the model's template (or Table I), with the request's overrides
  execution::garofalo5::WalkOptions options;
  double touchdown_loss = 0.0;  ///< template only: the stand-in for the robot's impact loss
  /// Template only: also map the basin of attraction of the SLIP's fixed point over this grid.
  std::optional<bipedal_slip::VloBasinGrid> basin;
  bipedal_slip::VloBasinOptions basin_options;
};

/// Reads a walk request. `base_dir` resolves a relative model path ("" for the working
/// directory). Fields (all optional but `model` for a robot run):
///   format "slipstep.walk_request/1"   model  path of a slipstep.model/1 file (the biped)
///   controller "feedback_linearisation" | "multi_priority" | "slip"   (default the first)
///   k_E [1/s] >= 0     energy_desired [J] > 0     steps [1, 1000]     t_max (0, 600] s
///   slip {mass, l0, k, angle_of_attack, energy}   overrides of the model's SLIP template
///   start {height, velocity_angle}   the VLO start (default: the SLIP's fixed point)
///   pushes [{t_start, duration, force: [fx, fy]}]  on the trunk CoM, at most 100
///   record_dt [1e-4, 0.1] s   dt (0, 0.01] s   mu > 0 or null (no friction check)
///   touchdown_loss [0, 1)   (template only)
///   basin {height_min, height_max, angle_min, angle_max, n_height, n_angle, max_steps,
///          tolerance}   (template only) the fixed point's basin over a grid of the section
[[nodiscard]] WalkRequest readWalkRequest(const Json& j, const std::string& base_dir);

/// A finished walk: what the request asked, the SLIP's fixed point and the runs.
struct WalkRun {
  WalkRequest request;
  std::string model_name;  ///< "" for the template
  bipedal_slip::VloFixedPoint slip_fixed_point;
  bipedal_slip::VloPoint start;  ///< the VLO the runs start from
  std::optional<execution::garofalo5::WalkResult> robot;  ///< absent for the template
  /// The SLIP from the same start: the run itself for the template, the reference otherwise
  /// (no loss, same k_E, as long as the robot's run).
  bipedal_slip::SlipSimulation slip;
  std::optional<bipedal_slip::VloBasin> basin;  ///< when the request asked for it
};

/// True if the walk ended without a fault with all its steps (or its time) done.
[[nodiscard]] bool walkSucceeded(const WalkRun& run);

/// The `slipstep.walk/1` document (no samples: those are the CSV's).
[[nodiscard]] Json walkToJson(const WalkRun& run);

/// One header line and one row per sample of the run (robot or template).
[[nodiscard]] std::string walkToCsv(const WalkRun& run);

}  // namespace slipstep::io
