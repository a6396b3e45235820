#include "cmd_terrain.hpp"

#include <fstream>
#include <iostream>
#include <string>
#include <type_traits>
#include <variant>

#include <slipstep/terrain/generators.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/terrain/svg.hpp>
#include <slipstep/terrain/terrain_json.hpp>

#include "generator_params.hpp"
#include "plan_codec.hpp"

namespace slipstep::server {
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

class TerrainCommand final : public Command {
 public:
  explicit TerrainCommand(CLI::App& parent) {
    app_ = parent.add_subcommand("terrain", "Terrain tools");
    gen_ = app_->add_subcommand("generate", "Generate a terrain document (deterministic by seed)");
    app_->require_subcommand(1);
    std::string kinds;
    for (std::string_view k : tr::generatorKinds()) kinds += (kinds.empty() ? "" : ", ") + std::string(k);
    gen_->add_option("kind", kind_, "one of: " + kinds)->required();
    gen_->add_option("-o,--output", output_, "output file ('-' for stdout)")->default_val("-");
    // One table of parameters for these flags and the experiments' JSON `generator`.
    for (const GeneratorField& f : generatorFields()) {
      std::visit(
          [&](auto m) {
            auto& v = params_.*m;
            using T = std::remove_reference_t<decltype(v)>;
            CLI::Option* o = gen_->add_option(f.flag(), v, std::string(f.help));
            if constexpr (std::is_same_v<T, std::vector<double>>) o->delimiter(',');
            else if constexpr (!std::is_same_v<T, std::optional<double>>) o->capture_default_str();
          },
          f.member);
    }
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const tr::Terrain t(tr::generate(kind_, params_));  // validated before it is written
    writeOut(output_, tr::toText(t.spec()));
    if (output_ != "-")
      std::cerr << "slipstep terrain: wrote " << output_ << " (" << t.profile().size()
                << " points, " << t.xMax() - t.xMin() << " m)\n";
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  CLI::App* gen_ = nullptr;
  std::string kind_, output_ = "-";
  tr::GeneratorParams params_;
};

class SegmentCommand final : public Command {
 public:
  explicit SegmentCommand(CLI::App& parent) {
    app_ = parent.add_subcommand(
        "segment", "Segment a terrain into allowed and forbidden footholds; print JSON "
                   "{allowed, forbidden[, candidates]}");
    app_->add_option("terrain", file_, "terrain document (slipstep.terrain/1)")->required();
    app_->add_option("--resolution", resolution_, "candidate foothold spacing [m], in [0.01, 10]; at most 5e6 candidates")
        ->capture_default_str();
    app_->add_flag("--candidates", with_candidates_, "also list the candidate footholds");
    app_->add_option("--svg", svg_, "write an SVG picture of the segmentation here");
    app_->add_flag("--compact", compact_, "print JSON on one line");
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const tr::Terrain t = tr::loadTerrainFile(file_);
    checkResolution(resolution_, t.xMax() - t.xMin(), "--resolution");  // given or not, never ignored
    const tr::Json out =
        segmentToJson(t, with_candidates_ ? std::optional<double>(resolution_) : std::nullopt, "--resolution");
    std::cout << out.dump(compact_ ? -1 : 2) << "\n";
    if (!svg_.empty()) tr::plotTerrain(t, tr::segment(t)).write(svg_);
    return kExitOk;
  }

 private:
  CLI::App* app_ = nullptr;
  std::string file_, svg_;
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

}  // namespace slipstep::server
