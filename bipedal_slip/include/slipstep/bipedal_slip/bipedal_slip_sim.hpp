#pragma once
/// \file
/// Hybrid simulation of the bipedal SLIP of Garofalo-Ott eq (1) (and of the energy-controlled
/// eq (17)): two massless legs, single and double support, events located on the dense output
/// of a Dormand-Prince 5(4) integrator (Boost.Odeint) by TOMS 748 bracketing.
///
/// Hybrid rules (flat ground y = 0; world frame, x forward, y up; SI units):
/// - touch-down: in single support, when the CoM descends through y_G = l0 sin(alpha) the swing
///   leg lands ahead of the CoM at x_F = x_G + sqrt(l0^2 - y_G^2) (= x_G + l0 cos(alpha) at the
///   located event; the square root keeps the new leg exactly at rest length, so no elastic
///   energy jump), y_F = 0.
/// - take-off: a leg in contact leaves the ground when its length grows back through l0.
/// - VLO (vertical leg orientation): in single support, x_G crosses x_F of the stance foot
///   moving forward.
/// - optional touch-down loss (a stand-in for the robot's impact, eq 6): at each touch-down the
///   CoM velocity component along the new leg, v_n = (v . u) u with u = (x_G - x_F)/|x_G - x_F|,
///   is scaled by (1 - touchdown_loss); the tangential part is kept. The energy removed is
///   m/2 |v_n|^2 (1 - (1 - touchdown_loss)^2).
/// - failures are statuses: fell (y_G <= 0), flight (both legs off the ground: running, not
///   walking), backwards (v_x reverses through 0), time or step limit.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/common/stop_token.hpp>

namespace slipstep::bipedal_slip {

/// Throws std::invalid_argument "field: rule" unless mass, l0, k, gravity > 0, the angle of
/// attack is in (0, pi/2) and the energy is finite and positive.
void validateBipedalSlipParams(const BipedalSlipParams& p);

/// Which legs are on the ground.
enum class SlipSupport { flight, left, right, double_support };

/// Leg index: 0 = left, 1 = right.
inline constexpr int kSlipLeft = 0;
inline constexpr int kSlipRight = 1;

/// A full hybrid state: CoM position/velocity [m, m/s], both feet [m] (a foot's position is
/// meaningful only while in contact) and the contact flags.
struct BipedalSlipState {
  double t = 0.0;  ///< s
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, 2> foot{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<bool, 2> contact{true, false};
};

[[nodiscard]] SlipSupport slipSupport(const BipedalSlipState& s);

/// Energy of a hybrid state (legs in contact contribute their elastic energy).
[[nodiscard]] double bipedalSlipEnergy(const BipedalSlipParams& p, const BipedalSlipState& s);

enum class SlipSimStatus {
  vlo_reached,   ///< stopped at the requested number of VLO crossings
  time_limit,    ///< reached t_max (a normal end for a fixed-duration run)
  step_limit,    ///< reached max_touchdowns
  fell,          ///< CoM height reached 0
  flight,        ///< both legs off the ground (a running gait, not walking)
  backwards,     ///< forward velocity reversed (or not positive at the start)
  cancelled,     ///< SlipSimOptions::stop was set (the run so far is kept)
};
[[nodiscard]] std::string_view toString(SlipSimStatus s);

enum class SlipEventKind { touchdown, takeoff, vlo };

/// One located event. For a touch-down `before` is the state just before (velocity before the
/// loss) and `after` the state after (new foot in contact, velocity after the loss); for the
/// other kinds both are the same state, with `after` reflecting the new contact set.
struct SlipEvent {
  SlipEventKind kind = SlipEventKind::vlo;
  int leg = kSlipLeft;  ///< the leg that touched down / took off / is vertical
  BipedalSlipState before, after;
  double energy_before = 0.0, energy_after = 0.0;  ///< J
};

/// A sample of the trajectory at the record_dt grid.
struct SlipSample {
  double t = 0.0;
  Eigen::Vector2d x = Eigen::Vector2d::Zero(), v = Eigen::Vector2d::Zero();
  double energy = 0.0;                      ///< J
  Eigen::Vector2d f_left = Eigen::Vector2d::Zero(), f_right = Eigen::Vector2d::Zero();  ///< N, zero when off the ground
  SlipSupport support = SlipSupport::flight;
};

/// A VLO crossing in section coordinates: height above the stance foot, velocity angle.
struct SlipVloCrossing {
  double t = 0.0;
  double height = 0.0;          ///< m, y_G - y_F
  double velocity_angle = 0.0;  ///< rad, atan2(v_y, v_x)
  double energy = 0.0;          ///< J
  int leg = kSlipLeft;
  BipedalSlipState state;
};

struct SlipSimOptions {
  double k_E = 0.0;                           ///< 1/s, energy-control gain of eq (15)-(17); 0 = plain eq (1)
  std::optional<double> energy_desired;       ///< J, E_d; default: params.energy
  double touchdown_loss = 0.0;                ///< in [0, 1]: fraction of the leg-axial velocity removed at touch-down
  double t_max = 10.0;                        ///< s
  int max_touchdowns = 1000000;               ///< stop (step_limit) at the touch-down after this many
  int stop_after_vlo = 0;                     ///< stop at the n-th VLO crossing after the start; 0 = never
  double record_dt = 0.0;                     ///< s, sample spacing; 0 = no samples
  double abs_tol = 1e-12, rel_tol = 1e-12;    ///< integrator tolerances
  double event_time_tol = 1e-13;              ///< s, width of the final event bracket
  double initial_dt = 1e-4;                   ///< s
  bool record_events = true;
  common::StopToken stop;  ///< polled once per integrator step
};

struct SlipSimulation {
  SlipSimStatus status = SlipSimStatus::time_limit;
  std::string reason;
  BipedalSlipState final_state;
  std::vector<SlipSample> samples;
  std::vector<SlipEvent> events;
  std::vector<SlipVloCrossing> vlo;
  int touchdowns = 0, takeoffs = 0;
  std::size_t integrator_steps = 0;
};

/// Simulates from `initial` (its t is the start time). Throws std::invalid_argument on bad
/// parameters or options (k_E < 0, touchdown_loss outside [0,1], t_max <= 0, record_dt < 0,
/// a contact leg longer than l0 or with its foot above the ground); all outcomes of the
/// motion itself are statuses.
[[nodiscard]] SlipSimulation simulateBipedalSlip(const BipedalSlipParams& p, const BipedalSlipState& initial,
                                                 const SlipSimOptions& opt = {});

}  // namespace slipstep::bipedal_slip
