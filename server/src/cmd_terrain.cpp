#include "cmd_terrain.hpp"

#include <fstream>
#include <iostream>
#include <string>

#include <slipstep/terrain/generators.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/terrain/svg.hpp>
#include <slipstep/terrain/terrain_json.hpp>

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
    tr::GeneratorParams& p = params_;
    gen_->add_option("--seed", p.seed, "random seed")->capture_default_str();
    gen_->add_option("--length", p.length, "total length [m] (gaussian-steps, water, mixed)")->capture_default_str();
    gen_->add_option("--lead-in", p.lead_in, "flat start [m]")->capture_default_str();
    gen_->add_option("--lead-out", p.lead_out, "flat end [m]")->capture_default_str();
    gen_->add_option("--step", p.step, "piece length [m] (gaussian-steps)")->capture_default_str();
    gen_->add_option("--sigma", p.sigma, "height standard deviation [m] (gaussian-steps)")->capture_default_str();
    gen_->add_option("--direction", p.direction, "up or down (stairs)")->capture_default_str();
    gen_->add_option("--rise", p.rise, "step height [m] (stairs)")->capture_default_str();
    gen_->add_option("--run", p.run, "tread depth [m] (stairs)")->capture_default_str();
    gen_->add_option("--count", p.count, "number of steps (stairs) or intervals (water)")->capture_default_str();
    gen_->add_option("--widths", p.widths, "hole widths [m] (gaps)")->delimiter(',');
    gen_->add_option("--spacing", p.spacing, "ground between holes [m] (gaps)")->capture_default_str();
    gen_->add_option("--depth", p.depth, "hole depth [m] (gaps)")->capture_default_str();
    gen_->add_option("--grade", p.grade, "slope dy/dx (ramp)")->capture_default_str();
    gen_->add_option("--ramp-length", p.ramp_length, "horizontal length of the slope [m] (ramp)")->capture_default_str();
    gen_->add_option("--width-min", p.width_min, "narrowest interval [m] (water)")->capture_default_str();
    gen_->add_option("--width-max", p.width_max, "widest interval [m] (water)")->capture_default_str();
    gen_->add_option("--min-gap", p.min_gap, "least dry land between intervals [m] (water)")->capture_default_str();
    gen_->add_option("--max-abs-height", p.max_abs_height, "rule override [m]");
    gen_->add_option("--max-slope", p.max_slope, "rule override");
    gen_->add_option("--edge-margin", p.edge_margin, "rule override [m]");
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
    app_->add_option("--resolution", resolution_, "candidate foothold spacing [m]")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    app_->add_flag("--candidates", with_candidates_, "also list the candidate footholds");
    app_->add_option("--svg", svg_, "write an SVG picture of the segmentation here");
    app_->add_flag("--compact", compact_, "print JSON on one line");
  }

  [[nodiscard]] CLI::App* app() const override { return app_; }

  int run() override {
    const tr::Terrain t = tr::loadTerrainFile(file_);
    const tr::Segmentation seg = tr::segment(t);
    tr::Json out = tr::toJson(seg);
    if (with_candidates_) {
      out["resolution"] = resolution_;
      out["candidates"] = tr::toJson(tr::candidates(t, seg, resolution_));
    }
    std::cout << out.dump(compact_ ? -1 : 2) << "\n";
    if (!svg_.empty()) tr::plotTerrain(t, seg).write(svg_);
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
