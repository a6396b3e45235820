#pragma once
/// \file
/// Numbers in messages: `precision` significant digits, the C++ stream's default notation
/// ("0.0125", "1.2e-07"). One spelling for every error and report text.

#include <sstream>
#include <string>

namespace slipstep::common {

[[nodiscard]] inline std::string formatNumber(double v, int precision = 4) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace slipstep::common
