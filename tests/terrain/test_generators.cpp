// Terrain generators: every kind is accepted by Terrain for many seeds, is deterministic by
// seed, and has the geometry its parameters ask for; gaussian-steps heights are checked
// against the normal distribution they are drawn from; bad parameters are refused by name.

#include <slipstep/terrain/generators.hpp>
#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace slipstep::terrain {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-9;  // [m] coordinates built by a few additions/multiplications

bool samePoints(const std::vector<Point>& a, const std::vector<Point>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].x != b[i].x || a[i].y != b[i].y) return false;
  return true;
}

bool sameForbidden(const std::vector<ForbiddenInterval>& a,
                   const std::vector<ForbiddenInterval>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].from != b[i].from || a[i].to != b[i].to || a[i].label != b[i].label) return false;
  return true;
}

bool sameGeometry(const TerrainSpec& a, const TerrainSpec& b) {
  return samePoints(a.profile, b.profile) && sameForbidden(a.forbidden, b.forbidden) &&
         a.obstacles.size() == b.obstacles.size() &&
         a.rules.max_abs_height == b.rules.max_abs_height &&
         a.rules.max_slope == b.rules.max_slope && a.rules.edge_margin == b.rules.edge_margin;
}

/// A horizontal stretch of the profile: [x0, x1] at height y.
struct Flat {
  double x0, x1, y;
};

std::vector<Flat> flats(const std::vector<Point>& p) {
  std::vector<Flat> out;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].y == p[i - 1].y && p[i].x > p[i - 1].x) out.push_back({p[i - 1].x, p[i].x, p[i].y});
  return out;
}

/// A vertical step: at x, from height y0 to y1 (in profile order).
struct Riser {
  double x, y0, y1;
};

std::vector<Riser> risers(const std::vector<Point>& p) {
  std::vector<Riser> out;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].x == p[i - 1].x && p[i].y != p[i - 1].y) out.push_back({p[i].x, p[i - 1].y, p[i].y});
  return out;
}

GeneratorParams withSeed(std::uint64_t seed) {
  GeneratorParams g;
  g.seed = seed;
  return g;
}

// ---------------------------------------------------------------------------- all kinds

TEST(GeneratorsAll, KindsAreTheSixDocumentedOnes) {
  const std::vector<std::string_view> expected{"gaussian-steps", "stairs", "gaps",
                                               "ramp",           "water",  "mixed"};
  EXPECT_EQ(generatorKinds(), expected);
}

TEST(GeneratorsAll, TerrainAcceptsEveryKindFor200Seeds) {
  for (std::string_view kind : generatorKinds()) {
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      SCOPED_TRACE(std::string(kind) + " seed " + std::to_string(seed));
      const TerrainSpec spec = generate(kind, withSeed(seed));
      ASSERT_NO_THROW({ const Terrain t(spec); });
      const Terrain t(spec);
      EXPECT_EQ(t.xMin(), 0.0);
      EXPECT_EQ(spec.profile.front().y, 0.0);  // every default starts flat at 0
      EXPECT_NE(spec.name.find(kind), std::string::npos) << spec.name;
      EXPECT_NE(spec.name.find("seed" + std::to_string(seed)), std::string::npos) << spec.name;
      for (const ForbiddenInterval& f : spec.forbidden) {
        EXPECT_GE(f.from, t.xMin());
        EXPECT_LE(f.to, t.xMax());
      }
    }
  }
}

TEST(GeneratorsAll, SameSeedGivesIdenticalOutput) {
  for (std::string_view kind : generatorKinds()) {
    for (std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xFFFFFFFFFFFFFFFFULL}) {
      SCOPED_TRACE(std::string(kind) + " seed " + std::to_string(seed));
      const TerrainSpec a = generate(kind, withSeed(seed));
      const TerrainSpec b = generate(kind, withSeed(seed));
      EXPECT_EQ(a.name, b.name);
      EXPECT_TRUE(sameGeometry(a, b));
    }
  }
}

TEST(GeneratorsAll, RandomKindsDifferBetweenSeeds) {
  for (std::string_view kind : {"gaussian-steps", "water", "mixed"}) {
    for (std::uint64_t seed = 0; seed < 50; ++seed) {
      SCOPED_TRACE(std::string(kind) + " seed " + std::to_string(seed));
      const TerrainSpec a = generate(kind, withSeed(seed));
      const TerrainSpec b = generate(kind, withSeed(seed + 1));
      EXPECT_FALSE(sameGeometry(a, b));
      EXPECT_NE(a.name, b.name);
    }
  }
}

TEST(GeneratorsAll, DeterministicKindsIgnoreTheSeedExceptInTheName) {
  for (std::string_view kind : {"stairs", "gaps", "ramp"}) {
    SCOPED_TRACE(kind);
    const TerrainSpec a = generate(kind, withSeed(3));
    const TerrainSpec b = generate(kind, withSeed(4));
    EXPECT_TRUE(sameGeometry(a, b));
    EXPECT_NE(a.name, b.name);
  }
}

TEST(GeneratorsAll, GenericDefaultsEqualPerKindDefaults) {
  const GeneratorParams g;
  EXPECT_TRUE(sameGeometry(generate("gaussian-steps", g), generateGaussianSteps({})));
  EXPECT_TRUE(sameGeometry(generate("stairs", g), generateStairs({})));
  EXPECT_TRUE(sameGeometry(generate("gaps", g), generateGaps({})));
  EXPECT_TRUE(sameGeometry(generate("ramp", g), generateRamp({})));
  EXPECT_TRUE(sameGeometry(generate("water", g), generateWater({})));
  EXPECT_TRUE(sameGeometry(generate("mixed", g), generateMixed({})));
}

TEST(GeneratorsAll, RuleOverridesReplaceTheKindDefaults) {
  GeneratorParams g;
  g.edge_margin = 0.25;
  const Rules r = generate("gaussian-steps", g).rules;
  EXPECT_EQ(r.edge_margin, 0.25);
  EXPECT_EQ(r.max_abs_height, 0.2);  // not overridden: the paper's value stays
  g.max_slope = 0.1;
  g.max_abs_height = 3.0;
  const Rules s = generate("ramp", g).rules;
  EXPECT_EQ(s.max_slope, 0.1);
  EXPECT_EQ(s.max_abs_height, 3.0);
  EXPECT_EQ(s.edge_margin, 0.25);
}

// ----------------------------------------------------------------------- gaussian-steps

TEST(GeneratorsGaussianSteps, PaperTerrainLayoutAndRules) {
  const GaussianStepsParams p;  // the paper: 50 m, 0.6 m steps, sigma 0.1, 2 m lead-in
  ASSERT_EQ(p.length, 50.0);
  ASSERT_EQ(p.step, 0.6);
  ASSERT_EQ(p.sigma, 0.1);
  const TerrainSpec spec = generateGaussianSteps(p);
  EXPECT_EQ(spec.rules.max_abs_height, 0.2);
  EXPECT_EQ(spec.rules.edge_margin, 0.1);
  EXPECT_EQ(spec.rules.max_slope, kInfinity);
  EXPECT_TRUE(spec.forbidden.empty());
  const Terrain t(spec);
  EXPECT_EQ(t.xMax(), 50.0);

  const std::vector<Flat> f = flats(spec.profile);
  ASSERT_EQ(f.size(), 1u + 80u);  // lead-in, then 48 m / 0.6 m pieces
  EXPECT_EQ(f[0].x0, 0.0);
  EXPECT_NEAR(f[0].x1, 2.0, kTol);
  EXPECT_EQ(f[0].y, 0.0);
  for (std::size_t k = 1; k < f.size(); ++k) {
    EXPECT_NEAR(f[k].x1 - f[k].x0, 0.6, kTol) << "piece " << k;
    EXPECT_NEAR(f[k].x0, 2.0 + 0.6 * static_cast<double>(k - 1), kTol);
    // the terrain's own query agrees with the piece height mid-piece
    EXPECT_EQ(t.groundHeight(0.5 * (f[k].x0 + f[k].x1)), f[k].y);
  }
  // Every piece boundary (including the end of the lead-in) is a vertical step: heights are
  // continuous draws, so equal neighbours have probability 0.
  const std::vector<Riser> r = risers(spec.profile);
  ASSERT_EQ(r.size(), 80u);
  for (std::size_t k = 0; k < r.size(); ++k) {
    EXPECT_NEAR(r[k].x, 2.0 + 0.6 * static_cast<double>(k), kTol);
    EXPECT_EQ(r[k].y0, f[k].y);
    EXPECT_EQ(r[k].y1, f[k + 1].y);
  }
}

TEST(GeneratorsGaussianSteps, LastPieceTakesTheRemainder) {
  GaussianStepsParams p;
  p.length = 50.3;
  const std::vector<Flat> f = flats(generateGaussianSteps(p).profile);
  ASSERT_EQ(f.size(), 1u + 81u);
  EXPECT_NEAR(f.back().x1 - f.back().x0, 0.3, kTol);
  EXPECT_EQ(f.back().x1, 50.3);
  EXPECT_NEAR(f[80].x1 - f[80].x0, 0.6, kTol);
}

TEST(GeneratorsGaussianSteps, ZeroLeadInStartsRough) {
  GaussianStepsParams p;
  p.lead_in = 0.0;
  p.length = 6.0;
  p.step = 0.5;
  const TerrainSpec spec = generateGaussianSteps(p);
  const std::vector<Flat> f = flats(spec.profile);
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[0].x0, 0.0);
  EXPECT_NE(f[0].y, 0.0);
  for (const Flat& piece : f) EXPECT_NEAR(piece.x1 - piece.x0, 0.5, kTol);
  EXPECT_EQ(risers(spec.profile).size(), 11u);
}

TEST(GeneratorsGaussianSteps, HeightsFollowTheNormalDistribution) {
  // Long terrains; for n iid N(0, s^2) heights: SE(mean) = s/sqrt(n),
  // SE(sample std) ~ s/sqrt(2(n-1)), SE(fraction in a band) = sqrt(p(1-p)/n),
  // SE(lag-1 autocorrelation) ~ 1/sqrt(n). Bounds are 5 standard errors.
  // The paper's 0.6 m step (33 334 pieces), and a fine step for 400 000 samples, which
  // resolves a 1 % error in sigma.
  struct Run {
    std::uint64_t seed;
    double step;
    std::size_t pieces;  // ceil(20000 / step)
  };
  for (const Run& run : {Run{1, 0.6, 33'334}, Run{2, 0.6, 33'334}, Run{3, 0.05, 400'000}}) {
    SCOPED_TRACE(run.seed);
    GaussianStepsParams p;
    p.length = 20'000.0;
    p.lead_in = 0.0;
    p.step = run.step;
    p.seed = run.seed;
    const double sigma = p.sigma;
    std::vector<double> h;
    for (const Flat& f : flats(generateGaussianSteps(p).profile)) h.push_back(f.y);
    const double n = static_cast<double>(h.size());
    ASSERT_EQ(h.size(), run.pieces);

    double sum = 0.0;
    for (double v : h) sum += v;
    const double mean = sum / n;
    double ss = 0.0, lag = 0.0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      ss += (h[i] - mean) * (h[i] - mean);
      if (i > 0) lag += (h[i] - mean) * (h[i - 1] - mean);
    }
    const double sd = std::sqrt(ss / (n - 1.0));
    EXPECT_LT(std::abs(mean), 5.0 * sigma / std::sqrt(n)) << "mean " << mean;
    EXPECT_LT(std::abs(sd - sigma), 5.0 * sigma / std::sqrt(2.0 * (n - 1.0))) << "sd " << sd;
    EXPECT_LT(std::abs(lag / ss), 5.0 / std::sqrt(n)) << "lag-1 autocorrelation";

    for (double k : {1.0, 2.0}) {
      const double expected = std::erf(k / std::sqrt(2.0));  // P(|Z| < k)
      const double frac =
          static_cast<double>(std::count_if(h.begin(), h.end(),
                                            [&](double v) { return std::abs(v) < k * sigma; })) /
          n;
      EXPECT_LT(std::abs(frac - expected), 5.0 * std::sqrt(expected * (1.0 - expected) / n))
          << "fraction within " << k << " sigma: " << frac;
    }
  }
}

TEST(GeneratorsGaussianSteps, ZeroSigmaIsFlat) {
  GaussianStepsParams p;
  p.sigma = 0.0;
  const TerrainSpec spec = generateGaussianSteps(p);
  EXPECT_TRUE(risers(spec.profile).empty());
  for (const Point& q : spec.profile) EXPECT_EQ(q.y, 0.0);
  EXPECT_NO_THROW({ const Terrain t(spec); });
}

// ------------------------------------------------------------------------------- stairs

TEST(GeneratorsStairs, RiseAndRunExact) {
  for (StairDirection dir : {StairDirection::up, StairDirection::down}) {
    const double s = dir == StairDirection::up ? 1.0 : -1.0;
    StairsParams p;
    p.direction = dir;
    p.rise = 0.17;
    p.run = 0.55;
    p.count = 7;
    p.lead_in = 1.5;
    p.lead_out = 2.5;
    const TerrainSpec spec = generateStairs(p);
    EXPECT_EQ(spec.rules.edge_margin, 0.1);
    const Terrain t(spec);
    EXPECT_NEAR(t.xMax(), 1.5 + 7 * 0.55 + 2.5, kTol);

    const std::vector<Riser> r = risers(spec.profile);
    ASSERT_EQ(r.size(), 7u);
    for (std::size_t k = 0; k < r.size(); ++k) {
      EXPECT_NEAR(r[k].x, 1.5 + 0.55 * static_cast<double>(k), kTol);
      EXPECT_NEAR(r[k].y1 - r[k].y0, s * 0.17, kTol);
      if (k > 0) {
        EXPECT_NEAR(r[k].x - r[k - 1].x, 0.55, kTol);
      }
      // mid-tread height
      EXPECT_NEAR(t.groundHeight(r[k].x + 0.275), s * 0.17 * static_cast<double>(k + 1), kTol);
    }
    EXPECT_EQ(t.groundHeight(0.75), 0.0);  // lead-in
    EXPECT_NEAR(spec.profile.back().y, s * 7 * 0.17, kTol);
    EXPECT_NEAR(t.groundHeight(t.xMax() - 0.1), s * 7 * 0.17, kTol);  // lead-out
  }
}

TEST(GeneratorsStairs, DispatcherReadsDirection) {
  GeneratorParams g;
  g.direction = "down";
  EXPECT_LT(generate("stairs", g).profile.back().y, 0.0);
  g.direction = "up";
  EXPECT_GT(generate("stairs", g).profile.back().y, 0.0);
}

// --------------------------------------------------------------------------------- gaps

TEST(GeneratorsGaps, HoleWidthsExactAndForbiddenIntervalsMatchHoles) {
  GapsParams p;
  p.widths = {0.4, 1.1, 0.7};
  p.spacing = 1.7;
  p.depth = 0.8;
  p.lead_in = 2.2;
  p.lead_out = 1.3;
  const TerrainSpec spec = generateGaps(p);
  EXPECT_EQ(spec.rules.edge_margin, 0.1);
  const Terrain t(spec);
  ASSERT_EQ(spec.forbidden.size(), 3u);

  std::vector<Flat> holes;
  for (const Flat& f : flats(spec.profile))
    if (f.y == -0.8) holes.push_back(f);
  ASSERT_EQ(holes.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const ForbiddenInterval& f = spec.forbidden[i];
    EXPECT_EQ(f.label, "gap");
    EXPECT_NEAR(f.to - f.from, p.widths[i], kTol);
    EXPECT_DOUBLE_EQ(f.from, holes[i].x0);
    EXPECT_DOUBLE_EQ(f.to, holes[i].x1);
    EXPECT_NEAR(t.groundHeight(0.5 * (f.from + f.to)), -0.8, kTol);
    EXPECT_TRUE(t.inForbiddenInterval(0.5 * (f.from + f.to)));
    if (i > 0) {
      EXPECT_NEAR(f.from - spec.forbidden[i - 1].to, 1.7, kTol);
      EXPECT_EQ(t.groundHeight(0.5 * (f.from + spec.forbidden[i - 1].to)), 0.0);
      EXPECT_FALSE(t.inForbiddenInterval(0.5 * (f.from + spec.forbidden[i - 1].to)));
    }
  }
  EXPECT_NEAR(spec.forbidden.front().from, 2.2, kTol);
  EXPECT_NEAR(t.xMax() - spec.forbidden.back().to, 1.3, kTol);
  // vertical walls: down and up at each hole edge
  const std::vector<Riser> r = risers(spec.profile);
  ASSERT_EQ(r.size(), 6u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r[2 * i].x, spec.forbidden[i].from);
    EXPECT_NEAR(r[2 * i].y1 - r[2 * i].y0, -0.8, kTol);
    EXPECT_EQ(r[2 * i + 1].x, spec.forbidden[i].to);
    EXPECT_NEAR(r[2 * i + 1].y1 - r[2 * i + 1].y0, 0.8, kTol);
  }
}

TEST(GeneratorsGaps, DefaultDepthIsOneMetre) {
  const TerrainSpec spec = generateGaps({});
  const Terrain t(spec);
  EXPECT_DOUBLE_EQ(t.yMin(), -1.0);
  EXPECT_EQ(t.yMax(), 0.0);
}

// --------------------------------------------------------------------------------- ramp

TEST(GeneratorsRamp, SlopeExact) {
  for (double grade : {0.37, -0.2, 0.8}) {
    SCOPED_TRACE(grade);
    RampParams p;
    p.grade = grade;
    p.ramp_length = 2.7;
    p.lead_in = 1.1;
    p.lead_out = 0.9;
    const TerrainSpec spec = generateRamp(p);
    EXPECT_EQ(spec.rules.max_slope, 0.5);
    const Terrain t(spec);
    EXPECT_NEAR(t.xMax(), 1.1 + 2.7 + 0.9, kTol);
    int sloped = 0;
    for (std::size_t i = 1; i < spec.profile.size(); ++i) {
      const Point& a = spec.profile[i - 1];
      const Point& b = spec.profile[i];
      ASSERT_GT(b.x, a.x);  // no vertical step on a ramp
      if (a.y == b.y) continue;
      ++sloped;
      EXPECT_NEAR((b.y - a.y) / (b.x - a.x), grade, 1e-12);
      EXPECT_NEAR(a.x, 1.1, kTol);
      EXPECT_NEAR(b.x, 1.1 + 2.7, kTol);
    }
    EXPECT_EQ(sloped, 1);
    EXPECT_NEAR(t.groundHeight(1.1 + 1.0), grade * 1.0, kTol);
    EXPECT_NEAR(t.groundHeight(t.xMax()), grade * 2.7, kTol);
  }
}

TEST(GeneratorsRamp, SteeperThanMaxSlopeIsForbiddenGround) {
  for (double grade : {0.3, 0.8}) {
    SCOPED_TRACE(grade);
    RampParams p;
    p.grade = grade;
    const Terrain t(generateRamp(p));
    const Segmentation seg = segment(t);
    const double mid = p.lead_in + 0.5 * p.ramp_length;
    EXPECT_EQ(isAllowed(seg, mid), grade <= 0.5);
    EXPECT_TRUE(isAllowed(seg, 0.5 * p.lead_in));
  }
}

// -------------------------------------------------------------------------------- water

void checkWater(const WaterParams& p, const TerrainSpec& spec) {
  const Terrain t(spec);
  EXPECT_EQ(t.xMax(), p.length);
  EXPECT_EQ(t.yMin(), 0.0);
  EXPECT_EQ(t.yMax(), 0.0);
  ASSERT_EQ(spec.forbidden.size(), static_cast<std::size_t>(p.count));
  std::vector<ForbiddenInterval> w = spec.forbidden;
  std::sort(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.from < b.from; });
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_EQ(w[i].label, "water");
    EXPECT_GE(w[i].to - w[i].from, p.width_min - kTol);
    EXPECT_LE(w[i].to - w[i].from, p.width_max + kTol);
    EXPECT_GE(w[i].from, p.lead_in);
    EXPECT_LE(w[i].to, p.length - p.lead_out);
    if (i > 0) {
      EXPECT_GE(w[i].from - w[i - 1].to, p.min_gap - kTol) << "interval " << i;
      if (p.min_gap > 0.0) {
        EXPECT_GT(w[i].from, w[i - 1].to);  // disjoint
      }
    }
  }
}

TEST(GeneratorsWater, IntervalsDisjointAndWithinBounds) {
  WaterParams tight;  // nearly full: little slack to place in
  tight.length = 30.0;
  tight.count = 10;
  tight.width_min = 1.0;
  tight.width_max = 2.0;
  tight.min_gap = 0.3;
  tight.lead_in = 1.0;
  tight.lead_out = 0.5;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed);
    WaterParams p;
    p.seed = seed;
    checkWater(p, generateWater(p));
    tight.seed = seed;
    checkWater(tight, generateWater(tight));
  }
}

TEST(GeneratorsWater, PlacementSpreadsOverTheWholeRange) {
  // One interval of fixed width 1 in [2, 48]: its start is uniform on [2, 47]. Over 200
  // seeds the extremes come within 2 m of both ends (each miss has probability
  // (43/45)^200 ~ 1e-4) and the mean is near the middle (SE = 45/sqrt(12*200) ~ 0.92 m).
  WaterParams p;
  p.count = 1;
  p.width_min = p.width_max = 1.0;
  double lo = kInfinity, hi = -kInfinity, sum = 0.0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    p.seed = seed;
    const double from = generateWater(p).forbidden.at(0).from;
    lo = std::min(lo, from);
    hi = std::max(hi, from);
    sum += from;
  }
  EXPECT_LT(lo, 4.0);
  EXPECT_GT(hi, 45.0);
  EXPECT_NEAR(sum / 200.0, 24.5, 5.0 * 45.0 / std::sqrt(12.0 * 200.0));
}

TEST(GeneratorsWater, ExactFitAcceptedOneMoreRefused) {
  WaterParams p;
  p.length = 20.0;
  p.lead_in = p.lead_out = 2.0;  // 16 m available
  p.width_min = p.width_max = 4.0;
  p.min_gap = 0.0;
  p.count = 4;
  checkWater(p, generateWater(p));
  p.count = 5;
  EXPECT_THROW((void)generateWater(p), std::invalid_argument);
  p.count = 0;
  EXPECT_TRUE(generateWater(p).forbidden.empty());
}

// -------------------------------------------------------------------------------- mixed

TEST(GeneratorsMixed, SpansTheLengthContinuouslyWithVariedPieces) {
  int with_gap = 0, with_water = 0, with_slope = 0, with_riser = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed);
    MixedParams p;
    p.seed = seed;
    const TerrainSpec spec = generateMixed(p);
    const Terrain t(spec);
    EXPECT_EQ(t.xMin(), 0.0);
    EXPECT_EQ(t.xMax(), 50.0);
    EXPECT_EQ(t.groundHeight(1.0), 0.0);  // lead-in
    EXPECT_EQ(spec.rules.max_abs_height, kInfinity);
    EXPECT_EQ(spec.rules.max_slope, 0.5);
    EXPECT_EQ(spec.rules.edge_margin, 0.1);
    bool gap = false, water = false, slope = false;
    for (const ForbiddenInterval& f : spec.forbidden) {
      EXPECT_TRUE(f.label == "gap" || f.label == "water") << f.label;
      EXPECT_GE(f.from, 2.0);
      EXPECT_LE(f.to, 50.0);
      gap = gap || f.label == "gap";
      water = water || f.label == "water";
    }
    for (std::size_t i = 1; i < spec.profile.size(); ++i) {
      const Point& a = spec.profile[i - 1];
      const Point& b = spec.profile[i];
      if (b.x > a.x && b.y != a.y) slope = true;
    }
    with_gap += gap;
    with_water += water;
    with_slope += slope;
    with_riser += !risers(spec.profile).empty();
  }
  // Each kind has probability 1/5 per piece and a 50 m terrain has several pieces.
  EXPECT_GT(with_gap, 50);
  EXPECT_GT(with_water, 50);
  EXPECT_GT(with_slope, 50);
  EXPECT_GT(with_riser, 100);
}

TEST(GeneratorsMixed, LongTerrainStaysNearZeroHeight) {
  MixedParams p;
  p.length = 5000.0;
  p.seed = 9;
  const Terrain t(generateMixed(p));
  EXPECT_EQ(t.xMax(), 5000.0);
  EXPECT_LT(t.yMax(), 10.0);
  EXPECT_GT(t.yMin(), -10.0);
}

TEST(GeneratorsMixed, ShortTerrainIsFlat) {
  MixedParams p;
  p.length = 3.0;
  const Terrain t(generateMixed(p));
  EXPECT_EQ(t.xMax(), 3.0);
  EXPECT_EQ(t.yMin(), 0.0);
  EXPECT_EQ(t.yMax(), 0.0);
}

// ------------------------------------------------------------------------------- errors

struct BadCase {
  const char* kind;
  std::function<void(GeneratorParams&)> mutate;
  const char* param;  // the message must start with "<param>:"
};

TEST(GeneratorsErrors, BadParametersNameTheParameter) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<BadCase> cases{
      {"gaussian-steps", [](GeneratorParams& g) { g.step = 0.0; }, "step"},
      {"gaussian-steps", [](GeneratorParams& g) { g.step = -1.0; }, "step"},
      {"gaussian-steps", [nan](GeneratorParams& g) { g.step = nan; }, "step"},
      {"gaussian-steps", [](GeneratorParams& g) { g.step = kInfinity; }, "step"},
      {"gaussian-steps", [](GeneratorParams& g) { g.sigma = -0.1; }, "sigma"},
      {"gaussian-steps", [](GeneratorParams& g) { g.length = 2e6; }, "length"},
      {"gaussian-steps", [](GeneratorParams& g) { g.length = kInfinity; }, "length"},
      {"gaussian-steps", [](GeneratorParams& g) { g.length = 1e6; g.step = 1e-5; }, "step"},
      {"gaussian-steps", [](GeneratorParams& g) { g.lead_in = 50.0; }, "lead_in"},
      {"gaussian-steps", [](GeneratorParams& g) { g.lead_in = -1.0; }, "lead_in"},
      {"stairs", [](GeneratorParams& g) { g.rise = 0.0; }, "rise"},
      {"stairs", [](GeneratorParams& g) { g.run = -0.6; }, "run"},
      {"stairs", [](GeneratorParams& g) { g.count = 0; }, "count"},
      {"stairs", [](GeneratorParams& g) { g.count = -3; }, "count"},
      {"stairs", [](GeneratorParams& g) { g.direction = "sideways"; }, "direction"},
      {"stairs", [nan](GeneratorParams& g) { g.lead_out = nan; }, "lead_out"},
      {"gaps", [](GeneratorParams& g) { g.widths = {0.5, 0.0}; }, "widths[1]"},
      {"gaps", [](GeneratorParams& g) { g.spacing = 0.0; }, "spacing"},
      {"gaps", [](GeneratorParams& g) { g.depth = -1.0; }, "depth"},
      {"ramp", [nan](GeneratorParams& g) { g.grade = nan; }, "grade"},
      {"ramp", [](GeneratorParams& g) { g.grade = 1e4; }, "grade"},
      {"ramp", [](GeneratorParams& g) { g.ramp_length = 0.0; }, "ramp_length"},
      {"water", [](GeneratorParams& g) { g.width_min = 2.0; g.width_max = 1.0; }, "width_max"},
      {"water", [](GeneratorParams& g) { g.width_min = 0.0; }, "width_min"},
      {"water", [](GeneratorParams& g) { g.count = 100; }, "count"},
      {"water", [](GeneratorParams& g) { g.count = -1; }, "count"},
      {"water", [](GeneratorParams& g) { g.min_gap = -1.0; }, "min_gap"},
      {"water", [](GeneratorParams& g) { g.lead_in = 30.0; g.lead_out = 30.0; }, "lead_in + lead_out"},
      {"mixed", [](GeneratorParams& g) { g.length = 2e5; }, "length"},
      {"mixed", [](GeneratorParams& g) { g.lead_in = 60.0; }, "lead_in"},
      {"mixed", [](GeneratorParams& g) { g.length = 0.0; }, "length"},
      {"ramp", [](GeneratorParams& g) { g.edge_margin = -1.0; }, "edge_margin"},
      {"water", [](GeneratorParams& g) { g.edge_margin = kInfinity; }, "edge_margin"},
      {"mixed", [nan](GeneratorParams& g) { g.max_slope = nan; }, "max_slope"},
      {"stairs", [](GeneratorParams& g) { g.max_abs_height = 0.0; }, "max_abs_height"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(std::string(c.kind) + " / " + c.param);
    GeneratorParams g;
    c.mutate(g);
    try {
      (void)generate(c.kind, g);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(std::string(c.param) + ": ", 0), 0u) << msg;
      EXPECT_GT(msg.size(), std::string(c.param).size() + 8) << "states no rule: " << msg;
    }
  }
}

TEST(GeneratorsErrors, MessagesStateTheRule) {
  GeneratorParams g;
  g.step = 0.0;
  try {
    (void)generate("gaussian-steps", g);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("step: must be > 0"), std::string::npos) << e.what();
  }
}

TEST(GeneratorsErrors, UnknownKindListsTheKinds) {
  try {
    (void)generate("foo", GeneratorParams{});
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "kind: unknown 'foo'; expected one of gaussian-steps, stairs, gaps, ramp, "
                 "water, mixed");
  }
}

TEST(GeneratorsErrors, PerKindFunctionsCheckToo) {
  GaussianStepsParams gs;
  gs.sigma = -1.0;
  EXPECT_THROW((void)generateGaussianSteps(gs), std::invalid_argument);
  StairsParams st;
  st.run = 0.0;
  EXPECT_THROW((void)generateStairs(st), std::invalid_argument);
  StairsParams huge;
  huge.count = 100'000;
  huge.run = 100.0;  // 1e7 m of stairs
  EXPECT_THROW((void)generateStairs(huge), std::invalid_argument);
  GapsParams gp;
  gp.widths = {};
  gp.lead_in = gp.lead_out = 0.0;
  EXPECT_THROW((void)generateGaps(gp), std::invalid_argument);
  RampParams rp;
  rp.lead_out = -0.1;
  EXPECT_THROW((void)generateRamp(rp), std::invalid_argument);
  MixedParams mp;
  mp.rules.edge_margin = -0.1;
  EXPECT_THROW((void)generateMixed(mp), std::invalid_argument);
}

}  // namespace
}  // namespace slipstep::terrain
