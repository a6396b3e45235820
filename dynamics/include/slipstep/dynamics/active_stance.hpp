#pragma once
/// \file
/// Closed-form stance of the active SLIP with the enforced angular law
/// alphadot = A sin(alpha) + c1 (Piovan and Byl, eqs 4-8).
///
/// Why a class: the coefficients (A, c1, c2, c4^2) are fixed at touch-down and every
/// quantity along the stance is a cheap function of alpha; the object holds them so that a
/// planner evaluates a stance once and queries it many times. Leg angle alpha is measured
/// clockwise from the negative horizontal axis, seen from the foot:
/// body = foot + l (-cos alpha, sin alpha).
///
/// Derivation notes (checked against integration in tests/dynamics):
/// - l(alpha) = g/(A w) + c2/sqrt(w) with w = alphadot solves eq (2) exactly.
/// - With r = sqrt(w) every quantity that depends on alpha only through sin(alpha)
///   is a short Laurent polynomial in r:
///     k/m * Dl_act = -(3 c2/4) r^3 - (k/m) l0 + c2 (k/m + c4^2/4)/r + (g/A)(k/m + c4^2)/r^2
///     A^2 * vx     = g c1 + g c4^2/r^2 + (A c2/2)(c4^2/r + r^3)
///   so their extrema over a stance are roots of a r^5 + b r + c, found exactly.
/// - Time: with h = (alpha - alpha_td)/2 and z = sin h / (w_td cos h + A cos(alpha_td) sin h),
///   t(alpha) = (2/c4) atanh(c4 z); for imaginary c4 = i b it is (2/b) atan2(b sin h, den);
///   for c4 -> 0 the series 2 z (1 + q/3 + q^2/5 + ...), q = c4^2 z^2. Eq (6) inverted the
///   same way gives alpha(t) without tan/atan singularities.

#include <slipstep/dynamics/states.hpp>
#include <slipstep/dynamics/status.hpp>

namespace slipstep::dynamics {

/// Which form c4 = sqrt(A^2 - c1^2) takes (eq 7).
enum class C4Branch { real, imaginary, near_zero };

/// Polar stance state relative to the foot, at one leg angle.
struct PolarState {
  double alpha = 0.0;     ///< leg angle [rad]
  double l = 0.0;         ///< leg length [m]
  double ldot = 0.0;      ///< leg length rate [m/s]
  double alphadot = 0.0;  ///< angular rate [rad/s]
};

/// Everything a stance check finds over [alpha_td, alpha_to]. Fields are filled in the
/// order the checks run; on a failed check the later ones stay zero.
struct StanceCheck {
  JumpStatus status = JumpStatus::ok;
  Range alphadot;  ///< range of alphadot over the stance [rad/s]
  Range l;         ///< range of the leg length [m]
  double vx_min = 0.0;  ///< minimum forward speed over the stance [m/s]
  PolarState takeoff;   ///< leg state at alpha_to
  double vx_to = 0.0, vy_to = 0.0;  ///< body velocity at take-off [m/s]
  double t_stance = 0.0;            ///< time from touch-down to alpha_to [s]
  Range actuator;       ///< exact range of the eq (3) displacement [m] (if requested)
  bool actuator_checked = false;
};

class ActiveStance {
 public:
  /// Closed form from the touch-down polar state (eq 4-5 coefficients).
  /// Preconditions (asserted; the apex maps check them first): alpha_td in (0, pi/2),
  /// alphadot_td > 0, l_td > 0. A stance with isDegenerate(A(), alphadot_td) must not be
  /// used (c2 = l sqrt(w) - g/(A sqrt(w)) overflows or swamps the result).
  ActiveStance(double g, double k_over_m, double l0, const PolarState& touchdown);
  /// The same, given sin and cos of touchdown.alpha (saves recomputing them).
  ActiveStance(double g, double k_over_m, double l0, const PolarState& touchdown,
               double sin_td, double cos_td);

  /// Closed form from the coefficients directly (tests, c4 = 0 exactly). l0 is the rest
  /// length used by eq (3); the touch-down state is reconstructed from the coefficients.
  static ActiveStance fromCoefficients(double g, double k_over_m, double l0, double A,
                                       double c1, double c2, double alpha_td);

  /// True when A is so small relative to alphadot_td that g/A swamps the result.
  [[nodiscard]] static bool isDegenerate(double A, double alphadot_td);
  /// A of eq (4) from a touch-down state and cos(alpha_td).
  [[nodiscard]] static double coefficientA(double g, const PolarState& td, double cos_td);

  [[nodiscard]] double A() const { return A_; }
  [[nodiscard]] double c1() const { return c1_; }
  [[nodiscard]] double c2() const { return c2_; }
  /// c4^2 = A^2 - c1^2, which may be negative (imaginary c4).
  [[nodiscard]] double c4Squared() const { return c4sq_; }
  [[nodiscard]] C4Branch branch() const;
  [[nodiscard]] const PolarState& touchdown() const { return td_; }

  /// alphadot = A sin(alpha) + c1 [rad/s] (eq 4).
  [[nodiscard]] double alphadot(double alpha) const;
  /// Leg length l(alpha) [m] (eq 5). Requires alphadot(alpha) > 0.
  [[nodiscard]] double legLength(double alpha) const;
  /// dl/dt at alpha [m/s].
  [[nodiscard]] double legRate(double alpha) const;
  /// d^2 l/dt^2 at alpha [m/s^2].
  [[nodiscard]] double legAccel(double alpha) const;
  /// Actuator displacement of eq (3) that enforces the law at alpha [m].
  [[nodiscard]] double actuator(double alpha) const;
  /// Full polar state at alpha.
  [[nodiscard]] PolarState stateAt(double alpha) const;
  /// Body velocity in the world frame at alpha [m/s] (vx, vy).
  void velocityAt(double alpha, double& vx, double& vy) const;

  /// Time from touch-down until the leg reaches alpha [s] (inverse of eq 6). Requires
  /// alphadot > 0 on [alpha_td, alpha]; returns +inf if alphadot vanishes before alpha.
  [[nodiscard]] double timeTo(double alpha) const;
  /// Leg angle t seconds after touch-down (eq 6, in a form with no singular branch).
  [[nodiscard]] double alphaAt(double t) const;

  /// Exact feasibility over [alpha_td, alpha_to]: alphadot > 0 (eq 8), l > 0, vx > 0 at
  /// every alpha, vy > 0 at take-off, alpha_to in [max(pi/2, alpha_td), pi); and, if
  /// `with_actuator`, the true minimum and maximum of the eq (3) displacement.
  [[nodiscard]] StanceCheck check(double alpha_to, bool with_actuator) const;
  /// check() at alpha_to = pi - alpha_td, with the mirror identities in place of
  /// trigonometry (the symmetric gait's hot path).
  [[nodiscard]] StanceCheck checkSymmetric(bool with_actuator) const;

  /// The alpha interval allowed by eq (8) (where alphadot > 0 around alpha_td), clipped
  /// to (0, pi). Used by tests to cross-check check().
  [[nodiscard]] Range eq8Interval() const;

 private:
  ActiveStance() = default;
  void finishCoefficientsFromTouchDown();  // c4^2 from A, w_td, alpha_td
  // check() given sin/cos of alpha_to and of h = (alpha_to - alpha_td)/2.
  [[nodiscard]] StanceCheck checkAt(double alpha_to, double s_to, double c_to, double sin_h,
                                    double cos_h, bool with_actuator) const;
  // alphadot at the angle with sine s and cosine c, without cancellation (see .cpp).
  [[nodiscard]] double wAt(double s, double c) const;
  // Time to the angle alpha_td + 2h, from sin h and cos h.
  [[nodiscard]] double timeFromHalfAngle(double sin_h, double cos_h) const;

  double g_ = 0.0, k_ = 0.0, l0_ = 0.0;
  PolarState td_;
  double A_ = 0.0, c1_ = 0.0, c2_ = 0.0, c4sq_ = 0.0;
  double sin_td_ = 0.0, cos_td_ = 0.0;
};

}  // namespace slipstep::dynamics
