#include <slipstep/dynamics/slip_params.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace slipstep::dynamics {
namespace {

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument("slip." + field + ": " + rule);
}

void requirePositive(double v, const std::string& field) {
  require(std::isfinite(v), field, "must be a finite number");
  require(v > 0.0, field, "must be > 0");
}

void requireBounds(const Bounds& b, const std::string& field) {
  require(!std::isnan(b.min) && !std::isnan(b.max), field, "bounds must be numbers");
  require(b.min != std::numeric_limits<double>::infinity(), field + ".min", "must not be +inf");
  require(b.max != -std::numeric_limits<double>::infinity(), field + ".max", "must not be -inf");
  require(b.min <= b.max, field, "min must be <= max");
}

}  // namespace

SlipParams::SlipParams(const SlipSpec& spec) : spec_(spec) {
  // Ranges far wider than any robot, narrow enough that no product in the maps overflows
  // (a subnormal k/m would make 1/k infinite).
  requirePositive(spec.g, "g");
  require(spec.g <= 1e3, "g", "must be <= 1000 m/s^2");
  requirePositive(spec.mass, "mass");
  require(spec.mass <= 1e9, "mass", "must be <= 1e9 kg");
  requirePositive(spec.k_over_m, "k_over_m");
  require(spec.k_over_m >= 1e-6 && spec.k_over_m <= 1e9, "k_over_m", "must be in [1e-6, 1e9] 1/s^2");
  requirePositive(spec.l_k0, "l_k0");
  require(spec.l_k0 <= 1e3, "l_k0", "must be <= 1000 m");
  require(std::isfinite(spec.l_act0), "l_act0", "must be a finite number");
  require(spec.l_act0 >= 0.0 && spec.l_act0 <= 1e3, "l_act0", "must be in [0, 1000] m");
  requireBounds(spec.actuator, "actuator");
  requireBounds(spec.l_to, "l_to");
  require(spec.l_to.max > 0.0, "l_to.max", "must be > 0 (a leg length)");
  requireBounds(spec.alpha_td, "alpha_td");
  require(spec.alpha_td.max > 0.0 && spec.alpha_td.min < std::numbers::pi / 2, "alpha_td",
          "must overlap (0, pi/2) rad: touch-down happens before mid-stance");
}

}  // namespace slipstep::dynamics
