#include <slipstep/io/campaign_codec.hpp>

#include "file_digest.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <slipstep/execution/executor.hpp>
#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/model_json.hpp>
#include <slipstep/io/plan_codec.hpp>
#include <slipstep/io/strict_json.hpp>
#include <slipstep/io/terrain_json.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

// The water overlay draws from its own stream: the same seed with the gaussian heights would
// tie the two draws to one sequence of std::mt19937_64 outputs.
constexpr std::uint64_t kWaterSeedSalt = 0x9E3779B97F4A7C15ull;

using detail::fileBytes;
using detail::fnv1a;

std::string checkName(const Json& v, const std::string& path) {
  const std::string s = readString(v, path, true);
  if (s.size() > 64) throw FieldError(path, "must be at most 64 characters");
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      throw FieldError(path, "may hold only letters, digits, '_', '-' and '.' (it names runs and files), not '" +
                                 std::string(1, c) + "'");
  return s;
}

std::string roughnessText(double sigma) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", sigma);
  return buf;
}

// Re-anchors an error of a document built here (the plan request of a robot) at the robot.
[[noreturn]] void rethrowAt(const FieldError& e, const std::string& prefix) { throw FieldError(prefix + e.path(), e.rule()); }

terrain::WaterParams readWater(const Json& j, const std::string& path) {
  (void)readObject(j, path, "{count, width_min, width_max, min_gap, lead_in, lead_out}");
  checkFields(j, path, {"count", "width_min", "width_max", "min_gap", "lead_in", "lead_out"});
  terrain::WaterParams w;
  w.count = static_cast<int>(readInteger(required(j, "count", path), sub(path, "count"), 0, terrain::kMaxGeneratedCount));
  w.width_min = numberAt(j, "width_min", path);
  w.width_max = numberAt(j, "width_max", path);
  w.min_gap = numberAt(j, "min_gap", path, &w.min_gap);
  w.lead_in = numberAt(j, "lead_in", path, &w.lead_in);
  w.lead_out = numberAt(j, "lead_out", path, &w.lead_out);
  return w;
}

terrain::TerrainSpec familyTerrain(const CampaignFamily& f, double sigma, std::uint64_t seed, const std::string& path) {
  GeneratorRequest g = f.generator;
  g.params.sigma = sigma;
  g.params.seed = seed;
  terrain::TerrainSpec spec = generateTerrain(g, sub(path, "generator"));
  if (f.water) {
    terrain::WaterParams w = *f.water;
    w.length = g.params.length;
    w.seed = seed ^ kWaterSeedSalt;
    w.rules = spec.rules;
    try {
      spec.forbidden = terrain::generateWater(w).forbidden;
    } catch (const std::invalid_argument& e) {  // "count: must be ..."
      const std::string m = e.what();
      const auto colon = m.find(": ");
      if (colon == std::string::npos) throw FieldError(sub(path, "water"), m);
      throw FieldError(sub(sub(path, "water"), m.substr(0, colon)), m.substr(colon + 2));
    }
  }
  return spec;
}

CampaignFamily readFamily(const Json& j, const std::string& path) {
  (void)readObject(j, path, "{name, generator, water}");
  checkFields(j, path, {"name", "generator", "water"});
  CampaignFamily f;
  f.name = checkName(required(j, "name", path), sub(path, "name"));
  const std::string gpath = sub(path, "generator");
  const Json& gj = objectAt(j, "generator", path);
  for (const char* key : {"sigma", "seed"})
    if (gj.contains(key))
      throw FieldError(sub(gpath, key), "is set per run (by the robot's roughness and the campaign's seeds), not here");
  f.generator = readGenerator(gj, gpath);
  if (f.generator.kind != "gaussian-steps")
    throw FieldError(sub(gpath, "kind"), "must be gaussian-steps (the campaign's roughness is its sigma), not '" +
                                             f.generator.kind + "'");
  if (const Json* w = optional(j, "water")) f.water = readWater(*w, sub(path, "water"));
  return f;
}

std::vector<double> readRoughness(const Json& j, const std::string& path) {
  const Json& a = readArray(j, path, "of sigma values [m]");
  if (a.empty() || a.size() > 100) throw FieldError(path, "must hold 1 to 100 values");
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double s = readInRange(a[i], element(path, i), {0.0, 1.0, "[0, 1] m"});
    if (std::find(out.begin(), out.end(), s) != out.end()) throw FieldError(element(path, i), "repeats an earlier value");
    out.push_back(s);
  }
  return out;
}

CampaignRobot readRobot(const Json& j, const std::string& path, const std::string& base_dir) {
  (void)readObject(j, path, "{model, start, goal, planner, roughness, families, targets}");
  checkFields(j, path, {"model", "start", "goal", "planner", "roughness", "families", "targets"});
  CampaignRobot r;
  std::filesystem::path f = stringAt(j, "model", path);
  if (f.is_relative() && !base_dir.empty()) f = std::filesystem::path(base_dir) / f;
  r.model_file = std::filesystem::absolute(f).lexically_normal().string();
  try {
    r.robot = std::make_shared<const multibody::Robot>(loadModelFile(r.model_file));
  } catch (const FieldError& e) {
    const std::string where = e.path() == r.model_file ? "" : e.path() + ": ";
    throw FieldError(sub(path, "model"), r.model_file + ": " + where + e.rule());
  }
  if (const std::string why = execution::executorSupports(*r.robot); !why.empty())
    throw FieldError(sub(path, "model"), r.model_file + ": no executor drives it: " + why);
  r.name = r.robot->name;
  r.gaits = gaitLibraryFor(*r.robot, r.model_file, {}, sub(path, "model"));
  r.start = objectAt(j, "start", path);
  const Json& goal = objectAt(j, "goal", path);
  r.goal_x = numberAt(goal, "x", sub(path, "goal"));
  r.planner = j.contains("planner") ? objectAt(j, "planner", path) : Json::object();
  r.roughness = readRoughness(required(j, "roughness", path), sub(path, "roughness"));
  const std::string fpath = sub(path, "families");
  const Json& fams = readArray(required(j, "families", path), fpath, "of terrain families");
  if (fams.empty() || fams.size() > 20) throw FieldError(fpath, "must hold 1 to 20 families");
  for (std::size_t i = 0; i < fams.size(); ++i) {
    CampaignFamily fam = readFamily(fams[i], element(fpath, i));
    for (const CampaignFamily& other : r.families)
      if (other.name == fam.name) throw FieldError(sub(element(fpath, i), "name"), "repeats family '" + fam.name + "'");
    r.families.push_back(std::move(fam));
  }
  if (const Json* t = optional(j, "targets")) {
    const std::string tpath = sub(path, "targets");
    const Json& a = readArray(*t, tpath, "of {roughness_at_most, rate_at_least}");
    if (a.size() > 10) throw FieldError(tpath, "must hold at most 10 targets");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string p = element(tpath, i);
      (void)readObject(a[i], p, "{roughness_at_most, rate_at_least}");
      checkFields(a[i], p, {"roughness_at_most", "rate_at_least"});
      CampaignTarget target;
      target.roughness_at_most = readInRange(required(a[i], "roughness_at_most", p), sub(p, "roughness_at_most"), {0.0, 1.0, "[0, 1] m"});
      target.rate_at_least = readInRange(required(a[i], "rate_at_least", p), sub(p, "rate_at_least"), {0.0, 1.0, "[0, 1]"});
      r.targets.push_back(target);
    }
  }
  return r;
}

// The runs' plan requests are built from the campaign: each family is tried once (seed 1, the
// largest roughness) so that a start, goal or planner option the planner refuses is reported
// at the robot's own fields now.
void checkRobotRequests(const Campaign& c, int robot, const std::string& path) {
  const CampaignRobot& r = c.robots[static_cast<std::size_t>(robot)];
  const double sigma = *std::max_element(r.roughness.begin(), r.roughness.end());
  for (std::size_t f = 0; f < r.families.size(); ++f) {
    const std::string fpath = element(sub(path, "families"), f);
    const terrain::TerrainSpec spec = familyTerrain(r.families[f], sigma, 1, fpath);
    try {
      (void)terrain::Terrain(spec);
    } catch (const FieldError& e) {
      throw FieldError(fpath, "its terrain (seed 1, sigma " + roughnessText(sigma) + " m) is not valid: " + e.what());
    }
    CampaignRunKey k;
    k.robot = robot;
    k.family = static_cast<int>(f);
    k.roughness = sigma;
    k.seed = 1;
    try {
      (void)readPlanRequest(campaignPlanRequest(c, k, spec), "");
    } catch (const FieldError& e) {
      rethrowAt(e, path + ".");
    }
  }
}

}  // namespace

Campaign readCampaign(const Json& j, const std::string& base_dir) {
  (void)readObject(j, "");
  checkFormat(j, "", kCampaignFormat, FormatField::optional);
  checkFields(j, "", {"format", "name", "engine", "corrections", "replan", "seeds", "success", "robots"});
  Campaign c;
  c.name = checkName(required(j, "name", ""), "name");
  if (const Json* e = optional(j, "engine")) {
    c.engine = readString(*e, "engine");
    if (c.engine != "mujoco" && c.engine != "internal")
      throw FieldError("engine", "must be mujoco or internal, not '" + c.engine + "'");
  }
  c.corrections = boolAt(j, "corrections", "", true);
  if (const Json* r = optional(j, "replan")) {
    (void)readObject(*r, "replan", "{horizon}");
    checkFields(*r, "replan", {"horizon"});
    const Json& h = required(*r, "horizon", "replan");
    c.replan_horizon = h.is_null() ? std::numeric_limits<double>::infinity()
                                   : readInRange(h, "replan.horizon", {0.5, 1e6, "[0.5, 1e6] m (the planner's perception range D; or null: the whole terrain)"});
  }
  if (const Json* s = optional(j, "seeds")) {
    (void)readObject(*s, "seeds", "{first, count}");
    checkFields(*s, "seeds", {"first", "count"});
    if (const Json* v = optional(*s, "first"))
      c.seed_first = static_cast<std::uint64_t>(readInteger(*v, "seeds.first", 0, std::int64_t{1} << 53));
    if (const Json* v = optional(*s, "count")) c.seed_count = static_cast<int>(readInteger(*v, "seeds.count", 1, 10'000));
  }
  if (const Json* s = optional(j, "success")) {
    (void)readObject(*s, "success", "{foothold, apex_height}");
    checkFields(*s, "success", {"foothold", "apex_height"});
    if (const Json* v = optional(*s, "foothold")) c.success.foothold = readInRange(*v, "success.foothold", {0.0, 1.0, "(0, 1] (of l0)", true});
    if (const Json* v = optional(*s, "apex_height"))
      c.success.apex_height = readInRange(*v, "success.apex_height", {0.0, 1.0, "(0, 1] (of the planned apex height)", true});
  }
  const Json& robots = readArray(required(j, "robots", ""), "robots", "of robots");
  if (robots.empty() || robots.size() > 10) throw FieldError("robots", "must hold 1 to 10 robots");
  std::size_t runs = 0;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string path = element("robots", i);
    CampaignRobot r = readRobot(robots[i], path, base_dir);
    for (const CampaignRobot& other : c.robots)
      if (other.name == r.name) throw FieldError(sub(path, "model"), "repeats robot '" + r.name + "'");
    runs += r.families.size() * r.roughness.size() * static_cast<std::size_t>(c.seed_count);
    if (runs > kMaxCampaignRuns)
      throw FieldError(path, "the campaign would hold more than " + std::to_string(kMaxCampaignRuns) + " runs");
    c.robots.push_back(std::move(r));
    checkRobotRequests(c, static_cast<int>(i), path);
  }
  std::uint64_t h = detail::kFnvOffset;
  fnv1a(h, j.dump());
  for (const CampaignRobot& r : c.robots) {
    fnv1a(h, fileBytes(r.model_file));
    if (r.gaits) fnv1a(h, fileBytes(conventionalGaitLibraryFile(r.model_file)));
    if (r.robot->envelope) fnv1a(h, fileBytes(r.robot->envelope->file));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  c.digest = hex;
  return c;
}

std::vector<CampaignRunKey> campaignRuns(const Campaign& c) {
  std::vector<CampaignRunKey> out;
  for (std::size_t r = 0; r < c.robots.size(); ++r) {
    const CampaignRobot& robot = c.robots[r];
    for (std::size_t f = 0; f < robot.families.size(); ++f)
      for (double sigma : robot.roughness)
        for (int s = 0; s < c.seed_count; ++s) {
          CampaignRunKey k;
          k.index = out.size();
          k.robot = static_cast<int>(r);
          k.family = static_cast<int>(f);
          k.roughness = sigma;
          k.seed = c.seed_first + static_cast<std::uint64_t>(s);
          k.id = robot.name + "/" + robot.families[f].name + "/" + roughnessText(sigma) + "/" + std::to_string(k.seed);
          out.push_back(std::move(k));
        }
  }
  return out;
}

terrain::TerrainSpec campaignTerrain(const Campaign& c, const CampaignRunKey& k) {
  const CampaignRobot& r = c.robots.at(static_cast<std::size_t>(k.robot));
  const std::string path = element(sub(element("robots", static_cast<std::size_t>(k.robot)), "families"),
                                   static_cast<std::size_t>(k.family));
  terrain::TerrainSpec spec = familyTerrain(r.families.at(static_cast<std::size_t>(k.family)), k.roughness, k.seed, path);
  spec.name = k.id;
  std::replace(spec.name.begin(), spec.name.end(), '/', '_');
  return spec;
}

Json campaignPlanRequest(const Campaign& c, const CampaignRunKey& k, const terrain::TerrainSpec& terrain) {
  const CampaignRobot& r = c.robots.at(static_cast<std::size_t>(k.robot));
  Json j = {{"terrain", toJson(terrain)}, {"model", r.model_file}, {"start", r.start}, {"goal", {{"x", r.goal_x}}}};
  if (!r.planner.empty()) j["planner"] = r.planner;
  // Replanning, the robot sees only its horizon from the start too: the first plan is made in
  // receding-horizon rounds of that range.
  if (c.replan_horizon && std::isfinite(*c.replan_horizon)) j["planner"]["horizon"] = *c.replan_horizon;
  return j;
}

Shard readShard(const std::string& text, const std::string& field) {
  const auto slash = text.find('/');
  auto integer = [&](const std::string& s, long lo, long hi) {
    if (s.empty() || s.size() > 5 || !std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      throw FieldError(field, "must be i/N with integers 0 <= i < N <= 10000, not '" + text + "'");
    const long v = std::stol(s);
    if (v < lo || v > hi) throw FieldError(field, "must be i/N with integers 0 <= i < N <= 10000, not '" + text + "'");
    return static_cast<int>(v);
  };
  if (slash == std::string::npos) throw FieldError(field, "must be i/N with integers 0 <= i < N <= 10000, not '" + text + "'");
  Shard s;
  s.count = integer(text.substr(slash + 1), 1, 10'000);
  s.index = integer(text.substr(0, slash), 0, s.count - 1);
  return s;
}

// ---- summary ----------------------------------------------------------------------------------

namespace {

// Nearest-rank percentile of sorted values (q in (0, 1]); null for none.
Json percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return nullptr;
  const auto n = static_cast<double>(sorted.size());
  const auto i = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n))) - 1;
  return sorted[std::min(i, sorted.size() - 1)];
}

Json percentiles(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {{"p50", percentile(v, 0.5)}, {"p90", percentile(v, 0.9)}, {"max", v.empty() ? Json(nullptr) : Json(v.back())}};
}

double numberOr(const Json& j, const char* key, double fallback) {
  const Json* v = optional(j, key);
  return v && v->is_number() ? v->get<double>() : fallback;
}

}  // namespace

Json campaignSummary(const Campaign& c, const std::vector<Json>& runs) {
  const std::vector<CampaignRunKey> keys = campaignRuns(c);
  std::map<std::string, const Json*> by_id;
  for (const Json& line : runs)
    if (line.is_object() && line.value("format", "") == kCampaignRunFormat && line.value("digest", "") == c.digest &&
        line.contains("run") && line["run"].is_string())
      by_id[line["run"].get<std::string>()] = &line;

  Json robots = Json::array();
  Json missing = Json::array();
  std::size_t finished = 0, successes_all = 0;
  for (std::size_t r = 0; r < c.robots.size(); ++r) {
    const CampaignRobot& robot = c.robots[r];
    Json rows = Json::array();
    std::size_t robot_runs = 0, robot_successes = 0;
    double wall_sum = 0.0, rss_max = 0.0;
    std::vector<double> rss, shifts;
    double replans = 0.0, replaced = 0.0;
    std::size_t replanned_runs = 0;
    for (std::size_t f = 0; f < robot.families.size(); ++f)
      for (double sigma : robot.roughness) {
        std::size_t n = 0, ok = 0;
        std::map<std::string, int> plan_status, failures;
        std::vector<double> fh, ah, as, first_fail;
        for (const CampaignRunKey& k : keys) {
          if (k.robot != static_cast<int>(r) || k.family != static_cast<int>(f) || k.roughness != sigma) continue;
          const auto it = by_id.find(k.id);
          if (it == by_id.end()) {
            missing.push_back(k.id);
            continue;
          }
          const Json& line = *it->second;
          ++n;
          const bool success = line.value("success", false);
          ok += success ? 1 : 0;
          if (const Json* p = optional(line, "plan"); p && p->is_object()) ++plan_status[p->value("status", "error")];
          else ++plan_status["error"];
          if (!success) {
            const Json* fl = optional(line, "failure");
            ++failures[fl && fl->is_object() ? fl->value("reason", "unknown") : "unknown"];
            if (fl && fl->is_object() && (*fl)["step"].is_number()) first_fail.push_back((*fl)["step"].get<double>());
          }
          if (const Json* e = optional(line, "execution"); e && e->is_object()) {
            fh.push_back(numberOr(*e, "max_foothold_error_rel", 0.0));
            ah.push_back(numberOr(*e, "max_apex_height_error_rel", 0.0));
            as.push_back(numberOr(*e, "max_apex_speed_error_rel", 0.0));
          }
          if (const Json* rp = optional(line, "replans"); rp && rp->is_object()) {
            ++replanned_runs;
            replans += numberOr(*rp, "count", 0.0);
            replaced += numberOr(*rp, "replaced", 0.0);
            shifts.push_back(numberOr(*rp, "max_foothold_shift", 0.0));
          }
          if (const Json* t = optional(line, "timing"); t && t->is_object()) {
            wall_sum += numberOr(*t, "run_s", 0.0);
            const double m = numberOr(*t, "rss_mb", 0.0);
            rss.push_back(m);
            rss_max = std::max(rss_max, m);
          }
        }
        Json fails = Json::object();
        for (const auto& [reason, count] : failures) fails[reason] = count;
        Json plans = Json::object();
        for (const auto& [status, count] : plan_status) plans[status] = count;
        rows.push_back({{"family", robot.families[f].name},
                        {"roughness", sigma},
                        {"runs", n},
                        {"successes", ok},
                        {"rate", n ? Json(static_cast<double>(ok) / static_cast<double>(n)) : Json(nullptr)},
                        {"plan", plans},
                        {"failures", fails},
                        {"first_failing_step", percentiles(first_fail)},
                        {"errors",
                         {{"foothold", percentiles(fh)}, {"apex_height", percentiles(ah)}, {"apex_speed", percentiles(as)}}}});
        robot_runs += n;
        robot_successes += ok;
      }
    finished += robot_runs;
    successes_all += robot_successes;
    Json targets = Json::array();
    for (const CampaignTarget& t : robot.targets) {
      std::size_t n = 0, ok = 0;
      for (const Json& row : rows)
        if (row["roughness"].get<double>() <= t.roughness_at_most) {
          n += row["runs"].get<std::size_t>();
          ok += row["successes"].get<std::size_t>();
        }
      const Json rate = n ? Json(static_cast<double>(ok) / static_cast<double>(n)) : Json(nullptr);
      char text[160];
      std::snprintf(text, sizeof text, "at least %.0f%% of runs succeed at roughness <= %s m", 100 * t.rate_at_least,
                    roughnessText(t.roughness_at_most).c_str());
      targets.push_back({{"text", text},
                         {"roughness_at_most", t.roughness_at_most},
                         {"rate_at_least", t.rate_at_least},
                         {"runs", n},
                         {"rate", rate},
                         {"met", n > 0 && static_cast<double>(ok) >= t.rate_at_least * static_cast<double>(n)}});
    }
    const double mean_run = robot_runs ? wall_sum / static_cast<double>(robot_runs) : 0.0;
    // Closed loop: how often the plan was made again and how far its next foothold moved.
    Json replanning = nullptr;
    if (replanned_runs > 0)
      replanning = {{"runs", replanned_runs},
                    {"replans_per_run", replans / static_cast<double>(replanned_runs)},
                    {"replaced_share", replans > 0.0 ? Json(replaced / replans) : Json(nullptr)},
                    {"max_foothold_shift", percentiles(shifts)}};
    Json memory = nullptr;
    if (!rss.empty()) memory = {{"first_mb", rss.front()}, {"last_mb", rss.back()}, {"max_mb", rss_max}};
    robots.push_back({{"robot", robot.name},
                      {"runs", robot_runs},
                      {"successes", robot_successes},
                      {"rate", robot_runs ? Json(static_cast<double>(robot_successes) / static_cast<double>(robot_runs))
                                          : Json(nullptr)},
                      {"mean_run_s", mean_run},
                      {"runs_per_minute_per_thread", mean_run > 0.0 ? Json(60.0 / mean_run) : Json(nullptr)},
                      {"memory", memory},
                      {"replanning", replanning},
                      {"targets", targets},
                      {"rows", rows}});
  }
  return {{"format", kCampaignSummaryFormat},
          {"campaign", c.name},
          {"digest", c.digest},
          {"engine", c.engine},
          {"corrections", c.corrections},
          {"mode", c.replan_horizon ? "replan" : "plan_once"},
          {"success_rule",
           {{"foothold", c.success.foothold},
            {"apex_height", c.success.apex_height},
            {"text", "the plan reaches the goal, every planned step is executed with no fault, every foothold is allowed, "
                     "every foothold error is within success.foothold of l0 and every apex height error within "
                     "success.apex_height"}}},
          {"runs", keys.size()},
          {"finished", finished},
          {"successes", successes_all},
          {"robots", robots},
          {"missing", missing}};
}

std::string campaignSummaryCsv(const Json& summary) {
  std::set<std::string> reasons;
  for (const Json& r : summary.at("robots"))
    for (const Json& row : r.at("rows"))
      for (const auto& [reason, count] : row.at("failures").items()) reasons.insert(reason);
  std::ostringstream out;
  out << "robot,family,roughness_m,runs,successes,rate";
  for (const std::string& reason : reasons) out << ",fail_" << reason;
  out << ",foothold_p50,foothold_p90,foothold_max,apex_height_p50,apex_height_p90,apex_height_max,"
         "apex_speed_p50,apex_speed_p90,apex_speed_max\n";
  auto num = [](const Json& v) {
    if (!v.is_number()) return std::string();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return std::string(buf);
  };
  for (const Json& r : summary.at("robots"))
    for (const Json& row : r.at("rows")) {
      out << r.at("robot").get<std::string>() << ',' << row.at("family").get<std::string>() << ','
          << num(row.at("roughness")) << ',' << row.at("runs").get<std::size_t>() << ','
          << row.at("successes").get<std::size_t>() << ',' << num(row.at("rate"));
      for (const std::string& reason : reasons) out << ',' << row.at("failures").value(reason, 0);
      for (const char* e : {"foothold", "apex_height", "apex_speed"})
        for (const char* p : {"p50", "p90", "max"}) out << ',' << num(row.at("errors").at(e).at(p));
      out << '\n';
    }
  return out.str();
}

}  // namespace slipstep::io
