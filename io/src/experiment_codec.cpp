#include <slipstep/io/experiment_codec.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <thread>

#include <slipstep/terrain/clearance.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/strict_json.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

using regulation::ExperimentResult;
using regulation::ExperimentStep;
using regulation::RegulationTarget;

// The fields an experiment and a sweep share: slip, start, alpha_td, steps, options.
void readCommon(const Json& j, ExperimentRequest& r) {
  // Strict, with the physical defaults of absent bounds (as every `slip` object); no `slip`:
  // the paper's (ExperimentRequest's default, the bounds of Figs 7-8 only).
  if (j.contains("slip")) r.slip = readSlip(j.at("slip"), "slip").spec();
  const Json& start = objectAt(j, "start", "");
  checkFields(start, "start", {"apex"});
  const Json& apex = objectAt(start, "apex", "start");
  checkFields(apex, "start.apex", {"x", "y", "vx"});
  r.spec.start = readApex(apex, "start.apex");
  constexpr NumberRange kAlphaTd{.lo = 0.0, .hi = std::numbers::pi / 2,
                                 .text = "(0, pi/2) rad (80 deg = 1.3962634015954636)",
                                 .lo_open = true, .hi_open = true};
  r.spec.alpha_td = readInRange(required(j, "alpha_td", ""), "alpha_td", kAlphaTd);
  const dynamics::Bounds& ab = r.slip.alpha_td;
  if (!ab.contains(r.spec.alpha_td))
    throw FieldError("alpha_td", "must lie inside slip.alpha_td [" + std::to_string(ab.min) + ", " +
                                     std::to_string(ab.max) + "]");
  if (j.contains("steps"))
    r.spec.steps = static_cast<int>(readInteger(j.at("steps"), "steps", 1, regulation::kMaxExperimentSteps));
  if (j.contains("options")) {
    const Json& o = objectAt(j, "options", "");
    checkFields(o, "options", {"check_body_clearance", "check_leg_clearance", "tolerance",
                               "stance_samples", "max_contact_distance", "initial_sensed_ground"});
    regulation::ExperimentSpec& s = r.spec;
    s.check_body_clearance = boolAt(o, "check_body_clearance", "options", s.check_body_clearance);
    s.check_leg_clearance = boolAt(o, "check_leg_clearance", "options", s.check_leg_clearance);
    if (const Json* v = optional(o, "tolerance")) s.tolerance = readPositive(*v, "options.tolerance");
    if (o.contains("stance_samples"))
      s.stance_samples = static_cast<int>(readInteger(o.at("stance_samples"), "options.stance_samples", 2, 100000));
    if (const Json* v = optional(o, "max_contact_distance"))
      s.max_contact_distance = readPositive(*v, "options.max_contact_distance", "m");
    if (o.contains("initial_sensed_ground"))
      s.initial_sensed_ground = numberAt(o, "initial_sensed_ground", "options");
  }
}

void checkRegulate(const Json& j, regulation::RegulationTarget kind) {
  if (!j.contains("regulate")) return;
  const std::string s = stringAt(j, "regulate", "");
  const auto k = regulation::regulationTargetFromString(s);
  if (!k) throw FieldError("regulate", "unknown '" + s + "'; expected speed or height");
  if (*k != kind)
    throw FieldError("regulate", "this request regulates " + s + "; run it with `slipstep experiment " +
                                     s + "` (it was run as `experiment " + std::string(toString(kind)) + "`)");
}

terrain::TerrainSpec readTerrainFile(const Json& j, const std::string& base_dir, TerrainSource& src) {
  std::filesystem::path f = stringAt(j, "terrain_file", "");
  if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
  src.kind = TerrainSource::Kind::file;
  src.file = f.string();
  try {
    return io::loadTerrainFile(f.string()).spec();
  } catch (const FieldError& e) {
    const std::string where = e.path() == f.string() ? "" : e.path() + ": ";
    throw FieldError("terrain_file", f.string() + ": " + where + e.rule());
  }
}

terrain::TerrainSpec generatedSpec(const GeneratorRequest& g) {
  terrain::TerrainSpec spec = generateTerrain(g, "generator");
  try {
    (void)terrain::Terrain(spec);
  } catch (const FieldError& e) {
    throw FieldError("generator", "the generated terrain is invalid: " + std::string(e.what()));
  }
  return spec;
}

// ---- writing ---------------------------------------------------------------------------------


// Shortest round-trip decimal, C locale; empty for a non-finite value.
std::string csvNum(double v) {
  if (!std::isfinite(v)) return "";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

std::string csvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

Json rangeToJson(const regulation::ReachableRange& r) {
  if (r.empty) return nullptr;
  Json intervals = Json::array();
  for (const auto& a : r.alpha_to) intervals.push_back({finiteOrNull(a.min), finiteOrNull(a.max)});
  return {{"min", finiteOrNull(r.min)}, {"max", finiteOrNull(r.max)},
          {"min_limited_by", r.min_limited_by}, {"max_limited_by", r.max_limited_by},
          {"alpha_to_at_min", finiteOrNull(r.alpha_to_at_min)}, {"alpha_to_at_max", finiteOrNull(r.alpha_to_at_max)},
          {"l_to_at_min", finiteOrNull(r.l_to_at_min)}, {"l_to_at_max", finiteOrNull(r.l_to_at_max)},
          {"alpha_to", std::move(intervals)}, {"has_gaps", r.has_gaps}};
}

Json stepToExperimentJson(const regulation::ExperimentStep& s) {
  Json o = stepToJson(s.jump);
  o["index"] = s.index;
  o["target"] = finiteOrNull(s.target);
  o["achieved"] = finiteOrNull(s.achieved);
  o["error"] = finiteOrNull(s.error);
  o["reachable"] = s.reachable;
  o["on_target"] = s.on_target;
  o["reachable_range"] = rangeToJson(s.range);
  o["sensed_ground"] = finiteOrNull(s.sensed_ground);
  o["real_ground"] = finiteOrNull(s.jump.touchdown.foothold.y);
  o["ground_error"] = finiteOrNull(s.ground_error);
  o["predicted_foothold_x"] = finiteOrNull(s.predicted_foothold_x);
  o["foot_on_riser"] = s.foot_on_riser;
  return o;
}

Json failedStepToJson(const regulation::ExperimentResult& res) {
  if (!res.failed_step) return nullptr;
  const regulation::ExperimentStep& s = *res.failed_step;
  Json o = {{"index", s.index},
            {"failure", std::string(toString(res.failure))},
            {"apex", toJson(s.jump.apex)},
            {"sensed_ground", finiteOrNull(s.sensed_ground)},
            {"predicted_foothold_x", finiteOrNull(s.predicted_foothold_x)}};
  const bool contact = res.failure != regulation::ExperimentFailure::foot_below_ground &&
                       res.failure != regulation::ExperimentFailure::no_contact;
  if (contact) {
    o["real_ground"] = finiteOrNull(s.sensed_ground + s.ground_error);
    o["ground_error"] = finiteOrNull(s.ground_error);
    o["foot_on_riser"] = s.foot_on_riser;
  }
  if (s.jump.ok() && s.jump.stance) o["jump"] = stepToJson(s.jump);  // clearance failures
  if (res.failure == regulation::ExperimentFailure::jump_infeasible)
    o["jump_status"] = std::string(toString(res.jump_status));
  if (!s.range.empty) o["reachable_range"] = rangeToJson(s.range);
  return o;
}

Json optionsToJson(const regulation::ExperimentSpec& s) {
  Json o = {{"check_body_clearance", s.check_body_clearance},
            {"check_leg_clearance", s.check_leg_clearance},
            {"tolerance", s.tolerance},
            {"stance_samples", s.stance_samples},
            {"max_contact_distance", s.max_contact_distance}};
  if (s.initial_sensed_ground) o["initial_sensed_ground"] = *s.initial_sensed_ground;
  return o;
}

Json terrainRecord(const ExperimentRequest& req) {
  const terrain::TerrainSpec& t = req.terrain;
  Json o = {{"name", t.name}};
  switch (req.source.kind) {
    case TerrainSource::Kind::inline_document: o["source"] = "inline"; break;
    case TerrainSource::Kind::file: o["source"] = "file"; o["file"] = req.source.file; break;
    case TerrainSource::Kind::generator:
      o["source"] = "generator";
      o["generator"] = generatorToJson(*req.source.generator);
      break;
  }
  if (!t.profile.empty()) {
    o["x_min"] = t.profile.front().x;
    o["x_max"] = t.profile.back().x;
  }
  o["points"] = t.profile.size();
  return o;
}

}  // namespace

// ---- experiment ------------------------------------------------------------------------------

ExperimentRequest readExperimentRequest(const Json& j, regulation::RegulationTarget kind, const std::string& base_dir) {
  (void)readObject(j, "");
  checkFields(j, "", {"format", "regulate", "slip", "terrain", "terrain_file", "generator", "start",
                      "alpha_td", "target", "steps", "options"});
  checkFormat(j, "", kExperimentRequestFormat, FormatField::optional);
  checkRegulate(j, kind);
  ExperimentRequest r;
  r.kind = kind;
  r.spec.kind = kind;
  const int sources = int(j.contains("terrain")) + int(j.contains("terrain_file")) + int(j.contains("generator"));
  if (sources != 1)
    throw FieldError("terrain", sources == 0 ? "is required (or terrain_file, or generator)"
                                             : "give one of terrain, terrain_file and generator");
  readCommon(j, r);
  r.spec.target = numberAt(j, "target", "");
  if (!(r.spec.target > 0.0))
    throw FieldError("target", kind == regulation::RegulationTarget::speed ? "must be > 0 m/s (forward speed vx_d)"
                                                               : "must be > 0 m (apex height above the foothold)");
  if (j.contains("terrain")) {
    r.terrain = io::terrainFromJson(j.at("terrain"), "terrain").spec();
    r.source.kind = TerrainSource::Kind::inline_document;
  } else if (j.contains("terrain_file")) {
    r.terrain = readTerrainFile(j, base_dir, r.source);
  } else {
    r.source.kind = TerrainSource::Kind::generator;
    r.source.generator = readGenerator(j.at("generator"), "generator");
    r.terrain = generatedSpec(*r.source.generator);
  }
  return r;
}

Json experimentToJson(const ExperimentRequest& req, const regulation::ExperimentResult& res) {
  Json steps = Json::array();
  for (const regulation::ExperimentStep& s : res.steps) steps.push_back(stepToExperimentJson(s));
  const bool reached = res.steps_to_target >= 1;
  Json out = {{"format", kExperimentFormat},
              {"regulate", std::string(toString(req.kind))},
              {"status", std::string(toString(res.status))},
              {"failure", std::string(toString(res.failure))},
              {"message", res.message},
              {"target", req.spec.target},
              {"steps_to_target", reached ? Json(res.steps_to_target) : Json(nullptr)},
              {"reached", reached},
              {"held", res.held},
              {"worst_error_after_reach", reached ? finiteOrNull(res.worst_error_after_reach) : Json(nullptr)},
              {"steps_run", res.steps.size()},
              {"steps_requested", req.spec.steps},
              {"slip", toJson(dynamics::SlipParams(req.slip))},
              {"terrain", terrainRecord(req)},
              {"start", {{"apex", toJson(req.spec.start)}}},
              {"alpha_td", req.spec.alpha_td},
              {"options", optionsToJson(req.spec)}};
  if (res.failure == regulation::ExperimentFailure::jump_infeasible)
    out["jump_status"] = std::string(toString(res.jump_status));
  out["steps"] = std::move(steps);
  out["failed_step"] = failedStepToJson(res);
  return out;
}

std::string experimentToCsv(const ExperimentRequest& req, const regulation::ExperimentResult& res) {
  (void)req;
  std::string s =
      "index,apex_x,apex_y,apex_vx,sensed_ground,predicted_foothold_x,foothold_x,foothold_y,"
      "ground_error,foot_on_riser,alpha_td,alpha_to,l_to,next_apex_x,next_apex_y,next_apex_vx,"
      "target,achieved,error,reachable,on_target,range_min,range_max,range_min_limited_by,"
      "range_max_limited_by,actuator_min,actuator_max,t_descent,t_stance,t_ascent\n";
  for (const regulation::ExperimentStep& st : res.steps) {
    const dynamics::Jump& j = st.jump;
    const auto b = [](bool v) { return std::string(v ? "true" : "false"); };
    const std::vector<std::string> cells{
        std::to_string(st.index), csvNum(j.apex.x), csvNum(j.apex.y), csvNum(j.apex.vx),
        csvNum(st.sensed_ground), csvNum(st.predicted_foothold_x),
        csvNum(j.touchdown.foothold.x), csvNum(j.touchdown.foothold.y), csvNum(st.ground_error),
        b(st.foot_on_riser), csvNum(j.alpha_td), csvNum(j.alpha_to), csvNum(j.l_to),
        csvNum(j.next_apex.x), csvNum(j.next_apex.y), csvNum(j.next_apex.vx),
        csvNum(st.target), csvNum(st.achieved), csvNum(st.error), b(st.reachable), b(st.on_target),
        st.range.empty ? "" : csvNum(st.range.min), st.range.empty ? "" : csvNum(st.range.max),
        csvText(st.range.min_limited_by), csvText(st.range.max_limited_by),
        j.actuator_checked ? csvNum(j.actuator.min) : "", j.actuator_checked ? csvNum(j.actuator.max) : "",
        csvNum(j.t_descent), csvNum(j.t_stance), csvNum(j.t_ascent)};
    for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
    s += "\n";
  }
  return s;
}

bool experimentSucceeded(const regulation::ExperimentResult& res) {
  return res.status == regulation::ExperimentStatus::completed && res.steps_to_target >= 1 && res.held;
}

// ---- sweep -----------------------------------------------------------------------------------

SweepRequest readSweepRequest(const Json& j, const std::string& base_dir) {
  (void)base_dir;  // a sweep generates its terrains; nothing is read relative to it (yet)
  (void)readObject(j, "");
  checkFields(j, "", {"format", "regulate", "slip", "generator", "start", "alpha_td", "steps",
                      "options", "targets", "seeds", "sigmas"});
  checkFormat(j, "", kSweepFormat, FormatField::optional);
  if (j.contains("terrain") || j.contains("terrain_file"))
    throw FieldError(j.contains("terrain") ? "terrain" : "terrain_file",
                     "a sweep generates its terrains: give a generator");
  SweepRequest r;
  if (!j.contains("regulate")) throw FieldError("regulate", "is required: speed or height");
  const std::string reg = stringAt(j, "regulate", "");
  const auto kind = regulation::regulationTargetFromString(reg);
  if (!kind) throw FieldError("regulate", "unknown '" + reg + "'; expected speed or height");
  r.base.kind = r.base.spec.kind = *kind;
  readCommon(j, r.base);
  if (!j.contains("generator")) throw FieldError("generator", "is required (each cell generates its terrain)");
  r.generator = readGenerator(j.at("generator"), "generator");
  const Json& g = j.at("generator");

  auto array = [&](const char* key) -> const Json& {
    const Json& v = j.at(key);
    if (!v.is_array() || v.empty()) throw FieldError(key, "must be a non-empty array");
    return v;
  };
  if (!j.contains("targets")) throw FieldError("targets", "is required: an array of target values");
  const Json& t = array("targets");
  for (std::size_t i = 0; i < t.size(); ++i) r.targets.push_back(readPositive(t[i], element("targets", i)));
  if (j.contains("seeds")) {
    if (g.contains("seed")) throw FieldError("generator.seed", "a sweep sets the seeds: give them as `seeds` only");
    const Json& s = array("seeds");
    for (std::size_t i = 0; i < s.size(); ++i)
      r.seeds.push_back(static_cast<std::uint64_t>(
          readInteger(s[i], element("seeds", i), 0, std::numeric_limits<std::int64_t>::max())));
  } else {
    r.seeds.push_back(r.generator.params.seed);
  }
  if (j.contains("sigmas")) {
    if (r.generator.kind != "gaussian-steps")
      throw FieldError("sigmas", "only the gaussian-steps generator has a roughness sigma (generator.kind is " +
                                     r.generator.kind + ")");
    if (g.contains("sigma")) throw FieldError("generator.sigma", "a sweep sets the sigmas: give them as `sigmas` only");
    const Json& s = array("sigmas");
    for (std::size_t i = 0; i < s.size(); ++i) r.sigmas.push_back(readNonNegative(s[i], element("sigmas", i), "m"));
  } else {
    r.sigmas.push_back(r.generator.params.sigma);
  }
  // A repeated value would make two rows of the table one (they are keyed by value).
  auto unique = [](const auto& v, const char* key) {
    std::vector<std::size_t> order(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    for (std::size_t i = 1; i < order.size(); ++i)
      if (v[order[i]] == v[order[i - 1]])
        throw FieldError(element(key, order[i]), "repeats " + element(key, order[i - 1]));
  };
  unique(r.targets, "targets");
  unique(r.seeds, "seeds");
  unique(r.sigmas, "sigmas");
  if (r.targets.size() * r.seeds.size() * r.sigmas.size() > kMaxSweepCells)
    throw FieldError("targets", "the grid targets x seeds x sigmas has more than " +
                                    std::to_string(kMaxSweepCells) + " cells");
  // Generate one terrain of the grid now, so that a bad generator is an input error before
  // any thread starts (the others differ only in seed and sigma, both checked above).
  GeneratorRequest first = r.generator;
  first.params.seed = r.seeds.front();
  first.params.sigma = r.sigmas.front();
  (void)generatedSpec(first);
  r.base.source.kind = TerrainSource::Kind::generator;
  r.base.source.generator = r.generator;
  return r;
}

terrain::TerrainSpec generatedTerrain(const GeneratorRequest& generator) { return generatedSpec(generator); }

std::vector<SweepSummaryRow> summarizeSweep(const SweepRequest& req, const std::vector<SweepRun>& runs) {
  std::vector<SweepSummaryRow> rows;
  for (double target : req.targets) {
    for (double sigma : req.sigmas) {
      SweepSummaryRow row;
      row.target = target;
      row.sigma = sigma;
      std::map<std::string, int> failures;
      double steps_sum = 0.0;
      for (const SweepRun& r : runs) {
        if (r.target != target || r.sigma != sigma) continue;
        ++row.runs;
        row.completed += r.status == regulation::ExperimentStatus::completed;
        row.succeeded += r.success();
        if (r.failure != regulation::ExperimentFailure::none) ++failures[std::string(toString(r.failure))];
        if (r.steps_to_target >= 1) {
          ++row.reached;
          row.held += r.held;
          steps_sum += r.steps_to_target;
          row.max_steps_to_target = std::max(row.max_steps_to_target.value_or(0), r.steps_to_target);
          row.worst_error_after_reach =
              std::max(row.worst_error_after_reach.value_or(0.0), r.worst_error_after_reach);
        }
      }
      row.success_rate = row.runs ? static_cast<double>(row.succeeded) / row.runs : 0.0;
      if (row.reached) row.mean_steps_to_target = steps_sum / row.reached;
      row.failures.assign(failures.begin(), failures.end());
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

Json sweepToJson(const SweepRequest& req, const std::vector<SweepRun>& runs) {
  auto opt = [](const auto& o) { return o ? Json(*o) : Json(nullptr); };
  Json summary = Json::array();
  for (const SweepSummaryRow& r : summarizeSweep(req, runs)) {
    Json f = Json::object();
    for (const auto& [name, count] : r.failures) f[name] = count;
    summary.push_back({{"target", r.target}, {"sigma", r.sigma}, {"runs", r.runs},
                       {"completed", r.completed}, {"reached", r.reached}, {"held", r.held},
                       {"succeeded", r.succeeded}, {"success_rate", r.success_rate},
                       {"mean_steps_to_target", opt(r.mean_steps_to_target)},
                       {"max_steps_to_target", opt(r.max_steps_to_target)},
                       {"worst_error_after_reach", opt(r.worst_error_after_reach)},
                       {"failures", std::move(f)}});
  }
  Json list = Json::array();
  for (const SweepRun& r : runs)
    list.push_back({{"target", r.target}, {"sigma", r.sigma}, {"seed", r.seed},
                    {"status", std::string(toString(r.status))},
                    {"failure", std::string(toString(r.failure))},
                    {"message", r.message}, {"steps_run", r.steps_run},
                    {"steps_to_target", r.steps_to_target >= 1 ? Json(r.steps_to_target) : Json(nullptr)},
                    {"held", r.held},
                    {"worst_error_after_reach", r.steps_to_target >= 1 ? finiteOrNull(r.worst_error_after_reach) : Json(nullptr)},
                    {"success", r.success()}});
  return {{"format", kSweepSummaryFormat},
          {"regulate", std::string(toString(req.base.kind))},
          {"cells", runs.size()},
          {"targets", req.targets},
          {"seeds", req.seeds},
          {"sigmas", req.sigmas},
          {"slip", toJson(dynamics::SlipParams(req.base.slip))},
          {"generator", generatorToJson(req.generator)},
          {"start", {{"apex", toJson(req.base.spec.start)}}},
          {"alpha_td", req.base.spec.alpha_td},
          {"steps", req.base.spec.steps},
          {"options", optionsToJson(req.base.spec)},
          {"summary", std::move(summary)},
          {"runs", std::move(list)}};
}

std::string sweepToCsv(const SweepRequest& req, const std::vector<SweepRun>& runs) {
  std::string s =
      "target,sigma,runs,completed,reached,held,succeeded,success_rate,mean_steps_to_target,"
      "max_steps_to_target,worst_error_after_reach,failures\n";
  for (const SweepSummaryRow& r : summarizeSweep(req, runs)) {
    std::string f;
    for (const auto& [name, count] : r.failures) f += (f.empty() ? "" : ";") + name + "=" + std::to_string(count);
    s += csvNum(r.target) + "," + csvNum(r.sigma) + "," + std::to_string(r.runs) + "," +
         std::to_string(r.completed) + "," + std::to_string(r.reached) + "," + std::to_string(r.held) + "," +
         std::to_string(r.succeeded) + "," + csvNum(r.success_rate) + "," +
         (r.mean_steps_to_target ? csvNum(*r.mean_steps_to_target) : "") + "," +
         (r.max_steps_to_target ? std::to_string(*r.max_steps_to_target) : "") + "," +
         (r.worst_error_after_reach ? csvNum(*r.worst_error_after_reach) : "") + "," + csvText(f) + "\n";
  }
  return s;
}

}  // namespace slipstep::io
