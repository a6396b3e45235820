#pragma once
/// \file
/// Text inside XML (the SVG drawings, the MJCF of a model): & < > " ' replaced by their entities.

#include <string>
#include <string_view>

namespace slipstep::common {

/// Replace & < > " ' by their XML entities.
[[nodiscard]] inline std::string escapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace slipstep::common
