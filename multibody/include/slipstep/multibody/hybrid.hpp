#pragma once
/// \file
/// Event-driven hybrid simulation of a planar Model on a ground profile (common::Ground): flight, stance and
/// double support, with touch-down impacts, lift-off and faults.
///
/// Why event-driven: the tracking layer must say *when* a plan stops being executable (the
/// foot slips at t = 0.2134 s), and the impacts must happen at the touch-down instant, not at
/// the next fixed step. Each mode is integrated by Boost.Odeint's dense-output Dormand-Prince
/// 5(4); after every accepted step all guards are evaluated and the earliest sign change is
/// located by TOMS 748 on the dense output (to HybridOptions::event_time_tol).
///
/// Guards (each a smooth scalar of (t, q, qd) that is >= 0 while all is well):
/// - touch-down: height above the terrain of each inactive contact point (a flat foot: of
///   its toe and heel ends) -> impactMap with the new active set, then the new mode;
/// - lift-off (ContactLaw::unilateral): normal force of each active contact -> contact released;
/// - faults, which stop the run with a status (never an exception): normal force negative
///   (ContactLaw::held, or a contact that can neither hold nor release), friction cone left
///   (mu), centre of pressure outside a flat foot, joint limit, torque limit (the controller's
///   u along the dense output), a body part (named point or link origin, other than the contact
///   points and the sole of an active flat foot) below the terrain, a flat foot touching down
///   tilted, dynamics singular, too many events (Zeno).
/// Contacts are holonomic (no slip): the point (and a flat foot's angle) is anchored where it
/// touched. Position drift of the index-1 formulation is removed by projecting q and qd back
/// onto the constraints whenever it exceeds HybridOptions::projection_tolerance.
/// Frames: W (model.hpp); ground normals from Ground::normal under the contact.

#include "slipstep/multibody/contact.hpp"
#include "slipstep/multibody/data.hpp"
#include "slipstep/multibody/model.hpp"

#include <slipstep/common/ground.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace slipstep::multibody {

/// Contact mode by the number of active ground contacts (for a fixed-base model the pin is not
/// a ground contact: "flight" there means only the pin holds it).
enum class HybridMode {
  flight,          ///< no active contact
  stance,          ///< one active contact
  double_support,  ///< two or more active contacts
};
[[nodiscard]] std::string_view toString(HybridMode m);
[[nodiscard]] HybridMode modeOf(std::size_t active_contacts);

/// How active contacts end.
enum class ContactLaw {
  unilateral,  ///< released (lift-off event) when the normal force reaches zero
  held,        ///< kept; a normal force reaching zero is a fault (normal_force_negative)
  bilateral,   ///< kept whatever the force (a pin): no unilateral, friction or ZMP checks
};

enum class HybridEventType { touch_down, impact, lift_off, projection, fault };
[[nodiscard]] std::string_view toString(HybridEventType t);

enum class FaultReason {
  none,
  normal_force_negative,
  friction_cone,
  zmp_outside_foot,
  joint_limit,
  torque_limit,
  body_below_ground,
  foot_not_flat,        ///< a flat foot touched down with the sole tilted beyond flat_foot_tolerance
  dynamics_singular,    ///< DynamicsStatus not ok (degenerate constraints, massless subtree)
  too_many_events,      ///< more than HybridOptions::max_events (chattering / Zeno)
  integration_failure,  ///< the step size collapsed or the state became non-finite
};
[[nodiscard]] std::string_view toString(FaultReason r);

enum class HybridStatus {
  completed,  ///< reached HybridOptions::t_end
  fault,      ///< stopped at HybridResult::t_final on HybridResult::fault
};
[[nodiscard]] std::string_view toString(HybridStatus s);

/// One discrete event. q, qd: the state at the event (qd after it: for an impact qd_plus).
struct HybridEvent {
  HybridEventType type = HybridEventType::fault;
  double t = 0.0;           ///< s
  int contact = -1;         ///< touch_down / impact / lift_off: the contact; faults: the contact or -1
  /// fault details: joint_limit the link, torque_limit the index into actuatedDofs,
  /// body_below_ground the point index (>= 0) or -1 - link for a link origin; else -1.
  int index = -1;
  double energy_lost = 0.0;  ///< impact: J (>= 0); projection: kinetic energy change removed
  FaultReason reason = FaultReason::none;
  std::string detail;        ///< human-readable, e.g. "contact 'foot': |ft| = 3.2 > mu fn = 3.1"
  Eigen::VectorXd q;         ///< nv
  Eigen::VectorXd qd;        ///< nv, after the event
  Eigen::VectorXd qd_minus;  ///< nv, impact: before the impact (empty otherwise)
  std::vector<ContactForce> impulses;  ///< impact: per active contact (N s)
};

/// One recorded sample of the trajectory.
struct HybridSample {
  double t = 0.0;
  Eigen::VectorXd q, qd;
  HybridMode mode = HybridMode::flight;
  std::vector<int> active;                  ///< active contact indices
  std::vector<ContactForce> contact_forces;  ///< one per active contact (N, N m)
};

struct HybridOptions {
  double t_end = 1.0;             ///< s, absolute end time of the simulation
  /// Sampling period of the recorded trajectory (s): samples at t0 + k record_dt; <= 0: none.
  double record_dt = 0.01;
  double abs_tol = 1e-10;         ///< Odeint error tolerances on (q, qd)
  double rel_tol = 1e-10;
  double initial_dt = 1e-4;       ///< s
  double max_dt = 0.01;           ///< s, upper bound on a step (guards are checked per step)
  double event_time_tol = 1e-12;  ///< s, bracket width of the located events
  double mu = std::numeric_limits<double>::infinity();  ///< friction coefficient (inf: no check)
  ContactLaw contact_law = ContactLaw::unilateral;
  double velocity_gain = 0.0;            ///< 1/s, Baumgarte velocity term (contact.hpp)
  double projection_tolerance = 1e-10;   ///< m / rad, constraint drift triggering a projection
  double flat_foot_tolerance = 1e-3;     ///< rad, sole tilt allowed at a flat-foot touch-down
  bool check_joint_limits = true;
  bool check_torque_limits = true;
  bool check_body_below_ground = true;
  bool record_events_state = true;  ///< fill HybridEvent::q / qd (off: cheaper)
  int max_events = 1000;
  std::size_t max_steps = 10'000'000;
  /// Optional end condition s(t, q, qd): the run stops (status completed, HybridResult::stopped)
  /// at the first crossing of s from >= 0 to < 0, located like the other events (to
  /// event_time_tol). Must be a function of its arguments. Empty: run to t_end.
  std::function<double(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd)> stop_when;
};

/// Controller: joint torques \p u (size nu, zeroed before the call, order of actuatedDofs) at
/// time t (s) and state (q, qd) in \p mode with the active contacts. Called at every stage of
/// the integrator and at guard evaluations: it must be a function of its arguments (no
/// internal state advanced per call). An empty Controller means zero torques (passive).
using Controller = std::function<void(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, HybridMode mode,
                                      ContactSet active, Eigen::Ref<Eigen::VectorXd> u)>;

/// Initial state. Contacts listed in \p active are anchored where their points are at t0; a
/// nonzero contact velocity there is removed by an impact at t0.
struct HybridInitialState {
  double t0 = 0.0;
  Eigen::VectorXd q;   ///< nv
  Eigen::VectorXd qd;  ///< nv
  std::vector<int> active;
};

struct HybridResult {
  HybridStatus status = HybridStatus::completed;
  FaultReason fault = FaultReason::none;
  std::string message;  ///< the fault's detail ("" when completed)
  double t_final = 0.0;
  Eigen::VectorXd q, qd;  ///< final state
  std::vector<int> active;
  HybridMode mode = HybridMode::flight;
  std::vector<HybridSample> samples;
  std::vector<HybridEvent> events;
  bool stopped = false;   ///< ended by HybridOptions::stop_when (t_final: its crossing)
  std::size_t steps = 0;  ///< accepted integrator steps
  int impacts = 0;
  double energy_lost = 0.0;  ///< J, sum over impacts
};

/// Simulates \p model on \p ground from \p x0 until options.t_end or a fault (a terrain:
/// terrain::TerrainGround).
/// Preconditions (asserted): sizes of q, qd = nv; active contacts valid and distinct.
[[nodiscard]] HybridResult simulateHybrid(const Model& model, const common::Ground& ground,
                                          const HybridInitialState& x0, const Controller& controller,
                                          const HybridOptions& options);

/// Total mechanical energy T + V (J) — the bookkeeping the simulator's tests use.
[[nodiscard]] double mechanicalEnergy(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

}  // namespace slipstep::multibody
