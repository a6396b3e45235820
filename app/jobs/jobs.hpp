#pragma once
/// \file
/// The use cases of slipstep, one function each, called alike by the CLI subcommands
/// (cli/cmd_*.cpp) and the service's methods (service/rpc_service.cpp). The front ends read
/// their inputs (flags and files, or request params) with slipstep::io, call one of these, and
/// write the result with io again; what a use case does is decided here once.
/// - plan:       planner::plan (one library call; both front ends call it directly)
/// - experiment: regulation::runExperiment (one library call)
/// - segment:    io::segmentToJson (terrain::segment and the candidates)
/// - execute, sweep, walk: below (each more than one call, or with threads).

#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/io/execution_codec.hpp>
#include <slipstep/io/experiment_codec.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/walk_codec.hpp>
#include <slipstep/multibody/robot.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace slipstep::app::jobs {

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
};

/// Executor options for a terrain: its forbidden stretches (segmentation) become the
/// forbidden footholds the report checks.
void setForbidden(const terrain::Terrain& terrain, execution::ExecutorOptions& options);

/// Runs the plan's steps on the robot over the terrain (execution::executePlan) on the
/// input's engine, with the corrections on or off and the terrain's forbidden footholds. Throws std::invalid_argument
/// for a model no executor supports (the message names the model's shape).
[[nodiscard]] execution::ExecutionResult execute(const ExecuteInput& input);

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
[[nodiscard]] io::WalkRun walk(const io::WalkRequest& request);

}  // namespace slipstep::app::jobs
