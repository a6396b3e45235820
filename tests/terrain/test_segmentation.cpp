// Segmentation: hand-made terrains with answers worked out by hand, and property tests on
// random terrains where every rule is re-evaluated independently at points near every
// boundary (so interval ends are exact, not sampled).
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <slipstep/terrain/segmentation.hpp>
#include <slipstep/io/terrain_json.hpp>

#include "random_terrain.hpp"

namespace slipstep::terrain {

using slipstep::io::Json;
using slipstep::io::toJson;
namespace {

Terrain make(std::vector<Point> profile, Rules rules = {}, std::vector<ForbiddenInterval> fb = {},
             std::vector<Polygon> obstacles = {}) {
  TerrainSpec s;
  s.profile = std::move(profile);
  s.rules = rules;
  s.forbidden = std::move(fb);
  s.obstacles = std::move(obstacles);
  return Terrain(s);
}

Rules rules(double h, double slope, double margin) {
  Rules r;
  r.max_abs_height = h;
  r.max_slope = slope;
  r.edge_margin = margin;
  return r;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

void expectAllowed(const Segmentation& s, std::vector<Interval> want) {
  ASSERT_EQ(s.allowed.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(s.allowed[i].from, want[i].from, 1e-12) << i;
    EXPECT_NEAR(s.allowed[i].to, want[i].to, 1e-12) << i;
  }
}

void expectForbidden(const Segmentation& s, std::vector<ForbiddenStretch> want) {
  ASSERT_EQ(s.forbidden.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(s.forbidden[i].from, want[i].from, 1e-12) << i;
    EXPECT_NEAR(s.forbidden[i].to, want[i].to, 1e-12) << i;
    EXPECT_EQ(s.forbidden[i].reason, want[i].reason) << i;
  }
}

TEST(Segmentation, VerticalStepGetsItsMargin) {
  const Segmentation s = segment(make({{0, 0}, {1, 0}, {1, 0.1}, {2, 0.1}}, rules(kInf, kInf, 0.1)));
  expectAllowed(s, {{0, 0.9}, {1.1, 2}});
  expectForbidden(s, {{0.9, 1.1, ForbidReason::edge}});
}

TEST(Segmentation, StepWithoutMarginForbidsOnlyTheStepPoint) {
  const Segmentation s = segment(make({{0, 0}, {1, 0}, {1, 0.1}, {2, 0.1}}));
  expectAllowed(s, {{0, 1}, {1, 2}});
  expectForbidden(s, {{1, 1, ForbidReason::edge}});
  EXPECT_FALSE(isAllowed(s, 1.0));
  EXPECT_TRUE(isAllowed(s, 0.999));
}

TEST(Segmentation, SlopeAtTheThresholdIsAllowedAndAboveItIsNot) {
  expectAllowed(segment(make({{0, 0}, {1, 0.5}, {2, 0.5}}, rules(kInf, 0.5, 0))), {{0, 2}});
  const Segmentation s = segment(make({{0, 0}, {1, 0.5000001}, {2, 0.5000001}}, rules(kInf, 0.5, 0)));
  expectAllowed(s, {{1, 2}});
  expectForbidden(s, {{0, 1, ForbidReason::slope}});
}

TEST(Segmentation, HeightLimitIsSolvedOnTheSegment) {
  // y = 0.4 x crosses 0.2 at x = 0.5; y = -0.5 (x - 2) ... crosses -0.2 at 2.4.
  const Segmentation s = segment(make({{0, 0}, {1, 0.4}, {2, 0}, {3, -0.5}}, rules(0.2, kInf, 0)));
  expectAllowed(s, {{0, 0.5}, {1.5, 2.4}});
  expectForbidden(s, {{0.5, 1.5, ForbidReason::height}, {2.4, 3, ForbidReason::height}});
}

TEST(Segmentation, TouchingTheHeightLimitForbidsOnePoint) {
  const Segmentation s = segment(make({{0, 0}, {1, 0.2}, {2, 0}}, rules(0.2, kInf, 0)));
  expectAllowed(s, {{0, 1}, {1, 2}});
  expectForbidden(s, {{1, 1, ForbidReason::height}});
}

TEST(Segmentation, MarginsTouchingEachOtherMerge) {
  const Segmentation s = segment(make({{0, 0}, {1, 0}, {1, 0.1}, {1.2, 0.1}, {1.2, 0}, {3, 0}},
                                      rules(kInf, kInf, 0.1)));
  expectAllowed(s, {{0, 0.9}, {1.3, 3}});
  expectForbidden(s, {{0.9, 1.3, ForbidReason::edge}});
}

TEST(Segmentation, ForbiddenIntervalOverlappingARuleStretchKeepsBothReasons) {
  // Water on [0.4, 0.8] with margin 0.05; height forbids [0.5, 1.5] (y = 0.4 x up to x = 1).
  const Segmentation s = segment(make({{0, 0}, {1, 0.4}, {2, 0}}, rules(0.2, kInf, 0.05),
                                      {{0.4, 0.8, "water"}}));
  expectAllowed(s, {{0, 0.35}, {1.5, 2}});
  expectForbidden(s, {{0.35, 0.4, ForbidReason::edge},
                      {0.4, 0.8, ForbidReason::forbidden},
                      {0.8, 1.5, ForbidReason::height}});
}

TEST(Segmentation, ObstacleAboveTheGroundLeavesFootholdsAllowed) {
  const Segmentation s = segment(make({{0, 0}, {2, 0}}, {}, {}, {{{0.5, 1}, {0.7, 1}, {0.7, 2}, {0.5, 2}}}));
  expectAllowed(s, {{0, 2}});
  EXPECT_TRUE(s.forbidden.empty());
}

TEST(Segmentation, ObstacleOnOrThroughTheGroundForbidsWhatItCovers) {
  // A box resting on flat ground on [0.5, 0.7].
  expectForbidden(segment(make({{0, 0}, {2, 0}}, {}, {}, {{{0.5, 0}, {0.7, 0}, {0.7, 0.3}, {0.5, 0.3}}})),
                  {{0.5, 0.7, ForbidReason::obstacle}});
  // A triangle cutting a slope y = 0.5 x: inside where the ground is above its base y = 0.1
  // and below its sides.
  const Segmentation s = segment(make({{0, 0}, {2, 1}}, {}, {}, {{{0.0, 0.1}, {2.0, 0.1}, {1.0, 1.1}}}));
  // Ground enters through the base at x = 0.2 and leaves through the left side y = x + 0.1
  // only where 0.5 x = x + 0.1 (x < 0): it stays inside until the right side y = 2.1 - x,
  // which it meets at 0.5 x = 2.1 - x, x = 1.4.
  expectForbidden(s, {{0.2, 1.4, ForbidReason::obstacle}});
}

// An independent statement of the rules at one x (not using segment()).
bool ruleForbidden(const Terrain& t, double x) {
  const Rules& r = t.rules();
  const auto& P = t.profile();
  if (std::fabs(t.groundHeight(x)) >= r.max_abs_height) return true;
  for (std::size_t i = 0; i + 1 < P.size(); ++i) {
    const Point a = P[i], b = P[i + 1];
    if (a.x == b.x) {
      if (std::fabs(x - a.x) <= r.edge_margin) return true;
      continue;
    }
    if (x >= a.x && x <= b.x) {
      if (std::fabs((b.y - a.y) / (b.x - a.x)) > r.max_slope) return true;
      // Either side of a step counts at the step point; a segment counts on its closure.
      const double y = a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
      if (std::fabs(y) >= r.max_abs_height) return true;
    }
  }
  for (const ForbiddenInterval& f : t.forbidden()) {
    if (x >= f.from && x <= f.to) return true;
    if (r.edge_margin > 0 && ((x >= f.from - r.edge_margin && x <= f.from) ||
                              (x >= f.to && x <= f.to + r.edge_margin)))
      return true;
  }
  for (const Polygon& poly : t.obstacles()) {  // ground point inside or on: crossing number
    const double y = t.groundHeight(x);
    bool inside = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Point a = poly[i], b = poly[j];
      if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) inside = !inside;
    }
    if (inside) return true;
  }
  return false;
}

TEST(SegmentationProperty, CoversTheProfileDisjointlyAndMatchesTheRulesAtEveryBoundary) {
  int boundaries = 0;
  for (unsigned seed = 1; seed <= 400; ++seed) {
    const Terrain t(test::randomTerrain(seed));
    const Segmentation s = segment(t);
    // Merge both lists and walk them: contiguous from xMin to xMax, no overlap.
    struct Stretch { double from, to; bool allowed; };
    std::vector<Stretch> all;
    for (const Interval& i : s.allowed) all.push_back({i.from, i.to, true});
    for (const ForbiddenStretch& f : s.forbidden) all.push_back({f.from, f.to, false});
    std::sort(all.begin(), all.end(), [](const Stretch& a, const Stretch& b) {
      return a.from < b.from || (a.from == b.from && a.to < b.to);
    });
    ASSERT_FALSE(all.empty());
    EXPECT_EQ(all.front().from, t.xMin()) << seed;
    EXPECT_EQ(all.back().to, t.xMax()) << seed;
    for (std::size_t i = 0; i < all.size(); ++i) {
      ASSERT_LE(all[i].from, all[i].to) << seed;
      if (all[i].allowed) EXPECT_GT(all[i].to - all[i].from, 0.0) << seed;
      if (i > 0) EXPECT_EQ(all[i].from, all[i - 1].to) << "gap or overlap, seed " << seed;
      if (i > 0 && all[i].allowed) EXPECT_FALSE(all[i - 1].allowed) << "unmerged, seed " << seed;
    }
    // Inside every allowed interval no rule is broken; just outside each end one is
    // (unless the end is the end of the profile).
    const double eps = 1e-7;
    for (const Interval& iv : s.allowed) {
      for (int k = 1; k < 20; ++k) {
        const double x = iv.from + (iv.to - iv.from) * k / 20.0;
        EXPECT_FALSE(ruleForbidden(t, x)) << "seed " << seed << " x " << x;
      }
      if (iv.to - iv.from > 4 * eps) {
        EXPECT_FALSE(ruleForbidden(t, iv.from + eps)) << "seed " << seed << " x " << iv.from;
        EXPECT_FALSE(ruleForbidden(t, iv.to - eps)) << "seed " << seed << " x " << iv.to;
      }
      // Just past each end lies a forbidden stretch: probe inside it (at the point itself
      // when it is an isolated forbidden point, e.g. a step with no margin).
      auto probe = [&](double end, double dir) {
        for (const ForbiddenStretch& f : s.forbidden) {
          if (f.from != end && f.to != end) continue;
          const double len = f.to - f.from;
          const double x = len > 2 * eps ? end + dir * eps : 0.5 * (f.from + f.to);
          EXPECT_TRUE(ruleForbidden(t, x)) << "seed " << seed << " x " << x;
          ++boundaries;
          return;
        }
        ADD_FAILURE() << "no forbidden stretch at the end " << end << " of an allowed interval, seed " << seed;
      };
      if (iv.from > t.xMin()) probe(iv.from, -1.0);
      if (iv.to < t.xMax()) probe(iv.to, 1.0);
    }
    for (const ForbiddenStretch& f : s.forbidden)
      EXPECT_TRUE(ruleForbidden(t, 0.5 * (f.from + f.to))) << "seed " << seed << " " << toString(f.reason);
    if (HasFailure()) return;
  }
  EXPECT_GT(boundaries, 1000);
}

TEST(Candidates, LieOnTheGridInsideAllowedIntervalsWithTheirMargin) {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const Terrain t(test::randomTerrain(seed));
    const Segmentation s = segment(t);
    const double res = 0.1;
    const std::vector<Candidate> c = candidates(t, s, res);
    std::size_t expected = 0;
    for (const Interval& iv : s.allowed)
      for (double k = std::floor(t.xMin() / res) - 1.0; k * res <= t.xMax() + res; k += 1.0)
        if (k * res > iv.from && k * res < iv.to) ++expected;
    EXPECT_EQ(c.size(), expected) << seed;
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_TRUE(isAllowed(s, c[i].x));
      EXPECT_NEAR(c[i].x / res, std::round(c[i].x / res), 1e-9);
      EXPECT_DOUBLE_EQ(c[i].y, t.groundHeight(c[i].x));
      if (i > 0) EXPECT_GT(c[i].x, c[i - 1].x);
      // Margin: distance to the nearest end of the enclosing allowed interval.
      double want = kInf;
      for (const Interval& iv : s.allowed)
        if (c[i].x > iv.from && c[i].x < iv.to) want = std::min(c[i].x - iv.from, iv.to - c[i].x);
      EXPECT_DOUBLE_EQ(c[i].margin, want);
    }
  }
}

TEST(SegmentationJson, HasTheContractShape) {
  const Segmentation s = segment(make({{0, 0}, {1, 0}, {1, 0.1}, {2, 0.1}}, rules(kInf, kInf, 0.1)));
  const Json j = toJson(s);
  ASSERT_TRUE(j["allowed"].is_array());
  EXPECT_EQ(j["allowed"][0], Json::array({0.0, 0.9}));
  EXPECT_EQ(j["forbidden"][0]["reason"], "edge");
  EXPECT_DOUBLE_EQ(j["forbidden"][0]["from"].get<double>(), 0.9);
}

}  // namespace
}  // namespace slipstep::terrain
