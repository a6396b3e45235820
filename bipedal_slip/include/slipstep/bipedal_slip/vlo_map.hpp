#pragma once
/// \file
/// The VLO Poincare section of the bipedal SLIP (Garofalo-Ott section II.A, after Rummel et al):
/// single support with the stance leg vertical (x_G = x_F). At a fixed total energy E the
/// section is two-dimensional, coordinates (CoM height y above the stance foot, velocity angle
/// theta = atan2(v_y, v_x)); |v| follows from E = m/2 |v|^2 + m g y + k/2 (l0 - y)^2.
///
/// The return map P takes one VLO to the next (one step: touch-down of the swing leg, double
/// support, take-off of the rear leg, VLO over the new foot). Its fixed point is a periodic
/// walking gait; the eigenvalues of its Jacobian there (the monodromy) decide its stability.
///
/// Seen with Table I (m 80, alpha 1.2, l0 1, k 15696, E 824), for orientation only (the tests
/// check the fixed point against an independent integration, not against these numbers):
/// fixed point y = 0.9790009 m, theta = 0 (symmetric gait), eigenvalues 0.5854 +- 0.7645i
/// (|lambda| = 0.9629, stable), step 0.4418 s / 0.5333 m, double support 0.1495 s (34 %).

#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <slipstep/bipedal_slip/bipedal_slip.hpp>
#include <slipstep/bipedal_slip/bipedal_slip_sim.hpp>

namespace slipstep::bipedal_slip {

/// A point of the VLO section.
struct VloPoint {
  double height = 0.0;          ///< m, CoM height above the stance foot
  double velocity_angle = 0.0;  ///< rad, atan2(v_y, v_x)
};

/// CoM state at a VLO: position, velocity, stance foot (world frame).
struct SlipCoMState {
  Eigen::Vector2d x, v, stance_foot;
};

/// The CoM state of a section point at total energy `energy` [J]: stance foot at (0, 0), CoM at
/// (0, height), speed from the energy. Throws std::invalid_argument when the parameters are bad,
/// the height is outside (0, l0] ("height: ...") or the energy cannot reach that height with a
/// positive speed ("energy: ...").
[[nodiscard]] SlipCoMState vloState(const BipedalSlipParams& p, const VloPoint& z, double energy);

/// The same as a hybrid state for simulateBipedalSlip: stance leg `stance_leg`, other leg swinging.
[[nodiscard]] BipedalSlipState vloHybridState(const BipedalSlipParams& p, const VloPoint& z, double energy,
                                              int stance_leg = kSlipLeft);

/// Options of the return map.
struct VloMapOptions {
  double t_max = 5.0;                        ///< s, longest step before giving up (time_limit)
  double abs_tol = 1e-12, rel_tol = 1e-12;   ///< integrator tolerances (dopri5)
  double event_time_tol = 1e-13;             ///< s
};

/// One application of the return map.
struct VloStep {
  SlipSimStatus status = SlipSimStatus::time_limit;  ///< vlo_reached on success
  VloPoint next;                 ///< valid when status == vlo_reached
  double step_time = 0.0;        ///< s, VLO to VLO
  double step_length = 0.0;      ///< m, distance between the two stance feet
  double double_support_time = 0.0;  ///< s
  double energy = 0.0;           ///< J, at the next VLO (drift check)
  [[nodiscard]] bool ok() const { return status == SlipSimStatus::vlo_reached; }
};

/// P(z) at the energy params.energy (plain eq (1), no energy control, no loss). Throws only on
/// bad parameters or a section point that does not exist at this energy (see vloState).
[[nodiscard]] VloStep vloReturnMap(const BipedalSlipParams& p, const VloPoint& z, const VloMapOptions& opt = {});

/// P(z) as an optional (nullopt when the step fails or the point does not exist).
[[nodiscard]] std::optional<VloPoint> vloReturn(const BipedalSlipParams& p, const VloPoint& z,
                                                const VloMapOptions& opt = {});

/// Jacobian of P at z by central differences, dP/dz_j ~ (P(z + h e_j) - P(z - h e_j)) / (2h)
/// with h = step (same absolute step in height [m] and angle [rad]). nullopt if any evaluation fails.
[[nodiscard]] std::optional<Eigen::Matrix2d> vloJacobian(const BipedalSlipParams& p, const VloPoint& z,
                                                         double step = 1e-6, const VloMapOptions& opt = {});

struct VloFixedPointOptions {
  int max_iterations = 30;
  double tolerance = 1e-11;   ///< stop when |P(z) - z|_inf is below this
  double fd_step = 1e-6;      ///< central-difference step of the Jacobian (m and rad)
  double max_newton_step = 0.02;  ///< the Newton step is scaled down to this inf-norm
  VloMapOptions map;
};

/// Result of the fixed-point search. `residual` = |P(z) - z|_inf at `point`, `jacobian` = dP/dz
/// there (central differences), `eigenvalues` its eigenvalues (the monodromy's non-trivial
/// multipliers), `iterations` the Newton iterations used. converged == false when the iteration
/// did not reach the tolerance (the point is then the last iterate and residual says how far).
struct VloFixedPoint {
  VloPoint point;
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Zero();
  Eigen::Vector2cd eigenvalues = Eigen::Vector2cd::Zero();
  double residual = 0.0;
  int iterations = 0;
  bool converged = false;
  VloStep step;  ///< the return-map step at the fixed point (step time, length, double support)
};

/// Newton's method on F(z) = P(z) - z with the central-difference Jacobian of P. Throws
/// std::invalid_argument on bad parameters or a guess that is not on the section.
[[nodiscard]] VloFixedPoint findVloFixedPoint(const BipedalSlipParams& p, const VloPoint& guess,
                                              const VloFixedPointOptions& opt = {});

/// Outcome of iterating the map from one basin cell.
enum class VloBasinOutcome {
  converged,      ///< came within tolerance of the fixed point
  not_converged,  ///< still walking after max_steps, not within tolerance
  fell, flight, backwards, time_limit,
  not_on_section,  ///< the energy cannot reach the cell's height
};
[[nodiscard]] std::string_view toString(VloBasinOutcome o);

struct VloBasinGrid {
  double height_min = 0.90, height_max = 1.0;   ///< m, cell-centre range
  double angle_min = -0.3, angle_max = 0.3;     ///< rad
  int n_height = 21, n_angle = 21;              ///< cells (>= 1; with 1 the centre is the min)
};

struct VloBasinOptions {
  int max_steps = 30;          ///< map iterations per cell
  double tolerance = 1e-3;     ///< inf-norm distance to the fixed point counted as converged
  int threads = 1;             ///< cells are independent; >1 uses std::thread workers
  /// Polled before every map iteration: once set, the cells not finished stay not_converged
  /// with the iterations they did (the caller knows it stopped the basin).
  common::StopToken stop;
  VloMapOptions map;
};

struct VloBasinCell {
  VloPoint start;
  VloBasinOutcome outcome = VloBasinOutcome::not_converged;
  int steps = 0;  ///< iterations done
};

struct VloBasin {
  VloBasinGrid grid;
  std::vector<VloBasinCell> cells;  ///< row-major: index = i_height * n_angle + i_angle
  int converged = 0;                ///< number of converged cells
};

/// The basin of attraction of `fixed_point` over a grid of the section.
[[nodiscard]] VloBasin vloBasin(const BipedalSlipParams& p, const VloPoint& fixed_point,
                                const VloBasinGrid& grid = {}, const VloBasinOptions& opt = {});

}  // namespace slipstep::bipedal_slip
