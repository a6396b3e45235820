#pragma once
/// \file
/// A torque law for a plant that holds each torque for a control period h (a fixed-step engine:
/// Plant::controlPeriod() > 0).
///
/// Why: a law u(t, x) is written for the continuous closed loop. Held from t_k to t_k + h, the
/// torque the plant applies over the interval is u(t_k, x_k), not the interval's mean of
/// u(t, x(t)): the held loop is the continuous one delayed by h/2, an O(h) error that does not
/// average out. A stance that rises and unloads under a delayed force does less work than its
/// reference (the 3-link in MuJoCo, h = 0.5 ms: its apexes came 0.7-1.8 mm under the stance's
/// prediction over the first four hops and up to 20 mm later; with this compensation 0.1-0.6
/// mm). Evaluating the law at the predicted middle of the interval gives the held torque the
/// mean of the continuous law to O(h^2), so the held loop follows the continuous one to O(h^2)
/// (tests/execution/test_sample_hold.cpp measures both orders).
///
/// The prediction is the controller's, on its own model: a second-order Taylor step with the
/// model's accelerations under the law's torque at the first-order prediction,
///   q_m = q + (h/2) qd + (h^2/8) qdd,   qd_m = qd + (h/2) qdd,   t_m = t + h/2,
///   qdd = FD(q + (h/2) qd, qd, B u(t_m, q + (h/2) qd, qd)) with the phase's contacts held,
/// and the held torque is u(t_m, q_m, qd_m). The plant is never run ahead.

#include <slipstep/execution/plant.hpp>
#include <slipstep/multibody/model.hpp>

#include <vector>

namespace slipstep::execution {

/// \p law evaluated at the predicted middle of each control period \p h (s) on \p model with
/// the \p contacts held (the phase's: none in flight, the stance foot in stance), whatever
/// contacts the plant reports at the instant; the law itself still gets the plant's contact
/// flags. h = 0 (a continuous plant): \p law itself. The returned law keeps a reference to
/// \p model and owns its workspace: one per phase and thread.
[[nodiscard]] TorqueLaw midpointHeld(TorqueLaw law, const multibody::Model& model, std::vector<int> contacts, double h);

}  // namespace slipstep::execution
