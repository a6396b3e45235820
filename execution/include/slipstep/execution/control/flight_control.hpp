#pragma once
/// \file
/// Flight: cubic profiles of the actuated absolute angles (Tamaddoni eq 28) over the reduced
/// flight dynamics (eqs 29-31), shaped so that the foot reaches the touch-down posture at the
/// touch-down time with zero velocity relative to the ground (eq 33).
///
/// Reduced dynamics used here. In flight the CoM is ballistic and the angular momentum about
/// the CoM, H, is conserved; H is linear in the absolute rates, H = sum_i h_i(theta) thetadot_i,
/// so once the profiled angles (the links in FlightOptions::profiled_links, shank and thigh for
/// the 3-link hopper) are known functions of time, the remaining (free) link angle obeys the
/// first-order ODE thetadot_free = (H - sum_profiled h_i thetadot_i) / h_free. That is the
/// integral of eqs (29)-(31)'s unactuated rows, and needs no garbled eq (2).
///
/// Touch-down target. The plan's leg at touch-down: CoM at distance l_td and angle alpha_td
/// (Piovan's convention) from the foot, the foot on ground height y_ground. The touch-down time
/// T is when the ballistic CoM descends to y_ground + l_td sin(alpha_td). The four end values
/// of the two cubics (angles and rates at T) are found by Newton so that at T
///   CoM - foot = l_td (-cos alpha_td, sin alpha_td)          (posture, 2 equations)
///   d/dt(CoM - foot) = CoM velocity   (foot at rest: eq 33)   (2 equations),
/// with the free angle from the reduced ODE. The foot then lands without impact. With
/// TouchdownTarget::end_rates the last two equations fix the end rates instead (eq 33 off) and
/// the foot lands with a velocity, through the impact (eqs 5-7). With TouchdownTarget::end_angles
/// as well (eq 28 read literally: the previous touch-down's joint angles, not its CoM posture)
/// both ends of each cubic are given and only T is solved, by secant, for the foot to reach the
/// ground.
///
/// Foot lift (FlightOptions::lift). The cubics alone give the foot little height early in the
/// flight (it leaves the ground at rest), and a foot swinging past a riser between its
/// footholds meets it. A bump a 16 u^2 (1 - u)^2, u = s / T, is added to the profiled angles
/// along the direction that raises the foot toward the CoM (at the take-off posture, to first
/// order): it is zero with zero rate at both ends, so the end conditions above still hold
/// exactly (Newton solves them with the bump in place), and the foot is raised at mid-flight
/// by the lift's order (0.87-1.42 of it over 1-20 mm, tests/execution/test_flight.cpp: the
/// mid-flight posture is not the take-off's, and the torso turns against the leg).
/// planFlightClear chooses the lift from the terrain the foot passes over, checking the path.
///
/// A held link (FlightOptions::held_link: the 4-link's massless foot) is kept at a constant
/// absolute angle by its own actuator (the ankle) through the flight, so that a flat sole lands
/// flat: in the reduced model its angle is that constant and its rate zero, and the free link is
/// the one link neither profiled nor held. The controller drives it like a profiled angle.

#include <slipstep/execution/control/output_tracking.hpp>
#include <slipstep/terrain/terrain.hpp>

#include <Eigen/Core>

#include <array>
#include <optional>
#include <vector>

namespace slipstep::execution {

/// Where and how the leg should meet the ground.
struct TouchdownTarget {
  double l_td = 0.0;      ///< CoM-to-foot distance at touch-down (m)
  double alpha_td = 0.0;  ///< leg angle at touch-down, Piovan's convention (rad)
  double y_ground = 0.0;  ///< ground height at the foothold (m)
  /// When set, the profiled links' absolute rates at touch-down (rad/s) in place of eq 33: the
  /// cubics end at these rates (Tamaddoni eq 28 with its pre-impact rates) and the foot meets
  /// the ground with the velocity they give, through an impact. Unset: the foot lands at rest.
  std::optional<Eigen::Vector2d> end_rates{};
  /// With end_rates: the profiled links' absolute angles at touch-down (rad) in place of the
  /// posture l_td, alpha_td (Tamaddoni eq 28 read literally: the joint angles of the previous
  /// touch-down). The touch-down time is then when the foot reaches y_ground, found by secant.
  std::optional<Eigen::Vector2d> end_angles{};
};

struct FlightOptions {
  std::array<int, 2> profiled_links{0, 1};  ///< links whose absolute angles follow cubics
  int foot_point = 0;                       ///< model point that touches down
  int ode_steps = 400;                      ///< RK4 steps of the reduced ODE over the flight
  int max_newton = 30;
  double tolerance = 1e-12;                 ///< Newton residual (m, m/s)
  PdGains gains{2500.0, 100.0};             ///< computed-torque PD on the profiled angles
  double lift = 0.0;                        ///< m, the foot raised toward the CoM at mid-flight (above)
  /// Newton's starting end values (profiled angles at T, then their rates); unset: the
  /// take-off posture held at rest.
  std::optional<Eigen::Vector4d> start{};
  int held_link = -1;       ///< a link held at held_angle (absolute, rad) through the flight; -1: none
  double held_angle = 0.0;
  /// s: past the touch-down time the profiled rates run down from their end values to zero over
  /// this long (the foot, at rest over the ground at T, keeps so horizontally and sinks with the
  /// body's gravity) instead of stopping at once (0: the touch-down posture held at rest, the
  /// foot then falling with the body). A rate step at T makes the computed torque jump (the
  /// 4-link's hip to 62 N m for one step, where MuJoCo's touch-down came a fraction of a step
  /// after T).
  double late_decay = 0.0;
  /// rad: a held flat foot pitched toe-up as it leaves (0: none), by at most this and by no
  /// more than keeps its heel, pitch_heel behind the foot point, above the take-off ground
  /// (the toe rises 1 + front / back times as fast as the foot point); full until u =
  /// pitch_fade[0] of the flight, level again from pitch_fade[1] on (a smoothstep between).
  /// The foot is massless, so the reduced model's prediction does not see the pitch; the
  /// clearance check does. A toe 1 cm before a riser up otherwise meets the riser's face.
  double toe_pitch = 0.0;
  double pitch_heel = 0.0;
  std::array<double, 2> pitch_fade{0.15, 0.4};
};

enum class FlightPlanStatus { ok, no_touchdown, not_converged, singular };

/// The flight of one step, planned at take-off.
struct FlightPlan {
  FlightPlanStatus status = FlightPlanStatus::ok;
  double t0 = 0.0, T = 0.0;  ///< take-off time and flight duration (s)
  TouchdownTarget target;
  std::array<int, 2> profiled_links{0, 1};
  int free_link = 2;
  int held_link = -1;                   ///< FlightOptions::held_link
  double held_angle = 0.0;
  double late_decay = 0.0;              ///< FlightOptions::late_decay
  double toe_pitch = 0.0, pitch_heel = 0.0;  ///< FlightOptions::toe_pitch, pitch_heel
  std::array<double, 2> pitch_fade{0.15, 0.4};
  double foot0_y = 0.0;                 ///< the foot point's height at take-off (the ground it leaves), m
  int foot_point = 0;                   ///< model point that touches down
  /// Cubic coefficients per profiled link: theta(t0 + s) = c0 + c1 s + c2 s^2 + c3 s^3 (rad).
  std::array<std::array<double, 4>, 2> cubic{};
  double H = 0.0;                       ///< angular momentum about the CoM (kg m^2/s)
  Eigen::Vector2d com0_W = Eigen::Vector2d::Zero(), comvel0_W = Eigen::Vector2d::Zero();  ///< at take-off
  double free0 = 0.0;                   ///< free link absolute angle at take-off (rad)
  double residual = 0.0;                ///< final Newton residual norm
  int iterations = 0;
  double lift = 0.0;                    ///< m, FlightOptions::lift
  /// The lift's bump amplitudes on the profiled angles (rad): theta_k += bump_k 16 u^2 (1-u)^2.
  std::array<double, 2> bump{0.0, 0.0};

  /// Profiled angle k (0, 1), its rate and acceleration at s in [0, T] after take-off: the
  /// cubic plus the lift's bump.
  void profiledAt(int k, double s, double& theta, double& thetadot, double& thetaddot) const;

  /// Profiled angles, rates and accelerations at time t (simulation clock). Past t0 + T (a late
  /// touch-down) the touch-down angles held at rest: the leg keeps its posture and the foot
  /// falls with the body until the ground stops it (the foot arrives at rest at T, so keeping
  /// the end rates would carry it along, or off, the ground instead); with late_decay > 0 the
  /// end rates run down to zero linearly over late_decay first.
  void profile(double t, Eigen::Vector2d& theta, Eigen::Vector2d& thetadot, Eigen::Vector2d& thetaddot) const;
  /// The held link's absolute angle s after take-off with the foot point \p foot_above above
  /// the take-off ground: held_angle plus the toe pitch (FlightOptions::toe_pitch).
  [[nodiscard]] double heldAngleAt(double s, double foot_above) const;
  [[nodiscard]] bool ok() const { return status == FlightPlanStatus::ok; }
};

/// Absolute angles/rates and foot state predicted by the reduced model at the end of a flight.
struct FlightPrediction {
  Eigen::VectorXd theta, thetadot;  ///< absolute (paper) angles and rates of every link
  Eigen::Vector2d com_W, comvel_W, foot_W, footvel_W;
};

/// Plans the flight from the take-off state (q, qd) of the floating-base \p model (time t0).
[[nodiscard]] FlightPlan planFlight(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                    double t0, const TouchdownTarget& target, const FlightOptions& options = {});

/// What planFlightClear keeps between the foot and the ground it passes over.
struct ClearanceSpec {
  /// m: the foot at least this far above the highest ground under it (0: no lift is sought).
  double margin = 0.005;
  /// m: the margin is asked in full from this far (horizontally) from the take-off and
  /// touch-down footholds on, linearly from 0 on them (the foot leaves and meets the ground
  /// there): a cone of margin / ramp about each foothold, so the foot leaves and arrives from
  /// above rather than skimming its own ground.
  double ramp = 0.01;
  /// A path short of the margin by at most this fraction of it counts as clear (the bump can
  /// hardly lift the foot near the flight's ends, where the cone is narrow).
  double tolerance = 0.1;
  double max_lift = 0.06;  ///< m, the largest lift tried
  int samples = 80;        ///< points of the predicted foot path checked
  int iterations = 6;      ///< lift updates at most
  /// m: a flat sole's reach behind and ahead of the foot point, level in flight (the 4-link's
  /// heel and toe): the ground under all of it counts. 0: a point foot.
  double sole_back = 0.0, sole_front = 0.0;
  /// rad: when >= 0, the joints' limits count too: a joint of the predicted path nearer than
  /// this to a limit is a shortfall of (distance missing) x joint_lever metres. The take-off
  /// leaves a spring-mass leg extending fast, and the cubics from those rates can straighten a
  /// knee onto its stop mid-flight (the 4-link); the lift bends it. < 0: limits not checked.
  double joint_margin = -1.0;
  double joint_lever = 0.3;  ///< m of foot lift per rad of joint angle, to first order
};

/// Shortfall of the predicted foot path of \p plan against \p spec over \p terrain: the
/// largest (required - actual) height of the foot above the highest ground between two
/// consecutive samples (m; <= 0: clear), and the flight phase u = s / T where it is largest.
struct ClearanceCheck {
  double shortfall = 0.0;
  double u = 0.5;
};
[[nodiscard]] ClearanceCheck flightClearance(const multibody::Model& model, const FlightPlan& plan,
                                             const terrain::Terrain& terrain, double x_takeoff, const ClearanceSpec& spec);

/// planFlight with the least lift (within spec.max_lift) whose predicted foot path clears the
/// ground between the take-off foot (its x now) and the touch-down foothold by spec's margin:
/// no lift when the plain cubics clear it; the lift raised by shortfall / bump(u) at the worst
/// sample until clear (spec.iterations at most). When no lift clears it, the plan with the
/// smallest shortfall; when a lifted plan does not converge, the last one that did. Each
/// lifted Newton starts from the previous plan's end values.
[[nodiscard]] FlightPlan planFlightClear(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                         double t0, const TouchdownTarget& target, const FlightOptions& options,
                                         const terrain::Terrain& terrain, const ClearanceSpec& spec);

/// Integrates the reduced dynamics of \p plan to time t0 + s (s in [0, T]).
[[nodiscard]] FlightPrediction predictFlight(const multibody::Model& model, const FlightPlan& plan, double s,
                                             int ode_steps = 400);

/// Time for a ballistic point from (y, vy) to descend to height y_end (s); NaN if never.
[[nodiscard]] double ballisticTimeTo(double g, double y, double vy, double y_end);

/// Computed-torque flight controller: the profiled absolute angles follow the cubics exactly
/// (their accelerations fed forward) with PD on the errors. A value; torques() is pure.
class FlightController {
 public:
  FlightController(const multibody::Model& model, FlightPlan plan, PdGains gains = {2500.0, 100.0});
  bool torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> u) const;
  [[nodiscard]] const FlightPlan& plan() const { return plan_; }

 private:
  const multibody::Model* model_;
  FlightPlan plan_;
  PdGains gains_;
  Eigen::MatrixXd Jy_;  // rows of absoluteAngleMap for the profiled links (then the held one)
  mutable multibody::Data data_;
};

}  // namespace slipstep::execution
