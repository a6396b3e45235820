#include <slipstep/dynamics/slip_params.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>

namespace slipstep::dynamics {
namespace {

// The rules are checked on every SlipParams built (each jump the service answers builds one):
// the message is made only when a rule fails.
void require(bool ok, std::string_view field, std::string_view rule, std::string_view suffix = {}) {
  if (!ok)
    throw std::invalid_argument("slip." + std::string(field) + std::string(suffix) + ": " + std::string(rule));
}

void requirePositive(double v, std::string_view field) {
  require(std::isfinite(v), field, "must be a finite number");
  require(v > 0.0, field, "must be > 0");
}

void requireBounds(const Bounds& b, std::string_view field) {
  require(!std::isnan(b.min) && !std::isnan(b.max), field, "bounds must be numbers");
  require(b.min != std::numeric_limits<double>::infinity(), field, "must not be +inf", ".min");
  require(b.max != -std::numeric_limits<double>::infinity(), field, "must not be -inf", ".max");
  require(b.min <= b.max, field, "min must be <= max");
}

}  // namespace

SlipParams::SlipParams(const SlipSpec& spec) : spec_(spec) {
  // Physical ranges (docs/INTERFACE.md): wider than any robot or planet, narrow enough that
  // no product in the maps over- or underflows.
  requirePositive(spec.g, "g");
  require(spec.g >= 0.1 && spec.g <= 100.0, "g", "must be in [0.1, 100] m/s^2");
  requirePositive(spec.mass, "mass");
  require(spec.mass <= 1e6, "mass", "must be in (0, 1e6] kg");
  requirePositive(spec.k_over_m, "k_over_m");
  require(spec.k_over_m >= 0.1 && spec.k_over_m <= 1e6, "k_over_m", "must be in [0.1, 1e6] 1/s^2");
  requirePositive(spec.l_k0, "l_k0");
  require(spec.l_k0 >= 0.01 && spec.l_k0 <= 100.0, "l_k0", "must be in [0.01, 100] m");
  require(std::isfinite(spec.l_act0), "l_act0", "must be a finite number");
  require(spec.l_act0 >= 0.0 && spec.l_act0 <= 100.0, "l_act0", "must be in [0, 100] m");
  requireBounds(spec.actuator, "actuator");
  requireBounds(spec.l_to, "l_to");
  require(spec.l_to.max > 0.0, "l_to.max", "must be > 0 (a leg length)");
  requireBounds(spec.alpha_td, "alpha_td");
  requireBounds(spec.t_stance, "t_stance");
  require(spec.t_stance.max > 0.0, "t_stance.max", "must be > 0 s");
  require(spec.alpha_td.max > 0.0 && spec.alpha_td.min < std::numbers::pi / 2, "alpha_td",
          "must overlap (0, pi/2) rad: touch-down happens before mid-stance");
}

std::string_view toString(SlipBound b) {
  switch (b) {
    case SlipBound::actuator: return "actuator";
    case SlipBound::l_to: return "l_to";
    case SlipBound::alpha_td: return "alpha_td";
    case SlipBound::t_stance: return "t_stance";
  }
  return "unknown";
}

std::optional<SlipBound> slipBoundFromString(std::string_view s) {
  for (SlipBound b : kSlipBounds)
    if (toString(b) == s) return b;
  return std::nullopt;
}

Bounds& boundOf(SlipSpec& spec, SlipBound b) {
  switch (b) {
    case SlipBound::actuator: return spec.actuator;
    case SlipBound::l_to: return spec.l_to;
    case SlipBound::alpha_td: return spec.alpha_td;
    case SlipBound::t_stance: return spec.t_stance;
  }
  return spec.actuator;
}

const Bounds& boundOf(const SlipSpec& spec, SlipBound b) { return boundOf(const_cast<SlipSpec&>(spec), b); }

Bounds physicalDefault(SlipBound b, const SlipSpec& spec) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double l0 = spec.l_k0 + spec.l_act0;
  // Rounding slack: a passive leg (l_act0 = 0) takes off at l0 to the last bit, not exactly.
  const double slack = 1e-9 * l0;
  switch (b) {
    case SlipBound::actuator: return {-spec.l_act0 - slack, spec.l_act0 + slack};
    case SlipBound::l_to: return {l0 - spec.l_act0 - slack, l0 + spec.l_act0 + slack};
    case SlipBound::alpha_td: return {45.0 * kDeg, 85.0 * kDeg};
    case SlipBound::t_stance: {
      const double half_period = std::numbers::pi / std::sqrt(spec.k_over_m);
      return {0.25 * half_period, 2.0 * half_period};
    }
  }
  return {};
}

SlipSpec withPhysicalDefaults(SlipSpec spec) {
  for (SlipBound b : kSlipBounds) boundOf(spec, b) = physicalDefault(b, spec);
  return spec;
}

}  // namespace slipstep::dynamics
