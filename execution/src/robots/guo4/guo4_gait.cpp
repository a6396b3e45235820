#include "slipstep/execution/robots/guo4_gait.hpp"

#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace slipstep::execution::guo4 {
namespace {

// Link and contact indices of the guo4 document, looked up by name once.
struct DecisionIndex {
  int foot = -1, shank = -1, thigh = -1, trunk = -1, sole = -1, ankle_point = -1;
  int ankle_dof = -1;  // velocity index of the ankle joint (shank's joint)
  explicit DecisionIndex(const multibody::Model& model)
      : foot(model.linkIndex("foot")),
        shank(model.linkIndex("shank")),
        thigh(model.linkIndex("thigh")),
        trunk(model.linkIndex("trunk")),
        sole(model.contactIndex("sole")),
        ankle_point(model.pointIndex("ankle")) {
    if (foot != 0 || shank < 0 || thigh < 0 || trunk < 0 || sole < 0 || ankle_point < 0 || !model.floatingBase() ||
        model.nu() != 3)
      throw std::invalid_argument("model: not the Guo 4-link hopper (floating foot root; links shank, thigh, trunk; contact sole; point ankle)");
    ankle_dof = model.jointDof(shank);
  }
};

std::string nloptMessage(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol reached";
    case NLOPT_XTOL_REACHED: return "xtol reached";
    case NLOPT_MAXEVAL_REACHED: return "maxeval reached";
    case NLOPT_MAXTIME_REACHED: return "maxtime reached";
    case NLOPT_FAILURE: return "failure";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_FORCED_STOP: return "forced stop";
    default: return "nlopt code " + std::to_string(static_cast<int>(r));
  }
}

// ---------------------------------------------------------------------------------------------
// Static optimisation (section III.A.4): x = [Thetadot_to; Thetadot_td] (paper order).
struct BoundaryProblem {
  Eigen::Matrix3d D_to, D_td;              // Omega_rot = 1/2 x' D x
  Eigen::Matrix<double, 2, 3> A_to, A_td;  // CoM velocity relative to the foot
  Eigen::RowVector3d g_to, g_td;           // angular momentum about the CoM
  Eigen::Vector2d b_to, b_td;              // right-hand sides
  double gamma = 0.3;
};

double boundaryObjective(unsigned n, const double* x, double* grad, void* data) {
  const auto& p = *static_cast<const BoundaryProblem*>(data);
  assert(n == 6);
  (void)n;
  const Eigen::Map<const Eigen::Vector3d> xt(x), xd(x + 3);
  const Eigen::Vector3d gt = p.D_to * xt, gd = p.D_td * xd;
  if (grad != nullptr) {
    for (int i = 0; i < 3; ++i) {
      grad[i] = p.gamma * gt[i];
      grad[3 + i] = (1.0 - p.gamma) * gd[i];
    }
  }
  return 0.5 * p.gamma * xt.dot(gt) + 0.5 * (1.0 - p.gamma) * xd.dot(gd);
}

void boundaryConstraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const auto& p = *static_cast<const BoundaryProblem*>(data);
  assert(m == 5 && n == 6);
  (void)m;
  (void)n;
  const Eigen::Map<const Eigen::Vector3d> xt(x), xd(x + 3);
  const Eigen::Vector2d ct = p.A_to * xt - p.b_to, cd = p.A_td * xd - p.b_td;
  result[0] = ct[0];
  result[1] = ct[1];
  result[2] = cd[0];
  result[3] = cd[1];
  result[4] = p.g_to.dot(xt) - p.g_td.dot(xd);
  if (grad != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 5, 6, Eigen::RowMajor>> G(grad);
    G.setZero();
    G.block<2, 3>(0, 0) = p.A_to;
    G.block<2, 3>(2, 3) = p.A_td;
    G.block<1, 3>(4, 0) = p.g_to;
    G.block<1, 3>(4, 3) = -p.g_td;
  }
}

// Linear maps of Thetadot (foot at rest) at configuration q.
void linearMaps(const multibody::Model& model, const Eigen::VectorXd& q, Eigen::Matrix3d& D, Eigen::Matrix<double, 2, 3>& A,
                Eigen::RowVector3d& g) {
  multibody::Data data(model);
  std::array<double, 3> om{};
  for (int j = 0; j < 3; ++j) {
    const Eigen::VectorXd qd = velocityOf(model, Eigen::Vector3d::Unit(j), Eigen::Vector2d::Zero());
    A.col(j) = centerOfMassVelocity(model, data, q, qd);
    g[j] = angularMomentumAboutCom(model, data, q, qd);
    om[static_cast<std::size_t>(j)] = rotationalEnergy(model, q, qd);
    D(j, j) = 2.0 * om[static_cast<std::size_t>(j)];
  }
  for (int j = 0; j < 3; ++j)
    for (int k = j + 1; k < 3; ++k) {
      const Eigen::VectorXd qd =
          velocityOf(model, Eigen::Vector3d::Unit(j) + Eigen::Vector3d::Unit(k), Eigen::Vector2d::Zero());
      D(j, k) = D(k, j) = rotationalEnergy(model, q, qd) - om[static_cast<std::size_t>(j)] - om[static_cast<std::size_t>(k)];
    }
}

// ---------------------------------------------------------------------------------------------
// Direct single shooting of one phase.
enum class Phase { flight, stance };

using OdeState = std::vector<double>;  // q (nv), qd (nv), 1/2 int |u|^2, positive work, absolute work

struct Outcome {
  std::vector<double> eq, ineq;
  double energy = 0.0, work = 0.0, absolute_work = 0.0;
  Eigen::VectorXd q_end, qd_end;
  std::vector<Sample> samples;
  bool finite = true;
};

class Shooter {
 public:
  Shooter(const multibody::Model& model, const GaitParams& params, const ShootingOptions& opt, Phase phase,
          Eigen::VectorXd q0, Eigen::VectorXd qd0, double duration, Eigen::Vector3d theta_end,
          Eigen::Vector3d thetadot_end)
      : model_(model),
        idx_(model),
        params_(params),
        opt_(opt),
        phase_(phase),
        data_(model),
        B_(model.actuationMatrix()),
        q0_(std::move(q0)),
        qd0_(std::move(qd0)),
        duration_(duration),
        theta_end_(std::move(theta_end)),
        thetadot_end_(std::move(thetadot_end)) {
    n_int_ = phase == Phase::flight ? opt.flight_intervals : opt.stance_intervals;
    per_ = phase == Phase::flight && opt.flight_model == FlightModel::physical ? 2 : 3;
    dt_ = duration_ / n_int_;
    active_[0] = idx_.sole;
    const multibody::LinkSpec& ank = model.link(idx_.shank);
    const multibody::LinkSpec& kn = model.link(idx_.thigh);
    lim_ = {ank.q_min + opt.angle_margin, ank.q_max - opt.angle_margin, kn.q_min + opt.angle_margin,
            kn.q_max - opt.angle_margin, params.theta1_min + opt.angle_margin, params.theta1_max - opt.angle_margin};
    weight_ = model.totalMass() * model.gravity();
  }

  [[nodiscard]] int numVariables() const { return n_int_ * per_; }
  [[nodiscard]] int intervals() const { return n_int_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] int variablesPerInterval() const { return per_; }

  // Decision vector -> torques of interval k (actuated order: ankle, knee, hip).
  [[nodiscard]] Eigen::Vector3d torque(const double* x, int k) const {
    if (per_ == 2) return {0.0, x[2 * k], x[2 * k + 1]};
    return {x[3 * k], x[3 * k + 1], x[3 * k + 2]};
  }

  // Accelerations and the applied torques (flight: ankle from the levelling law, or the
  // paper's foot held level); in the stance also the ground force (fx, fy, moment about the
  // ankle) into stance_force_.
  void dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::Vector3d& u_dec,
                Eigen::VectorXd& qdd, Eigen::Vector3d& u) {
    u = u_dec;
    if (phase_ == Phase::flight) {
      if (opt_.flight_model == FlightModel::physical)
        levelledFlight(model_, data_, B_, idx_.ankle_dof, opt_.level_kp, opt_.level_kd, q, qd, u, qdd);
      else
        heldLevelFlight(q, qd, u, qdd);
    } else if (std::isfinite(opt_.stance_coriolis_limit)) {
      const StanceDynamics sd = paperStanceDynamics(model_, data_, q, qd, u, opt_.stance_coriolis_limit);
      qdd = sd.qdd;
      stance_force_ = {sd.force_W[0], sd.force_W[1], sd.moment};
    } else {
      constrainedForwardDynamics(model_, data_, q, qd, B_ * u, std::span<const int>(active_.data(), 1));
      qdd = data_.qdd;
      const multibody::ContactForce& f = data_.contact_forces.front();
      stance_force_ = {f.force_W[0], f.force_W[1], f.moment};
    }
  }

  // The paper's flight: all three torques given, the foot's angle held by an external torque
  // lambda on the foot's (root) rotation, M qdd + h = B u + e_foot lambda with
  // thetadd_foot = -kp theta_f - kd thetadot_f (0 on the exact level path).
  void heldLevelFlight(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::Vector3d& u, Eigen::VectorXd& qdd) {
    const Eigen::MatrixXd& M = crba(model_, data_, q);
    const Eigen::VectorXd& h = nonLinearEffects(model_, data_, q, qd);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(M);
    const Eigen::VectorXd a0 = ldlt.solve(B_ * u - h);
    const Eigen::VectorXd e = ldlt.solve(Eigen::VectorXd::Unit(model_.nv(), 2));
    const double desired = -opt_.level_kp * q[2] - opt_.level_kd * qd[2];
    qdd = a0 + ((desired - a0[2]) / e[2]) * e;
  }

  // The flight's computed-torque foot levelling: u[0] (ankle) such that thetadd_foot = -kp th - kd thd.
  static void levelledFlight(const multibody::Model& model, multibody::Data& data, const Eigen::MatrixXd& B, int ankle_dof, double kp,
                             double kd, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::Vector3d& u,
                             Eigen::VectorXd& qdd) {
    const Eigen::MatrixXd M = crba(model, data, q);
    const Eigen::VectorXd h = nonLinearEffects(model, data, q, qd);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(M);
    u[0] = 0.0;
    const Eigen::VectorXd a0 = ldlt.solve(B * u - h);
    const Eigen::VectorXd e = ldlt.solve(Eigen::VectorXd::Unit(model.nv(), ankle_dof));
    const double desired = -kp * q[2] - kd * qd[2];
    u[0] = (desired - a0[2]) / e[2];
    qdd = a0 + u[0] * e;
  }

  Outcome simulate(const double* x) {
    Outcome out;
    const int nv = model_.nv();
    OdeState y(static_cast<std::size_t>(2 * nv + 3), 0.0);
    for (int i = 0; i < nv; ++i) {
      y[static_cast<std::size_t>(i)] = q0_[i];
      y[static_cast<std::size_t>(nv + i)] = qd0_[i];
    }
    Eigen::Vector3d u_dec;
    Eigen::VectorXd q(nv), qd(nv), qdd(nv);
    Eigen::Vector3d u;
    auto rhs = [&](const OdeState& s, OdeState& ds, double /*t*/) {
      for (int i = 0; i < nv; ++i) {
        q[i] = s[static_cast<std::size_t>(i)];
        qd[i] = s[static_cast<std::size_t>(nv + i)];
      }
      dynamics(q, qd, u_dec, qdd, u);
      for (int i = 0; i < nv; ++i) {
        ds[static_cast<std::size_t>(i)] = qd[i];
        ds[static_cast<std::size_t>(nv + i)] = qdd[i];
      }
      ds[static_cast<std::size_t>(2 * nv)] = 0.5 * u.squaredNorm();
      double w = 0.0, w_abs = 0.0;
      const auto& dofs = model_.actuatedDofs();
      for (int a = 0; a < 3; ++a) {
        const double power = u[a] * qd[dofs[static_cast<std::size_t>(a)]];
        w += std::max(0.0, power);
        w_abs += std::abs(power);
      }
      ds[static_cast<std::size_t>(2 * nv + 1)] = w;
      ds[static_cast<std::size_t>(2 * nv + 2)] = w_abs;
    };
    boost::numeric::odeint::runge_kutta4<OdeState> stepper;
    const int S = opt_.substeps;
    const double h = dt_ / S;
    const int stride = std::max(1, S / std::max(1, opt_.samples_per_interval));
    double t = 0.0;
    for (int k = 0; k < n_int_; ++k) {
      u_dec = torque(x, k);
      for (int j = 0; j <= S; ++j) {
        if (j % stride == 0 || j == S) pathConstraints(y, u_dec, k, j, S, t, out);
        if (j == S) break;
        stepper.do_step(rhs, y, t, h);
        t += h;
      }
      t = (k + 1) * dt_;
    }
    out.q_end.resize(nv);
    out.qd_end.resize(nv);
    for (int i = 0; i < nv; ++i) {
      out.q_end[i] = y[static_cast<std::size_t>(i)];
      out.qd_end[i] = y[static_cast<std::size_t>(nv + i)];
    }
    out.energy = y[static_cast<std::size_t>(2 * nv)];
    out.work = y[static_cast<std::size_t>(2 * nv + 1)];
    out.absolute_work = y[static_cast<std::size_t>(2 * nv + 2)];
    // Terminal equalities.
    const Eigen::Vector3d th = thetaOf(model_, out.q_end);
    for (int i = 0; i < 3; ++i) out.eq.push_back(th[i] - theta_end_[i]);
    if (phase_ == Phase::flight) {
      const Eigen::Vector2d vf = pointVelocity(model_, data_, out.q_end, out.qd_end, idx_.ankle_point);
      const Eigen::Vector2d vg = centerOfMassVelocity(model_, data_, out.q_end, out.qd_end);
      out.eq.push_back(vf[0] - params_.kx * vg[0]);
      out.eq.push_back(vf[1] - params_.ky * vg[1]);
    } else {
      const Eigen::Vector3d thd = thetadotOf(model_, out.qd_end);
      for (int i = 0; i < 3; ++i) out.eq.push_back(thd[i] - thetadot_end_[i]);
      if (opt_.liftoff_constraint) out.eq.push_back(out.samples.back().fy / weight_);  // (28), last interval's torques
    }
    for (const double v : out.eq) out.finite = out.finite && std::isfinite(v);
    for (const double v : out.ineq) out.finite = out.finite && std::isfinite(v);
    return out;
  }

 private:
  void pathConstraints(const OdeState& y, const Eigen::Vector3d& u_dec, int k, int j, int S, double t, Outcome& out) {
    const int nv = model_.nv();
    Sample s;
    s.t = t;
    s.q = Eigen::Map<const Eigen::VectorXd>(y.data(), nv);
    s.qd = Eigen::Map<const Eigen::VectorXd>(y.data() + nv, nv);
    Eigen::VectorXd qdd(nv);
    dynamics(s.q, s.qd, u_dec, qdd, s.u);
    auto& c = out.ineq;
    // Joint ranges (Table I): ankle q (= theta3 with the foot flat), knee alpha, trunk theta1.
    const double qa = s.q[idx_.ankle_dof], qk = s.q[model_.jointDof(idx_.thigh)];
    const double th1 = thetaOf(model_, s.q)[0];
    c.push_back(lim_[0] - qa);
    c.push_back(qa - lim_[1]);
    c.push_back(lim_[2] - qk);
    c.push_back(qk - lim_[3]);
    c.push_back(lim_[4] - th1);
    c.push_back(th1 - lim_[5]);
    if (phase_ == Phase::flight) {
      // The foot stays above the ground between take-off and touch-down (sole level: ankle height).
      const bool boundary = (k == 0 && j == 0) || (k == n_int_ - 1 && j == S);
      if (!boundary) c.push_back(std::min(0.0, params_.step_height) - s.q[1]);
      if (k == 0 && j == 0) {
        // The sole leaves the ground at rest: its upward acceleration at take-off must be >= 0,
        // or it dips below the ground before the first sample.
        Eigen::MatrixXd Jf(2, nv);
        pointJacobian(model_, data_, s.q, idx_.ankle_point, Jf);
        const double ydd = (Jf * qdd)[1] + pointJdotQd(model_, data_, s.q, s.qd, idx_.ankle_point)[1];
        c.push_back(-ydd / model_.gravity());
      }
    } else {
      const double moment = stance_force_[2];
      s.fx = stance_force_[0];
      s.fy = stance_force_[1];
      s.zmp = s.fy > 1e-9 ? moment / s.fy : std::numeric_limits<double>::quiet_NaN();
      const double fymax = params_.fy_max_factor * weight_;
      const double mu = params_.mu - opt_.mu_margin;
      const multibody::ContactSpec& cs = model_.contact(idx_.sole);
      const double front = cs.front - opt_.zmp_margin, back = cs.back - opt_.zmp_margin;
      // At t = T_st, F_y = 0 by (28), where friction and ZMP read 0 <= 0 (F_x = 0 and zero ankle
      // moment exactly): they are imposed up to the last sample before the end.
      const bool last = k == n_int_ - 1 && j == S && opt_.liftoff_constraint;
      c.push_back(-s.fy / weight_);                    // (27) unilateral
      c.push_back((s.fy - fymax) / weight_);           // F_y <= F_y,max
      if (!last) {
        c.push_back((s.fx - mu * s.fy) / weight_);       // (29) friction
        c.push_back((-s.fx - mu * s.fy) / weight_);
        if (opt_.zmp_constraint) {
          c.push_back((moment - front * s.fy) / weight_);  // (30) ZMP <= lf1 (moment = ZMP * F_y)
          c.push_back((-moment - back * s.fy) / weight_);  // ZMP >= -lf2
        }
      }
    }
    out.samples.push_back(std::move(s));
  }

  const multibody::Model& model_;
  DecisionIndex idx_;
  GaitParams params_;
  ShootingOptions opt_;
  Phase phase_;
  multibody::Data data_;
  Eigen::MatrixXd B_;
  Eigen::VectorXd q0_, qd0_;
  double duration_;
  Eigen::Vector3d theta_end_, thetadot_end_;
  int n_int_ = 0, per_ = 0;
  double dt_ = 0.0;
  std::array<int, 1> active_{};
  std::array<double, 3> stance_force_{};  // fx, fy (N), moment about the ankle (N m) of the last stance dynamics call
  std::array<double, 6> lim_{};
  double weight_ = 1.0;
};

// Caches one simulation and its forward-difference Jacobians for NLopt's separate callbacks.
struct ShootingProblem {
  Shooter* shooter = nullptr;
  double fd_step = 1e-6;
  std::vector<double> x;
  Outcome base;
  std::vector<std::vector<double>> jac_eq, jac_ineq;  // [variable][row]
  bool have_base = false, have_jac = false;
  int simulations = 0;
  common::StopToken stop;
  nlopt_opt handle = nullptr;  // while NLopt runs: a stop ends it (no exception crosses its C frames)

  void evaluate(const double* xv, bool need_jac) {
    if (stop.cancelled()) {
      if (handle == nullptr) throw common::Cancelled();
      nlopt_force_stop(handle);
      return;
    }
    const auto n = static_cast<std::size_t>(shooter->numVariables());
    if (!have_base || !std::equal(x.begin(), x.end(), xv)) {
      x.assign(xv, xv + n);
      base = shooter->simulate(x.data());
      ++simulations;
      have_base = true;
      have_jac = false;
    }
    if (need_jac && !have_jac) {
      jac_eq.assign(n, {});
      jac_ineq.assign(n, {});
      std::vector<double> xp = x;
      for (std::size_t i = 0; i < n; ++i) {
        xp[i] = x[i] + fd_step;
        const Outcome o = shooter->simulate(xp.data());
        ++simulations;
        xp[i] = x[i];
        jac_eq[i].resize(base.eq.size());
        jac_ineq[i].resize(base.ineq.size());
        for (std::size_t r = 0; r < base.eq.size(); ++r) jac_eq[i][r] = (o.eq[r] - base.eq[r]) / fd_step;
        for (std::size_t r = 0; r < base.ineq.size(); ++r) jac_ineq[i][r] = (o.ineq[r] - base.ineq[r]) / fd_step;
      }
      have_jac = true;
    }
  }
};

double shootingCost(unsigned n, const double* x, double* grad, void* data) {
  const auto& p = *static_cast<const ShootingProblem*>(data);
  const double dt = p.shooter->dt();
  double f = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    f += 0.5 * x[i] * x[i] * dt;
    if (grad != nullptr) grad[i] = x[i] * dt;
  }
  return f;
}

void constraintCallback(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data, bool eq) {
  auto& p = *static_cast<ShootingProblem*>(data);
  p.evaluate(x, grad != nullptr);
  if (p.stop.cancelled()) {  // forced to stop: NLopt only needs finite numbers back
    std::fill(result, result + m, 0.0);
    if (grad != nullptr) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    return;
  }

  const std::vector<double>& v = eq ? p.base.eq : p.base.ineq;
  assert(v.size() == m);
  const double big = 1e6;  // a non-finite simulation is reported as a large violation
  for (unsigned r = 0; r < m; ++r) result[r] = p.base.finite ? v[r] : big;
  if (grad != nullptr) {
    const auto& J = eq ? p.jac_eq : p.jac_ineq;
    for (unsigned r = 0; r < m; ++r)
      for (unsigned i = 0; i < n; ++i) {
        const double g = J[i][r];
        grad[r * n + i] = std::isfinite(g) ? g : 0.0;
      }
  }
}
void eqCallback(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) { constraintCallback(m, r, n, x, g, d, true); }
void ineqCallback(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) { constraintCallback(m, r, n, x, g, d, false); }

// Levenberg-Marquardt on the constraint residual r = [eq; max(0, ineq)], projected onto the
// torque bounds: single shooting from a poor start is far from feasible, where SLSQP's
// linearised subproblems are inconsistent and it stalls. This brings it near the feasible set.
void restoreFeasibility(ShootingProblem& prob, const std::vector<double>& lb, const std::vector<double>& ub,
                        std::vector<double>& x, const ShootingOptions& opt) {
  const auto n = x.size();
  auto residual = [&](const Outcome& o) {
    std::vector<double> r = o.eq;
    for (const double v : o.ineq) r.push_back(std::max(0.0, v));
    return r;
  };
  auto norm2 = [](const std::vector<double>& r) {
    double s = 0.0;
    for (const double v : r) s += v * v;
    return s;
  };
  double lambda = 1e-3;
  for (int it = 0; it < opt.restoration_iterations; ++it) {
    prob.evaluate(x.data(), true);
    const std::vector<double> r = residual(prob.base);
    const double f0 = norm2(r);
    if (!prob.base.finite || f0 < opt.eq_tol * opt.eq_tol) return;
    const auto m = r.size();
    Eigen::MatrixXd J(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < prob.base.eq.size(); ++k) J(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) = prob.jac_eq[i][k];
      for (std::size_t k = 0; k < prob.base.ineq.size(); ++k)
        J(static_cast<Eigen::Index>(prob.base.eq.size() + k), static_cast<Eigen::Index>(i)) =
            prob.base.ineq[k] > 0.0 ? prob.jac_ineq[i][k] : 0.0;
    }
    const Eigen::VectorXd rv = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(m));
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * rv;
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal().array() += lambda * (1.0 + JtJ.diagonal().array());
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      std::vector<double> xn(n);
      for (std::size_t i = 0; i < n; ++i) xn[i] = std::clamp(x[i] + step[static_cast<Eigen::Index>(i)], lb[i], ub[i]);
      const Outcome o = prob.shooter->simulate(xn.data());
      ++prob.simulations;
      if (o.finite && norm2(residual(o)) < f0) {
        x = xn;
        lambda = std::max(1e-9, lambda * 0.3);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
}

// What SLSQP (and the feasibility steps around it) ended at.
struct PhaseSolution {
  std::vector<double> x;
  nlopt_result result = NLOPT_FAILURE;
  int evaluations = 0;
};

PhaseSolution optimisePhase(Shooter& shooter, const multibody::Model& model, const ShootingOptions& opt, const Eigen::MatrixXd& start) {
  const int n = shooter.numVariables();
  const int per = shooter.variablesPerInterval();
  std::vector<double> x(static_cast<std::size_t>(n), 0.0), lb(x.size()), ub(x.size());
  const auto& dofs = model.actuatedDofs();
  for (int k = 0; k < shooter.intervals(); ++k)
    for (int a = 0; a < per; ++a) {
      const int act = per == 2 ? a + 1 : a;  // flight variables: knee, hip
      const int link = [&] {
        for (int l = 0; l < model.numLinks(); ++l)
          if (model.jointDof(l) == dofs[static_cast<std::size_t>(act)]) return l;
        return 0;
      }();
      const auto i = static_cast<std::size_t>(k * per + a);
      lb[i] = model.link(link).tau_min + opt.torque_margin;
      ub[i] = model.link(link).tau_max - opt.torque_margin;
      if (start.rows() == shooter.intervals() && start.cols() == 3) x[i] = std::clamp(start(k, act), lb[i], ub[i]);
    }
  ShootingProblem prob;
  prob.shooter = &shooter;
  prob.fd_step = opt.fd_step;
  prob.stop = opt.stop;
  prob.evaluate(x.data(), false);
  restoreFeasibility(prob, lb, ub, x, opt);
  const auto m_eq = static_cast<unsigned>(prob.base.eq.size());
  const auto m_in = static_cast<unsigned>(prob.base.ineq.size());
  nlopt_opt o = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
  nlopt_set_lower_bounds(o, lb.data());
  nlopt_set_upper_bounds(o, ub.data());
  nlopt_set_min_objective(o, shootingCost, &prob);
  const std::vector<double> tol_eq(m_eq, opt.eq_tol), tol_in(m_in, opt.ineq_tol);
  nlopt_add_equality_mconstraint(o, m_eq, eqCallback, &prob, tol_eq.data());
  nlopt_add_inequality_mconstraint(o, m_in, ineqCallback, &prob, tol_in.data());
  nlopt_set_xtol_rel(o, opt.xtol_rel);
  nlopt_set_ftol_rel(o, opt.ftol_rel);
  nlopt_set_maxeval(o, opt.max_evaluations);
  double f = 0.0;
  PhaseSolution sol;
  prob.handle = o;
  sol.result = nlopt_optimize(o, x.data(), &f);
  prob.handle = nullptr;
  sol.evaluations = nlopt_get_numevals(o);
  nlopt_destroy(o);
  opt.stop.throwIfCancelled();
  // SLSQP may stop (maxeval, xtol) slightly outside the feasible set: a few Gauss-Newton steps
  // from its answer restore feasibility with a minimal change of the torques.
  restoreFeasibility(prob, lb, ub, x, opt);
  sol.x = std::move(x);
  return sol;
}

// The phase at the decision variables x: one simulation of the final torques. Everything in
// the result is a function of the shooter, x and NLopt's outcome, which is what lets a stored
// gait be rebuilt bit for bit (rebuildGait) from x alone.
OptimisedPhase finishPhase(Shooter& shooter, const ShootingOptions& opt, const PhaseSolution& sol) {
  OptimisedPhase ph;
  const int n = shooter.numVariables();
  const std::vector<double>& x = sol.x;
  const nlopt_result r = sol.result;
  ph.evaluations = sol.evaluations;
  ph.nlopt_result = static_cast<int>(r);
  ph.message = nloptMessage(r);
  ShootingProblem prob;  // the cost reads only the shooter's interval length
  prob.shooter = &shooter;
  const Outcome out = shooter.simulate(x.data());
  ph.dt = shooter.dt();
  ph.duration = shooter.dt() * shooter.intervals();
  ph.torques.resize(shooter.intervals(), 3);
  for (int k = 0; k < shooter.intervals(); ++k) ph.torques.row(k) = shooter.torque(x.data(), k).transpose();
  ph.cost = shootingCost(static_cast<unsigned>(n), x.data(), nullptr, &prob);
  ph.energy = out.energy;
  ph.positive_work = out.work;
  ph.absolute_work = out.absolute_work;
  for (const double v : out.eq) ph.max_equality_error = std::max(ph.max_equality_error, std::abs(v));
  for (const double v : out.ineq) ph.max_inequality_violation = std::max(ph.max_inequality_violation, v);
  ph.q_end = out.q_end;
  ph.qd_end = out.qd_end;
  ph.samples = out.samples;
  ph.ok = (r > 0 || r == NLOPT_ROUNDOFF_LIMITED) && out.finite && ph.max_equality_error <= 10.0 * opt.eq_tol && ph.max_inequality_violation <= 10.0 * opt.eq_tol;
  if (!ph.ok) ph.message += " (constraints: eq " + std::to_string(ph.max_equality_error) + ", ineq " +
                            std::to_string(ph.max_inequality_violation) + ")";
  return ph;
}

// Stance warm start: constrained inverse dynamics (the sole fixed) along a cubic Hermite of
// Theta between the post-impact and the take-off states, at the interval midpoints.
Eigen::MatrixXd stanceWarmStart(const multibody::Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0,
                                const Eigen::Vector3d& th1, const Eigen::Vector3d& thd1, double T, int N) {
  const Eigen::Vector3d th0 = thetaOf(model, q0), thd0 = thetadotOf(model, qd0);
  const Eigen::Vector2d ankle = q0.head<2>();
  multibody::Data data(model);
  Eigen::MatrixXd U(N, 3);
  const auto& dofs = model.actuatedDofs();
  for (int k = 0; k < N; ++k) {
    const double s = (k + 0.5) / N;
    // Hermite basis on [0, 1] with tangents scaled by T.
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s, h01 = -2 * s * s * s + 3 * s * s,
                 h11 = s * s * s - s * s;
    const double d00 = (6 * s * s - 6 * s) / T, d10 = 3 * s * s - 4 * s + 1, d01 = (-6 * s * s + 6 * s) / T, d11 = 3 * s * s - 2 * s;
    const double a00 = (12 * s - 6) / (T * T), a10 = (6 * s - 4) / T, a01 = (-12 * s + 6) / (T * T), a11 = (6 * s - 2) / T;
    const Eigen::Vector3d th = h00 * th0 + h10 * T * thd0 + h01 * th1 + h11 * T * thd1;
    const Eigen::Vector3d thd = d00 * th0 + d10 * thd0 + d01 * th1 + d11 * thd1;
    const Eigen::Vector3d thdd = a00 * th0 + a10 * thd0 + a01 * th1 + a11 * thd1;
    const Eigen::VectorXd q = configurationOf(model, th, ankle);
    const Eigen::VectorXd qd = velocityOf(model, thd, Eigen::Vector2d::Zero());
    const Eigen::VectorXd qdd = velocityOf(model, thdd, Eigen::Vector2d::Zero());  // same linear map
    const Eigen::VectorXd tau = rnea(model, data, q, qd, qdd);
    for (int a = 0; a < 3; ++a) U(k, a) = tau[dofs[static_cast<std::size_t>(a)]];
  }
  return U;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
namespace {
// Per-link absolute values (the foot's 0) from the paper's (trunk, thigh, shank) triple.
Eigen::VectorXd perLink(const multibody::Model& model, const Eigen::Vector3d& v) {
  const DecisionIndex ix(model);
  Eigen::VectorXd abs = Eigen::VectorXd::Zero(model.numLinks());
  abs[ix.trunk] = v[0];
  abs[ix.thigh] = v[1];
  abs[ix.shank] = v[2];
  return abs;
}
}  // namespace

Eigen::VectorXd configurationOf(const multibody::Model& model, const Eigen::Vector3d& theta, const Eigen::Vector2d& ankle_W) {
  return configurationFromAbsolute(model, perLink(model, theta), ankle_W);
}

Eigen::VectorXd velocityOf(const multibody::Model& model, const Eigen::Vector3d& thetadot, const Eigen::Vector2d& ankle_vel_W) {
  return velocityFromAbsolute(model, perLink(model, thetadot), ankle_vel_W);
}

Eigen::Vector3d thetaOf(const multibody::Model& model, const Eigen::VectorXd& q) {
  const DecisionIndex ix(model);
  const Eigen::VectorXd a = absoluteAngles(model, q);
  return {a[ix.trunk], a[ix.thigh], a[ix.shank]};
}

Eigen::Vector3d thetadotOf(const multibody::Model& model, const Eigen::VectorXd& qd) {
  const DecisionIndex ix(model);
  const Eigen::VectorXd a = absoluteRates(model, qd);
  return {a[ix.trunk], a[ix.thigh], a[ix.shank]};
}

double rotationalEnergy(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  multibody::Data data(model);
  const double T = kineticEnergy(model, data, q, qd);
  const Eigen::Vector2d v = centerOfMassVelocity(model, data, q, qd);
  return T - 0.5 * model.totalMass() * v.squaredNorm();
}

FlightBoundary flightBoundary(const multibody::Model& model, const GaitParams& p) {
  assert(p.speed > 0.0 && p.step_length > 0.0);
  FlightBoundary b;
  multibody::Data data(model);
  const double g = model.gravity();
  b.q_to = configurationOf(model, p.theta_to, Eigen::Vector2d::Zero());
  b.q_td = configurationOf(model, p.theta_td, Eigen::Vector2d(p.step_length, p.step_height));
  b.com_to = centerOfMass(model, data, b.q_to);
  b.com_td = centerOfMass(model, data, b.q_td);
  b.t_flight = (b.com_td[0] - b.com_to[0]) / p.speed;                               // (15)
  b.t_stance = (b.com_to[0] + p.step_length - b.com_td[0]) / p.speed;               // (26)
  const double vy_to = (b.com_td[1] - b.com_to[1] + 0.5 * g * b.t_flight * b.t_flight) / b.t_flight;  // (16)
  b.vcom_to = {p.speed, vy_to};
  b.vcom_td = {p.speed, vy_to - g * b.t_flight};                                    // (17)
  if (!(b.t_flight > 0.0) || !(b.t_stance > 0.0)) {
    b.message = "postures and step length give a non-positive flight or stance time";
    return b;
  }
  BoundaryProblem prob;
  prob.gamma = p.gamma;
  linearMaps(model, b.q_to, prob.D_to, prob.A_to, prob.g_to);
  linearMaps(model, b.q_td, prob.D_td, prob.A_td, prob.g_td);
  prob.b_to = b.vcom_to;
  // v_com = v_foot + A thetadot with v_foot = K v_com (22).
  prob.b_td = {(1.0 - p.kx) * b.vcom_td[0], (1.0 - p.ky) * b.vcom_td[1]};

  nlopt_opt o = nlopt_create(NLOPT_LD_SLSQP, 6);
  nlopt_set_min_objective(o, boundaryObjective, &prob);
  const std::array<double, 5> tol{1e-12, 1e-12, 1e-12, 1e-12, 1e-12};
  nlopt_add_equality_mconstraint(o, 5, boundaryConstraints, &prob, tol.data());
  nlopt_set_xtol_rel(o, 1e-12);
  nlopt_set_ftol_rel(o, 1e-14);
  nlopt_set_maxeval(o, 500);
  std::array<double, 6> x{};
  double f = 0.0;
  const nlopt_result r = nlopt_optimize(o, x.data(), &f);
  nlopt_destroy(o);
  b.message = nloptMessage(r);
  std::array<double, 5> c{};
  boundaryConstraints(5, c.data(), 6, x.data(), nullptr, &prob);
  double err = 0.0;
  for (const double v : c) err = std::max(err, std::abs(v));
  b.ok = r > 0 && err < 1e-8;
  if (!b.ok) b.message += " (constraint error " + std::to_string(err) + ")";
  b.thetadot_to = Eigen::Vector3d(x[0], x[1], x[2]);
  b.thetadot_td = Eigen::Vector3d(x[3], x[4], x[5]);
  b.objective = f;
  b.qd_to = velocityOf(model, b.thetadot_to, Eigen::Vector2d::Zero());
  b.qd_td = velocityOf(model, b.thetadot_td, Eigen::Vector2d(p.kx * b.vcom_td[0], p.ky * b.vcom_td[1]));
  b.omega_rot_to = rotationalEnergy(model, b.q_to, b.qd_to);
  b.omega_rot_td = rotationalEnergy(model, b.q_td, b.qd_td);
  return b;
}

multibody::ImpactResult collisionMap(const multibody::Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd_minus) {
  const DecisionIndex ix(model);
  multibody::Data data(model);
  const std::array<int, 1> active{ix.sole};
  return impactMap(model, data, q, qd_minus, std::span<const int>(active.data(), 1));
}

namespace {
// The hop: boundary velocities, the flight from the take-off state, the impact at the flight's
// end, the stance from the post-impact state. `solve(shooter, phase, warm_start)` gives each
// phase's decision variables (optimised, or stored); the warm start is computed only when
// asked for (`need_start`), since it matters only to the optimiser.
template <class Solve>
Gait hop(const multibody::Model& model, const GaitParams& params, const ShootingOptions& options, bool need_start,
         Solve&& solve) {
  Gait gait;
  gait.params = params;
  gait.flight_model = options.flight_model;
  gait.boundary = flightBoundary(model, params);
  const FlightBoundary& b = gait.boundary;
  if (!b.ok) return gait;

  Shooter flight(model, params, options, Phase::flight, b.q_to, b.qd_to, b.t_flight, params.theta_td, b.thetadot_td);
  gait.flight = finishPhase(flight, options, solve(flight, Phase::flight, options.flight_start));

  // The true touch-down state is the flight's end (the paper: Thetadot_td found by the dynamic
  // optimisation); the stance starts from its image under the collision model (24).
  Eigen::VectorXd q_td = gait.flight.q_end, qd_td = gait.flight.qd_end;
  gait.impact = collisionMap(model, q_td, qd_td);
  Shooter stance(model, params, options, Phase::stance, q_td, gait.impact.qd_plus, b.t_stance, params.theta_to,
                 b.thetadot_to);
  const Eigen::MatrixXd start =
      !need_start || options.stance_start.size() > 0
          ? options.stance_start
          : stanceWarmStart(model, q_td, gait.impact.qd_plus, params.theta_to, b.thetadot_to, b.t_stance,
                            options.stance_intervals);
  gait.stance = finishPhase(stance, options, solve(stance, Phase::stance, start));

  gait.flight_energy = gait.flight.energy;
  gait.stance_energy = gait.stance.energy;
  gait.cost_of_transport =
      (gait.flight_energy + gait.stance_energy) / (model.totalMass() * model.gravity() * params.step_length);
  return gait;
}

// A phase's stored decisions as the optimiser's solution (x in the shooter's order).
PhaseSolution storedSolution(const Shooter& shooter, const PhaseDecisions& d, const char* phase) {
  const int per = shooter.variablesPerInterval();
  if (d.torques.rows() != shooter.intervals() || d.torques.cols() != per)
    throw std::invalid_argument(std::string("gait decisions: the ") + phase + " has " +
                                std::to_string(d.torques.rows()) + " x " + std::to_string(d.torques.cols()) +
                                " torques, the options " + std::to_string(shooter.intervals()) + " x " +
                                std::to_string(per));
  PhaseSolution sol;
  sol.x.resize(static_cast<std::size_t>(shooter.numVariables()));
  for (int k = 0; k < shooter.intervals(); ++k)
    for (int a = 0; a < per; ++a) sol.x[static_cast<std::size_t>(k * per + a)] = d.torques(k, a);
  sol.result = static_cast<nlopt_result>(d.nlopt_result);
  sol.evaluations = d.evaluations;
  return sol;
}
}  // namespace

Gait optimiseGait(const multibody::Model& model, const GaitParams& params, const ShootingOptions& options) {
  return hop(model, params, options, true, [&](Shooter& shooter, Phase, const Eigen::MatrixXd& start) {
    return optimisePhase(shooter, model, options, start);
  });
}

Gait rebuildGait(const multibody::Model& model, const GaitParams& params, const ShootingOptions& options,
                 const GaitDecisions& decisions) {
  Gait gait = hop(model, params, options, false, [&](Shooter& shooter, Phase phase, const Eigen::MatrixXd&) {
    return phase == Phase::flight ? storedSolution(shooter, decisions.flight, "flight")
                                  : storedSolution(shooter, decisions.stance, "stance");
  });
  if (!gait.boundary.ok && (decisions.flight.torques.size() > 0 || decisions.stance.torques.size() > 0))
    throw std::invalid_argument("gait decisions: phases stored for a gait whose boundary optimisation fails (" +
                                gait.boundary.message + ")");
  return gait;
}

GaitDecisions gaitDecisions(const Gait& gait) {
  GaitDecisions d;
  if (!gait.boundary.ok) return d;
  // Physical flight: knee, hip (the ankle column is the levelling law's 0); the paper's: all three.
  d.flight.torques = gait.flight_model == FlightModel::physical ? Eigen::MatrixXd(gait.flight.torques.rightCols(2))
                                                                : gait.flight.torques;
  d.flight.nlopt_result = gait.flight.nlopt_result;
  d.flight.evaluations = gait.flight.evaluations;
  d.stance.torques = gait.stance.torques;
  d.stance.nlopt_result = gait.stance.nlopt_result;
  d.stance.evaluations = gait.stance.evaluations;
  return d;
}

StanceDynamics paperStanceDynamics(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& qd, const Eigen::Vector3d& u, double limit) {
  const DecisionIndex ix(model);
  const int nv = model.nv();
  // qd_joints = T Theta' with the sole at rest (velocityOf is linear in Theta').
  Eigen::Matrix3d T;
  for (int i = 0; i < 3; ++i) T.col(i) = velocityOf(model, Eigen::Vector3d::Unit(i), Eigen::Vector2d::Zero()).tail<3>();
  const Eigen::MatrixXd M = crba(model, data, q);
  const Eigen::VectorXd h = nonLinearEffects(model, data, q, qd);
  const Eigen::VectorXd g = nonLinearEffects(model, data, q, Eigen::VectorXd::Zero(nv));
  const Eigen::VectorXd tau = model.actuationMatrix() * u;
  const Eigen::Matrix3d D = T.transpose() * M.bottomRightCorner<3, 3>() * T;
  Eigen::Vector3d coriolis = T.transpose() * (h - g).tail<3>();
  StanceDynamics out;
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(coriolis[i], -limit, limit);
    out.saturated = out.saturated || c != coriolis[i];
    coriolis[i] = c;
  }
  const Eigen::Vector3d thdd = D.ldlt().solve(T.transpose() * (tau - g).tail<3>() - coriolis);
  out.qdd = Eigen::VectorXd::Zero(nv);
  out.qdd.tail<3>() = T * thdd;
  // The root rows: J_root^T lambda = (M qdd + h - tau)_root, lambda = (fx, fy, moment).
  const std::array<int, 1> active{ix.sole};
  contactJacobian(model, data, q, std::span<const int>(active.data(), 1));
  const Eigen::Matrix3d Jr = data.J.topLeftCorner<3, 3>();
  const Eigen::Vector3d lambda = Jr.transpose().fullPivLu().solve((M * out.qdd + h - tau).head<3>());
  out.force_W = lambda.head<2>();
  out.moment = lambda[2];
  return out;
}

Eigen::Vector3d flightTorques(const multibody::Model& model, multibody::Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              double knee, double hip, double kp, double kd) {
  const DecisionIndex ix(model);
  Eigen::Vector3d u(0.0, knee, hip);
  Eigen::VectorXd qdd(model.nv());
  Shooter::levelledFlight(model, data, model.actuationMatrix(), ix.ankle_dof, kp, kd, q, qd, u, qdd);
  return u;
}

multibody::Controller gaitController(const multibody::Model& model, const Gait& gait, const ShootingOptions& options) {
  if (gait.flight_model != FlightModel::physical)
    throw std::invalid_argument("gait: a gait of the paper's flight model (the foot held level by the model) cannot be replayed on a plant");
  struct Ctx {
    multibody::Model model;
    multibody::Data data;
    Eigen::MatrixXd B;
    Eigen::MatrixXd U_fl, U_st;
    double dt_fl, dt_st, t_fl, kp, kd;
    int ankle_dof;
    Ctx(const multibody::Model& m, const Gait& g, const ShootingOptions& o)
        : model(m), data(model), B(model.actuationMatrix()), U_fl(g.flight.torques), U_st(g.stance.torques),
          dt_fl(g.flight.dt), dt_st(g.stance.dt), t_fl(g.flight.duration), kp(o.level_kp), kd(o.level_kd),
          ankle_dof(DecisionIndex(m).ankle_dof) {}
  };
  auto ctx = std::make_shared<Ctx>(model, gait, options);
  return [ctx](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, multibody::HybridMode mode, multibody::ContactSet /*active*/,
               Eigen::Ref<Eigen::VectorXd> u) {
    Ctx& c = *ctx;
    if (mode == multibody::HybridMode::flight) {
      const auto k = static_cast<int>(std::clamp(std::floor(t / c.dt_fl), 0.0, static_cast<double>(c.U_fl.rows() - 1)));
      Eigen::Vector3d uu = c.U_fl.row(k).transpose();
      Eigen::VectorXd qdd(c.model.nv());
      Shooter::levelledFlight(c.model, c.data, c.B, c.ankle_dof, c.kp, c.kd, q, qd, uu, qdd);
      u = uu;
    } else {
      const auto k = static_cast<int>(
          std::clamp(std::floor((t - c.t_fl) / c.dt_st), 0.0, static_cast<double>(c.U_st.rows() - 1)));
      u = c.U_st.row(k).transpose();
    }
  };
}

}  // namespace slipstep::execution::guo4
