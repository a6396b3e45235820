#pragma once
/// \file
/// Numerical SLIP: Boost.Odeint dense-output Dormand-Prince 5(4) with event location on the
/// dense output (touch-down, take-off, apex). The oracle for the closed form and the
/// baseline for its speed. Integrates the Cartesian equations of the point mass on a
/// spring-plus-actuator leg, independent of the closed form: the actuator displacement is
/// whatever `ActuatorLaw` returns for the measured state.

#include <cstddef>
#include <functional>
#include <string>

#include <slipstep/dynamics/slip_params.hpp>
#include <slipstep/dynamics/states.hpp>

namespace slipstep::dynamics {

/// Measured stance state handed to an actuator law.
struct StanceSample {
  double t = 0.0;  ///< time since touch-down [s]
  double alpha = 0.0, l = 0.0, ldot = 0.0, alphadot = 0.0;
  double x = 0.0, y = 0.0, vx = 0.0, vy = 0.0;  ///< world frame
};

/// Actuator displacement Dl_act [m] as a function of the measured state.
using ActuatorLaw = std::function<double(const StanceSample&)>;

/// When the stance ends.
struct StanceEnd {
  enum class Kind {
    angle,       ///< leg angle reaches `value` (active SLIP, given alpha_to)
    leg_length,  ///< leg length grows back to `value` (passive SLIP: value = l0)
  };
  Kind kind = Kind::leg_length;
  double value = 0.0;
};

/// Phase of a jump, for observers.
enum class JumpPhase { descent, stance, ascent };

/// Called at every accepted integrator step (and at each event) with the phase, the time
/// since the phase began [s] and the body state. For validators that sample a trajectory.
using JumpObserver = std::function<void(JumpPhase, double, const FlightState&)>;

struct IntegratorOptions {
  double abs_tol = 1e-12;
  double rel_tol = 1e-12;
  double event_time_tol = 1e-13;  ///< width of the final event bracket [s]
  double max_stance_time = 10.0;  ///< give up after this long in stance [s]
  double initial_dt = 1e-4;       ///< first step [s]
  JumpObserver observer;          ///< optional
};

enum class IntegrationStatus {
  ok,
  apex_too_low,  ///< the apex is below the touch-down height
  no_takeoff,    ///< stance did not end within max_stance_time
  fell,          ///< leg length reached zero or the body went below the foothold
  no_apex,       ///< the body left the ground moving down
};

struct NumericalJump {
  IntegrationStatus status = IntegrationStatus::ok;
  std::string reason;
  FlightState touchdown, takeoff;
  Foothold foothold;
  double t_descent = 0.0, t_stance = 0.0, t_ascent = 0.0;
  double alpha_to = 0.0, l_to = 0.0;
  ApexState next_apex;
  std::size_t steps = 0;  ///< accepted integrator steps over the whole jump
};

/// One full apex-to-apex jump by numerical integration of flight and stance.
[[nodiscard]] NumericalJump integrateJump(const SlipParams& p, const ApexState& apex,
                                          double alpha_td, double h, const ActuatorLaw& law,
                                          const StanceEnd& end,
                                          const IntegratorOptions& opt = {});

/// Passive SLIP (no actuator): take-off when the spring is back at rest length.
[[nodiscard]] NumericalJump integratePassiveJump(const SlipParams& p, const ApexState& apex,
                                                 double alpha_td, double h,
                                                 const IntegratorOptions& opt = {});

}  // namespace slipstep::dynamics
