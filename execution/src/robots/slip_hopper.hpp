#pragma once
/// \file
/// The SLIP-synchronisation hooks of the phase loop (loop/phase_loop.hpp) for a one-legged
/// hopper: the 3-link point-foot hopper's executor (robots/tamaddoni3/) and the 4-link's SLIP
/// executor (robots/guo4/guo4_slip.cpp) both run them. Why one class: the 4-link standing on its
/// flat sole with its ankle torque at zero is the point-foot hopper about its ankle (the foot is
/// massless, so the ground force passes under the ankle and the centre of pressure stays there,
/// 5 cm from the heel and 15 cm from the toe); in flight its foot is held level by the ankle so
/// the sole lands flat. What differs is the Layout.
///
/// Flight: correctTouchdown from the actual (ballistic) CoM gives alpha_td; planFlightClear
/// shapes the leg to touch down at l0 and that angle with the foot at rest (eq 33), the foot
/// lifted mid-flight where it would pass within foot_clearance of the ground. The flight ends
/// at the plant's touch-down. Stance: correctTakeoff (and balancedTakeoff) re-solve the closed
/// form from the actual touch-down, about a pivot shifted to take out the angular momentum
/// (momentumPivotShift); StanceController tracks it to its take-off time; then the take-off
/// posture is held by a joint PD until the plant lets go.
#include "loop/phase_loop.hpp"

#include <slipstep/multibody/robot.hpp>

#include <array>

namespace slipstep::execution::slip_hopper {

/// Which parts of the model play the point-foot hopper's, and the few rules that differ.
/// The defaults are the 3-link's.
struct Layout {
  int contact = 0;                    ///< the contact that lands and is stood on
  int foot_point = 0;                 ///< the point that lands (the foothold): the foot, or the ankle
  std::array<int, 2> profiled{0, 1};  ///< links whose absolute angles the flight profiles (shank, thigh)
  int held_link = -1;                 ///< a link held level in flight (the 4-link's foot); -1: none
  double held_angle = 0.0;            ///< rad, its absolute angle
  int idle_actuator = -1;             ///< an actuator at zero torque in stance (the 4-link's ankle); -1: none
  /// m: the sole's reach behind and ahead of the foot point (flat foot; 0 for a point foot):
  /// the start and the flight's clearance check the ground under all of it.
  double sole_back = 0.0, sole_front = 0.0;
  /// rad: the flight keeps its joints this far from their limits, lifting the foot where the
  /// cubics would not (ClearanceSpec::joint_margin); < 0: not checked.
  double joint_margin = -1.0;
  /// The trunk's attitude through the momentum pivot: a stance ends with the angular momentum
  /// about the CoM H = -h (theta - trunk_angle) / trunk_time instead of 0, h the momentum per
  /// unit trunk rate at the touch-down posture, so the trunk turns back toward trunk_angle over
  /// about trunk_time. At H = 0 the leg's cyclic motion still turns the trunk a little every
  /// hop (the 4-link's torques grow to their limits by the seventh hop). -1: H = 0.
  int trunk_link = -1;
  double trunk_angle = 0.0;  ///< rad, absolute
  double trunk_time = 0.5;   ///< s
  double max_pivot_shift = 0.002;  ///< m, momentumPivotShift's bound (ten times what the 3-link's 1 mm sphere asks)
  /// Past the planned take-off with the foot still on a soft ground: true, the next flight's law
  /// (planned from that instant; zero torques after the last step): the controller flies at its
  /// planned take-off and the plant says when the foot leaves; false, the take-off posture held
  /// by a joint PD until it does (the 3-link). The closed form leaves with its leg still loaded
  /// (166 N on the 4-link), and a held posture pushes on while MuJoCo's contact unloads over
  /// 5-6 ms: 13 mm/s of speed a hop on the 4-link, which its one-knob take-off correction cannot
  /// take back.
  bool release_flies = false;
  double late_decay = 0.0;  ///< s, FlightOptions::late_decay
  double toe_pitch = 0.0;   ///< rad, FlightOptions::toe_pitch (its heel: sole_back)
};

/// The momentum-pivot shift (m) of a stance from its touch-down state (see slip_hopper.cpp).
[[nodiscard]] double momentumPivotShift(const multibody::Model& m, multibody::Data& d, const SensorState& x,
                                        const dynamics::Jump& planned, double g, double max_shift, double H_target = 0.0);

class Hooks : public RobotHooks {
 public:
  Hooks(const multibody::Robot& robot, const terrain::Terrain& terrain, Layout layout);

  [[nodiscard]] const multibody::Model& model() const override { return model_; }
  [[nodiscard]] std::pair<Eigen::VectorXd, Eigen::VectorXd> startState(const StepEnv& env) override;
  [[nodiscard]] std::string startProblem(const SensorState& x) override;
  FlightSetup flight(const StepEnv& env, const SensorState& x, ExecutedStep& s) override;
  [[nodiscard]] int footholdPoint(const StepEnv&) const override { return layout_.foot_point; }
  StanceSetup stance(const StepEnv& env, const SensorState& x, const Eigen::Vector2d& foot, ExecutedStep& s) override;
  [[nodiscard]] Clearance clearance(const StepEnv&) const override;
  [[nodiscard]] TorqueLaw releaseLaw(const StepEnv& env, const SensorState& end) override;
  [[nodiscard]] bool firstForceSample(bool, bool, const ExecutedStep&) const override { return true; }
  void accountForces(const StepEnv&, bool stance, const PlantSample& sm, ExecutedStep& s, ExecutionResult&,
                     bool& first) override;
  void figure(ExecutionResult& r, const SensorState& x, const char* event) override;

 protected:
  const multibody::Robot& robot_;
  const multibody::Model& model_;
  const terrain::Terrain& terrain_;
  multibody::Data data_;
  Layout layout_;
};

}  // namespace slipstep::execution::slip_hopper
