#pragma once
/// \file
/// Plan executor for Guo and MacNab's 4-link flat-foot hopper: each planned step's commands
/// become a Guo gait (guo_hopper.hpp), executed on the plant (MuJoCo or the internal hybrid
/// simulator, both with the robot's real sole) from the actual state, step after step.
///
/// Commands of step i: step length Ls_i = planned foothold_i.x - achieved foothold_{i-1}.x and
/// step height h_i = planned foothold_i.y - achieved foothold_{i-1}.y (so a foothold error is
/// corrected at the next step; ExecutorOptions::correct_touchdown off: from the planned previous
/// foothold), speed Vx_i = the planned apex vx of step i; each rounded to
/// ExecutorSettings' grids. Step 0 starts in the gait's take-off state (sole on the ground,
/// boundary velocities of the static optimisation) with its ankle Ls_0 behind the planned
/// foothold, Ls_0 the SLIP step's apex-to-apex distance.
///
/// Gaits are optimised by optimiseGait (single shooting, seconds each) and cached per
/// rounded command (process-wide unless the settings say otherwise); a command other than the
/// nominal one (Ls 0.25 m, h 0) is warm started from the nominal gait of its speed. A gait
/// stored in ExecutorSettings::gait_library (guo4_gait_library.hpp; data/gaits/) is rebuilt
/// from its torques instead: the same gait, without the optimisation.
///
/// Per step, phase by phase (each controller fixed at the event that starts its phase):
/// - flight from the take-off state: the gait's hip and knee torques plus a joint PD about the
///   optimised flight trajectory, the ankle by the levelling law (flightTorques), time from
///   the actual take-off; it ends at the first touch-down the plant detects (a
///   touch-down earlier than 30% of the gait's flight is a scuff: failed);
/// - stance from the post-impact state: the gait's stance torques plus the PD about the
///   optimised stance trajectory, time from the actual touch-down, for the gait's T_st; the
///   ankle torque (= centre of pressure x normal force, the foot being massless) is held where
///   the gait's normal force puts the centre of pressure cop_margin inside the sole, so that the
///   feedback does not tip the foot. The flight's torques then lift the sole; the take-off is the
///   plant's lift-off.
/// The apex of a step is the ballistic apex of the CoM at its take-off (exact in flight).
///
/// Which gait (ExecutorSettings; GaitProblem names the three). Table II's postures,
/// Theta_to = (80, 110, 75) deg and Theta_td = (75, 115, 95) deg, land the CoM 0.114 m behind the
/// ankle and leave it only 0.029 m ahead at take-off: the stance's CoM path lies mostly behind
/// the heel (0.05 m), and the ground force, which must pass near the CoM to keep the trunk
/// upright, would need a centre of pressure there. On the real sole the paper's stance is
/// infeasible (the shooting ends 0.12 rad / rad/s short of its terminal conditions, the centre
/// of pressure demanded up to 0.99 m behind the ankle), with or without (28). The default gait
/// moves the postures so that the stance's CoM path straddles the sole: Theta_to = (85, 105, 72)
/// deg (trunk 5 deg more upright, CoM 0.058 m ahead of the ankle) and Theta_td = (75, 115, 90)
/// deg (shank vertical, CoM 0.080 m behind); T_fl = 0.223 s, T_st = 0.277 s (paper: 0.214,
/// 0.286). Its stance solves on the real sole with the centre of pressure 1 cm inside it and
/// every torque inside Table I (found on a grid of 116 posture pairs around Table II's, Ls 0.25 m,
/// Vx 0.5 m/s: 4 solved both phases on the real sole). The lift-off condition F_y(T_st) = 0 (28)
/// stays off: with it, none of the 16 pairs tried (those 4 included) had a feasible stance. The paper's
/// problem (GaitProblem::paper) and the lengthened-sole study (GaitProblem::relaxed, sole 0.1 m
/// longer at each end, which the plant never runs unless relaxed_plant asks) stay selectable;
/// ExecutionResult::relaxation says what a run left out.

#include <slipstep/execution/executor.hpp>
#include <slipstep/execution/robots/guo4_gait_library.hpp>
#include <slipstep/execution/robots/guo4_gait.hpp>

#include <memory>
#include <string>
#include <vector>

namespace slipstep::execution::guo4 {

/// True when \p robot looks like the Guo 4-link hopper: floating base, links foot (root),
/// shank, thigh, trunk, a flat-foot contact "sole", a point "ankle", three actuated joints.
[[nodiscard]] bool isHopper(const multibody::Robot& robot);
/// "" when the 4-link executor can drive \p robot, else the reason.
[[nodiscard]] std::string supports(const multibody::Robot& robot);

/// The gait commands of one step, after rounding.
struct Command {
  double step_length = 0.25, step_height = 0.0, speed = 0.5;
};

/// The gait parameters of \p command under \p settings: the command, the settings' postures,
/// everything else Table II's.
[[nodiscard]] GaitParams gaitParams(const Command& command, const ExecutorSettings& settings);

/// The model the gaits of \p settings are optimised and simulated on (the sole lengthened by
/// the relaxation), and the shooting options they use.
[[nodiscard]] multibody::Model executionModel(const multibody::Model& robot, const ExecutorSettings& settings);
[[nodiscard]] ShootingOptions executorShooting(const ExecutorSettings& settings);

/// The gait for \p command on \p model (executionModel) from the process-wide cache, else
/// rebuilt from settings.gait_library when it holds the gait, else optimised (and cached).
/// \p optimised is set true when it had to be solved. Never null.
[[nodiscard]] std::shared_ptr<const Gait> gaitFor(const multibody::Model& model, const Command& command,
                                                  const ExecutorSettings& settings, bool* optimised = nullptr);

/// Every gait the process-wide cache holds (optimised or rebuilt in this process), keyed by
/// gaitKey: what scripts/regenerate-gaits.sh stores after executing the bundled plans.
[[nodiscard]] GaitLibrary cachedGaits();

/// The controller of one phase of a gait: flight (hip and knee feed-forward + PD about the
/// optimised flight samples, ankle levelling) or stance (three torques + PD about the stance
/// samples), time measured from \p t0; saturated at the model's torque limits. A pure function
/// of its arguments (private scratch Data: one per simulation run).
[[nodiscard]] multibody::Controller phaseController(const multibody::Model& model, std::shared_ptr<const Gait> gait, bool stance,
                                            double t0, const ExecutorSettings& settings);

/// Executes \p steps on the 4-link hopper \p robot (see the file comment). Throws
/// std::invalid_argument when supports refuses the model, steps is empty or a step
/// is not a feasible jump; everything that happens in simulation is a status.
[[nodiscard]] ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                      const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                      const ExecutorOptions& options = {});

}  // namespace slipstep::execution::guo4
