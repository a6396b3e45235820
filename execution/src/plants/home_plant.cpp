#include "plants/home_plant.hpp"

#include <slipstep/multibody/kinematics.hpp>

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
  const multibody::HybridEvent* td = nullptr;
  if (request.end_on == EndOn::first_touchdown) {
    for (const multibody::HybridEvent& e : hr.events) {
      if (e.type == multibody::HybridEventType::fault) break;
      if (e.type == multibody::HybridEventType::impact) {
        td = &e;
        break;
      }
    }
  }
  if (td) {
    rep.end = PhaseEnd::touchdown;
    rep.t = td->t;
    rep.touchdown = PlantEvent{PlantEventKind::touch_down, td->t, td->contact, td->energy_lost};
    t_ = td->t;
    q_ = td->q;
    qd_ = td->qd;
    contacts_ = {td->contact};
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
    if (td && &e == td) {
      rep.events.push_back(*rep.touchdown);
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

CloseResult HomePlant::closeContact(int contact, double max_gap) {
  CloseResult cr;
  const Eigen::Vector2d f = pointPosition(model_, data_, q_, model_.contact(contact).point);
  cr.gap = f.y() - terrain_.groundHeight(f.x());
  if (cr.gap > max_gap) {
    cr.status = CloseStatus::too_high;
    return cr;
  }
  const multibody::ImpactResult ir = impactMap(model_, data_, q_, qd_, multibody::ContactSet(&contact, 1));
  if (ir.status != multibody::DynamicsStatus::ok) {
    cr.status = CloseStatus::singular;
    return cr;
  }
  qd_ = ir.qd_plus;
  contacts_ = {contact};
  forces_.clear();
  cr.energy_lost = ir.energy_lost;
  return cr;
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
