#pragma once
/// \file
/// Execution campaigns: many plan-then-execute runs on seeded terrains that are not in the
/// repository, to measure out of sample whether plans survive the robot.
///
/// - The campaign `slipstep.campaign/1` (read by readCampaign): robots, each with its start,
///   goal, planner options, roughness values and terrain families; seeds; the engine; what
///   counts as a success. Formats: data/campaigns/README.md.
/// - Its runs (campaignRuns): one per robot x family x roughness x seed, in that order, each
///   named by a stable id "robot/family/roughness/seed".
/// - One run's terrain and plan request (campaignTerrain, campaignPlanRequest): the run is a
///   pure function of the campaign and its key.
/// - Each finished run is one JSON line `slipstep.campaign_run/1` (written by app/jobs); the
///   summary `slipstep.campaign_summary/1` (campaignSummary, campaignSummaryCsv) is computed from
///   those lines alone, so shards written on different machines are summarised by concatenating
///   their files.
///
/// Readers are strict: an unknown field (other than one starting with '_') or a wrong type is a
/// common::FieldError naming the field's JSON path and the rule.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/multibody/robot.hpp>
#include <slipstep/terrain/generators.hpp>

#include <slipstep/io/generator_params.hpp>
#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kCampaignFormat = "slipstep.campaign/1";
inline constexpr const char* kCampaignRunFormat = "slipstep.campaign_run/1";
inline constexpr const char* kCampaignSummaryFormat = "slipstep.campaign_summary/1";
/// The most runs one campaign may hold (robots x families x roughness values x seeds).
inline constexpr std::size_t kMaxCampaignRuns = 100'000;

/// A terrain family: a gaussian-steps generator (its sigma and seed are the run's roughness
/// and seed) with, optionally, forbidden stretches of water laid over it (the water generator's
/// intervals for the same seed and length).
struct CampaignFamily {
  std::string name;
  GeneratorRequest generator;
  std::optional<terrain::WaterParams> water;
};

/// A target a robot's runs must meet: at least `rate_at_least` of its runs at roughness up to
/// `roughness_at_most` succeed (the summary checks it; nothing else does).
struct CampaignTarget {
  double roughness_at_most = 0.0;  ///< m
  double rate_at_least = 0.0;      ///< in [0, 1]
};

/// One robot of a campaign and the ground it is sent over.
struct CampaignRobot {
  std::string name;        ///< the model's name (the run ids' first part)
  std::string model_file;  ///< resolved path of the slipstep.model/1 file
  std::shared_ptr<const multibody::Robot> robot;  ///< read from model_file
  /// The 4-link's stored gaits (gaitLibraryFor: the model's default library); null otherwise.
  std::shared_ptr<const execution::guo4::GaitLibrary> gaits;
  Json start;    ///< the plan request's `start` ({"apex": {x, y, vx}})
  double goal_x = 0.0;  ///< m
  Json planner;  ///< the plan request's `planner` object (checked when the campaign is read)
  std::vector<double> roughness;  ///< m, the gaussian steps' sigma values
  std::vector<CampaignFamily> families;
  std::vector<CampaignTarget> targets;
};

/// What a run must achieve to count as a success (besides reaching the goal with no fault and
/// every foothold allowed): relative errors on every step.
struct CampaignSuccess {
  double foothold = 0.02;     ///< |foothold error| / l0
  double apex_height = 0.03;  ///< |apex height error| / planned apex height
};

struct Campaign {
  std::string name;
  std::string engine = "mujoco";  ///< "mujoco" | "internal"
  bool corrections = true;        ///< the executors' step-to-step corrections
  /// Set: plan, execute, replan: the robot replans at every apex, seeing this far ahead (m;
  /// infinity: the whole terrain). Absent: the plan made at the start is executed as it is.
  std::optional<double> replan_horizon;
  std::uint64_t seed_first = 1;
  int seed_count = 20;
  CampaignSuccess success;
  std::vector<CampaignRobot> robots;
  /// FNV-1a of the campaign document and of every model and gait file it reads (hex): each run
  /// line carries it, and resuming refuses lines written by another campaign.
  std::string digest;
};

/// Reads a campaign. `base_dir` resolves relative model paths ("" for the working directory).
/// Every family's generator and water overlay is tried once (seed 1, the largest roughness),
/// so a parameter no terrain can be built with is refused here, not in the middle of a run.
[[nodiscard]] Campaign readCampaign(const Json& j, const std::string& base_dir);

/// A run: indices into the campaign, its roughness and seed, and its id.
struct CampaignRunKey {
  std::size_t index = 0;  ///< position in campaignRuns
  int robot = 0, family = 0;
  double roughness = 0.0;
  std::uint64_t seed = 0;
  std::string id;  ///< "robot/family/roughness/seed", roughness in metres as %.6g
};

/// Every run, ordered robot, family, roughness, seed.
[[nodiscard]] std::vector<CampaignRunKey> campaignRuns(const Campaign& c);

/// The terrain of a run (deterministic by its key).
[[nodiscard]] terrain::TerrainSpec campaignTerrain(const Campaign& c, const CampaignRunKey& k);

/// The plan request of a run over \p terrain (the run's terrain): the robot's model, start, goal
/// and planner options, read by readPlanRequest.
[[nodiscard]] Json campaignPlanRequest(const Campaign& c, const CampaignRunKey& k, const terrain::TerrainSpec& terrain);

/// Shard `index` of `count` (0 <= index < count): the runs whose position modulo count is index.
struct Shard {
  int index = 0;
  int count = 1;
};
/// Reads "i/N" (0 <= i < N <= 10000); common::FieldError at `field` otherwise.
[[nodiscard]] Shard readShard(const std::string& text, const std::string& field);

/// The summary of the run lines \p runs of campaign \p c (other lines ignored; a run id found
/// twice counts once, the later line): per robot, family and roughness the runs, successes,
/// the success rate, plan outcomes, failure reasons and the percentiles (50, 90, max) of the
/// executed runs' foothold, apex height and apex speed errors; per robot the runs per minute
/// (60 / mean wall time of a run, one thread) and the memory high-water mark read after the
/// runs. `missing` lists the runs not yet in \p runs.
[[nodiscard]] Json campaignSummary(const Campaign& c, const std::vector<Json>& runs);

/// The summary's rows as CSV: robot, family, roughness, runs, successes, rate, then the
/// failure counts per reason and the error percentiles.
[[nodiscard]] std::string campaignSummaryCsv(const Json& summary);

}  // namespace slipstep::io
