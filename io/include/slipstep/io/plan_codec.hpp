#pragma once
/// \file
/// JSON for planning: the plan request (contract: "Plan request") and `slipstep.plan/1`.

#include <filesystem>
#include <list>
#include <mutex>
#include <optional>
#include <string>

#include <slipstep/planner/problem.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <slipstep/io/json_codec.hpp>

namespace slipstep::io {

inline constexpr const char* kPlanFormat = "slipstep.plan/1";

/// Terrain files kept by a long-running service while they are unchanged: a robot sends
/// the same terrain file with request after request, and reading and validating it again
/// each time was a tenth of a Fig 6 plan. An entry is used only while the file's size and
/// modification time are still those it was read with (stat on every use). At most
/// `entries` files and `points` profile points are kept; the least recently used go first.
/// Thread-safe.
class TerrainFileCache {
 public:
  explicit TerrainFileCache(std::size_t entries = 8, std::size_t points = 2'000'000);
  /// The validated terrain in `path` (io::loadTerrainFile's errors when it is not).
  [[nodiscard]] terrain::TerrainSpec load(const std::string& path);
  [[nodiscard]] std::size_t hits() const;

 private:
  struct Entry {
    std::string path;
    std::uintmax_t size = 0;
    std::filesystem::file_time_type mtime;
    terrain::TerrainSpec spec;
  };
  mutable std::mutex mutex_;
  std::list<Entry> entries_;  // most recently used first
  std::size_t max_entries_, max_points_;
  std::size_t hits_ = 0;
};

/// Reads a plan request. `model` (a `slipstep.model/1` file, relative paths like terrain_file)
/// replaces `slip` with the model's SLIP template (slipForModel in execution_codec.hpp).
/// `base_dir` resolves a relative `terrain_file` (the request file's
/// folder; "" for the working directory); `cache`, when given, serves terrain files read
/// before. Throws common::FieldError naming the field and the rule.
/// The robot model a plan was made for: its name and its file (as resolved against the
/// request's folder).
struct PlanModel {
  std::string name;
  std::string file;
};

/// Unknown fields anywhere in the request are errors; a request with neither `slip` nor
/// `model` plans for the default SLIP with its physical bounds; a goal beyond the terrain's
/// last profile point is refused. `model_out`, when given, receives the model of a request
/// that names one (left unchanged otherwise).
planner::PlanRequest readPlanRequest(const Json& j, const std::string& base_dir,
                                     TerrainFileCache* cache = nullptr, PlanModel* model_out = nullptr);

/// The `planner` object of a plan request (or of a plan document: its `planner` echoes the
/// request's), each field checked; the defaults when absent.
[[nodiscard]] planner::PlannerOptions readPlannerOptions(const Json& request);

/// The most candidate footholds a request may ask for (segment --candidates, plan): past it a
/// request is refused before anything is allocated.
inline constexpr double kMaxCandidates = 5e6;

/// Checks a candidate resolution [m] read from `field`: in [0.01, 10] m, and at most
/// kMaxCandidates over `length` m of terrain; common::FieldError naming the field otherwise.
void checkResolution(double resolution, double length, const std::string& field);

/// The segment result {allowed, forbidden[, resolution, candidates]} (candidates when a
/// resolution is given, checked by checkResolution against `field`).
Json segmentToJson(const terrain::Terrain& terrain, std::optional<double> resolution, const std::string& field,
                   common::StopToken stop = {});

/// The plan document: format, status, message, slip, start, goal, planner, steps, cost, stats.
Json planToJson(const planner::Plan& plan, const planner::PlanRequest& request);
/// The same for a plan made for a robot model (`model` in the request): adds `model` ({name,
/// file}) and `terrain` (the terrain document), so that `slipstep execute` can run the plan on
/// the model over the same ground. The caller states `model.file` relative to where the plan is
/// written (see relativeTo).
Json planToJson(const planner::Plan& plan, const planner::PlanRequest& request, const PlanModel& model);

}  // namespace slipstep::io
