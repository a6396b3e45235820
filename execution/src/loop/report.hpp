#pragma once
/// \file
/// The report helpers the executors share (private to execution/): ending a run at a fault,
/// judging a step against the tolerances, the contact-force accounting, a step's report as it
/// starts, the CoM as a flight state, the phase options, stick figures. Why private: they are
/// how the executors fill an ExecutionResult, not an interface; a caller gets the finished
/// report from executePlan (executor.hpp).

#include <slipstep/execution/executor.hpp>

#include <slipstep/multibody/data.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace slipstep::execution {

/// Ends a run at a fault: status failed, the reason, time and the message "why (t = ... s)",
/// and the totals over the steps done (apex errors of the steps that took off, the smallest
/// ZMP margin).
ExecutionResult& failExecution(ExecutionResult& r, multibody::FaultReason reason, double t, const std::string& why);

/// Judges a finished step against the tolerances and limits (foothold, apex height and speed,
/// forbidden foothold, joint torques, a flat foot's ZMP margin): its note and within_tolerance,
/// r.first_bad_step, and the run's totals. `forbidden_detail` extends the forbidden note.
void judgeStep(ExecutionResult& r, ExecutedStep& s, const ExecutionTolerance& tol,
               std::string_view forbidden_detail = "");

/// Unit normal of the ground at x (central difference of the ground height; straight up where
/// the ground is a wall or undefined).
[[nodiscard]] Eigen::Vector2d terrainNormal(const terrain::Terrain& terrain, double x);

/// Folds one sample's contact forces into the step's minimum normal force and peak friction
/// use; `first` marks the step's first contact sample (it resets the minimum) and is cleared.
void accountContactForces(const terrain::Terrain& terrain, const std::vector<multibody::ContactForce>& forces,
                          ExecutedStep& s, bool& first);

/// A step's report as it starts: the planned apex, foothold, angles and next apex (also on the
/// planned side of its correction; the predictions NaN until a correction fills them) and one
/// torque entry per actuated joint, named after its link, with |limit| (inf: none).
[[nodiscard]] ExecutedStep beginStep(const multibody::Model& model, int index, const dynamics::Jump& planned);

/// The CoM of \p model at (q, qd) as a point-mass flight state (m, m/s).
[[nodiscard]] dynamics::FlightState comFlightState(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& qd);

/// The hybrid options an executor's phase starts from: options.hybrid with \p t_end, the
/// recording period, the unilateral contact law and the options' friction coefficient.
[[nodiscard]] multibody::HybridOptions phaseOptionsFor(const ExecutorOptions& options, double t_end);

/// A stick figure at (t, q): each link of \p model from its origin along its x axis for its
/// length in robot.link_lengths (0 past the list).
[[nodiscard]] StickFigure stickFigure(const multibody::Robot& robot, const multibody::Model& model, multibody::Data& data,
                                      const Eigen::VectorXd& q, double t, const char* event);

/// Closes a run that went through all its steps: tracked, or degraded at r.first_bad_step
/// with that step's note as the message. Every executor ends so.
void finishExecution(ExecutionResult& r, double duration);

}  // namespace slipstep::execution
