#include <slipstep/io/terrain_json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <slipstep/io/json_parse.hpp>
#include <slipstep/common/strict_fields.hpp>

namespace slipstep::io {

using common::FieldError;

using terrain::Candidate;
using terrain::Interval;
using terrain::Point;
using terrain::Polygon;
namespace {

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

double number(const Json& v, const std::string& path) {
  if (!v.is_number()) throw FieldError(path, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw FieldError(path, "must be a finite number");
  return d;
}

Point point(const Json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 2) throw FieldError(path, "must be an [x, y] pair");
  return {number(v[0], index(path, 0)), number(v[1], index(path, 1))};
}

const Json& array(const Json& obj, const char* key, const std::string& path) {
  const Json& v = obj.at(key);
  if (!v.is_array()) throw FieldError(join(path, key), "must be an array");
  return v;
}

terrain::TerrainSpec specFromJson(const Json& j, const std::string& path) {
  if (!j.is_object()) throw FieldError(path.empty() ? "(document)" : path, "must be a JSON object");
  common::checkKnownFields(j, path, {"format", "name", "profile", "forbidden", "obstacles", "rules"});
  if (!j.contains("format")) throw FieldError(join(path, "format"), "is required");
  if (!j["format"].is_string() || j["format"].get<std::string>() != kTerrainFormat)
    throw FieldError(join(path, "format"),
                       "unknown format " + j["format"].dump() + "; expected \"" + kTerrainFormat + "\"");
  terrain::TerrainSpec s;
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw FieldError(join(path, "name"), "must be a string");
    s.name = j["name"].get<std::string>();
  }
  if (!j.contains("profile")) throw FieldError(join(path, "profile"), "is required");
  const Json& prof = array(j, "profile", path);
  if (prof.size() > terrain::Terrain::kMaxProfilePoints)
    throw FieldError(join(path, "profile"), "has " + std::to_string(prof.size()) +
                                                  " points; at most 1000000 are accepted");
  s.profile.reserve(prof.size());
  for (std::size_t i = 0; i < prof.size(); ++i)
    s.profile.push_back(point(prof[i], index(join(path, "profile"), i)));
  if (j.contains("forbidden")) {
    const Json& fb = array(j, "forbidden", path);
    for (std::size_t i = 0; i < fb.size(); ++i) {
      const std::string p = index(join(path, "forbidden"), i);
      const Json& f = fb[i];
      if (!f.is_object()) throw FieldError(p, "must be an object {from, to, label}");
      common::checkKnownFields(f, p, {"from", "to", "label"});
      if (!f.contains("from")) throw FieldError(p + ".from", "is required");
      if (!f.contains("to")) throw FieldError(p + ".to", "is required");
      terrain::ForbiddenInterval fi{number(f["from"], p + ".from"), number(f["to"], p + ".to"), ""};
      if (f.contains("label")) {
        if (!f["label"].is_string()) throw FieldError(p + ".label", "must be a string");
        fi.label = f["label"].get<std::string>();
      }
      s.forbidden.push_back(std::move(fi));
    }
  }
  if (j.contains("obstacles")) {
    const Json& ob = array(j, "obstacles", path);
    for (std::size_t i = 0; i < ob.size(); ++i) {
      const std::string p = index(join(path, "obstacles"), i);
      if (!ob[i].is_array()) throw FieldError(p, "must be an array of [x, y] vertices");
      Polygon poly;
      for (std::size_t k = 0; k < ob[i].size(); ++k) poly.push_back(point(ob[i][k], index(p, k)));
      s.obstacles.push_back(std::move(poly));
    }
  }
  if (j.contains("rules")) {
    const Json& r = j["rules"];
    const std::string p = join(path, "rules");
    if (!r.is_object()) throw FieldError(p, "must be an object");
    common::checkKnownFields(r, p, {"max_abs_height", "max_slope", "edge_margin"});
    if (r.contains("max_abs_height")) s.rules.max_abs_height = number(r["max_abs_height"], p + ".max_abs_height");
    if (r.contains("max_slope")) s.rules.max_slope = number(r["max_slope"], p + ".max_slope");
    if (r.contains("edge_margin")) s.rules.edge_margin = number(r["edge_margin"], p + ".edge_margin");
  }
  return s;
}

}  // namespace

terrain::Terrain terrainFromJson(const Json& j, const std::string& path) {
  terrain::TerrainSpec spec = specFromJson(j, path);
  try {
    return terrain::Terrain(std::move(spec));
  } catch (const FieldError& e) {  // re-anchor the spec-relative path in the document
    throw FieldError(join(path, e.path()), e.rule());
  }
}

terrain::Terrain loadTerrainFile(const std::string& file) {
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
