#include "plants/home_plant.hpp"

#include <slipstep/multibody/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace slipstep::execution {

HomePlant::HomePlant(HomePlantSetup setup, const terrain::Terrain& terrain)
    : model_(std::move(setup.model)), base_(std::move(setup.options)), terrain_(terrain), ground_(terrain),
      data_(model_), q_(Eigen::VectorXd::Zero(model_.nv())), qd_(Eigen::VectorXd::Zero(model_.nv())) {}

void HomePlant::reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  t_ = t;
  q_ = q;
  qd_ = qd;
  contacts_.clear();
  forces_.clear();
}

SensorState HomePlant::read() const { return SensorState{t_, q_, qd_, contacts_, forces_}; }

multibody::HybridOptions HomePlant::phaseOptions(double t_end, const StopCondition& stop) const {
  multibody::HybridOptions h = base_;
  h.t_end = t_end;
  if (stop) h.stop_when = stop;
  return h;
}

PhaseReport HomePlant::run(const TorqueLaw& law, const PhaseRequest& request) {
  const multibody::Controller controller = [&law](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                                  multibody::HybridMode, multibody::ContactSet active,
                                                  Eigen::Ref<Eigen::VectorXd> u) { law(SensorView{t, q, qd, active}, u); };
  const double t0 = t_;
  const multibody::HybridResult hr =
      simulateHybrid(model_, ground_, multibody::HybridInitialState{t_, q_, qd_, request.closed_at_start}, controller,
                     phaseOptions(request.t_end, request.stop));
  PhaseReport rep;
  // The event that ends the phase: the first touch-down, or the first lift-off of a contact
  // closed at the start at or after liftoff_after; the state is then the event's.
  const multibody::HybridEvent* end = nullptr;
  for (const multibody::HybridEvent& e : hr.events) {
    if (e.type == multibody::HybridEventType::fault) break;
    if (request.end_on == EndOn::first_touchdown && e.type == multibody::HybridEventType::impact) {
      end = &e;
      break;
    }
    if (request.end_on == EndOn::liftoff && e.type == multibody::HybridEventType::lift_off &&
        e.t >= request.liftoff_after &&
        std::find(request.closed_at_start.begin(), request.closed_at_start.end(), e.contact) !=
            request.closed_at_start.end()) {
      end = &e;
      break;
    }
  }
  if (end) {
    const bool td = end->type == multibody::HybridEventType::impact;
    const PlantEvent pe{td ? PlantEventKind::touch_down : PlantEventKind::lift_off, end->t, end->contact,
                        td ? end->energy_lost : 0.0};
    rep.end = td ? PhaseEnd::touchdown : PhaseEnd::liftoff;
    rep.t = end->t;
    (td ? rep.touchdown : rep.liftoff) = pe;
    t_ = end->t;
    q_ = end->q;
    qd_ = end->qd;
    if (td) {
      contacts_ = {end->contact};
    } else {
      contacts_ = request.closed_at_start;
      contacts_.erase(std::remove(contacts_.begin(), contacts_.end(), end->contact), contacts_.end());
    }
  } else {
    rep.end = hr.status == multibody::HybridStatus::fault ? PhaseEnd::fault
              : hr.stopped                                 ? PhaseEnd::stopped
                                                           : PhaseEnd::horizon;
    rep.t = hr.t_final;
    rep.fault = hr.fault;
    rep.message = hr.message;
    t_ = hr.t_final;
    q_ = hr.q;
    qd_ = hr.qd;
    contacts_ = hr.active;
  }
  for (const multibody::HybridEvent& e : hr.events) {
    if (end && &e == end) {
      rep.events.push_back(rep.touchdown ? *rep.touchdown : *rep.liftoff);
      break;
    }
    if (e.type == multibody::HybridEventType::impact)
      rep.events.push_back(PlantEvent{PlantEventKind::touch_down, e.t, e.contact, e.energy_lost});
    else if (e.type == multibody::HybridEventType::lift_off)
      rep.events.push_back(PlantEvent{PlantEventKind::lift_off, e.t, e.contact, 0.0});
  }
  forces_.clear();
  Eigen::VectorXd u(model_.nu());
  for (const multibody::HybridSample& s : hr.samples) {
    if (s.t < t0 - 1e-12 || s.t > rep.t + 1e-12) continue;
    u.setZero();
    law(SensorView{s.t, s.q, s.qd, multibody::ContactSet(s.active)}, u);
    rep.samples.push_back(PlantSample{s.t, s.q, s.qd, u, s.active, s.contact_forces});
  }
  if (!rep.samples.empty() && rep.samples.back().t == t_) forces_ = rep.samples.back().forces;
  return rep;
}

PlantInfo HomePlant::info() const {
  PlantInfo i;
  i.engine = "internal";
  i.version = "slipstep hybrid simulator (multibody/hybrid.hpp)";
  i.time_step = 0.0;  // Runge-Kutta-Dormand-Prince with error control, events located by bisection
  const auto num = [&i](std::string name, double v) { i.parameters.push_back(PlantParameter{std::move(name), {v}, ""}); };
  const auto word = [&i](std::string name, std::string v) { i.parameters.push_back(PlantParameter{std::move(name), {}, std::move(v)}); };
  word("contact", "rigid, unilateral; touch-down by the guard of the contact point's height and a plastic impact map");
  num("abs_tol", base_.abs_tol);
  num("rel_tol", base_.rel_tol);
  num("max_dt", base_.max_dt);
  num("event_time_tol", base_.event_time_tol);
  if (std::isfinite(base_.mu)) num("mu", base_.mu);
  return i;
}

void HomePlant::clearGround(const Clearance& c) {
  if (c.add != 0.0) q_[1] += c.add;
  if (c.point >= 0) {
    const Eigen::Vector2d f = pointPosition(model_, data_, q_, c.point);
    const double clearance = f.y() - terrain_.groundHeight(f.x());
    if (clearance < c.at_least) q_[1] += c.at_least - clearance;
  }
  contacts_.clear();
  forces_.clear();
}

}  // namespace slipstep::execution
