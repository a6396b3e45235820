#include <slipstep/io/plan_codec.hpp>

#include <slipstep/io/heightmap_json.hpp>
#include <slipstep/io/file_access.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <cstdio>

#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/execution_codec.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

using planner::PlannerOptions;

planner::PlannerOptions readPlanner(const Json& j) {
  planner::PlannerOptions o;
  if (!j.contains("planner")) return o;
  const Json& p = objectAt(j, "planner", "");
  checkFields(p, "planner", {"algorithm", "gait", "cost", "resolution", "foothold_margin", "riser_clearance", "drop_clearance", "sole",
                             "horizon", "time_limit", "seed",
                             "commit_steps", "max_expansions", "l_to_factors"});
  if (p.contains("algorithm")) {
    const std::string s = stringAt(p, "algorithm", "planner");
    const auto a = planner::algorithmFromString(s);
    if (!a)
      throw FieldError("planner.algorithm", "unknown '" + s +
                                                "'; expected graph, algorithm1, ompl:rrt, ompl:kpiece or ompl:sst");
    o.algorithm = *a;
  }
  if (p.contains("gait")) {
    const std::string s = stringAt(p, "gait", "planner");
    const auto g = planner::gaitFromString(s);
    if (!g) throw FieldError("planner.gait", "unknown '" + s + "'; expected symmetric or variable");
    o.gait = *g;
  }
  if (p.contains("cost")) {
    const std::string s = stringAt(p, "cost", "planner");
    const auto c = planner::costFromString(s);
    if (!c) throw FieldError("planner.cost", "unknown '" + s + "'; expected steps, distance, effort or margin");
    o.cost = *c;
  }
  if (p.contains("resolution")) o.resolution = numberAt(p, "resolution", "planner");
  if (const Json* v = optional(p, "foothold_margin"))
    o.foothold_margin = readInRange(*v, "planner.foothold_margin", {.lo = 0.0, .hi = 1.0, .text = "[0, 1] m"});
  if (const Json* v = optional(p, "riser_clearance"))
    o.riser_clearance = readInRange(*v, "planner.riser_clearance", {.lo = 0.0, .hi = 100.0, .text = "[0, 100] (m per m of riser)"});
  if (const Json* v = optional(p, "drop_clearance"))
    o.drop_clearance = readInRange(*v, "planner.drop_clearance", {.lo = 0.0, .hi = 100.0, .text = "[0, 100] (m per m of drop)"});
  if (const Json* v = optional(p, "sole")) {
    if (!v->is_object()) throw FieldError("planner.sole", "must be an object {back, front[, rise]} (m)");
    checkFields(*v, "planner.sole", {"back", "front", "rise"});
    if (!v->contains("back") || !v->contains("front")) throw FieldError("planner.sole", "needs back and front (m)");
    o.sole_back = readInRange((*v)["back"], "planner.sole.back", {.lo = 0.0, .hi = 1.0, .text = "[0, 1] m"});
    o.sole_front = readInRange((*v)["front"], "planner.sole.front", {.lo = 0.0, .hi = 1.0, .text = "[0, 1] m"});
    if (const Json* r = optional(*v, "rise"))
      o.sole_rise = readInRange(*r, "planner.sole.rise", {.lo = 0.0, .hi = 0.1, .text = "[0, 0.1] m"});
  }
  if (p.contains("horizon") && !p["horizon"].is_null()) {
    o.horizon = numberAt(p, "horizon", "planner");
    if (!(*o.horizon >= 0.5)) throw FieldError("planner.horizon", "must be >= 0.5 m (the perception range D)");
  }
  if (const Json* v = optional(p, "time_limit"))
    o.time_limit =
        readInRange(*v, "planner.time_limit", {.lo = 0.0, .hi = 3600.0, .text = "(0, 3600] s", .lo_open = true});
  if (const Json* v = optional(p, "seed"))
    o.seed = static_cast<std::uint64_t>(readInteger(*v, "planner.seed", 0, std::numeric_limits<std::int64_t>::max()));
  if (const Json* v = optional(p, "commit_steps"))
    o.commit_steps = static_cast<int>(readInteger(*v, "planner.commit_steps", 1, 1000));
  if (const Json* v = optional(p, "max_expansions"))
    o.max_expansions = static_cast<std::size_t>(readInteger(*v, "planner.max_expansions", 1, 1'000'000'000));
  if (p.contains("l_to_factors")) {
    const Json& f = p["l_to_factors"];
    if (!f.is_array() || f.empty() || f.size() > 21)
      throw FieldError("planner.l_to_factors", "must be an array of 1 to 21 numbers");
    o.l_to_factors.clear();
    for (std::size_t i = 0; i < f.size(); ++i)
      o.l_to_factors.push_back(
          readInRange(f[i], element("planner.l_to_factors", i), {.lo = 0.5, .hi = 2.0, .text = "[0.5, 2] (times l0)"}));
  }
  return o;
}

}  // namespace

planner::PlannerOptions readPlannerOptions(const Json& request) { return readPlanner(request); }

TerrainFileCache::TerrainFileCache(std::size_t entries, std::size_t points)
    : max_entries_(std::max<std::size_t>(entries, 1)), max_points_(points) {}

std::size_t TerrainFileCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

terrain::TerrainSpec TerrainFileCache::load(const std::string& path) {
  checkFileAccess(path);
  std::error_code e1, e2;
  const std::uintmax_t size = std::filesystem::file_size(path, e1);
  const auto mtime = std::filesystem::last_write_time(path, e2);
  if (e1 || e2) return io::loadTerrainFile(path).spec();  // let the loader say what is wrong
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->path != path) continue;
      if (it->size == size && it->mtime == mtime) {
        entries_.splice(entries_.begin(), entries_, it);
        ++hits_;
        return entries_.front().spec;
      }
      entries_.erase(it);  // changed on disk: read it again
      break;
    }
  }
  terrain::TerrainSpec spec = io::loadTerrainFile(path).spec();
  if (spec.profile.size() > max_points_) return spec;  // too large to keep
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.push_front({path, size, mtime, spec});
  std::size_t points = 0;
  for (const Entry& en : entries_) points += en.spec.profile.size();
  while (entries_.size() > max_entries_ || points > max_points_) {
    points -= entries_.back().spec.profile.size();
    entries_.pop_back();
  }
  return spec;
}

void checkResolution(double resolution, double length, const std::string& field) {
  if (!(resolution >= 0.01 && resolution <= 10.0))
    throw FieldError(field, "must be in [0.01, 10] m (finer grids make the search explode)");
  const double n = length / resolution;
  if (n > kMaxCandidates) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "would give ~%.3g candidate footholds over %.6g m of terrain; at most %.0f (a coarser resolution "
                  "or a shorter terrain)", n, length, kMaxCandidates);
    throw FieldError(field, buf);
  }
}

Json segmentToJson(const terrain::Terrain& t, std::optional<double> resolution, const std::string& field,
                   common::StopToken stop) {
  if (resolution) checkResolution(*resolution, t.xMax() - t.xMin(), field);
  const terrain::Segmentation seg = terrain::segment(t, stop);
  Json out = io::toJson(seg);
  if (resolution) {
    out["resolution"] = *resolution;
    out["candidates"] = io::toJson(terrain::candidates(t, seg, *resolution));
  }
  return out;
}

planner::PlanRequest readPlanRequest(const Json& j, const std::string& base_dir, TerrainFileCache* cache,
                                     PlanModel* model_out) {
  (void)readObject(j, "");
  checkFields(j, "", {"terrain", "terrain_file", "heightmap", "model", "slip", "start", "goal", "planner"});
  planner::PlanRequest r;
  const bool has_terrain = j.contains("terrain"), has_file = j.contains("terrain_file"),
             has_map = j.contains("heightmap");
  if (int(has_terrain) + int(has_file) + int(has_map) != 1)
    throw FieldError("terrain", has_terrain || has_file || has_map
                                    ? "give one of terrain, terrain_file and heightmap"
                                    : "is required (or terrain_file, or heightmap: a map and a line through it)");
  if (has_map) {
    const HeightMapSlice slice = readHeightMapSlice(j["heightmap"], "heightmap", base_dir);
    try {
      r.terrain = terrain::sliceHeightMap(slice.map, slice.options);
    } catch (const FieldError& e) {  // the slice's fields are the request's heightmap.*
      throw FieldError("heightmap." + e.path(), e.rule());
    }
  } else if (has_terrain) {
    r.terrain = io::terrainFromJson(j["terrain"], "terrain").spec();
  } else {
    std::filesystem::path f = stringAt(j, "terrain_file", "");
    if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
    try {
      r.terrain = cache ? cache->load(f.string()) : io::loadTerrainFile(f.string()).spec();
    } catch (const FieldError& e) {  // the field is terrain_file; the rule says where
      const std::string where = e.path() == f.string() ? "" : e.path() + ": ";
      throw FieldError("terrain_file", f.string() + ": " + where + e.rule());
    }
  }
  std::optional<std::pair<double, double>> model_sole;  // (back, front) of a flat-footed model
  if (j.contains("model")) {
    if (j.contains("slip")) throw FieldError("model", "give slip or model, not both");
    std::filesystem::path f = stringAt(j, "model", "");
    if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
    // Only the loader's errors are re-anchored at `model` (naming the file): validateSlip's
    // already name their field.
    const multibody::Robot robot = [&] {
      try {
        return io::loadModelFile(f.string());
      } catch (const FieldError& e) {
        const std::string where = e.path() == f.string() ? "" : e.path() + ": ";
        throw FieldError("model", f.string() + ": " + where + e.rule());
      }
    }();
    r.slip = slipForModel(robot);
    if (robot.model.numContacts() > 0 && robot.model.contact(0).type == multibody::ContactType::flat_foot)
      model_sole = std::pair{robot.model.contact(0).back, robot.model.contact(0).front};
    // The template is derived: a model valid in its own format (gravity 0, say) must not fail
    // later as a `slip` field the request never had.
    (void)validateSlip(r.slip, "model (its SLIP template)");
    if (model_out) *model_out = PlanModel{robot.name, f.lexically_normal().string()};
  }
  // No slip and no model: the default SLIP with its physical bounds (as "slip": {}).
  if (j.contains("slip")) r.slip = readSlip(j["slip"], "slip").spec();
  else if (!j.contains("model")) r.slip = readSlip(Json::object(), "slip").spec();
  const Json& start = objectAt(j, "start", "");
  checkFields(start, "start", {"apex"});
  r.start = readApex(objectAt(start, "apex", "start"), "start.apex");
  const Json& goal = objectAt(j, "goal", "");
  checkFields(goal, "goal", {"x"});
  r.goal_x = numberAt(goal, "x", "goal");
  if (!(r.goal_x > r.start.x)) throw FieldError("goal.x", "must be ahead of start.apex.x");
  double terrain_end = -std::numeric_limits<double>::infinity();
  for (const terrain::Point& p : r.terrain.profile) terrain_end = std::max(terrain_end, p.x);
  if (r.goal_x > terrain_end + planner::kGoalTolerance) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "lies beyond the terrain's end at x = %.6g m (goal %.6g m): no foothold can reach it",
                  terrain_end, r.goal_x);
    throw FieldError("goal.x", buf);
  }
  r.options = readPlanner(j);
  // A flat-footed model's sole, unless the request gives one.
  const bool sole_given = j.contains("planner") && j["planner"].is_object() && j["planner"].contains("sole");
  if (model_sole && !sole_given) {
    r.options.sole_back = model_sole->first;
    r.options.sole_front = model_sole->second;
  }
  checkResolution(r.options.resolution, terrain_end - r.terrain.profile.front().x, "planner.resolution");
  return r;
}

Json planToJson(const planner::Plan& plan, const planner::PlanRequest& request, const PlanModel& model) {
  Json j = planToJson(plan, request);
  j["model"] = {{"name", model.name}, {"file", model.file}};
  j["terrain"] = io::toJson(request.terrain);
  return j;
}

Json planToJson(const planner::Plan& plan, const planner::PlanRequest& request) {
  Json steps = Json::array();
  for (const dynamics::Jump& j : plan.steps) steps.push_back(stepToJson(j));
  const planner::PlannerOptions& o = request.options;
  Json planner_json = {{"algorithm", std::string(toString(o.algorithm))},
                       {"gait", std::string(toString(o.gait))},
                       {"cost", std::string(toString(o.cost))},
                       {"resolution", o.resolution},
                       {"time_limit", o.time_limit},
                       {"seed", o.seed}};
  if (o.foothold_margin > 0.0) planner_json["foothold_margin"] = o.foothold_margin;  // absent: 0
  if (o.riser_clearance > 0.0) planner_json["riser_clearance"] = o.riser_clearance;  // absent: 0
  if (o.drop_clearance > 0.0) planner_json["drop_clearance"] = o.drop_clearance;  // absent: 0
  if (o.sole_back > 0.0 || o.sole_front > 0.0) planner_json["sole"] = {{"back", o.sole_back}, {"front", o.sole_front}, {"rise", o.sole_rise}};
  if (o.horizon) planner_json["horizon"] = *o.horizon;
  planner_json["commit_steps"] = o.commit_steps;
  planner_json["max_expansions"] = o.max_expansions;
  planner_json["l_to_factors"] = o.l_to_factors;
  const dynamics::SlipParams slip(request.slip);
  const std::string note = openBoundsNote(slip, plan.steps);
  std::string message = plan.message;
  if (!note.empty()) message += (message.empty() ? "" : "; ") + note;
  const auto& st = plan.stats;
  return {{"format", kPlanFormat},
          {"status", std::string(toString(plan.status))},
          {"message", message},
          {"slip", toJson(slip)},
          {"start", {{"apex", toJson(request.start)}}},
          {"goal", {{"x", request.goal_x}}},
          {"planner", planner_json},
          {"steps", std::move(steps)},
          {"cost", plan.cost},
          {"stats", {{"algorithm", st.algorithm},
                     {"expanded", st.expanded},
                     {"evaluated", st.evaluated},
                     {"reused", st.reused},
                     {"time_ms", st.time_ms},
                     {"replans", st.replans},
                     {"bound_hit", st.bound_hit},
                     {"time_limit_hit", st.time_limit_hit},
                     {"cancelled", st.cancelled}}}};
}

}  // namespace slipstep::io
