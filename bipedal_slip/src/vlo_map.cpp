#include <slipstep/bipedal_slip/vlo_map.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

namespace slipstep::bipedal_slip {
namespace {

// Kinetic energy left at a section height [J]; <= 0 when the point is not on the section.
double kineticAtVlo(const BipedalSlipParams& p, double height, double energy) {
  const double dl = p.l0 - height;
  return energy - p.mass * p.gravity * height - 0.5 * p.k * dl * dl;
}

SlipSimOptions mapSimOptions(const VloMapOptions& opt) {
  SlipSimOptions so;
  so.t_max = opt.t_max;
  so.abs_tol = opt.abs_tol;
  so.rel_tol = opt.rel_tol;
  so.event_time_tol = opt.event_time_tol;
  so.stop_after_vlo = 1;
  so.max_touchdowns = 1;  // a second touch-down before the next VLO is not a walking step
  return so;
}

double infDist(const VloPoint& a, const VloPoint& b) {
  return std::max(std::abs(a.height - b.height), std::abs(a.velocity_angle - b.velocity_angle));
}

}  // namespace

SlipCoMState vloState(const BipedalSlipParams& p, const VloPoint& z, double energy) {
  validateBipedalSlipParams(p);
  if (!(std::isfinite(z.height) && z.height > 0.0 && z.height <= p.l0))
    throw std::invalid_argument("height: must be in (0, l0] (the stance leg is vertical and in contact)");
  if (!(std::isfinite(z.velocity_angle) && std::abs(z.velocity_angle) < 0.5 * std::numbers::pi))
    throw std::invalid_argument("velocity_angle: must be in (-pi/2, pi/2) rad (moving forward)");
  if (!std::isfinite(energy)) throw std::invalid_argument("energy: must be finite");
  const double ke = kineticAtVlo(p, z.height, energy);
  if (!(ke > 0.0))
    throw std::invalid_argument("energy: too low to reach the VLO height " + std::to_string(z.height) +
                                " m with a positive speed (E = " + std::to_string(energy) + " J)");
  const double speed = std::sqrt(2.0 * ke / p.mass);
  SlipCoMState s;
  s.stance_foot = Eigen::Vector2d::Zero();
  s.x = Eigen::Vector2d(0.0, z.height);
  s.v = speed * Eigen::Vector2d(std::cos(z.velocity_angle), std::sin(z.velocity_angle));
  return s;
}

BipedalSlipState vloHybridState(const BipedalSlipParams& p, const VloPoint& z, double energy, int stance_leg) {
  if (stance_leg != kSlipLeft && stance_leg != kSlipRight) throw std::invalid_argument("stance_leg: must be 0 or 1");
  const SlipCoMState c = vloState(p, z, energy);
  BipedalSlipState s;
  s.x = c.x;
  s.v = c.v;
  s.foot[stance_leg] = c.stance_foot;
  s.foot[1 - stance_leg] = c.stance_foot;
  s.contact = {stance_leg == kSlipLeft, stance_leg == kSlipRight};
  return s;
}

VloStep vloReturnMap(const BipedalSlipParams& p, const VloPoint& z, const VloMapOptions& opt) {
  const BipedalSlipState s0 = vloHybridState(p, z, p.energy, kSlipLeft);
  const SlipSimulation sim = simulateBipedalSlip(p, s0, mapSimOptions(opt));
  VloStep out;
  out.status = sim.status;
  if (sim.status != SlipSimStatus::vlo_reached || sim.vlo.empty()) return out;
  const SlipVloCrossing& v = sim.vlo.back();
  out.next = {v.height, v.velocity_angle};
  out.step_time = v.t - s0.t;
  out.step_length = v.state.foot[v.leg].x() - s0.foot[kSlipLeft].x();
  out.energy = v.energy;
  double t_td = 0.0, t_to = 0.0;
  bool has_td = false, has_to = false;
  for (const SlipEvent& e : sim.events) {
    if (e.kind == SlipEventKind::touchdown && !has_td) { t_td = e.before.t; has_td = true; }
    if (e.kind == SlipEventKind::takeoff && has_td && !has_to) { t_to = e.before.t; has_to = true; }
  }
  if (has_td && has_to) out.double_support_time = t_to - t_td;
  return out;
}

std::optional<VloPoint> vloReturn(const BipedalSlipParams& p, const VloPoint& z, const VloMapOptions& opt) {
  validateBipedalSlipParams(p);
  if (!(z.height > 0.0 && z.height <= p.l0 && std::abs(z.velocity_angle) < 0.5 * std::numbers::pi &&
        kineticAtVlo(p, z.height, p.energy) > 0.0))
    return std::nullopt;
  const VloStep s = vloReturnMap(p, z, opt);
  if (!s.ok()) return std::nullopt;
  return s.next;
}

std::optional<Eigen::Matrix2d> vloJacobian(const BipedalSlipParams& p, const VloPoint& z, double step,
                                           const VloMapOptions& opt) {
  if (!(std::isfinite(step) && step > 0.0)) throw std::invalid_argument("step: must be finite and > 0");
  Eigen::Matrix2d J;
  for (int j = 0; j < 2; ++j) {
    VloPoint a = z, b = z;
    (j == 0 ? a.height : a.velocity_angle) += step;
    (j == 0 ? b.height : b.velocity_angle) -= step;
    const auto pa = vloReturn(p, a, opt), pb = vloReturn(p, b, opt);
    if (!pa || !pb) return std::nullopt;
    J(0, j) = (pa->height - pb->height) / (2.0 * step);
    J(1, j) = (pa->velocity_angle - pb->velocity_angle) / (2.0 * step);
  }
  return J;
}

VloFixedPoint findVloFixedPoint(const BipedalSlipParams& p, const VloPoint& guess, const VloFixedPointOptions& opt) {
  (void)vloState(p, guess, p.energy);  // throws on bad parameters or a guess off the section
  if (!(opt.max_iterations >= 0)) throw std::invalid_argument("max_iterations: must be >= 0");
  if (!(std::isfinite(opt.fd_step) && opt.fd_step > 0.0)) throw std::invalid_argument("fd_step: must be > 0");
  if (!(std::isfinite(opt.max_newton_step) && opt.max_newton_step > 0.0))
    throw std::invalid_argument("max_newton_step: must be > 0");

  VloFixedPoint out;
  VloPoint z = guess;
  VloStep st = vloReturnMap(p, z, opt.map);
  out.point = z;
  out.residual = -1.0;
  if (!st.ok()) return out;
  auto residualOf = [](const VloPoint& a, const VloStep& s) { return infDist(a, s.next); };
  double res = residualOf(z, st);
  int it = 0;
  for (; it < opt.max_iterations && res > opt.tolerance; ++it) {
    const auto J = vloJacobian(p, z, opt.fd_step, opt.map);
    if (!J) break;
    const Eigen::Matrix2d A = *J - Eigen::Matrix2d::Identity();
    const Eigen::Vector2d r(st.next.height - z.height, st.next.velocity_angle - z.velocity_angle);
    Eigen::Vector2d dz = A.fullPivLu().solve(-r);
    if (!dz.allFinite()) break;
    const double n = dz.cwiseAbs().maxCoeff();
    if (n > opt.max_newton_step) dz *= opt.max_newton_step / n;
    // Backtrack while the map fails or the residual does not decrease.
    bool accepted = false;
    for (int b = 0; b < 12 && !accepted; ++b, dz *= 0.5) {
      const VloPoint zn{z.height + dz.x(), z.velocity_angle + dz.y()};
      if (!(zn.height > 0.0 && zn.height <= p.l0 && kineticAtVlo(p, zn.height, p.energy) > 0.0 &&
            std::abs(zn.velocity_angle) < 0.5 * std::numbers::pi))
        continue;
      const VloStep sn = vloReturnMap(p, zn, opt.map);
      if (!sn.ok()) continue;
      const double rn = residualOf(zn, sn);
      if (rn < res || b == 11) {
        z = zn;
        st = sn;
        res = rn;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  out.point = z;
  out.residual = res;
  out.iterations = it;
  out.converged = res <= opt.tolerance;
  out.step = st;
  if (const auto J = vloJacobian(p, z, opt.fd_step, opt.map)) {
    out.jacobian = *J;
    out.eigenvalues = Eigen::EigenSolver<Eigen::Matrix2d>(*J, false).eigenvalues();
  }
  return out;
}

std::string_view toString(VloBasinOutcome o) {
  switch (o) {
    case VloBasinOutcome::converged: return "converged";
    case VloBasinOutcome::not_converged: return "not_converged";
    case VloBasinOutcome::fell: return "fell";
    case VloBasinOutcome::flight: return "flight";
    case VloBasinOutcome::backwards: return "backwards";
    case VloBasinOutcome::time_limit: return "time_limit";
    case VloBasinOutcome::not_on_section: return "not_on_section";
  }
  return "unknown";
}

VloBasin vloBasin(const BipedalSlipParams& p, const VloPoint& fixed_point, const VloBasinGrid& grid,
                  const VloBasinOptions& opt) {
  validateBipedalSlipParams(p);
  if (grid.n_height < 1) throw std::invalid_argument("n_height: must be >= 1");
  if (grid.n_angle < 1) throw std::invalid_argument("n_angle: must be >= 1");
  if (!(std::isfinite(grid.height_min) && std::isfinite(grid.height_max) && grid.height_min <= grid.height_max))
    throw std::invalid_argument("height_min: must be finite and <= height_max");
  if (!(std::isfinite(grid.angle_min) && std::isfinite(grid.angle_max) && grid.angle_min <= grid.angle_max))
    throw std::invalid_argument("angle_min: must be finite and <= angle_max");
  if (opt.max_steps < 0) throw std::invalid_argument("max_steps: must be >= 0");
  if (!(opt.tolerance > 0.0)) throw std::invalid_argument("tolerance: must be > 0");

  VloBasin out;
  out.grid = grid;
  const int n = grid.n_height * grid.n_angle;
  out.cells.resize(static_cast<std::size_t>(n));
  auto centre = [](double lo, double hi, int count, int i) {
    return count == 1 ? lo : lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(count - 1);
  };
  auto runCell = [&](int idx) {
    VloBasinCell& cell = out.cells[static_cast<std::size_t>(idx)];
    const int ih = idx / grid.n_angle, ia = idx % grid.n_angle;
    cell.start = {centre(grid.height_min, grid.height_max, grid.n_height, ih),
                  centre(grid.angle_min, grid.angle_max, grid.n_angle, ia)};
    VloPoint z = cell.start;
    if (!(z.height > 0.0 && z.height <= p.l0 && std::abs(z.velocity_angle) < 0.5 * std::numbers::pi &&
          kineticAtVlo(p, z.height, p.energy) > 0.0)) {
      cell.outcome = VloBasinOutcome::not_on_section;
      return;
    }
    if (infDist(z, fixed_point) < opt.tolerance) {
      cell.outcome = VloBasinOutcome::converged;
      return;
    }
    for (int s = 1; s <= opt.max_steps; ++s) {
      if (opt.stop.cancelled()) return;  // not_converged, steps so far
      const VloStep st = vloReturnMap(p, z, opt.map);
      cell.steps = s;
      if (!st.ok()) {
        switch (st.status) {
          case SlipSimStatus::fell: cell.outcome = VloBasinOutcome::fell; break;
          case SlipSimStatus::flight: cell.outcome = VloBasinOutcome::flight; break;
          case SlipSimStatus::backwards: cell.outcome = VloBasinOutcome::backwards; break;
          default: cell.outcome = VloBasinOutcome::time_limit; break;
        }
        return;
      }
      z = st.next;
      if (infDist(z, fixed_point) < opt.tolerance) {
        cell.outcome = VloBasinOutcome::converged;
        return;
      }
      if (!(z.height > 0.0 && z.height <= p.l0 && std::abs(z.velocity_angle) < 0.5 * std::numbers::pi)) {
        cell.outcome = VloBasinOutcome::fell;
        return;
      }
    }
    cell.outcome = VloBasinOutcome::not_converged;
  };

  auto runCellSafe = [&](int idx) {
    try {
      runCell(idx);
    } catch (const std::invalid_argument&) {  // an iterate left the section
      out.cells[static_cast<std::size_t>(idx)].outcome = VloBasinOutcome::not_on_section;
    }
  };
  const int threads = std::clamp(opt.threads, 1, 64);
  if (threads == 1) {
    for (int i = 0; i < n; ++i) runCellSafe(i);
  } else {
    std::atomic<int> next{0};
    std::vector<std::thread> pool;
    for (int w = 0; w < threads; ++w)
      pool.emplace_back([&] {
        for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) runCellSafe(i);
      });
    for (std::thread& th : pool) th.join();
  }
  for (const VloBasinCell& c : out.cells) out.converged += c.outcome == VloBasinOutcome::converged ? 1 : 0;
  return out;
}

}  // namespace slipstep::bipedal_slip
