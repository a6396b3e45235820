#include <slipstep/mujoco/plant.hpp>

#include <slipstep/common/format.hpp>
#include <slipstep/mujoco/mjcf.hpp>
#include <slipstep/multibody/data.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace slipstep::mujoco {

// Where each Model quantity lives in MuJoCo's arrays.
struct MujocoPlant::Maps {
  std::vector<int> qpos, qvel;  ///< per Model coordinate
  std::vector<int> actuator;    ///< per Model actuator (actuated joints in link order)
  std::vector<int> geom;        ///< per Model contact: its geom
  std::vector<int> contact_of;  ///< per MuJoCo geom: the Model contact it is, or -1
};

namespace {

int findId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("mujoco: the MJCF has no " + name);
  return id;
}

}  // namespace

MujocoPlant::MujocoPlant(const multibody::Robot& robot, const terrain::Terrain& terrain, PlantOptions options)
    : model_(robot.model),
      settings_(robot.mujoco),
      terrain_(terrain),
      options_(options),
      engine_(std::make_unique<Engine>(mjcf(robot, &terrain))),
      maps_(std::make_unique<Maps>()) {
  const mjModel* m = engine_->model();
  for (const std::string& name : mjcfJointNames(model_)) {
    const int j = findId(m, mjOBJ_JOINT, name);
    maps_->qpos.push_back(m->jnt_qposadr[j]);
    maps_->qvel.push_back(m->jnt_dofadr[j]);
  }
  for (const std::string& name : motorNames(model_)) maps_->actuator.push_back(findId(m, mjOBJ_ACTUATOR, name));
  maps_->contact_of.assign(static_cast<std::size_t>(m->ngeom), -1);
  for (int c = 0; c < model_.numContacts(); ++c) {
    const int g = findId(m, mjOBJ_GEOM, contactGeomName(model_, c));
    maps_->geom.push_back(g);
    maps_->contact_of[static_cast<std::size_t>(g)] = c;
  }
}

MujocoPlant::~MujocoPlant() = default;

double MujocoPlant::controlPeriod() const { return engine_->model()->opt.timestep; }

std::string MujocoPlant::description() const {
  const multibody::MujocoSettings& s = settings_;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "MuJoCo %s, %s, time step %g s, solref [%g, %g], solimp [%g, %g, %g, %g, %g], friction %g, %s cone, "
                "impratio %g",
                engineVersion().c_str(),
                s.integrator == multibody::MujocoSettings::Integrator::rk4 ? "RK4" : "Euler", s.timestep, s.solref_timeconst, s.solref_dampratio, s.solimp[0], s.solimp[1],
                s.solimp[2], s.solimp[3], s.solimp[4], s.friction, s.elliptic_cone ? "elliptic" : "pyramidal",
                s.impratio);
  return buf;
}

void MujocoPlant::reset(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const mjModel* m = engine_->model();
  mjData* d = engine_->data();
  mj_resetData(m, d);
  d->time = t;
  for (int i = 0; i < model_.nv(); ++i) {
    d->qpos[maps_->qpos[static_cast<std::size_t>(i)]] = q[i];
    d->qvel[maps_->qvel[static_cast<std::size_t>(i)]] = qd[i];
  }
  mj_forward(m, d);
}

void MujocoPlant::state(Eigen::VectorXd& q, Eigen::VectorXd& qd) const {
  const mjData* d = engine_->data();
  q.resize(model_.nv());
  qd.resize(model_.nv());
  for (int i = 0; i < model_.nv(); ++i) {
    q[i] = d->qpos[maps_->qpos[static_cast<std::size_t>(i)]];
    qd[i] = d->qvel[maps_->qvel[static_cast<std::size_t>(i)]];
  }
}

// The Model contacts whose geoms touch the ground in MuJoCo's current contact list.
std::vector<int> MujocoPlant::touching() const {
  const mjData* d = engine_->data();
  std::vector<int> out;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& k = d->contact[i];
    if (k.dist > 0.0) continue;  // within a margin, not touching
    for (const int g : {k.geom1, k.geom2}) {
      const int c = maps_->contact_of[static_cast<std::size_t>(g)];
      if (c >= 0 && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The force MuJoCo's constraint solver applied to each touching foot, summed over its contact
// points, as the Model reports one: in W on the robot, the moment about the contact's
// reference point, and for a flat foot the centre of pressure along the sole.
std::vector<multibody::ContactForce> MujocoPlant::contactForces(const Eigen::VectorXd& q,
                                                                const std::vector<int>& contacts) const {
  const mjModel* m = engine_->model();
  mjData* d = engine_->data();
  multibody::Data data(model_);
  multibody::forwardKinematics(model_, data, q);
  std::vector<multibody::ContactForce> out;
  for (const int c : contacts) {
    multibody::ContactForce f;
    f.contact = c;
    const multibody::ContactSpec& cs = model_.contact(c);
    f.reference_W = data.point_W[static_cast<std::size_t>(cs.point)];
    const double a = data.link_angle[static_cast<std::size_t>(model_.point(cs.point).link)] + cs.sole_angle;
    f.sole_direction_W = {std::cos(a), std::sin(a)};
    f.normal_W = cs.type == multibody::ContactType::flat_foot ? Eigen::Vector2d(-std::sin(a), std::cos(a))
                                                               : Eigen::Vector2d::UnitY();
    double normal_sum = 0.0;
    Eigen::Vector3d tangent_sum = Eigen::Vector3d::Zero();
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& k = d->contact[i];
      const bool robot_is_2 = k.geom2 == maps_->geom[static_cast<std::size_t>(c)];
      if (!robot_is_2 && k.geom1 != maps_->geom[static_cast<std::size_t>(c)]) continue;
      mjtNum local[6];
      mj_contactForce(m, d, i, local);
      // Each point's normal force along its own normal, its friction along its own tangents.
      normal_sum += local[0];
      for (int r = 1; r < 3; ++r)
        for (int col = 0; col < 3; ++col) tangent_sum[col] += k.frame[3 * r + col] * local[r];
      // The contact frame's rows are its normal (from geom1 to geom2) and two tangents; the
      // force is the one geom1 exerts on geom2.
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) w[col] += k.frame[3 * r + col] * local[r];
      if (!robot_is_2) w = -w;
      const Eigen::Vector2d F(w.x(), w.z()), at(k.pos[0], k.pos[2]);
      f.force_W += F;
      const Eigen::Vector2d r = at - f.reference_W;
      f.moment += r.x() * F.y() - r.y() * F.x();
    }
    if (normal_sum > 1e-9) f.friction_use = tangent_sum.norm() / normal_sum;
    if (cs.type == multibody::ContactType::flat_foot) {
      const double fn = f.force_W.dot(f.normal_W);
      f.cop_offset = fn > 0.0 ? f.moment / fn : std::nan("");
      f.cop_W = f.reference_W + f.sole_direction_W * (std::isfinite(f.cop_offset) ? f.cop_offset : 0.0);
    } else {
      f.cop_W = f.reference_W;
    }
    out.push_back(f);
  }
  return out;
}

execution::SensorState MujocoPlant::read() const {
  execution::SensorState s;
  s.t = engine_->data()->time;
  state(s.q, s.qd);
  s.contacts = touching();
  s.forces = contactForces(s.q, s.contacts);
  return s;
}

execution::PhaseReport MujocoPlant::run(const execution::TorqueLaw& law, const execution::PhaseRequest& request) {
  using execution::PhaseEnd;
  const mjModel* m = engine_->model();
  mjData* d = engine_->data();
  const double dt = m->opt.timestep;
  const bool rk4 = m->opt.integrator == mjINT_RK4;
  const double t0 = d->time;
  execution::PhaseReport rep;
  Eigen::VectorXd q, qd, u(model_.nu());
  std::vector<int> before = touching();
  double next_record = t0;
  double s_prev = 1.0;
  bool first = true;
  for (;;) {
    mj_step1(m, d);  // positions, velocities and collisions of the current state
    state(q, qd);
    const std::vector<int> now = touching();
    for (const int c : now)
      if (std::find(before.begin(), before.end(), c) == before.end())
        rep.events.push_back(execution::PlantEvent{execution::PlantEventKind::touch_down, d->time, c, 0.0});
    for (const int c : before)
      if (std::find(now.begin(), now.end(), c) == now.end())
        rep.events.push_back(execution::PlantEvent{execution::PlantEventKind::lift_off, d->time, c, 0.0});
    before = now;
    if (request.end_on == execution::EndOn::first_touchdown && !first) {
      const auto td = std::find_if(rep.events.begin(), rep.events.end(), [](const execution::PlantEvent& e) {
        return e.kind == execution::PlantEventKind::touch_down;
      });
      if (td != rep.events.end()) {
        rep.end = PhaseEnd::touchdown;
        rep.touchdown = *td;
        rep.events.erase(td + 1, rep.events.end());
        break;
      }
    }
    if (request.end_on == execution::EndOn::liftoff && !first) {
      const auto lo = std::find_if(rep.events.begin(), rep.events.end(), [&](const execution::PlantEvent& e) {
        return e.kind == execution::PlantEventKind::lift_off && e.t >= request.liftoff_after &&
               std::find(request.closed_at_start.begin(), request.closed_at_start.end(), e.contact) !=
                   request.closed_at_start.end();
      });
      if (lo != rep.events.end()) {
        rep.end = PhaseEnd::liftoff;
        rep.liftoff = *lo;
        rep.events.erase(lo + 1, rep.events.end());
        break;
      }
    }
    if (request.stop) {
      const double s = request.stop(d->time, q, qd);
      if (!first && s_prev >= 0.0 && s < 0.0) {
        rep.end = PhaseEnd::stopped;
        break;
      }
      s_prev = s;
    }
    if (d->time >= request.t_end - 0.5 * dt) {
      rep.end = PhaseEnd::horizon;
      break;
    }
    if (d->time - t0 > options_.max_phase_time) {
      rep.end = PhaseEnd::fault;
      rep.fault = multibody::FaultReason::integration_failure;
      rep.message = "the phase ran longer than " + std::to_string(options_.max_phase_time) + " s";
      break;
    }
    u.setZero();
    law(execution::SensorView{d->time, q, qd, multibody::ContactSet(now)}, u);
    // MuJoCo would zero such controls and warn (mjMAXVAL): the run stops instead.
    if (!u.allFinite() || u.cwiseAbs().maxCoeff() > mjMAXVAL) {
      rep.end = PhaseEnd::fault;
      rep.fault = multibody::FaultReason::dynamics_singular;
      rep.message = "the controller's torque is not finite or beyond MuJoCo's bound (1e10) at t = " +
                    common::formatNumber(d->time, 6) + " s";
      rep.samples.push_back(execution::PlantSample{d->time, q, qd, u, now, contactForces(q, now)});
      break;
    }
    for (int a = 0; a < model_.nu(); ++a) d->ctrl[maps_->actuator[static_cast<std::size_t>(a)]] = u[a];
    const double t = d->time;
    const bool record = t >= next_record - 1e-12;
    std::vector<multibody::ContactForce> forces;  // of this state's contacts, before the integration
    if (rk4) {
      // mj_step's RK4 path with the control of this state: the forward dynamics of the
      // state mj_step1 evaluated (its first stage), then three more stages, each with its
      // own collisions and constraint solve, the control held. The stages overwrite the
      // contacts and their forces, so this state's are read first.
      mj_forwardSkip(m, d, mjSTAGE_VEL, 0);
      mj_checkAcc(m, d);
      if (record) forces = contactForces(q, now);
      mj_RungeKutta(m, d, 4);
    } else {
      mj_step2(m, d);  // the constraint solve for this state's contacts, then the integration
      if (record) forces = contactForces(q, now);
    }
    if (record) {
      rep.samples.push_back(execution::PlantSample{t, q, qd, u, now, std::move(forces)});
      if (options_.record_dt > 0.0) next_record = t0 + std::ceil((t - t0) / options_.record_dt + 1e-9) * options_.record_dt;
      else next_record = request.t_end + 1.0;
    }
    const bool bad = d->warning[mjWARN_BADQPOS].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
                     d->warning[mjWARN_BADQACC].number > 0;
    if (bad || !std::isfinite(d->qpos[0])) {
      // MuJoCo has reset the state (its reaction to a bad acceleration): the run ends at the
      // step that went wrong, in the state before it.
      rep.end = PhaseEnd::fault;
      rep.fault = multibody::FaultReason::integration_failure;
      rep.message = "MuJoCo: the positions, velocities or accelerations became non-finite or too large in the step from t = " +
                    common::formatNumber(t, 6) + " s";
      for (const int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC}) d->warning[w].number = 0;
      d->time = t;
      for (int i = 0; i < model_.nv(); ++i) {
        d->qpos[maps_->qpos[static_cast<std::size_t>(i)]] = q[i];
        d->qvel[maps_->qvel[static_cast<std::size_t>(i)]] = qd[i];
      }
      break;
    }
    first = false;
  }
  rep.t = d->time;
  mj_forward(m, d);  // contacts and their forces consistent with the final state (for read())
  if (rep.samples.empty() || rep.samples.back().t < rep.t - 1e-12) {
    state(q, qd);
    u.setZero();
    const std::vector<int> now = touching();
    law(execution::SensorView{d->time, q, qd, multibody::ContactSet(now)}, u);
    rep.samples.push_back(execution::PlantSample{rep.t, q, qd, u, now, contactForces(q, now)});
  }
  return rep;
}

execution::PlantInfo MujocoPlant::info() const {
  const multibody::MujocoSettings& s = settings_;
  execution::PlantInfo i;
  i.engine = "mujoco";
  i.version = engineVersion();
  i.time_step = engine_->model()->opt.timestep;
  const auto num = [&i](std::string name, std::vector<double> v) {
    i.parameters.push_back(execution::PlantParameter{std::move(name), std::move(v), ""});
  };
  num("solref", {s.solref_timeconst, s.solref_dampratio});
  num("solimp", {s.solimp[0], s.solimp[1], s.solimp[2], s.solimp[3], s.solimp[4]});
  num("friction", {s.friction});
  i.parameters.push_back(execution::PlantParameter{"cone", {}, s.elliptic_cone ? "elliptic" : "pyramidal"});
  num("impratio", {s.impratio});
  num("foot_radius", {s.foot_radius});
  i.parameters.push_back(execution::PlantParameter{
      "integrator", {},
      s.integrator == multibody::MujocoSettings::Integrator::rk4 ? "RK4, torques held for one step"
                                                                  : "Euler (MuJoCo's default), torques held for one step"});
  return i;
}

void MujocoPlant::clearGround(const execution::Clearance&) {}  // MuJoCo's contacts end on their own

}  // namespace slipstep::mujoco
