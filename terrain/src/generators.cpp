#include <slipstep/terrain/generators.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace slipstep::terrain {
namespace {

constexpr std::array<std::string_view, 6> kKinds{"gaussian-steps", "stairs", "gaps",
                                                 "ramp",           "water",  "mixed"};

/// Smallest width, step, run, ... a generator accepts [m]: far above the spacing of doubles
/// at kMaxGeneratedLength (~1e-10 m), so every feature keeps a positive length.
constexpr double kMinFeature = 1e-6;
/// Mixed terrains: pieces are kMixedMinPiece..kMixedMaxPiece long; none puts more than
/// 5 profile points per metre, so length <= kMaxGeneratedLength / 10 keeps the profile far
/// below Terrain::kMaxProfilePoints.
constexpr double kMixedMinPiece = 4.0;
constexpr double kMixedMaxPiece = 12.0;
constexpr double kMixedMaxLength = kMaxGeneratedLength / 10.0;

// Platform-independent random numbers: mt19937_64's output sequence is fixed by the
// standard; the mappings below are ours (the std distributions are implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t raw() { return engine_(); }
  /// Uniform on [0, 1), 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform01(); }
  /// Uniform integer in [0, n), n >= 1.
  int index(int n) {
    const int i = static_cast<int>(uniform01() * static_cast<double>(n));
    return std::min(i, n - 1);
  }
  /// Standard normal by Box-Muller; values come in pairs (cos, then sin).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform01();  // (0, 1]: log is finite
    const double u2 = uniform01();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

std::string numberText(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

[[noreturn]] void fail(std::string_view name, const std::string& rule) {
  throw std::invalid_argument(std::string(name) + ": " + rule);
}

/// A length [m]: finite, > 0 (or >= 0 when zero_ok), at least kMinFeature when positive and
/// not zero_ok, at most kMaxGeneratedLength.
void requireLength(std::string_view name, double v, bool zero_ok) {
  if (zero_ok) {
    if (!(v >= 0.0)) fail(name, "must be >= 0, got " + numberText(v));
  } else {
    if (!(v > 0.0)) fail(name, "must be > 0, got " + numberText(v));
  }
  if (!std::isfinite(v)) fail(name, "must be finite, got " + numberText(v));
  if (v > kMaxGeneratedLength)
    fail(name, "must be <= " + numberText(kMaxGeneratedLength) + " m, got " + numberText(v));
  if (!zero_ok && v < kMinFeature)
    fail(name, "must be >= " + numberText(kMinFeature) + " m (smallest feature), got " + numberText(v));
}

void requireCount(std::string_view name, int v, int min) {
  if (v < min) fail(name, "must be >= " + std::to_string(min) + ", got " + std::to_string(v));
  if (v > kMaxGeneratedCount)
    fail(name, "must be <= " + std::to_string(kMaxGeneratedCount) + ", got " + std::to_string(v));
}

void requireTotal(std::string_view names, double total) {
  if (!(total <= kMaxGeneratedLength))
    fail(names, "the terrain would be " + numberText(total) + " m long; at most " +
                    numberText(kMaxGeneratedLength) + " m");
}

void requireRules(const Rules& r) {
  if (!(r.max_abs_height > 0.0))
    fail("max_abs_height", "must be > 0 (infinity: no rule), got " + numberText(r.max_abs_height));
  if (!(r.max_slope >= 0.0))
    fail("max_slope", "must be >= 0 (infinity: no rule), got " + numberText(r.max_slope));
  if (!(r.edge_margin >= 0.0) || !std::isfinite(r.edge_margin))
    fail("edge_margin", "must be finite and >= 0, got " + numberText(r.edge_margin));
}

std::string terrainName(std::string_view kind, std::uint64_t seed) {
  return std::string(kind) + "-seed" + std::to_string(seed);
}

// Appends p unless it repeats the last point (a zero-length piece).
void push(std::vector<Point>& profile, double x, double y) {
  if (!profile.empty() && profile.back().x == x && profile.back().y == y) return;
  profile.push_back({x, y});
}

double sign(double v) { return v < 0.0 ? -1.0 : 1.0; }

}  // namespace

TerrainSpec generateGaussianSteps(const GaussianStepsParams& p) {
  requireLength("length", p.length, false);
  requireLength("step", p.step, false);
  requireLength("sigma", p.sigma, true);
  requireLength("lead_in", p.lead_in, true);
  if (!(p.lead_in < p.length))
    fail("lead_in", "must be < length (" + numberText(p.length) + "), got " + numberText(p.lead_in));
  requireRules(p.rules);

  // Pieces: boundaries lead_in + k*step (by multiplication, so no drift), the last one at
  // length; a remainder below 1e-6 step joins the previous piece.
  const double pieces_real = std::ceil((p.length - p.lead_in) / p.step - 1e-6);
  const double max_pieces =
      static_cast<double>((Terrain::kMaxProfilePoints - 4) / 2);  // 2 points per piece + ends
  if (!(pieces_real <= max_pieces))
    fail("step", "too small for length: " + numberText(pieces_real) + " pieces would exceed " +
                     std::to_string(Terrain::kMaxProfilePoints) + " profile points");
  const auto n = static_cast<std::size_t>(std::max(pieces_real, 1.0));

  TerrainSpec spec;
  spec.name = terrainName("gaussian-steps", p.seed);
  spec.rules = p.rules;
  spec.profile.reserve(2 * n + 3);
  Rng rng(p.seed);
  if (p.lead_in > 0.0) {
    push(spec.profile, 0.0, 0.0);
    push(spec.profile, p.lead_in, 0.0);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double x0 = p.lead_in + static_cast<double>(k) * p.step;
    const double x1 = (k + 1 == n) ? p.length : p.lead_in + static_cast<double>(k + 1) * p.step;
    const double h = p.sigma * rng.normal();
    push(spec.profile, x0, h);  // with the previous piece's end: a vertical step at x0
    push(spec.profile, x1, h);
  }
  return spec;
}

TerrainSpec generateStairs(const StairsParams& p) {
  requireLength("rise", p.rise, false);
  requireLength("run", p.run, false);
  requireCount("count", p.count, 1);
  requireLength("lead_in", p.lead_in, true);
  requireLength("lead_out", p.lead_out, true);
  requireTotal("lead_in + count * run + lead_out",
               p.lead_in + static_cast<double>(p.count) * p.run + p.lead_out);
  requireRules(p.rules);

  const double dir = p.direction == StairDirection::up ? 1.0 : -1.0;
  TerrainSpec spec;
  spec.name = terrainName("stairs", p.seed);
  spec.rules = p.rules;
  spec.profile.reserve(2 * static_cast<std::size_t>(p.count) + 3);
  push(spec.profile, 0.0, 0.0);
  double y = 0.0;
  for (int k = 0; k < p.count; ++k) {
    const double x = p.lead_in + static_cast<double>(k) * p.run;
    push(spec.profile, x, y);
    y = dir * static_cast<double>(k + 1) * p.rise;
    push(spec.profile, x, y);
  }
  push(spec.profile, p.lead_in + static_cast<double>(p.count) * p.run + p.lead_out, y);
  return spec;
}

TerrainSpec generateGaps(const GapsParams& p) {
  if (p.widths.size() > static_cast<std::size_t>(kMaxGeneratedCount))
    fail("widths", "at most " + std::to_string(kMaxGeneratedCount) + " holes, got " +
                       std::to_string(p.widths.size()));
  double total = p.lead_in + p.lead_out;
  for (std::size_t i = 0; i < p.widths.size(); ++i) {
    requireLength("widths[" + std::to_string(i) + "]", p.widths[i], false);
    total += p.widths[i];
  }
  requireLength("spacing", p.spacing, false);
  requireLength("depth", p.depth, false);
  requireLength("lead_in", p.lead_in, true);
  requireLength("lead_out", p.lead_out, true);
  if (!p.widths.empty()) total += static_cast<double>(p.widths.size() - 1) * p.spacing;
  requireTotal("widths, spacing, lead_in, lead_out", total);
  if (!(total > 0.0)) fail("lead_in + lead_out", "must be > 0 when there are no holes");
  requireRules(p.rules);

  TerrainSpec spec;
  spec.name = terrainName("gaps", p.seed);
  spec.rules = p.rules;
  spec.profile.reserve(4 * p.widths.size() + 2);
  spec.forbidden.reserve(p.widths.size());
  push(spec.profile, 0.0, 0.0);
  double x = p.lead_in;
  for (std::size_t i = 0; i < p.widths.size(); ++i) {
    if (i > 0) x += p.spacing;
    const double x1 = x + p.widths[i];
    push(spec.profile, x, 0.0);
    push(spec.profile, x, -p.depth);
    push(spec.profile, x1, -p.depth);
    push(spec.profile, x1, 0.0);
    spec.forbidden.push_back({x, x1, "gap"});
    x = x1;
  }
  push(spec.profile, x + p.lead_out, 0.0);
  return spec;
}

TerrainSpec generateRamp(const RampParams& p) {
  if (!(std::abs(p.grade) <= kMaxGrade))
    fail("grade", "must be finite with |grade| <= " + numberText(kMaxGrade) + ", got " + numberText(p.grade));
  requireLength("ramp_length", p.ramp_length, false);
  requireLength("lead_in", p.lead_in, true);
  requireLength("lead_out", p.lead_out, true);
  requireTotal("lead_in + ramp_length + lead_out", p.lead_in + p.ramp_length + p.lead_out);
  requireRules(p.rules);

  TerrainSpec spec;
  spec.name = terrainName("ramp", p.seed);
  spec.rules = p.rules;
  const double x1 = p.lead_in + p.ramp_length;
  const double y1 = p.grade * p.ramp_length;
  push(spec.profile, 0.0, 0.0);
  push(spec.profile, p.lead_in, 0.0);
  push(spec.profile, x1, y1);
  push(spec.profile, x1 + p.lead_out, y1);
  return spec;
}

TerrainSpec generateWater(const WaterParams& p) {
  requireLength("length", p.length, false);
  requireCount("count", p.count, 0);
  requireLength("width_min", p.width_min, false);
  requireLength("width_max", p.width_max, false);
  if (!(p.width_max >= p.width_min))
    fail("width_max", "must be >= width_min (" + numberText(p.width_min) + "), got " + numberText(p.width_max));
  requireLength("min_gap", p.min_gap, true);
  requireLength("lead_in", p.lead_in, true);
  requireLength("lead_out", p.lead_out, true);
  const double avail = p.length - p.lead_in - p.lead_out;
  if (!(avail >= 0.0))
    fail("lead_in + lead_out", "must be <= length (" + numberText(p.length) + "), got " +
                                   numberText(p.lead_in + p.lead_out));
  const double cnt = static_cast<double>(p.count);
  const double need = p.count == 0 ? 0.0 : cnt * p.width_max + (cnt - 1.0) * p.min_gap;
  if (!(need <= avail))
    fail("count", std::to_string(p.count) + " intervals of width_max " + numberText(p.width_max) +
                      " m with min_gap " + numberText(p.min_gap) + " m need " + numberText(need) +
                      " m but only " + numberText(avail) + " m lie between lead_in and lead_out");
  requireRules(p.rules);

  TerrainSpec spec;
  spec.name = terrainName("water", p.seed);
  spec.rules = p.rules;
  spec.profile = {{0.0, 0.0}, {p.length, 0.0}};
  if (p.count == 0) return spec;

  Rng rng(p.seed);
  const auto n = static_cast<std::size_t>(p.count);
  std::vector<double> widths(n);
  double sum_w = 0.0;
  for (double& w : widths) {
    w = std::min(rng.uniform(p.width_min, p.width_max), p.width_max);
    sum_w += w;
  }
  // Spread the slack uniformly: sorted uniform offsets give the dry stretches between
  // intervals (stars and bars), every arrangement equally likely.
  const double slack = std::max(0.0, avail - sum_w - (cnt - 1.0) * p.min_gap);
  std::vector<double> offsets(n);
  for (double& s : offsets) s = slack * rng.uniform01();
  std::sort(offsets.begin(), offsets.end());
  const double x_end = p.length - p.lead_out;
  double used = 0.0;  // widths and gaps of the intervals before i
  spec.forbidden.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double from = p.lead_in + offsets[i] + used;
    const double to = std::min(from + widths[i], x_end);  // guard the last ulp
    spec.forbidden.push_back({from, to, "water"});
    used += widths[i] + p.min_gap;
  }
  return spec;
}

TerrainSpec generateMixed(const MixedParams& p) {
  requireLength("length", p.length, false);
  if (p.length > kMixedMaxLength)
    fail("length", "must be <= " + numberText(kMixedMaxLength) + " m for mixed, got " + numberText(p.length));
  requireLength("lead_in", p.lead_in, true);
  if (!(p.lead_in <= p.length))
    fail("lead_in", "must be <= length (" + numberText(p.length) + "), got " + numberText(p.lead_in));
  requireRules(p.rules);

  TerrainSpec spec;
  spec.name = terrainName("mixed", p.seed);
  spec.rules = p.rules;
  push(spec.profile, 0.0, 0.0);
  push(spec.profile, p.lead_in, 0.0);
  Rng rng(p.seed);
  double x0 = p.lead_in;
  double y0 = 0.0;
  // Every piece starts with a 1 m flat at its own height 0, so it joins the previous end
  // continuously and a robot has somewhere to land between two features.
  constexpr double kPad = 1.0;
  while (p.length - x0 >= kMixedMinPiece) {
    const double len = std::min(p.length - x0, rng.uniform(kMixedMinPiece, kMixedMaxPiece));
    const std::uint64_t seed = rng.raw();
    // Stairs and ramps head back towards 0 (a random way from 0 itself).
    const double home = y0 != 0.0 ? -sign(y0) : (rng.uniform01() < 0.5 ? -1.0 : 1.0);
    TerrainSpec piece;
    switch (rng.index(5)) {
      case 0: {
        GaussianStepsParams g;
        g.step = rng.uniform(0.4, 0.8);
        g.lead_in = kPad;
        g.length = kPad + std::max(1.0, std::floor((len - kPad) / g.step)) * g.step;
        g.seed = seed;
        piece = generateGaussianSteps(g);
        break;
      }
      case 1: {
        StairsParams s;
        s.direction = home > 0.0 ? StairDirection::up : StairDirection::down;
        s.rise = rng.uniform(0.1, 0.2);
        s.run = rng.uniform(0.5, 0.9);
        s.lead_in = s.lead_out = kPad;
        s.count = std::clamp(static_cast<int>((len - 2.0 * kPad) / s.run), 1, 6);
        piece = generateStairs(s);
        break;
      }
      case 2: {
        GapsParams g;
        g.spacing = rng.uniform(1.5, 3.0);
        g.lead_in = g.lead_out = kPad;
        g.widths.clear();
        double used = 2.0 * kPad;
        for (;;) {
          const double w = rng.uniform(0.3, 1.0);
          const double add = w + (g.widths.empty() ? 0.0 : g.spacing);
          if (!g.widths.empty() && used + add > len) break;
          g.widths.push_back(w);
          used += add;
        }
        piece = generateGaps(g);
        break;
      }
      case 3: {
        RampParams r;
        r.grade = home * rng.uniform(0.1, 0.45);
        r.lead_in = r.lead_out = kPad;
        r.ramp_length = std::min(len - 2.0 * kPad, rng.uniform(1.5, 4.0));
        piece = generateRamp(r);
        break;
      }
      default: {
        WaterParams w;
        w.length = len;
        w.lead_in = w.lead_out = kPad;
        w.width_min = 0.4;
        w.width_max = 1.2;
        w.min_gap = 1.0;
        const int fit = static_cast<int>((len - 2.0 * kPad + w.min_gap) / (w.width_max + w.min_gap));
        w.count = 1 + rng.index(std::clamp(fit, 1, 4));
        w.seed = seed;
        piece = generateWater(w);
        break;
      }
    }
    // The piece starts at (0, 0): skip that point, shift the rest onto the current end.
    assert(piece.profile.front().x == 0.0 && piece.profile.front().y == 0.0);
    for (std::size_t i = 1; i < piece.profile.size(); ++i)
      push(spec.profile, x0 + piece.profile[i].x, y0 + piece.profile[i].y);
    for (ForbiddenInterval& f : piece.forbidden)
      spec.forbidden.push_back({x0 + f.from, x0 + f.to, std::move(f.label)});
    x0 = spec.profile.back().x;
    y0 = spec.profile.back().y;
  }
  // Every piece ends on a flat, so moving the last point by rounding changes no feature.
  if (spec.profile.back().x > p.length) spec.profile.back().x = p.length;
  push(spec.profile, p.length, y0);
  assert(spec.profile.size() <= Terrain::kMaxProfilePoints);
  return spec;
}

TerrainSpec generate(std::string_view kind, const GeneratorParams& g) {
  const auto withRules = [&g](Rules r) {
    if (g.max_abs_height) r.max_abs_height = *g.max_abs_height;
    if (g.max_slope) r.max_slope = *g.max_slope;
    if (g.edge_margin) r.edge_margin = *g.edge_margin;
    return r;
  };
  if (kind == "gaussian-steps") {
    GaussianStepsParams p;
    p.length = g.length;
    p.step = g.step;
    p.sigma = g.sigma;
    p.lead_in = g.lead_in;
    p.seed = g.seed;
    p.rules = withRules(p.rules);
    return generateGaussianSteps(p);
  }
  if (kind == "stairs") {
    StairsParams p;
    if (g.direction == "up") {
      p.direction = StairDirection::up;
    } else if (g.direction == "down") {
      p.direction = StairDirection::down;
    } else {
      fail("direction", "must be 'up' or 'down', got '" + g.direction + "'");
    }
    p.rise = g.rise;
    p.run = g.run;
    p.count = g.count;
    p.lead_in = g.lead_in;
    p.lead_out = g.lead_out;
    p.seed = g.seed;
    p.rules = withRules(p.rules);
    return generateStairs(p);
  }
  if (kind == "gaps") {
    GapsParams p;
    p.widths = g.widths;
    p.spacing = g.spacing;
    p.depth = g.depth;
    p.lead_in = g.lead_in;
    p.lead_out = g.lead_out;
    p.seed = g.seed;
    p.rules = withRules(p.rules);
    return generateGaps(p);
  }
  if (kind == "ramp") {
    RampParams p;
    p.grade = g.grade;
    p.ramp_length = g.ramp_length;
    p.lead_in = g.lead_in;
    p.lead_out = g.lead_out;
    p.seed = g.seed;
    p.rules = withRules(p.rules);
    return generateRamp(p);
  }
  if (kind == "water") {
    WaterParams p;
    p.length = g.length;
    p.count = g.count;
    p.width_min = g.width_min;
    p.width_max = g.width_max;
    p.min_gap = g.min_gap;
    p.lead_in = g.lead_in;
    p.lead_out = g.lead_out;
    p.seed = g.seed;
    p.rules = withRules(p.rules);
    return generateWater(p);
  }
  if (kind == "mixed") {
    MixedParams p;
    p.length = g.length;
    p.lead_in = g.lead_in;
    p.seed = g.seed;
    p.rules = withRules(p.rules);
    return generateMixed(p);
  }
  std::string list;
  for (std::string_view k : kKinds) list += (list.empty() ? "" : ", ") + std::string(k);
  fail("kind", "unknown '" + std::string(kind) + "'; expected one of " + list);
}

std::vector<std::string_view> generatorKinds() { return {kKinds.begin(), kKinds.end()}; }

}  // namespace slipstep::terrain
