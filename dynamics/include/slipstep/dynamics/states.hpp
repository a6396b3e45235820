#pragma once
/// \file
/// Small value types for SLIP states. World frame: x forward, y up [m], velocities [m/s].

namespace slipstep::dynamics {

/// Apex of a flight: the highest point, where the vertical velocity is zero.
struct ApexState {
  double x = 0.0;   ///< horizontal position [m]
  double y = 0.0;   ///< height of the body [m]
  double vx = 0.0;  ///< forward speed [m/s]
};

/// Full planar point-mass state (used at touch-down and take-off).
struct FlightState {
  double x = 0.0, y = 0.0;    ///< body position [m]
  double vx = 0.0, vy = 0.0;  ///< body velocity [m/s]
};

/// A point on the ground where the foot is placed.
struct Foothold {
  double x = 0.0;  ///< [m]
  double y = 0.0;  ///< ground height there [m]
};

/// A closed interval of values, e.g. the actuator displacement over a stance.
struct Range {
  double min = 0.0;
  double max = 0.0;
};

}  // namespace slipstep::dynamics
