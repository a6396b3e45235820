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
#include <slipstep/io/heightmap_json.hpp>
#include <slipstep/terrain/heightmap.hpp>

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
    app_ = parent.add_subcommand("terrain",
                                 "Terrain tools: generate a terrain document (terrain generate KIND), slice an elevation "
                                 "map along a line (terrain slice MAP), sweep a terrain into a map (terrain rasterise)");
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
    addSlice();
    addRasterise();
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
    if (slice_->parsed()) return runSlice();
    if (rasterise_->parsed()) return runRasterise();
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
  // `terrain slice MAP --from X,Y --heading RAD ...`: the sagittal terrain along a line.
  void addSlice() {
    slice_ = app_->add_subcommand(
        "slice",
        "Slice an elevation map (slipstep.heightmap/1) along a line into a sagittal terrain (slipstep.terrain/1): "
        "bilinear heights between cell centres, vertical steps where neighbouring cells differ by more than the step "
        "threshold, unknown cells forbidden, and cells forbidden by the 2-D rules (cross-slope, roughness in a "
        "foot-sized window). The terrain's x is the distance along the line from --from.");
    slice_->add_option("MAP", slice_map_, "elevation map document (slipstep.heightmap/1)")->required();
    slice_->add_option("--from", slice_from_, "start of the line in the map frame: X,Y [m] (on the map)")
        ->delimiter(',')->expected(2)->required();
    slice_->add_option("--heading", slice_options_.heading, "direction of the line from the map's x axis [rad]")->required();
    slice_->add_option("--length", slice_length_, "length of the slice [m] (default: to the map's edge)");
    slice_->add_option("--step-threshold", slice_step_,
                       "neighbouring cells differing by more are a vertical step [m] (default: the resolution, a rise "
                       "steeper than 45 degrees)");
    slice_->add_option("--max-cross-slope", slice_options_.max_cross_slope,
                       "forbid cells whose slope across the line exceeds this (dz/dn; default: none)");
    slice_->add_option("--max-roughness", slice_options_.max_roughness,
                       "forbid cells where the foot window's heights leave their least-squares plane by more [m] "
                       "(default: none)");
    slice_->add_option("--foot-size", slice_foot_, "side of the square foot window [m] (default: three cells)");
    slice_->add_option("--edge-margin", slice_options_.rules.edge_margin,
                       "the terrain's rule: forbidden within this of a vertical step or forbidden stretch [m]")
        ->capture_default_str();
    slice_->add_option("--max-slope", slice_max_slope_, "the terrain's rule: forbid profile segments steeper than this");
    slice_->add_option("-o,--output", output_, "write the terrain document here (default, or '-': stdout)");
    slice_->add_option("--svg", slice_svg_, "also draw the sliced terrain and its segmentation here (SVG)");
    slice_->footer(exitCodesFooter("the terrain document is written", ""));
  }

  int runSlice() {
    const tr::HeightMap map = io::loadHeightMapFile(slice_map_);
    tr::SliceOptions o = slice_options_;
    o.from_x = slice_from_.at(0);
    o.from_y = slice_from_.at(1);
    if (slice_length_) o.length = *slice_length_;
    if (slice_step_) o.step_threshold = *slice_step_;
    if (slice_foot_) o.foot_size = *slice_foot_;
    if (slice_max_slope_) o.rules.max_slope = *slice_max_slope_;
    tr::TerrainSpec spec;
    try {
      spec = tr::sliceHeightMap(map, o);
    } catch (const common::FieldError& e) {  // the fields are this command's flags
      std::string flag = "--" + e.path();
      std::replace(flag.begin(), flag.end(), '_', '-');
      throw common::FieldError(flag, e.rule());
    }
    const tr::Terrain t(spec);  // validated before it is written
    writeOut(output_, io::slicedTerrainToJson(t.spec(), map, o).dump(1) + "\n");
    if (!slice_svg_.empty()) render::plotTerrain(t, tr::segment(t)).write(slice_svg_);
    if (output_ != "-")
      std::cerr << "slipstep terrain slice: wrote " << output_ << " (" << t.profile().size() << " points, "
                << t.xMax() - t.xMin() << " m, " << t.forbidden().size() << " forbidden stretches)\n";
    return kExitOk;
  }

  // `terrain rasterise TERRAIN --resolution R --width W`: the profile swept sideways into a map.
  void addRasterise() {
    rasterise_ = app_->add_subcommand(
        "rasterise",
        "Sweep a sagittal terrain sideways into an elevation map (slipstep.heightmap/1): cells of --resolution along "
        "x from the profile's start, --width wide (y centred on 0), each the ground height at its centre. Slicing it "
        "back along heading 0 from (x_start, 0) gives the terrain to within a cell.");
    rasterise_->add_option("TERRAIN", rasterise_terrain_, "terrain document (slipstep.terrain/1)")->required();
    rasterise_->add_option("--resolution", rasterise_resolution_, "cell side [m]")->required();
    rasterise_->add_option("--width", rasterise_width_, "map width across x [m]")->capture_default_str();
    rasterise_->add_option("-o,--output", output_, "write the map document here (default, or '-': stdout)");
    rasterise_->footer(exitCodesFooter("the map document is written", ""));
  }

  int runRasterise() {
    const tr::Terrain t = io::loadTerrainFile(rasterise_terrain_);
    if (!(rasterise_resolution_ > 0.0) || !std::isfinite(rasterise_resolution_))
      throw common::FieldError("--resolution", "must be > 0 m and finite");
    if (!(rasterise_width_ >= 2 * rasterise_resolution_) || !std::isfinite(rasterise_width_))
      throw common::FieldError("--width", "must be at least two cells (2 x --resolution) and finite");
    const auto cols = static_cast<std::size_t>(std::llround(rasterise_width_ / rasterise_resolution_));
    tr::HeightMap m;
    try {
      m = tr::rasteriseProfile(t, rasterise_resolution_, cols);
    } catch (const common::FieldError& e) {
      throw common::FieldError("--resolution", e.rule());
    }
    writeOut(output_, io::heightMapToJson(m).dump() + "\n");
    if (output_ != "-")
      std::cerr << "slipstep terrain rasterise: wrote " << output_ << " (" << m.rows << " x " << m.cols << " cells)\n";
    return kExitOk;
  }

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
  CLI::App* slice_ = nullptr;
  std::string slice_map_, slice_svg_;
  std::vector<double> slice_from_;
  tr::SliceOptions slice_options_;
  std::optional<double> slice_length_, slice_step_, slice_foot_, slice_max_slope_;
  CLI::App* rasterise_ = nullptr;
  std::string rasterise_terrain_;
  double rasterise_resolution_ = 0.0, rasterise_width_ = 1.0;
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
