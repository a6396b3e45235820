#include <slipstep/io/gait_codec.hpp>
#include <slipstep/io/file_access.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string_view>

#include <slipstep/execution/robots/guo4.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

namespace guo4 = execution::guo4;

constexpr std::string_view kKeyPrefix = "guo-gait/1 ";

guo4::PhaseDecisions readPhase(const Json& j, const std::string& path, int columns) {
  checkFields(readObject(j, path), path, {"nlopt_result", "evaluations", "torques"});
  guo4::PhaseDecisions d;
  // NLopt's codes: NLOPT_FORCED_STOP .. NLOPT_MAXTIME_REACHED.
  d.nlopt_result = static_cast<int>(readInteger(required(j, "nlopt_result", path), sub(path, "nlopt_result"), -5, 6));
  d.evaluations =
      static_cast<int>(readInteger(required(j, "evaluations", path), sub(path, "evaluations"), 0, 1'000'000'000));
  const std::string tp = sub(path, "torques");
  const Json& t = required(j, "torques", path);
  if (!t.is_array() || t.empty()) throw FieldError(tp, "must be a non-empty array of rows (one per interval)");
  d.torques.resize(static_cast<Eigen::Index>(t.size()), columns);
  for (std::size_t k = 0; k < t.size(); ++k) {
    const std::string rp = element(tp, k);
    const Json& row = t[k];
    if (!row.is_array() || row.size() != static_cast<std::size_t>(columns))
      throw FieldError(rp, "must be an array of " + std::to_string(columns) +
                               (columns == 2 ? " torques (knee, hip; N m)" : " torques (ankle, knee, hip; N m)"));
    for (std::size_t a = 0; a < row.size(); ++a)
      d.torques(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(a)) = readFinite(row[a], element(rp, a));
  }
  return d;
}

// 17 significant digits read back to the same double; "-0.0" and "3.0" so that the reader
// sees floating-point numbers (a JSON "-0" is the integer 0: the sign would be lost).
std::string exactNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(const std::string& s) { return Json(s).dump(); }

void writePhase(std::string& out, const char* name, const guo4::PhaseDecisions& d) {
  out += "      \"";
  out += name;
  out += "\": {\"nlopt_result\": " + std::to_string(d.nlopt_result) + ", \"evaluations\": " +
         std::to_string(d.evaluations) + ", \"torques\": [\n";
  for (Eigen::Index k = 0; k < d.torques.rows(); ++k) {
    out += "        [";
    for (Eigen::Index a = 0; a < d.torques.cols(); ++a) out += (a > 0 ? ", " : "") + exactNumber(d.torques(k, a));
    out += k + 1 < d.torques.rows() ? "],\n" : "]\n";
  }
  out += "      ]}";
}

}  // namespace

guo4::GaitLibrary gaitLibraryFromJson(const Json& j) {
  checkFields(readObject(j, ""), "", {"format", "notes", "gaits"});
  checkFormat(j, "", kGaitLibraryFormat, FormatField::required);
  if (const Json* notes = optional(j, "notes")) (void)readString(*notes, "notes");
  const Json& gaits = readArray(required(j, "gaits", ""), "gaits");
  guo4::GaitLibrary lib;
  std::map<std::string, std::size_t> first;
  for (std::size_t i = 0; i < gaits.size(); ++i) {
    const std::string p = element("gaits", i);
    const Json& e = readObject(gaits[i], p);
    checkFields(e, p, {"key", "flight", "stance"});
    const Json& k = required(e, "key", p);
    if (!k.is_string() || k.get<std::string>().rfind(kKeyPrefix, 0) != 0)
      throw FieldError(p + ".key", "must be a string starting with \"" + std::string(kKeyPrefix) + "\"");
    const std::string key = k.get<std::string>();
    if (const auto it = first.find(key); it != first.end())
      throw FieldError(p + ".key", "repeats the key of gaits[" + std::to_string(it->second) + "]");
    first.emplace(key, i);
    guo4::GaitDecisions d;
    const bool fl = e.contains("flight"), st = e.contains("stance");
    if (fl != st) throw FieldError(p + (fl ? ".stance" : ".flight"), "is required with " + std::string(fl ? "flight" : "stance"));
    if (fl) {
      d.flight = readPhase(e["flight"], p + ".flight", 2);
      d.stance = readPhase(e["stance"], p + ".stance", 3);
    }
    lib.gaits.emplace(key, std::move(d));
  }
  return lib;
}

std::string gaitLibraryToText(const guo4::GaitLibrary& library) {
  std::string out = "{\n  \"format\": \"";
  out += kGaitLibraryFormat;
  out += "\",\n  \"notes\": \"Stored Guo 4-link gaits: the decision variables of each optimised gait, keyed by model, "
         "options and command (data/gaits/README.md). Regenerate with scripts/regenerate-gaits.sh.\",\n";
  out += "  \"gaits\": [";
  bool first = true;
  for (const auto& [key, d] : library.gaits) {
    out += first ? "\n" : ",\n";
    first = false;
    out += "    {\n      \"key\": " + quoted(key);
    if (d.flight.torques.size() > 0 || d.stance.torques.size() > 0) {
      out += ",\n";
      writePhase(out, "flight", d.flight);
      out += ",\n";
      writePhase(out, "stance", d.stance);
    }
    out += "\n    }";
  }
  out += first ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

std::shared_ptr<const guo4::GaitLibrary> loadGaitLibrary(const std::string& file, const std::string& field) {
  try {
    return std::make_shared<const guo4::GaitLibrary>(gaitLibraryFromJson(readRequestFile(file)));
  } catch (const FieldError& e) {
    const std::string where = e.path() == file ? "" : e.path() + ": ";
    throw FieldError(field, file + ": " + where + e.rule());
  }
}

std::string conventionalGaitLibraryFile(const std::string& model_file) {
  const std::filesystem::path m(model_file);
  return (m.parent_path() / ".." / "gaits" / (m.stem().string() + ".gaits.json")).lexically_normal().string();
}

std::shared_ptr<const guo4::GaitLibrary> gaitLibraryFor(const multibody::Robot& robot, const std::string& model_file,
                                                     const GaitLibraryChoice& choice, const std::string& field) {
  using Mode = GaitLibraryChoice::Mode;
  if (!execution::guo4::isHopper(robot)) {
    if (choice.mode == Mode::file)
      throw FieldError(field, "'" + robot.name + "' optimises no gaits: only the Guo 4-link hopper's executor reads a gait library");
    return nullptr;
  }
  if (choice.mode == Mode::none) return nullptr;
  if (choice.mode == Mode::file) return loadGaitLibrary(choice.file, field);
  const std::string file = conventionalGaitLibraryFile(model_file);
  // Confined, a conventional file outside the roots is as absent as a missing one: neither is
  // probed nor named.
  if (const FileRoots* roots = fileRoots(); roots && !roots->check(file).empty()) return nullptr;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return nullptr;
  return loadGaitLibrary(file, field);
}

}  // namespace slipstep::io
