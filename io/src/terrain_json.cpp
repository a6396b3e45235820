#include <slipstep/io/terrain_json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <slipstep/common/format.hpp>
#include <slipstep/io/json_parse.hpp>
#include <slipstep/io/strict_json.hpp>
#include <slipstep/terrain/segmentation.hpp>

namespace slipstep::io {

using common::FieldError;

using terrain::Candidate;
using terrain::Interval;
using terrain::Point;
using terrain::Polygon;

namespace {

Point point(const Json& v, const std::string& path) {
  const auto [x, y] = readPair(v, path);
  return {x, y};
}

terrain::TerrainSpec specFromJson(const Json& j, const std::string& path) {
  (void)readObject(j, path);
  checkFields(j, path, {"format", "name", "profile", "forbidden", "obstacles", "rules"});
  checkFormat(j, path, kTerrainFormat, FormatField::required);
  terrain::TerrainSpec s;
  if (const Json* name = optional(j, "name")) s.name = readString(*name, sub(path, "name"));
  const std::string profile_path = sub(path, "profile");
  const Json& prof = readArray(required(j, "profile", path), profile_path);
  if (prof.size() > terrain::Terrain::kMaxProfilePoints)
    throw FieldError(profile_path, "has " + std::to_string(prof.size()) + " points; at most 1000000 are accepted");
  s.profile.reserve(prof.size());
  for (std::size_t i = 0; i < prof.size(); ++i) s.profile.push_back(point(prof[i], element(profile_path, i)));
  if (const Json* fb = optional(j, "forbidden")) {
    const std::string fp = sub(path, "forbidden");
    const Json& list = readArray(*fb, fp);
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string p = element(fp, i);
      const Json& f = readObject(list[i], p, "{from, to, label}");
      checkFields(f, p, {"from", "to", "label"});
      const Json& from = required(f, "from", p);
      const Json& to = required(f, "to", p);
      terrain::ForbiddenInterval fi{readFinite(from, p + ".from"), readFinite(to, p + ".to"), ""};
      if (const Json* label = optional(f, "label")) fi.label = readString(*label, p + ".label");
      s.forbidden.push_back(std::move(fi));
    }
  }
  if (const Json* ob = optional(j, "obstacles")) {
    const std::string op = sub(path, "obstacles");
    const Json& list = readArray(*ob, op);
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string p = element(op, i);
      const Json& vertices = readArray(list[i], p, "of [x, y] vertices");
      Polygon poly;
      for (std::size_t k = 0; k < vertices.size(); ++k) poly.push_back(point(vertices[k], element(p, k)));
      s.obstacles.push_back(std::move(poly));
    }
  }
  if (const Json* rules = optional(j, "rules")) s.rules = readTerrainRules(*rules, sub(path, "rules"));
  return s;
}

}  // namespace

terrain::Rules readTerrainRules(const Json& r, const std::string& p) {
  terrain::Rules rules;
  (void)readObject(r, p);
  checkFields(r, p, {"max_abs_height", "max_slope", "edge_margin"});
  if (const Json* v = optional(r, "max_abs_height")) rules.max_abs_height = readFinite(*v, p + ".max_abs_height");
  if (const Json* v = optional(r, "max_slope")) rules.max_slope = readFinite(*v, p + ".max_slope");
  if (const Json* v = optional(r, "edge_margin")) rules.edge_margin = readFinite(*v, p + ".edge_margin");
  return rules;
}

terrain::Terrain terrainFromJson(const Json& j, const std::string& path) {
  terrain::TerrainSpec spec = specFromJson(j, path);
  // Every reader of a terrain segments it: its cost is bounded here, before any is spent.
  if (const double work = terrain::segmentationWork(spec); work > terrain::kMaxSegmentationWork)
    throw FieldError(sub(path, "obstacles"),
                     "segmenting would take " + common::formatNumber(work, 3) +
                         " vertex visits (profile segments against obstacle vertices and edges); at most 1e9 "
                         "(fewer or smaller obstacles, or a coarser profile under them)");
  try {
    return terrain::Terrain(std::move(spec));
  } catch (const FieldError& e) {  // re-anchor the spec-relative path in the document
    throw FieldError(sub(path, e.path()), e.rule());
  }
}

terrain::Terrain loadTerrainFile(const std::string& file) {
  checkFileAccess(file);
  // Only regular files: a service must not be made to read /dev/zero or a FIFO forever.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FieldError(file, std::filesystem::exists(file, ec) ? "is not a regular file"
                                                     : "cannot open the file (no such file)");
  if (std::filesystem::file_size(file, ec) > (std::uintmax_t{1} << 30))
    throw FieldError(file, "is larger than 1 GiB");
  std::ifstream in(file);
  if (!in) throw FieldError(file, "cannot open the file");
  return terrainFromJson(parseJsonNoDuplicateKeys<Json>(in, file), "");
}

Json toJson(const terrain::TerrainSpec& spec) {
  Json j = {{"format", kTerrainFormat}, {"name", spec.name}};
  Json prof = Json::array();
  for (const Point& p : spec.profile) prof.push_back({p.x, p.y});
  j["profile"] = std::move(prof);
  if (!spec.forbidden.empty()) {
    Json fb = Json::array();
    for (const terrain::ForbiddenInterval& f : spec.forbidden)
      fb.push_back({{"from", f.from}, {"to", f.to}, {"label", f.label}});
    j["forbidden"] = std::move(fb);
  }
  if (!spec.obstacles.empty()) {
    Json ob = Json::array();
    for (const Polygon& poly : spec.obstacles) {
      Json pj = Json::array();
      for (const Point& p : poly) pj.push_back({p.x, p.y});
      ob.push_back(std::move(pj));
    }
    j["obstacles"] = std::move(ob);
  }
  Json rules = Json::object();
  if (std::isfinite(spec.rules.max_abs_height)) rules["max_abs_height"] = spec.rules.max_abs_height;
  if (std::isfinite(spec.rules.max_slope)) rules["max_slope"] = spec.rules.max_slope;
  if (spec.rules.edge_margin > 0.0) rules["edge_margin"] = spec.rules.edge_margin;
  if (!rules.empty()) j["rules"] = std::move(rules);
  return j;
}

std::string toText(const terrain::TerrainSpec& spec) {
  const Json j = toJson(spec);
  std::string out = "{\n";
  bool first = true;
  for (const auto& [key, value] : j.items()) {
    out += first ? "" : ",\n";
    first = false;
    out += "  " + Json(key).dump() + ": ";
    if (key == "profile" || key == "forbidden" || key == "obstacles") {
      out += "[";
      for (std::size_t i = 0; i < value.size(); ++i)
        out += (i ? ",\n    " : "\n    ") + value[i].dump();
      out += value.empty() ? "]" : "\n  ]";
    } else {
      out += value.dump();
    }
  }
  return out + "\n}\n";
}

Json toJson(const terrain::Segmentation& seg) {
  Json allowed = Json::array();
  for (const Interval& i : seg.allowed) allowed.push_back({i.from, i.to});
  Json forbidden = Json::array();
  for (const terrain::ForbiddenStretch& f : seg.forbidden)
    forbidden.push_back({{"from", f.from}, {"to", f.to}, {"reason", std::string(toString(f.reason))}});
  return {{"allowed", std::move(allowed)}, {"forbidden", std::move(forbidden)}};
}

Json toJson(const std::vector<terrain::Candidate>& candidates) {
  Json out = Json::array();
  for (const Candidate& c : candidates) out.push_back({{"x", c.x}, {"y", c.y}, {"margin", c.margin}});
  return out;
}

}  // namespace slipstep::io
