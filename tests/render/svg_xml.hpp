#pragma once
// The tests' reading of SVG documents (shared by the render tests): a minimal XML parser that
// checks well-formedness, element and attribute lookups, and the rough text boxes the canvas
// lays its labels out with. Written here, not taken from a library, so the checks depend on
// nothing the drawings use.

#include <algorithm>
#include <cstdio>
#include <cctype>
#include <cstddef>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <slipstep/plot/svg_plot.hpp>

namespace svgtest {

using slipstep::plot::PixelPoint;

// ----------------------------------------------------------------------------------------
// A minimal XML parser: enough of XML 1.0 for checking our own output. It throws
// std::runtime_error on anything malformed: unbalanced or crossed tags, more than one root,
// text outside the root, unquoted or duplicate attributes, a raw '<' or a bad '&' entity.

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;  // values with entities decoded
  std::string text;                          // decoded character data directly inside
  int depth = 0;
};

struct XmlDoc {
  std::vector<Element> elements;  // document order; elements[0] is the root
};

inline bool isNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ':' ||
         c == '.';
}

inline std::string decodeEntities(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<') throw std::runtime_error("raw '<' in character data or attribute");
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const std::size_t semi = s.find(';', i);
    if (semi == std::string::npos) throw std::runtime_error("unterminated entity");
    const std::string ent = s.substr(i + 1, semi - i - 1);
    if (ent == "amp") out += '&';
    else if (ent == "lt") out += '<';
    else if (ent == "gt") out += '>';
    else if (ent == "quot") out += '"';
    else if (ent == "apos") out += '\'';
    else if (ent.size() > 1 && ent[0] == '#' &&
             std::all_of(ent.begin() + 1, ent.end(), [](char c) { return std::isdigit(
                 static_cast<unsigned char>(c)); }))
      out += '?';
    else throw std::runtime_error("unknown entity &" + ent + ";");
    i = semi;
  }
  return out;
}

inline XmlDoc parseXml(const std::string& s) {
  XmlDoc doc;
  std::vector<std::size_t> stack;  // indices into doc.elements
  bool root_closed = false;
  std::size_t i = 0;
  auto skipWs = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  if (s.compare(0, 5, "<?xml") == 0) {
    const std::size_t end = s.find("?>");
    if (end == std::string::npos) throw std::runtime_error("unterminated XML declaration");
    i = end + 2;
  }
  while (i < s.size()) {
    if (s[i] != '<') {
      const std::size_t next = s.find('<', i);
      const std::string chunk = s.substr(i, next == std::string::npos ? std::string::npos
                                                                      : next - i);
      const bool blank = std::all_of(chunk.begin(), chunk.end(), [](char c) {
        return std::isspace(static_cast<unsigned char>(c));
      });
      if (stack.empty() && !blank) throw std::runtime_error("text outside the root element");
      if (chunk.find('>') != std::string::npos && !blank) {
        // '>' is legal in text, but our writer escapes it; treat as a writer bug.
        throw std::runtime_error("unescaped '>' in text");
      }
      if (!stack.empty()) doc.elements[stack.back()].text += decodeEntities(chunk);
      i = next == std::string::npos ? s.size() : next;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t end = s.find("-->", i);
      if (end == std::string::npos) throw std::runtime_error("unterminated comment");
      i = end + 3;
      continue;
    }
    if (s.compare(i, 2, "</") == 0) {
      i += 2;
      const std::size_t start = i;
      while (i < s.size() && isNameChar(s[i])) ++i;
      const std::string name = s.substr(start, i - start);
      skipWs();
      if (i >= s.size() || s[i] != '>') throw std::runtime_error("bad end tag </" + name);
      ++i;
      if (stack.empty()) throw std::runtime_error("end tag </" + name + "> without start");
      if (doc.elements[stack.back()].name != name) {
        throw std::runtime_error("end tag </" + name + "> closes <" +
                                 doc.elements[stack.back()].name + ">");
      }
      stack.pop_back();
      if (stack.empty()) root_closed = true;
      continue;
    }
    // Start tag.
    ++i;
    const std::size_t start = i;
    while (i < s.size() && isNameChar(s[i])) ++i;
    Element e;
    e.name = s.substr(start, i - start);
    if (e.name.empty()) throw std::runtime_error("empty tag name");
    if (stack.empty() && (root_closed || !doc.elements.empty())) {
      throw std::runtime_error("second root element <" + e.name + ">");
    }
    e.depth = static_cast<int>(stack.size());
    bool self_closing = false;
    while (true) {
      const std::size_t before = i;
      skipWs();
      if (i >= s.size()) throw std::runtime_error("unterminated tag <" + e.name);
      if (s[i] == '>') {
        ++i;
        break;
      }
      if (s.compare(i, 2, "/>") == 0) {
        i += 2;
        self_closing = true;
        break;
      }
      if (i == before) throw std::runtime_error("no space before attribute in <" + e.name);
      const std::size_t an = i;
      while (i < s.size() && isNameChar(s[i])) ++i;
      const std::string aname = s.substr(an, i - an);
      if (aname.empty()) throw std::runtime_error("bad attribute in <" + e.name);
      if (i >= s.size() || s[i] != '=') throw std::runtime_error("attribute without '='");
      ++i;
      if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) {
        throw std::runtime_error("unquoted attribute " + aname);
      }
      const char q = s[i++];
      const std::size_t close = s.find(q, i);
      if (close == std::string::npos) throw std::runtime_error("unterminated attribute value");
      if (e.attrs.count(aname)) throw std::runtime_error("duplicate attribute " + aname);
      e.attrs[aname] = decodeEntities(s.substr(i, close - i));
      i = close + 1;
    }
    doc.elements.push_back(e);
    if (!self_closing) {
      stack.push_back(doc.elements.size() - 1);
    } else if (stack.empty()) {
      root_closed = true;
    }
  }
  if (!stack.empty()) throw std::runtime_error("unclosed <" + doc.elements[stack.back()].name + ">");
  if (doc.elements.empty()) throw std::runtime_error("no root element");
  return doc;
}

inline bool hasClass(const Element& e, const std::string& cls) {
  auto it = e.attrs.find("class");
  if (it == e.attrs.end()) return false;
  std::istringstream words(it->second);
  std::string w;
  while (words >> w) {
    if (w == cls) return true;
  }
  return false;
}

inline std::size_t countWhere(const XmlDoc& d, const std::function<bool(const Element&)>& pred) {
  return static_cast<std::size_t>(std::count_if(d.elements.begin(), d.elements.end(), pred));
}

inline std::string attrOr(const Element& e, const std::string& name) {
  auto it = e.attrs.find(name);
  return it == e.attrs.end() ? std::string() : it->second;
}

/// Parse the "points" attribute of a polyline into pixel points.
inline std::vector<PixelPoint> parsePoints(const std::string& s) {
  std::vector<PixelPoint> out;
  std::istringstream in(s);
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    out.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
  }
  return out;
}


/// A rectangle in pixels (x right, y down).
struct Box {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
};

/// True if the boxes share more than a sliver (`slack` px) of area.
inline bool overlaps(const Box& a, const Box& b, double slack = 0.0) {
  return a.x0 + slack < b.x1 && b.x0 + slack < a.x1 && a.y0 + slack < b.y1 && b.y0 + slack < a.y1;
}

inline double numberAttr(const Element& e, const std::string& name) { return std::stod(attrOr(e, name)); }

/// The box a <text> element covers, estimated as generously as the canvas does: 0.6 em per
/// character, 0.8 em above the baseline and 0.25 em below, after the element's
/// "rotate(-90 cx cy)" transform if it has one.
inline Box textBox(const Element& e) {
  const double fs = numberAttr(e, "font-size");
  const double x = numberAttr(e, "x"), y = numberAttr(e, "y");
  const double w = 0.6 * fs * static_cast<double>(e.text.size());
  const std::string anchor = attrOr(e, "text-anchor");
  const double x0 = anchor == "middle" ? x - w / 2 : anchor == "end" ? x - w : x;
  Box b{x0, y - 0.8 * fs, x0 + w, y + 0.25 * fs};
  const std::string tr = attrOr(e, "transform");
  if (!tr.empty()) {
    double angle = 0.0, cx = 0.0, cy = 0.0;
    if (std::sscanf(tr.c_str(), "rotate(%lf %lf %lf)", &angle, &cx, &cy) != 3 || angle != -90.0)
      throw std::runtime_error("textBox: unexpected transform " + tr);
    // rotate(-90) about (cx, cy): (px, py) -> (cx + (py - cy), cy - (px - cx)).
    b = Box{cx + (b.y0 - cy), cy - (b.x1 - cx), cx + (b.y1 - cy), cy - (b.x0 - cx)};
  }
  return b;
}

/// Per element, the index (into doc.elements) of the panel it belongs to: the nested <svg> of
/// a stacked document (stackPlots), or the root for a single plot.
inline std::vector<std::size_t> panelOf(const XmlDoc& d) {
  std::vector<std::size_t> out(d.elements.size(), 0);
  std::size_t current = 0;
  for (std::size_t i = 0; i < d.elements.size(); ++i) {
    const Element& e = d.elements[i];
    if (e.name == "svg" && e.depth == 1) current = i;
    out[i] = e.depth >= 1 ? current : 0;
  }
  return out;
}

/// Pairs of texts of the given classes in the same panel whose boxes overlap, as
/// "'a' / 'b'" descriptions (empty: none).
inline std::vector<std::string> overlappingTexts(const XmlDoc& d, const std::vector<std::string>& classes) {
  const std::vector<std::size_t> panel = panelOf(d);
  std::vector<std::size_t> texts;
  for (std::size_t i = 0; i < d.elements.size(); ++i) {
    if (d.elements[i].name != "text") continue;
    if (std::any_of(classes.begin(), classes.end(), [&](const std::string& c) { return hasClass(d.elements[i], c); }))
      texts.push_back(i);
  }
  std::vector<std::string> out;
  for (std::size_t a = 0; a < texts.size(); ++a)
    for (std::size_t b = a + 1; b < texts.size(); ++b) {
      const Element& ea = d.elements[texts[a]];
      const Element& eb = d.elements[texts[b]];
      if (panel[texts[a]] != panel[texts[b]]) continue;
      if (overlaps(textBox(ea), textBox(eb)))
        out.push_back("'" + ea.text + "' (" + attrOr(ea, "class") + ") / '" + eb.text + "' (" + attrOr(eb, "class") + ")");
    }
  return out;
}

/// The elements inside each <g> of class `cls` (the group's descendants), one list per group.
inline std::vector<std::vector<const Element*>> groupsOf(const XmlDoc& d, const std::string& cls) {
  std::vector<std::vector<const Element*>> out;
  for (std::size_t i = 0; i < d.elements.size(); ++i) {
    if (d.elements[i].name != "g" || !hasClass(d.elements[i], cls)) continue;
    out.emplace_back();
    for (std::size_t k = i + 1; k < d.elements.size() && d.elements[k].depth > d.elements[i].depth; ++k)
      out.back().push_back(&d.elements[k]);
  }
  return out;
}

}  // namespace svgtest
