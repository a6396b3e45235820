#include <slipstep/io/generator_params.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include <slipstep/io/strict_json.hpp>

namespace slipstep::io {

using common::FieldError;

namespace {

using P = terrain::GeneratorParams;

std::string join(const std::vector<std::string_view>& v) {
  std::string s;
  for (std::string_view k : v) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

}  // namespace

std::string GeneratorField::flag() const {
  std::string f = "--" + std::string(key);
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

bool GeneratorField::usedBy(std::string_view kind) const {
  return kinds.empty() || std::find(kinds.begin(), kinds.end(), kind) != kinds.end();
}

std::string_view GeneratorField::helpFor(std::string_view kind) const {
  for (const auto& [k, h] : help_by_kind)
    if (k == kind) return h;
  return help;
}

const std::vector<GeneratorField>& generatorFields() {
  // Which kind reads what: terrain::generate (terrain/src/generators.cpp); the rules in the
  // help lines are the generators' own (terrain/include/slipstep/terrain/generators.hpp).
  static const std::vector<GeneratorField> fields{
      {"seed", "random seed (the same seed gives the same terrain)", {}, &P::seed,
       {{"stairs", "names the terrain only (the geometry is not random)"},
        {"gaps", "names the terrain only (the geometry is not random)"},
        {"ramp", "names the terrain only (the geometry is not random)"}}},
      {"length", "total length [m]", {"gaussian-steps", "water", "mixed"}, &P::length},
      {"lead_in", "flat start at height 0 [m], >= 0", {}, &P::lead_in},
      {"lead_out", "flat end [m], >= 0", {"stairs", "gaps", "ramp", "water"}, &P::lead_out,
       {{"stairs", "flat after the last tread [m], >= 0"},
        {"gaps", "flat after the last hole [m], >= 0"},
        {"ramp", "flat after the slope [m], >= 0"}}},
      {"step", "length of one constant-height piece [m], > 0", {"gaussian-steps"}, &P::step},
      {"sigma", "standard deviation of the piece heights [m], >= 0", {"gaussian-steps"}, &P::sigma},
      {"direction", "up or down", {"stairs"}, &P::direction},
      {"rise", "height of one step [m], > 0", {"stairs"}, &P::rise},
      {"run", "depth of one tread [m], > 0", {"stairs"}, &P::run},
      {"count", "how many: steps (stairs) or water intervals (water)", {"stairs", "water"}, &P::count,
       {{"stairs", "number of steps, >= 1"}, {"water", "number of water intervals, >= 0"}}},
      {"widths", "hole widths in order [m], comma separated, each > 0", {"gaps"}, &P::widths},
      {"spacing", "flat ground between two holes [m], > 0", {"gaps"}, &P::spacing},
      {"depth", "depth of the holes [m], > 0", {"gaps"}, &P::depth},
      {"grade", "slope dy/dx (< 0: downhill)", {"ramp"}, &P::grade},
      {"ramp_length", "horizontal length of the slope [m], > 0", {"ramp"}, &P::ramp_length},
      {"width_min", "narrowest water interval [m], > 0", {"water"}, &P::width_min},
      {"width_max", "widest water interval [m], >= --width-min", {"water"}, &P::width_max},
      {"min_gap", "least dry land between two water intervals [m], >= 0", {"water"}, &P::min_gap},
      {"max_abs_height", "rule: ground at |height| >= this is forbidden [m]", {}, &P::max_abs_height},
      {"max_slope", "rule: ground steeper than this |dy/dx| is forbidden", {}, &P::max_slope},
      {"edge_margin", "rule: footholds this close to a vertical step or a forbidden interval are forbidden [m]", {},
       &P::edge_margin},
  };
  return fields;
}

std::string_view generatorKindHelp(std::string_view kind) {
  static constexpr std::pair<std::string_view, std::string_view> kHelp[] = {
      {"gaussian-steps",
       "The paper's rough terrain (Piovan-Byl VI.A): a flat start, then piecewise-constant heights drawn "
       "from N(0, sigma^2), one every --step metres"},
      {"stairs", "A flat start, --count steps of --rise up or down with treads of --run, a flat end"},
      {"gaps", "Flat ground with holes of the given --widths and --depth (forbidden footholds), --spacing apart"},
      {"ramp", "Flat, a straight slope of --grade over --ramp-length, flat"},
      {"water", "Flat ground with --count forbidden water intervals placed at random (by --seed)"},
      {"mixed", "A random sequence (by --seed) of gaussian-steps, stairs, gaps, ramp and water pieces"},
  };
  for (const auto& [k, h] : kHelp)
    if (k == kind) return h;
  return {};
}

GeneratorRequest readGenerator(const Json& j, const std::string& path) {
  (void)readObject(j, path);
  const std::vector<std::string_view> kinds = terrain::generatorKinds();
  GeneratorRequest g;
  const std::string kind_path = sub(path, "kind");
  if (!j.contains("kind")) throw FieldError(kind_path, "is required: one of " + join(kinds));
  g.kind = stringAt(j, "kind", path);
  if (std::find(kinds.begin(), kinds.end(), g.kind) == kinds.end())
    throw FieldError(kind_path, "unknown '" + g.kind + "'; expected one of " + join(kinds));
  const auto& fields = generatorFields();
  for (const auto& item : j.items()) {
    // Named references, not a structured binding: lambdas below capture them (Clang 14,
    // which builds the fuzzer, cannot capture structured bindings).
    const std::string& key = item.key();
    const Json& v = item.value();
    if (key == "kind") continue;
    const std::string p = sub(path, key);
    const auto f = std::find_if(fields.begin(), fields.end(),
                                [&](const GeneratorField& x) { return x.key == key; });
    if (f == fields.end()) {
      std::vector<std::string_view> known;
      for (const auto& x : fields)
        if (x.usedBy(g.kind)) known.push_back(x.key);
      throw FieldError(p, "unknown field; " + g.kind + " reads kind, " + join(known));
    }
    if (!f->usedBy(g.kind))
      throw FieldError(p, "is not read by the " + g.kind + " generator (only by " + join(f->kinds) + ")");
    std::visit(
        [&](auto m) {
          using T = std::remove_reference_t<decltype(g.params.*m)>;
          T& out = g.params.*m;
          if constexpr (std::is_same_v<T, double>) {
            out = readFinite(v, p);
          } else if constexpr (std::is_same_v<T, std::optional<double>>) {
            out = readFinite(v, p);
          } else if constexpr (std::is_same_v<T, int>) {
            out = static_cast<int>(readInteger(v, p, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
          } else if constexpr (std::is_same_v<T, std::uint64_t>) {
            if (v.is_number_unsigned()) out = v.get<std::uint64_t>();
            else out = static_cast<std::uint64_t>(readInteger(v, p, 0, std::numeric_limits<std::int64_t>::max()));
          } else if constexpr (std::is_same_v<T, std::string>) {
            out = readString(v, p);
          } else {
            static_assert(std::is_same_v<T, std::vector<double>>);
            const Json& a = readArray(v, p, "of numbers");
            out.clear();
            for (std::size_t i = 0; i < a.size(); ++i) out.push_back(readFinite(a[i], element(p, i)));
          }
        },
        f->member);
  }
  return g;
}

terrain::TerrainSpec generateTerrain(const GeneratorRequest& g, const std::string& path) {
  try {
    return terrain::generate(g.kind, g.params);
  } catch (const std::invalid_argument& e) {
    // The generators say "<param>: rule"; anchor the parameter at the request's path.
    const std::string msg = e.what();
    const auto colon = msg.find(": ");
    if (colon == std::string::npos) throw FieldError(path, msg);
    throw FieldError(sub(path, msg.substr(0, colon)), msg.substr(colon + 2));
  }
}

Json generatorToJson(const GeneratorRequest& g) {
  Json j = Json::object();
  j["kind"] = g.kind;
  for (const GeneratorField& f : generatorFields()) {
    if (!f.usedBy(g.kind)) continue;
    const std::string key(f.key);
    std::visit(
        [&](auto m) {
          const auto& v = g.params.*m;
          using T = std::remove_cvref_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::optional<double>>) {
            if (v) j[key] = *v;
          } else {
            j[key] = v;
          }
        },
        f.member);
  }
  return j;
}

}  // namespace slipstep::io
