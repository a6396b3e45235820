#pragma once
/// \file
/// The robot an executor drives, seen only through its sensors and its motors: a Plant. Why an
/// interface: the executors' phase loop (place the robot, apply a torque law until an end
/// condition, read what happened) is the same whatever simulates, or is, the
/// robot: the home hybrid simulator (HomePlant, private to execution/) or MuJoCo
/// (slipstep::mujoco::MujocoPlant, a layer above). An executor never reads the simulator's internals through a Plant (events,
/// restarts, integrator options); what it predicts, it predicts on its own model (a
/// controller-owned predictor), and the Plant only runs what the executor chose.
///
/// Coordinates and numbering are the slipstep Model's (Plant::model()): floating base
/// q = (x_W, y_W, theta, joints...), qd = (base twist, joint rates), contacts by their index in
/// the model (a plant of another engine maps its own). Times are absolute (s), frames W, SI.
/// Physics outcomes (a fault, a foot that never lands) are statuses, never exceptions.
///
/// A Plant never makes a contact it was not given by its own physics: a touch-down is the
/// plant's (the home plant's guard and impact map, MuJoCo's collision detection); a foot that
/// has not reached the ground when the controller expected it stays in the air.

#include <slipstep/multibody/contact.hpp>
#include <slipstep/multibody/data.hpp>
#include <slipstep/multibody/hybrid.hpp>
#include <slipstep/multibody/model.hpp>

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace slipstep::execution {

/// What the sensors give at one instant.
struct SensorState {
  double t = 0.0;      ///< s
  Eigen::VectorXd q;   ///< nv, configuration (floating base first)
  Eigen::VectorXd qd;  ///< nv, velocities
  std::vector<int> contacts;  ///< the closed contacts
  /// One per closed contact, the last known (HomePlant: the last recorded sample at t, else empty).
  std::vector<multibody::ContactForce> forces;
  /// Floating base only: (x_W, y_W, theta).
  [[nodiscard]] Eigen::Vector3d basePose() const { return q.head<3>(); }
  /// Floating base only: (vx_W, vy_W, omega).
  [[nodiscard]] Eigen::Vector3d baseTwist() const { return qd.head<3>(); }
};

/// The argument of a torque law: views, no copies (the home plant calls a law at every stage of
/// its integrator).
struct SensorView {
  double t;                    ///< s
  const Eigen::VectorXd& q;    ///< nv
  const Eigen::VectorXd& qd;   ///< nv
  multibody::ContactSet contacts;  ///< the closed contacts
};

/// Joint torques (N m, actuated order, u zeroed before the call). Must be a pure function of its
/// argument: the home plant evaluates it continuously (controlPeriod() == 0), at every
/// integrator stage and event search; a fixed-step plant once per period, then held.
using TorqueLaw = std::function<void(const SensorView& x, Eigen::Ref<Eigen::VectorXd> u)>;
/// An end condition s(t, q, qd): the phase stops at the first crossing from >= 0 to < 0.
using StopCondition = std::function<double(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd)>;

/// How a phase ends besides its horizon, a fault or its stop condition.
enum class EndOn {
  horizon,          ///< run to t_end
  first_touchdown,  ///< the phase ends at the first touch-down (its state is the phase's end)
  /// the phase ends at the first lift-off of a contact closed at the start, at or after
  /// PhaseRequest::liftoff_after (earlier ones, a soft contact settling, are only events)
  liftoff,
};

struct PhaseRequest {
  double t_end = 0.0;  ///< s, absolute end of the phase (computed by the caller, never a duration)
  /// The contacts the robot stands on at the start (the home plant anchors them where they are).
  std::vector<int> closed_at_start;
  EndOn end_on = EndOn::horizon;
  StopCondition stop;  ///< optional
  double liftoff_after = 0.0;  ///< s, EndOn::liftoff only
};

enum class PlantEventKind { touch_down, lift_off };
struct PlantEvent {
  PlantEventKind kind = PlantEventKind::touch_down;
  double t = 0.0;            ///< s
  int contact = -1;          ///< index in the model's contacts
  double energy_lost = 0.0;  ///< J, touch_down: lost in its impact
};

/// A recorded sample of a phase, with the torques the law gave there.
struct PlantSample {
  double t = 0.0;          ///< s
  Eigen::VectorXd q, qd;   ///< nv
  Eigen::VectorXd u;       ///< nu, N m: the phase's law at (t, q, qd, contacts)
  std::vector<int> contacts;
  std::vector<multibody::ContactForce> forces;  ///< one per closed contact (N, N m)
};

enum class PhaseEnd {
  horizon,    ///< reached t_end
  touchdown,  ///< EndOn::first_touchdown: at that touch-down
  liftoff,    ///< EndOn::liftoff: at that lift-off (PhaseReport::liftoff)
  stopped,    ///< the stop condition crossed zero
  fault,      ///< the plant faulted (PhaseReport::fault, message)
};

struct PhaseReport {
  PhaseEnd end = PhaseEnd::horizon;
  double t = 0.0;  ///< s, the phase's end (read().t afterwards)
  multibody::FaultReason fault = multibody::FaultReason::none;
  std::string message;                  ///< the plant's text of the fault ("" otherwise)
  std::optional<PlantEvent> touchdown;  ///< set when end == touchdown
  std::optional<PlantEvent> liftoff;    ///< set when end == liftoff
  std::vector<PlantEvent> events;       ///< in order, up to the phase's end
  std::vector<PlantSample> samples;     ///< t in [t0 - 1e-12, t + 1e-12]
};

/// One setting of a plant, as a report states it: numbers, or a word ("elliptic").
struct PlantParameter {
  std::string name;            ///< e.g. "solref"
  std::vector<double> values;  ///< empty when text is the value
  std::string text;
};

/// What a report says of the plant that ran it.
struct PlantInfo {
  std::string engine;     ///< "mujoco", "internal"
  std::string version;    ///< the engine's version ("2.2.2")
  double time_step = 0.0; ///< s; 0: variable (an event-driven integrator)
  std::vector<PlantParameter> parameters;  ///< the contact model and the integrator's settings
};

/// What clearGround does after a take-off: add `add` to the base height, then raise the base so
/// that point `point` (-1: none) is at least `at_least` above the ground.
struct Clearance {
  int point = -1;
  double at_least = 0.0;  ///< m
  double add = 0.0;       ///< m
};

class Plant {
 public:
  virtual ~Plant() = default;
  /// The model whose numbering (contacts, actuators, points) the plant speaks.
  [[nodiscard]] virtual const multibody::Model& model() const = 0;
  /// s between torque updates; 0: continuous (the home plant).
  [[nodiscard]] virtual double controlPeriod() const = 0;
  /// Places the robot at (t, q, qd) with no closed contact.
  virtual void reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) = 0;
  [[nodiscard]] virtual SensorState read() const = 0;
  /// Applies `law` from now until the request ends, the plant faults or its stop condition
  /// crosses zero; reports what the plant saw. The state afterwards is the phase's end.
  virtual PhaseReport run(const TorqueLaw& law, const PhaseRequest& request) = 0;
  /// The engine, its version, time step and contact parameters (for the report).
  [[nodiscard]] virtual PlantInfo info() const = 0;
  /// After a take-off, clear the ground so that the next flight does not start with a
  /// touch-down of the contact just released (the home plant edits the base height; a plant
  /// with contact hysteresis need not).
  virtual void clearGround(const Clearance& c) = 0;
};

}  // namespace slipstep::execution
