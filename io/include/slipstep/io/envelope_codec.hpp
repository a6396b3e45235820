#pragma once
/// \file
/// Planning envelopes measured in a plant: what a robot's executor can track, swept over
/// touch-down angle, apex height and speed, step height and take-off length, on flat and
/// stepped ground (slipstep envelope, app/jobs).
///
/// - The sweep `slipstep.envelope_sweep/1` (readEnvelopeSweep): the model, the engine, the grid
///   and the rule a cell must meet (the campaigns' rule: no fault, every step run, footholds
///   within `success.foothold` of l0, apex heights within `success.apex_height`), and the share
///   of cells at a grid value that must succeed for the value to be inside (`accept`).
/// - One cell (envelopeCells): a plan of lead_in + 1 + lead_out jumps at the cell's touch-down
///   angle from the cell's apex: symmetric jumps on flat ground, then the test jump onto a riser
///   of the cell's step height, leaving at the cell's take-off length, then symmetric jumps on
///   the new level. The plan is made by the closed form (dynamics::), not by the planner, so the
///   sweep reaches past the envelope it measures.
/// - The envelope `slipstep.envelope/1` (envelopeToJson, readEnvelopeFile): every cell's outcome,
///   the largest box of the grid that tracks (envelopeBounds), the share of successes per grid
///   value of every axis within it, and the bounds it gives: the
///   touch-down angles and take-off lengths the planner keeps for the robot (the model file
///   names its envelope: `planning_envelope`), and the apex heights, speeds and step heights
///   measured alongside (reported; the planner has no bound of its own for them).
/// Readers are strict (unknown fields and wrong types are common::FieldError naming the field).

#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/io/campaign_codec.hpp>
#include <slipstep/io/json_codec.hpp>
#include <slipstep/multibody/robot.hpp>

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace slipstep::io {

inline constexpr const char* kEnvelopeSweepFormat = "slipstep.envelope_sweep/1";
inline constexpr const char* kEnvelopeFormat = "slipstep.envelope/1";
inline constexpr const char* kEnvelopeCellFormat = "slipstep.envelope_cell/1";
/// The most cells one sweep may hold (the product of its axes' lengths).
inline constexpr std::size_t kMaxEnvelopeCells = 20'000;
/// The most boxes (a range of consecutive values on every axis) envelopeBounds may search: the
/// product over the axes of n (n + 1) / 2.
inline constexpr std::size_t kMaxEnvelopeBoxes = 2'000'000;

struct EnvelopeSweep {
  std::string name;
  std::string model_file;  ///< resolved path of the slipstep.model/1 file
  std::shared_ptr<const multibody::Robot> robot;
  std::shared_ptr<const execution::guo4::GaitLibrary> gaits;  ///< the 4-link's stored gaits, or null
  std::string engine = "mujoco";
  std::vector<double> alpha_td;     ///< rad
  std::vector<double> apex_height;  ///< m above the ground the robot starts on
  std::vector<double> speed;        ///< m/s
  std::vector<double> step_height;  ///< m, the riser the test jump lands on (< 0: down)
  std::vector<double> l_to;         ///< the test jump's take-off length, as a factor of l0
  int lead_in = 2;                  ///< symmetric jumps on flat ground before the test jump
  int lead_out = 2;                 ///< symmetric jumps on the new level after it
  CampaignSuccess success;
  double accept = 0.9;  ///< share of a grid value's cells that must succeed, (0, 1]
  /// FNV-1a of the sweep document and the model document without its `planning_envelope`
  /// (hex): an envelope says what it measured.
  std::string digest;
  Json document;  ///< the sweep as read (copied into the envelope)
};

/// Reads a sweep; `base_dir` resolves a relative model path.
[[nodiscard]] EnvelopeSweep readEnvelopeSweep(const Json& j, const std::string& base_dir);

/// One cell of a sweep: its grid indices and values.
struct EnvelopeCell {
  std::size_t index = 0;
  double alpha_td = 0.0, apex_height = 0.0, speed = 0.0, step_height = 0.0, l_to = 1.0;
};

/// Every cell (order: alpha_td, apex height, speed, step height, take-off length; the last
/// varies fastest).
[[nodiscard]] std::vector<EnvelopeCell> envelopeCells(const EnvelopeSweep& s);

/// What happened to one cell.
struct EnvelopeCellResult {
  EnvelopeCell cell;
  /// "success", "infeasible" (the closed form has no such jump: not counted), or the campaigns'
  /// failure reasons (fault:<reason>, controller, foothold_error, apex_height_error, steps_missing,
  /// forbidden_foothold, error).
  std::string outcome;
  int step = -1;  ///< the step it failed in (-1: none)
  double foothold_error = 0.0, apex_height_error = 0.0;  ///< maxima over the steps run (relative)
  double step_length = 0.0;  ///< the test jump's foothold minus the one before [m]
  std::string detail;        ///< for the outcome "error": the exception's message (written as `detail`)
};

/// The bounds the cells give: the largest box of the grid (a range of consecutive values on
/// every axis; largest by its number of cells; on ties the one with the most touch-down angles,
/// then the lowest grid indices axis by axis) in which every grid value of every axis has
/// feasible cells and at least `accept` of them succeed. Empty (no alpha_td): no box qualifies,
/// not even one cell. Throws std::invalid_argument unless \p cells are the sweep's grid in
/// envelopeCells order.
struct EnvelopeBounds {
  std::optional<std::pair<double, double>> alpha_td;     ///< rad
  std::optional<std::pair<double, double>> l_to;         ///< m (factors times l0)
  std::optional<std::pair<double, double>> apex_height;  ///< m
  std::optional<std::pair<double, double>> speed;        ///< m/s
  std::optional<std::pair<double, double>> step_height;  ///< m
  std::optional<std::pair<double, double>> step_length;  ///< m, over the successful cells in the box
  std::array<std::size_t, 5> box_lo{}, box_hi{};         ///< grid indices (axes in cell order)
};
/// The number of boxes of the sweep's grid (at most kMaxEnvelopeBoxes for a sweep read).
[[nodiscard]] std::size_t envelopeBoxCount(const EnvelopeSweep& s);
[[nodiscard]] EnvelopeBounds envelopeBounds(const EnvelopeSweep& s, const std::vector<EnvelopeCellResult>& cells);

/// One finished cell as a line of a sweep's cells file (`slipstep.envelope_cell/1`: the cell as
/// in the envelope's `cells`, with the sweep's name and digest and the cell's index), so that a
/// stopped sweep goes on from where it was.
[[nodiscard]] Json envelopeCellLine(const EnvelopeSweep& s, const EnvelopeCellResult& r);
/// The cell of a cells-file line. Throws common::FieldError at \p where for a line that is not
/// a cell line, was written by another sweep or another version of it (name or digest), or whose
/// cell is not the grid's.
[[nodiscard]] EnvelopeCellResult envelopeCellFromLine(const EnvelopeSweep& s, const Json& j, const std::string& where);

/// The envelope document: sweep, engine {name, version}, cells, per-axis shares, bounds, and
/// `planning` {alpha_td, l_to} (null when the measured envelope is empty).
[[nodiscard]] Json envelopeToJson(const EnvelopeSweep& s, const std::string& engine_version,
                                  const std::vector<EnvelopeCellResult>& cells);

/// FNV-1a (hex) of a sweep document and a model document without its `planning_envelope`.
[[nodiscard]] std::string envelopeDigest(const Json& sweep, Json model);

/// Reads the `planning` part of an envelope file for the model \p model_document (as parsed)
/// named \p model_name (multibody::MeasuredEnvelope): strict, measured for a model of that
/// name, and its digest that of its own sweep and this model (a model changed since it was
/// measured is refused, naming the fix). Throws common::FieldError at `field` naming the file
/// and the envelope's path for I/O, syntax or content errors.
[[nodiscard]] multibody::MeasuredEnvelope readEnvelopeFile(const std::string& file, const Json& model_document,
                                                           const std::string& model_name, const std::string& field);

}  // namespace slipstep::io
