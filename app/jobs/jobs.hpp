#pragma once
/// \file
/// The use cases of slipstep, one function each, called alike by the CLI subcommands
/// (cli/cmd_*.cpp) and the service's methods (service/rpc_service.cpp). The front ends read
/// their inputs (flags and files, or request params) with slipstep::io, call one of these, and
/// write the result with io again; what a use case does is decided here once.
/// - plan:       planner::plan (one library call; both front ends call it directly)
/// - experiment: regulation::runExperiment (one library call)
/// - segment:    io::segmentToJson (terrain::segment and the candidates)
/// - execute, sweep, walk, campaign, envelope: below (each more than one call, or with threads).

#include <slipstep/common/stop_token.hpp>
#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/io/campaign_codec.hpp>
#include <slipstep/io/envelope_codec.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/walk_codec.hpp>
#include <slipstep/multibody/robot.hpp>
#include <slipstep/planner/planner.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <atomic>
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::app::jobs {

/// What a front end gives a long use case besides its input: a stop (the service's
/// $/cancelRequest, shutdown and time cap), progress and threads.
struct JobControl {
  common::StopToken stop;
  /// (done, total, what is being done); from the working thread, as often as the work allows
  /// (the front end throttles).
  std::function<void(std::size_t done, std::size_t total, std::string_view message)> progress;
  unsigned threads = 0;  ///< for the parts that use threads; 0: std::thread::hardware_concurrency()
};

// ---- execute ----------------------------------------------------------------------------------

/// The plant an execution runs on. MuJoCo is the default: the check of a plan is an engine the
/// controllers were not written alongside; the internal hybrid simulator stays available (it is
/// also the controllers' own model where they predict).
enum class Engine { mujoco, internal };
[[nodiscard]] std::optional<Engine> engineFromString(std::string_view name);
[[nodiscard]] std::string_view toString(Engine e);
/// The plant factory of \p engine for execution::executePlan (internal: empty, the executor's
/// home plant). MuJoCo records every \p record_dt seconds.
[[nodiscard]] execution::PlantFactory plantFactory(Engine engine, double record_dt = 1e-3);

struct ExecuteInput {
  io::PlanDocument plan;
  multibody::Robot robot;
  terrain::TerrainSpec terrain;
  bool corrections = true;  ///< the step-to-step corrections (false: fly the planned angles and lengths)
  /// The 4-link's stored gaits (io::gaitLibraryFor); null: every gait is optimised.
  std::shared_ptr<const execution::guo4::GaitLibrary> gait_library;
  Engine engine = Engine::mujoco;
  /// Set: plan, execute, replan. Before every flight but the first the robot replans from the
  /// apex it is on toward the plan's goal with the plan's planner options, seeing footholds up
  /// to this far ahead of the apex (m; infinity: the whole terrain). The plan must carry its
  /// goal and planner (plans written by slipstep plan do).
  std::optional<double> replan_horizon;
  /// s; > 0: keep the executed motion every this long (ExecutionResult::trajectory).
  double trajectory_dt = 0.0;
  /// What a step must keep to be within tolerance (the report's judgement; its drawing's lines).
  execution::ExecutionTolerance tolerance{};
  /// m, the 3-link's foot clearance in flight (ExecutorOptions::foot_clearance; 0: the plain
  /// profiles); the other robots ignore it.
  double foot_clearance = execution::ExecutorOptions{}.foot_clearance;
  /// The 4-link's executor (guo4::ExecutorSettings::controller); the other robots ignore it.
  execution::guo4::Controller guo_controller = execution::guo4::ExecutorSettings{}.controller;
};

/// The fastest trajectory a report keeps: the plants record every millisecond.
inline constexpr double kMaxTrajectoryRate = 1000.0;

/// The execution report of \p r (io::executionToJson), with its `trajectory`
/// (io::trajectoryToJson) when the input asked for one: the answer of the service's and
/// Python's `execute`.
[[nodiscard]] io::Json executionReport(const ExecuteInput& in, const execution::ExecutionResult& r);

/// The replanner of a closed-loop execution (execution::ExecutorOptions::replan): one planning
/// round (planner::planRound) from the robot's apex toward \p goal_x with footholds up to
/// apex.x + \p horizon, on a World built once. Returns no steps when the round finds none.
[[nodiscard]] execution::Replanner makeReplanner(const terrain::TerrainSpec& terrain, const dynamics::SlipParams& slip,
                                                 double goal_x, const planner::PlannerOptions& options, double horizon,
                                                 common::StopToken stop = {});

/// Executor options for a terrain: its forbidden stretches (segmentation) become the
/// forbidden footholds the report checks.
void setForbidden(const terrain::Terrain& terrain, execution::ExecutorOptions& options);

/// Runs the plan's steps on the robot over the terrain (execution::executePlan) on the
/// input's engine, with the corrections on or off and the terrain's forbidden footholds. Throws std::invalid_argument
/// for a model no executor supports (the message names the model's shape).
/// With \p control's stop set the run ends failed ("step i: cancelled") with the steps done.
[[nodiscard]] execution::ExecutionResult execute(const ExecuteInput& input, const JobControl& control = {});

// ---- sweep: regulation experiments over seeds x sigmas x targets -------------------------------

/// Runs every cell (order: sigma, then seed, then target; that is also the order of the
/// result) on `jobs` threads (0: std::thread::hardware_concurrency()). Each thread builds
/// its own terrain and Clearance, reused while consecutive cells share (seed, sigma); the
/// threads take whole terrains (all targets of one seed and sigma) when there are at least
/// 2 jobs of them, single cells otherwise. The result does not depend on `jobs`. `progress(done, total)` is called from the calling
/// thread about every `progress_interval_ms` and once at the end. Throws common::FieldError if a
/// cell's terrain cannot be generated.
[[nodiscard]] std::vector<io::SweepRun> sweep(
    const io::SweepRequest& req, unsigned jobs,
    const std::function<void(std::size_t done, std::size_t total)>& progress = {},
    int progress_interval_ms = 100);

// ---- walk: the 5-DOF biped (or the bipedal SLIP alone) over the walking template ---------------

/// Finds the SLIP fixed point, runs the walk on the request's robot and its SLIP reference
/// (and the basin when asked). Throws common::FieldError for a model that is not a two-legged
/// point-foot biped.
/// With \p control's stop set the walk ends early: the robot's run with fault "cancelled", the
/// parts not reached not run (the caller knows it stopped it).
[[nodiscard]] io::WalkRun walk(const io::WalkRequest& request, const JobControl& control = {});

// ---- campaign: plan-then-execute runs on seeded terrains (io/campaign_codec.hpp) ---------------

/// Whether a run succeeded by the campaign's rule, and if not what failed first.
struct CampaignVerdict {
  bool success = false;
  std::string stage;   ///< "plan", "execution" or "error"
  std::string reason;  ///< plan_partial, plan_infeasible, fault:<plant fault>, controller, forbidden_foothold,
                       ///< foothold_error, apex_height_error, steps_missing, goal_not_reached, error
  std::string detail;  ///< a sentence for a person
  int step = -1;       ///< the step it happened in (-1: none)
};

/// Judges an execution of a plan of \p planned_steps steps (the plan reached its goal) by
/// \p rule, from the errors the report measured per step: the earliest step with a forbidden
/// foothold, a foothold error above rule.foothold of l0 or (a step that took off) an apex
/// height error above rule.apex_height; a fault (the step it fell in: the steps before it took
/// off before it) when it came no later; else steps missing; else a success.
/// With \p goal_x finite, a run whose last foothold falls short of it (by more than
/// planner::kGoalTolerance) has not succeeded either ("goal_not_reached"; a replanning run makes
/// however many steps it needs, so only the goal tells).
[[nodiscard]] CampaignVerdict judgeExecution(std::size_t planned_steps, const execution::ExecutionResult& r,
                                             const io::CampaignSuccess& rule,
                                             double goal_x = -std::numeric_limits<double>::infinity());

/// One run of a campaign: generates its terrain, plans for the robot's model, executes the plan
/// (through the plan document, as the CLI would) on the campaign's engine and judges it by the
/// campaign's success rule. Returns its `slipstep.campaign_run/1` line; never throws for a run
/// that goes wrong (an exception becomes failure.stage "error" with its message). Every field
/// but `timing` is a function of the campaign and the key alone.
/// With \p keep, also the run's plan (slipstep.plan/1, its terrain inside; null when planning
/// failed) and its execution (none without a planned step), for looking into one run.
struct CampaignArtifacts {
  io::Json plan;
  std::optional<execution::ExecutionResult> execution;
};
/// \p stop reaches the run's plan and execution; a run it interrupted is not a run of the
/// campaign (the caller drops its line).
[[nodiscard]] io::Json runCampaignCase(const io::Campaign& c, const io::CampaignRunKey& k,
                                       CampaignArtifacts* keep = nullptr, common::StopToken stop = {});

/// The line of a run that was sent somewhere to run and did not come back with its own (a
/// task that raised, a worker lost for good: Python's Dask campaigns): failure stage and
/// reason "error" with \p detail, the identity fields as runCampaignCase writes them.
[[nodiscard]] io::Json campaignErrorLine(const io::Campaign& c, const io::CampaignRunKey& k, const std::string& detail);

/// Where a campaign's files go when no folder is named: out/campaigns/NAME.
[[nodiscard]] std::string defaultCampaignOut(const io::Campaign& c);

/// The runs file a shard appends to in \p out_dir: runs.jsonl, or runs.shard-I-of-N.jsonl.
[[nodiscard]] std::string campaignRunsFile(const std::string& out_dir, const io::Shard& shard);

/// Every run line in \p out_dir's runs*.jsonl files (sorted by name; lines in file order). A
/// torn last line (no newline: a run killed while writing) is cut from its file. Throws
/// common::FieldError at "--out" for a line that is not a run line or belongs to another
/// campaign (name or digest).
[[nodiscard]] std::vector<io::Json> readCampaignRuns(const std::string& out_dir, const io::Campaign& c);

/// The runs of \p shard that no runs file in \p out_dir holds yet (campaign order), with the
/// shard's size and how many are done; what runCampaign runs, and what a Dask campaign submits.
struct CampaignTodo {
  std::vector<io::CampaignRunKey> runs;
  std::size_t in_shard = 0, skipped = 0;
};
[[nodiscard]] CampaignTodo campaignTodo(const io::Campaign& c, const std::string& out_dir, const io::Shard& shard);

struct CampaignProgress {
  std::size_t done = 0, total = 0;  ///< runs of the shard finished (skipped ones included), in the shard
  std::size_t successes = 0;        ///< among the runs of this session
  std::size_t skipped = 0;          ///< finished before this session
  double elapsed_s = 0.0;
};

struct CampaignOptions {
  std::string out_dir;  ///< runs files (campaignRunsFile) and, from the front ends, the summary
  io::Shard shard;
  unsigned jobs = 1;    ///< threads, each running whole runs
  std::function<void(const CampaignProgress&)> progress;  ///< from the calling thread
  int progress_interval_ms = 200;
  /// Set: no new run starts, and the running ones stop (their lines are not written: a rerun
  /// redoes them).
  const std::atomic<bool>* stop = nullptr;
};

struct CampaignOutcome {
  std::size_t in_shard = 0, skipped = 0, ran = 0, successes = 0;
  bool stopped = false;  ///< the stop flag ended it before every run of the shard was done
  double wall_s = 0.0;
};

/// Runs the runs of the options' shard that no runs file in out_dir holds yet, on `jobs`
/// threads, appending each finished line to the shard's runs file (one whole line, flushed).
/// The lines do not depend on `jobs` or on sharding (but for `timing`); their order in the file
/// is the order they finished in.
CampaignOutcome runCampaign(const io::Campaign& c, const CampaignOptions& options);

/// The summary of every run line in \p out_dir (io::campaignSummary), written there as
/// summary.json, summary.csv and summary.svg; returns it.
io::Json writeCampaignSummary(const io::Campaign& c, const std::string& out_dir);

/// The campaign's outcome as JSON: {in_shard, skipped, ran, successes, stopped, wall_s}.
[[nodiscard]] io::Json toJson(const CampaignOutcome& o);

// ---- envelope: what a robot's executor tracks, swept in the plant (io/envelope_codec.hpp) ------

/// One cell's plan: lead_in symmetric jumps on flat ground, the test jump onto the cell's riser
/// leaving at its take-off length, lead_out symmetric jumps on the new level, all at the cell's
/// touch-down angle (the closed form, dynamics::), and the ground they are made for.
struct EnvelopePlan {
  std::vector<dynamics::Jump> steps;
  terrain::TerrainSpec terrain;
  std::optional<dynamics::SlipParams> slip;  ///< the model's template, angles and take-off lengths open
  double step_length = 0.0;  ///< the test jump's foothold minus the one before (or the start apex) [m]
  std::string infeasible;    ///< why the closed form has no such plan ("" when it has)
};
[[nodiscard]] EnvelopePlan envelopePlan(const io::EnvelopeSweep& s, const io::EnvelopeCell& c);

/// Plans one cell, executes it on the sweep's engine and judges it by the campaigns' rule
/// (judgeExecution). Never throws: an exception is the outcome "error".
[[nodiscard]] io::EnvelopeCellResult runEnvelopeCell(const io::EnvelopeSweep& s, const io::EnvelopeCell& c);

struct EnvelopeOptions {
  unsigned jobs = 1;  ///< threads, each running whole cells
  /// Set: every finished cell is appended to this file as one line (io::envelopeCellLine,
  /// flushed), and the cells a previous run left there are not run again (a torn last line is
  /// cut and its cell redone).
  std::string cells_file;
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< from the calling thread
  int progress_interval_ms = 200;
  const std::atomic<bool>* stop = nullptr;  ///< set: no new cell starts
};

/// Every cell of the sweep (io::envelopeCells order), on `jobs` threads; the result does not
/// depend on `jobs`. Stopped before the end: empty (an envelope is made of all its cells; with a
/// cells file, the finished ones are kept there for the next run). Throws common::FieldError at
/// "--output" for a cells file of another sweep or version.
[[nodiscard]] std::vector<io::EnvelopeCellResult> runEnvelopeSweep(const io::EnvelopeSweep& s, const EnvelopeOptions& o);

}  // namespace slipstep::app::jobs
