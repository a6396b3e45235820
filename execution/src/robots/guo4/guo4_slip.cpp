/// \file
/// The 4-link's SLIP-synchronisation executor ("guo_slip_synchronisation"): the point-foot
/// hopper's hooks (robots/slip_hopper.hpp) with the ankle as the foot. In flight the massless
/// foot is held level by the ankle (so the sole lands flat, at rest, on the foothold) while the
/// shank and thigh follow the flight's cubics and the trunk turns with the conserved angular
/// momentum; in stance the sole is held, the ankle torque is zero (the centre of pressure stays
/// under the ankle: a massless foot passes the ground force to the ankle) and the knee and hip
/// track the closed form's CoM polar coordinates about the ankle. The reports add the sole's
/// ZMP margin, friction use and the sole's forbidden stretches, as the gaits' executor does.
#include "robots/guo4/guo4_sole.hpp"
#include "robots/envelope.hpp"
#include "robots/slip_hopper.hpp"

#include <slipstep/execution/robots/guo4.hpp>
#include <slipstep/multibody/kinematics.hpp>

namespace slipstep::execution::guo4 {

namespace {

class SlipHooks final : public slip_hopper::Hooks {
 public:
  SlipHooks(const multibody::Robot& robot, const terrain::Terrain& terrain, const slip_hopper::Layout& layout, Sole sole)
      : slip_hopper::Hooks(robot, terrain, layout), sole_(sole) {}

  void touchedDown(const StepEnv& env, const Eigen::Vector2d& foot, ExecutedStep& s) override {
    if (soleOnForbidden(env.terrain, sole_, foot.x())) s.foothold_forbidden = true;
  }
  void accountForces(const StepEnv&, bool stance, const PlantSample& sm, ExecutedStep& s, ExecutionResult& r,
                     bool& first) override {
    if (stance) accountSoleForces(model_, sole_, sm, s, r, first);
  }
  void figure(ExecutionResult& r, const SensorState& x, const char* event) override {
    r.figures.push_back(soleFigure(robot_, model_, data_, sole_, x, event));
  }
  [[nodiscard]] std::string forbiddenDetail() const override { return " or its sole touches a forbidden stretch"; }

 private:
  Sole sole_;
};

}  // namespace

ExecutionResult executeSlip(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                            const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options, Plant& plant) {
  const multibody::Model& m = robot.model;
  const Sole sole = realSole(m);
  slip_hopper::Layout layout;
  layout.contact = m.contactIndex("sole");
  layout.foot_point = m.pointIndex("ankle");
  layout.profiled = {m.linkIndex("shank"), m.linkIndex("thigh")};
  layout.held_link = 0;  // the foot, the floating root, level in flight
  layout.held_angle = 0.0;
  // The ankle (the shank's joint) idle in stance: the centre of pressure under it.
  const std::vector<int>& dofs = m.actuatedDofs();
  for (std::size_t k = 0; k < dofs.size(); ++k)
    if (dofs[k] == m.jointDof(m.linkIndex("shank"))) layout.idle_actuator = static_cast<int>(k);
  layout.sole_back = sole.back;
  layout.sole_front = sole.front;
  // The take-off leaves the leg extending at about 1 m/s, and the cubics from those rates would
  // straighten the knee onto its stop mid-flight (measured on the flat plan's second flight).
  layout.joint_margin = 0.1;
  if (options.guo.trunk_time > 0.0) {
    layout.trunk_link = m.linkIndex("trunk");
    layout.trunk_angle = absoluteAngles(m, robot.postures.front().q)[layout.trunk_link];
    layout.trunk_time = options.guo.trunk_time;
  }
  // The trunk's momentum asks for pivots of a few mm, the sole has 4 cm behind the ankle.
  layout.max_pivot_shift = 0.03;
  layout.release_flies = true;
  layout.late_decay = 0.03;
  layout.toe_pitch = options.guo.toe_pitch;
  SlipHooks hooks(robot, terrain, layout, sole);
  ExecutionResult r;
  r.executor = "guo_slip_synchronisation";
  return runPhases(hooks, plant, steps, options, terrain, correctionSlip(slip), std::move(r));
}

}  // namespace slipstep::execution::guo4
