#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <slipstep/render/terrain_svg.hpp>
#include <slipstep/common/strict_fields.hpp>

#include <slipstep/terrain/generators.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/plot/svg_plot.hpp>
#include <slipstep/io/terrain_json.hpp>

#include <slipstep/io/generator_params.hpp>
#include <slipstep/io/plan_codec.hpp>

namespace slipstep::app {

using io::Json;
namespace {

namespace tr = slipstep::terrain;

// Writes text to a file, or stdout for "-"; the error names the file.
void writeOut(const std::string& file, const std::string& text) {
  if (file == "-") {
    std::cout << text;
    return;
  }
  std::ofstream out(file);
  if (!out || !(out << text)) throw std::runtime_error(file + ": cannot write the file");
}

std::string joinNames(const std::vector<std::string_view>& v) {
  std::string s;
  for (std::string_view k : v) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

std::string number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// A rule override's default for a kind: the rule its generator writes when none is given.
double ruleDefault(const tr::Rules& r, std::string_view key) {
  if (key == "max_abs_height") return r.max_abs_height;
  if (key == "max_slope") return r.max_slope;
  if (key == "edge_margin") return r.edge_margin;
  // Every optional field of GeneratorParams is a rule override; a new one must be added here.
  throw std::logic_error("generator field '" + std::string(key) + "' is not a rule override");
}

// `slipstep terrain generate KIND [flags]`. Each kind is a CLI11 subcommand of `generate` that
// registers only the fields that kind reads (from the one table in generator_params.cpp), so
// that `generate KIND --help` lists that kind's parameters with their defaults and a flag of
// another kind is refused by name instead of being silently ignored.
class TerrainCommand final : public Command {
 public:
  explicit TerrainCommand(CLI::App& parent) {
    app_ = parent.add_subcommand("terrain", "Terrain tools: generate a terrain document (terrain generate KIND)");
    app_->require_subcommand(1);
    app_->footer(exitCodesFooter("the terrain document is written", ""));
    gen_ = app_->add_subcommand(
        "generate", "Generate a terrain document (slipstep.terrain/1) of one kind, deterministic by seed");
    gen_->require_subcommand(1);
    // The kinds are this command's subcommands: its usage line says KIND, not SUBCOMMAND (set
    // before the kinds are added, which inherit this formatter and have nothing to label).
    auto format = std::make_shared<CLI::Formatter>();
    format->label("SUBCOMMAND", "KIND");
    gen_->formatter(format);
    gen_->footer("Run 'slipstep terrain generate KIND --help' for the parameters of KIND and their defaults.\n\n" +
                 exitCodesFooter("the terrain document is written", ""));
    // Flags before KIND (`terrain generate --seed 4 stairs`) were accepted when KIND was a
    // positional: `generate` still takes every field, hidden from its --help and into the same
    // parameters, and the kind's callback refuses those the kind does not read.
    gen_->add_option("-o,--output", output_)->group("");
    for (const io::GeneratorField& f : io::generatorFields())
      given_before_kind_.emplace_back(&f, addField(*gen_, f, "")->group(""));
    for (std::string_view kind : tr::generatorKinds()) {
      CLI::App* k = gen_->add_subcommand(std::string(kind), std::string(io::generatorKindHelp(kind)));
      k->group("Kinds");
      k->add_option("-o,--output", output_, "write the terrain document here (default, or '-': stdout)");
      // The rules a kind applies when no override is given, read from what its generator
      // writes, so that the help cannot drift from terrain/src/generators.cpp.
      const tr::Rules rules = tr::generate(kind, tr::GeneratorParams{}).rules;
      for (const io::GeneratorField& f : io::generatorFields()) {
        if (!f.usedBy(kind)) continue;
        CLI::Option* o = addField(*k, f, std::string(f.helpFor(kind)));
        if (std::holds_alternative<std::optional<double> tr::GeneratorParams::*>(f.member)) {
          const double d = ruleDefault(rules, f.key);
          if (std::isfinite(d)) o->default_str(number(d));
          else o->description(o->get_description() + " (default: none)");
        }
      }
      k->footer(exitCodesFooter("the terrain document is written", ""));
      k->callback([this, kind] { refuseFlagsOfOtherKinds(kind); });
      kinds_.push_back(k);
    }
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  [[nodiscard]] std::string explainUnplaced(const CLI::App& where, std::string_view word) const override {
    const std::vector<std::string_view> kinds = tr::generatorKinds();
    if (&where == gen_) {
      if (word.empty()) return "a terrain kind is required: one of " + joinNames(kinds);
      if (word.front() == '-') return {};  // an unknown flag: the generic "did you mean"
      const std::string near = common::nearestName(word, kinds);
      return "unknown terrain kind '" + std::string(word) + "'" +
             (near.empty() ? ";" : "; did you mean '" + near + "'?") + " kinds: " + joinNames(kinds);
    }
    if (where.get_parent() == gen_ && !word.empty() && word.front() == '-') {
      const std::string flag(word.substr(0, word.find('=')));
      for (const io::GeneratorField& f : io::generatorFields())
        if (f.flag() == flag) return notForKind(f, where.get_name());
    }
    return {};
  }

  int run() override {
    std::string kind;
    for (const CLI::App* k : kinds_)
      if (k->parsed()) kind = k->get_name();
    const tr::Terrain t(generate(kind));  // validated before it is written
    writeOut(output_, io::toText(t.spec()));
    if (output_ != "-")
      std::cerr << "slipstep terrain: wrote " << output_ << " (" << t.profile().size()
                << " points, " << t.xMax() - t.xMin() << " m)\n";
    return kExitOk;
  }

 private:
  // Registers field `f` on `app`, bound to params_, showing its default.
  CLI::Option* addField(CLI::App& app, const io::GeneratorField& f, const std::string& help) {
    return std::visit(
        [&](auto m) -> CLI::Option* {
          auto& v = params_.*m;
          using T = std::remove_reference_t<decltype(v)>;
          CLI::Option* o = app.add_option(f.flag(), v, help);
          if constexpr (std::is_same_v<T, std::vector<double>>) {
            o->delimiter(',');
            std::string d;
            for (double x : v) d += (d.empty() ? "" : ",") + number(x);
            o->default_str(d);
          } else if constexpr (!std::is_same_v<T, std::optional<double>>) {
            o->capture_default_str();
          }
          return o;
        },
        f.member);
  }

  // "--sigma does not apply to stairs (only to gaussian-steps); stairs takes -o, --seed, ..."
  static std::string notForKind(const io::GeneratorField& f, std::string_view kind) {
    std::string takes = "-o";
    for (const io::GeneratorField& g : io::generatorFields())
      if (g.usedBy(kind)) takes += ", " + g.flag();
    return f.flag() + " does not apply to " + std::string(kind) + " (only to " + joinNames(f.kinds) + "); " +
           std::string(kind) + " takes " + takes;
  }

  // A flag given before KIND that KIND does not read is refused as if given after it.
  void refuseFlagsOfOtherKinds(std::string_view kind) const {
    for (const auto& [f, o] : given_before_kind_)
      if (o->count() > 0 && !f->usedBy(kind)) throw UsageError(notForKind(*f, kind));
  }

  // terrain::generate, with its "step: must be > 0, got 0" naming the flag (--step).
  tr::TerrainSpec generate(const std::string& kind) const {
    try {
      return tr::generate(kind, params_);
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      const auto colon = msg.find(": ");
      if (colon == std::string::npos) throw;
      std::string flag = "--" + msg.substr(0, colon);
      std::replace(flag.begin(), flag.end(), '_', '-');
      throw common::FieldError(flag, msg.substr(colon + 2));
    }
  }

  CLI::App* app_ = nullptr;
  CLI::App* gen_ = nullptr;
  std::vector<CLI::App*> kinds_;
  std::vector<std::pair<const io::GeneratorField*, CLI::Option*>> given_before_kind_;
  std::string output_ = "-";
  tr::GeneratorParams params_;
};

class SegmentCommand final : public Command {
 public:
  explicit SegmentCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "segment", "Segment a terrain into allowed and forbidden footholds; write JSON "
                   "{allowed, forbidden[, candidates]}");
    app_->add_option("TERRAIN", file_, "terrain document (slipstep.terrain/1)")->required();
    app_->add_option("-o,--output", output_, "write the JSON here (default: stdout)");
    app_->add_option("--resolution", resolution_, "candidate foothold spacing [m], in [0.01, 10]; at most 5e6 candidates")
        ->capture_default_str();
    app_->add_flag("--candidates", with_candidates_, "also list the candidate footholds");
    app_->add_option("--svg", svg_, "write an SVG picture of the segmentation here");
    app_->add_flag("--compact", compact_, "print JSON on one line");
    app_->footer(exitCodesFooter("the segmentation is written", ""));
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const tr::Terrain t = io::loadTerrainFile(file_);
    // Given or not, never ignored: its range always, the candidate count only when they are built.
    io::checkResolution(resolution_, with_candidates_ ? t.xMax() - t.xMin() : 0.0, "--resolution");
    const io::Json out =
        io::segmentToJson(t, with_candidates_ ? std::optional<double>(resolution_) : std::nullopt, "--resolution");
    const std::string text = out.dump(compact_ ? -1 : 2) + "\n";
    if (output_.empty()) std::cout << text;
    else writeTextFile(output_, text);
    if (!svg_.empty()) render::plotTerrain(t, tr::segment(t)).write(svg_);
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string file_, output_, svg_;
  double resolution_ = 0.1;
  bool with_candidates_ = false, compact_ = false;
};

}  // namespace

std::unique_ptr<Command> makeTerrainCommand(CLI::App& parent) {
  return std::make_unique<TerrainCommand>(parent);
}
std::unique_ptr<Command> makeSegmentCommand(CLI::App& parent) {
  return std::make_unique<SegmentCommand>(parent);
}

}  // namespace slipstep::app
