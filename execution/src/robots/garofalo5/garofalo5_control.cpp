#include <slipstep/execution/robots/garofalo5_control.hpp>

#include <slipstep/multibody/dynamics.hpp>
#include <slipstep/multibody/kinematics.hpp>

#include <Eigen/Dense>

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace slipstep::execution::garofalo5 {

std::string_view toString(ControllerKind k) {
  switch (k) {
    case ControllerKind::feedback_linearisation: return "feedback_linearisation";
    case ControllerKind::multi_priority: return "multi_priority";
  }
  return "unknown";
}

std::optional<ControllerKind> controllerKindFromString(std::string_view s) {
  if (s == "feedback_linearisation") return ControllerKind::feedback_linearisation;
  if (s == "multi_priority") return ControllerKind::multi_priority;
  return std::nullopt;
}

SwingSpline::SwingSpline(std::vector<double> beta, std::vector<Eigen::Vector2d> p,
                         const Eigen::Vector2d& slope_start, const Eigen::Vector2d& slope_end)
    : beta_(std::move(beta)), p_(std::move(p)) {
  const std::size_t n = beta_.size();
  assert(n >= 2 && p_.size() == n);
  m_.assign(n, Eigen::Vector2d::Zero());
  m_.front() = slope_start;
  m_.back() = slope_end;
  if (n > 2) {
    // Clamped spline: h_i m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_{i-1} m_{i+1} = 3 (h_i d_{i-1} + h_{i-1} d_i).
    const int k = static_cast<int>(n) - 2;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(k, k);
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(k, 2);
    for (int i = 1; i <= k; ++i) {
      const double h0 = beta_[i] - beta_[i - 1], h1 = beta_[i + 1] - beta_[i];
      const Eigen::Vector2d d0 = (p_[i] - p_[i - 1]) / h0, d1 = (p_[i + 1] - p_[i]) / h1;
      A(i - 1, i - 1) = 2.0 * (h0 + h1);
      Eigen::Vector2d r = 3.0 * (h1 * d0 + h0 * d1);
      if (i - 1 >= 1) A(i - 1, i - 2) = h1; else r -= h1 * m_[0];
      if (i + 1 <= k) A(i - 1, i) = h0; else r -= h0 * m_[n - 1];
      b.row(i - 1) = r.transpose();
    }
    const Eigen::MatrixXd m = A.partialPivLu().solve(b);
    for (int i = 1; i <= k; ++i) m_[i] = m.row(i - 1).transpose();
  }
}

void SwingSpline::evaluate(double beta, Eigen::Vector2d& p, Eigen::Vector2d& dp, Eigen::Vector2d& ddp) const {
  assert(beta_.size() >= 2);
  if (beta <= beta_.front()) {
    p = p_.front() + m_.front() * (beta - beta_.front());
    dp = m_.front();
    ddp.setZero();
    return;
  }
  if (beta >= beta_.back()) {
    p = p_.back();
    dp.setZero();
    ddp.setZero();
    return;
  }
  std::size_t i = 0;
  while (beta > beta_[i + 1]) ++i;
  const double h = beta_[i + 1] - beta_[i];
  const double t = (beta - beta_[i]) / h, t2 = t * t, t3 = t2 * t;
  const Eigen::Vector2d &y0 = p_[i], &y1 = p_[i + 1], &m0 = m_[i], &m1 = m_[i + 1];
  p = (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * m0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * m1;
  dp = ((6 * t2 - 6 * t) * y0 + (-6 * t2 + 6 * t) * y1) / h + (3 * t2 - 4 * t + 1) * m0 + (3 * t2 - 2 * t) * m1;
  ddp = ((12 * t - 6) * (y0 - y1)) / (h * h) + ((6 * t - 4) * m0 + (6 * t - 2) * m1) / h;
}

namespace {

struct Beta {
  double value, rate;
  Eigen::RowVector2d grad;
  Eigen::Matrix2d hess;
};

// beta = atan2(x, y) of the CoM relative to the stance foot (the pinned origin).
Beta betaOf(const Eigen::Vector2d& c, const Eigen::Vector2d& v) {
  Beta b;
  const double x = c.x(), y = c.y(), r2 = x * x + y * y, r4 = r2 * r2;
  b.value = std::atan2(x, y);
  b.grad = Eigen::RowVector2d(y / r2, -x / r2);
  b.hess << -2 * x * y / r4, (x * x - y * y) / r4, (x * x - y * y) / r4, 2 * x * y / r4;
  b.rate = b.grad * v;
  return b;
}

}  // namespace

Tasks computeTasks(const multibody::Model& pinned, multibody::Data& data, const Phase& phase, const Eigen::VectorXd& q,
                   const Eigen::VectorXd& qd) {
  Tasks t;
  Eigen::MatrixXd J(2, 5);
  t.com = centerOfMass(pinned, data, q);
  t.com_velocity = centerOfMassVelocity(pinned, data, q, qd);
  t.com_W = t.com + phase.stance_foot_W;
  centerOfMassJacobian(pinned, data, q, J);
  t.J_com = J;
  t.Jdot_qd_com = centerOfMassJdotQd(pinned, data, q, qd);
  Eigen::MatrixXd Jt(1, 5);
  linkAngularJacobian(pinned, 2, Jt);
  t.J_trunk = Jt;
  t.trunk = multibody::absoluteAngles(pinned, q)[2];
  t.trunk_rate = (t.J_trunk * qd)(0);
  const Beta b = betaOf(t.com, t.com_velocity);
  t.beta = b.value;
  t.beta_rate = b.rate;
  t.swing_foot = pointPosition(pinned, data, q, Model::kFootSwing);
  if (!phase.double_support && !phase.swing.knots().empty()) {
    Eigen::Vector2d P, dP, ddP;
    phase.swing.evaluate(b.value, P, dP, ddP);
    pointJacobian(pinned, data, q, Model::kFootSwing, J);
    const Eigen::Vector2d vF = J * qd;
    const Eigen::Vector2d JdF = pointJdotQd(pinned, data, q, qd, Model::kFootSwing);
    t.xi = t.swing_foot - t.com - P;                                      // eq (13)
    t.J_xi = J - t.J_com - dP * (b.grad * t.J_com);
    t.xi_rate = vF - t.com_velocity - dP * b.rate;
    const double beta_dd_drift = b.grad * t.Jdot_qd_com + t.com_velocity.dot(b.hess * t.com_velocity);
    t.Jdot_qd_xi = JdF - t.Jdot_qd_com - ddP * (b.rate * b.rate) - dP * beta_dd_drift;
  }
  return t;
}

SwingSpline makeSwingSpline(const multibody::Model& pinned, multibody::Data& data, const bipedal_slip::BipedalSlipParams& slip,
                            const ControlGains& gains, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const Eigen::Vector2d c = centerOfMass(pinned, data, q);
  const Eigen::Vector2d v = centerOfMassVelocity(pinned, data, q, qd);
  const Eigen::Vector2d f = pointPosition(pinned, data, q, Model::kFootSwing);
  const Eigen::Vector2d vf = pointVelocity(pinned, data, q, qd, Model::kFootSwing);
  const Beta b = betaOf(c, v);
  const Eigen::Vector2d start = f - c;
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();
  if (std::abs(b.rate) > 0.05) slope = (vf - v) / b.rate;
  const Eigen::Vector2d end(slip.l0 * std::cos(slip.angle_of_attack), -slip.l0 * std::sin(slip.angle_of_attack));
  double beta_end = std::max(gains.swing_beta_end, b.value + 0.05);
  std::vector<double> betas{b.value};
  std::vector<Eigen::Vector2d> ps{start};
  if (b.value < gains.swing_beta_mid - 0.02 && gains.swing_beta_mid < beta_end - 0.02) {
    betas.push_back(gains.swing_beta_mid);
    ps.emplace_back(0.0, gains.swing_clearance - c.y());
  }
  betas.push_back(beta_end);
  ps.push_back(end);
  return SwingSpline(std::move(betas), std::move(ps), slope, Eigen::Vector2d::Zero());
}

namespace {

// Singularity avoidance (eqs 24-25) on the two knees: m = l_t l_s |sin q_knee|.
Eigen::Matrix<double, 5, 1> singularityTorques(const Model& biped, const ControlGains& g,
                                               const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  Eigen::Matrix<double, 5, 1> tau = Eigen::Matrix<double, 5, 1>::Zero();
  const double ll = biped.thighLength() * biped.shankLength();
  for (const int k : {Model::kKneeS, Model::kKneeO}) {
    const double s = std::sin(q[k]);
    const double m = ll * std::abs(s);
    if (m > g.sa_m0) continue;
    const double jk = ll * std::cos(q[k]) * (s >= 0.0 ? 1.0 : -1.0);  // dm/dq_k
    // Eq (25); the damping is blended in over m in [m0/2, m0] so that the torque is continuous
    // where the term switches on.
    const double blend = std::min(1.0, 2.0 * (g.sa_m0 - m) / g.sa_m0);
    tau[k] = -jk * (g.sa_kp * (m - g.sa_m0) + blend * g.sa_kd * jk * qd[k]);
  }
  return tau;
}

bool finite(const Eigen::Matrix<double, 5, 1>& v) { return v.allFinite(); }

}  // namespace

ControlOutput computeControl(const Model& biped, multibody::Data& data, ControllerKind kind,
                             const bipedal_slip::BipedalSlipParams& slip, const ControlGains& gains, double k_E,
                             double energy_desired, const Phase& phase, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd) {
  const multibody::Model& P = biped.pinned(phase.stance);
  ControlOutput out;
  out.tasks = computeTasks(P, data, phase, q, qd);
  const Tasks& t = out.tasks;
  const double m = slip.mass;

  // Upper level: the controlled SLIP at the robot's CoM state (world frame).
  const Eigen::Vector2d* feet[2] = {nullptr, nullptr};
  feet[phase.stance] = &phase.stance_foot_W;
  if (phase.double_support) {
    // In double support a spring acts only while compressed: a leg that touched down beyond l0
    // (a swing-foot error) or has reached l0 (the take-off) carries no spring force or energy.
    feet[1 - phase.stance] = &phase.other_foot_W;
    for (int k = 0; k < 2; ++k)
      if ((t.com_W - *feet[k]).norm() >= slip.l0) feet[k] = nullptr;
  }
  if (feet[0] != nullptr) out.spring_left = legSpringForce(slip, t.com_W, *feet[0]);
  if (feet[1] != nullptr) out.spring_right = legSpringForce(slip, t.com_W, *feet[1]);
  out.slip_energy = bipedalSlipEnergy(slip, t.com_W, t.com_velocity, feet[0], feet[1]);
  out.com_acceleration_slip =
      bipedalSlipAcceleration(slip, t.com_W, t.com_velocity, feet[0], feet[1], k_E, energy_desired);
  const Eigen::Vector2d f_springs = out.spring_left + out.spring_right;
  const Eigen::Vector2d dg = virtualGravityTerm(slip, t.com_velocity, k_E, energy_desired, out.slip_energy);
  const double trunk_acc_fl = -gains.fl_kp_trunk * t.trunk - gains.fl_kd_trunk * t.trunk_rate;
  const double trunk_f_mp = -gains.mp_kp_trunk * t.trunk - gains.mp_kd_trunk * t.trunk_rate;

  const Eigen::MatrixXd& M = crba(P, data, q);
  const Eigen::Matrix<double, 5, 5> M5 = M;
  const Eigen::Matrix<double, 5, 1> h = nonLinearEffects(P, data, q, qd);
  const Eigen::Matrix<double, 5, 1> g = gravityForces(P, data, q);
  Eigen::Matrix<double, 5, 1> w = Eigen::Matrix<double, 5, 1>::Ones();
  w[Model::kAnkle] = gains.ankle_weight;

  if (!phase.double_support) {
    if (kind == ControllerKind::feedback_linearisation) {
      // Eqs (18)-(21): J_t = [J_G; J_xi; J_theta], tau = M J_t^-1 (xdd_d - Jdot_t qd) + C qd + g.
      Eigen::Matrix<double, 5, 5> Jt;
      Jt << t.J_com, t.J_xi, t.J_trunk;
      Eigen::Matrix<double, 5, 1> xdd, drift;
      xdd << out.com_acceleration_slip, -gains.fl_kp_swing * t.xi - gains.fl_kd_swing * t.xi_rate, trunk_acc_fl;
      drift << t.Jdot_qd_com, t.Jdot_qd_xi, 0.0;
      const Eigen::FullPivLU<Eigen::Matrix<double, 5, 5>> lu(Jt);
      if (!lu.isInvertible()) return out;
      out.tau = M5 * lu.solve(xdd - drift) + h;
    } else {
      // Eqs (22)-(26).
      const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> Ml(M5);
      const Eigen::Matrix<double, 5, 1> tau_G = t.J_com.transpose() * (f_springs + m * dg);
      Eigen::Matrix<double, 3, 5> J2;
      J2 << t.J_xi, t.J_trunk;
      const Eigen::Matrix<double, 5, 3> MiJ2t = Ml.solve(J2.transpose());
      const Eigen::Matrix3d L2 = (J2 * MiJ2t).inverse();
      const Eigen::Vector3d g2 = L2 * (MiJ2t.transpose() * g);  // Lambda J M^-1 g
      Eigen::Vector3d F;
      F << -gains.mp_kp_swing * t.xi - gains.mp_kd_swing * t.xi_rate, trunk_f_mp;
      const Eigen::Matrix<double, 5, 1> tau_pd = J2.transpose() * (F + g2);
      const Eigen::Matrix<double, 5, 2> MiJGt = Ml.solve(t.J_com.transpose());
      const Eigen::Matrix2d LG = (t.J_com * MiJGt).inverse();
      // (J_G^T)^{+M} = Lambda_G J_G M^-1; null-space projector of eq (26).
      out.tau_null = tau_pd - t.J_com.transpose() * (LG * (MiJGt.transpose() * tau_pd));
      out.tau = singularityTorques(biped, gains, q, qd) + tau_G + out.tau_null;
    }
  } else {
    const ReducedDynamics rd = reducedDynamics(P, data, q, qd);
    if (!rd.ok) return out;
    const Eigen::Matrix<double, 2, 3> JGa = t.J_com * rd.Gamma;
    const Eigen::Matrix<double, 1, 3> Jta = t.J_trunk * rd.Gamma;
    if (kind == ControllerKind::feedback_linearisation) {
      Eigen::Matrix3d Ja;
      Ja << JGa, Jta;
      Eigen::Vector3d xdd, drift;
      xdd << out.com_acceleration_slip, trunk_acc_fl;
      drift << t.J_com * rd.gammadot + t.Jdot_qd_com, t.J_trunk * rd.gammadot;
      const Eigen::FullPivLU<Eigen::Matrix3d> lu(Ja);
      if (!lu.isInvertible()) return out;
      out.tau_a = rd.Ma * lu.solve(xdd - drift) + rd.na;
    } else {
      const Eigen::LDLT<Eigen::Matrix3d> Ml(rd.Ma);
      const Eigen::Vector3d tau_G = JGa.transpose() * (f_springs + m * dg);
      const Eigen::Vector3d MiJt = Ml.solve(Jta.transpose());
      const double Lt = 1.0 / (Jta * MiJt)(0);
      const double gt = Lt * MiJt.dot(rd.ga);
      const Eigen::Vector3d tau_pd = Jta.transpose() * (trunk_f_mp + gt);
      const Eigen::Matrix<double, 3, 2> MiJGt = Ml.solve(JGa.transpose());
      const Eigen::Matrix2d LG = (JGa * MiJGt).inverse();
      const Eigen::Vector3d tau_null = tau_pd - JGa.transpose() * (LG * (MiJGt.transpose() * tau_pd));
      out.tau_a = rd.Gamma.transpose() * singularityTorques(biped, gains, q, qd) + tau_G + tau_null;
    }
    out.tau = redistributeTorques(rd.Gamma, out.tau_a, w, Eigen::Matrix<double, 5, 1>::Zero());  // eq (27)
    if (gains.ds_spring_split) {
      // tau_d = J_c^T (lambda_0 - f_front) lies in the null space of Gamma^T (= range J_c^T), so
      // eq (27) keeps tau_a and moves the front foot's ground force from lambda_0 to f_front.
      const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> Ml(M5);
      const Eigen::Matrix<double, 5, 2> MiJt = Ml.solve(rd.Jc.transpose());
      const Eigen::Matrix2d A = rd.Jc * MiJt;
      const Eigen::Vector2d lambda0 = A.ldlt().solve(MiJt.transpose() * (h - out.tau) - rd.Jcdot_qd);
      const Eigen::Vector2d f_front = phase.stance == kLeft ? out.spring_right : out.spring_left;
      const Eigen::Vector2d f_rear = phase.stance == kLeft ? out.spring_left : out.spring_right;
      // The total ground force is fixed by the motion (tau_a); what the springs do not explain
      // (m Delta g, and for MP the inertial mismatch) is shared between the feet.
      const Eigen::Matrix<double, 5, 1> qdd0 = Ml.solve(out.tau + rd.Jc.transpose() * lambda0 - h);
      const Eigen::Vector2d total = m * (t.J_com * qdd0 + t.Jdot_qd_com + Eigen::Vector2d(0.0, slip.gravity));
      // Shares by the squared normal forces: an unloading foot's ground force then tends to its
      // spring's own direction (friction ratio |cot| of the leg angle) instead of the mismatch's.
      const double nf = std::max(f_front.y(), 0.0), nr = std::max(f_rear.y(), 0.0);
      const double share = nf * nf + nr * nr > 0.0 ? nf * nf / (nf * nf + nr * nr) : 0.5;
      const Eigen::Vector2d lambda_des = f_front + share * (total - f_front - f_rear);
      const Eigen::Matrix<double, 5, 1> tau_d = rd.Jc.transpose() * (lambda0 - lambda_des);
      out.tau = redistributeTorques(rd.Gamma, out.tau_a, w, tau_d);
    }
  }
  out.ok = finite(out.tau);
  return out;
}

}  // namespace slipstep::execution::garofalo5
