#pragma once
/// \file
/// JSON and CSV for the regulation experiments (issue 6; Piovan-Byl V.B, VI.B, Figs 7-8):
/// the experiment request, the `slipstep.experiment/1` result, the sweep request
/// (`slipstep.sweep/1`), the sweep itself (a thread pool over runExperiment) and its
/// `slipstep.sweep_summary/1` table. Formats: data/experiments/README.md.
///
/// Readers are strict: an unknown field (other than one starting with '_', a comment) or a
/// wrong type is a common::FieldError naming the field's JSON path and the rule.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/regulation/regulation.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <slipstep/io/generator_params.hpp>
#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kExperimentRequestFormat = "slipstep.experiment_request/1";
inline constexpr const char* kExperimentFormat = "slipstep.experiment/1";
inline constexpr const char* kSweepFormat = "slipstep.sweep/1";
inline constexpr const char* kSweepSummaryFormat = "slipstep.sweep_summary/1";
/// Most cells (targets x seeds x sigmas) a sweep may have.
inline constexpr std::size_t kMaxSweepCells = 1'000'000;

/// Where an experiment's terrain came from, for the result's record.
struct TerrainSource {
  enum class Kind { inline_document, file, generator };
  Kind kind = Kind::inline_document;
  std::string file;                          ///< kind == file: the resolved path
  std::optional<GeneratorRequest> generator;  ///< kind == generator
};

/// An experiment request, read and checked.
struct ExperimentRequest {
  regulation::RegulationTarget kind = regulation::RegulationTarget::speed;
  /// The `slip` object; absent: planner::paperRegulationSlip() (the paper's Figs 7-8).
  dynamics::SlipSpec slip = regulation::paperRegulationSlip();
  terrain::TerrainSpec terrain;  ///< validated (terrain::Terrain accepts it)
  TerrainSource source;
  regulation::ExperimentSpec spec;  ///< start, alpha_td, kind, target, steps, options
};

/// Reads `slipstep experiment speed|height REQUEST.json`. `kind` is the subcommand's; a
/// `regulate` field, if present, must agree. `base_dir` resolves a relative terrain_file
/// ("" for the working directory). Fields:
///   format?  "slipstep.experiment_request/1"     regulate?  "speed" | "height"
///   slip?    contract slip object                terrain | terrain_file | generator (one)
///   start    {"apex": {"x", "y", "vx"}}           alpha_td  touch-down angle [rad]
///   target   vx_d [m/s] or delta_y_d [m], > 0    steps?    integer in [1, 100000], def. 10
///   options? {check_body_clearance, check_leg_clearance (bools), tolerance,
///             max_contact_distance, initial_sensed_ground (numbers), stance_samples (int)}
/// Throws common::FieldError naming the field (an inline terrain's errors with its path,
/// `terrain.profile[3][0]`).
[[nodiscard]] ExperimentRequest readExperimentRequest(const Json& j,
                                                      regulation::RegulationTarget kind,
                                                      const std::string& base_dir);

/// The `slipstep.experiment/1` document: format, regulate, status ("completed"/"failed"),
/// failure, message, target, steps_to_target (null if never), reached, held,
/// worst_error_after_reach, the request echoed (slip, terrain record, start, alpha_td,
/// steps_requested, options), steps (contract step objects plus index, target, achieved,
/// error, reachable, on_target, reachable_range, sensed_ground, real_ground, ground_error,
/// predicted_foothold_x, foot_on_riser) and failed_step (null when completed).
[[nodiscard]] Json experimentToJson(const ExperimentRequest& req,
                                    const regulation::ExperimentResult& res);

/// One CSV header line and one row per completed step (the failed step is not a row).
[[nodiscard]] std::string experimentToCsv(const ExperimentRequest& req,
                                          const regulation::ExperimentResult& res);

/// True if the run met its target and held it: completed, steps_to_target >= 1, held.
[[nodiscard]] bool experimentSucceeded(const regulation::ExperimentResult& res);

// ---- sweeps ------------------------------------------------------------------------------

/// A sweep: the experiment request's fields except target and the terrain (a `generator`
/// is required: each cell generates its own terrain), plus `regulate` (required),
/// `targets` (numbers), `seeds` (integers; absent: [generator.seed]) and `sigmas`
/// (numbers >= 0, gaussian-steps only; absent: [generator.sigma]). A generator may not set
/// seed (resp. sigma) when seeds (resp. sigmas) is given.
struct SweepRequest {
  ExperimentRequest base;  ///< terrain empty; spec.target unused
  GeneratorRequest generator;
  std::vector<double> targets;
  std::vector<std::uint64_t> seeds;
  std::vector<double> sigmas;
  [[nodiscard]] std::size_t cells() const { return targets.size() * seeds.size() * sigmas.size(); }
};

[[nodiscard]] SweepRequest readSweepRequest(const Json& j, const std::string& base_dir);

/// One cell's outcome (what the summary needs; the steps are not kept).
struct SweepRun {
  double target = 0.0, sigma = 0.0;
  std::uint64_t seed = 0;
  regulation::ExperimentStatus status = regulation::ExperimentStatus::completed;
  regulation::ExperimentFailure failure = regulation::ExperimentFailure::none;
  std::string message;
  int steps_run = 0;
  int steps_to_target = -1;
  bool held = false;
  double worst_error_after_reach = 0.0;
  [[nodiscard]] bool success() const {
    return status == regulation::ExperimentStatus::completed && steps_to_target >= 1 && held;
  }
};

/// The terrain of one sweep cell: generated and validated (common::FieldError naming `generator`).
[[nodiscard]] terrain::TerrainSpec generatedTerrain(const GeneratorRequest& generator);

/// One row of the summary table: the runs of one (target, sigma) over all seeds.
struct SweepSummaryRow {
  double target = 0.0, sigma = 0.0;
  int runs = 0, completed = 0, reached = 0, held = 0, succeeded = 0;
  double success_rate = 0.0;  ///< succeeded / runs
  /// Over the runs that reached the target (unset if none).
  std::optional<double> mean_steps_to_target;
  std::optional<int> max_steps_to_target;
  std::optional<double> worst_error_after_reach;
  std::vector<std::pair<std::string, int>> failures;  ///< failure name -> count, by name
};

/// Rows ordered by target, then sigma (the request's orders).
[[nodiscard]] std::vector<SweepSummaryRow> summarizeSweep(const SweepRequest& req,
                                                          const std::vector<SweepRun>& runs);

/// `slipstep.sweep_summary/1`: format, regulate, the grid, the fixed request fields,
/// summary (rows) and runs (one per cell). No timings: the document depends only on the
/// request.
[[nodiscard]] Json sweepToJson(const SweepRequest& req, const std::vector<SweepRun>& runs);
/// The summary table as CSV: a header and one row per (target, sigma).
[[nodiscard]] std::string sweepToCsv(const SweepRequest& req, const std::vector<SweepRun>& runs);

}  // namespace slipstep::io
