#pragma once
/// \file
/// A point in the sagittal plane (m, frame W: x forward, y up). One type for the terrain
/// profiles and the SVG canvas, so a terrain's points are drawn as they are.

namespace slipstep::common {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

}  // namespace slipstep::common
