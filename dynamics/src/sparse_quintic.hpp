#pragma once
// Internal: real roots of f(r) = a r^5 + b r + c on an interval of r > 0.
// f'(r) = 5 a r^4 + b has at most one positive zero, so f has at most two roots on r > 0,
// one on each side of that zero; each is found by bracketed, safeguarded Newton iteration.
// This is what makes the actuator-range and forward-speed checks exact rather than sampled.

namespace slipstep::dynamics::detail {

/// Writes the roots in [lo, hi] (0 < lo <= hi) to out, ascending; returns how many (0-2).
int sparseQuinticRoots(double a, double b, double c, double lo, double hi, double out[2]);

}  // namespace slipstep::dynamics::detail
