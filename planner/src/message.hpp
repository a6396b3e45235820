#pragma once
/// \file
/// The planners' status messages (private to planner/src): printf-style formatting of up to four
/// numbers, so a message reads "reached the goal x = 50.00 m in 19 steps".

#include <cstdio>
#include <string>

namespace slipstep::planner::detail {

/// snprintf of `f` with up to four doubles (unused ones are ignored), at most 319 characters.
[[nodiscard]] inline std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[320];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

}  // namespace slipstep::planner::detail
