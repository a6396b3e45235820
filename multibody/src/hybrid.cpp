#include "slipstep/multibody/hybrid.hpp"

#include "slipstep/multibody/dynamics.hpp"
#include "slipstep/multibody/kinematics.hpp"

#include <Eigen/Cholesky>

#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

namespace slipstep::multibody {

std::string_view toString(HybridMode m) {
  switch (m) {
    case HybridMode::flight: return "flight";
    case HybridMode::stance: return "stance";
    case HybridMode::double_support: return "double_support";
  }
  return "?";
}

HybridMode modeOf(std::size_t active_contacts) {
  return active_contacts == 0 ? HybridMode::flight : active_contacts == 1 ? HybridMode::stance : HybridMode::double_support;
}

std::string_view toString(HybridEventType t) {
  switch (t) {
    case HybridEventType::touch_down: return "touch_down";
    case HybridEventType::impact: return "impact";
    case HybridEventType::lift_off: return "lift_off";
    case HybridEventType::projection: return "projection";
    case HybridEventType::fault: return "fault";
  }
  return "?";
}

std::string_view toString(FaultReason r) {
  switch (r) {
    case FaultReason::none: return "none";
    case FaultReason::normal_force_negative: return "normal_force_negative";
    case FaultReason::friction_cone: return "friction_cone";
    case FaultReason::zmp_outside_foot: return "zmp_outside_foot";
    case FaultReason::joint_limit: return "joint_limit";
    case FaultReason::torque_limit: return "torque_limit";
    case FaultReason::body_below_ground: return "body_below_ground";
    case FaultReason::foot_not_flat: return "foot_not_flat";
    case FaultReason::dynamics_singular: return "dynamics_singular";
    case FaultReason::too_many_events: return "too_many_events";
    case FaultReason::integration_failure: return "integration_failure";
  }
  return "?";
}

std::string_view toString(HybridStatus s) { return s == HybridStatus::completed ? "completed" : "fault"; }

double mechanicalEnergy(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return kineticEnergy(model, data, q, qd) + potentialEnergy(model, data, q);
}

namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;

// A flat foot tilt or a penetration this small at a restart is a touch-down, not a fault.
constexpr double kPenetrationTol = 1e-9;  // m
// A released contact's touch-down guard is armed again once the point is this high.
constexpr double kArmHeight = 1e-9;  // m

enum class GuardKind {
  touch_down,    // a: contact, b: 0 point / toe end, 1 heel end
  normal_force,  // a: active slot
  friction_pos,  // mu fn - ft
  friction_neg,  // mu fn + ft
  zmp_front,     // front fs - moment
  zmp_back,      // moment + back fs
  joint_min,     // a: link
  joint_max,
  torque_min,    // a: actuated index
  torque_max,
  below_ground,  // a: part index
  stop,          // HybridOptions::stop_when
};

struct Guard {
  GuardKind kind;
  int a = -1;
  int b = -1;
};

// A point of the body that must stay above ground: a named point or a link origin, expressed
// on a link (a link origin on its parent's frame, where it is the joint position).
struct BodyPart {
  int link = 0;
  Eigen::Vector2d p_L = Eigen::Vector2d::Zero();
  int id = 0;  // point index, or -1 - link for a link origin
  std::string name;
};

struct ActiveContact {
  int contact = -1;
  Eigen::Vector2d anchor_W = Eigen::Vector2d::Zero();
  double anchor_angle = 0.0;
  Eigen::Vector2d normal_W = Eigen::Vector2d::UnitY();
};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

class Simulator {
 public:
  Simulator(const Model& model, const common::Ground& ground, const Controller& controller, const HybridOptions& opt)
      : model_(model), ground_(ground), controller_(controller), opt_(opt), data_(model), check_data_(model) {
    const int nv = model.nv();
    q_.resize(nv);
    qd_.resize(nv);
    u_.resize(model.nu());
    tau_.resize(nv);
    armed_.assign(static_cast<std::size_t>(model.numContacts()), true);
    buildParts();
  }

  HybridResult run(const HybridInitialState& x0);

 private:
  // --- continuous dynamics ---
  void unpack(const State& x) {
    const int nv = model_.nv();
    for (int i = 0; i < nv; ++i) {
      q_[i] = x[static_cast<std::size_t>(i)];
      qd_[i] = x[static_cast<std::size_t>(nv + i)];
    }
  }
  // Torques, then constrained dynamics at (t, q_, qd_): data_.qdd, data_.contact_forces.
  DynamicsStatus evalDynamics(double t) {
    t_eval_ = t;
    u_.setZero();
    if (controller_) controller_(t, q_, qd_, modeOf(ids_.size()), ContactSet(ids_), u_);
    tau_.setZero();
    const std::vector<int>& dofs = model_.actuatedDofs();
    for (std::size_t j = 0; j < dofs.size(); ++j) tau_[dofs[j]] = u_[static_cast<Eigen::Index>(j)];
    return constrainedForwardDynamics(model_, data_, q_, qd_, tau_, ContactSet(ids_), opt_.velocity_gain);
  }
  void rhs(const State& x, State& dx, double t) {
    unpack(x);
    const int nv = model_.nv();
    const DynamicsStatus st = evalDynamics(t);
    if (st != DynamicsStatus::ok) {
      rhs_failed_ = true;
      std::fill(dx.begin(), dx.end(), 0.0);
      return;
    }
    for (int i = 0; i < nv; ++i) {
      dx[static_cast<std::size_t>(i)] = qd_[i];
      dx[static_cast<std::size_t>(nv + i)] = data_.qdd[i];
    }
  }

  // --- guards ---
  void buildParts();
  void buildGuards();
  double groundClearance(const Eigen::Vector2d& p) const { return p.y() - ground_.height(p.x()); }
  Eigen::Vector2d groundNormal(double x) const;
  double groundAngle(double x) const {
    const Eigen::Vector2d n = groundNormal(x);
    return std::atan2(-n.x(), n.y());
  }
  std::pair<Eigen::Vector2d, Eigen::Vector2d> soleEnds(int c) const;
  // Evaluates every guard at (t, x) into \p g (dynamics included); false if the dynamics failed.
  bool evalGuards(double t, const State& x, std::vector<double>& g);
  double guardValue(const Guard& gd) const;
  bool isFault(const Guard& gd) const {
    return gd.kind != GuardKind::touch_down && gd.kind != GuardKind::stop &&
           !(gd.kind == GuardKind::normal_force && opt_.contact_law == ContactLaw::unilateral);
  }
  FaultReason faultOf(const Guard& gd) const;
  std::string describe(const Guard& gd) const;
  double constraintDrift();

  // --- discrete transitions (operate on q_, qd_ at time t; false: stopped on a fault) ---
  bool settle(double t, bool initial);
  bool touchDown(double t, int c);
  bool impact(double t, int new_contact, bool initial);
  bool release(double t, std::size_t slot, const char* detail);
  bool entryForces(double t);
  bool separates(double t, const ActiveContact& released);
  void project(double t);
  void fault(double t, FaultReason r, std::string detail, int contact = -1, int index = -1);
  void addEvent(HybridEvent ev) {
    if (opt_.record_events_state) {
      ev.q = q_;
      ev.qd = qd_;
    }
    if (ev.type != HybridEventType::projection) ++events_;
    res_.events.push_back(std::move(ev));
  }
  void activate(int c);
  void record(double t);
  void packState(State& x) const {
    const int nv = model_.nv();
    for (int i = 0; i < nv; ++i) {
      x[static_cast<std::size_t>(i)] = q_[i];
      x[static_cast<std::size_t>(nv + i)] = qd_[i];
    }
  }

  const Model& model_;
  const common::Ground& ground_;
  const Controller& controller_;
  const HybridOptions& opt_;
  Data data_;
  Data check_data_;
  Eigen::VectorXd q_, qd_, u_, tau_;
  std::vector<ActiveContact> active_;
  std::vector<int> ids_;  // contact indices of active_, for ContactSet
  std::vector<bool> armed_;
  std::vector<BodyPart> parts_;
  std::vector<Guard> guards_;
  bool rhs_failed_ = false;
  bool stopped_ = false;
  double t_eval_ = 0.0;  // time of the last evalDynamics (the guards' time)
  int events_ = 0;
  HybridResult res_;
};

void Simulator::buildParts() {
  std::vector<BodyPart> all;
  for (int k = 0; k < model_.numPoints(); ++k)
    all.push_back({model_.point(k).link, model_.point(k).position, k, "point '" + model_.point(k).name + "'"});
  for (int i = 0; i < model_.numLinks(); ++i) {
    const int p = model_.parent(i);
    all.push_back({p < 0 ? i : p, p < 0 ? Eigen::Vector2d::Zero() : model_.link(i).joint_position, -1 - i,
                   "origin of link '" + model_.link(i).name + "'"});
  }
  // Contact points (and the soles of flat feet) are watched by the touch-down guards instead.
  for (const BodyPart& part : all) {
    bool on_contact = false;
    for (int c = 0; c < model_.numContacts(); ++c) {
      const ContactSpec& s = model_.contact(c);
      const PointSpec& cp = model_.point(s.point);
      if (cp.link != part.link) continue;
      const Eigen::Vector2d d = part.p_L - cp.position;
      if (s.type == ContactType::point) {
        on_contact = on_contact || d.norm() <= 1e-12;
      } else {
        const Eigen::Vector2d dir(std::cos(s.sole_angle), std::sin(s.sole_angle));
        const double along = d.dot(dir), across = d.x() * dir.y() - d.y() * dir.x();
        on_contact = on_contact || (std::abs(across) <= 1e-12 && along >= -s.back - 1e-12 && along <= s.front + 1e-12);
      }
    }
    if (!on_contact) parts_.push_back(part);
  }
}

void Simulator::buildGuards() {
  guards_.clear();
  for (int c = 0; c < model_.numContacts(); ++c) {
    if (std::find(ids_.begin(), ids_.end(), c) != ids_.end()) continue;
    guards_.push_back({GuardKind::touch_down, c, 0});
    if (model_.contact(c).type == ContactType::flat_foot) guards_.push_back({GuardKind::touch_down, c, 1});
  }
  if (opt_.contact_law != ContactLaw::bilateral) {
    for (std::size_t s = 0; s < active_.size(); ++s) {
      const int slot = static_cast<int>(s);
      guards_.push_back({GuardKind::normal_force, slot});
      if (std::isfinite(opt_.mu)) {
        guards_.push_back({GuardKind::friction_pos, slot});
        guards_.push_back({GuardKind::friction_neg, slot});
      }
      if (model_.contact(active_[s].contact).type == ContactType::flat_foot) {
        guards_.push_back({GuardKind::zmp_front, slot});
        guards_.push_back({GuardKind::zmp_back, slot});
      }
    }
  }
  if (opt_.check_joint_limits)
    for (int i = model_.floatingBase() ? 1 : 0; i < model_.numLinks(); ++i) {
      if (std::isfinite(model_.link(i).q_min)) guards_.push_back({GuardKind::joint_min, i});
      if (std::isfinite(model_.link(i).q_max)) guards_.push_back({GuardKind::joint_max, i});
    }
  if (opt_.check_torque_limits)
    for (int j = 0; j < model_.nu(); ++j) {
      const int dof = model_.actuatedDofs()[static_cast<std::size_t>(j)];
      for (int i = 0; i < model_.numLinks(); ++i) {
        if (model_.jointDof(i) != dof) continue;
        if (std::isfinite(model_.link(i).tau_min)) guards_.push_back({GuardKind::torque_min, j, i});
        if (std::isfinite(model_.link(i).tau_max)) guards_.push_back({GuardKind::torque_max, j, i});
      }
    }
  if (opt_.check_body_below_ground)
    for (std::size_t k = 0; k < parts_.size(); ++k) guards_.push_back({GuardKind::below_ground, static_cast<int>(k)});
  if (opt_.stop_when) guards_.push_back({GuardKind::stop});
}

Eigen::Vector2d Simulator::groundNormal(double x) const {
  const common::Point n = ground_.normal(x);
  return {n.x, n.y};
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> Simulator::soleEnds(int c) const {
  const ContactSpec& s = model_.contact(c);
  const Eigen::Vector2d& ref = data_.point_W[static_cast<std::size_t>(s.point)];
  const double a = data_.link_angle[static_cast<std::size_t>(model_.point(s.point).link)] + s.sole_angle;
  const Eigen::Vector2d dir(std::cos(a), std::sin(a));
  return {ref + s.front * dir, ref - s.back * dir};
}

double Simulator::guardValue(const Guard& gd) const {
  auto force = [&](int slot) -> const ContactForce& { return data_.contact_forces[static_cast<std::size_t>(slot)]; };
  auto normalForce = [&](int slot) { return force(slot).force_W.dot(active_[static_cast<std::size_t>(slot)].normal_W); };
  auto tangentForce = [&](int slot) {
    const Eigen::Vector2d& n = active_[static_cast<std::size_t>(slot)].normal_W;
    return force(slot).force_W.dot(Eigen::Vector2d(n.y(), -n.x()));
  };
  switch (gd.kind) {
    case GuardKind::touch_down: {
      const ContactSpec& s = model_.contact(gd.a);
      double h;
      if (s.type == ContactType::point) {
        h = groundClearance(data_.point_W[static_cast<std::size_t>(s.point)]);
      } else {
        const auto [toe, heel] = soleEnds(gd.a);
        h = groundClearance(gd.b == 0 ? toe : heel);
      }
      return armed_[static_cast<std::size_t>(gd.a)] ? h : h + kArmHeight;
    }
    case GuardKind::normal_force: return normalForce(gd.a);
    case GuardKind::friction_pos: return opt_.mu * normalForce(gd.a) - tangentForce(gd.a);
    case GuardKind::friction_neg: return opt_.mu * normalForce(gd.a) + tangentForce(gd.a);
    case GuardKind::zmp_front: {
      const ContactForce& f = force(gd.a);
      return model_.contact(f.contact).front * f.force_W.dot(f.normal_W) - f.moment;
    }
    case GuardKind::zmp_back: {
      const ContactForce& f = force(gd.a);
      return f.moment + model_.contact(f.contact).back * f.force_W.dot(f.normal_W);
    }
    case GuardKind::joint_min: return q_[model_.jointDof(gd.a)] - model_.link(gd.a).q_min;
    case GuardKind::joint_max: return model_.link(gd.a).q_max - q_[model_.jointDof(gd.a)];
    case GuardKind::torque_min: return u_[gd.a] - model_.link(gd.b).tau_min;
    case GuardKind::torque_max: return model_.link(gd.b).tau_max - u_[gd.a];
    case GuardKind::below_ground: {
      const BodyPart& part = parts_[static_cast<std::size_t>(gd.a)];
      const std::size_t l = static_cast<std::size_t>(part.link);
      const double c = data_.link_cos[l], s = data_.link_sin[l];
      const Eigen::Vector2d p = data_.link_origin_W[l] +
                                Eigen::Vector2d(c * part.p_L.x() - s * part.p_L.y(), s * part.p_L.x() + c * part.p_L.y());
      return groundClearance(p);
    }
    case GuardKind::stop: return opt_.stop_when(t_eval_, q_, qd_);
  }
  return 0.0;
}

bool Simulator::evalGuards(double t, const State& x, std::vector<double>& g) {
  unpack(x);
  if (evalDynamics(t) != DynamicsStatus::ok) return false;
  g.resize(guards_.size());
  for (std::size_t i = 0; i < guards_.size(); ++i) g[i] = guardValue(guards_[i]);
  return true;
}

FaultReason Simulator::faultOf(const Guard& gd) const {
  switch (gd.kind) {
    case GuardKind::normal_force: return FaultReason::normal_force_negative;
    case GuardKind::friction_pos:
    case GuardKind::friction_neg: return FaultReason::friction_cone;
    case GuardKind::zmp_front:
    case GuardKind::zmp_back: return FaultReason::zmp_outside_foot;
    case GuardKind::joint_min:
    case GuardKind::joint_max: return FaultReason::joint_limit;
    case GuardKind::torque_min:
    case GuardKind::torque_max: return FaultReason::torque_limit;
    case GuardKind::below_ground: return FaultReason::body_below_ground;
    case GuardKind::touch_down:
    case GuardKind::stop: break;
  }
  return FaultReason::none;
}

std::string Simulator::describe(const Guard& gd) const {
  auto cname = [&](int slot) { return "contact '" + model_.contact(active_[static_cast<std::size_t>(slot)].contact).name + "'"; };
  switch (gd.kind) {
    case GuardKind::touch_down: return "contact '" + model_.contact(gd.a).name + "' touches down";
    case GuardKind::normal_force: return cname(gd.a) + ": normal force reached zero (contact held)";
    case GuardKind::friction_pos:
    case GuardKind::friction_neg: return cname(gd.a) + ": tangential force reached mu * normal force (mu = " + fmt(opt_.mu) + ")";
    case GuardKind::zmp_front: return cname(gd.a) + ": centre of pressure reached the toe (front = " + fmt(model_.contact(active_[static_cast<std::size_t>(gd.a)].contact).front) + " m)";
    case GuardKind::zmp_back: return cname(gd.a) + ": centre of pressure reached the heel (back = " + fmt(model_.contact(active_[static_cast<std::size_t>(gd.a)].contact).back) + " m)";
    case GuardKind::joint_min: return "joint of link '" + model_.link(gd.a).name + "' reached q_min = " + fmt(model_.link(gd.a).q_min) + " rad";
    case GuardKind::joint_max: return "joint of link '" + model_.link(gd.a).name + "' reached q_max = " + fmt(model_.link(gd.a).q_max) + " rad";
    case GuardKind::torque_min: return "torque of joint '" + model_.link(gd.b).name + "' reached tau_min = " + fmt(model_.link(gd.b).tau_min) + " N m";
    case GuardKind::torque_max: return "torque of joint '" + model_.link(gd.b).name + "' reached tau_max = " + fmt(model_.link(gd.b).tau_max) + " N m";
    case GuardKind::below_ground: return parts_[static_cast<std::size_t>(gd.a)].name + " reached the ground";
    case GuardKind::stop: return "the stop condition was met";
  }
  return "";
}

void Simulator::fault(double t, FaultReason r, std::string detail, int contact, int index) {
  HybridEvent ev;
  ev.type = HybridEventType::fault;
  ev.t = t;
  ev.reason = r;
  ev.contact = contact;
  ev.index = index;
  ev.detail = detail;
  addEvent(std::move(ev));
  res_.status = HybridStatus::fault;
  res_.fault = r;
  res_.message = std::move(detail);
  res_.t_final = t;
  stopped_ = true;
}

void Simulator::activate(int c) {
  forwardKinematics(model_, data_, q_);
  const ContactSpec& s = model_.contact(c);
  ActiveContact a;
  a.contact = c;
  a.anchor_W = data_.point_W[static_cast<std::size_t>(s.point)];
  a.anchor_angle = data_.link_angle[static_cast<std::size_t>(model_.point(s.point).link)];
  a.normal_W = groundNormal(a.anchor_W.x());
  active_.push_back(a);
  ids_.push_back(c);
}

// Constraint position error (max abs, m / rad) of the active contacts at q_ (runs kinematics).
double Simulator::constraintDrift() {
  if (active_.empty()) return 0.0;
  forwardKinematics(model_, check_data_, q_);
  double e = 0.0;
  for (const ActiveContact& a : active_) {
    const ContactSpec& s = model_.contact(a.contact);
    e = std::max(e, (check_data_.point_W[static_cast<std::size_t>(s.point)] - a.anchor_W).cwiseAbs().maxCoeff());
    if (s.type == ContactType::flat_foot)
      e = std::max(e, std::abs(check_data_.link_angle[static_cast<std::size_t>(model_.point(s.point).link)] - a.anchor_angle));
  }
  return e;
}

void Simulator::project(double t) {
  Data& d = check_data_;
  const double e_before = kineticEnergy(model_, d, q_, qd_);
  for (int iter = 0; iter < 4; ++iter) {
    const int m = contactJacobian(model_, d, q_, ContactSet(ids_));
    Eigen::VectorXd phi(m);
    int r = 0;
    for (const ActiveContact& a : active_) {
      const ContactSpec& s = model_.contact(a.contact);
      phi.segment<2>(r) = d.point_W[static_cast<std::size_t>(s.point)] - a.anchor_W;
      r += 2;
      if (s.type == ContactType::flat_foot)
        phi[r++] = d.link_angle[static_cast<std::size_t>(model_.point(s.point).link)] - a.anchor_angle;
    }
    if (phi.cwiseAbs().maxCoeff() <= 1e-3 * opt_.projection_tolerance) break;
    const Eigen::MatrixXd J = d.J.topRows(m);
    crba(model_, d, q_);
    const Eigen::LDLT<Eigen::MatrixXd> M(d.M);
    const Eigen::MatrixXd MinvJt = M.solve(J.transpose());
    const Eigen::MatrixXd S = J * MinvJt;
    q_ -= MinvJt * S.ldlt().solve(phi);  // smallest M-weighted correction
  }
  const ImpactResult ir = impactMap(model_, d, q_, qd_, ContactSet(ids_));  // removes J qd
  if (ir.status == DynamicsStatus::ok) qd_ = ir.qd_plus;
  HybridEvent ev;
  ev.type = HybridEventType::projection;
  ev.t = t;
  ev.energy_lost = e_before - kineticEnergy(model_, d, q_, qd_);
  addEvent(std::move(ev));
}

bool Simulator::impact(double t, int new_contact, bool initial) {
  for (;;) {
    const Eigen::VectorXd qd_minus = qd_;
    ImpactResult ir = impactMap(model_, data_, q_, qd_, ContactSet(ids_));
    if (ir.status != DynamicsStatus::ok) {
      fault(t, FaultReason::dynamics_singular, "impact: " + std::string(toString(ir.status)), new_contact);
      return false;
    }
    // An impulse pulling on a contact: that contact leaves the ground at the impact (the
    // trailing foot of a walker); a held contact cannot, and that is a fault.
    bool redo = false;
    for (std::size_t s = 0; s < active_.size() && opt_.contact_law != ContactLaw::bilateral; ++s) {
      const ContactForce& imp = ir.contact_impulses[s];
      const double in = imp.force_W.dot(active_[s].normal_W);
      if (in >= 0.0) continue;
      if (opt_.contact_law == ContactLaw::unilateral && active_[s].contact != new_contact) {
        if (!release(t, s, "the impact impulse would pull on it")) return false;
        redo = true;
        break;
      }
      fault(t, FaultReason::normal_force_negative,
            "impact: impulse pulls on contact '" + model_.contact(active_[s].contact).name + "' (" + fmt(in) + " N s)",
            active_[s].contact);
      return false;
    }
    if (redo) continue;
    if (std::isfinite(opt_.mu) && opt_.contact_law != ContactLaw::bilateral) {
      for (std::size_t s = 0; s < active_.size(); ++s) {
        const Eigen::Vector2d& n = active_[s].normal_W;
        const Eigen::Vector2d& f = ir.contact_impulses[s].force_W;
        const double in = f.dot(n), it = f.dot(Eigen::Vector2d(n.y(), -n.x()));
        if (std::abs(it) > opt_.mu * in) {
          qd_ = ir.qd_plus;
          fault(t, FaultReason::friction_cone,
                "impact: contact '" + model_.contact(active_[s].contact).name + "' impulse outside the friction cone (|It| = " +
                    fmt(std::abs(it)) + " > mu In = " + fmt(opt_.mu * in) + " N s)",
                active_[s].contact);
          return false;
        }
      }
    }
    qd_ = ir.qd_plus;
    HybridEvent ev;
    ev.type = HybridEventType::impact;
    ev.t = t;
    ev.contact = new_contact;
    ev.energy_lost = ir.energy_lost;
    ev.qd_minus = qd_minus;
    ev.impulses = ir.contact_impulses;
    ev.detail = initial ? "initial contact velocity removed" : "";
    addEvent(std::move(ev));
    ++res_.impacts;
    res_.energy_lost += ir.energy_lost;
    return true;
  }
}

bool Simulator::touchDown(double t, int c) {
  const ContactSpec& s = model_.contact(c);
  if (s.type == ContactType::flat_foot) {
    forwardKinematics(model_, data_, q_);
    const double a = data_.link_angle[static_cast<std::size_t>(model_.point(s.point).link)] + s.sole_angle;
    const double x_ref = data_.point_W[static_cast<std::size_t>(s.point)].x();
    const double tilt = std::remainder(a - groundAngle(x_ref), 2.0 * std::numbers::pi);
    if (std::abs(tilt) > opt_.flat_foot_tolerance) {
      fault(t, FaultReason::foot_not_flat,
            "contact '" + s.name + "' touched down with the sole tilted by " + fmt(tilt) + " rad (tolerance " +
                fmt(opt_.flat_foot_tolerance) + ")",
            c);
      return false;
    }
  }
  HybridEvent ev;
  ev.type = HybridEventType::touch_down;
  ev.t = t;
  ev.contact = c;
  addEvent(std::move(ev));
  activate(c);
  return impact(t, c, false);
}

bool Simulator::release(double t, std::size_t slot, const char* detail) {
  const int c = active_[slot].contact;
  active_.erase(active_.begin() + static_cast<std::ptrdiff_t>(slot));
  ids_.erase(ids_.begin() + static_cast<std::ptrdiff_t>(slot));
  armed_[static_cast<std::size_t>(c)] = false;
  HybridEvent ev;
  ev.type = HybridEventType::lift_off;
  ev.t = t;
  ev.contact = c;
  ev.detail = detail;
  addEvent(std::move(ev));
  return true;
}

// After a mode change: a unilateral contact whose normal force is negative is released, unless
// the released point would then accelerate into the ground (it can neither hold nor release).
bool Simulator::entryForces(double t) {
  for (;;) {
    if (const DynamicsStatus st = evalDynamics(t); st != DynamicsStatus::ok) {
      fault(t, FaultReason::dynamics_singular, std::string(toString(st)));
      return false;
    }
    if (opt_.contact_law != ContactLaw::unilateral) return true;
    std::optional<std::size_t> pull;
    for (std::size_t s = 0; s < active_.size(); ++s)
      if (data_.contact_forces[s].force_W.dot(active_[s].normal_W) < 0.0) pull = s;
    if (!pull) return true;
    const ActiveContact released = active_[*pull];
    release(t, *pull, "its normal force is negative on entering the mode (touch and go)");
    if (!separates(t, released)) return false;
  }
}

// After \p released left the active set at t: its point (a flat foot: both sole ends) must not
// accelerate into the ground, or the contact could neither hold (pulling) nor release (sinking):
// with a tangential force at zero normal force only infinite friction could hold it.
bool Simulator::separates(double t, const ActiveContact& released) {
  if (const DynamicsStatus st = evalDynamics(t); st != DynamicsStatus::ok) {
    fault(t, FaultReason::dynamics_singular, std::string(toString(st)));
    return false;
  }
  const ContactSpec& s = model_.contact(released.contact);
  Eigen::MatrixXd J(2, model_.nv());
  pointJacobian(model_, check_data_, q_, s.point, J);
  const Eigen::Vector2d a_ref = J * data_.qdd + pointJdotQd(model_, check_data_, q_, qd_, s.point);
  double acc = a_ref.dot(released.normal_W);
  if (s.type == ContactType::flat_foot) {
    forwardKinematics(model_, check_data_, q_, qd_);
    const int link = model_.point(s.point).link;
    const double phi = check_data_.link_angle[static_cast<std::size_t>(link)] + s.sole_angle;
    const double w = check_data_.link_omega[static_cast<std::size_t>(link)];
    double alpha = 0.0;
    for (int j = link; j >= 0; j = model_.parent(j)) alpha += data_.qdd[model_.jointDof(j)];
    for (const double len : {s.front, -s.back}) {
      const Eigen::Vector2d r = len * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      const Eigen::Vector2d a_end = a_ref + alpha * Eigen::Vector2d(-r.y(), r.x()) - w * w * r;
      acc = std::min(acc, a_end.dot(released.normal_W));
    }
  }
  if (acc < -1e-9 * std::max(1.0, model_.gravity())) {
    fault(t, FaultReason::normal_force_negative,
          "contact '" + s.name + "' can neither hold nor release: its normal force reached zero but, released, it would "
          "accelerate into the ground (" + fmt(acc) + " m/s^2; the tangential force left the friction cone)",
          released.contact);
    return false;
  }
  return true;
}

// Brings the state at t into a consistent mode: touch-downs of penetrating contacts, releases of
// pulling ones, and faults of violated guards. false: stopped.
bool Simulator::settle(double t, bool initial) {
  for (int round = 0; round < 2 * model_.numContacts() + 2; ++round) {
    if (events_ > opt_.max_events) {
      fault(t, FaultReason::too_many_events, "more than " + std::to_string(opt_.max_events) + " events");
      return false;
    }
    forwardKinematics(model_, data_, q_);
    bool changed = false;
    for (int c = 0; c < model_.numContacts() && !changed; ++c) {
      if (std::find(ids_.begin(), ids_.end(), c) != ids_.end()) continue;
      const ContactSpec& s = model_.contact(c);
      double h = groundClearance(data_.point_W[static_cast<std::size_t>(s.point)]);
      if (s.type == ContactType::flat_foot) {
        const auto [toe, heel] = soleEnds(c);
        h = std::min(groundClearance(toe), groundClearance(heel));
      }
      if (!armed_[static_cast<std::size_t>(c)]) h += kArmHeight;
      if (h >= 0.0) continue;
      if (h < -kPenetrationTol) {
        fault(t, FaultReason::body_below_ground, "contact '" + s.name + "' is below the ground by " + fmt(-h) + " m", c);
        return false;
      }
      if (!touchDown(t, c)) return false;
      changed = true;
    }
    if (changed) continue;
    if (!entryForces(t)) return false;
    buildGuards();
    std::vector<double> g(guards_.size());
    for (std::size_t i = 0; i < guards_.size(); ++i) g[i] = guardValue(guards_[i]);
    for (std::size_t i = 0; i < guards_.size(); ++i) {
      const Guard& gd = guards_[i];
      if (g[i] >= 0.0 || gd.kind == GuardKind::touch_down) continue;
      // A penetration below the tolerance at a restart is rounding, not a fault.
      if (gd.kind == GuardKind::below_ground && g[i] >= -kPenetrationTol && !initial) continue;
      const int contact = (gd.kind == GuardKind::normal_force || gd.kind == GuardKind::friction_pos ||
                           gd.kind == GuardKind::friction_neg || gd.kind == GuardKind::zmp_front || gd.kind == GuardKind::zmp_back)
                              ? active_[static_cast<std::size_t>(gd.a)].contact
                              : -1;
      const int idx = gd.kind == GuardKind::below_ground ? parts_[static_cast<std::size_t>(gd.a)].id : gd.a;
      fault(t, faultOf(gd), describe(gd) + " (" + fmt(g[i]) + ")", contact, idx);
      return false;
    }
    return true;
  }
  fault(t, FaultReason::too_many_events, "no consistent contact mode at this instant");
  return false;
}

void Simulator::record(double t) {
  HybridSample s;
  s.t = t;
  s.q = q_;
  s.qd = qd_;
  s.mode = modeOf(ids_.size());
  s.active = ids_;
  s.contact_forces = data_.contact_forces;
  res_.samples.push_back(std::move(s));
}

HybridResult Simulator::run(const HybridInitialState& x0) {
  const int nv = model_.nv();
  assert(x0.q.size() == nv && x0.qd.size() == nv);
  q_ = x0.q;
  qd_ = x0.qd;
  double t = x0.t0;
  for (const int c : x0.active) {
    assert(c >= 0 && c < model_.numContacts());
    assert(std::find(ids_.begin(), ids_.end(), c) == ids_.end());
    activate(c);
  }
  // An initial contact that moves is brought to rest by an impact at t0.
  if (!active_.empty()) {
    const int m = contactJacobian(model_, data_, q_, ContactSet(ids_));
    if (m < 0) {
      fault(t, FaultReason::dynamics_singular, "too many constraint rows");
    } else if ((data_.J.topRows(m) * qd_).cwiseAbs().maxCoeff() > 1e-12) {
      impact(t, ids_.front(), true);
    }
  }
  if (!stopped_) settle(t, true);

  const bool sampling = opt_.record_dt > 0.0;
  long k_sample = 0;
  const long k_last = sampling ? static_cast<long>(std::floor((opt_.t_end - x0.t0) / opt_.record_dt + 1e-9)) : -1;
  auto sampleTime = [&](long k) { return x0.t0 + static_cast<double>(k) * opt_.record_dt; };

  State x(static_cast<std::size_t>(2 * nv)), xs(x.size());
  auto stepper = odeint::make_dense_output(opt_.abs_tol, opt_.rel_tol, opt_.max_dt, odeint::runge_kutta_dopri5<State>());
  auto sys = [this](const State& s, State& ds, double tt) { rhs(s, ds, tt); };
  double dt = opt_.initial_dt;
  std::vector<double> g_prev, g_cur, g_tmp;

  auto restart = [&]() {
    packState(x);
    stepper.initialize(x, t, std::min(dt, opt_.max_dt));
    evalGuards(t, x, g_prev);
  };

  if (!stopped_) {
    if (sampling && k_sample <= k_last && sampleTime(0) <= t) {
      evalDynamics(t);
      record(t);
      ++k_sample;
    }
    restart();
  }

  while (!stopped_ && t < opt_.t_end) {
    if (res_.steps >= opt_.max_steps) {
      fault(t, FaultReason::integration_failure, "more than max_steps integrator steps");
      break;
    }
    rhs_failed_ = false;
    stepper.do_step(sys);
    ++res_.steps;
    dt = stepper.current_time_step();
    const double ta = stepper.previous_time();
    const double tb_full = stepper.current_time();
    if (rhs_failed_) {
      unpack(stepper.previous_state());
      fault(ta, FaultReason::dynamics_singular, "constrained dynamics failed during a step");
      break;
    }
    const bool past_end = tb_full >= opt_.t_end;
    const double tb = past_end ? opt_.t_end : tb_full;
    stepper.calc_state(tb, xs);
    if (!std::all_of(xs.begin(), xs.end(), [](double v) { return std::isfinite(v); }) || !(tb > ta)) {
      fault(ta, FaultReason::integration_failure, "non-finite state or step size underflow");
      break;
    }
    if (!evalGuards(tb, xs, g_cur)) {
      fault(tb, FaultReason::dynamics_singular, "constrained dynamics failed at a step end");
      break;
    }
    // Earliest crossing among the guards that changed sign in [ta, tb].
    std::optional<std::size_t> hit;
    double t_hit = tb;
    for (std::size_t i = 0; i < guards_.size(); ++i) {
      if (!(g_prev[i] >= 0.0 && g_cur[i] < 0.0)) continue;
      auto f = [&](double tt) {
        stepper.calc_state(tt, xs);
        unpack(xs);
        evalDynamics(tt);
        return guardValue(guards_[i]);
      };
      double hi = tb, f_hi = g_cur[i];
      if (hit && t_hit < tb) {  // only earlier than the best so far matters
        f_hi = f(t_hit);
        if (f_hi >= 0.0) continue;
        hi = t_hit;
      }
      std::uintmax_t iters = 200;
      const double tol = opt_.event_time_tol;
      const auto r = boost::math::tools::toms748_solve(
          f, ta, hi, g_prev[i], f_hi, [tol](double a, double b) { return std::fabs(b - a) <= tol; }, iters);
      hit = i;
      t_hit = r.second;
    }
    // Samples up to the event (or the step end).
    while (sampling && k_sample <= k_last && sampleTime(k_sample) <= t_hit) {
      const double ts = sampleTime(k_sample);
      stepper.calc_state(ts, xs);
      unpack(xs);
      evalDynamics(ts);
      record(ts);
      ++k_sample;
    }
    if (hit) {
      t = t_hit;
      stepper.calc_state(t, xs);
      unpack(xs);
      evalDynamics(t);
      const Guard gd = guards_[*hit];
      if (isFault(gd)) {
        const int contact = (gd.kind == GuardKind::normal_force || gd.kind == GuardKind::friction_pos ||
                             gd.kind == GuardKind::friction_neg || gd.kind == GuardKind::zmp_front || gd.kind == GuardKind::zmp_back)
                                ? active_[static_cast<std::size_t>(gd.a)].contact
                                : -1;
        const int idx = gd.kind == GuardKind::below_ground ? parts_[static_cast<std::size_t>(gd.a)].id : gd.a;
        fault(t, faultOf(gd), describe(gd), contact, idx);
        break;
      }
      if (gd.kind == GuardKind::stop) {
        res_.stopped = true;
        res_.status = HybridStatus::completed;
        res_.t_final = t;
        stopped_ = true;
        break;
      }
      bool ok = true;
      if (gd.kind == GuardKind::touch_down) ok = touchDown(t, gd.a);
      else if (gd.kind == GuardKind::normal_force) {
        const ActiveContact released = active_[static_cast<std::size_t>(gd.a)];
        ok = release(t, static_cast<std::size_t>(gd.a), "its normal force reached zero") && separates(t, released);
      }
      if (ok) ok = settle(t, false);
      if (!ok) break;
      restart();
      continue;
    }
    t = tb;
    stepper.calc_state(tb, xs);  // xs was reused by the root finding and the samples
    unpack(xs);
    // Re-arm released contacts once clear of the ground.
    bool rearmed = false;
    for (const Guard& gd : guards_)
      if (gd.kind == GuardKind::touch_down && !armed_[static_cast<std::size_t>(gd.a)]) {
        const double h = guardValue(gd) - kArmHeight;
        if (h > kArmHeight) {
          armed_[static_cast<std::size_t>(gd.a)] = true;
          rearmed = true;
        }
      }
    if (past_end) break;
    if (constraintDrift() > opt_.projection_tolerance) {
      project(t);
      restart();
      continue;
    }
    if (rearmed && !evalGuards(t, xs, g_cur)) {
      fault(t, FaultReason::dynamics_singular, "constrained dynamics failed at a step end");
      break;
    }
    g_prev.swap(g_cur);
  }

  if (!stopped_) {
    res_.status = HybridStatus::completed;
    res_.t_final = std::min(t, opt_.t_end);
  }
  res_.q = q_;
  res_.qd = qd_;
  res_.active = ids_;
  res_.mode = modeOf(ids_.size());
  return std::move(res_);
}

}  // namespace

HybridResult simulateHybrid(const Model& model, const common::Ground& ground, const HybridInitialState& x0,
                            const Controller& controller, const HybridOptions& options) {
  Simulator sim(model, ground, controller, options);
  return sim.run(x0);
}

}  // namespace slipstep::multibody
