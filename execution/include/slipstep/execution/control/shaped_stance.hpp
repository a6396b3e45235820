#pragma once
/// \file
/// A stance with two knobs: the active-SLIP closed form's path with a leg extension added.
///
/// Why: the closed form (Piovan-Byl eq 4-5) re-solved from the actual touch-down fixes the
/// stance's path l(alpha); its only free choice is where to leave it, alpha_to, and along that
/// one knob the next apex's height and speed rise together (the biped: about 2.5 m of apex height
/// per m/s). A stance that has missed across that curve (slower and higher) cannot be taken back,
/// and over 20 steps the misses walk on. A second knob that moves the apex across the curve is
/// the path's shape: for a point mass on a massless leg whose length is commanded as a function
/// of the leg angle, l = l_cf(alpha) + e b(alpha), the leg force is whatever keeps the path, and
/// only gravity's moment changes the angular momentum about the foot. With p = l^2 alphadot
/// (the angular momentum per unit mass, CoM at foot + l (-cos alpha, sin alpha)),
///   dp/dt = -g l cos(alpha)  =>  d(p^2)/dalpha = -2 g l^3 cos(alpha),
///   p(alpha)^2 = p_td^2 - 2 g \int_{alpha_td}^{alpha} l^3 cos,   t(alpha) = \int l^2 / p,
/// so any path's take-off state is a quadrature (Gauss-Legendre, Boost.Math). With e = 0 it is
/// the closed form's exactly (eq 4-5 satisfy the same equation; the tests check both ways).
/// The extension b(alpha) = s^3, s = (alpha - alpha_td) / (pi - 2 alpha_td) (0 before the
/// touch-down angle), starts with zero length, rate and curvature, so the path is C^2 through
/// the touch-down and e is the leg length added at the symmetric take-off angle.
///
/// Frames and units: W (x forward, y up), SI, alpha of the closed form (from the forward
/// horizontal to the leg, CoM behind-above the foot at alpha > pi/2).

#include <slipstep/dynamics/active_stance.hpp>
#include <slipstep/dynamics/states.hpp>

#include <string>

namespace slipstep::execution {

/// The path l(alpha) = closed form + extension * b(alpha) and its stance.
struct ShapedPath {
  dynamics::ActiveStance stance;  ///< the closed form from the actual touch-down
  double g = 9.81;                ///< m/s^2
  double extension = 0.0;         ///< e (m): leg length added at the symmetric take-off angle
  /// The path's angle range (rad); outside it the path continues as its second-order Taylor
  /// polynomial, so an output evaluated a little past take-off stays smooth.
  double alpha_lo = 0.0, alpha_hi = 0.0;

  /// l (m), dl/dalpha (m/rad) and d^2l/dalpha^2 (m/rad^2) at alpha.
  void eval(double alpha, double& l, double& dl, double& ddl) const;
};

/// The take-off of a shaped path at one angle.
struct ShapedTakeoff {
  std::string fail;  ///< empty: a take-off exists; otherwise why not
  double alpha_to = 0.0;  ///< rad
  double l_to = 0.0;      ///< m
  double t_stance = 0.0;  ///< s, touch-down to alpha_to
  dynamics::FlightState takeoff;  ///< CoM at take-off (W)
  dynamics::ApexState next_apex;  ///< ballistic apex after it
};

/// The take-off of \p path at \p alpha_to from the foothold \p foot: p^2 by quadrature, the
/// stance time by quadrature of l^2 / p (nested), the CoM state and its ballistic apex. Fails
/// when alpha_to is not past the touch-down angle and pi/2, when p^2 reaches zero on the way
/// (its least value is at pi/2 or alpha_to), or l <= 0, or the take-off does not rise.
/// \p with_time false skips the stance time (t_stance NaN).
[[nodiscard]] ShapedTakeoff shapedTakeoffAt(const ShapedPath& path, const dynamics::Foothold& foot, double alpha_to,
                                            bool with_time = true);

/// The two knobs chosen for a goal apex.
struct ShapedChoice {
  bool ok = false;
  double extension = 0.0;  ///< m
  ShapedTakeoff takeoff;
  double cost = 0.0;  ///< squared apex errors in units of the tolerances at the choice
};

/// Bounds of the search.
struct ShapedBounds {
  double extension = 0.03;  ///< |e| at most this (m)
  double l_to_min = 0.0, l_to_max = 0.0;  ///< m, the take-off length's range
  double alpha_to_reach = 0.2;  ///< rad either side of the start angle
};

/// From the closed form's take-off angle \p alpha_to_start (extension 0), chooses (alpha_to, e)
/// within \p bounds minimising ((y - goal.y) / height_tol)^2 + ((vx - goal.vx) / speed_tol)^2 of
/// the next apex: damped Gauss-Newton on the two residuals (forward differences), each step
/// halved until the cost falls and the bounds hold. Two knobs, two targets: the cost reaches
/// zero when the goal is reachable. ok false when even the start is infeasible.
[[nodiscard]] ShapedChoice chooseShapedTakeoff(const dynamics::ActiveStance& stance, double g,
                                               const dynamics::Foothold& foot, double alpha_to_start,
                                               const dynamics::ApexState& goal, double height_tol, double speed_tol,
                                               const ShapedBounds& bounds);

}  // namespace slipstep::execution
