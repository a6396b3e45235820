#pragma once
/// \file
/// Parameters of the active SLIP (spring-loaded inverted pendulum with a series actuator),
/// Piovan and Byl, section III.A. SI units throughout.

#include <limits>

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
};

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
  [[nodiscard]] const SlipSpec& spec() const { return spec_; }

 private:
  SlipSpec spec_;
};

}  // namespace slipstep::dynamics
