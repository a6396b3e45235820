#include "slipstep/execution/robots/guo4.hpp"
#include "loop/phase_loop.hpp"
#include "loop/report.hpp"
#include "plants/home_plant.hpp"
#include "robots/envelope.hpp"
#include "robots/robots.hpp"
#include "robots/guo4/guo4_sole.hpp"
#include "slipstep/terrain/ground.hpp"

#include "slipstep/multibody/kinematics.hpp"
#include "slipstep/execution/robots/guo4_gait_library.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace slipstep::execution::guo4 {

namespace {

// The take-off state has the sole on the ground; each flight starts it this much above so
// that the simulator does not read the first instant as a touch-down (m; 10 um: the relaxed
// sole's toe, 0.25 m ahead, dips 0.1 um for a 0.4 urad tilt of the levelled foot).
constexpr double kLift = 1e-5;
// A touch-down earlier than this fraction of the gait's flight is a scuff, not the landing.
constexpr double kEarliestTouchdown = 0.3;
// Flights longer than this many times the gait's flight (plus kFlightSlack) have missed the ground.
constexpr double kLatestTouchdown = 1.6;
constexpr double kFlightSlack = 0.05;  // s
// Stance samples whose normal force is below this fraction of the weight have no meaningful
// centre of pressure (the ZMP margin skips them).
constexpr double kZmpForceFraction = 0.01;

double roundTo(double v, double grid) { return (grid > 0.0 ? std::round(v / grid) * grid : v) + 0.0; }  // + 0: no -0

// The link whose joint is velocity index dof (0 when none).
int linkOfDof(const multibody::Model& m, int dof) {
  for (int l = 0; l < m.numLinks(); ++l)
    if (m.jointDof(l) == dof) return l;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Gait cache: the gait is a function of the model, the rounded command and the settings only,
// so a cached gait is exactly what a new optimisation would return. Single shooting from a cold
// start fails for many commands (measured at 0.5 m/s: Ls 0.22 and 0.28 m cold; warm started
// from the nominal gait 0.19-0.25 m solve), so every command other than the nominal one
// (Ls 0.25 m, h 0, its own speed) is warm started from the nominal gait of its speed, itself
// solved cold, and solved cold only when that fails. Never from whichever neighbour happens to
// be cached: the gait (and every report) would then depend on the history of the process.
// A gait the settings' library holds (guo4_gait_library.hpp) is rebuilt from its stored torques
// instead: the same gait bit for bit, without the optimisation (and not counted as optimised).
// The in-memory key (keyOf) is the cache's own; the library's key (gaitKey) is exact and
// covers the whole model and every option, since a stored gait outlives the process.
class GaitCache {
 public:
  std::shared_ptr<const Gait> get(const multibody::Model& model, const Command& c, const ExecutorSettings& s,
                                  bool* optimised) {
    const std::string key = keyOf(model, c, s);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      const auto it = gaits_.find(key);
      if (it != gaits_.end()) {
        if (optimised) *optimised = false;
        return it->second.gait;
      }
    }
    const GaitParams p = gaitParams(c, s);
    const ShootingOptions cold = executorShooting(s);
    const std::string library_key = gaitKey(model, p, cold);
    if (s.gait_library)
      if (const GaitDecisions* stored = s.gait_library->find(library_key)) {
        if (optimised) *optimised = false;
        return insert(key, library_key, std::make_shared<const Gait>(rebuildGait(model, p, cold, *stored)));
      }
    const Command nominal{GaitParams{}.step_length, 0.0, c.speed};
    std::shared_ptr<const Gait> gait;
    if (keyOf(model, nominal, s) == key) {
      gait = std::make_shared<const Gait>(optimiseGait(model, p, cold));
    } else {
      const std::shared_ptr<const Gait> anchor = get(model, nominal, s, nullptr);
      ShootingOptions warm = cold;
      if (anchor->flight.ok) warm.flight_start = anchor->flight.torques;
      if (anchor->stance.ok) warm.stance_start = anchor->stance.torques;
      Gait g = optimiseGait(model, p, warm);
      if (!g.ok()) {
        Gait g2 = optimiseGait(model, p, cold);
        if (g2.ok()) g = std::move(g2);
      }
      gait = std::make_shared<const Gait>(std::move(g));
    }
    if (optimised) *optimised = true;
    return insert(key, library_key, std::move(gait));
  }

  // Every cached gait under its library key.
  GaitLibrary library() {
    GaitLibrary lib;
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [key, entry] : gaits_) lib.gaits.emplace(entry.library_key, gaitDecisions(*entry.gait));
    return lib;
  }

 private:
  struct Entry {
    std::shared_ptr<const Gait> gait;
    std::string library_key;
  };
  std::shared_ptr<const Gait> insert(const std::string& key, const std::string& library_key,
                                     std::shared_ptr<const Gait> gait) {
    const std::lock_guard<std::mutex> lock(mutex_);
    // A concurrent solve of the same key: first wins.
    return gaits_.emplace(key, Entry{std::move(gait), library_key}).first->second.gait;
  }

  static std::string keyOf(const multibody::Model& model, const Command& c, const ExecutorSettings& s) {
    std::ostringstream k;
    k.precision(12);
    k << model.nv() << '|' << model.totalMass() << '|' << model.gravity();
    for (int i = 0; i < model.numLinks(); ++i) {
      const multibody::LinkSpec& l = model.link(i);
      k << '|' << l.name << ':' << l.mass << ':' << l.inertia << ':' << l.tau_min << ':' << l.tau_max << ':' << l.q_min
        << ':' << l.q_max;
    }
    for (int i = 0; i < model.numContacts(); ++i) k << '|' << model.contact(i).front << ':' << model.contact(i).back;
    k << "|cmd " << c.step_length << ' ' << c.step_height << ' ' << c.speed << "|set " << s.sole_extension << ' '
      << s.flight_intervals << ' ' << s.stance_intervals << ' ' << s.zmp_margin << ' ' << s.liftoff_condition << "|to "
      << s.theta_to.transpose() << "|td " << s.theta_td.transpose();
    return k.str();
  }
  std::mutex mutex_;
  std::map<std::string, Entry> gaits_;
};

GaitCache& sharedCache() {
  static GaitCache c;
  return c;
}

// Linear interpolation of the optimised samples (t from the phase start) at time tau.
struct Reference {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qd;
  explicit Reference(const std::vector<Sample>& samples) {
    for (const Sample& s : samples) {
      if (!t.empty() && s.t <= t.back()) continue;  // interval boundaries are sampled twice
      t.push_back(s.t);
      q.push_back(s.q);
      qd.push_back(s.qd);
    }
  }
  void at(double tau, Eigen::VectorXd& qr, Eigen::VectorXd& qdr) const {
    if (t.empty()) return;
    if (tau <= t.front()) {
      qr = q.front();
      qdr = qd.front();
      return;
    }
    if (tau >= t.back()) {
      qr = q.back();
      qdr = qd.back();
      return;
    }
    const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tau) - t.begin());
    const double w = (tau - t[k - 1]) / (t[k] - t[k - 1]);
    qr = (1.0 - w) * q[k - 1] + w * q[k];
    qdr = (1.0 - w) * qd[k - 1] + w * qd[k];
  }
};

}  // namespace

bool isHopper(const multibody::Robot& robot) {
  const multibody::Model& m = robot.model;
  if (!m.floatingBase() || m.numLinks() != 4 || m.nu() != 3) return false;
  const int sole = m.contactIndex("sole");
  if (sole < 0 || m.contact(sole).type != multibody::ContactType::flat_foot) return false;
  return m.linkIndex("foot") == 0 && m.linkIndex("shank") >= 0 && m.linkIndex("thigh") >= 0 && m.linkIndex("trunk") >= 0 &&
         m.pointIndex("ankle") >= 0;
}

std::string supports(const multibody::Robot& robot) {
  if (!isHopper(robot))
    return "the 4-link executor drives the Guo hopper (floating foot root; links shank, thigh, trunk; flat-foot contact "
           "sole; point ankle; three actuated joints)";
  return "";
}

multibody::Model executionModel(const multibody::Model& robot, const ExecutorSettings& s) {
  if (!(s.sole_extension > 0.0)) return robot;
  multibody::ModelSpec spec = robot.spec();
  for (multibody::ContactSpec& c : spec.contacts)
    if (c.type == multibody::ContactType::flat_foot) {
      c.front += s.sole_extension;
      c.back += s.sole_extension;
    }
  return multibody::Model(spec);
}

GaitParams gaitParams(const Command& c, const ExecutorSettings& s) {
  GaitParams p;
  p.step_length = c.step_length;
  p.step_height = c.step_height;
  p.speed = c.speed;
  p.theta_to = s.theta_to;
  p.theta_td = s.theta_td;
  return p;
}

ExecutorSettings problemSettings(GaitProblem problem) {
  ExecutorSettings s;
  s.controller = Controller::gaits;  // the settings of a gait problem are the gaits'
  if (problem == GaitProblem::real_sole) return s;
  const GaitParams table2;
  s.theta_to = table2.theta_to;
  s.theta_td = table2.theta_td;
  s.zmp_margin = ShootingOptions{}.zmp_margin;
  s.liftoff_condition = problem == GaitProblem::paper;
  s.sole_extension = problem == GaitProblem::relaxed ? 0.1 : 0.0;
  return s;
}

std::string_view toString(GaitProblem problem) {
  switch (problem) {
    case GaitProblem::real_sole: return "real_sole";
    case GaitProblem::paper: return "paper";
    case GaitProblem::relaxed: return "relaxed";
  }
  return "?";
}

ShootingOptions executorShooting(const ExecutorSettings& s) {
  ShootingOptions o;
  o.flight_intervals = s.flight_intervals;
  o.stance_intervals = s.stance_intervals;
  o.substeps = 8;
  o.samples_per_interval = 4;
  o.stop = s.stop;
  o.angle_margin = 3e-3;
  o.restoration_iterations = 150;
  o.max_evaluations = 200;
  o.zmp_margin = s.zmp_margin;
  o.liftoff_constraint = s.liftoff_condition;
  return o;
}

std::shared_ptr<const Gait> gaitFor(const multibody::Model& model, const Command& command, const ExecutorSettings& s,
                                    bool* optimised) {
  return sharedCache().get(model, command, s, optimised);
}

GaitLibrary cachedGaits() { return sharedCache().library(); }

namespace {
// The gait's normal force at tau s into its stance (linear between the shooting samples).
double sampledNormalForce(const std::vector<Sample>& samples, double tau) {
  if (samples.empty()) return 0.0;
  if (tau <= samples.front().t) return std::max(0.0, samples.front().fy);
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (tau <= samples[i].t) {
      const Sample& a = samples[i - 1];
      const Sample& b = samples[i];
      const double w = b.t > a.t ? (tau - a.t) / (b.t - a.t) : 1.0;
      return std::max(0.0, a.fy + w * (b.fy - a.fy));
    }
  return std::max(0.0, samples.back().fy);
}
}  // namespace

multibody::Controller phaseController(const multibody::Model& model, std::shared_ptr<const Gait> gait, bool stance, double t0,
                              const ExecutorSettings& settings) {
  struct Ctx {
    multibody::Model model;
    multibody::Data data;
    std::shared_ptr<const Gait> gait;
    bool stance;
    double t0, kp, kd, level_kp, level_kd;
    double front = 0.0, back = 0.0, cop_margin = 0.0;
    Reference ref;
    std::vector<int> dofs;
    Eigen::Vector3d lo, hi;
    Eigen::VectorXd qr, qdr;
    Ctx(const multibody::Model& m, std::shared_ptr<const Gait> g, bool st, double t00, const ExecutorSettings& s)
        : model(m), data(model), gait(std::move(g)), stance(st), t0(t00), kp(s.kp), kd(s.kd),
          level_kp(ShootingOptions{}.level_kp), level_kd(ShootingOptions{}.level_kd),
          ref(st ? gait->stance.samples : gait->flight.samples), dofs(model.actuatedDofs().begin(), model.actuatedDofs().end()),
          qr(model.nv()), qdr(model.nv()) {
      const multibody::ContactSpec& sole = model.contact(model.contactIndex("sole"));
      front = sole.front;
      back = sole.back;
      cop_margin = s.cop_margin;
      for (int a = 0; a < 3; ++a) {
        const multibody::LinkSpec& l = model.link(linkOfDof(model, dofs[static_cast<std::size_t>(a)]));
        lo[a] = l.tau_min;
        hi[a] = l.tau_max;
      }
    }
  };
  auto ctx = std::make_shared<Ctx>(model, std::move(gait), stance, t0, settings);
  return [ctx](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, multibody::HybridMode, multibody::ContactSet,
               Eigen::Ref<Eigen::VectorXd> u) {
    Ctx& c = *ctx;
    const OptimisedPhase& ph = c.stance ? c.gait->stance : c.gait->flight;
    const double tau = t - c.t0;
    const auto k = static_cast<int>(
        std::clamp(std::floor(tau / ph.dt), 0.0, static_cast<double>(ph.torques.rows() - 1)));
    c.ref.at(tau, c.qr, c.qdr);
    Eigen::Vector3d uu = ph.torques.row(k).transpose();
    for (int a = c.stance ? 0 : 1; a < 3; ++a) {
      const int d = c.dofs[static_cast<std::size_t>(a)];
      uu[a] += c.kp * (c.qr[d] - q[d]) + c.kd * (c.qdr[d] - qd[d]);
    }
    if (!c.stance) uu = flightTorques(c.model, c.data, q, qd, uu[1], uu[2], c.level_kp, c.level_kd);
    for (int a = 0; a < 3; ++a) uu[a] = std::clamp(uu[a], c.lo[a], c.hi[a]);
    if (c.stance) {
      // The ankle torque is the ground's moment about the ankle (massless foot): tau = cop F_y.
      // Kept where the gait's normal force puts the centre of pressure inside the sole the gait
      // was optimised for (the real one unless relaxed), so the feedback does not tip the foot.
      const double fy = sampledNormalForce(ph.samples, tau);
      uu[0] = std::clamp(uu[0], -(c.back - c.cop_margin) * fy, (c.front - c.cop_margin) * fy);
    }
    u = uu;
  };
}

namespace {

// The 4-link's hooks of the phase loop: each step's commands become a gait (from the cache),
// whose flight and stance controllers run from the actual take-off and touch-down.
class Hooks final : public RobotHooks {
 public:
  Hooks(const multibody::Robot& robot, const ExecutorOptions& o, GaitCache& cache)
      : robot_(robot),
        sim_(executionModel(robot.model, o.guo)),
        gs_(o.guo),
        cache_(cache),
        data_(sim_),
        ankle_(sim_.pointIndex("ankle")),
        sole_(sim_.contactIndex("sole")) {
    sole_shape_ = realSole(robot.model);
  }

  [[nodiscard]] const multibody::Model& model() const override { return sim_; }

  // The commands of step i from the previous foothold, and their gait.
  std::string prepareStep(const StepEnv& env, ExecutedStep& s, ExecutionResult& r) override {
    const dynamics::Jump& planned = env.planned;
    if (env.i == 0) {
      // Step 0 starts in its gait's take-off state, Ls_0 (the SLIP step's apex-to-apex
      // distance) behind the first planned foothold.
      const dynamics::Jump& first = env.steps.front();
      const double ls0 = roundTo(first.next_apex.x - first.apex.x, gs_.step_length_grid);
      prev_ = Eigen::Vector2d(first.touchdown.foothold.x - ls0, 0.0);
      prev_.y() = env.terrain.groundHeight(prev_.x());
    }
    Command cmd;
    cmd.step_length = roundTo(planned.touchdown.foothold.x - prev_.x(), gs_.step_length_grid);
    cmd.step_height = roundTo(planned.touchdown.foothold.y - prev_.y(), gs_.step_height_grid);
    cmd.speed = roundTo(planned.apex.vx, gs_.speed_grid);
    s.correction.touchdown_corrected = env.o.correct_touchdown && env.i > 0;
    s.step_length_command = cmd.step_length;
    s.step_height_command = cmd.step_height;
    s.speed_command = cmd.speed;
    if (!(cmd.step_length > 0.0) || !(cmd.speed > 0.0))
      return "no forward gait for step length " + common::formatNumber(cmd.step_length) + " m at " +
             common::formatNumber(cmd.speed) + " m/s";
    bool optimised = false;
    gait_ = cache_.get(sim_, cmd, gs_, &optimised);
    if (optimised) ++r.gaits_optimised;
    s.gait_cost = gait_->flight.cost + gait_->stance.cost;
    if (!gait_->ok()) {
      const std::string why = !gait_->boundary.ok ? "boundary velocities: " + gait_->boundary.message
                              : !gait_->flight.ok ? "flight shooting: " + gait_->flight.message
                                                  : "stance shooting: " + gait_->stance.message;
      return "no gait for Ls = " + common::formatNumber(cmd.step_length) + " m, h = " +
             common::formatNumber(cmd.step_height) + " m, Vx = " + common::formatNumber(cmd.speed) + " m/s (" + why + ")";
    }
    return "";
  }

  [[nodiscard]] std::pair<Eigen::VectorXd, Eigen::VectorXd> startState(const StepEnv&) override {
    Eigen::VectorXd q = gait_->boundary.q_to;
    q[0] += prev_.x();
    q[1] += prev_.y() + kLift;
    return {std::move(q), gait_->boundary.qd_to};
  }

  // From the actual take-off to the first touch-down the simulator detects.
  FlightSetup flight(const StepEnv&, const SensorState& x, ExecutedStep&) override {
    const double T_fl = gait_->flight.duration;
    FlightSetup f;
    f.law = lawOf(phaseController(sim_, gait_, false, x.t, gs_));
    f.t_end = x.t + kLatestTouchdown * T_fl + kFlightSlack;
    const double t0 = x.t;
    f.check_touchdown = [t0, T_fl](double t_td) -> std::string {
      if (t_td - t0 < kEarliestTouchdown * T_fl)
        return "the foot met the ground " + common::formatNumber(t_td - t0, 3) + " s after take-off (a scuff, not the landing)";
      return "";
    };
    f.t_expected = x.t + T_fl;
    f.no_touchdown = "no touch-down within " + common::formatNumber(kLatestTouchdown) + " times the gait's flight";
    return f;
  }

  [[nodiscard]] int footholdPoint(const StepEnv&) const override { return ankle_; }

  void touchedDown(const StepEnv& env, const Eigen::Vector2d& foot, ExecutedStep& s) override {
    s.alpha_td_applied = s.alpha_td_achieved;  // the gait's posture; no angle is commanded
    s.correction.alpha_td_applied = s.alpha_td_achieved;
    // No part of the real sole on a forbidden stretch of the terrain either (the foothold, the
    // ankle, is checked against the options' intervals by the loop).
    if (soleOnForbidden(env.terrain, sole_shape_, foot.x())) s.foothold_forbidden = true;
  }

  // The sole held unilaterally for the gait's T_st from the actual touch-down.
  StanceSetup stance(const StepEnv&, const SensorState& x, const Eigen::Vector2d&, ExecutedStep&) override {
    StanceSetup st;
    st.law = lawOf(phaseController(sim_, gait_, true, x.t, gs_));
    st.contact = sole_;
    st.t_end = x.t + gait_->stance.duration;
    st.liftoff_reference = st.t_end;
    return st;
  }

  void tookOff(const StepEnv& env, const Eigen::Vector2d& foot, ExecutedStep& s) override {
    s.alpha_to_applied = s.alpha_to_achieved;
    s.correction.l_to_planned = env.planned.l_to;
    s.correction.l_to_applied = s.l_to_achieved;
    // The next step's commands start from the achieved foothold (the correction), or from the
    // planned one when the corrections are off.
    prev_ = env.o.correct_touchdown ? foot
                                    : Eigen::Vector2d(env.planned.touchdown.foothold.x, env.planned.touchdown.foothold.y);
  }

  // Release the sole: the next flight starts just above the ground.
  [[nodiscard]] Clearance clearance(const StepEnv&) const override { return Clearance{-1, 0.0, kLift}; }

  // The step's minimum normal force starts at its first stance sample, whichever phase has it.
  [[nodiscard]] bool firstForceSample(bool, bool previous, const ExecutedStep&) const override { return previous; }

  void accountForces(const StepEnv&, bool, const PlantSample& sm, ExecutedStep& s, ExecutionResult& r,
                     bool& first) override {
    accountSoleForces(sim_, sole_shape_, sm, s, r, first);
  }

  void figure(ExecutionResult& r, const SensorState& x, const char* event) override {
    r.figures.push_back(soleFigure(robot_, sim_, data_, sole_shape_, x, event));
  }

  [[nodiscard]] std::string forbiddenDetail() const override { return " or its sole touches a forbidden stretch"; }

 private:
  // The gait's controller as a torque law (the controller ignores the mode; it is the
  // simulator's, modeOf the closed contacts).
  static TorqueLaw lawOf(multibody::Controller c) {
    return [c = std::move(c)](const SensorView& x, Eigen::Ref<Eigen::VectorXd> u) {
      c(x.t, x.q, x.qd, multibody::modeOf(x.contacts.size()), x.contacts, u);
    };
  }

  const multibody::Robot& robot_;
  const multibody::Model sim_;
  const ExecutorSettings& gs_;
  GaitCache& cache_;
  multibody::Data data_;
  int ankle_ = -1, sole_ = -1;
  Sole sole_shape_;
  Eigen::Vector2d prev_ = Eigen::Vector2d::Zero();  // the previous foothold (m), the commands' origin
  std::shared_ptr<const Gait> gait_;             // the current step's gait
};

// The integrator options of the 4-link's simulation.
multibody::HybridOptions plantOptions(const ExecutorOptions& o) {
  multibody::HybridOptions h = phaseOptionsFor(o, 0.0);
  // The gait's friction coefficient (Table II) unless the options give one.
  h.mu = std::isfinite(o.mu) ? o.mu : GaitParams{}.mu;
  // Piecewise-constant torques: the step size must not jump over an interval.
  h.abs_tol = std::max(h.abs_tol, 1e-9);
  h.rel_tol = std::max(h.rel_tol, 1e-9);
  h.max_dt = std::min(h.max_dt, 2e-3);
  return h;
}

}  // namespace

Sole realSole(const multibody::Model& robot) {
  const multibody::ContactSpec& real = robot.contact(robot.contactIndex("sole"));
  return Sole{real.front, real.back};
}

void accountSoleForces(const multibody::Model& model, const Sole& sole, const PlantSample& sm, ExecutedStep& s,
                       ExecutionResult& r, bool& first) {
  const double weight = model.totalMass() * model.gravity();
  for (const multibody::ContactForce& f : sm.forces) {
    r.contact_path.push_back(ContactSample{s.index, sm.t, sm.q, sm.qd, sm.u, f.force_W, f.moment, f.cop_offset});
    const double fn = f.force_W.dot(f.normal_W);
    const double ft = std::abs(f.force_W.dot(f.sole_direction_W));
    if (first || fn < s.min_normal_force) s.min_normal_force = fn;
    first = false;
    if (fn > 1e-9) s.peak_friction_use = std::max(s.peak_friction_use, std::isfinite(f.friction_use) ? f.friction_use : ft / fn);
    if (fn > kZmpForceFraction * weight && std::isfinite(f.cop_offset)) {
      const double m = std::min(sole.front - f.cop_offset, f.cop_offset + sole.back);
      s.zmp_margin = std::isfinite(s.zmp_margin) ? std::min(s.zmp_margin, m) : m;
    }
  }
}

StickFigure soleFigure(const multibody::Robot& robot, const multibody::Model& model, multibody::Data& data, const Sole& sole,
                       const SensorState& x, const char* event) {
  StickFigure f = stickFigure(robot, model, data, x.q, x.t, event);
  // stickFigure left data's kinematics at q.
  const Eigen::Vector2d o = data.link_origin_W[0];
  const Eigen::Vector2d dir(std::cos(data.link_angle[0]), std::sin(data.link_angle[0]));
  if (!f.links.empty()) f.links[0] = {o - sole.back * dir, o + sole.front * dir};
  return f;
}

bool soleOnForbidden(const terrain::Terrain& terrain, const Sole& sole, double ankle_x) {
  for (const terrain::ForbiddenInterval& f : terrain.forbidden())
    if (ankle_x + sole.front >= f.from && ankle_x - sole.back <= f.to) return true;
  return false;
}

namespace {

class HopperExecutor final : public Executor {
 public:
  // Its default, the SLIP executor's; the gaits' reports say "guo_shooting".
  [[nodiscard]] std::string_view name() const override { return "guo_slip_synchronisation"; }
  [[nodiscard]] std::string_view robot() const override { return "guo4"; }
  [[nodiscard]] std::string_view summary() const override { return "the 4-link flat-foot hopper (Guo)"; }
  [[nodiscard]] std::string supports(const multibody::Robot& robot) const override { return guo4::supports(robot); }
  [[nodiscard]] PlanningEnvelope envelope(const multibody::Robot& robot) const override {
    PlanningEnvelope e = commonEnvelope(robot);
    applyFlatFootRule(robot, e);
    return e;
  }
  void validate(const ExecutorOptions& options) const override {
    const ExecutorSettings& s = options.guo;
    if (!(s.step_length_grid >= 0.0) || !(s.step_height_grid >= 0.0) || !(s.speed_grid >= 0.0))
      throw std::invalid_argument("guo: grids must be >= 0");
    if (!(s.sole_extension >= 0.0)) throw std::invalid_argument("guo.sole_extension: must be >= 0");
    if (!(s.zmp_margin >= 0.0)) throw std::invalid_argument("guo.zmp_margin: must be >= 0");
    if (!(s.cop_margin >= 0.0)) throw std::invalid_argument("guo.cop_margin: must be >= 0");
    if (!s.theta_to.allFinite() || !s.theta_td.allFinite())
      throw std::invalid_argument("guo.theta_to, guo.theta_td: must be finite");
    if (s.flight_intervals < 1 || s.stance_intervals < 1) throw std::invalid_argument("guo: intervals must be >= 1");
    if (!(s.kp >= 0.0) || !(s.kd >= 0.0)) throw std::invalid_argument("guo: kp and kd must be >= 0");
    if (!(s.trunk_time >= 0.0) || !std::isfinite(s.trunk_time)) throw std::invalid_argument("guo.trunk_time: must be >= 0 s");
    if (!(s.toe_pitch >= 0.0) || !(s.toe_pitch < 1.0)) throw std::invalid_argument("guo.toe_pitch: must be in [0, 1) rad");
  }
  // The relaxed model (the sole lengthened) is the simulated one.
  [[nodiscard]] std::unique_ptr<Plant> homePlant(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                                 const ExecutorOptions& options) const override {
    // The real sole: the relaxed one (sole_extension) only shapes the gaits the controller
    // optimises on its own model, not the robot that runs them, unless a study asks for it.
    multibody::Model m = options.guo.relaxed_plant ? executionModel(robot.model, options.guo) : robot.model;
    return std::make_unique<HomePlant>(HomePlantSetup{std::move(m), plantOptions(options)}, terrain);
  }
  [[nodiscard]] ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain,
                                        const dynamics::SlipParams& slip, const std::vector<dynamics::Jump>& steps,
                                        const ExecutorOptions& options, Plant& plant) const override {
    if (options.guo.controller == Controller::slip) return executeSlip(robot, terrain, slip, steps, options, plant);
    ExecutorOptions run_options = options;
    run_options.guo.stop = options.stop;  // the gait optimisation stops with the run
    const ExecutorSettings& s = run_options.guo;
    GaitCache local;
    Hooks hooks(robot, run_options, s.shared_cache ? sharedCache() : local);
    ExecutionResult r;
    r.executor = "guo_shooting";
    // What the gaits leave out of the paper's problem (Table II's postures are re-designed, not
    // relaxed: every constraint but (28) holds on the real sole).
    std::vector<std::string> left_out;
    if (s.sole_extension > 0.0)
      left_out.push_back("the sole lengthened by " + common::formatNumber(s.sole_extension) +
                         " m at toe and heel for the gait optimisation" +
                         (s.relaxed_plant ? " and, as a study (relaxed_plant), the internal plant: not a check of the robot"
                                          : " only (the plant runs the real sole)"));
    if (!s.liftoff_condition) left_out.emplace_back("no lift-off condition F_y(T_st) = 0 (28): the stance ends loaded");
    for (const std::string& part : left_out) r.relaxation += (r.relaxation.empty() ? "" : "; ") + part;
    return runPhases(hooks, plant, steps, run_options, terrain, slip, std::move(r));
  }
};

}  // namespace

const Executor& executor() {
  static const HopperExecutor e;
  return e;
}

ExecutionResult execute(const multibody::Robot& robot, const terrain::Terrain& terrain, const dynamics::SlipParams& slip,
                        const std::vector<dynamics::Jump>& steps, const ExecutorOptions& options) {
  const Executor& e = executor();
  const std::string why = e.supports(robot);
  if (!why.empty()) throw std::invalid_argument("model: " + why);
  if (steps.empty()) throw std::invalid_argument("steps: the plan has no steps to execute");
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!steps[i].ok() || !steps[i].stance) throw std::invalid_argument("steps[" + std::to_string(i) + "]: not a feasible jump");
  e.validate(options);
  const std::unique_ptr<Plant> plant = e.homePlant(robot, terrain, options);
  return e.execute(robot, terrain, slip, steps, options, *plant);
}

}  // namespace slipstep::execution::guo4
