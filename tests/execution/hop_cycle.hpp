#pragma once
// One controlled hop of the 3-link: stance from a touch-down state (pinned model, SLIP
// synchronisation), take-off at the reference's take-off, flight under the cubic profiles
// (floating model) until the foot reaches the ground, impact (none when eq 33 holds).

#include "hop_sim.hpp"

namespace trk {

struct HopCycle {
  bool ok = false;
  std::string why;
  double t_td = 0.0, t_to = 0.0, t_next_td = 0.0;  // s
  Eigen::Vector2d foot = Eigen::Vector2d::Zero(), next_foot = Eigen::Vector2d::Zero();
  Eigen::VectorXd q_next, qd_next;  // pinned coordinates at the next touch-down (after impact)
  PolarState td_polar;              // CoM about the foot at this touch-down
  FlightState takeoff_com;          // CoM at take-off
  ApexState apex;                   // apex of the flight (ballistic CoM)
  double min_normal_force = 0.0;    // N, over the stance
  double normal_force_at_takeoff = 0.0;
  Eigen::Vector2d foot_vel_td = Eigen::Vector2d::Zero();  // foot velocity before the impact (m/s)
  double impact_energy = 0.0;       // J
  double min_foot_height = 1e300;   // m, over the flight (reduced model samples)
  Eigen::Vector2d com_minus_foot_td = Eigen::Vector2d::Zero();  // m, at the end of the flight
  double H_takeoff = 0.0, H_touchdown = 0.0;  // angular momentum about the CoM (kg m^2/s)
  double foot_height_td = 0.0;      // m, foot above the ground at the planned touch-down time
  double free_angle_error = 0.0;    // rad, free link: full simulation vs the reduced prediction
  double max_tracking_error = 0.0;  // max |e| over the stance samples (m / rad)
  FlightPlan flight;
  Eigen::VectorXd qf_to, qdf_to;    // floating coordinates at the take-off (the flight's start)
};

// Ground normal force of the pinned robot under the controller at one state.
inline double normalForce(const Model& m, const StanceController& c, double t, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd) {
  Data d(m);
  Eigen::VectorXd u(m.nu());
  c.torques(t, q, qd, ContactSet{}, u);
  (void)forwardDynamics(m, d, q, qd, m.actuationMatrix() * u);
  const Eigen::VectorXd qdd = d.qdd;
  Eigen::MatrixXd Jc(2, m.nv());
  centerOfMassJacobian(m, d, q, Jc);
  return m.totalMass() * ((Jc * qdd).y() + centerOfMassJdotQd(m, d, q, qd).y() + m.gravity());
}

// make_reference(td_polar) builds the SLIP reference for the stance; target the flight's
// touch-down leg.
inline HopCycle hopCycle(const Eigen::Vector2d& foot, const Eigen::VectorXd& qp, const Eigen::VectorXd& qdp, double t_td,
                         const std::function<StanceReference(const PolarState&)>& make_reference,
                         const std::function<TouchdownTarget(const FlightState& takeoff_com)>& make_target,
                         PdGains gains = {}) {
  HopCycle h;
  h.t_td = t_td;
  h.foot = foot;
  const Model pinned = pinnedModel(foot);
  Data d(pinned);
  h.td_polar = polarAbout(foot, centerOfMass(pinned, d, qp), centerOfMassVelocity(pinned, d, qp, qdp));
  const StanceController sc(pinned, foot, t_td, make_reference(h.td_polar), gains);
  h.t_to = sc.takeoffTime();
  if (!std::isfinite(h.t_to)) {
    h.why = "reference never takes off";
    return h;
  }
  bool singular = false;
  const Torques stance_u = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> u) {
    if (!sc.torques(t, q, qd, ContactSet{}, u)) singular = true;
  };
  const SegmentResult st = integrate(pinned, t_td, qp, qdp, h.t_to, stance_u, {}, true);
  if (singular || st.stalled) {
    h.why = singular ? "decoupling matrix singular in stance" : "stance integration stalled";
    return h;
  }
  h.min_normal_force = st.min_normal_force;
  h.normal_force_at_takeoff = normalForce(pinned, sc, h.t_to, st.q, st.qd);
  {
    const StanceOutputs o = sc.outputs(h.t_to, st.q, st.qd);
    h.max_tracking_error = o.e.cwiseAbs().maxCoeff();
    h.takeoff_com = FlightState{o.y.com_W.x(), o.y.com_W.y(), o.y.com_vel_W.x(), o.y.com_vel_W.y()};
    h.apex = apexOf(pinned.gravity(), h.takeoff_com);
  }
  // Flight.
  const Model fm = floatingModel();
  Eigen::VectorXd qf, qdf;
  pinnedToFloating(foot, st.q, st.qd, qf, qdf);
  h.qf_to = qf;
  h.qdf_to = qdf;
  h.flight = planFlight(fm, qf, qdf, h.t_to, make_target(h.takeoff_com));
  if (!h.flight.ok()) {
    h.why = "flight plan failed";
    return h;
  }
  const FlightController fc(fm, h.flight);
  const Torques flight_u = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Ref<Eigen::VectorXd> u) {
    fc.torques(t, q, qd, u);
  };
  Data fd(fm);
  // The flight ends at the planned time t_to + T (the foot meets the ground there at rest,
  // eq 33, so its height has a double root: no sign change to detect).
  const double T = h.flight.T;
  const SegmentResult fl = integrate(fm, h.t_to, qf, qdf, h.t_to + T, flight_u);
  if (fl.stalled) {
    h.why = "flight integration stalled";
    return h;
  }
  for (int i = 1; i < 40; ++i)
    h.min_foot_height = std::min(h.min_foot_height, predictFlight(fm, h.flight, T * i / 40.0, 100).foot_W.y());
  h.t_next_td = fl.t;
  h.next_foot = pointPosition(fm, fd, fl.q, 0);
  h.foot_vel_td = pointVelocity(fm, fd, fl.q, fl.qd, 0);
  h.com_minus_foot_td = centerOfMass(fm, fd, fl.q) - h.next_foot;
  h.H_takeoff = angularMomentumAboutCom(fm, fd, qf, qdf);
  h.H_touchdown = angularMomentumAboutCom(fm, fd, fl.q, fl.qd);
  const int contact = 0;
  const ImpactResult imp = impactMap(fm, fd, fl.q, fl.qd, ContactSet(&contact, 1));
  h.impact_energy = imp.energy_lost;
  h.foot_height_td = h.next_foot.y() - h.flight.target.y_ground;
  h.free_angle_error = std::abs(absoluteAngles(fm, fl.q)[h.flight.free_link] - predictFlight(fm, h.flight, T).theta[h.flight.free_link]);
  h.next_foot.y() = 0.0;  // the ground; the foot is within the integration tolerance of it
  h.q_next = fl.q.tail(3);
  h.qd_next = imp.qd_plus.tail(3);
  h.ok = true;
  return h;
}

// The touch-down state of the 3-link with absolute angles th and rates thd, foot at (x, 0).
inline void tableState(const Eigen::Vector3d& th, const Eigen::Vector3d& thd, Eigen::VectorXd& q, Eigen::VectorXd& qd) {
  const Model pinned = pinnedModel(Eigen::Vector2d::Zero());
  q = configurationFromAbsolute(pinned, th);
  qd = velocityFromAbsolute(pinned, thd);
}

}  // namespace trk
