// Tests of the SVG canvas and the terrain drawing. The output is checked with a small XML
// parser written here (well-formedness, then element counts by attribute), not by comparing
// against saved output.

#include <gtest/gtest.h>

#include <slipstep/plot/svg_plot.hpp>
#include <slipstep/render/terrain_svg.hpp>

#include "svg_xml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace ter = slipstep::terrain;
using namespace slipstep::plot;
using namespace slipstep::render;
using namespace svgtest;

namespace {

bool isForbidColour(const std::string& c) {
  for (auto r : {ter::ForbidReason::forbidden, ter::ForbidReason::obstacle,
                 ter::ForbidReason::height, ter::ForbidReason::slope, ter::ForbidReason::edge}) {
    if (c == forbidColour(r)) return true;
  }
  return false;
}

// A small terrain: flat, a step up at x = 4, a slope, a water interval and a box.
ter::Terrain demoTerrain() {
  ter::TerrainSpec spec;
  spec.name = "svg-test";
  spec.profile = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 0.15}, {7.0, 0.15}, {9.0, 0.35}, {12.0, 0.35}};
  spec.forbidden = {{2.0, 2.5, "water & <mud>"}};
  spec.obstacles = {{{10.0, 0.35}, {10.4, 0.35}, {10.4, 1.2}, {10.0, 1.2}}};
  return ter::Terrain(std::move(spec));
}

// A segmentation written by hand for demoTerrain (not computed by segment()): it includes
// an isolated forbidden point and a stretch that starts exactly at the vertical step.
ter::Segmentation demoSegmentation() {
  ter::Segmentation seg;
  seg.allowed = {{0.0, 1.9}, {2.6, 3.9}, {4.1, 6.0}, {6.0, 7.5}, {11.0, 12.0}};
  seg.forbidden = {{1.9, 2.6, ter::ForbidReason::forbidden},
                   {3.9, 4.1, ter::ForbidReason::edge},
                   {6.0, 6.0, ter::ForbidReason::height},
                   {7.5, 9.0, ter::ForbidReason::slope},
                   {9.0, 11.0, ter::ForbidReason::obstacle}};
  return seg;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// The checker itself must reject what it is meant to catch, or the tests below prove nothing.

TEST(SvgXmlChecker, RejectsMalformedDocuments) {
  EXPECT_NO_THROW(parseXml("<svg a=\"1\"><g><x/></g></svg>"));
  EXPECT_THROW(parseXml("<svg><g></svg>"), std::runtime_error);             // unbalanced
  EXPECT_THROW(parseXml("<svg><g></x></g></svg>"), std::runtime_error);     // crossed
  EXPECT_THROW(parseXml("<svg/><svg/>"), std::runtime_error);               // two roots
  EXPECT_THROW(parseXml("<svg a=1/>"), std::runtime_error);                 // unquoted
  EXPECT_THROW(parseXml("<svg a=\"1\" a=\"2\"/>"), std::runtime_error);     // duplicate
  EXPECT_THROW(parseXml("<svg><text>a & b</text></svg>"), std::runtime_error);  // raw &
  EXPECT_THROW(parseXml("<svg a=\"x<y\"/>"), std::runtime_error);           // raw < in attr
  EXPECT_THROW(parseXml("<svg>text</svg>after"), std::runtime_error);       // text outside
  EXPECT_THROW(parseXml("<svg><text>a > b</text></svg>"), std::runtime_error);
}

// ------------------------------------------------------------------------------------------

TEST(SvgEscape, ReplacesAllFiveSpecialCharacters) {
  EXPECT_EQ(escapeXml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(escapeXml("plain 1.5 m"), "plain 1.5 m");
  EXPECT_EQ(escapeXml("&amp;"), "&amp;amp;");  // no double-decoding shortcut
}

TEST(SvgEscape, TextAndTitleRoundTripThroughTheDocument) {
  const std::string nasty = "x < 3 && y > \"2\" 'q' </svg>";
  PlotOptions o;
  o.title = nasty;
  SvgPlot plot(0.0, 10.0, 0.0, 2.0, o);
  plot.text({5.0, 1.0}, nasty);
  plot.addLegendEntry(nasty, Style{});
  const std::string svg = plot.str();
  const XmlDoc doc = parseXml(svg);  // throws if any of it leaked unescaped
  const auto n = countWhere(doc, [&](const Element& e) { return e.name == "text" && e.text == nasty; });
  EXPECT_EQ(n, 3u);  // title, data text, legend label
}

// ------------------------------------------------------------------------------------------

TEST(SvgTransform, BoundsMapToPlotAreaCornersAndYIsFlipped) {
  PlotOptions o;
  o.width_px = 800;
  o.margins = {70, 30, 40, 50};
  SvgPlot plot(-2.0, 48.0, -0.3, 1.7, o);
  const double plot_w = 800.0 - 70 - 30;
  EXPECT_DOUBLE_EQ(plot.plotLeft(), 70.0);
  EXPECT_DOUBLE_EQ(plot.plotRight(), 70.0 + plot_w);
  EXPECT_DOUBLE_EQ(plot.plotTop(), 40.0);
  EXPECT_DOUBLE_EQ(plot.height(), plot.plotBottom() + 50.0);

  const PixelPoint bl = plot.toPixel({-2.0, -0.3});
  const PixelPoint tr = plot.toPixel({48.0, 1.7});
  EXPECT_NEAR(bl.x, plot.plotLeft(), 1e-9);
  EXPECT_NEAR(bl.y, plot.plotBottom(), 1e-9);
  EXPECT_NEAR(tr.x, plot.plotRight(), 1e-9);
  EXPECT_NEAR(tr.y, plot.plotTop(), 1e-9);

  // Midpoint maps to the centre (the map is affine), order preserved, y up -> pixel y down.
  const PixelPoint mid = plot.toPixel({23.0, 0.7});
  EXPECT_NEAR(mid.x, 0.5 * (plot.plotLeft() + plot.plotRight()), 1e-9);
  EXPECT_NEAR(mid.y, 0.5 * (plot.plotTop() + plot.plotBottom()), 1e-9);
  EXPECT_LT(plot.toPixelX(1.0), plot.toPixelX(1.1));
  EXPECT_GT(plot.toPixelY(0.1), plot.toPixelY(0.2));

  // toWorld inverts toPixel.
  const ter::Point w = plot.toWorld(plot.toPixel({13.3, 0.42}));
  EXPECT_NEAR(w.x, 13.3, 1e-9);
  EXPECT_NEAR(w.y, 0.42, 1e-9);
}

TEST(SvgTransform, HeightFollowsAspectTimesExaggerationWithinClamp) {
  PlotOptions o;
  o.width_px = 1000;
  o.margins = {50, 50, 20, 30};  // plot area 900 px wide
  o.min_plot_height_px = 100;
  o.max_plot_height_px = 800;
  // 10 m x 2 m, true shape: 180 px tall; exaggeration 3: 540 px.
  SvgPlot a(0, 10, 0, 2, o);
  EXPECT_NEAR(a.plotBottom() - a.plotTop(), 180.0, 1e-9);
  EXPECT_NEAR(a.effectiveExaggeration(), 1.0, 1e-12);
  o.vertical_exaggeration = 3.0;
  SvgPlot b(0, 10, 0, 2, o);
  EXPECT_NEAR(b.plotBottom() - b.plotTop(), 540.0, 1e-9);
  EXPECT_NEAR(b.effectiveExaggeration(), 3.0, 1e-12);
  // 50 m of flat ground with 0.4 m relief: clamped up to the minimum height.
  o.vertical_exaggeration = 1.0;
  SvgPlot c(0, 50, 0, 0.4, o);
  EXPECT_NEAR(c.plotBottom() - c.plotTop(), 100.0, 1e-9);
  EXPECT_NEAR(c.effectiveExaggeration(), 100.0 / 0.4 / (900.0 / 50.0), 1e-9);
  // A tall narrow world: clamped down to the maximum.
  SvgPlot d(0, 1, 0, 10, o);
  EXPECT_NEAR(d.plotBottom() - d.plotTop(), 800.0, 1e-9);
  EXPECT_NE(c.str().find("vertical scale x"), std::string::npos);
  EXPECT_EQ(a.str().find("vertical scale x"), std::string::npos);
}

TEST(SvgTransform, RejectsDegenerateBoundsAndOptions) {
  EXPECT_THROW(SvgPlot(1, 1, 0, 1), std::invalid_argument);
  EXPECT_THROW(SvgPlot(0, 1, 2, 1), std::invalid_argument);
  EXPECT_THROW(SvgPlot(0, std::nan(""), 0, 1), std::invalid_argument);
  PlotOptions o;
  o.vertical_exaggeration = 0.0;
  EXPECT_THROW(SvgPlot(0, 1, 0, 1, o), std::invalid_argument);
  o = {};
  o.width_px = 100;  // less than margins + 50
  EXPECT_THROW(SvgPlot(0, 1, 0, 1, o), std::invalid_argument);
  SvgPlot ok(0, 1, 0, 1);
  EXPECT_THROW(ok.line({0, 0}, {INFINITY, 0}, Style{}), std::invalid_argument);
}

// ------------------------------------------------------------------------------------------

TEST(SvgTicks, HandPickedSteps) {
  EXPECT_DOUBLE_EQ(niceTickStep(50.0, 10), 5.0);
  EXPECT_DOUBLE_EQ(niceTickStep(10.0, 5), 2.0);   // exact fit is not rounded up
  EXPECT_DOUBLE_EQ(niceTickStep(1.83, 5), 0.5);   // 0.366 -> 0.5
  EXPECT_DOUBLE_EQ(niceTickStep(0.4, 5), 0.1);    // 0.08 -> 0.1
  EXPECT_DOUBLE_EQ(niceTickStep(7.0, 5), 2.0);    // 1.4 -> 2
  EXPECT_DOUBLE_EQ(niceTickStep(3000.0, 4), 1000.0);  // 750 -> 1000
  // [0.5, 4.6] with 2 ticks asked: step 5 fits no tick, so the finer 2 is used (2, 4).
  const auto few = niceTicks(0.5, 4.6, 2);
  ASSERT_EQ(few.size(), 2u);
  EXPECT_DOUBLE_EQ(few[0], 2.0);
  EXPECT_DOUBLE_EQ(few[1], 4.0);
  const auto t = niceTicks(-0.13, 1.7, 5);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[0], 0.0, 1e-12);
  EXPECT_NEAR(t[3], 1.5, 1e-12);
  EXPECT_THROW((void)niceTickStep(0.0, 5), std::invalid_argument);
  EXPECT_THROW((void)niceTickStep(1.0, 0), std::invalid_argument);
}

TEST(SvgTicks, RandomRangesFollowOneTwoFiveAndCoverTheRange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-4.0, 4.0), unit(-1.0, 1.0);
  std::uniform_int_distribution<int> count(2, 15);
  for (int trial = 0; trial < 2000; ++trial) {
    const double range = std::pow(10.0, exponent(rng));
    const double lo = unit(rng) * 3.0 * range;
    const double hi = lo + range;
    const int target = count(rng);
    const double step = niceTickStep(range, target);
    // step = m * 10^k with m in {1, 2, 5}
    const double k = std::floor(std::log10(step) + 1e-9);
    const double m = step / std::pow(10.0, k);
    const bool one_two_five = std::fabs(m - 1) < 1e-9 || std::fabs(m - 2) < 1e-9 ||
                              std::fabs(m - 5) < 1e-9;
    ASSERT_TRUE(one_two_five) << "range " << range << " target " << target << " step " << step;
    // At most target intervals, and the next smaller nice step would give more.
    ASSERT_LE(range / step, target * (1 + 1e-9));
    const double smaller = std::fabs(m - 5) < 1e-9 ? step * 0.4 : step * 0.5;  // 5->2, 2->1, 1->0.5
    ASSERT_GT(range / smaller, target * (1 - 1e-9));

    // niceTicks uses that step, or a finer 1-2-5 step when fewer than two ticks would fit.
    const auto ticks = niceTicks(lo, hi, target);
    ASSERT_GE(ticks.size(), 2u) << "[" << lo << ", " << hi << "] target " << target;
    const double used = ticks[1] - ticks[0];
    ASSERT_LE(used, step * (1 + 1e-9));
    if (used < step * (1 - 1e-9)) {
      // refined: the coarser step would have left fewer than two ticks in the range
      ASSERT_LT(std::floor(hi / step + 1e-9) - std::ceil(lo / step - 1e-9), 1.0);
    }
    const double uk = std::floor(std::log10(used) + 1e-9);
    const double um = used / std::pow(10.0, uk);
    ASSERT_TRUE(std::fabs(um - 1) < 1e-6 || std::fabs(um - 2) < 1e-6 || std::fabs(um - 5) < 1e-6)
        << "used step " << used;
    const double tol = 1e-9 * range;
    EXPECT_GE(ticks.front(), lo - tol);
    EXPECT_LE(ticks.back(), hi + tol);
    EXPECT_LT(ticks.front() - lo, used + tol);  // no tick left out at either end
    EXPECT_LT(hi - ticks.back(), used + tol);
    for (std::size_t i = 0; i < ticks.size(); ++i) {
      EXPECT_NEAR(ticks[i] / used, std::round(ticks[i] / used), 1e-6);  // multiples of step
      if (i > 0) {
        EXPECT_NEAR(ticks[i] - ticks[i - 1], used, 1e-9 * used + tol);
      }
    }
  }
}

TEST(SvgTicks, LabelsUseTheDecimalsOfTheStep) {
  EXPECT_EQ(formatTick(10.0, 5.0), "10");
  EXPECT_EQ(formatTick(0.30000000000000004, 0.1), "0.3");
  EXPECT_EQ(formatTick(0.25, 0.05), "0.25");
  EXPECT_EQ(formatTick(-1e-17, 0.2), "0.0");
  EXPECT_EQ(formatTick(-0.5, 0.5), "-0.5");
  EXPECT_EQ(formatTick(2000.0, 1000.0), "2000");
}

TEST(SvgTicks, AxisLabelsAppearInTheDocument) {
  PlotOptions o;
  o.width_px = 1000;
  SvgPlot plot(0.0, 50.0, -1.0, 1.0, o);
  const XmlDoc doc = parseXml(plot.str());
  std::vector<std::string> labels;
  for (const auto& e : doc.elements) {
    if (e.name == "text" && hasClass(e, "tick-label")) labels.push_back(e.text);
  }
  ASSERT_EQ(labels.size(), plot.xTicks().size() + plot.yTicks().size());
  const double x_step = plot.xTicks()[1] - plot.xTicks()[0];
  for (std::size_t i = 0; i < plot.xTicks().size(); ++i) {
    EXPECT_EQ(labels[i], formatTick(plot.xTicks()[i], x_step));
    EXPECT_NEAR(std::stod(labels[i]), plot.xTicks()[i], 1e-9);
  }
  EXPECT_NEAR(plot.xTicks().front(), 0.0, 1e-12);
  EXPECT_NEAR(plot.xTicks().back(), 50.0, 1e-9);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), "-0"), 0);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), "-0.0"), 0);
}

// ------------------------------------------------------------------------------------------

TEST(SvgPlotDocument, EveryPrimitiveGivesWellFormedXmlWithOneRoot) {
  PlotOptions o;
  o.title = "all primitives";
  SvgPlot plot(0, 10, 0, 3, o);
  Style s;
  s.stroke = "#1f77b4";
  s.stroke_width = 2;
  s.dash = "6 3";
  s.opacity = 0.5;
  s.css_class = "body-path";
  plot.polyline({{0, 1}, {5, 2}, {10, 1}}, s);
  plot.line({0, 0}, {10, 3}, s);
  Style f = s;
  f.fill = "#cccccc";
  plot.polygon({{1, 1}, {2, 1}, {2, 2}}, f);
  plot.circle({3, 1}, 4, f);
  for (auto m : {MarkerShape::cross, MarkerShape::x, MarkerShape::circle,
                 MarkerShape::square, MarkerShape::diamond, MarkerShape::triangle}) {
    plot.marker({4, 1}, m, 5, f);
  }
  plot.text({5, 2}, "apex 1");
  plot.textAt({10, 10}, "corner");
  plot.addLegendEntry("body", s);
  plot.addLegendEntry("landing", s, MarkerShape::cross);
  plot.polyline({{1, 1}}, s);  // too short: nothing
  plot.polygon({{1, 1}, {2, 2}}, f);

  const std::string svg = plot.str();
  ASSERT_EQ(svg.rfind("<?xml", 0), 0u);
  XmlDoc doc;
  ASSERT_NO_THROW(doc = parseXml(svg));
  EXPECT_EQ(doc.elements[0].name, "svg");
  EXPECT_EQ(attrOr(doc.elements[0], "xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return e.depth == 0; }), 1u);
  // 1 polyline + 1 line + 1 polygon + 1 circle + 6 markers in the data group (the short
  // polyline and polygon add nothing); the legend swatches carry a class of their own.
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "body-path"); }), 10u);
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return e.name == "text" && e.text == "apex 1"; }),
            1u);
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "legend-swatch"); }), 2u);
  EXPECT_EQ(countWhere(doc, [](const Element& e) {
              return e.name == "text" && hasClass(e, "title") && e.text == "all primitives";
            }),
            1u);
  // Numbers are plain C-locale decimals.
  for (const auto& e : doc.elements) {
    for (const auto& [k, v] : e.attrs) {
      EXPECT_EQ(v.find("nan"), std::string::npos) << k;
      EXPECT_EQ(v.find("inf"), std::string::npos) << k;
    }
  }
}

TEST(SvgPlotDocument, LegendBelowGrowsTheImageAndCoversNothing) {
  PlotOptions o;
  o.width_px = 500;  // narrow: eight entries must wrap onto several rows
  SvgPlot below(0, 10, 0, 2, o);
  const double h0 = below.height();
  for (int i = 0; i < 8; ++i) below.addLegendEntry("entry number " + std::to_string(i), Style{});
  EXPECT_GT(below.height(), h0 + 2 * 18.0);  // at least three rows
  o.legend = LegendPlacement::inside;
  SvgPlot inside(0, 10, 0, 2, o);
  for (int i = 0; i < 8; ++i) inside.addLegendEntry("entry number " + std::to_string(i), Style{});
  EXPECT_DOUBLE_EQ(inside.height(), h0);

  auto labelYs = [](const SvgPlot& p) {
    std::vector<std::pair<double, double>> xy;
    const XmlDoc doc = parseXml(p.str());
    EXPECT_NEAR(std::stod(attrOr(doc.elements[0], "height")), p.height(), 0.006);
    for (const auto& e : doc.elements) {
      if (hasClass(e, "legend-label")) xy.emplace_back(std::stod(attrOr(e, "x")), std::stod(attrOr(e, "y")));
    }
    return xy;
  };
  const auto b = labelYs(below);
  ASSERT_EQ(b.size(), 8u);
  for (const auto& [x, y] : b) {
    EXPECT_GT(y, below.plotBottom() + 40.0);  // under the x-axis label
    EXPECT_LT(y, below.height());
    EXPECT_LT(x, below.plotRight());
  }
  const auto in = labelYs(inside);
  ASSERT_EQ(in.size(), 8u);
  for (const auto& [x, y] : in) {
    EXPECT_GT(y, inside.plotTop());
    EXPECT_LT(y, inside.plotBottom());
    EXPECT_GT(x, inside.plotLeft());
  }
}

TEST(SvgPlotDocument, PolylinePointsAreTheTransformedWorldPoints) {
  SvgPlot plot(0, 10, 0, 2);
  Style s;
  s.css_class = "probe";
  const std::vector<ter::Point> world = {{0, 0}, {2.5, 1.0}, {10, 2}};
  plot.polyline(world, s);
  const XmlDoc doc = parseXml(plot.str());
  const auto it = std::find_if(doc.elements.begin(), doc.elements.end(),
                               [](const Element& e) { return hasClass(e, "probe"); });
  ASSERT_NE(it, doc.elements.end());
  const auto px = parsePoints(attrOr(*it, "points"));
  ASSERT_EQ(px.size(), world.size());
  for (std::size_t i = 0; i < world.size(); ++i) {
    EXPECT_NEAR(px[i].x, plot.toPixelX(world[i].x), 0.006);
    EXPECT_NEAR(px[i].y, plot.toPixelY(world[i].y), 0.006);
  }
}

TEST(SvgPlotDocument, WriteToUnwritablePathThrowsNamingIt) {
  SvgPlot plot(0, 1, 0, 1);
  const std::string bad = "/nonexistent-slipstep-dir/sub/plot.svg";
  try {
    plot.write(bad);
    FAIL() << "write to " << bad << " did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
}

TEST(SvgPlotDocument, WriteStoresExactlyStr) {
  SvgPlot plot(0, 1, 0, 1);
  plot.text({0.5, 0.5}, "hello");
  const auto path = std::filesystem::temp_directory_path() /
                    ("slipstep_test_svg_" + std::to_string(::getpid()) + ".svg");
  plot.write(path.string());
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), plot.str());
  std::filesystem::remove(path);
}

// ------------------------------------------------------------------------------------------

TEST(SvgTerrain, OneGreenElementPerAllowedIntervalOneRedPerForbiddenStretch) {
  const ter::Terrain terrain = demoTerrain();
  const ter::Segmentation seg = demoSegmentation();
  SvgPlot plot(0, 12, -0.2, 2.0);
  drawTerrain(plot, terrain, seg);
  XmlDoc doc;
  ASSERT_NO_THROW(doc = parseXml(plot.str()));

  const auto green = countWhere(doc, [](const Element& e) {
    return attrOr(e, "stroke") == kAllowedColour;
  });
  const auto red = countWhere(doc, [](const Element& e) {
    return isForbidColour(attrOr(e, "stroke")) || isForbidColour(attrOr(e, "fill"));
  });
  EXPECT_EQ(green, seg.allowed.size());
  EXPECT_EQ(red, seg.forbidden.size());
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "allowed"); }),
            seg.allowed.size());
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "forbidden"); }),
            seg.forbidden.size());
  // Each reason in its own colour and class.
  EXPECT_EQ(countWhere(doc, [](const Element& e) {
              return hasClass(e, "forbidden-slope") &&
                     attrOr(e, "stroke") == forbidColour(ter::ForbidReason::slope);
            }),
            1u);
  // The isolated point is a filled circle, everything else a polyline.
  EXPECT_EQ(countWhere(doc, [](const Element& e) {
              return e.name == "circle" && hasClass(e, "forbidden-height");
            }),
            1u);
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "obstacle"); }), 1u);
  EXPECT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "ground"); }), 1u);
  // The forbidden interval's label, escaped and decoded back.
  EXPECT_EQ(countWhere(doc, [](const Element& e) {
              return hasClass(e, "forbidden-label") && e.text == "water & <mud>";
            }),
            1u);

  DrawTerrainOptions no_labels;
  no_labels.label_forbidden_intervals = false;
  SvgPlot plain(0, 12, -0.2, 2.0);
  drawTerrain(plain, terrain, seg, no_labels);
  EXPECT_EQ(countWhere(parseXml(plain.str()),
                       [](const Element& e) { return hasClass(e, "forbidden-label"); }),
            0u);
}

TEST(SvgTerrain, StretchesFollowTheGroundBetweenTheirEnds) {
  const ter::Terrain terrain = demoTerrain();
  ter::Segmentation seg;
  // Across the slope kink at x = 7 (ground 0.15 -> 0.35 over [7, 9]), and across the step
  // at x = 4; and one that ends exactly at the step (must stay on the low side).
  seg.allowed = {{6.0, 8.0}};
  seg.forbidden = {{3.5, 4.5, ter::ForbidReason::edge}, {3.0, 4.0, ter::ForbidReason::slope}};
  SvgPlot plot(0, 12, -0.2, 2.0);
  drawTerrain(plot, terrain, seg);
  const XmlDoc doc = parseXml(plot.str());
  auto pointsOf = [&](const std::string& cls) {
    const auto it = std::find_if(doc.elements.begin(), doc.elements.end(),
                                 [&](const Element& e) { return hasClass(e, cls); });
    EXPECT_NE(it, doc.elements.end()) << cls;
    std::vector<ter::Point> w;
    if (it == doc.elements.end()) return w;
    for (const auto& p : parsePoints(attrOr(*it, "points"))) w.push_back(plot.toWorld(p));
    return w;
  };
  const double tol = 0.01 / std::min(plot.scaleX(), plot.scaleY());  // pixel rounding
  // Hand-derived: 6 -> (6, 0.15), kink (7, 0.15), 8 -> (8, 0.25).
  const auto a = pointsOf("allowed");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_NEAR(a[0].x, 6.0, tol);  EXPECT_NEAR(a[0].y, 0.15, tol);
  EXPECT_NEAR(a[1].x, 7.0, tol);  EXPECT_NEAR(a[1].y, 0.15, tol);
  EXPECT_NEAR(a[2].x, 8.0, tol);  EXPECT_NEAR(a[2].y, 0.25, tol);
  // Across the step: (3.5, 0), (4, 0), (4, 0.15), (4.5, 0.15).
  const auto e = pointsOf("forbidden-edge");
  ASSERT_EQ(e.size(), 4u);
  EXPECT_NEAR(e[1].x, 4.0, tol);  EXPECT_NEAR(e[1].y, 0.0, tol);
  EXPECT_NEAR(e[2].x, 4.0, tol);  EXPECT_NEAR(e[2].y, 0.15, tol);
  EXPECT_NEAR(e[3].x, 4.5, tol);  EXPECT_NEAR(e[3].y, 0.15, tol);
  // Ending at the step: no riser.
  const auto s = pointsOf("forbidden-slope");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[1].x, 4.0, tol);  EXPECT_NEAR(s[1].y, 0.0, tol);
}

TEST(SvgTerrain, PlotTerrainSizesCanvasAndAddsLegendPerReason) {
  const ter::Terrain terrain = demoTerrain();
  const ter::Segmentation seg = demoSegmentation();
  const SvgPlot plot = plotTerrain(terrain, seg);
  EXPECT_LE(plot.xMin(), terrain.xMin());
  EXPECT_GE(plot.xMax(), terrain.xMax());
  EXPECT_LT(plot.yMin(), terrain.yMin());
  EXPECT_GE(plot.yMax(), terrain.yMax() + 1.5 - 1e-12);  // body headroom
  EXPECT_GE(plot.yMax(), 1.2);                            // obstacle top
  const XmlDoc doc = parseXml(plot.str());
  std::vector<std::string> legend;
  for (const auto& e : doc.elements) {
    if (hasClass(e, "legend-label")) legend.push_back(e.text);
  }
  // allowed + five reasons + obstacle
  EXPECT_EQ(legend.size(), 7u);
  EXPECT_EQ(legend.front(), "allowed");
  EXPECT_EQ(countWhere(doc, [](const Element& e) {
              return e.name == "text" && hasClass(e, "title") && e.text == "terrain svg-test";
            }),
            1u);
  // Counting by colour outside the legend still matches the segmentation.
  const auto green = countWhere(doc, [](const Element& e) {
    return hasClass(e, "allowed") && attrOr(e, "stroke") == kAllowedColour;
  });
  EXPECT_EQ(green, seg.allowed.size());

  // Only the reasons present get a legend entry.
  ter::Segmentation one;
  one.allowed = {{0.0, 5.0}};
  one.forbidden = {{5.0, 12.0, ter::ForbidReason::slope}};
  const XmlDoc d2 = parseXml(plotTerrain(terrain, one).str());
  EXPECT_EQ(countWhere(d2, [](const Element& e) { return hasClass(e, "legend-label"); }), 3u);
}

TEST(SvgTerrain, LongFlatTerrainStaysReadable) {
  ter::TerrainSpec spec;
  spec.name = "long";
  for (int i = 0; i <= 100; ++i) {
    spec.profile.push_back({0.5 * i, 0.2 * std::sin(0.3 * i)});  // 50 m, 0.4 m relief
  }
  const ter::Terrain terrain(std::move(spec));
  ter::Segmentation seg;
  seg.allowed = {{0.0, 50.0}};
  const SvgPlot plot = plotTerrain(terrain, seg);
  // The relief spans a useful number of pixels, and the drawing says it is exaggerated.
  const double relief_px = (terrain.yMax() - terrain.yMin()) * plot.scaleY();
  EXPECT_GT(relief_px, 40.0);
  EXPECT_GT(plot.effectiveExaggeration(), 1.5);
  EXPECT_LE(plot.height(), 1000.0);
}

TEST(SvgStack, PanelsStackTopToBottomWithUniqueClipIds) {
  PlotOptions wide;
  wide.width_px = 900.0;
  SvgPlot a(0.0, 1.0, 0.0, 1.0, wide);
  a.line({0.0, 0.0}, {1.0, 1.0}, Style{});
  SvgPlot b(0.0, 2.0, -1.0, 1.0);
  b.line({0.0, 0.0}, {2.0, 0.5}, Style{});
  const std::string doc = stackPlots({{&a, "top"}, {&b, "bottom"}});
  const XmlDoc x = parseXml(doc);
  // One root holding two nested panels, each with its own clip path.
  EXPECT_EQ(countWhere(x, [](const Element& e) { return e.name == "svg"; }), 3u);
  EXPECT_NE(doc.find("clipPath id=\"slipstep-plot-area-top\""), std::string::npos);
  EXPECT_NE(doc.find("clipPath id=\"slipstep-plot-area-bottom\""), std::string::npos);
  EXPECT_NE(doc.find("url(#slipstep-plot-area-bottom)"), std::string::npos);
  EXPECT_EQ(doc.find("url(#slipstep-plot-area)"), std::string::npos);
  // The root is as wide as the widest panel and as tall as both; the second panel starts
  // where the first ends.
  char size[128];
  std::snprintf(size, sizeof size, "width=\"%.2f\" height=\"%.2f\"", std::max(a.width(), b.width()),
                a.height() + b.height());
  EXPECT_NE(doc.find(size), std::string::npos) << size;
  char offset[64];
  std::snprintf(offset, sizeof offset, "<svg x=\"0\" y=\"%.2f\"", a.height());
  EXPECT_NE(doc.find(offset), std::string::npos) << offset;
}

// ------------------------------------------------------------------------------------------
// Layout and size (issue 20 part 4)

// The rotated y label must clear the widest tick label. Heights of a VLO section need four
// decimals ("0.9705"): with the label at its old fixed place (46 px left of the axis) its
// glyphs ran into those labels. Boxes as the canvas estimates text (0.6 em per character).
TEST(SvgLayout, YAxisLabelClearsTheWidestTickLabel) {
  for (double left : {64.0, 80.0, 120.0}) {
    PlotOptions o;
    o.margins.left = left;
    o.min_plot_height_px = o.max_plot_height_px = 400.0;
    o.vertical_exaggeration = 1e6;
    o.note_exaggeration = false;
    o.y_label = "CoM height [m]";
    SvgPlot plot(-0.02, 0.25, 0.9700, 0.9730, o);
    const XmlDoc doc = parseXml(plot.str());
    ASSERT_EQ(countWhere(doc, [](const Element& e) { return hasClass(e, "axis-label") && e.text == "CoM height [m]"; }), 1u);
    EXPECT_EQ(overlappingTexts(doc, {"tick-label", "axis-label", "title"}), std::vector<std::string>{}) << "left " << left;
    for (const Element& e : doc.elements) {  // and inside the image
      if (e.name != "text") continue;
      const Box b = textBox(e);
      EXPECT_GE(b.x0, 0.0) << e.text << " at left margin " << left;
    }
  }
}

// Douglas-Peucker in pixels: far fewer points, and every original sample within the
// tolerance (plus the 0.05 px of one-decimal rounding) of the drawn polyline.
TEST(SvgLayout, SimplifiedPolylineStaysWithinAPixelOfEverySample) {
  PlotOptions o;
  o.width_px = 1200.0;
  o.min_plot_height_px = o.max_plot_height_px = 200.0;
  o.simplify_px = 0.3;
  o.point_decimals = 1;
  o.note_exaggeration = false;
  std::vector<Point> series;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  for (int i = 0; i <= 20000; ++i) {  // 20 s at 1 kHz: a gait-like wave, a step and noise
    const double t = i * 1e-3;
    series.push_back({t, 500.0 * std::max(0.0, std::sin(2.0 * 3.14159 * t / 0.8)) + (t > 10.0 ? 50.0 : 0.0) +
                             0.4 * noise(rng)});  // 0.1 px of noise: a smooth signal
  }
  SvgPlot plot(0.0, 20.0, -100.0, 700.0, o);
  plot.polyline(series, Style{});
  const XmlDoc doc = parseXml(plot.str());
  const auto line = std::find_if(doc.elements.begin(), doc.elements.end(), [](const Element& e) { return e.name == "polyline"; });
  ASSERT_NE(line, doc.elements.end());
  const std::vector<PixelPoint> drawn = parsePoints(attrOr(*line, "points"));
  ASSERT_GE(drawn.size(), 2u);
  const double plot_w = plot.plotRight() - plot.plotLeft();
  EXPECT_LT(static_cast<double>(drawn.size()), 2.0 * plot_w) << "at most ~1 point per pixel column and a few";
  EXPECT_LT(drawn.size(), series.size() / 4);
  double worst = 0.0;
  for (const Point& p : series) {
    const PixelPoint q = plot.toPixel(p);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < drawn.size(); ++k) {
      const PixelPoint a = drawn[k - 1], b = drawn[k];
      const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      const double t = l2 > 0 ? std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
      best = std::min(best, std::hypot(q.x - a.x - t * dx, q.y - a.y - t * dy));
    }
    worst = std::max(worst, best);
  }
  EXPECT_LE(worst, 0.3 + 0.075) << "a sample is further than the tolerance from the drawn line";
  // The ends are the series' own, and nothing is simplified by default.
  EXPECT_NEAR(drawn.front().x, plot.toPixelX(0.0), 0.051);
  EXPECT_NEAR(drawn.back().x, plot.toPixelX(20.0), 0.051);
  PlotOptions keep = o;
  keep.simplify_px = 0.0;
  SvgPlot all(0.0, 20.0, -100.0, 700.0, keep);
  all.polyline(series, Style{});
  const XmlDoc all_doc = parseXml(all.str());
  const auto all_line = std::find_if(all_doc.elements.begin(), all_doc.elements.end(), [](const Element& e) { return e.name == "polyline"; });
  EXPECT_EQ(parsePoints(attrOr(*all_line, "points")).size(), series.size());
  PlotOptions bad = o;
  bad.point_decimals = 3;
  EXPECT_THROW(SvgPlot(0, 1, 0, 1, bad), std::invalid_argument);
  bad = o;
  bad.simplify_px = -1.0;
  EXPECT_THROW(SvgPlot(0, 1, 0, 1, bad), std::invalid_argument);
}

TEST(SvgLayout, SimplifyKeepsCornersAndDropsCollinearPoints) {
  const std::vector<PixelPoint> line{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {3, 2}};
  const std::vector<PixelPoint> kept = simplifyPolyline(line, 0.1);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[1].x, 3.0);
  EXPECT_EQ(kept[1].y, 0.0);
  EXPECT_EQ(simplifyPolyline(line, 0.0).size(), line.size());
}

// A group keeps a drawn object's elements together; str() closes what is left open.
TEST(SvgLayout, GroupsNestAndBalance) {
  SvgPlot plot(0, 1, 0, 1);
  plot.beginGroup("figure");
  plot.line({0, 0}, {1, 1}, Style{});
  plot.line({0, 1}, {1, 0}, Style{});
  plot.endGroup();
  plot.beginGroup("open");
  plot.line({0, 0}, {1, 0}, Style{});
  EXPECT_THROW({ SvgPlot p(0, 1, 0, 1); p.endGroup(); }, std::logic_error);
  const XmlDoc doc = parseXml(plot.str());
  const auto groups = groupsOf(doc, "figure");
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].size(), 2u);
  EXPECT_EQ(groupsOf(doc, "open").size(), 1u);
}

// Step counts on the x axis: whole-number ticks however wide the panel.
TEST(SvgLayout, XTickMinStepGivesWholeNumberTicks) {
  PlotOptions o;
  o.width_px = 1600.0;
  o.x_tick_min_step = 1.0;
  for (int n : {1, 2, 4, 10, 37}) {
    SvgPlot plot(0.5, n + 0.5, 0.0, 1.0, o);
    ASSERT_FALSE(plot.xTicks().empty()) << n;
    if (n >= 2) {
      for (double t : plot.xTicks()) EXPECT_EQ(t, std::round(t)) << "n " << n;
    }
  }
}
