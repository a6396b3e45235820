#include <slipstep/plot/svg_plot.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace slipstep::plot {
namespace {

constexpr std::string_view kClipId = "slipstep-plot-area";
constexpr double kAxisFontPx = 12.0;
constexpr double kTitleFontPx = 16.0;
constexpr double kLegendFontPx = 12.0;

void requireFinite(double v, const char* what) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(std::string("SvgPlot: ") + what + " must be finite");
  }
}

/// Fixed-point text with `decimals` digits, C locale, trailing zeros kept.
std::string fixed(double v, int decimals) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed,
                                 decimals);
  if (ec != std::errc()) {
    return "0";
  }
  return std::string(buf.data(), end);
}

/// A pixel coordinate: `decimals` decimals (two by default), trailing zeros trimmed, never "-0".
std::string num(double v, int decimals = 2) {
  std::string s = fixed(v, decimals);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string attr(std::string_view name, std::string_view value) {
  std::string out = " ";
  out += name;
  out += "=\"";
  out += escapeXml(value);
  out += '"';
  return out;
}

std::string attr(std::string_view name, double value) { return attr(name, num(value)); }

std::string styleAttrs(const Style& s) {
  requireFinite(s.stroke_width, "stroke width");
  requireFinite(s.opacity, "opacity");
  std::string out = attr("stroke", s.stroke.empty() ? "none" : s.stroke);
  out += attr("stroke-width", s.stroke_width);
  out += attr("fill", s.fill.empty() ? "none" : s.fill);
  if (!s.dash.empty()) out += attr("stroke-dasharray", s.dash);
  if (s.opacity < 1.0) out += attr("opacity", std::clamp(s.opacity, 0.0, 1.0));
  if (!s.css_class.empty()) out += attr("class", s.css_class);
  return out;
}

std::string_view anchorName(TextAnchor a) {
  switch (a) {
    case TextAnchor::start: return "start";
    case TextAnchor::middle: return "middle";
    case TextAnchor::end: return "end";
  }
  return "start";
}

std::string textElement(PixelPoint p, std::string_view content, const TextStyle& st,
                        std::string_view extra_attrs = {}) {
  requireFinite(st.size_px, "text size");
  std::string out = "<text";
  out += attr("x", p.x + st.dx_px);
  out += attr("y", p.y + st.dy_px);
  out += attr("font-size", st.size_px);
  out += attr("fill", st.colour);
  out += attr("text-anchor", anchorName(st.anchor));
  if (!st.css_class.empty()) out += attr("class", st.css_class);
  out += extra_attrs;
  out += '>';
  out += escapeXml(content);
  out += "</text>";
  return out;
}

std::string pointsAttr(const std::vector<PixelPoint>& pts, int decimals = 2) {
  std::string s;
  s.reserve(pts.size() * 12);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) s += ' ';
    s += num(pts[i].x, decimals);
    s += ',';
    s += num(pts[i].y, decimals);
  }
  return attr("points", s);
}

/// Distance from p to the segment [a, b].
double segmentDistance(PixelPoint p, PixelPoint a, PixelPoint b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

/// One SVG element for a marker centred at pixel c.
std::string markerElement(PixelPoint c, MarkerShape shape, double r, const Style& style) {
  const std::string sa = styleAttrs(style);
  auto pathOf = [&](const std::string& d) { return "<path" + attr("d", d) + sa + "/>"; };
  const std::string x0 = num(c.x - r), x1 = num(c.x + r), y0 = num(c.y - r), y1 = num(c.y + r);
  const std::string cx = num(c.x), cy = num(c.y);
  switch (shape) {
    case MarkerShape::cross:
      return pathOf("M" + x0 + " " + cy + "H" + x1 + "M" + cx + " " + y0 + "V" + y1);
    case MarkerShape::x:
      return pathOf("M" + x0 + " " + y0 + "L" + x1 + " " + y1 + "M" + x0 + " " + y1 + "L" + x1 +
                    " " + y0);
    case MarkerShape::circle:
      return "<circle" + attr("cx", c.x) + attr("cy", c.y) + attr("r", r) + sa + "/>";
    case MarkerShape::square:
      return "<rect" + attr("x", c.x - r) + attr("y", c.y - r) + attr("width", 2 * r) +
             attr("height", 2 * r) + sa + "/>";
    case MarkerShape::diamond:
      return pathOf("M" + cx + " " + y0 + "L" + x1 + " " + cy + "L" + cx + " " + y1 + "L" + x0 +
                    " " + cy + "Z");
    case MarkerShape::triangle:
      return pathOf("M" + cx + " " + y0 + "L" + x1 + " " + y1 + "L" + x0 + " " + y1 + "Z");
  }
  return {};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Free helpers

double niceTickStep(double range, int target_count) {
  if (!std::isfinite(range) || range <= 0.0 || target_count < 1) {
    throw std::invalid_argument("niceTickStep: range must be finite and > 0, target_count >= 1");
  }
  const double raw = range / target_count;
  const double base = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    // The tolerance keeps an exact fit (range 10, 5 ticks -> 2) from rounding up.
    if (m * base >= raw * (1.0 - 1e-9)) return m * base;
  }
  return 10.0 * base;
}

std::vector<double> niceTicks(double lo, double hi, int target_count) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) {
    throw std::invalid_argument("niceTicks: need finite lo < hi");
  }
  double step = niceTickStep(hi - lo, target_count);
  std::vector<double> ticks;
  while (true) {
    ticks.clear();
    const auto first = static_cast<long long>(std::ceil(lo / step - 1e-9));
    const auto last = static_cast<long long>(std::floor(hi / step + 1e-9));
    for (long long k = first; k <= last; ++k) ticks.push_back(static_cast<double>(k) * step);
    // An axis needs two labelled ticks to be read; once step <= (hi - lo) / 2 it has them.
    if (ticks.size() >= 2) return ticks;
    const double base = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const double m = std::round(step / base);
    step = m >= 5.0 ? 2.0 * base : m >= 2.0 ? base : 0.5 * base;  // 5 -> 2 -> 1 -> 0.5
  }
}

std::string formatTick(double value, double step) {
  int decimals = 0;
  const double s = std::fabs(step);
  while (decimals < 12) {
    const double scaled = s * std::pow(10.0, decimals);
    if (std::fabs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
    ++decimals;
  }
  std::string out = fixed(value, decimals);
  if (!out.empty() && out.front() == '-' &&
      out.find_first_not_of("0.", 1) == std::string::npos) {
    out.erase(0, 1);  // "-0.0" -> "0.0"
  }
  return out;
}

std::vector<PixelPoint> simplifyPolyline(const std::vector<PixelPoint>& points, double tolerance) {
  if (!(tolerance > 0.0) || points.size() < 3) return points;
  std::vector<char> keep(points.size(), 0);
  keep.front() = keep.back() = 1;
  // Iterative, so a long series cannot overflow the stack.
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, points.size() - 1}};
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    if (b <= a + 1) continue;
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double d = segmentDistance(points[i], points[a], points[b]);
      if (d > worst) {
        worst = d;
        at = i;
      }
    }
    if (worst > tolerance) {
      keep[at] = 1;
      todo.emplace_back(a, at);
      todo.emplace_back(at, b);
    }
  }
  std::vector<PixelPoint> out;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (keep[i]) out.push_back(points[i]);
  return out;
}

// ---------------------------------------------------------------------------------------------
// SvgPlot

SvgPlot::SvgPlot(double x_min, double x_max, double y_min, double y_max, PlotOptions options)
    : x_min_(x_min), x_max_(x_max), y_min_(y_min), y_max_(y_max), options_(std::move(options)) {
  for (double v : {x_min, x_max, y_min, y_max}) requireFinite(v, "world bound");
  if (x_max <= x_min || y_max <= y_min) {
    throw std::invalid_argument("SvgPlot: world bounds need x_min < x_max and y_min < y_max");
  }
  const Margins& m = options_.margins;
  for (double v : {options_.width_px, options_.vertical_exaggeration, options_.min_plot_height_px,
                   options_.max_plot_height_px, m.left, m.right, m.top, m.bottom}) {
    requireFinite(v, "layout option");
  }
  if (m.left < 0 || m.right < 0 || m.top < 0 || m.bottom < 0) {
    throw std::invalid_argument("SvgPlot: margins must be >= 0");
  }
  const double plot_w = options_.width_px - m.left - m.right;
  if (plot_w < 50.0) {
    throw std::invalid_argument("SvgPlot: width_px leaves less than 50 px for the plot area");
  }
  if (options_.vertical_exaggeration <= 0.0) {
    throw std::invalid_argument("SvgPlot: vertical_exaggeration must be > 0");
  }
  if (!(options_.simplify_px >= 0.0) || !std::isfinite(options_.simplify_px)) {
    throw std::invalid_argument("SvgPlot: simplify_px must be finite and >= 0");
  }
  if (options_.point_decimals < 0 || options_.point_decimals > 2) {
    throw std::invalid_argument("SvgPlot: point_decimals must be in [0, 2]");
  }
  if (options_.min_plot_height_px < 1.0 ||
      options_.min_plot_height_px > options_.max_plot_height_px) {
    throw std::invalid_argument("SvgPlot: need 1 <= min_plot_height_px <= max_plot_height_px");
  }
  const double natural_h =
      plot_w * (y_max - y_min) / (x_max - x_min) * options_.vertical_exaggeration;
  const double plot_h =
      std::clamp(natural_h, options_.min_plot_height_px, options_.max_plot_height_px);

  width_ = options_.width_px;
  base_height_ = plot_h + m.top + m.bottom;
  left_ = m.left;
  right_ = m.left + plot_w;
  top_ = m.top;
  bottom_ = m.top + plot_h;
  sx_ = plot_w / (x_max - x_min);
  sy_ = plot_h / (y_max - y_min);
  int x_target = std::max(2, static_cast<int>(plot_w / 90.0));
  if (options_.x_tick_min_step > 0.0 && std::isfinite(options_.x_tick_min_step)) {
    // niceTickStep picks the smallest 1-2-5 step >= range / target: a target of at most
    // range / min_step keeps it >= min_step.
    const double most = std::floor((x_max - x_min) / options_.x_tick_min_step + 1e-9);
    x_target = std::clamp(static_cast<int>(std::min<double>(x_target, most)), 1, x_target);
  }
  x_ticks_ = niceTicks(x_min, x_max, x_target);
  y_ticks_ = niceTicks(y_min, y_max, std::max(2, static_cast<int>(plot_h / 45.0)));
}

double SvgPlot::height() const {
  if (options_.legend != LegendPlacement::below || legend_.empty()) return base_height_;
  return base_height_ + legendBelowLayout().second;
}

double SvgPlot::toPixelX(double x) const { return left_ + (x - x_min_) * sx_; }
double SvgPlot::toPixelY(double y) const { return bottom_ - (y - y_min_) * sy_; }
PixelPoint SvgPlot::toPixel(Point p) const { return {toPixelX(p.x), toPixelY(p.y)}; }
Point SvgPlot::toWorld(PixelPoint p) const {
  return {x_min_ + (p.x - left_) / sx_, y_min_ + (bottom_ - p.y) / sy_};
}

void SvgPlot::polyline(const std::vector<Point>& points, const Style& style) {
  if (points.size() < 2) return;
  std::vector<PixelPoint> px;
  px.reserve(points.size());
  for (const Point& p : points) {
    requireFinite(p.x, "polyline x");
    requireFinite(p.y, "polyline y");
    px.push_back(toPixel(p));
  }
  px = simplifyPolyline(px, options_.simplify_px);
  elements_.push_back("<polyline" + pointsAttr(px, options_.point_decimals) + styleAttrs(style) +
                      " stroke-linejoin=\"round\"/>");
}

void SvgPlot::line(Point a, Point b, const Style& style) {
  for (double v : {a.x, a.y, b.x, b.y}) requireFinite(v, "line end");
  const PixelPoint pa = toPixel(a), pb = toPixel(b);
  elements_.push_back("<line" + attr("x1", pa.x) + attr("y1", pa.y) + attr("x2", pb.x) +
                      attr("y2", pb.y) + styleAttrs(style) + "/>");
}

void SvgPlot::polygon(const std::vector<Point>& points, const Style& style) {
  if (points.size() < 3) return;
  std::vector<PixelPoint> px;
  px.reserve(points.size());
  for (const Point& p : points) {
    requireFinite(p.x, "polygon x");
    requireFinite(p.y, "polygon y");
    px.push_back(toPixel(p));
  }
  px = simplifyPolyline(px, options_.simplify_px);
  elements_.push_back("<polygon" + pointsAttr(px, options_.point_decimals) + styleAttrs(style) +
                      " stroke-linejoin=\"round\"/>");
}

void SvgPlot::circle(Point centre, double radius_px, const Style& style) {
  marker(centre, MarkerShape::circle, radius_px, style);
}

void SvgPlot::marker(Point p, MarkerShape shape, double size_px, const Style& style) {
  requireFinite(p.x, "marker x");
  requireFinite(p.y, "marker y");
  requireFinite(size_px, "marker size");
  elements_.push_back(markerElement(toPixel(p), shape, std::fabs(size_px), style));
}

void SvgPlot::text(Point p, std::string_view content, const TextStyle& style) {
  requireFinite(p.x, "text x");
  requireFinite(p.y, "text y");
  elements_.push_back(textElement(toPixel(p), content, style));
}

void SvgPlot::textAt(PixelPoint p, std::string_view content, const TextStyle& style) {
  requireFinite(p.x, "text x");
  requireFinite(p.y, "text y");
  annotations_.push_back(textElement(p, content, style));
}

void SvgPlot::beginGroup(std::string_view css_class) {
  elements_.push_back("<g" + (css_class.empty() ? std::string() : attr("class", css_class)) + ">");
  ++open_groups_;
}

void SvgPlot::endGroup() {
  if (open_groups_ == 0) throw std::logic_error("SvgPlot::endGroup: no group is open");
  elements_.push_back("</g>");
  --open_groups_;
}

void SvgPlot::addLegendEntry(std::string label, Style swatch) {
  legend_.push_back({std::move(label), std::move(swatch), false, MarkerShape::cross});
}

void SvgPlot::addLegendEntry(std::string label, Style swatch, MarkerShape marker) {
  legend_.push_back({std::move(label), std::move(swatch), true, marker});
}

std::string SvgPlot::axesSvg() const {
  std::string out;
  const double plot_w = right_ - left_, plot_h = bottom_ - top_;
  out += "<rect" + attr("x", left_) + attr("y", top_) + attr("width", plot_w) +
         attr("height", plot_h) + " fill=\"white\" stroke=\"none\"/>\n";

  const double x_step = x_ticks_.size() > 1 ? x_ticks_[1] - x_ticks_[0]
                                            : niceTickStep(x_max_ - x_min_, 2);
  const double y_step = y_ticks_.size() > 1 ? y_ticks_[1] - y_ticks_[0]
                                            : niceTickStep(y_max_ - y_min_, 2);
  out += "<g class=\"axes\" stroke=\"#333333\" stroke-width=\"1\">\n";
  for (double t : x_ticks_) {
    const double px = toPixelX(t);
    if (options_.grid) {
      out += "<line" + attr("x1", px) + attr("y1", top_) + attr("x2", px) + attr("y2", bottom_) +
             " stroke=\"#e6e6e6\"/>\n";
    }
    out += "<line" + attr("x1", px) + attr("y1", bottom_) + attr("x2", px) +
           attr("y2", bottom_ + 5) + "/>\n";
  }
  for (double t : y_ticks_) {
    const double py = toPixelY(t);
    if (options_.grid) {
      out += "<line" + attr("x1", left_) + attr("y1", py) + attr("x2", right_) + attr("y2", py) +
             " stroke=\"#e6e6e6\"/>\n";
    }
    out += "<line" + attr("x1", left_ - 5) + attr("y1", py) + attr("x2", left_) + attr("y2", py) +
           "/>\n";
  }
  out += "</g>\n<g class=\"tick-labels\">\n";
  TextStyle xs{kAxisFontPx, "#333333", TextAnchor::middle, 0.0, 0.0, "tick-label"};
  for (double t : x_ticks_) {
    out += textElement({toPixelX(t), bottom_ + 8 + kAxisFontPx}, formatTick(t, x_step), xs) +
           "\n";
  }
  TextStyle ys{kAxisFontPx, "#333333", TextAnchor::end, 0.0, 0.0, "tick-label"};
  for (double t : y_ticks_) {
    out += textElement({left_ - 8, toPixelY(t) + kAxisFontPx * 0.35}, formatTick(t, y_step), ys) +
           "\n";
  }
  out += "</g>\n";

  TextStyle label{kAxisFontPx + 1, "black", TextAnchor::middle, 0.0, 0.0, "axis-label"};
  if (!options_.x_label.empty()) {
    out += textElement({(left_ + right_) / 2, bottom_ + 8 + 2.4 * kAxisFontPx + 4},
                       options_.x_label, label) +
           "\n";
  }
  std::string y_label = options_.y_label;
  const double ex = effectiveExaggeration();
  if (options_.note_exaggeration && std::fabs(ex - 1.0) > 0.01) {
    // Say so when the picture is not true to shape.
    y_label += (y_label.empty() ? "" : ", ") + std::string("vertical scale x") +
               fixed(ex, ex < 10 ? 1 : 0);
  }
  if (!y_label.empty()) {
    // The label reads upwards, its glyphs reaching ~0.8 em left of lx and ~0.25 em right of
    // it: keep that clear of the widest tick label (right-aligned at left_ - 8, 0.6 em per
    // character as the legend estimates), never further right than the usual 46 px.
    double widest = 0.0;
    for (double t : y_ticks_)
      widest = std::max(widest, 0.6 * kAxisFontPx * static_cast<double>(formatTick(t, y_step).size()));
    const double label_px = kAxisFontPx + 1;
    const double clear = left_ - 8.0 - widest - 0.25 * label_px - 4.0;
    if (clear >= 0.8 * label_px + 2.0) {
      const double lx = std::min(left_ - 46.0, clear), ly = (top_ + bottom_) / 2;
      out += textElement({lx, ly}, y_label, label,
                         attr("transform", "rotate(-90 " + num(lx) + " " + num(ly) + ")")) +
             "\n";
    } else {
      // The margin is too narrow for the tick labels and an upright label beside them: the
      // label goes horizontally above the axis, starting over the tick labels.
      TextStyle above = label;
      above.anchor = TextAnchor::start;
      out += textElement({std::max(2.0, left_ - 8.0 - widest), top_ - 10.0}, y_label, above) + "\n";
    }
  }
  out += "<rect" + attr("x", left_) + attr("y", top_) + attr("width", plot_w) +
         attr("height", plot_h) + " fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
  if (!options_.title.empty()) {
    TextStyle ts{kTitleFontPx, "black", TextAnchor::middle, 0.0, 0.0, "title"};
    out += textElement({(left_ + right_) / 2, std::max(kTitleFontPx, top_ - 14)}, options_.title,
                       ts) +
           "\n";
  }
  return out;
}

namespace {
constexpr double kLegendRow = 18.0, kLegendSwatch = 28.0, kLegendPad = 8.0, kLegendGap = 22.0;
/// Rough label width: 0.6 em per character is generous for sans-serif digits and lower case.
double labelWidth(const std::string& label) {
  return 0.6 * kLegendFontPx * static_cast<double>(label.size());
}
}  // namespace

std::pair<std::vector<PixelPoint>, double> SvgPlot::legendBelowLayout() const {
  std::vector<PixelPoint> slots;
  const double y0 = base_height_;
  double x = left_, row = 0;
  for (const auto& e : legend_) {
    const double w = kLegendSwatch + kLegendPad + labelWidth(e.label);
    if (x > left_ && x + w > right_) {  // wrap, unless the row is empty
      x = left_;
      row += 1;
    }
    slots.push_back({x, y0 + row * kLegendRow});
    x += w + kLegendGap;
  }
  const double strip = legend_.empty() ? 0.0 : (row + 1) * kLegendRow + kLegendPad;
  return {slots, strip};
}

std::string SvgPlot::legendSvg() const {
  if (legend_.empty()) return {};
  std::vector<PixelPoint> slots;  // top-left of each entry's row
  std::string out = "<g class=\"legend\">\n";
  if (options_.legend == LegendPlacement::below) {
    slots = legendBelowLayout().first;
  } else {
    double longest = 0;
    for (const auto& e : legend_) longest = std::max(longest, labelWidth(e.label));
    const double box_w = kLegendPad * 3 + kLegendSwatch + longest;
    const double box_h = kLegendPad * 2 + kLegendRow * static_cast<double>(legend_.size());
    const double bx = right_ - box_w - 10, by = top_ + 10;
    out += "<rect" + attr("x", bx) + attr("y", by) + attr("width", box_w) +
           attr("height", box_h) +
           " fill=\"white\" fill-opacity=\"0.85\" stroke=\"#999999\" stroke-width=\"1\"/>\n";
    for (std::size_t i = 0; i < legend_.size(); ++i) {
      slots.push_back({bx + kLegendPad, by + kLegendPad + kLegendRow * static_cast<double>(i)});
    }
  }
  for (std::size_t i = 0; i < legend_.size(); ++i) {
    const auto& e = legend_[i];
    const double cy = slots[i].y + 0.5 * kLegendRow;
    const double sx0 = slots[i].x, sx1 = sx0 + kLegendSwatch;
    Style sw = e.swatch;
    sw.css_class = "legend-swatch";
    if (e.has_marker) {
      out += markerElement({(sx0 + sx1) / 2, cy}, e.marker, 5.0, sw) + "\n";
    } else {
      out += "<line" + attr("x1", sx0) + attr("y1", cy) + attr("x2", sx1) + attr("y2", cy) +
             styleAttrs(sw) + "/>\n";
    }
    TextStyle ts{kLegendFontPx, "black", TextAnchor::start, 0.0, 0.0, "legend-label"};
    out += textElement({sx1 + kLegendPad, cy + kLegendFontPx * 0.35}, e.label, ts) + "\n";
  }
  out += "</g>\n";
  return out;
}

std::string SvgPlot::str() const {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  const double h = height();
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"" + attr("width", width_) +
         attr("height", h) + attr("viewBox", "0 0 " + num(width_) + " " + num(h)) +
         " font-family=\"Helvetica, Arial, sans-serif\">\n";
  out += "<defs><clipPath" + attr("id", kClipId) + "><rect" + attr("x", left_) +
         attr("y", top_) + attr("width", right_ - left_) + attr("height", bottom_ - top_) +
         "/></clipPath></defs>\n";
  out += "<rect x=\"0\" y=\"0\"" + attr("width", width_) + attr("height", h) +
         " fill=\"#fafafa\" stroke=\"none\"/>\n";
  out += axesSvg();
  out += "<g class=\"data\"" + attr("clip-path", "url(#" + std::string(kClipId) + ")") + ">\n";
  for (const auto& e : elements_) {
    out += e;
    out += '\n';
  }
  for (int g = 0; g < open_groups_; ++g) out += "</g>\n";
  out += "</g>\n";
  for (const auto& a : annotations_) {
    out += a;
    out += '\n';
  }
  out += legendSvg();
  out += "</svg>\n";
  return out;
}

void SvgPlot::write(const std::string& path) const {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    throw std::runtime_error("cannot open '" + path + "' for writing: " + std::strerror(errno));
  }
  const std::string s = str();
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  f.close();
  if (!f) {
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  }
}

// ---------------------------------------------------------------------------------------------
// Stacked panels

namespace {

// A panel's document without its XML declaration, as a nested <svg> at vertical offset y,
// with its clip-path id made unique by `suffix` (ids are document-wide).
std::string nestedPanel(const SvgPlot& plot, double y, const std::string& suffix) {
  std::string s = plot.str();
  if (s.rfind("<?xml", 0) == 0) s.erase(0, s.find('\n') + 1);
  const std::string marker = "<clipPath id=\"";
  const auto at = s.find(marker);
  if (at != std::string::npos) {
    const auto b = at + marker.size();
    const std::string id = s.substr(b, s.find('"', b) - b);
    for (const std::string& from : {"\"" + id + "\"", "#" + id + ")"}) {
      const std::string to = from.front() == '"' ? "\"" + id + suffix + "\"" : "#" + id + suffix + ")";
      for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
    }
  }
  const auto svg = s.find("<svg");
  if (svg != std::string::npos) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " x=\"0\" y=\"%.2f\"", y);
    s.insert(svg + 4, buf);
  }
  return s;
}

}  // namespace

std::string stackPlots(const std::vector<std::pair<const SvgPlot*, std::string>>& panels) {
  double w = 0.0, h = 0.0;
  for (const auto& p : panels) {
    w = std::max(w, p.first->width());
    h += p.first->height();
  }
  char head[256];
  std::snprintf(head, sizeof head,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%.2f\" "
                "height=\"%.2f\" viewBox=\"0 0 %.2f %.2f\">\n",
                w, h, w, h);
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += head;
  double y = 0.0;
  for (const auto& [plot, name] : panels) {
    out += nestedPanel(*plot, y, "-" + name);
    y += plot->height();
  }
  out += "</svg>\n";
  return out;
}

}  // namespace slipstep::plot
