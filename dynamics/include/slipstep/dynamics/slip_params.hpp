#pragma once
/// \file
/// Parameters of the active SLIP (spring-loaded inverted pendulum with a series actuator),
/// Piovan and Byl, section III.A. SI units throughout.

#include <limits>
#include <optional>
#include <string_view>

namespace slipstep::dynamics {

/// A closed interval [min, max]; either end may be infinite (absent bound).
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();

  [[nodiscard]] bool contains(double v) const { return v >= min && v <= max; }
  [[nodiscard]] bool isBounded() const {
    return min > -std::numeric_limits<double>::infinity() ||
           max < std::numeric_limits<double>::infinity();
  }
};

/// The raw, unvalidated description of a SLIP; turn it into SlipParams to use it.
struct SlipSpec {
  double g = 9.81;         ///< gravitational acceleration [m/s^2], pointing -y
  double mass = 80.0;      ///< body mass [kg] (the stance maps depend only on k/m)
  double k_over_m = 100.0; ///< spring stiffness over mass [1/s^2]
  double l_k0 = 0.5;       ///< spring rest length [m]
  double l_act0 = 0.5;     ///< actuator rest length [m]; leg rest length l0 = l_k0 + l_act0
  Bounds actuator;         ///< bounds on the eq (3) actuator displacement over a stance [m]
  Bounds l_to;             ///< bounds on the leg length at take-off [m] (paper eq 11 limit)
  Bounds alpha_td;         ///< touch-down angles the planner may choose [rad]
  Bounds t_stance;         ///< stance durations a jump may take [s]
};

/// The four bounds of a SLIP. A C++ SlipSpec leaves every bound open; documents (the `slip`
/// object of the JSON contract) give an absent bound its physical default instead, and an
/// explicit `null` leaves it open.
enum class SlipBound { actuator, l_to, alpha_td, t_stance };

/// Every bound, in the contract's order.
inline constexpr SlipBound kSlipBounds[] = {SlipBound::actuator, SlipBound::l_to, SlipBound::alpha_td,
                                            SlipBound::t_stance};

/// The field name of a bound (`actuator`, `l_to`, `alpha_td`, `t_stance`).
[[nodiscard]] std::string_view toString(SlipBound b);
/// The bound named `s`, if any.
[[nodiscard]] std::optional<SlipBound> slipBoundFromString(std::string_view s);

/// The bound `b` of `spec` (mutable, so readers can fill it in).
[[nodiscard]] Bounds& boundOf(SlipSpec& spec, SlipBound b);
[[nodiscard]] const Bounds& boundOf(const SlipSpec& spec, SlipBound b);

/// The physical default of bound `b` for a SLIP whose scalars (g, k/m, l_k0, l_act0) are
/// those of `spec` (its bounds are not read). The reasons (docs/INTERFACE.md, "Bounds and
/// their defaults"):
/// - alpha_td in [45, 85] deg: below 45 deg the leg force needs a friction coefficient above
///   cot(45 deg) = 1; above 85 deg the stance sweeps less than 10 deg, its duration collapses
///   towards zero and the enforced-symmetry closed form becomes ill-conditioned (at pi/2 the
///   actuator range diverges).
/// - actuator in [-l_act0, +l_act0]: a series actuator can neither retract through its own
///   length nor extend beyond twice it (one telescoping stage). This is the geometric limit,
///   not a design's: Piovan and Byl's section V assumes a stroke of 20 % of l0, under which
///   their Fig 6 start (apex 1.4 m, 3 m/s, k/m = 100) has no feasible jump at all (the least
///   stroke any touch-down angle needs there is 0.34 m).
/// - l_to in [l0 - l_act0, l0 + l_act0] = [l_k0, l0 + l_act0]: the spring leaves unloaded, so
///   the take-off length is l0 plus the actuator displacement then, inside that stroke.
///   (Both widened by 1e-9 l0 of rounding slack, so that a passive leg, l_act0 = 0, keeps its
///   exactly passive jumps.)
/// - t_stance in [0.25, 2] x pi / sqrt(k/m): from a quarter to twice the spring's passive half
///   period; shorter stances need impulsive actuation, longer ones hold the body on the
///   spring by the actuator alone.
[[nodiscard]] Bounds physicalDefault(SlipBound b, const SlipSpec& spec);

/// The spec with every bound at its physical default.
[[nodiscard]] SlipSpec withPhysicalDefaults(SlipSpec spec);

/// Validated SLIP parameters. Construction checks every field and throws
/// std::invalid_argument naming the field (`slip.k_over_m`) and the rule it breaks;
/// once built, a SlipParams is always usable and immutable.
class SlipParams {
 public:
  explicit SlipParams(const SlipSpec& spec);
  SlipParams() : SlipParams(SlipSpec{}) {}

  [[nodiscard]] double g() const { return spec_.g; }
  [[nodiscard]] double mass() const { return spec_.mass; }
  [[nodiscard]] double kOverM() const { return spec_.k_over_m; }
  [[nodiscard]] double lK0() const { return spec_.l_k0; }
  [[nodiscard]] double lAct0() const { return spec_.l_act0; }
  /// Leg rest length l0 = l_k0 + l_act0 [m]; touch-down happens at this length.
  [[nodiscard]] double l0() const { return spec_.l_k0 + spec_.l_act0; }
  [[nodiscard]] const Bounds& actuatorBounds() const { return spec_.actuator; }
  [[nodiscard]] const Bounds& lToBounds() const { return spec_.l_to; }
  [[nodiscard]] const Bounds& alphaTdBounds() const { return spec_.alpha_td; }
  [[nodiscard]] const Bounds& stanceTimeBounds() const { return spec_.t_stance; }
  [[nodiscard]] const SlipSpec& spec() const { return spec_; }

 private:
  SlipSpec spec_;
};

}  // namespace slipstep::dynamics
